//! Design files (TOML): a parametric family of robots, the objective and design constraints.

use super::family::{Family, SEMI_REGULAR_PARAMS};
use crate::orientation::Orientation;
use crate::orientation_set::OrientationSet;
use crate::robot::{Robot, RobotError};
use gough_core::IntervalBox;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Paving stop width (mm) of the volume objective, by default.
pub const DEFAULT_EPS: f64 = 2.0;

/// Largest design file read.
const MAX_FILE_BYTES: u64 = 1 << 20;

/// Errors reading or validating a design file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DesignError {
    #[error("cannot read design file {path}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("design file is not valid TOML: {0}")]
    Toml(String),
    #[error("unknown family {0:?} (known: \"semi-regular\", \"general\")")]
    UnknownFamily(String),
    #[error("unknown parameter {name:?} of family {family:?} (known: {known})")]
    UnknownParameter {
        name: String,
        family: &'static str,
        known: String,
    },
    #[error("parameter {0:?} is missing")]
    MissingParameter(String),
    #[error("parameter {name}: {reason}")]
    Parameter { name: String, reason: String },
    #[error("objective: {0}")]
    Objective(String),
    #[error("constraints: {0}")]
    Constraint(String),
    #[error("the robot of the general family: {0}")]
    Robot(#[from] RobotError),
    #[error("the general family needs `robot = \"FILE\"` (a robot file whose free values are intervals)")]
    NoRobot,
    #[error("{0}")]
    Unsupported(String),
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
}

/// One design parameter: its range (`lo == hi`: fixed) and the value used for it when it is
/// not varied (`[nominal]` table, default the midpoint).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub range: [f64; 2],
    pub nominal: f64,
}

impl Param {
    /// The range has a positive width.
    #[must_use]
    pub fn is_free(&self) -> bool {
        self.range[0] < self.range[1]
    }
}

/// What is maximised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectiveKind {
    /// The certified MSFS radius (over the orientation set, centre in the region).
    Msfs,
    /// The volume of the workspace (total over the orientation set) in the region.
    TotalWorkspaceVolume,
}

impl ObjectiveKind {
    /// The unit of the objective's values.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Msfs => "mm",
            Self::TotalWorkspaceVolume => "mm³",
        }
    }

    /// The name in design files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Msfs => "msfs",
            Self::TotalWorkspaceVolume => "total-workspace-volume",
        }
    }
}

/// The orientation of the objective: one orientation, or a set.
#[derive(Clone, Debug)]
pub enum DesignOrientation {
    Point(Orientation),
    Set(OrientationSet),
}

impl DesignOrientation {
    /// A label for output.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Self::Point(o) => o.label.clone(),
            Self::Set(s) => s.label(),
        }
    }
}

/// The objective: maximise `kind` at `orientation` with the centre (or the ball) in `region`.
#[derive(Clone, Debug)]
pub struct Objective {
    pub kind: ObjectiveKind,
    pub orientation: DesignOrientation,
    /// `None`: a box containing the upper workspace component of every member
    /// ([`super::Design::region`]).
    pub region: Option<IntervalBox>,
    pub ball_in_region: bool,
    /// Paving stop width (mm) of the volume objective.
    pub eps: f64,
}

/// Design constraints, each optional (`g(d) ≥ 0` form, checked in interval arithmetic).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Constraints {
    /// `rho_max ≥ k · rho_min` for every leg.
    pub min_stroke_ratio: Option<f64>,
    /// `rho_max ≤ k · rho_min` for every leg.
    pub max_stroke_ratio: Option<f64>,
    /// Every two base joints, and every two platform joints, at least this far apart (mm).
    pub min_joint_spacing: Option<f64>,
}

