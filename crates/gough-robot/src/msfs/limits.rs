//! The pose limits beyond the strokes in the certified MSFS: passive-joint limits and leg
//! interference. Their distance from a centre has no closed form.
//!
//! **Lower bounds** prove `B(c, t) ∩ Z_j = ∅` for each constraint `j`, `Z_j = { h_j < 0 }` its
//! (open) infeasible set, with a [`BallProver`]: a box is excluded when `h_j ≥ 0` on it for
//! every member (the certified test), or, for a joint limit, when it holds no point `q` where
//! `(q − c) × ∇h_j(q) = 0`. If the ball met `Z_j`, the point `q` of `cl(Z_j)` closest to `c`
//! would lie strictly inside the ball (`Z_j` is open), with `h_j(q) = 0`; for a joint limit
//! `h_j(l) = l·v − cos α |v| |l|` is smooth away from `l = 0` with `∇h_j = v − cos α |v| l/|l| ≠ 0`
//! (`|cos α| < 1`), so `q` is a Lagrange point `(q − c) ∥ ∇h_j(q)`, and the box holding it is not
//! excluded (boxes where `|l|` may vanish are never excluded that way). With interval Q and
//! family parameters every enclosure holds for every member. Interference has a distance in
//! "closed form": the signed distance to a pair's interference set is a minimum over the two
//! segment parameters, bounded from both sides by a certified 2-D branch and bound
//! ([`crate::interference::PairDistance`]); it joins the strokes' closed form.
//!
//! **Upper bounds** come from witnesses: thin boxes on which some constraint is proved violated
//! (found by an f64 projection of `c` onto `h_j = 0`, a heuristic, then a step outward).

use crate::interference::InterferenceTest;
use crate::kin::{self, M3, V3};
use crate::predicates::Workspace;
use crate::robot::JointLimit;
use gough_core::ball::{point_box, BoxVerdict, FreeTest};
use gough_core::interval::sin_cos_deg;
use gough_core::{point, Interval, IntervalBox, Verdict};

/// Cells of one interference distance bound at a point, and over a box of centres (0: the
/// upper bound at one point of the parameters and the segment-distance lower bound).
pub(super) const DISTANCE_BUDGET: u32 = 4000;
pub(super) const BOX_DISTANCE_BUDGET: u32 = 0;
/// Newton-type steps of one projection.
const STEPS: usize = 60;
/// Outward steps tried for a witness, times `1 + max_k |q_k|`: from `FROM`, ×8 while `< TO`.
const STEP_FROM: f64 = 1e-12;
const STEP_TO: f64 = 1e-3;

/// What a pose limit constrains (for the active list).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// The base joint of leg `i` (0-based).
    BaseJoint(usize),
    /// The platform joint of leg `i`.
    PlatformJoint(usize),
    /// Legs `i < j` interfere.
    Interference(usize, usize),
}

/// One joint limit `h(p) = l·v − cos α |v| |l| ≥ 0`, `l = p − centre`.
#[derive(Clone, Debug)]
struct Joint {
    kind: LimitKind,
    center: V3<Interval>,
    axis: V3<Interval>,
    /// `cos α · |v|`.
    cos_norm: Interval,
    /// f64 copies (heuristics).
    center_f: [f64; 3],
    axis_f: [f64; 3],
    cos_f: f64,
}

impl Joint {
    fn new(kind: LimitKind, center: V3<Interval>, axis: V3<Interval>, max_angle: f64) -> Self {
        let (_, c) = sin_cos_deg(max_angle);
        let axis_f = axis.map(|v| v.mid());
        Self {
            kind,
            center,
            axis,
            cos_norm: c * kin::norm2(axis).sqrt(),
            center_f: center.map(|v| v.mid()),
            axis_f,
            cos_f: max_angle.to_radians().cos(),
        }
    }

    /// Enclosure of `h` over the box.
    fn h(&self, p: &V3<Interval>) -> Interval {
        let l: V3<Interval> = std::array::from_fn(|k| p[k] - self.center[k]);
        let d = l[0] * self.axis[0] + l[1] * self.axis[1] + l[2] * self.axis[2];
        d - self.cos_norm * kin::norm2(l).sqrt()
    }

