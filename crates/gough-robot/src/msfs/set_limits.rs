//! Pose limits (passive-joint limits, leg interference) in the certified MSFS over an
//! orientation set S.
//!
//! With `h_Q(c)` the signed distance from `c` to the positions that violate some limit at the
//! orientation Q (see [`super::limits`]), `B(c, r)` meets every limit at every Q of S iff
//! `r ≤ h_S(c) = min_{Q ∈ S} h_Q(c)`.
//! - **Upper bounds**: `h_S(c) ≤ h_{Q₀}(c)` for any Q₀ of S, enclosed at the thin rotation of
//!   Q₀ (over a box of centres, the enclosure over the box).
//! - **Lower bound at a point**: branch and bound over angle sub-boxes N of S. The limits
//!   built on the interval rotation `Q(N)` enclose `h_Q(c)` for every `Q ∈ N` (their apexes,
//!   axes and segment ends are intervals over N), so the least lower end over a cover of S
//!   bounds `h_S(c)`. Each node's thin midpoint also gives an upper bound.
//! - **Joint limits, second order.** A joint's distance is `φ(y(θ))` with `φ` the signed
//!   distance to the outside of a fixed cone (apex 0) and `y(θ) = c − a_i + Q(θ) b_i` (base
//!   joint, axis v) or `y(θ) = Q(θ)ᵀ(c − a_i) + b_i` (platform joint, axis u in the moving
//!   frame: rotations keep distances). For `α ≤ 90°` the cone is convex, so `φ` is concave
//!   (minus the signed distance to a convex set) and 1-Lipschitz. Over N,
//!   `y(θ) ∈ P + R`: P the parallelepiped `y(θ_m) + Σ_k d_k t_k`, `|t_k| ≤ h_k` (`d_k` the
//!   midpoint of the enclosure `D_k` of `∂y/∂θ_k` over N, `h_k` the half-widths), R the box
//!   `Σ_k (D_k − d_k)·[−h_k, h_k]`. Hence `φ(y(θ)) ≥ min_{vertices v of P} φ(v) − |R|`, a
//!   bound whose error is O(h²); it is intersected with the natural bound over Q(N).

use super::limits::{cone_distance, corners, LimitKind, Limits};
use crate::interference::InterferenceTest;
use crate::kin::{self, M3, V3};
use crate::orientation_set::{AngleBox, OrientationSet};
use crate::predicates::Workspace;
use crate::robot::Robot;
use gough_core::ball::point_box;
use gough_core::interval::sin_cos_deg;
use gough_core::{iv, point, Interval, IntervalBox, Verdict};
use std::collections::BinaryHeap;

/// Interference cells per pair in one angle node's bound.
const NODE_CELLS: u32 = 512;
/// Recent worst orientations kept as upper-bound candidates.
const RECENT: usize = 4;

/// An angle node of the lower-bound search.
struct Item {
    lb: f64,
    angles: AngleBox,
}
impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.lb == o.lb
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // Smallest bound first.
        o.lb.total_cmp(&self.lb)
    }
}

/// One joint limit in the form `φ(y(θ))` (see the module docs).
struct ConeLimit {
    leg: usize,
    /// Platform joint (`y = Qᵀ(c − a) + b`), else base joint (`y = c − a + Q b`).
    platform: bool,
    axis: V3<Interval>,
    axis_norm: Interval,
    sin_a: Interval,
    cos_a: Interval,
    /// `α ≤ 90°`: the cone is convex.
    convex: bool,
}

/// A proved upper bound of the limits' distance over the centres `cb` at one orientation
/// (`l`), limits proved farther than `skip` left out (+∞ when all are).
fn thin_upper(l: &Limits, cb: &IntervalBox, skip: f64) -> f64 {
    let mut u = f64::INFINITY;
    if let Some(d) = l.joint_distance(cb, skip) {
        u = u.min(d.sup());
    }
    if let Some(d) = l.interference_distance(cb, f64::INFINITY, 0, skip) {
        u = u.min(d.sup());
    }
    u
}

