//! Certified interval core of gough: boxes, contractors, separators, tests and a paver.
//!
//! Nothing here knows about robots. Every enclosure is computed with [`inari`], whose
//! operations round outward, so a verdict drawn from an enclosure holds for the real numbers.
//!
//! Inner/outer convention (written once, tested in `tests/convention.rs`), for a set S ⊆ ℝⁿ:
//! - [`Status::Inner`]: `[b] ⊆ S`;
//! - [`Status::Outer`]: `int([b]) ∩ S = ∅` (a test-produced outer box is disjoint from S
//!   outright; a separator piece may share a face with S);
//! - [`Status::Boundary`]: undecided with width `≤ eps`, may meet both S and its complement;
//! - [`Status::Pending`]: undecided because a budget stopped the run.
//!
//! # Algorithms
//!
//! References are to Kaloorazi, Tale Masouleh and Caro, *Interval-analysis-based determination
//! of the singularity-free workspace of Gough–Stewart parallel robots* ("the paper").
//!
//! | algorithm | item | paper |
//! |---|---|---|
//! | Alg. A: paving by bisection (SIVIA-like branch and prune) | [`pave`] | Table I, applied to Eq. (3) and to det J = 0 with J of Eq. (5) |
//! | Alg. B: greedy largest sphere from a guess box | [`ball::alg_b`] | Table II, distances of Eq. (6) |
//! | Alg. C: Alg. B re-centred until the centre leaves the guess box's edges | [`ball::alg_c`] | Table III |
//! | interval distance between two boxes | [`ball::dist_range`] | Eq. (6) |
//! | certified largest ball: best-first branch-and-bound over centres | [`ball::maximize`] with a [`ball::BallProblem`] | not in the paper |
//! | forward–backward contractor of `Σ_k (x_k − c_k)² ∈ Y` | [`CtcSqDist`] | Eq. (3) as a constraint |
//! | forward–backward separator of a spherical shell (fast rounding) | [`SepShell`], [`sq_ranges`] | Eq. (3): `ρ_min ≤ ‖p − c_i‖ ≤ ρ_max` |
//! | forward–backward separator of a cone `(x − c)·v ≥ k ‖x − c‖` (fast rounding) | [`SepCone`] | not in the paper (passive-joint limits) |
//! | separators from tests or contractors; intersections | [`SepFromTest`], [`SepFromCtc`], [`SepInter`], [`TestInter`], [`CtcInter`] | the module 𝔐 of Table I |
//! | certified `sin`/`cos` of an angle in degrees | [`interval::sin_cos_deg`] | rotation matrix Q of Eq. (1) |
//!
//! **Alg. A** ([`pave`]) keeps a list of undecided boxes, separates each one, emits the
//! pieces proved inside (Inner) or outside (Outer), bisects what is left along its largest
//! edge while it is wider than `eps`, and emits it as Boundary otherwise. The paper's module
//! 𝔐 (1 / −1 / 0) is a [`Test`] wrapped in [`SepFromTest`]; a contractor-based separator
//! ([`SepFromCtc`], [`SepShell`]) also trims the undecided box before it is bisected. The disc
//! `x² + y² ≤ 1` paved both ways, each time with a certified bracket of its area π:
//!
//! ```
//! use gough_core::{
//!     iv, pave, point, Collect, CtcSqDist, IntervalBox, PaveOptions, SepFromCtc, SepFromTest,
//!     Status, Test, Verdict,
//! };
//!
//! /// The paper's module 𝔐 for the unit disc: an interval evaluation of x² + y².
//! struct Disc;
//! impl Test for Disc {
//!     fn test(&self, b: &IntervalBox) -> Verdict {
//!         let r2 = b.get(0).sqr() + b.get(1).sqr();
//!         if r2.sup() <= 1.0 {
//!             Verdict::Inner
//!         } else if r2.inf() > 1.0 {
//!             Verdict::Outer
//!         } else {
//!             Verdict::Boundary
//!         }
//!     }
//! }
//!
//! let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-2.0, 2.0)]).unwrap();
//! let opts = PaveOptions { eps: 0.01, ..PaveOptions::default() };
//! let mut boxes = Collect::default();
//! let plain = pave(&x0, &SepFromTest(Disc), &opts, &mut boxes).unwrap();
//! let (lo, hi) = plain.volume_bracket();
//! assert!(lo <= std::f64::consts::PI && std::f64::consts::PI <= hi);
//! assert!(hi - lo < 0.1);
//! // Undecided boxes are bisected down to eps, then kept as Boundary.
//! assert!(boxes
//!     .boxes
//!     .iter()
//!     .filter(|(_, s, _)| *s == Status::Boundary)
//!     .all(|(b, _, _)| b.max_width() <= 0.01));
//!
//! // Forward–backward: one contractor for the disc, one for its complement.
//! let sq = |y| CtcSqDist { dims: vec![0, 1], center: vec![point(0.0); 2], ranges: vec![y] };
//! let sep = SepFromCtc { ctc_in: sq(iv(1.0, f64::INFINITY)), ctc_out: sq(iv(0.0, 1.0)) };
//! let fb = pave(&x0, &sep, &opts, &mut Collect::default()).unwrap();
//! let (lo, hi) = fb.volume_bracket();
//! assert!(lo <= std::f64::consts::PI && std::f64::consts::PI <= hi);
//! // The contractors trim boxes before they are bisected: fewer boxes to process.
//! assert!(fb.processed < plain.processed);
//! ```
//!
//! **Alg. B / Alg. C** ([`ball::alg_b`], [`ball::alg_c`]) take Alg. A's Boundary boxes and a
//! guess box. Alg. B halves the guess box, keeping the half whose interval distance to the
//! boundary boxes (Eq. (6), [`ball::dist_range`]) has the larger lower bound; Alg. C starts Alg.
//! B again from a box of the same size centred at the result while that result lies within
//! `eps` of the guess box's edges. The result is greedy and short of the optimum by up to about
//! `eps`; [`ball::maximize`] gives a proved bracket instead. The largest disc in a disc of
//! radius 2, from a guess box off the centre:
//!
//! ```
//! use gough_core::ball::alg_c;
//! use gough_core::{pave, Collect, IntervalBox, PaveOptions, SepFromTest, Status, Test, Verdict};
//!
//! struct Disc2;
//! impl Test for Disc2 {
//!     fn test(&self, b: &IntervalBox) -> Verdict {
//!         let r2 = b.get(0).sqr() + b.get(1).sqr();
//!         if r2.sup() <= 4.0 {
//!             Verdict::Inner
//!         } else if r2.inf() > 4.0 {
//!             Verdict::Outer
//!         } else {
//!             Verdict::Boundary
//!         }
//!     }
//! }
//!
//! let x0 = IntervalBox::from_bounds(&[(-3.0, 3.0), (-3.0, 3.0)]).unwrap();
//! let eps = 0.05;
//! let opts = PaveOptions { eps, ..PaveOptions::default() };
//! let mut out = Collect::default();
//! pave(&x0, &SepFromTest(Disc2), &opts, &mut out).unwrap();
//! let boundary: Vec<IntervalBox> = out
//!     .boxes
//!     .iter()
//!     .filter(|(_, s, _)| *s == Status::Boundary)
//!     .map(|(b, _, _)| *b)
//!     .collect();
//!
//! let guess = IntervalBox::from_bounds(&[(0.6, 1.4), (-0.4, 0.4)]).unwrap();
//! let ball = alg_c(&boundary, &guess, &x0, eps, 50);
//! assert!(ball.guesses.len() > 1, "the first centre lies on the guess box's edge");
//! let off = ball.center[0].hypot(ball.center[1]);
//! assert!(off < 0.2, "centre {:?}", ball.center);
//! // A lower bound of the distance from the last eps-box to the eps-boxes on the circle:
//! // below 2, and short of 2 − off by at most the diagonals of two such boxes.
//! let diagonal = eps * 2f64.sqrt();
//! assert!(ball.radius <= 2.0 && ball.radius >= 2.0 - off - 2.0 * diagonal, "{}", ball.radius);
//! ```
//!
//! **Certified largest ball** ([`ball::maximize`]): for a [`ball::BallProblem`] whose
//! `enclose(centres)` encloses the admissible radius `r(c)` over a box of centres, a
//! best-first branch-and-bound returns `[lo, hi] ∋ max_c r(c)` with a centre proved to reach
//! `lo`. Here `r(c) = 1 − ‖c − (0.3, −0.2)‖` (the largest disc around `c` inside the unit
//! disc centred at `(0.3, −0.2)`), centres in `[−1, 1]²`:
//!
//! ```
//! use gough_core::ball::{dist_range, maximize, BallProblem};
//! use gough_core::{point, Interval, IntervalBox};
//!
//! struct InDisc(IntervalBox);
//! impl BallProblem for InDisc {
//!     fn enclose(&mut self, centres: &IntervalBox) -> Interval {
//!         point(1.0) - dist_range(centres, &self.0)
//!     }
//! }
//!
//! let centre = IntervalBox::from_bounds(&[(0.3, 0.3), (-0.2, -0.2)]).unwrap();
//! let region = IntervalBox::from_bounds(&[(-1.0, 1.0), (-1.0, 1.0)]).unwrap();
//! let m = maximize(&mut InDisc(centre), &region, 1e-6, 1_000_000);
//! assert!(m.converged && m.lo <= 1.0 && 1.0 <= m.hi && m.hi - m.lo <= 1e-6);
//! let c = m.center.unwrap();
//! assert!((c[0] - 0.3).hypot(c[1] + 0.2) <= 1e-6 + 1e-12);
//! ```
//!
//! **Shell separator** ([`SepShell`]): the workspace of a Gough–Stewart robot at a fixed
//! orientation is the intersection of six spherical shells `ρ_min,i ≤ ‖p − c_i‖ ≤ ρ_max,i`
//! (Eq. (3) with `c_i = a_i − Q b_i`). One forward pass encloses `‖x − c‖²` over the box;
//! backward passes through the sum and the squares give the part that may meet the shell
//! (`x_out`) and the part that may leave it (`x_in`). The volume of a unit ball:
//!
//! ```
//! use gough_core::{pave, point, Discard, IntervalBox, PaveOptions, SepShell};
//!
//! let ball = SepShell::new([0, 1, 2], [point(0.0); 3], 0.0, 1.0);
//! let x0 = IntervalBox::from_bounds(&[(-1.5, 1.5); 3]).unwrap();
//! let opts = PaveOptions { eps: 0.05, ..PaveOptions::default() };
//! let (lo, hi) = pave(&x0, &ball, &opts, &mut Discard).unwrap().volume_bracket();
//! let exact = 4.0 / 3.0 * std::f64::consts::PI;
//! assert!(lo <= exact && exact <= hi && hi - lo < 0.5);
//! ```

pub mod ball;
mod crew;
mod fast;
pub mod ibox;
pub mod interval;
pub mod paver;
pub mod sep;
pub mod state;

pub use ibox::{BoxError, Corners, IntervalBox, MAX_DIM};
pub use inari::Interval;
pub use interval::{iv, point};
pub use paver::{
    decode_items, decode_outcomes, decode_outcomes_into, encode_items, encode_items_into,
    encode_outcomes, pave, pave_resumable, resolve_threads, ChunkItem, ChunkRunner, Collect,
    Counts, DecodeError, Discard, Flow, Order, Outcome, PaveError, PaveOptions, PaveRun, PaveState,
    PaveSummary, PoolRunner, Progress, SepFn, Sink, Status, WorkItem, MAX_SPLIT_LEVELS,
    WORK_ITEM_BYTES,
};
pub use sep::{
    sq_ranges, Contractor, CtcInter, CtcSqDist, SepCone, SepFromCtc, SepFromTest, SepInter,
    SepShell, SepShells, SepThenTest, Separator, Test, TestInter, Verdict, KNOWN_TEST,
};