    /// The box holds no Lagrange point `(q − c) ∥ ∇h(q)` (and `|l|` stays away from 0).
    fn no_lagrange_point(&self, p: &V3<Interval>, c: [f64; 3]) -> bool {
        let l: V3<Interval> = std::array::from_fn(|k| p[k] - self.center[k]);
        let n = kin::norm2(l).sqrt();
        if !(n.inf() > 0.0) {
            return false;
        }
        let g: V3<Interval> = std::array::from_fn(|k| self.axis[k] - self.cos_norm * l[k] / n);
        let v: V3<Interval> = std::array::from_fn(|k| p[k] - point(c[k]));
        kin::cross(v, g).iter().any(|x| !x.contains(0.0))
    }

    /// f64 signed distance to the cone's surface, mm: `|l| sin(α − angle(l, v))` (exact for
    /// `|α − angle| ≤ 90°`; heuristics).
    fn slack_f64(&self, p: [f64; 3]) -> f64 {
        let l = [0, 1, 2].map(|k| p[k] - self.center_f[k]);
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        let dot = l[0] * self.axis_f[0] + l[1] * self.axis_f[1] + l[2] * self.axis_f[2];
        let n =
            len * (self.axis_f[0].powi(2) + self.axis_f[1].powi(2) + self.axis_f[2].powi(2)).sqrt();
        let gap = self.cos_f.clamp(-1.0, 1.0).acos() - (dot / n).clamp(-1.0, 1.0).acos();
        len * gap
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
            .sin()
    }
}

/// The pose limits of a robot at one orientation.
#[derive(Clone, Debug)]
pub struct Limits {
    joints: Vec<Joint>,
    interference: Option<InterferenceTest>,
    /// f64 data of the interference slack (nominal robot, midpoint rotation): `a_i`,
    /// `Q b_i`, diameters.
    base_f: [[f64; 3]; 6],
    top_f: [[f64; 3]; 6],
    diameter: [Option<f64>; 6],
}

/// A verdict per constraint kind on a box.
struct BoxCheck {
    /// Some constraint is violated on the whole box.
    outer: bool,
    /// Constraints not proved to hold on the whole box: indices of joints, and whether some
    /// interference pair is undecided.
    open_joints: Vec<usize>,
    open_pairs: bool,
}

impl Limits {
    /// The limits of the workspace predicate's robot (`None`: it has none).
    #[must_use]
    pub fn new(ws: &Workspace) -> Option<Self> {
        let robot = &ws.robot;
        if !robot.has_limits() {
            return None;
        }
        let exact = |v: [f64; 3]| v.map(point);
        let mut joints = Vec::new();
        for (i, (leg, c)) in robot.legs.iter().zip(&ws.centers).enumerate() {
            if let Some(JointLimit { axis, max_angle }) = leg.base_joint {
                joints.push(Joint::new(
                    LimitKind::BaseJoint(i),
                    *c,
                    exact(axis),
                    max_angle,
                ));
            }
            if let Some(JointLimit { axis, max_angle }) = leg.platform_joint {
                joints.push(Joint::new(
                    LimitKind::PlatformJoint(i),
                    *c,
                    kin::rotate(&ws.q, exact(axis)),
                    max_angle,
                ));
            }
        }
        let q_mid: M3<f64> = ws.q.map(|r| r.map(|v| v.mid()));
        Some(Self {
            joints,
            interference: InterferenceTest::new(robot, &ws.q),
            base_f: robot.legs.clone().map(|l| l.base),
            top_f: kin::platform_points::<f64>(robot, &q_mid),
            diameter: robot.legs.clone().map(|l| l.diameter),
        })
    }

    fn check(&self, b: &IntervalBox, with_pairs: bool) -> BoxCheck {
        let p = [b.get(0), b.get(1), b.get(2)];
        let mut out = BoxCheck {
            outer: false,
            open_joints: Vec::new(),
            open_pairs: false,
        };
        for (k, j) in self.joints.iter().enumerate() {
            let h = j.h(&p);
            if h.sup() < 0.0 {
                out.outer = true;
                return out;
            }
            if h.inf() < 0.0 {
                out.open_joints.push(k);
            }
        }
        if let Some(t) = self.interference.as_ref().filter(|_| with_pairs) {
            for pb in t.pair_bounds(b) {
                if pb.upper < pb.reach.inf() {
                    out.outer = true;
                    return out;
                }
                if pb.lower < pb.reach.sup() {
                    out.open_pairs = true;
                }
            }
        }
        out
    }

