//! Passive-joint limits as workspace constraints: a certified test and separators.
//!
//! With `l_i = p + Q b_i − a_i` the leg vector, a base joint limit (axis `u`, fixed frame,
//! angle `α`) is `angle(l_i, u) ≤ α`, a platform joint limit (axis `w`, moving frame) is
//! `angle(l_i, Q w) ≤ α`. Both read `l·v ≥ cos α |v| |l|` for an axis vector `v` (`l = 0` is
//! admitted): a cone with apex `c_i = a_i − Q b_i` (the shell centre), axis `v` and
//! `k = cos α |v|`, one [`SepCone`] per limit (the sign of `cos α` is kept, so `α ≥ 90°` needs
//! no special case).
//!
//! **Soundness.** Over a position box, `l = p − c` with `c` the interval shell centre of
//! [`Workspace`](crate::predicates::Workspace) (interval Q and, for a family, interval `a_i`,
//! `b_i`), and `v` is `u` or the interval `Q w`: every enclosure contains the value of every
//! point of the box, every member of the family and the true rotation. `k` is enclosed as
//! `cos α · √|u|²` or `cos α · √|w|²` (certified cosine, outward rounding; `|Q w| = |w|` for the
//! true rotation). [`SepCone`] then decides a box (Inner: `inf(l·v) ≥ sup(k |l|)`, Outer:
//! `sup(l·v) < inf(k |l|)`, enclosures rounded outward) and otherwise contracts it with a
//! forward–backward pass: `x_out` to the points that may satisfy the limit for some member,
//! `x_in` to those that may violate it, so `[x] \ [x_in]` satisfies the limit and
//! `[x] \ [x_out]` violates it, for every member. The limits of a robot form a [`Test`]
//! ([`JointTest`], the plain method) and a list of separators ([`JointTest::separators`])
//! that the workspace separator intersects with the six shell separators.

use crate::kin::{self, M3, V3};
use crate::robot::{JointLimit, Robot};
use gough_core::interval::sin_cos_deg;
use gough_core::{point, Interval, IntervalBox, SepCone, Test, Verdict};
use std::cell::RefCell;

/// Limit angles whose enclosures a thread keeps.
const LIMIT_ANGLES: usize = 16;

thread_local! {
    static LIMIT_SIN_COS: RefCell<Vec<(u64, (Interval, Interval))>> = const { RefCell::new(Vec::new()) };
}

/// [`sin_cos_deg`] of a joint's limit angle, kept per thread (a robot has a few such angles,
/// and the joint tests are built for every orientation they are evaluated at).
pub(crate) fn limit_sin_cos(deg: f64) -> (Interval, Interval) {
    LIMIT_SIN_COS.with(|c| {
        let mut c = c.borrow_mut();
        let key = deg.to_bits();
        if let Some((_, v)) = c.iter().find(|(k, _)| *k == key) {
            return *v;
        }
        let v = sin_cos_deg(deg);
        if c.len() >= LIMIT_ANGLES {
            c.clear();
        }
        c.push((key, v));
        v
    })
}

/// `k = cos α |axis|` of a limit `l·v ≥ k |l|`.
fn limit_k(axis: [f64; 3], max_angle: f64) -> Interval {
    let (_, c) = limit_sin_cos(max_angle);
    c * kin::norm2(axis.map(point)).sqrt()
}

/// The cone separator of one limit `l·v ≥ cos α |v| |l|`, `l = p − centre`, `|v| = |axis0|`.
fn cone(center: V3<Interval>, axis: V3<Interval>, axis0: [f64; 3], max_angle: f64) -> SepCone {
    SepCone::new([0, 1, 2], center, axis, limit_k(axis0, max_angle))
}

/// The joint limits of a robot at an (interval) orientation: Inner when every limit holds on
/// the whole box, Outer when one is violated on the whole box.
#[derive(Clone, Debug)]
pub struct JointTest {
    constraints: Vec<SepCone>,
    /// Per constraint: the leg (0-based) and whether it is the platform joint.
    labels: Vec<(usize, bool)>,
}

impl JointTest {
    /// The test of `robot`'s limits at `q`, with the shell centres `a_i − Q b_i`; `None` when
    /// the robot has no joint limit.
    #[must_use]
    pub fn new(robot: &Robot, q: &M3<Interval>, centers: &[V3<Interval>; 6]) -> Option<Self> {
        let exact = |v: [f64; 3]| v.map(point);
        let mut constraints = Vec::new();
        let mut labels = Vec::new();
        for (i, (leg, c)) in robot.legs.iter().zip(centers).enumerate() {
            if let Some(JointLimit { axis, max_angle }) = leg.base_joint {
                constraints.push(cone(*c, exact(axis), axis, max_angle));
                labels.push((i, false));
            }
            if let Some(JointLimit { axis, max_angle }) = leg.platform_joint {
                constraints.push(cone(*c, kin::rotate(q, exact(axis)), axis, max_angle));
                labels.push((i, true));
            }
        }
        (!constraints.is_empty()).then_some(Self {
            constraints,
            labels,
        })
    }

