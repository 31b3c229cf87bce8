//! Optimum design: a parametric family of robots and an objective ([`Design`], read from a
//! design file), the certified global maximum of the objective over the family
//! ([`optimize`]), and the objective on a grid of parameters ([`map`]).

mod bound;
mod family;
mod file;
mod lp;
mod map;
mod optimize;
mod volume;

pub use bound::{Bounder, NodeBound};
pub use family::{Family, Geometry, SEMI_REGULAR_PARAMS};
pub use file::{
    Constraints, Design, DesignError, DesignOrientation, Objective, ObjectiveKind, Param,
};
pub use map::{map, MapOptions, MapPoint, MapReport};
pub use optimize::{
    evaluate, evaluate_with, optimize, Evaluation, OptimizeOptions, OptimizeProgress,
    OptimizeReport, Optimum,
};
