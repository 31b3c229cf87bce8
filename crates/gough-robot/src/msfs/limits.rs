//! The pose limits beyond the strokes in the certified MSFS: passive-joint limits and leg
//! interference, each through its distance from a centre (so they join the strokes' closed
//! form; no ball proof is needed).
//!
//! **Joint limits.** The infeasible set of a limit is the outside of the cone
//! `{ x : angle(x − C, v) ≤ α }` (apex `C = a_i − Q b_i`, axis `v`). From `c` inside it, with
//! `l = c − C` at angle `θ` from `v`, the nearest infeasible point is on the cone's surface in
//! the plane of `v` and `l`, at distance `|l| sin(α − θ)`, or the apex when `α − θ > 90°`:
//! `d_j(c) = |l| sin(min(α − θ, 90°))`, signed: outside the cone it is `−|l| sin(θ − α)`, or
//! `−|l|` when `θ − α > 90°` (the apex is nearest). It is enclosed in
//! intervals (`sin(α − θ) = sin α cos θ − cos α sin θ`, `cos θ = l·v / (|l| |v|)`,
//! `sin θ = √(1 − cos²θ)`, the cases `|α − θ| > 90°` told by the sign of `cos(α − θ)` and
//! apart by the sign of `sin(α − θ)`) over every
//! centre of a box, every member of a family and the interval Q: the lower end bounds every
//! member's distance from below, the upper end from above.
//!
//! **Interference.** The signed distance to a pair's interference set is a minimum over the two
//! segment parameters, bounded from both sides by a certified 2-D branch and bound
//! ([`crate::interference::PairDistance`]).

use crate::interference::InterferenceTest;
use crate::kin::{self, V3};
use crate::predicates::Workspace;
use crate::robot::JointLimit;
use gough_core::ball::point_box;
use gough_core::{point, Interval, IntervalBox, Verdict};

/// Cells of one interference distance bound at a point, and over a box of centres (0: the
/// upper bound at one point of the parameters and the segment-distance lower bound).
pub(super) const DISTANCE_BUDGET: u32 = 4000;
pub(super) const BOX_DISTANCE_BUDGET: u32 = 0;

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

/// One joint limit: `angle(p − C, v) ≤ α`.
#[derive(Clone, Debug)]
struct Joint {
    kind: LimitKind,
    center: V3<Interval>,
    /// For a family and `α ≤ 90°`: the apexes `a − Q b` of the members at the corners of the
    /// boxes of `a` and `b` (the robust distance is their minimum: see [`Joint::distance`]).
    corners: Vec<V3<Interval>>,
    axis: V3<Interval>,
    /// `|v|`.
    axis_norm: Interval,
    /// `sin α`, `cos α`.
    sin_a: Interval,
    cos_a: Interval,
    /// f64 copies (touching points).
    center_f: [f64; 3],
    axis_f: [f64; 3],
    alpha_f: f64,
}

impl Joint {
    fn new(
        kind: LimitKind,
        center: V3<Interval>,
        corners: Vec<V3<Interval>>,
        axis: V3<Interval>,
        max_angle: f64,
    ) -> Self {
        let (sin_a, cos_a) = crate::joints::limit_sin_cos(max_angle);
        Self {
            kind,
            center,
            corners: if max_angle <= 90.0 {
                corners
            } else {
                Vec::new()
            },
            axis,
            axis_norm: kin::norm2(axis).sqrt(),
            sin_a,
            cos_a,
            center_f: center.map(|v| v.mid()),
            axis_f: axis.map(|v| v.mid()),
            alpha_f: max_angle.to_radians(),
        }
    }

    /// Enclosure of the signed distance `d_j` over the centres `p` (see the module docs);
    /// `(−∞, +∞)` where `|l|` may vanish. `d_j` is 1-Lipschitz in the centre and in the apex
    /// (moving the apex moves the cone rigidly), so it also lies within `r_p + r_C` of its
    /// value at the midpoints (`r`: half-diagonals); both enclosures are intersected.
    ///
    /// For a family with `α ≤ 90°` the cone is convex, and `x ↦ dist(x, outside of the cone)`
    /// is concave on it (an infimum of distances to supporting half-spaces, affine there): its
    /// minimum over the members' apexes `a − Q b`, a zonotope, the convex hull of the corner
    /// apexes, is at a corner. The robust distance is then the minimum over [`Joint::corners`],
    /// each enclosed as above (Lipschitz in the centre only).
    fn distance(&self, p: &V3<Interval>, skip: f64) -> Interval {
        let cheap = self.distance_at(p, &self.center);
        if self.corners.is_empty() || cheap.inf() >= skip {
            return cheap;
        }
        // Both contain the robust distance.
        self.corners
            .iter()
            .map(|c| self.distance_at(p, c))
            .reduce(|a, b| a.min(b))
            .expect("corners")
            .intersection(cheap)
    }