    /// One separator per limit (base and platform limits of each leg, in leg order).
    #[must_use]
    pub fn separators(&self) -> &[SepCone] {
        &self.constraints
    }

    /// The verdict of each limit on `x`, with its leg (0-based) and whether it is the platform
    /// joint (same order as [`JointTest::separators`]).
    #[must_use]
    pub fn verdicts(&self, x: &IntervalBox) -> Vec<(usize, bool, Verdict)> {
        self.constraints
            .iter()
            .zip(&self.labels)
            .map(|(c, &(leg, platform))| (leg, platform, c.test(x)))
            .collect()
    }
}

impl Test for JointTest {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let mut inner = true;
        for c in &self.constraints {
            match c.test(x) {
                Verdict::Outer => return Verdict::Outer,
                Verdict::Boundary => inner = false,
                Verdict::Inner => {}
            }
        }
        if inner {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

/// One limit over N: apex and axis at θ_m and over N, and their derivatives in the angles.
#[derive(Clone, Debug)]
struct ConeOverSet {
    mid_apex: V3<Interval>,
    apex: V3<Interval>,
    mid_axis: V3<Interval>,
    axis: V3<Interval>,
    /// `∂_k l = (∂_k Q) b_i` over N (l = p − apex).
    dl: [V3<Interval>; 3],
    /// `∂_k v = (∂_k Q) w` over N (zero for a base axis).
    dv: [V3<Interval>; 3],
    k: Interval,
}

/// The joint limits of a robot over a sub-box N of an orientation set (angles θ, midpoint
/// θ_m), in mean-value form in the angles: the limit is `g = l·v − k|l| ≥ 0`, and for p ∈ x
/// and θ ∈ N, `g(p, θ) ∈ g(x, θ_m) + Σ_k ∂_k g(x, N)·(Θ_k − θ_m,k)` with
/// `∂_k g = ∂_k l·v + l·∂_k v − k (l·∂_k l)/|l|`. The excess over the least value on N is
/// second order in N's width (the interval rotation over N is first order).
#[derive(Clone, Debug)]
pub struct JointsOverSet {
    cones: Vec<ConeOverSet>,
    offsets: [Interval; 3],
}

impl JointsOverSet {
    /// `q_mid` ∋ Q(θ_m), `q` ⊇ Q(N), `dq[k]` ⊇ ∂Q/∂θ_k over N (per unit of `offsets`),
    /// `mid_centers`, `centers` the shell centres `a_i − Q b_i` at θ_m and over N, `offsets`
    /// ⊇ Θ − θ_m. `None` without joint limits.
    #[must_use]
    pub fn new(
        robot: &Robot,
        q_mid: &M3<Interval>,
        q: &M3<Interval>,
        dq: &[M3<Interval>; 3],
        mid_centers: &[V3<Interval>; 6],
        centers: &[V3<Interval>; 6],
        offsets: [Interval; 3],
    ) -> Option<Self> {
        let zero = [point(0.0); 3];
        let mut cones = Vec::new();
        for (i, leg) in robot.legs.iter().enumerate() {
            let b = kin::platform::<Interval>(leg);
            let dl = dq.map(|d| kin::rotate(&d, b));
            let limits = [(leg.base_joint, false), (leg.platform_joint, true)];
            for (limit, platform) in limits {
                let Some(JointLimit { axis, max_angle }) = limit else {
                    continue;
                };
                let w = axis.map(point);
                let k = limit_k(axis, max_angle);
                let (mid_axis, ax, dv) = if platform {
                    (
                        kin::rotate(q_mid, w),
                        kin::rotate(q, w),
                        dq.map(|d| kin::rotate(&d, w)),
                    )
                } else {
                    (w, w, [zero; 3])
                };
                cones.push(ConeOverSet {
                    mid_apex: mid_centers[i],
                    apex: centers[i],
                    mid_axis,
                    axis: ax,
                    dl,
                    dv,
                    k,
                });
            }
        }
        (!cones.is_empty()).then_some(Self { cones, offsets })
    }

    /// Every limit holds at every point of `x`, every orientation of N and every member.
    #[must_use]
    pub fn inner(&self, x: &IntervalBox) -> bool {
        let dot = |a: &V3<Interval>, b: &V3<Interval>| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        self.cones.iter().all(|c| {
            let lm: V3<Interval> = std::array::from_fn(|k| x.get(k) - c.mid_apex[k]);
            let mut g = dot(&lm, &c.mid_axis) - c.k * kin::norm2(lm).sqrt();
            let l: V3<Interval> = std::array::from_fn(|k| x.get(k) - c.apex[k]);
            let len = kin::norm2(l).sqrt();
            if !(len.inf() > 0.0) {
                return false;
            }
            for k in 0..3 {
                let d = dot(&c.dl[k], &c.axis) + dot(&l, &c.dv[k]) - c.k * dot(&l, &c.dl[k]) / len;
                g += d * self.offsets[k];
            }
            g.inf() >= 0.0
        })
    }
}