/// The lower end of `x` (−∞ when empty or NaN).
fn lower_end(x: Interval) -> f64 {
    if x.is_empty() || x.inf().is_nan() {
        f64::NEG_INFINITY
    } else {
        x.inf()
    }
}

/// `mᵀ v`.
fn rotate_t(m: &M3<Interval>, v: V3<Interval>) -> V3<Interval> {
    std::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2])
}

/// The enclosures of Q over an angle node N: over N, at its midpoint, its derivatives over N,
/// and the half-widths of N's angles.
struct NodeAngles {
    q: M3<Interval>,
    qm: M3<Interval>,
    dq: [M3<Interval>; 3],
    h: [f64; 3],
}

impl ConeLimit {
    /// A lower bound of the joint's distance over the node, for every `v = c − a`, `b` of the
    /// enclosures (the natural one over Q(N), and for a convex cone the second-order one of the
    /// module docs).
    fn node_lb(&self, f: &NodeAngles, v: V3<Interval>, b: V3<Interval>) -> f64 {
        let natural = lower_end(self.phi(&self.y(&f.q, v, b)));
        let mut best = natural;
        let open: Vec<usize> = (0..3).filter(|&k| f.h[k] > 0.0).collect();
        if self.convex && !open.is_empty() {
            let ym = self.y(&f.qm, v, b);
            let mut gen: Vec<V3<Interval>> = Vec::new();
            let mut rest = [point(0.0); 3];
            for &k in &open {
                let d = self.dy(&f.dq[k], v, b);
                let hk = iv(-f.h[k], f.h[k]);
                gen.push(std::array::from_fn(|r| point(d[r].mid()) * point(f.h[k])));
                for r in 0..3 {
                    rest[r] += (d[r] - point(d[r].mid())) * hk;
                }
            }
            let radius = kin::norm2(rest.map(|e| point(e.mag()))).sqrt().sup();
            let mut low = f64::INFINITY;
            for s in 0..(1usize << gen.len()) {
                let y: V3<Interval> = std::array::from_fn(|r| {
                    gen.iter().enumerate().fold(ym[r], |acc, (g, d)| {
                        if s >> g & 1 == 1 {
                            acc + d[r]
                        } else {
                            acc - d[r]
                        }
                    })
                });
                low = low.min(lower_end(self.phi(&y)));
            }
            let second = (point(low) - point(radius)).inf();
            if second > best {
                best = second;
            }
        }
        if best.is_nan() {
            f64::NEG_INFINITY
        } else {
            best
        }
    }

    /// `y` at the rotation enclosure `q` (`v = c − a`, `b`).
    fn y(&self, q: &M3<Interval>, v: V3<Interval>, b: V3<Interval>) -> V3<Interval> {
        if self.platform {
            let w = rotate_t(q, v);
            std::array::from_fn(|k| w[k] + b[k])
        } else {
            let w = kin::rotate(q, b);
            std::array::from_fn(|k| v[k] + w[k])
        }
    }

    /// `∂y/∂θ` for `∂Q/∂θ` enclosed by `dq`.
    fn dy(&self, dq: &M3<Interval>, v: V3<Interval>, b: V3<Interval>) -> V3<Interval> {
        if self.platform {
            rotate_t(dq, v)
        } else {
            kin::rotate(dq, b)
        }
    }

    fn phi(&self, y: &V3<Interval>) -> Interval {
        cone_distance(y, &self.axis, self.axis_norm, self.sin_a, self.cos_a)
    }
}

/// A bracket of `h_S(c)` at one centre.
#[derive(Clone, Copy, Debug)]
pub(super) struct LimitBracket {
    /// Proved `h_S(c) ≥ lo`.
    pub lo: f64,
    /// Proved `h_S(c) ≤ hi`.
    pub hi: f64,
    /// The angles of S where `hi` was proved.
    pub worst: [f64; 3],
}

