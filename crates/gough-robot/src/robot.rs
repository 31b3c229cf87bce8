//! Robot description files (TOML) and their validation.

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};
use std::io::Read as _;
use std::path::Path;
use thiserror::Error;

/// The Table IV robot of the paper, embedded as the default.
pub const TABLE4_TOML: &str = include_str!("../../../robots/table4.toml");

/// One leg: base joint `a_i` (fixed frame), platform joint `b_i` (moving frame), stroke.
///
/// `base`, `platform` and `stroke` are the nominal values (the midpoints of the bounds for a
/// leg of a family), used by f64 heuristics; certified code reads the enclosures
/// [`Leg::base_iv`], [`Leg::platform_iv`], [`Leg::stroke_iv`]. In JSON and TOML each value is a
/// number, or an interval `[lo, hi]` when the leg belongs to a family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LegData", into = "LegData")]
pub struct Leg {
    /// `a_i`, mm, fixed frame (nominal).
    pub base: [f64; 3],
    /// `b_i`, mm, moving frame (nominal).
    pub platform: [f64; 3],
    /// `[rho_min, rho_max]`, mm (nominal).
    pub stroke: [f64; 2],
    /// `None`: the values are exact. `Some`: the bounds `[lo, hi]` of every value (a family of
    /// robots, e.g. manufacturing tolerances); [`Robot::from_legs`] sets the nominal values to
    /// their midpoints and drops bounds that are all thin.
    pub bounds: Option<LegBounds>,
    /// Limit of the base (passive) joint: angle(l_i, axis) ≤ max_angle (`None`: no limit).
    pub base_joint: Option<JointLimit>,
    /// Limit of the platform joint: angle(l_i, Q·axis) ≤ max_angle, axis in the moving frame.
    pub platform_joint: Option<JointLimit>,
    /// Diameter (mm) of the leg's capsule around the segment `[a_i, p + Q b_i]`, for the
    /// interference check (`None`: the leg is not checked).
    pub diameter: Option<f64>,
}

/// A passive-joint limit: the angle between the leg vector and `axis` is at most `max_angle`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointLimit {
    /// The joint axis as given (any non-zero length; the constraint uses its direction).
    pub axis: [f64; 3],
    /// Degrees, in (0, 180).
    pub max_angle: f64,
}

/// A joint table of a leg in a robot file: each key overrides the `[joints]` default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct JointSpec {
    /// The joint axis (default: the `[joints]` axis, else `[0, 0, 1]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis: Option<[f64; 3]>,
    /// Degrees in (0, 180) (default: the `[joints]` angle; none: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_angle: Option<f64>,
}

impl JointSpec {
    /// The limit, with `default` for the absent keys.
    fn resolve(self, default: JointSpec) -> Option<JointLimit> {
        let max_angle = self.max_angle.or(default.max_angle)?;
        let axis = self.axis.or(default.axis).unwrap_or([0.0, 0.0, 1.0]);
        Some(JointLimit { axis, max_angle })
    }
    fn of(l: Option<JointLimit>) -> Option<Self> {
        l.map(|l| Self {
            axis: Some(l.axis),
            max_angle: Some(l.max_angle),
        })
    }
}

/// The `[joints]` table: default joint limits of every leg.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointDefaults {
    base_axis: Option<[f64; 3]>,
    base_max_angle: Option<f64>,
    platform_axis: Option<[f64; 3]>,
    platform_max_angle: Option<f64>,
}

impl JointDefaults {
    fn base(&self) -> JointSpec {
        JointSpec {
            axis: self.base_axis,
            max_angle: self.base_max_angle,
        }
    }
    fn platform(&self) -> JointSpec {
        JointSpec {
            axis: self.platform_axis,
            max_angle: self.platform_max_angle,
        }
    }
}

