//! Robot description files (TOML) and their validation.

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};
use std::io::Read as _;
use std::path::Path;
use thiserror::Error;

/// The Table IV robot of the paper, embedded as the default.
pub const TABLE4_TOML: &str = include_str!("../../../robots/table4.toml");

/// One leg: base joint `a_i` (fixed frame), platform joint `b_i` (moving frame), stroke.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Leg {
    /// `a_i`, mm, fixed frame.
    #[serde(deserialize_with = "exactly")]
    pub base: [f64; 3],
    /// `b_i`, mm, moving frame.
    #[serde(deserialize_with = "exactly")]
    pub platform: [f64; 3],
    /// `[rho_min, rho_max]`, mm.
    #[serde(deserialize_with = "exactly")]
    pub stroke: [f64; 2],
}

/// An array of exactly `N` numbers (a longer or shorter one is refused).
fn exactly<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| {
        serde::de::Error::invalid_length(n, &format!("an array of exactly {N} numbers").as_str())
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

/// A validated six-leg robot. In JSON: `{name, legs: [{base, platform, stroke}; 6]}`; reading
/// it back validates it as a robot file would (shared joints allowed).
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
    legs: Vec<Leg>,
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
    #[error("legs {a} and {b} share their {which} point {point:?} (set allow_shared_joints = true if intended)")]
    SharedJoint {
        a: usize,
        b: usize,
        which: &'static str,
        point: [f64; 3],
    },
    #[error("legs {a} and {b} are identical: the robot would be singular everywhere")]
    IdenticalLegs { a: usize, b: usize },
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
        Self::from_legs(
            f.name.unwrap_or_else(|| "unnamed".into()),
            f.legs,
            f.allow_shared_joints.unwrap_or(false),
        )
    }

    /// Validates six legs (`shared_ok`: two legs may share a base or a platform point).
    pub fn from_legs(name: String, legs: Vec<Leg>, shared_ok: bool) -> Result<Self, RobotError> {
        let n = legs.len();
        let legs: [Leg; 6] = legs.try_into().map_err(|_| RobotError::LegCount(n))?;
        for (i, l) in legs.iter().enumerate() {
            let leg = i + 1;
            for (field, v) in [
                ("base", &l.base[..]),
                ("platform", &l.platform[..]),
                ("stroke", &l.stroke[..]),
            ] {
                if v.iter().any(|x| x.is_finite() && x.abs() > MAX_MAGNITUDE) {
                    return Err(RobotError::TooLarge { leg, field });
                }
            }
            if !l.base.iter().all(|v| v.is_finite()) {
                return Err(RobotError::NonFinite { leg, field: "base" });
            }
            if !l.platform.iter().all(|v| v.is_finite()) {
                return Err(RobotError::NonFinite {
                    leg,
                    field: "platform",
                });
            }
            if !l.stroke.iter().all(|v| v.is_finite()) {
                return Err(RobotError::NonFinite {
                    leg,
                    field: "stroke",
                });
            }
            let [min, max] = l.stroke;
            if !(min >= 0.0 && min < max) {
                return Err(RobotError::Stroke { leg, min, max });
            }
        }
        for a in 0..6 {
            for b in a + 1..6 {
                let (la, lb) = (&legs[a], &legs[b]);
                if la.base == lb.base && la.platform == lb.platform {
                    return Err(RobotError::IdenticalLegs { a: a + 1, b: b + 1 });
                }
                if !shared_ok {
                    if la.base == lb.base {
                        return Err(RobotError::SharedJoint {
                            a: a + 1,
                            b: b + 1,
                            which: "base",
                            point: la.base,
                        });
                    }
                    if la.platform == lb.platform {
                        return Err(RobotError::SharedJoint {
                            a: a + 1,
                            b: b + 1,
                            which: "platform",
                            point: la.platform,
                        });
                    }
                }
            }
        }
        Ok(Self { name, legs })
    }

    /// `min_i (rho_max,i − rho_min,i) / 2`: no ball wider than this fits in the workspace.
    #[must_use]
    pub fn max_ball_bound(&self) -> f64 {
        // Rounded up: the bound is used to size regions that must contain every ball.
        self.legs
            .iter()
            .map(|l| {
                ((gough_core::point(l.stroke[1]) - gough_core::point(l.stroke[0]))
                    / gough_core::point(2.0))
                .sup()
            })
            .fold(f64::INFINITY, f64::min)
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