    /// [`Joint::distance`] for the apexes `center` (an enclosure).
    fn distance_at(&self, p: &V3<Interval>, center: &V3<Interval>) -> Interval {
        let natural = self.distance_natural(p, center);
        let mid = |v: &V3<Interval>| v.map(|x| point(x.mid()));
        let rad = |v: &V3<Interval>| {
            v.iter()
                .map(|x| {
                    (point(x.sup()) - point(x.mid()))
                        .max(point(x.mid()) - point(x.inf()))
                        .sqr()
                })
                .fold(point(0.0), |a, b| a + b)
                .sqrt()
        };
        let r = (rad(p) + rad(center)).sup();
        if r == 0.0 {
            return natural;
        }
        let lip = self.distance_natural(&mid(p), &mid(center)) + gough_core::iv(-r, r);
        let both = natural.intersection(lip);
        if both.is_empty() {
            natural
        } else {
            both
        }
    }

    /// The natural interval extension of `d_j` over centres `p` and apexes `center`.
    fn distance_natural(&self, p: &V3<Interval>, center: &V3<Interval>) -> Interval {
        let l: V3<Interval> = std::array::from_fn(|k| p[k] - center[k]);
        cone_distance(&l, &self.axis, self.axis_norm, self.sin_a, self.cos_a)
    }

    /// f64 point of the cone's surface nearest to `c` (inside the cone; touching points).
    fn touching(&self, c: [f64; 3]) -> [f64; 3] {
        let l = [0, 1, 2].map(|k| c[k] - self.center_f[k]);
        let vn = (self.axis_f.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let v = self.axis_f.map(|x| x / vn);
        let along = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
        let perp = [0, 1, 2].map(|k| l[k] - along * v[k]);
        let pn = (perp.iter().map(|x| x * x).sum::<f64>()).sqrt();
        if !(pn > 0.0) {
            return c;
        }
        let w = perp.map(|x| x / pn);
        let (s, co) = self.alpha_f.sin_cos();
        let d = [0, 1, 2].map(|k| co * v[k] + s * w[k]);
        let t = (l[0] * d[0] + l[1] * d[1] + l[2] * d[2]).max(0.0);
        [0, 1, 2].map(|k| self.center_f[k] + t * d[k])
    }
}

/// The natural interval extension of the signed distance from `l` (relative to the apex) to
/// the outside of the cone of axis `axis` (`|axis|` = `axis_norm`) and half-angle α
/// (`sin α`, `cos α`): `|l| sin(α − θ)`, θ = angle(l, axis), while `|α − θ| ≤ 90°`, else
/// `±|l|` (the apex is nearest; negative outside); `(−∞, +∞)` where `|l|` may vanish.
pub(super) fn cone_distance(
    l: &V3<Interval>,
    axis: &V3<Interval>,
    axis_norm: Interval,
    sin_a: Interval,
    cos_a: Interval,
) -> Interval {
    let n = kin::norm2(*l).sqrt();
    if !(n.inf() > 0.0) {
        return Interval::ENTIRE;
    }
    let dot = l[0] * axis[0] + l[1] * axis[1] + l[2] * axis[2];
    let cos = (dot / (n * axis_norm)).intersection(gough_core::iv(-1.0, 1.0));
    if cos.is_empty() {
        return Interval::ENTIRE;
    }
    // θ ∈ [0, π]: sin θ = sqrt(1 − cos²θ) ≥ 0.
    let sin = (point(1.0) - cos.sqr()).max(point(0.0)).sqrt();
    let sin_gap = sin_a * cos - cos_a * sin;
    let cos_gap = cos_a * cos + sin_a * sin;
    // |α − θ| > 90°: the apex is nearest, from inside (α − θ > 90°, sin > 0) or from outside
    // (α − θ < −90°, sin < 0).
    let apex = if sin_gap.inf() > 0.0 {
        n
    } else if sin_gap.sup() < 0.0 {
        -n
    } else {
        (-n).convex_hull(n)
    };
    if cos_gap.inf() >= 0.0 {
        // |α − θ| ≤ 90°.
        n * sin_gap
    } else if cos_gap.sup() < 0.0 {
        apex
    } else {
        (n * sin_gap).convex_hull(apex)
    }
}

/// The distinct corners of a box given by its `[lo, hi]` per coordinate (a thin coordinate
/// once).
pub(super) fn corners(r: &[[f64; 2]; 3]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]];
    for (k, [lo, hi]) in r.iter().enumerate() {
        let ends: &[f64] = if lo == hi { &[*lo] } else { &[*lo, *hi] };
        out = out
            .iter()
            .flat_map(|p| {
                ends.iter().map(move |&e| {
                    let mut p = *p;
                    p[k] = e;
                    p
                })
            })
            .collect();
    }
    out
}