/// The pose limits of a robot over an orientation set.
pub(super) struct SetLimits {
    robot: Robot,
    set: OrientationSet,
    /// Over the whole set (interval rotation).
    root: Limits,
    /// Thin orientations (angles) with their limits: the starts, then recent worst angles.
    thin: Vec<([f64; 3], Limits)>,
    fixed: usize,
    joints: Vec<ConeLimit>,
    /// Over the whole set, to tell whether any pair is checked.
    has_pairs: bool,
}

impl SetLimits {
    /// `None` when the robot has no pose limit.
    pub fn new(robot: &Robot, set: OrientationSet, starts: &[[f64; 3]]) -> Option<Self> {
        let root = Limits::new(&Workspace::new(robot, &set.enclose(&set.angles())))?;
        let mut thin: Vec<([f64; 3], Limits)> = Vec::new();
        for a in starts {
            if thin.iter().all(|(b, _)| b != a) {
                thin.push((*a, Self::at(robot, &set, *a)));
            }
        }
        let mut joints = Vec::new();
        for (i, leg) in robot.legs.iter().enumerate() {
            for (platform, limit) in [(false, leg.base_joint), (true, leg.platform_joint)] {
                let Some(j) = limit else { continue };
                let axis = j.axis.map(point);
                let (sin_a, cos_a) = sin_cos_deg(j.max_angle);
                joints.push(ConeLimit {
                    leg: i,
                    platform,
                    axis,
                    axis_norm: kin::norm2(axis).sqrt(),
                    sin_a,
                    cos_a,
                    convex: j.max_angle <= 90.0,
                });
            }
        }
        Some(Self {
            robot: robot.clone(),
            set,
            root,
            fixed: thin.len(),
            thin,
            joints,
            has_pairs: robot.has_interference_check(),
        })
    }

    /// A proved lower bound, over every Q of the angle box `a`, of the joint limits' distance
    /// at `c` (+∞ without joint limits).
    ///
    /// For a family, a joint's bound is first taken over the interval `a_i`, `b_i`; when it is
    /// below `target` and the cone is convex, also as the least bound of the vertex members
    /// (`y` is affine in `(a, b)` and `φ` concave, so over `A_i × B_i` it is least at a vertex
    /// pair), and the larger is kept.
    fn joints_lb(&self, c: [f64; 3], a: &AngleBox, target: f64) -> f64 {
        if self.joints.is_empty() {
            return f64::INFINITY;
        }
        let f = NodeAngles {
            q: self.set.enclose_q(a),
            qm: self.set.at_q(OrientationSet::mid(a)),
            dq: self.set.enclose_derivatives(a),
            h: std::array::from_fn(|k| {
                (iv(a[k][0], a[k][1]) - point(OrientationSet::mid(a)[k])).mag()
            }),
        };
        let cv = c.map(point);
        let mut lb = f64::INFINITY;
        for j in &self.joints {
            let leg = &self.robot.legs[j.leg];
            let v: V3<Interval> = std::array::from_fn(|k| cv[k] - leg.base_iv(k));
            let b: V3<Interval> = std::array::from_fn(|k| leg.platform_iv(k));
            let mut best = j.node_lb(&f, v, b);
            if !leg.is_exact() && j.convex && best < target {
                let bd = leg.bounds();
                let mut low = f64::INFINITY;
                for alpha in corners(&bd.base) {
                    let v: V3<Interval> = std::array::from_fn(|k| cv[k] - point(alpha[k]));
                    for beta in corners(&bd.platform) {
                        low = low.min(j.node_lb(&f, v, beta.map(point)));
                        if low <= best {
                            break;
                        }
                    }
                    if low <= best {
                        break;
                    }
                }
                best = best.max(low);
            }
            lb = lb.min(best);
        }
        lb
    }

    fn at(robot: &Robot, set: &OrientationSet, a: [f64; 3]) -> Limits {
        Limits::new(&Workspace::new(robot, &set.at(a))).expect("the robot has limits")
    }