/// `Err(reason)` when a joint limit is not usable.
fn check_joint(j: &JointLimit) -> Result<(), String> {
    if !j.axis.iter().all(|v| v.is_finite()) {
        return Err(format!("axis {:?} has a non-finite value", j.axis));
    }
    if j.axis.iter().all(|&v| v == 0.0) {
        return Err("axis has zero length".into());
    }
    if !(j.max_angle > 0.0 && j.max_angle < 180.0) {
        return Err(format!(
            "max_angle must be in (0, 180) degrees, got {}",
            j.max_angle
        ));
    }
    Ok(())
}

/// The bounds `[lo, hi]` of every value of a leg of a family.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegBounds {
    pub base: [[f64; 2]; 3],
    pub platform: [[f64; 2]; 3],
    pub stroke: [[f64; 2]; 2],
}

impl Leg {
    /// A leg with exact values.
    #[must_use]
    pub fn exact(base: [f64; 3], platform: [f64; 3], stroke: [f64; 2]) -> Self {
        Self {
            base,
            platform,
            stroke,
            bounds: None,
            base_joint: None,
            platform_joint: None,
            diameter: None,
        }
    }

    /// The leg has a base or a platform joint limit.
    #[must_use]
    pub fn has_joint_limits(&self) -> bool {
        self.base_joint.is_some() || self.platform_joint.is_some()
    }

    /// The bounds of every value (thin for an exact leg).
    #[must_use]
    pub fn bounds(&self) -> LegBounds {
        self.bounds.unwrap_or(LegBounds {
            base: self.base.map(|v| [v, v]),
            platform: self.platform.map(|v| [v, v]),
            stroke: self.stroke.map(|v| [v, v]),
        })
    }

    /// Enclosure of coordinate `k` of `a_i` over the family (the point for an exact leg).
    #[must_use]
    pub fn base_iv(&self, k: usize) -> gough_core::Interval {
        let [lo, hi] = self.bounds().base[k];
        gough_core::iv(lo, hi)
    }

    /// Enclosure of coordinate `k` of `b_i` over the family.
    #[must_use]
    pub fn platform_iv(&self, k: usize) -> gough_core::Interval {
        let [lo, hi] = self.bounds().platform[k];
        gough_core::iv(lo, hi)
    }

    /// Enclosures of `rho_min` and `rho_max` over the family.
    #[must_use]
    pub fn stroke_iv(&self) -> [gough_core::Interval; 2] {
        self.bounds().stroke.map(|[lo, hi]| gough_core::iv(lo, hi))
    }

    /// Every value is exact.
    #[must_use]
    pub fn is_exact(&self) -> bool {
        self.bounds.is_none()
    }
}

/// One value of a robot file: a number or an interval `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Num(f64),
    Range([f64; 2]),
}

impl Value {
    fn bounds(self) -> [f64; 2] {
        match self {
            Self::Num(v) => [v, v],
            Self::Range(r) => r,
        }
    }
    fn of([lo, hi]: [f64; 2]) -> Self {
        if lo == hi {
            Self::Num(lo)
        } else {
            Self::Range([lo, hi])
        }
    }
}

