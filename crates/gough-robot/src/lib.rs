//! The Gough–Stewart (6-UPS) robot on top of `gough-core`: robot files, orientations,
//! kinematics generic over `f64`/`Interval`, the det J cubic, the certified predicates, and the
//! front door [`Model`] with typed, serialisable results.
//!
//! # Algorithms
//!
//! References are to Kaloorazi, Tale Masouleh and Caro ("the paper").
//!
//! | what | item | paper |
//! |---|---|---|
//! | leg vectors `l_i = p + Q b_i − a_i`, lengths, Jacobian rows `[l_i, (Q b_i) × l_i]` | [`kin`] | Eqs. (2), (3), (5) |
//! | workspace paving (Alg. A on the strokes) | [`Model::pave`] with [`PavingTarget::Workspace`] | Table I, Eq. (3) |
//! | singularity paving (Alg. A on the sign of det J) | [`Model::pave`] with [`PavingTarget::Singularity`] | Table I, Eq. (5) |
//! | det J as an interval cubic in p; Bernstein, centred, natural ranges | [`DetCubic`], [`DetMethod`] | Eq. (5) (the paper uses the 6×6 interval determinant, [`DetMethod::Paper`]) |
//! | exact test of det J ≡ 0 (Fichter's torsion, architecturally singular robots) | [`exact::det_identically_zero`] | — |
//! | certified MSFS: radius bracket, global over the region | [`Model::msfs`] ([`msfs::certified_msfs`]) | — (the paper's is greedy) |
//! | the paper's MSFS: Alg. A + Alg. B/C | [`Model::paper_msfs`] ([`msfs::paper_msfs`]) | Tables I–III, Eq. (6) |
//! | a region proved to contain the upper workspace component, or else the whole workspace | [`default_region`], [`default_region_any`] | — |
//! | total / inclusive orientation workspaces, det J sign over box × orientation set | [`Model::with_orientation_set`], [`set_predicates`] | — (Merlet) |
//! | certified orientation workspace at a point (largest singularity-free box or cone of orientations) | [`orientation_workspace`] | — (Jiang–Gosselin) |
//!
//! The paper's robot (Table IV) at identity, with a certified radius bracket:
//!
//! ```
//! use gough_robot::{Model, MsfsOptions, Orientation, PavingOptions, PavingTarget, Robot,
//!                   WorkspaceMethod};
//! let model = Model::new(Robot::table4(), Orientation::identity(), None).unwrap();
//! let s = model.msfs(&MsfsOptions::default()).unwrap();
//! let r = s.radius().unwrap();
//! // The half-stroke bound (ρ_max − ρ_min)/2 = 25 mm caps every ball.
//! assert!(24.9998 < r.lo && r.lo <= r.hi.unwrap() && r.hi.unwrap() <= 25.0);
//!
//! let opts = PavingOptions {
//!     eps: 16.0,
//!     ..PavingOptions::new(PavingTarget::Workspace(WorkspaceMethod::Contract))
//! };
//! let w = model.pave(&opts, &mut gough_core::Discard).unwrap();
//! assert!(w.converged && w.volume.inner <= w.volume.inner_plus_boundary);
//! ```

pub mod cubic;
pub mod design;
pub mod exact;
pub mod interference;
pub mod joints;
pub mod kin;
pub mod model;
pub mod msfs;
pub mod orientation;
pub mod orientation_set;
pub mod orientation_ws;
pub mod predicates;
pub mod robot;
pub mod set_predicates;

pub use cubic::{DetCubic, DetMethod};
pub use kin::Scalar;
pub use model::{
    CertifiedResult, Model, ModelError, MsfsReport, MsfsResult, OrientationInfo, PaperOptions,
    PaperResult, PavedBox, Paving, PavingOptions, PavingReport, PavingTarget, Radius, Region,
    VolumeBracket, SCHEMA_VERSION,
};
pub use msfs::{Active, MsfsOptions};
pub use orientation::{Orientation, OrientationError};
pub use orientation_set::{OrientationSet, OrientationSetError};
pub use orientation_ws::{
    orientation_paving, orientation_workspace, OrientationWsError, OrientationWsOptions,
    OrientationWsReport, Shape,
};
pub use predicates::{
    default_region, default_region_any, parse_region, whole_workspace_region, RegionDefault,
    RegionError, Singularity, Workspace, WorkspaceMethod,
};
pub use robot::{JointLimit, Leg, Robot, RobotError};
pub use set_predicates::SetMode;
