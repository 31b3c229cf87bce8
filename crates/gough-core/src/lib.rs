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

pub mod ball;
mod fast;
pub mod ibox;
pub mod interval;
pub mod paver;
pub mod sep;

pub use ibox::{BoxError, IntervalBox, MAX_DIM};
pub use inari::Interval;
pub use interval::{iv, point};
pub use paver::{
    pave, resolve_threads, Collect, Counts, Discard, Order, PaveError, PaveOptions, PaveSummary,
    Progress, Sink, Status,
};
pub use sep::{
    sq_ranges, Contractor, CtcInter, CtcSqDist, SepFromCtc, SepFromTest, SepInter, SepShell,
    Separator, Test, TestInter, Verdict,
};