    /// Every limit holds on the whole box (for every member): Inner; one is violated on all
    /// of it: Outer.
    #[must_use]
    pub fn test(&self, b: &IntervalBox) -> Verdict {
        let c = self.check(b, true);
        if c.outer {
            Verdict::Outer
        } else if c.open_joints.is_empty() && !c.open_pairs {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }

    /// The joint slacks only.
    fn joint_slacks(&self, p: [f64; 3]) -> Vec<(LimitKind, f64)> {
        self.joints
            .iter()
            .map(|j| (j.kind, j.slack_f64(p)))
            .collect()
    }

    /// Certified enclosure of `min_ij dist(c, Z_ij)` (signed) over the centres `cb`, refined
    /// to `gap` (see [`crate::interference::PairDistance`]); pairs proved farther than `skip`
    /// count as `[skip, +∞]`. `None`: no pair is checked.
    #[must_use]
    pub fn interference_distance(
        &self,
        cb: &IntervalBox,
        gap: f64,
        budget: u32,
        skip: f64,
    ) -> Option<Interval> {
        let t = self.interference.as_ref()?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::INFINITY);
        for d in t.distances(cb, gap, budget, skip) {
            lo = lo.min(d.lower);
            hi = hi.min(d.upper);
        }
        Some(if lo.is_finite() || hi.is_finite() {
            gough_core::iv(lo.min(hi), hi)
        } else {
            gough_core::iv(lo, f64::INFINITY)
        })
    }

    /// f64 interference slack `δ_ij − D_ij` at `p` (mm, 1-Lipschitz in `p`).
    fn pair_slack(&self, i: usize, j: usize, p: [f64; 3]) -> f64 {
        let (ai, aj) = (self.base_f[i], self.base_f[j]);
        let r = [0, 1, 2].map(|k| ai[k] - aj[k]);
        let d1 = [0, 1, 2].map(|k| p[k] + self.top_f[i][k] - ai[k]);
        let d2 = [0, 1, 2].map(|k| p[k] + self.top_f[j][k] - aj[k]);
        let (s, t) = crate::interference::closest_params(r, d1, d2);
        let v = [0, 1, 2].map(|k| r[k] + s * d1[k] - t * d2[k]);
        let dist = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        dist - 0.5 * (self.diameter[i].unwrap_or(0.0) + self.diameter[j].unwrap_or(0.0))
    }

    fn slack_of(&self, kind: LimitKind, p: [f64; 3]) -> f64 {
        match kind {
            LimitKind::Interference(i, j) => self.pair_slack(i, j, p),
            _ => self
                .joints
                .iter()
                .find(|j| j.kind == kind)
                .map_or(f64::INFINITY, |j| j.slack_f64(p)),
        }
    }

    /// f64 closest point of `{ slack = 0 }` of constraint `kind` to `c` (heuristic): Newton
    /// steps on the slack with a central-difference gradient, then tangential steps towards `c`.
    fn project(&self, kind: LimitKind, c: [f64; 3]) -> Option<[f64; 3]> {
        let f = |p: [f64; 3]| self.slack_of(kind, p);
        let scale = 1.0 + c.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let hstep = 1e-6 * scale;
        let grad = |p: [f64; 3]| {
            [0, 1, 2].map(|k| {
                let (mut a, mut b) = (p, p);
                a[k] += hstep;
                b[k] -= hstep;
                (f(a) - f(b)) / (2.0 * hstep)
            })
        };
        let mut q = c;
        for _ in 0..STEPS {
            let v = f(q);
            let g = grad(q);
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if !(g2 > 0.0 && v.is_finite()) {
                return None;
            }
            for k in 0..3 {
                q[k] -= v / g2 * g[k];
            }
            let g = grad(q);
            let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            if !(gn > 0.0) {
                return None;
            }
            let n = g.map(|x| x / gn);
            let d = [0, 1, 2].map(|k| c[k] - q[k]);
            let dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
            let step = [0, 1, 2].map(|k| d[k] - dn * n[k]);
            let sl = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
            for k in 0..3 {
                q[k] += 0.5 * step[k];
            }
            if sl < 1e-11 * scale {
                break;
            }
        }
        let v = f(q);
        let g = grad(q);
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if g2 > 0.0 {
            for k in 0..3 {
                q[k] -= v / g2 * g[k];
            }
        }
        q.iter().all(|x| x.is_finite()).then_some(q)
    }

