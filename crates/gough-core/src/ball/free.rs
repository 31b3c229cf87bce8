//! Proofs that a closed ball `B(c, t)` holds no point of a set Z, and the shrink-and-retry
//! search for a proved free radius.

use super::dist::dist_range;
use super::grid::BoxGrid;
use super::witness::WitnessSet;
use crate::ibox::{IntervalBox, MAX_DIM};
use crate::interval::point;
use smallvec::SmallVec;

/// Radii tried by [`free_radius`].
pub const ATTEMPTS: usize = 4;

/// What a [`FreeTest`] says about a box meeting the ball.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxVerdict {
    /// The box holds no point of Z nearest to the centre (e.g. no point of Z at all).
    Excluded,
    /// The box holds a point of Z.
    Zero,
    /// Neither proved: the box is bisected.
    Undecided,
}

/// The per-box test of a ball proof.
pub trait FreeTest {
    /// Verdict on `b`, a box meeting the ball; `inside` says that `b` lies in the closed ball
    /// (only then does `Zero` disprove the ball, so the zero proof may be skipped otherwise).
    fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict;

    /// A box proved to hold a point of Z near `b`, where a proof stopped undecided.
    fn zero_near(&mut self, b: &IntervalBox) -> Option<IntervalBox> {
        let _ = b;
        None
    }
}

impl<F: FnMut(&IntervalBox, bool) -> BoxVerdict> FreeTest for F {
    fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict {
        self(b, inside)
    }
}

/// Counters of [`BallProver::prove`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ProofStats {
    /// Proofs attempted.
    pub proofs: u64,
    /// Proofs that succeeded.
    pub proved: u64,
    /// Boxes taken from the proofs' stacks.
    pub boxes: u64,
}

/// Depth-first proof that `B(c, t)` holds no point of Z.
#[derive(Clone, Debug)]
pub struct BallProver {
    /// Undecided boxes one proof may meet (the last one stops it).
    pub budget: u32,
    /// A proof stops at an undecided box narrower than `rel_width · (1 + max_k |c_k|)`.
    pub rel_width: f64,
    pub stats: ProofStats,
}

impl BallProver {
    #[must_use]
    pub fn new(budget: u32, rel_width: f64) -> Self {
        Self {
            budget,
            rel_width,
            stats: ProofStats::default(),
        }
    }

    /// Proves that the closed ball `B(c, t)` holds no point of Z, given `start`: boxes that
    /// cover the points of Z in the ball (e.g. [`start_boxes`], or `[ball_cube(c, t)]`). Boxes
    /// missing the ball are dropped, `Excluded` ones are done, others are bisected. On failure,
    /// returns the proved zeros met: a `Zero` box inside the ball, or the
    /// [`FreeTest::zero_near`] box of the box where the budget or the width ran out.
    pub fn prove<T: FreeTest + ?Sized>(
        &mut self,
        c: &[f64],
        t: f64,
        start: Vec<IntervalBox>,
        test: &mut T,
    ) -> Result<(), Vec<IntervalBox>> {
        self.stats.proofs += 1;
        let cb = point_box(c);
        let tt = point(t);
        let min_w = self.rel_width * (1.0 + c.iter().map(|v| v.abs()).fold(0.0, f64::max));
        let mut stack = start;
        let mut budget = self.budget;
        while let Some(b) = stack.pop() {
            self.stats.boxes += 1;
            let d = dist_range(&cb, &b);
            if d.inf() > tt.sup() {
                continue;
            }
            let inside = d.sup() <= tt.inf();
            match test.test(&b, inside) {
                BoxVerdict::Excluded => continue,
                BoxVerdict::Zero if inside => return Err(vec![b]),
                _ => {}
            }
            budget = budget.saturating_sub(1);
            if budget == 0 || b.max_width() < min_w {
                return Err(test.zero_near(&b).into_iter().collect());
            }
            let (l, r) = b.bisect();
            stack.push(l);
            stack.push(r);
        }
        self.stats.proved += 1;
        Ok(())
    }
}

/// The degenerate box `{c}`.
///
/// # Panics
/// If a coordinate is not finite.
#[must_use]
pub fn point_box(c: &[f64]) -> IntervalBox {
    let b: SmallVec<[(f64, f64); MAX_DIM]> = c.iter().map(|&v| (v, v)).collect();
    IntervalBox::from_bounds(&b).expect("finite point")
}

/// A box containing the closed ball `B(c, t)` (bounds stepped outward by one ulp).
///
/// # Panics
/// If a bound is not finite.
#[must_use]
pub fn ball_cube(c: &[f64], t: f64) -> IntervalBox {
    let b: SmallVec<[(f64, f64); MAX_DIM]> = c
        .iter()
        .map(|&v| ((v - t).next_down(), (v + t).next_up()))
        .collect();
    IntervalBox::from_bounds(&b).expect("finite ball")
}

