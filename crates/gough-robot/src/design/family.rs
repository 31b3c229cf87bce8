//! Parametric families of robots: the joint positions and strokes as functions of the design
//! parameters, in f64 (one member) and in interval arithmetic with their derivatives (a box
//! of members).

use super::file::{Constraints, Design, DesignError, DesignOrientation, Param};
use crate::robot::{Leg, Robot};
use gough_core::interval::sin_cos_deg_range;
use gough_core::{iv, point, Interval, IntervalBox};

/// The semi-regular family's parameters, in order (`stroke` in files is `rho_min, rho_max`).
pub const SEMI_REGULAR_PARAMS: [&str; 8] = [
    "base_radius",
    "base_half_angle",
    "platform_radius",
    "platform_half_angle",
    "base_z",
    "platform_z",
    "rho_min",
    "rho_max",
];

/// Slack added to every enclosed joint coordinate (mm), so that the enclosures of a design box
/// also contain the binary64 coordinates written for its members (whose error is below 1e-12).
const WIDEN: f64 = 1e-9;

/// A family of robots.
#[derive(Clone, Debug)]
pub enum Family {
    /// Base and platform joints in pairs on two circles: for leg i (0-based) the base joint at
    /// angle `30° − 120°·⌊i/2⌋ ± h_b` (+ for even i) on the circle of radius `R_b` at height
    /// `base_z`, the platform joint at `90° − 120°·⌈i/2⌉ ∓ h_p` on the circle `R_p` at
    /// `platform_z`; one stroke `[rho_min, rho_max]` for every leg. Table IV is the member
    /// `R_b = 136.013, h_b = 17.102, R_p = 78.924, h_p = 22.34, base_z = 23.1, platform_z =
    /// −37.1, stroke [454.5, 504.5]` (to its printed 0.01 mm).
    SemiRegular,
    /// Every value of a robot file is a parameter (`legN.base.x`, …, `legN.stroke.max`):
    /// intervals are free, numbers fixed.
    General { robot: Box<Robot> },
}

/// Joint positions and strokes over a box of designs, with their derivatives in the free
/// parameters (`d*[j]` for the j-th free parameter), each enclosing every member's value.
#[derive(Clone, Debug)]
pub struct Geometry {
    pub a: [[Interval; 3]; 6],
    pub b: [[Interval; 3]; 6],
    pub rho: [[Interval; 2]; 6],
    pub da: Vec<[[Interval; 3]; 6]>,
    pub db: Vec<[[Interval; 3]; 6]>,
    pub drho: Vec<[[Interval; 2]; 6]>,
}

/// `(offset, sign)` of the base joint angle of leg i: `offset + sign · h_b` (degrees).
fn base_angle(i: usize) -> (f64, f64) {
    let off = 30.0 - 120.0 * (i / 2) as f64;
    (off, if i % 2 == 0 { 1.0 } else { -1.0 })
}

/// `(offset, sign)` of the platform joint angle of leg i: `offset + sign · h_p`.
fn platform_angle(i: usize) -> (f64, f64) {
    let off = 90.0 - 120.0 * i.div_ceil(2) as f64;
    (off, if i % 2 == 0 { -1.0 } else { 1.0 })
}

fn deg() -> Interval {
    Interval::PI / point(180.0)
}

const COORD: [&str; 3] = ["x", "y", "z"];

impl Family {
    /// The general family of a robot file (its parameters and nominal values).
    pub(super) fn general(robot: Robot) -> (Self, Vec<Param>) {
        let mut params = Vec::with_capacity(48);
        for (i, l) in robot.legs.iter().enumerate() {
            let b = l.bounds();
            let mut push = |what: String, range: [f64; 2], nominal: f64| {
                params.push(Param {
                    name: format!("leg{}.{what}", i + 1),
                    range,
                    nominal,
                });
            };
            for k in 0..3 {
                push(format!("base.{}", COORD[k]), b.base[k], l.base[k]);
            }
            for k in 0..3 {
                push(
                    format!("platform.{}", COORD[k]),
                    b.platform[k],
                    l.platform[k],
                );
            }
            push("stroke.min".into(), b.stroke[0], l.stroke[0]);
            push("stroke.max".into(), b.stroke[1], l.stroke[1]);
        }
        (
            Self::General {
                robot: Box::new(robot),
            },
            params,
        )
    }

