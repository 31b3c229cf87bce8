//! Largest balls: a certified global branch-and-bound over centres ([`maximize`]), the pieces
//! a [`BallProblem`] is built from (a grid of boxes, proved zeros as upper bounds of the
//! distance to a set Z, proofs that a ball misses Z and the shrink-and-retry search for a
//! proved radius), and the paper's greedy Alg. B/C over boundary boxes. All generic over the
//! dimension.

mod dist;
mod free;
mod greedy;
mod grid;
mod search;
mod witness;

pub use dist::dist_range;
pub use free::{
    ball_cube, free_radius, point_box, start_boxes, BallProver, BoxVerdict, FreeTest, ProofStats,
    ATTEMPTS,
};
pub use greedy::{alg_b, alg_c, GreedyBall};
pub use grid::{BoxGrid, MAX_QUERY_CELLS};
pub use search::{
    enclose_shared, maximize, maximize_resumable, maximize_with, share_map, BallProblem, Eval,
    Exchange, HeapItem, MaxBall, SearchOptions, SearchRun, SearchState, SharedBallProblem, Workers,
    BATCH,
};
pub use witness::{
    corner_sign_change, zero_on_segment, Layered, WitnessSet, Witnesses, SEGMENT_GROWTH,
};
