//! The Gough–Stewart (6-UPS) robot on top of `gough-core`: robot files, orientations,
//! kinematics generic over `f64`/`Interval`, the det J cubic and the certified predicates.

pub mod cubic;
pub mod exact;
pub mod kin;
pub mod model;
pub mod msfs;
pub mod orientation;
pub mod predicates;
pub mod robot;

pub use cubic::{DetCubic, DetMethod};
pub use kin::Scalar;
pub use model::{
    CertifiedResult, Model, ModelError, MsfsReport, MsfsResult, OrientationInfo, PaperOptions,
    PaperResult, PavedBox, Paving, PavingOptions, PavingReport, PavingTarget, Radius, Region,
    VolumeBracket, SCHEMA_VERSION,
};
pub use msfs::{Active, MsfsOptions};
pub use orientation::{Orientation, OrientationError};
pub use predicates::{
    default_region, parse_region, RegionError, Singularity, Workspace, WorkspaceMethod,
};
pub use robot::{Leg, Robot, RobotError};