    /// Some orientation of S violates a limit at every centre of `cb`.
    pub fn outer(&self, cb: &IntervalBox) -> bool {
        self.thin.iter().any(|(_, l)| l.test(cb) == Verdict::Outer)
    }

    /// A proved lower bound of `h_S` over the centres `cb` (over the whole set at once).
    pub fn lower_box(&self, cb: &IntervalBox) -> f64 {
        let mut v = f64::INFINITY;
        if let Some(d) = self.root.joint_distance(cb, f64::NEG_INFINITY) {
            v = v.min(lower_end(d));
        }
        // Skipping every pair: the segment-distance lower bound only.
        if let Some(d) = self
            .root
            .interference_distance(cb, f64::INFINITY, 0, f64::NEG_INFINITY)
        {
            v = v.min(lower_end(d));
        }
        v
    }

    /// A proved upper bound of `h_S` over the centres `cb` (+∞ or anything above `skip` when
    /// every limit is proved farther than `skip`), and the angles that gave it (an interference
    /// upper bound is its value at one f64 choice of the segment parameters).
    pub fn upper(&self, cb: &IntervalBox, skip: f64) -> (f64, [f64; 3]) {
        let mut best = (f64::INFINITY, self.thin[0].0);
        for (a, l) in &self.thin {
            let u = thin_upper(l, cb, skip);
            if u < best.0 {
                best = (u, *a);
            }
        }
        best
    }

    /// Keeps `a` among the upper-bound candidates.
    pub fn remember(&mut self, a: [f64; 3]) {
        if self.thin.iter().any(|(b, _)| *b == a) {
            return;
        }
        if self.thin.len() >= self.fixed + RECENT {
            self.thin.remove(self.fixed);
        }
        self.thin.push((a, Self::at(&self.robot, &self.set, a)));
    }

    /// Splitting weight of angle k of `a` (a tilt-and-torsion azimuth counts by its tilt).
    fn weight(&self, a: &AngleBox, k: usize) -> f64 {
        let w = a[k][1] - a[k][0];
        match (&self.set, k) {
            (OrientationSet::TiltTorsion { .. }, 0) => w * a[1][1].min(90.0).to_radians().sin(),
            _ => w,
        }
    }

    /// A bracket of `h_S(c)`: branch and bound over the angles until every node is proved
    /// above `target`, or the bracket is narrower than `gap`, or `max_nodes` are evaluated
    /// (the caller may [`SetLimits::remember`] its `worst` angles).
    pub fn bracket(&self, c: [f64; 3], target: f64, gap: f64, max_nodes: u32) -> LimitBracket {
        let cb = point_box(&c);
        let (mut hi, mut worst) = self.upper(&cb, target);
        let node_lb = |a: &AngleBox| -> f64 {
            let mut v = self.joints_lb(c, a, target);
            if self.has_pairs && v > f64::NEG_INFINITY {
                let q = self.set.enclose_q(a);
                if let Some(t) = InterferenceTest::new(&self.robot, &q) {
                    for d in t.distances(&cb, gap, NODE_CELLS, target) {
                        v = v.min(if d.lower.is_nan() {
                            f64::NEG_INFINITY
                        } else {
                            d.lower
                        });
                    }
                }
            }
            if v.is_nan() {
                f64::NEG_INFINITY
            } else {
                v
            }
        };
        let root = self.set.angles();
        let mut heap = BinaryHeap::new();
        heap.push(Item {
            lb: node_lb(&root),
            angles: root,
        });
        let mut evals = 1u32;
        let lo = loop {
            let Some(it) = heap.pop() else {
                break f64::INFINITY;
            };
            if it.lb >= target || it.lb >= hi - gap || evals >= max_nodes {
                break it.lb;
            }
            let k = (0..3)
                .max_by(|&x, &y| {
                    self.weight(&it.angles, x)
                        .total_cmp(&self.weight(&it.angles, y))
                })
                .unwrap_or(0);
            let [a0, a1] = it.angles[k];
            let m = a0 + 0.5 * (a1 - a0);
            if a0 >= m || m >= a1 {
                break it.lb;
            }
            for half in [[a0, m], [m, a1]] {
                let mut a = it.angles;
                a[k] = half;
                // The parent's bound holds on the child too.
                let lb = node_lb(&a).max(it.lb);
                evals += 1;
                let mid = OrientationSet::mid(&a);
                let u = thin_upper(&Self::at(&self.robot, &self.set, mid), &cb, target);
                if u < hi {
                    (hi, worst) = (u, mid);
                }
                heap.push(Item { lb, angles: a });
            }
        };
        LimitBracket {
            lo: lo.min(hi),
            hi,
            worst,
        }
    }

