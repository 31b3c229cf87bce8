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

/// The cone separator of one limit `l·v ≥ cos α |v| |l|`, `l = p − centre`, `|v| = |axis0|`.
fn cone(center: V3<Interval>, axis: V3<Interval>, axis0: [f64; 3], max_angle: f64) -> SepCone {
    let (_, c) = limit_sin_cos(max_angle);
    let norm = kin::norm2(axis0.map(point)).sqrt();
    SepCone::new([0, 1, 2], center, axis, c * norm)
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