    /// Thin boxes proved outside the limits, near the closest boundary points from `c` of the
    /// constraints that hold at `c` (within `reach` of `c`).
    #[must_use]
    pub fn witnesses_toward(&self, c: [f64; 3], reach: f64) -> Vec<IntervalBox> {
        let mut out = Vec::new();
        for (kind, s) in self.joint_slacks(c) {
            // The boundary is at least `s` away (beyond `reach`, no witness is needed).
            if !(s > 0.0) || s > reach {
                continue;
            }
            let Some(q) = self.project(kind, c) else {
                continue;
            };
            let d = [0, 1, 2].map(|k| q[k] - c[k]);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if !(len > 0.0) || len > reach * 1.5 + 1.0 {
                continue;
            }
            let u = d.map(|x| x / len);
            let scale = 1.0 + q.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let mut step = STEP_FROM * scale;
            while step < STEP_TO * scale {
                let y = [0, 1, 2].map(|k| q[k] + step * u[k]);
                let b = point_box(&y);
                if self.check(&b, false).outer {
                    out.push(b);
                    break;
                }
                step *= 8.0;
            }
        }
        out
    }

    /// The constraints whose f64 boundary distance from `c` is within `slack` of `r`, with the
    /// touching points.
    #[must_use]
    pub fn actives(&self, c: [f64; 3], r: f64, slack: f64) -> Vec<(LimitKind, [f64; 3])> {
        let mut out = Vec::new();
        if let Some(t) = &self.interference {
            let cb = point_box(&c);
            for d in t.distances(&cb, slack / 4.0, DISTANCE_BUDGET, r + 2.0 * slack) {
                if d.upper.is_finite() && (d.upper - r).abs() <= slack {
                    out.push((
                        LimitKind::Interference(d.legs.0, d.legs.1),
                        t.touching_point(d.legs, d.st, c),
                    ));
                }
            }
        }
        for (kind, s) in self.joint_slacks(c) {
            if !(s > 0.0) || s > r + slack {
                continue;
            }
            if let Some(q) = self.project(kind, c) {
                let d =
                    ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2)).sqrt();
                if (d - r).abs() <= slack {
                    out.push((kind, q));
                }
            }
        }
        out
    }

    /// The per-box test of a ball proof centred at `c`.
    #[must_use]
    pub fn free_test(&self, c: [f64; 3]) -> LimitsFreeTest<'_> {
        LimitsFreeTest { limits: self, c }
    }
}

/// [`FreeTest`] of `B(c, t) ∩ Z_j = ∅` for every limit `j` (see the module docs).
pub struct LimitsFreeTest<'a> {
    limits: &'a Limits,
    c: [f64; 3],
}

impl FreeTest for LimitsFreeTest<'_> {
    fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict {
        let chk = self.limits.check(b, false);
        if chk.outer {
            return if inside {
                BoxVerdict::Zero
            } else {
                BoxVerdict::Undecided
            };
        }
        if chk.open_pairs {
            return BoxVerdict::Undecided;
        }
        let p = [b.get(0), b.get(1), b.get(2)];
        if chk
            .open_joints
            .iter()
            .all(|&k| self.limits.joints[k].no_lagrange_point(&p, self.c))
        {
            BoxVerdict::Excluded
        } else {
            BoxVerdict::Undecided
        }
    }

    fn zero_near(&mut self, b: &IntervalBox) -> Option<IntervalBox> {
        let m = b.midpoint();
        let reach =
            ((m[0] - self.c[0]).powi(2) + (m[1] - self.c[1]).powi(2) + (m[2] - self.c[2]).powi(2))
                .sqrt();
        self.limits
            .witnesses_toward(self.c, reach + b.max_width())
            .into_iter()
            .next()
    }
}
