//! Maximal singularity-free sphere (MSFS) at a fixed orientation.
//!
//! Problem: given W (the workspace), Z = { det J = 0 } and a centre region R, find
//! `r* = max_{c ∈ R} r(c)`, `r(c) = min(g_W(c), dist(c, Z) [, dist(c, ∂R)])`, where
//! `g_W(c) = min_i min(|c − c_i| − ρ_min,i, ρ_max,i − |c − c_i|)` is the distance from `c` to
//! the complement of W (closed form for an intersection of spherical shells; negative outside
//! W). The certified method brackets `r*` with proofs:
//! - lower: `B(c*, r_lo) ⊆ W` from the interval closed form, and det J ≠ 0 on it, proved by
//!   covering the ball with boxes on which det J has a certified sign, or which contain no
//!   point `q` with `(q − c*) × ∇det J(q) = 0` (the closest zero of det J to `c*` satisfies it);
//! - upper: branch-and-bound over centre boxes with interval bounds of `g_W`, and of
//!   `dist(c, Z)` from proved zeros (boxes where det J has opposite certified signs).
//!
//! `problem`: the certified [`Problem`] and [`certified_msfs`]; `certify`: zeros of det J and
//! the per-box test of the ball proof; `limits`: passive-joint limits and leg interference
//! (ball proofs, witnesses and the interference distance); `paper`: the paper's Alg. A + B + C
//! ([`paper_msfs`]); [`set`]: the certified MSFS over an orientation set
//! ([`certified_set_msfs`]; `set_family` for a family, `set_limits` for pose limits);
//! `robust`: the closed forms of the stroke part over a family of robots (tolerances), for
//! which the certified search gives the robust MSFS (`lo` proved for every member, `hi` an
//! upper bound of the robust value; ball proofs are then cover proofs with the family's det J
//! enclosure).

mod certify;
mod limits;
mod paper;
mod problem;
mod robust;
pub mod set;
mod set_family;
mod set_limits;

pub use paper::{paper_msfs, PaperMsfs};
pub use problem::{
    certified_msfs, certified_msfs_resumable, Active, Msfs, MsfsError, MsfsOptions, MsfsRun,
    MsfsState, Problem, ProblemDelta, ProblemState,
};
pub use set::{certified_set_msfs, euler_angles, identically_singular, SetDelta, SetProblem};