/// Start boxes of a proof on `B(c, t)` from `cover`, a grid of boxes covering Z near the ball:
/// its boxes meeting the ball, or `[ball_cube(c, t)]` when the query is too wide.
#[must_use]
pub fn start_boxes(
    cover: &BoxGrid,
    c: &[f64],
    t: f64,
    scratch: &mut Vec<usize>,
) -> Vec<IntervalBox> {
    let cb = point_box(c);
    if !cover.near(&cb, t, scratch) {
        return vec![ball_cube(c, t)];
    }
    scratch
        .iter()
        .map(|&i| cover.items()[i])
        .filter(|b| dist_range(&cb, b).inf() <= t)
        .collect()
}

/// Shrink and retry: tries `prove(t)` from `t = first`; after a failure adds the zeros met to
/// `witnesses` and tries `min(u − margin, floor + (t − floor)/2)`, `u` the witnesses' new bound
/// at `centre`; at most [`ATTEMPTS`] radii, each above `floor`. Returns the radius proved.
pub fn free_radius<W: WitnessSet + ?Sized>(
    witnesses: &mut W,
    centre: &IntervalBox,
    first: f64,
    floor: f64,
    margin: f64,
    mut prove: impl FnMut(f64) -> Result<(), Vec<IntervalBox>>,
) -> Option<f64> {
    let mut t = first;
    for _ in 0..ATTEMPTS {
        if t <= floor {
            break;
        }
        match prove(t) {
            Ok(()) => return Some(t),
            Err(zeros) => {
                for z in zeros {
                    witnesses.insert(z);
                }
                let up = witnesses.upper(centre);
                t = (up - margin).min(floor + (t - floor) / 2.0);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::{corner_sign_change, zero_on_segment, Witnesses};
    use crate::interval::point;

    /// Z = { x = A } in the plane.
    const A: f64 = 0.7;

    fn line(b: &IntervalBox, inside: bool) -> BoxVerdict {
        let f = b.get(0) - point(A);
        if f.inf() > 0.0 || f.sup() < 0.0 {
            BoxVerdict::Excluded
        } else if inside && corner_sign_change(b, |p| point(p[0]) - point(A)) {
            BoxVerdict::Zero
        } else {
            BoxVerdict::Undecided
        }
    }

    fn zero_at(y: f64) -> Option<IntervalBox> {
        zero_on_segment(&[A, y], &[1.0, 0.0], 1e-12, 1e-3, |p| {
            point(p[0]) - point(A)
        })
    }

    /// `line` with a proved zero next to a box where the proof stopped.
    struct Line;
    impl FreeTest for Line {
        fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict {
            line(b, inside)
        }
        fn zero_near(&mut self, b: &IntervalBox) -> Option<IntervalBox> {
            zero_at(b.get(1).mid())
        }
    }

    #[test]
    fn prove_free_of_a_line() {
        let c = [0.0, 0.25];
        let mut p = BallProver::new(10_000, 1e-13);
        assert_eq!(
            p.prove(&c, 0.6, vec![ball_cube(&c, 0.6)], &mut Line),
            Ok(())
        );
        let zeros = p
            .prove(&c, 1.5, vec![ball_cube(&c, 1.5)], &mut Line)
            .unwrap_err();
        assert_eq!(zeros.len(), 1);
        assert!(zeros[0].get(0).contains(A));
        assert_eq!((p.stats.proofs, p.stats.proved), (2, 1));
    }

    #[test]
    fn free_radius_shrinks_to_a_proof() {
        let c = [0.0, 0.0];
        let cb = point_box(&c);
        let mut w = Witnesses::all();
        let z = zero_at(0.0).expect("a sign change across x = A");
        w.insert(z);
        let up = w.upper(&cb);
        assert!((A..A + 1e-9).contains(&up), "{up}");
        let mut p = BallProver::new(10_000, 1e-13);
        // Too large a first radius: the retry halves toward the floor and proves.
        let t = free_radius(&mut w, &cb, 1.0, 0.0, 1e-6, |t| {
            p.prove(&c, t, vec![ball_cube(&c, t)], &mut Line)
        })
        .expect("a proved radius");
        assert!(t < A && t > A / 2.0, "{t}");
        let mut near = Witnesses::near(0.5, 2.0);
        near.insert(z);
        assert_eq!(near.upper(&cb), up);
        let mut short = Witnesses::near(0.5, 0.25);
        short.insert(z);
        assert_eq!(short.upper(&cb), f64::INFINITY);
    }
}