/// The corners of a leg's boxes of `a` and `b` (thin coordinates once), as apexes `a − Q b`.
fn apex_corners(leg: &crate::robot::Leg, q: &crate::kin::M3<Interval>) -> Vec<V3<Interval>> {
    let b = leg.bounds();
    let mut out = Vec::new();
    for a in corners(&b.base) {
        for pb in corners(&b.platform) {
            let u = kin::rotate(q, pb.map(point));
            out.push([0, 1, 2].map(|k| point(a[k]) - u[k]));
        }
    }
    out
}

/// The pose limits of a robot at one orientation.
#[derive(Clone, Debug)]
pub struct Limits {
    joints: Vec<Joint>,
    interference: Option<InterferenceTest>,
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
            let corners = if leg.is_exact() {
                Vec::new()
            } else {
                apex_corners(leg, &ws.q)
            };
            if let Some(JointLimit { axis, max_angle }) = leg.base_joint {
                joints.push(Joint::new(
                    LimitKind::BaseJoint(i),
                    *c,
                    corners.clone(),
                    exact(axis),
                    max_angle,
                ));
            }
            if let Some(JointLimit { axis, max_angle }) = leg.platform_joint {
                joints.push(Joint::new(
                    LimitKind::PlatformJoint(i),
                    *c,
                    corners,
                    kin::rotate(&ws.q, exact(axis)),
                    max_angle,
                ));
            }
        }
        Some(Self {
            joints,
            interference: InterferenceTest::new(robot, &ws.q),
        })
    }

    /// Some limit is violated at every centre of the box (for every member): Outer.
    #[must_use]
    pub fn test(&self, b: &IntervalBox) -> Verdict {
        let p = [b.get(0), b.get(1), b.get(2)];
        if self.joints.iter().any(|j| j.distance(&p, 0.0).sup() < 0.0) {
            return Verdict::Outer;
        }
        if let Some(t) = &self.interference {
            if t.pair_bounds(b).iter().any(|pb| pb.upper < pb.reach.inf()) {
                return Verdict::Outer;
            }
        }
        Verdict::Boundary
    }

    /// Certified enclosure of `min_j d_j(c)` over the centres `cb` (`None`: no joint limit);
    /// limits proved farther than `skip` are not refined.
    #[must_use]
    pub fn joint_distance(&self, cb: &IntervalBox, skip: f64) -> Option<Interval> {
        let p = [cb.get(0), cb.get(1), cb.get(2)];
        self.joints
            .iter()
            .map(|j| j.distance(&p, skip))
            .reduce(|a, b| a.min(b))
    }

    /// Certified enclosure of `min_ij dist(c, Z_ij)` (signed) over the centres `cb`, refined
    /// to `gap` with at most `budget` cells per pair (see
    /// [`crate::interference::PairDistance`]); pairs proved farther than `skip` count as
    /// `[skip, +∞]`. `None`: no pair is checked.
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

    /// `g` (the radius enclosure of the strokes over the centres `cb`) met with the joint and
    /// interference distances (those refined to `gap` within `budget` cells per pair; limits
    /// proved farther than `g`'s upper end are not refined).
    #[must_use]
    pub fn distances(&self, cb: &IntervalBox, g: Interval, gap: f64, budget: u32) -> Interval {
        let mut g = g;
        if let Some(d) = self.joint_distance(cb, g.sup()) {
            g = g.min(d);
        }
        if let Some(d) = self.interference_distance(cb, gap, budget, g.sup()) {
            g = g.min(d);
        }
        g
    }

    /// The limits whose distance from `c` is within `slack` of `r`, with the touching points.
    #[must_use]
    pub fn actives(&self, c: [f64; 3], r: f64, slack: f64) -> Vec<(LimitKind, [f64; 3])> {
        let mut out = Vec::new();
        let cb = point_box(&c);
        if let Some(t) = &self.interference {
            for d in t.distances(&cb, slack / 4.0, DISTANCE_BUDGET, r + 2.0 * slack) {
                if d.upper.is_finite() && (d.upper - r).abs() <= slack {
                    out.push((
                        LimitKind::Interference(d.legs.0, d.legs.1),
                        t.touching_point(d.legs, d.st, c),
                    ));
                }
            }
        }
        let p = [cb.get(0), cb.get(1), cb.get(2)];
        for j in &self.joints {
            let d = j.distance(&p, f64::INFINITY);
            if (d.mid() - r).abs() <= slack {
                out.push((j.kind, j.touching(c)));
            }
        }
        out
    }
}