    /// `"semi-regular"` or `"general"`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::SemiRegular => "semi-regular",
            Self::General { .. } => "general",
        }
    }

    /// The joints and strokes of one member (all parameters, f64).
    pub(super) fn legs_f64(&self, d: &[f64]) -> [([f64; 3], [f64; 3], [f64; 2]); 6] {
        std::array::from_fn(|i| match self {
            Self::SemiRegular => {
                let (ob, sb) = base_angle(i);
                let (op, sp) = platform_angle(i);
                let tb = (ob + sb * d[1]).to_radians();
                let tp = (op + sp * d[3]).to_radians();
                (
                    [d[0] * tb.cos(), d[0] * tb.sin(), d[4]],
                    [d[2] * tp.cos(), d[2] * tp.sin(), d[5]],
                    [d[6], d[7]],
                )
            }
            Self::General { .. } => {
                let o = 8 * i;
                (
                    [d[o], d[o + 1], d[o + 2]],
                    [d[o + 3], d[o + 4], d[o + 5]],
                    [d[o + 6], d[o + 7]],
                )
            }
        })
    }

    /// The enclosures over the design box `d` (every parameter), with derivatives in the
    /// parameters `free`.
    #[must_use]
    pub fn geometry(&self, d: &[Interval], free: &[usize]) -> Geometry {
        let z3 = [point(0.0); 3];
        let mut g = Geometry {
            a: [z3; 6],
            b: [z3; 6],
            rho: [[point(0.0); 2]; 6],
            da: vec![[z3; 6]; free.len()],
            db: vec![[z3; 6]; free.len()],
            drho: vec![[[point(0.0); 2]; 6]; free.len()],
        };
        let slack = iv(-WIDEN, WIDEN);
        for i in 0..6 {
            match self {
                Self::SemiRegular => {
                    let circle =
                        |r: Interval, h: Interval, z: Interval, (off, sign): (f64, f64)| {
                            let t = point(off) + point(sign) * h;
                            let (s, c) = sin_cos_deg_range(t.inf(), t.sup());
                            let p = [r * c + slack, r * s + slack, z];
                            let dr = [c, s, point(0.0)];
                            let f = point(sign) * r * deg();
                            let dh = [-(f * s), f * c, point(0.0)];
                            (p, dr, dh)
                        };
                    let (a, dar, dah) = circle(d[0], d[1], d[4], base_angle(i));
                    let (b, dbr, dbh) = circle(d[2], d[3], d[5], platform_angle(i));
                    g.a[i] = a;
                    g.b[i] = b;
                    g.rho[i] = [d[6], d[7]];
                    for (j, &p) in free.iter().enumerate() {
                        match p {
                            0 => g.da[j][i] = dar,
                            1 => g.da[j][i] = dah,
                            2 => g.db[j][i] = dbr,
                            3 => g.db[j][i] = dbh,
                            4 => g.da[j][i][2] = point(1.0),
                            5 => g.db[j][i][2] = point(1.0),
                            6 => g.drho[j][i][0] = point(1.0),
                            _ => g.drho[j][i][1] = point(1.0),
                        }
                    }
                }
                Self::General { .. } => {
                    let o = 8 * i;
                    g.a[i] = [0, 1, 2].map(|k| d[o + k]);
                    g.b[i] = [0, 1, 2].map(|k| d[o + 3 + k]);
                    g.rho[i] = [d[o + 6], d[o + 7]];
                    for (j, &p) in free.iter().enumerate() {
                        if p / 8 == i {
                            match p % 8 {
                                k @ 0..=2 => g.da[j][i][k] = point(1.0),
                                k @ 3..=5 => g.db[j][i][k - 3] = point(1.0),
                                k => g.drho[j][i][k - 6] = point(1.0),
                            }
                        }
                    }
                }
            }
        }
        g
    }
}

impl Design {
    /// Indices of the free parameters.
    #[must_use]
    pub fn free(&self) -> Vec<usize> {
        (0..self.params.len())
            .filter(|&k| self.params[k].is_free())
            .collect()
    }