impl Serialize for Value {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Num(v) => s.serialize_f64(*v),
            Self::Range(r) => r.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Value {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Value;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or an interval [lo, hi]")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Value, E> {
                Ok(Value::Num(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Value, E> {
                Ok(Value::Num(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Value, E> {
                Ok(Value::Num(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Value, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element::<f64>()? {
                    if v.len() == 2 {
                        return Err(serde::de::Error::invalid_length(
                            3,
                            &"an interval [lo, hi] of exactly 2 numbers",
                        ));
                    }
                    v.push(x);
                }
                match v[..] {
                    [lo, hi] => Ok(Value::Range([lo, hi])),
                    _ => Err(serde::de::Error::invalid_length(
                        v.len(),
                        &"an interval [lo, hi] of exactly 2 numbers",
                    )),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A number, or an interval `[lo, hi]` when the robot is a family (e.g. tolerances).
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum ValueSchema {
    /// An exact value.
    Num(f64),
    /// An interval `[lo, hi]`, `lo <= hi`: the value of a member of the family lies in it.
    Range([f64; 2]),
}

impl JsonSchema for Value {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Value".into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        ValueSchema::json_schema(g)
    }
}

/// One leg: base joint `a_i` (fixed frame), platform joint `b_i` (moving frame), stroke; each
/// value a number, or an interval `[lo, hi]` for a family of robots (manufacturing tolerances).
#[derive(Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct LegData {
    /// `a_i`, mm, fixed frame.
    #[serde(deserialize_with = "exactly")]
    base: [Value; 3],
    /// `b_i`, mm, moving frame.
    #[serde(deserialize_with = "exactly")]
    platform: [Value; 3],
    /// `[rho_min, rho_max]`, mm.
    #[serde(deserialize_with = "exactly")]
    stroke: [Value; 2],
    /// Base joint limit: angle(l_i, axis) ≤ max_angle (degrees), axis in the fixed frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    base_joint: Option<JointSpec>,
    /// Platform joint limit: angle(l_i, Q·axis) ≤ max_angle (degrees), axis in the moving frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    platform_joint: Option<JointSpec>,
    /// Leg diameter (mm) for the interference check; default: the top-level `leg_diameter`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    diameter: Option<f64>,
}

impl JsonSchema for Leg {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Leg".into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        LegData::json_schema(g)
    }
}

impl LegData {
    /// The leg with every value widened by the tolerance of its kind (outward rounding).
    /// Not validated: [`Robot::from_legs`] does that.
    fn widen(&self, tol: &Tolerance, joints: &JointDefaults, diameter: Option<f64>) -> Leg {
        let w = |v: Value, t: Option<f64>| -> [f64; 2] {
            let [lo, hi] = v.bounds();
            match t {
                Some(t) if t != 0.0 && lo <= hi => {
                    let r = gough_core::iv(lo, hi) + gough_core::iv(-t, t);
                    [r.inf(), r.sup()]
                }
                _ => [lo, hi],
            }
        };
        let b = LegBounds {
            base: self.base.map(|v| w(v, tol.base)),
            platform: self.platform.map(|v| w(v, tol.platform)),
            stroke: self.stroke.map(|v| w(v, tol.stroke)),
        };
        Leg {
            base: b.base.map(nominal),
            platform: b.platform.map(nominal),
            stroke: b.stroke.map(nominal),
            bounds: Some(b),
            base_joint: self.base_joint.unwrap_or_default().resolve(joints.base()),
            platform_joint: self
                .platform_joint
                .unwrap_or_default()
                .resolve(joints.platform()),
            diameter: self.diameter.or(diameter),
        }
        .normalised()
    }
}

impl Leg {
    /// Nominal values reset to the midpoints of the bounds; bounds dropped when all thin.
    fn normalised(mut self) -> Self {
        if let Some(b) = self.bounds {
            let thin = |r: &[f64; 2]| r[0] == r[1];
            if b.base.iter().chain(&b.platform).chain(&b.stroke).all(thin) {
                self.bounds = None;
            }
            self.base = b.base.map(nominal);
            self.platform = b.platform.map(nominal);
            self.stroke = b.stroke.map(nominal);
        }
        self
    }
}

/// The nominal value of `[lo, hi]`: its midpoint (`lo` when thin).
fn nominal([lo, hi]: [f64; 2]) -> f64 {
    if lo == hi || !(lo < hi) {
        lo
    } else {
        gough_core::iv(lo, hi).mid()
    }
}

impl TryFrom<LegData> for Leg {
    type Error = RobotError;
    fn try_from(d: LegData) -> Result<Self, RobotError> {
        Ok(d.widen(&Tolerance::default(), &JointDefaults::default(), None))
    }
}

impl From<Leg> for LegData {
    fn from(l: Leg) -> Self {
        let b = l.bounds();
        Self {
            base: b.base.map(Value::of),
            platform: b.platform.map(Value::of),
            stroke: b.stroke.map(Value::of),
            base_joint: JointSpec::of(l.base_joint),
            platform_joint: JointSpec::of(l.platform_joint),
            diameter: l.diameter,
        }
    }
}

/// The `[tolerance]` table: a symmetric tolerance (± mm) added to every value of its kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Tolerance {
    base: Option<f64>,
    platform: Option<f64>,
    stroke: Option<f64>,
}

/// An array of exactly `N` values (a longer or shorter one is refused).
fn exactly<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[Value; N], D::Error> {
    let v = Vec::<Value>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| {
        serde::de::Error::invalid_length(
            n,
            &format!("an array of exactly {N} numbers (each a number or an interval [lo, hi])")
                .as_str(),
        )
    })
}

/// Largest robot file read (bytes).
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// Largest coordinate or stroke magnitude accepted (mm): det J, of degree 6 in them, stays
/// far from overflow.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// Longest line of an error message quoting the file.
const MAX_QUOTE: usize = 200;

/// `msg` with every line cut to [`MAX_QUOTE`] characters.
fn clip_lines(msg: &str) -> String {
    msg.lines()
        .map(|l| {
            if l.chars().count() > MAX_QUOTE {
                l.chars().take(MAX_QUOTE).collect::<String>() + " …"
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A validated six-leg robot, or a family of robots when some leg has bounds
/// ([`Robot::is_family`]). In JSON: `{name, legs: [{base, platform, stroke}; 6]}`, each value a
/// number or, for a family, `[lo, hi]`; reading it back validates it as a robot file would
/// (shared joints allowed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(try_from = "RobotData")]
pub struct Robot {
    pub name: String,
    pub legs: [Leg; 6],
}

/// The serialised form of [`Robot`], validated on the way in.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct RobotData {
    name: String,
    legs: Vec<Leg>,
}

impl TryFrom<RobotData> for Robot {
    type Error = RobotError;
    fn try_from(d: RobotData) -> Result<Self, RobotError> {
        Robot::from_legs(d.name, d.legs, true)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: Option<String>,
    description: Option<String>,
    allow_shared_joints: Option<bool>,
    tolerance: Option<Tolerance>,
    joints: Option<JointDefaults>,
    /// Diameter (mm) of every leg for the interference check (a leg's `diameter` overrides it).
    leg_diameter: Option<f64>,
    legs: Vec<LegData>,
}

/// Errors reading or validating a robot description.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RobotError {
    #[error("cannot read robot file {path}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "robot file is not valid TOML for the schema (name, [[legs]] base/platform/stroke): {0}"
    )]
    Toml(String),
    #[error("a robot needs exactly six [[legs]], found {0}")]
    LegCount(usize),
    #[error("leg {leg}: {field} contains a non-finite number")]
    NonFinite { leg: usize, field: &'static str },
    #[error("leg {leg}: {field} has a value beyond ±{MAX_MAGNITUDE} mm")]
    TooLarge { leg: usize, field: &'static str },
    #[error("robot file {path} is larger than {MAX_FILE_BYTES} bytes")]
    FileTooLarge { path: String },
    #[error("leg {leg}: stroke [{min}, {max}] must satisfy 0 <= rho_min < rho_max")]
    Stroke { leg: usize, min: f64, max: f64 },
    #[error("leg {leg}: {field} has an interval [{lo}, {hi}] with lo > hi")]
    Inverted {
        leg: usize,
        field: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("tolerance.{field} must be a finite number >= 0 mm, got {value}")]
    Tolerance { field: &'static str, value: f64 },
    #[error(
        "leg {leg}: the family is too wide: rho_min in [{}, {}] and rho_max in [{}, {}] admit a \
         member with rho_min < 0 or rho_min >= rho_max",
        min[0], min[1], max[0], max[1]
    )]
    StrokeFamily {
        leg: usize,
        min: [f64; 2],
        max: [f64; 2],
    },
    #[error("legs {a} and {b} share their {which} point {point:?} (set allow_shared_joints = true if intended)")]
    SharedJoint {
        a: usize,
        b: usize,
        which: &'static str,
        point: [f64; 3],
    },
    #[error("{place}: {reason}")]
    JointLimit { place: String, reason: String },
    #[error("legs {a} and {b} are identical: the robot would be singular everywhere")]
    IdenticalLegs { a: usize, b: usize },
    #[error("{place}: the leg diameter must be a finite number > 0 mm, got {value}")]
    Diameter { place: String, value: f64 },
    #[error(
        "legs {a} and {b} share their {which} joint and have diameters: their capsules always \
         meet, so the interference check would leave no workspace"
    )]
    SharedJointDiameter {
        a: usize,
        b: usize,
        which: &'static str,
    },
}

impl Robot {
    /// The embedded Table IV robot.
    #[must_use]
    pub fn table4() -> Self {
        Self::from_toml_str(TABLE4_TOML).expect("embedded Table IV robot is valid")
    }

    /// Reads and validates a robot file.
    pub fn from_file(path: &Path) -> Result<Self, RobotError> {
        let io = |e| RobotError::Io {
            path: path.display().to_string(),
            source: e,
        };
        let mut s = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_string(&mut s))
            .map_err(io)?;
        if s.len() as u64 > MAX_FILE_BYTES {
            return Err(RobotError::FileTooLarge {
                path: path.display().to_string(),
            });
        }
        Self::from_toml_str(&s)
    }

    /// Parses and validates TOML text.
    pub fn from_toml_str(s: &str) -> Result<Self, RobotError> {
        let f: RobotFile =
            toml::from_str(s).map_err(|e| RobotError::Toml(clip_lines(&e.to_string())))?;
        let _ = f.description;
        let tol = f.tolerance.unwrap_or_default();
        for (field, t) in [
            ("base", tol.base),
            ("platform", tol.platform),
            ("stroke", tol.stroke),
        ] {
            if let Some(t) = t {
                if !(t.is_finite() && t >= 0.0) {
                    return Err(RobotError::Tolerance { field, value: t });
                }
            }
        }
        if let Some(d) = f.leg_diameter {
            if !(d.is_finite() && d > 0.0) {
                return Err(RobotError::Diameter {
                    place: "leg_diameter".into(),
                    value: d,
                });
            }
        }
        let joints = f.joints.unwrap_or_default();
        for (which, d) in [("base", joints.base()), ("platform", joints.platform())] {
            // A default is checked with the other key's default where absent.
            let j = JointSpec {
                axis: d.axis.or(Some([0.0, 0.0, 1.0])),
                max_angle: d.max_angle.or(Some(90.0)),
            };
            if d != JointSpec::default() {
                if let Some(j) = j.resolve(JointSpec::default()) {
                    check_joint(&j).map_err(|reason| RobotError::JointLimit {
                        place: format!("joints.{which}"),
                        reason,
                    })?;
                }
            }
        }
        Self::from_legs(
            f.name.unwrap_or_else(|| "unnamed".into()),
            f.legs
                .iter()
                .map(|l| l.widen(&tol, &joints, f.leg_diameter))
                .collect(),
            f.allow_shared_joints.unwrap_or(false),
        )
    }

    /// Validates six legs (`shared_ok`: two legs may share a base or a platform point). For a
    /// family (legs with bounds) every member must be valid: bounds `lo <= hi`, every
    /// `rho_min >= 0` below every `rho_max`, and two legs' joint boxes may not meet.
    pub fn from_legs(name: String, legs: Vec<Leg>, shared_ok: bool) -> Result<Self, RobotError> {
        let n = legs.len();
        let legs: [Leg; 6] = legs.try_into().map_err(|_| RobotError::LegCount(n))?;
        let legs = legs.map(Leg::normalised);
        for (i, l) in legs.iter().enumerate() {
            let leg = i + 1;
            let b = l.bounds();
            for (field, v) in [
                ("base", b.base.as_flattened()),
                ("platform", b.platform.as_flattened()),
                ("stroke", b.stroke.as_flattened()),
            ] {
                if v.iter().any(|x| x.is_finite() && x.abs() > MAX_MAGNITUDE) {
                    return Err(RobotError::TooLarge { leg, field });
                }
            }
            for (field, v) in [
                ("base", &b.base[..]),
                ("platform", &b.platform[..]),
                ("stroke", &b.stroke[..]),
            ] {
                if !v.as_flattened().iter().all(|x| x.is_finite()) {
                    return Err(RobotError::NonFinite { leg, field });
                }
                if let Some(&[lo, hi]) = v.iter().find(|r| r[0] > r[1]) {
                    return Err(RobotError::Inverted { leg, field, lo, hi });
                }
            }
            for (which, j) in [
                ("base_joint", &l.base_joint),
                ("platform_joint", &l.platform_joint),
            ] {
                if let Some(j) = j {
                    check_joint(j).map_err(|reason| RobotError::JointLimit {
                        place: format!("leg {leg}: {which}"),
                        reason,
                    })?;
                }
            }
            if let Some(d) = l.diameter {
                if !(d.is_finite() && d > 0.0) {
                    return Err(RobotError::Diameter {
                        place: format!("leg {leg}"),
                        value: d,
                    });
                }
            }
            if l.is_exact() {
                let [min, max] = l.stroke;
                if !(min >= 0.0 && min < max) {
                    return Err(RobotError::Stroke { leg, min, max });
                }
            } else {
                let [min, max] = b.stroke;
                if !(min[0] >= 0.0 && min[1] < max[0]) {
                    return Err(RobotError::StrokeFamily { leg, min, max });
                }
            }
        }
        // Two boxes of bounds meet: some member has the two points equal (for exact legs:
        // the points are equal).
        let meet = |p: &[[f64; 2]; 3], q: &[[f64; 2]; 3]| {
            (0..3).all(|k| p[k][0] <= q[k][1] && q[k][0] <= p[k][1])
        };
        for a in 0..6 {
            for b in a + 1..6 {
                let (la, lb) = (legs[a].bounds(), legs[b].bounds());
                let base = meet(&la.base, &lb.base);
                let platform = meet(&la.platform, &lb.platform);
                if base && platform {
                    return Err(RobotError::IdenticalLegs { a: a + 1, b: b + 1 });
                }
                if (base || platform) && legs[a].diameter.is_some() && legs[b].diameter.is_some() {
                    return Err(RobotError::SharedJointDiameter {
                        a: a + 1,
                        b: b + 1,
                        which: if base { "base" } else { "platform" },
                    });
                }
                if !shared_ok {
                    if base {
                        return Err(RobotError::SharedJoint {
                            a: a + 1,
                            b: b + 1,
                            which: "base",
                            point: legs[a].base,
                        });
                    }
                    if platform {
                        return Err(RobotError::SharedJoint {
                            a: a + 1,
                            b: b + 1,
                            which: "platform",
                            point: legs[a].platform,
                        });
                    }
                }
            }
        }
        Ok(Self { name, legs })
    }

    /// Some leg has bounds: the robot stands for a family (e.g. manufacturing tolerances) and
    /// every certified result holds for every member.
    #[must_use]
    pub fn is_family(&self) -> bool {
        self.legs.iter().any(|l| !l.is_exact())
    }

    /// Some pair of legs is checked for interference (both have a diameter; see
    /// [`crate::interference`]).
    #[must_use]
    pub fn has_interference_check(&self) -> bool {
        self.legs.iter().filter(|l| l.diameter.is_some()).count() >= 2
    }

    /// Joint limits or an interference check: pose constraints beyond the strokes.
    #[must_use]
    pub fn has_limits(&self) -> bool {
        self.has_joint_limits() || self.has_interference_check()
    }

    /// Some leg has a passive-joint limit (see [`crate::joints`]).
    #[must_use]
    pub fn has_joint_limits(&self) -> bool {
        self.legs.iter().any(Leg::has_joint_limits)
    }

    /// `min_i (rho_max,i − rho_min,i) / 2`: no ball wider than this fits in the workspace. For
    /// a family, `min_i (inf rho_max,i − sup rho_min,i) / 2` (the worst member's strokes): no
    /// ball wider than this fits in the workspace of every member.
    #[must_use]
    pub fn max_ball_bound(&self) -> f64 {
        // Rounded up: the bound is used to size regions that must contain every ball.
        self.legs
            .iter()
            .map(|l| {
                let [lo, hi] = l.stroke_iv();
                ((gough_core::point(hi.inf()) - gough_core::point(lo.sup()))
                    / gough_core::point(2.0))
                .sup()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The nominal member of a family (every value at its nominal value, the midpoint of its
    /// bounds); the robot itself when it is not a family.
    #[must_use]
    pub fn nominal(&self) -> Robot {
        let mut r = self.clone();
        for l in &mut r.legs {
            l.bounds = None;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_leg(edit: impl Fn(&mut String)) -> Result<Robot, RobotError> {
        let mut s = TABLE4_TOML.to_string();
        edit(&mut s);
        Robot::from_toml_str(&s)
    }

    #[test]
    fn table4_loads() {
        let r = Robot::table4();
        assert_eq!(r.name, "table4");
        assert_eq!(r.legs[2].base, [40.0, -130.0, 23.1]);
        assert_eq!(r.max_ball_bound(), 25.0);
    }

    #[test]
    fn minimal_schema_is_accepted() {
        let one = "[[legs]]\nbase = [92.58, 99.64, 23.10]\nplatform = [30.00, 73.00, -37.10]\nstroke = [454.5, 504.5]\n";
        let mut s = String::from("name = \"x\"\n");
        for i in 0..6 {
            s.push_str(
                &one.replace("92.58", &format!("{}", 92.58 + i as f64))
                    .replace("30.00", &format!("{}", 30.0 + i as f64)),
            );
        }
        assert!(Robot::from_toml_str(&s).is_ok());
    }

    #[test]
    fn bad_inputs_are_refused() {
        assert!(matches!(
            Robot::from_toml_str("name = "),
            Err(RobotError::Toml(_))
        ));
        assert!(matches!(
            Robot::from_toml_str("name = \"a\"\nlegs = []"),
            Err(RobotError::LegCount(0))
        ));
        let five = TABLE4_TOML.rsplit_once("[[legs]]").unwrap().0.to_string();
        assert!(matches!(
            Robot::from_toml_str(&five),
            Err(RobotError::LegCount(5))
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen("stroke = [454.5, 504.5]", "stroke = [504.5, 454.5]", 1)),
            Err(RobotError::Stroke { leg: 1, .. })
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen("stroke = [454.5, 504.5]", "stroke = [-1.0, 504.5]", 1)),
            Err(RobotError::Stroke { leg: 1, .. })
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen(
                "base = [92.58, 99.64, 23.10]",
                "base = [nan, 99.64, 23.10]",
                1
            )),
            Err(RobotError::NonFinite {
                leg: 1,
                field: "base"
            })
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen(
                "platform = [30.00, 73.00, -37.10]",
                "platform = [inf, 73.00, -37.10]",
                1
            )),
            Err(RobotError::NonFinite {
                leg: 1,
                field: "platform"
            })
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen(
                "base = [132.58, 30.36, 23.10]",
                "base = [92.58, 99.64, 23.10]",
                1
            )),
            Err(RobotError::SharedJoint {
                a: 1,
                b: 2,
                which: "base",
                ..
            })
        ));
        assert!(matches!(
            with_leg(|s| *s = s.replacen("strok", "strokes", 1)),
            Err(RobotError::Toml(_))
        ));
        let shared = with_leg(|s| {
            *s = format!(
                "allow_shared_joints = true\n{}",
                s.replacen(
                    "base = [132.58, 30.36, 23.10]",
                    "base = [92.58, 99.64, 23.10]",
                    1
                )
            )
        });
        assert!(shared.is_ok());
        let ident = with_leg(|s| {
            *s = format!(
                "allow_shared_joints = true\n{}",
                s.replacen(
                    "base = [132.58, 30.36, 23.10]",
                    "base = [92.58, 99.64, 23.10]",
                    1
                )
                .replacen(
                    "platform = [78.22, -10.52, -37.10]",
                    "platform = [30.00, 73.00, -37.10]",
                    1
                )
            )
        });
        assert!(matches!(
            ident,
            Err(RobotError::IdenticalLegs { a: 1, b: 2 })
        ));
    }
}