    /// The limits within `slack` of `r` at `c`, with touching points and the angles of S
    /// where they touch (`worst` first, then the other candidates; one entry per limit).
    pub fn actives(
        &self,
        c: [f64; 3],
        r: f64,
        slack: f64,
        worst: [f64; 3],
    ) -> Vec<(LimitKind, [f64; 3], [f64; 3])> {
        let mut out: Vec<(LimitKind, [f64; 3], [f64; 3])> = Vec::new();
        let first = Self::at(&self.robot, &self.set, worst);
        let cands = std::iter::once((worst, &first)).chain(self.thin.iter().map(|(a, l)| (*a, l)));
        for (a, l) in cands {
            for (kind, p) in l.actives(c, r, slack) {
                if out.iter().all(|(k, _, _)| *k != kind) {
                    out.push((kind, p, a));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gough_test_support::Rng;

    /// f64 signed distance from `l` to the outside of the cone (axis `v`, half-angle α°).
    fn cone_f64(l: [f64; 3], v: [f64; 3], alpha: f64) -> f64 {
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let th = ((l[0] * v[0] + l[1] * v[1] + l[2] * v[2]) / (n * vn))
            .clamp(-1.0, 1.0)
            .acos();
        let gap = alpha.to_radians() - th;
        if gap.abs() <= std::f64::consts::FRAC_PI_2 {
            n * gap.sin()
        } else {
            n * gap.signum()
        }
    }

    fn mul(q: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2])
    }

    /// f64 minimum over the robot's joint limits at `c` and the rotation `q`.
    fn joints_f64(r: &Robot, q: [[f64; 3]; 3], c: [f64; 3]) -> f64 {
        let mut m = f64::INFINITY;
        for leg in &r.legs {
            let u = mul(q, leg.platform);
            let l: [f64; 3] = std::array::from_fn(|k| c[k] + u[k] - leg.base[k]);
            if let Some(j) = leg.base_joint {
                m = m.min(cone_f64(l, j.axis, j.max_angle));
            }
            if let Some(j) = leg.platform_joint {
                m = m.min(cone_f64(l, mul(q, j.axis), j.max_angle));
            }
        }
        m
    }

    /// A random sub-box of the angle box `b` (often a small one).
    fn sub_box(rng: &mut Rng, b: &AngleBox) -> AngleBox {
        std::array::from_fn(|k| {
            let (x, y) = (rng.range(b[k][0], b[k][1]), rng.range(b[k][0], b[k][1]));
            let w = rng.range(0.0, 1.0).powi(3);
            [x.min(y), x.min(y) + w * (x.max(y) - x.min(y))]
        })
    }

    #[test]
    fn node_bounds_lie_below_sampled_joint_distances() {
        let text = include_str!("../../../../robots/table4-joints.toml");
        let mut rng = Rng::new(5);
        for alpha in ["12", "40", "120"] {
            let robot = Robot::from_toml_str(
                &text.replace("max_angle = 20", &format!("max_angle = {alpha}")),
            )
            .unwrap();
            for set in [
                OrientationSet::euler_range([-6.0, 4.0], [-3.0, 5.0], [-10.0, 10.0]).unwrap(),
                OrientationSet::tilt_torsion(8.0, [0.0, 20.0]).unwrap(),
            ] {
                let b = set.angles();
                let lim = SetLimits::new(&robot, set, &[OrientationSet::mid(&b)]).unwrap();
                for _ in 0..200 {
                    let c = [
                        rng.range(-60.0, 60.0),
                        rng.range(-60.0, 60.0),
                        rng.range(420.0, 560.0),
                    ];
                    let n = sub_box(&mut rng, &b);
                    let lb = lim.joints_lb(c, &n, f64::INFINITY);
                    for _ in 0..20 {
                        let a: [f64; 3] = std::array::from_fn(|k| rng.range(n[k][0], n[k][1]));
                        let v = joints_f64(&robot, set.matrix_f64(a), c);
                        assert!(
                            lb <= v + 1e-9,
                            "{alpha}: {lb} > {v} at {a:?} in {n:?}, c {c:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn node_bounds_of_a_family_lie_below_every_members_joint_distances() {
        let text = include_str!("../../../../robots/table4-joints.toml");
        let mut rng = Rng::new(8);
        for alpha in ["12", "120"] {
            let text = text.replace("max_angle = 20", &format!("max_angle = {alpha}"));
            let fam = Robot::from_toml_str(&format!(
                "{text}\n[tolerance]\nbase = 0.5\nplatform = 0.5\n"
            ))
            .unwrap();
            assert!(fam.is_family());
            let set = OrientationSet::euler_range([-3.0, 3.0], [-2.0, 4.0], [-5.0, 5.0]).unwrap();
            let b = set.angles();
            let lim = SetLimits::new(&fam, set, &[OrientationSet::mid(&b)]).unwrap();
            for _ in 0..100 {
                let c = [
                    rng.range(-60.0, 60.0),
                    rng.range(-60.0, 60.0),
                    rng.range(420.0, 560.0),
                ];
                let n = sub_box(&mut rng, &b);
                // Interval members only (target −∞), and with the vertex members (target +∞).
                let (coarse, fine) = (
                    lim.joints_lb(c, &n, f64::NEG_INFINITY),
                    lim.joints_lb(c, &n, f64::INFINITY),
                );
                assert!(coarse <= fine);
                for _ in 0..20 {
                    let mut m = fam.nominal();
                    for (leg, l) in m.legs.iter_mut().zip(&fam.legs) {
                        let bd = l.bounds();
                        let mut pick = |[lo, hi]: [f64; 2]| match rng.next_u64() % 3 {
                            0 => lo,
                            1 => hi,
                            _ => rng.range(lo, hi).clamp(lo, hi),
                        };
                        leg.base = bd.base.map(&mut pick);
                        leg.platform = bd.platform.map(&mut pick);
                    }
                    let a: [f64; 3] = std::array::from_fn(|k| rng.range(n[k][0], n[k][1]));
                    let v = joints_f64(&m, set.matrix_f64(a), c);
                    assert!(fine <= v + 1e-9, "{alpha}: {fine} > {v} at {a:?} in {n:?}");
                }
            }
        }
    }

    #[test]
    fn the_cone_distance_is_negative_far_outside() {
        let v = [0.0, 0.0, 1.0].map(point);
        let (s, c) = sin_cos_deg(20.0);
        let n = point(1.0);
        let d = |l: [f64; 3]| cone_distance(&l.map(point), &v, n, s, c);
        // Straight down: the apex is nearest.
        let down = d([0.0, 0.0, -1.0]);
        assert!(
            down.inf() <= -1.0 && down.sup() >= -1.0 && down.sup() < 0.0,
            "{down:?}"
        );
        // 30° off the axis: 10° outside.
        let out = d([0.5, 0.0, 3f64.sqrt() / 2.0]);
        let e = -(10f64.to_radians().sin());
        assert!(
            out.inf() <= e && e <= out.sup() && out.sup() < 0.0,
            "{out:?}"
        );
        let inside = d([0.0, 0.0, 2.0]);
        let e = 2.0 * 20f64.to_radians().sin();
        assert!(inside.inf() <= e && e <= inside.sup(), "{inside:?}");
    }
}