    /// The nominal design (every parameter at its nominal value).
    #[must_use]
    pub fn nominal(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.nominal).collect()
    }

    /// The whole family as a box (every parameter).
    #[must_use]
    pub fn range_box(&self) -> Vec<Interval> {
        self.params
            .iter()
            .map(|p| iv(p.range[0], p.range[1]))
            .collect()
    }

    /// The member at `d` (every parameter) as an exact robot.
    pub fn robot_at(&self, d: &[f64]) -> Result<Robot, DesignError> {
        let legs = self
            .family
            .legs_f64(d)
            .into_iter()
            .map(|(a, b, s)| Leg::exact(a, b, s))
            .collect();
        Ok(Robot::from_legs(self.name.clone(), legs, true)?)
    }

    /// The enclosures over the design box `d`.
    #[must_use]
    pub fn geometry(&self, d: &[Interval], free: &[usize]) -> Geometry {
        self.family.geometry(d, free)
    }

    /// The design constraints over the box `d`: `Some(true)` every member meets them,
    /// `Some(false)` none does, `None` undecided.
    #[must_use]
    pub fn constraints_hold(&self, g: &Geometry) -> Option<bool> {
        let Constraints {
            min_stroke_ratio,
            max_stroke_ratio,
            min_joint_spacing,
        } = self.constraints;
        let mut gs: Vec<Interval> = Vec::new();
        for r in &g.rho {
            if let Some(k) = min_stroke_ratio {
                gs.push(r[1] - point(k) * r[0]);
            }
            if let Some(k) = max_stroke_ratio {
                gs.push(point(k) * r[0] - r[1]);
            }
        }
        if let Some(s) = min_joint_spacing {
            for pts in [&g.a, &g.b] {
                for i in 0..6 {
                    for j in i + 1..6 {
                        let d2 = (0..3)
                            .map(|k| (pts[i][k] - pts[j][k]).sqr())
                            .fold(point(0.0), |x, y| x + y);
                        gs.push(d2 - point(s).sqr());
                    }
                }
            }
        }
        if gs.iter().any(|x| x.sup() < 0.0) {
            Some(false)
        } else if gs.iter().all(|x| x.inf() >= 0.0) {
            Some(true)
        } else {
            None
        }
    }

    /// The member `d` meets the design constraints (proved).
    #[must_use]
    pub fn meets(&self, d: &[f64]) -> bool {
        let t: Vec<Interval> = d.iter().map(|&v| point(v)).collect();
        self.constraints_hold(&self.geometry(&t, &[])) == Some(true)
    }

    /// The region of the objective: the given one, or a box containing, for every member and
    /// every orientation `Q` of the objective, `W(Q) ∩ {z ≥ max_i c_i,z(Q)}` (the upper
    /// component): `[max_i(inf c_i − sup ρ_max), min_i(sup c_i + sup ρ_max)]` per axis, its
    /// lower z raised to `max_i inf c_i,z`, with `c_i = a_i − Q b_i` enclosed over the family.
    pub fn region(&self) -> Result<IntervalBox, DesignError> {
        if let Some(r) = &self.objective.region {
            return Ok(*r);
        }
        let g = self.geometry(&self.range_box(), &[]);
        let q = match &self.objective.orientation {
            DesignOrientation::Point(o) => o.q,
            DesignOrientation::Set(s) => s.enclose_q(&s.angles()),
        };
        let mut lo = [f64::NEG_INFINITY; 3];
        let mut hi = [f64::INFINITY; 3];
        let mut zmin = f64::NEG_INFINITY;
        for i in 0..6 {
            let qb = crate::kin::rotate(&q, g.b[i]);
            let r = g.rho[i][1].sup();
            for k in 0..3 {
                let c = g.a[i][k] - qb[k];
                lo[k] = lo[k].max((c - point(r)).inf());
                hi[k] = hi[k].min((c + point(r)).sup());
            }
            zmin = zmin.max((g.a[i][2] - qb[2]).inf());
        }
        lo[2] = lo[2].max(zmin);
        if (0..3).any(|k| !(lo[k] <= hi[k])) {
            return Err(DesignError::Objective(
                "no member of the family has an upper workspace component in the default \
                 region; give objective.region"
                    .into(),
            ));
        }
        IntervalBox::from_bounds(&[(lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])])
            .map_err(|e| DesignError::Objective(format!("default region: {e}")))
    }

    /// Validates the parameter ranges and the objective.
    pub(super) fn check(&self) -> Result<(), DesignError> {
        let bad = |name: &str, reason: String| DesignError::Parameter {
            name: name.into(),
            reason,
        };
        let p = &self.params;
        match &self.family {
            Family::SemiRegular => {
                for k in [0, 2] {
                    if !(p[k].range[0] > 0.0) {
                        return Err(bad(&p[k].name, "a radius must be > 0 mm".into()));
                    }
                }
                for k in [1, 3] {
                    if !(p[k].range[0] >= 0.0 && p[k].range[1] < 60.0) {
                        return Err(bad(
                            &p[k].name,
                            "a half angle must lie in [0, 60) degrees (the pairs may not \
                             overlap)"
                                .into(),
                        ));
                    }
                }
                if !(p[6].range[0] >= 0.0) {
                    return Err(bad("stroke", "rho_min must be >= 0 mm".into()));
                }
                if !(p[6].range[1] < p[7].range[0]) {
                    return Err(bad(
                        "stroke",
                        format!(
                            "the family is too wide: rho_min up to {} and rho_max from {} admit \
                             a member with rho_min >= rho_max",
                            p[6].range[1], p[7].range[0]
                        ),
                    ));
                }
            }
            Family::General { robot } => {
                if robot.has_limits() {
                    return Err(DesignError::Unsupported(
                        "the design objectives do not honour joint limits or leg interference \
                         yet: remove [joints] and the diameters from the robot file"
                            .into(),
                    ));
                }
            }
        }
        for q in p {
            if q.range.iter().any(|x| x.abs() > 1e6) {
                return Err(bad(&q.name, "values beyond ±1e6 are refused".into()));
            }
        }
        let o = &self.objective;
        if o.kind == super::ObjectiveKind::TotalWorkspaceVolume && o.ball_in_region {
            return Err(DesignError::Objective(
                "ball_in_region applies to maximize = \"msfs\"".into(),
            ));
        }
        if !(o.eps.is_finite() && o.eps > 0.0) {
            return Err(DesignError::Objective(format!(
                "eps must be a positive number of mm, got {}",
                o.eps
            )));
        }
        self.robot_at(&self.nominal())?;
        Ok(())
    }
}