/// A design problem: the family, its parameters, the objective and the constraints.
#[derive(Clone, Debug)]
pub struct Design {
    pub name: String,
    pub family: Family,
    /// Every parameter of the family, in the family's order (fixed ones included).
    pub params: Vec<Param>,
    pub objective: Objective,
    pub constraints: Constraints,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignData {
    name: Option<String>,
    description: Option<String>,
    family: String,
    robot: Option<String>,
    parameters: Option<toml::Table>,
    nominal: Option<toml::Table>,
    objective: ObjectiveData,
    constraints: Option<ConstraintsData>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveData {
    maximize: String,
    orientation: OrientationData,
    region: Option<[[f64; 2]; 3]>,
    ball_in_region: Option<bool>,
    eps: Option<f64>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct OrientationData {
    euler: Option<[f64; 3]>,
    euler_range: Option<[[f64; 2]; 3]>,
    tilt_max: Option<f64>,
    torsion: Option<[f64; 2]>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstraintsData {
    min_stroke_ratio: Option<f64>,
    max_stroke_ratio: Option<f64>,
    min_joint_spacing: Option<f64>,
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A number (fixed) or `[lo, hi]`.
fn range_of(name: &str, v: &toml::Value) -> Result<[f64; 2], DesignError> {
    let bad = |reason: String| DesignError::Parameter {
        name: name.to_string(),
        reason,
    };
    let r = if let Some(x) = number(v) {
        [x, x]
    } else if let Some([lo, hi]) = v
        .as_array()
        .filter(|a| a.len() == 2)
        .map(|a| [number(&a[0]), number(&a[1])])
    {
        match (lo, hi) {
            (Some(lo), Some(hi)) => [lo, hi],
            _ => return Err(bad(format!("expected a number or [lo, hi], got {v}"))),
        }
    } else {
        return Err(bad(format!("expected a number or [lo, hi], got {v}")));
    };
    if !(r[0].is_finite() && r[1].is_finite()) {
        return Err(bad("the bounds must be finite".into()));
    }
    if r[0] > r[1] {
        return Err(bad(format!("the range [{}, {}] has lo > hi", r[0], r[1])));
    }
    Ok([r[0] + 0.0, r[1] + 0.0])
}

fn orientation_of(o: &OrientationData) -> Result<DesignOrientation, DesignError> {
    let err = |e: String| DesignError::Objective(format!("orientation: {e}"));
    let n = usize::from(o.euler.is_some())
        + usize::from(o.euler_range.is_some())
        + usize::from(o.tilt_max.is_some());
    if n != 1 {
        return Err(err(
            "give exactly one of euler = [phi, theta, psi], euler_range = [[..], [..], [..]] \
             or tilt_max = ALPHA (with optional torsion = [T0, T1])"
                .into(),
        ));
    }
    if o.torsion.is_some() && o.tilt_max.is_none() {
        return Err(err("torsion goes with tilt_max".into()));
    }
    if let Some([phi, theta, psi]) = o.euler {
        return Orientation::from_euler_deg(phi, theta, psi)
            .map(DesignOrientation::Point)
            .map_err(|e| err(e.to_string()));
    }
    if let Some(r) = o.euler_range {
        return OrientationSet::euler_range(r[0], r[1], r[2])
            .map(DesignOrientation::Set)
            .map_err(|e| err(e.to_string()));
    }
    let alpha = o.tilt_max.unwrap_or(0.0);
    OrientationSet::tilt_torsion(alpha, o.torsion.unwrap_or([0.0, 0.0]))
        .map(DesignOrientation::Set)
        .map_err(|e| err(e.to_string()))
}

fn region_of(r: [[f64; 2]; 3]) -> Result<IntervalBox, DesignError> {
    if r.iter()
        .any(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo <= hi))
    {
        return Err(DesignError::Objective(
            "region: each range must be finite with lo <= hi".into(),
        ));
    }
    IntervalBox::from_bounds(&r.map(|[lo, hi]| (lo, hi)))
        .map_err(|e| DesignError::Objective(format!("region: {e}")))
}

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>, DesignError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(DesignError::Constraint(format!(
            "{name} must be a finite number > 0, got {x}"
        ))),
        _ => Ok(v),
    }
}

impl Design {
    /// Reads a design file; a general family's `robot` path is relative to the file.
    pub fn from_file(path: &Path) -> Result<Self, DesignError> {
        let io = |source| DesignError::Io {
            path: path.display().to_string(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if meta.len() > MAX_FILE_BYTES {
            return Err(DesignError::Toml(format!(
                "{} is larger than {MAX_FILE_BYTES} bytes",
                path.display()
            )));
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_toml_str(&text, path.parent())
    }

    /// Parses a design file's text; `dir` resolves a relative `robot` path.
    pub fn from_toml_str(text: &str, dir: Option<&Path>) -> Result<Self, DesignError> {
        let d: DesignData = toml::from_str(text).map_err(|e| DesignError::Toml(e.to_string()))?;
        let _ = d.description;
        let (family, mut params) = match d.family.as_str() {
            "semi-regular" => {
                if d.robot.is_some() {
                    return Err(DesignError::Unsupported(
                        "`robot` belongs to the general family; the semi-regular family takes \
                         [parameters]"
                            .into(),
                    ));
                }
                let table = d.parameters.unwrap_or_default();
                (Family::SemiRegular, semi_regular_params(&table)?)
            }
            "general" => {
                if d.parameters.is_some() {
                    return Err(DesignError::Unsupported(
                        "the general family's parameters are the interval values of its robot \
                         file; remove [parameters]"
                            .into(),
                    ));
                }
                let rel = d.robot.ok_or(DesignError::NoRobot)?;
                let path: PathBuf = match dir {
                    Some(dir) if Path::new(&rel).is_relative() => dir.join(&rel),
                    _ => PathBuf::from(&rel),
                };
                let robot = Robot::from_file(&path)?;
                Family::general(robot)
            }
            other => return Err(DesignError::UnknownFamily(other.to_string())),
        };
        if let Some(nominal) = &d.nominal {
            set_nominal(&family, &mut params, nominal)?;
        }
        let kind = match d.objective.maximize.as_str() {
            "msfs" => ObjectiveKind::Msfs,
            "total-workspace-volume" => ObjectiveKind::TotalWorkspaceVolume,
            other => {
                return Err(DesignError::Objective(format!(
                    "unknown objective {other:?} (known: \"msfs\", \"total-workspace-volume\")"
                )))
            }
        };
        let orientation = orientation_of(&d.objective.orientation)?;
        let region = d.objective.region.map(region_of).transpose()?;
        let c = d.constraints.unwrap_or(ConstraintsData {
            min_stroke_ratio: None,
            max_stroke_ratio: None,
            min_joint_spacing: None,
        });
        let constraints = Constraints {
            min_stroke_ratio: positive("min_stroke_ratio", c.min_stroke_ratio)?,
            max_stroke_ratio: positive("max_stroke_ratio", c.max_stroke_ratio)?,
            min_joint_spacing: positive("min_joint_spacing", c.min_joint_spacing)?,
        };
        let design = Self {
            name: d.name.unwrap_or_else(|| "design".into()),
            family,
            params,
            objective: Objective {
                kind,
                orientation,
                region,
                ball_in_region: d.objective.ball_in_region.unwrap_or(false),
                eps: d.objective.eps.unwrap_or(DEFAULT_EPS),
            },
            constraints,
        };
        design.check()?;
        Ok(design)
    }
}

/// The semi-regular family's parameters from `[parameters]` (`base_z`, `platform_z` default 0).
fn semi_regular_params(t: &toml::Table) -> Result<Vec<Param>, DesignError> {
    let known = || {
        let mut k: Vec<&str> = SEMI_REGULAR_PARAMS
            .iter()
            .copied()
            .filter(|n| !n.starts_with("rho_"))
            .collect();
        k.push("stroke");
        k.join(", ")
    };
    for key in t.keys() {
        if key != "stroke" && !SEMI_REGULAR_PARAMS[..6].contains(&key.as_str()) {
            return Err(DesignError::UnknownParameter {
                name: key.clone(),
                family: "semi-regular",
                known: known(),
            });
        }
    }
    let mut out = Vec::new();
    for name in &SEMI_REGULAR_PARAMS[..6] {
        let range = match t.get(*name) {
            Some(v) => range_of(name, v)?,
            None if name.ends_with("_z") => [0.0, 0.0],
            None => return Err(DesignError::MissingParameter((*name).into())),
        };
        out.push(Param {
            name: (*name).into(),
            range,
            nominal: 0.5 * (range[0] + range[1]),
        });
    }
    let stroke = t
        .get("stroke")
        .ok_or_else(|| DesignError::MissingParameter("stroke".into()))?;
    let parts =
        stroke
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| DesignError::Parameter {
                name: "stroke".into(),
                reason: "expected [rho_min, rho_max], each a number or [lo, hi]".into(),
            })?;
    for (name, v) in ["rho_min", "rho_max"].iter().zip(parts) {
        let range = range_of(name, v)?;
        out.push(Param {
            name: (*name).into(),
            range,
            nominal: 0.5 * (range[0] + range[1]),
        });
    }
    Ok(out)
}

fn set_nominal(family: &Family, params: &mut [Param], t: &toml::Table) -> Result<(), DesignError> {
    let mut set = |name: &str, v: &toml::Value| -> Result<(), DesignError> {
        let x = number(v).ok_or_else(|| DesignError::Parameter {
            name: name.into(),
            reason: format!("the nominal value must be a number, got {v}"),
        })?;
        let p = params.iter_mut().find(|p| p.name == name).ok_or_else(|| {
            DesignError::UnknownParameter {
                name: name.into(),
                family: family.name(),
                known: "the names of [parameters]".into(),
            }
        })?;
        if !(p.range[0] <= x && x <= p.range[1]) {
            return Err(DesignError::Parameter {
                name: name.into(),
                reason: format!(
                    "the nominal value {x} is outside the range [{}, {}]",
                    p.range[0], p.range[1]
                ),
            });
        }
        p.nominal = x;
        Ok(())
    };
    for (key, v) in t {
        if key == "stroke" && matches!(family, Family::SemiRegular) {
            let parts =
                v.as_array()
                    .filter(|a| a.len() == 2)
                    .ok_or_else(|| DesignError::Parameter {
                        name: "stroke".into(),
                        reason: "the nominal stroke must be [rho_min, rho_max]".into(),
                    })?;
            set("rho_min", &parts[0])?;
            set("rho_max", &parts[1])?;
        } else {
            set(key, v)?;
        }
    }
    Ok(())
}
