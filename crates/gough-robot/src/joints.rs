//! Passive-joint limits as workspace constraints, and their certified test.
//!
//! With `l_i = p + Q b_i − a_i` the leg vector, a base joint limit (axis `u`, fixed frame,
//! angle `α`) is `angle(l_i, u) ≤ α`, a platform joint limit (axis `w`, moving frame) is
//! `angle(l_i, Q w) ≤ α`. Both read `l·v ≥ |l| |v| cos α` for an axis vector `v` (`l = 0` is
//! admitted). Squaring with the signs kept:
//! - `α < 90°`: holds ⇔ `l·v ≥ 0` and `(l·v)² ≥ cos²α |l|² |v|²`;
//! - `α ≥ 90°`: holds ⇔ `l·v ≥ 0` or `(l·v)² ≤ cos²α |l|² |v|²`.
//!
//! **Soundness.** Over a position box, `l = p − c` with `c` the interval shell centre
//! `a_i − Q b_i` of [`Workspace`](crate::predicates::Workspace) (interval Q and, for a family,
//! interval `a_i`, `b_i`), and `v` is `u` or the interval `Q w`: every enclosure contains the
//! value of every point of the box, every member of the family and the true rotation. `d = l·v`,
//! `n = |l|²` (sum of squares), `|v|²` and `cos²α` (from a certified cosine) are enclosed with
//! outward rounding, so a comparison that holds between the enclosures holds for every point:
//! Inner when the condition above holds between the bounds for the whole box, Outer when its
//! negation does. The joint limits of a robot form a [`Test`]; the workspace paving intersects
//! it with the stroke separator.

use crate::kin::{self, M3, V3};
use crate::robot::{JointLimit, Robot};
use gough_core::interval::sin_cos_deg;
use gough_core::{point, Interval, IntervalBox, Test, Verdict};

/// One joint constraint `l·v ≥ |l| |v| cos α`, `l = p − centre`.
#[derive(Clone, Debug)]
struct Constraint {
    center: V3<Interval>,
    axis: V3<Interval>,
    /// `|v|²`.
    axis2: Interval,
    /// `cos²α`.
    cos2: Interval,
    /// `α ≥ 90°`.
    obtuse: bool,
}

impl Constraint {
    fn new(center: V3<Interval>, axis: V3<Interval>, max_angle: f64) -> Self {
        let (_, c) = sin_cos_deg(max_angle);
        Self {
            center,
            axis,
            axis2: kin::norm2(axis),
            cos2: c.sqr(),
            obtuse: max_angle >= 90.0,
        }
    }

    fn test(&self, p: &V3<Interval>) -> Verdict {
        let l: V3<Interval> = std::array::from_fn(|k| p[k] - self.center[k]);
        let d = l[0] * self.axis[0] + l[1] * self.axis[1] + l[2] * self.axis[2];
        let n = l[0].sqr() + l[1].sqr() + l[2].sqr();
        let rhs = self.cos2 * n * self.axis2;
        let d2 = d.sqr();
        if !self.obtuse {
            if d.inf() >= 0.0 && d2.inf() >= rhs.sup() {
                Verdict::Inner
            } else if d.sup() < 0.0 || d2.sup() < rhs.inf() {
                Verdict::Outer
            } else {
                Verdict::Boundary
            }
        } else if d.inf() >= 0.0 || d2.sup() <= rhs.inf() {
            Verdict::Inner
        } else if d.sup() < 0.0 && d2.inf() > rhs.sup() {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

/// The joint limits of a robot at an (interval) orientation: Inner when every limit holds on
/// the whole box, Outer when one is violated on the whole box.
#[derive(Clone, Debug)]
pub struct JointTest {
    constraints: Vec<Constraint>,
}

impl JointTest {
    /// The test of `robot`'s limits at `q`, with the shell centres `a_i − Q b_i`; `None` when
    /// the robot has no joint limit.
    #[must_use]
    pub fn new(robot: &Robot, q: &M3<Interval>, centers: &[V3<Interval>; 6]) -> Option<Self> {
        let exact = |v: [f64; 3]| v.map(point);
        let mut constraints = Vec::new();
        for (leg, c) in robot.legs.iter().zip(centers) {
            if let Some(JointLimit { axis, max_angle }) = leg.base_joint {
                constraints.push(Constraint::new(*c, exact(axis), max_angle));
            }
            if let Some(JointLimit { axis, max_angle }) = leg.platform_joint {
                constraints.push(Constraint::new(*c, kin::rotate(q, exact(axis)), max_angle));
            }
        }
        (!constraints.is_empty()).then_some(Self { constraints })
    }
}

impl Test for JointTest {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let p = [x.get(0), x.get(1), x.get(2)];
        let mut inner = true;
        for c in &self.constraints {
            match c.test(&p) {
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
