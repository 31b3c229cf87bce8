//! The front door: a [`Model`] (robot + orientation + region) and its analyses, with typed,
//! serialisable results.
//!
//! ```
//! use gough_robot::{Model, MsfsOptions, Orientation, Robot};
//! let m = Model::new(Robot::table4(), Orientation::identity(), None).unwrap();
//! let s = m.msfs(&MsfsOptions::default()).unwrap();
//! let r = s.radius().unwrap();
//! assert!(r.lo > 24.99 && r.hi.unwrap() <= 25.0);
//! ```

use crate::cubic::{DetCubic, DetMethod};
use crate::exact::det_identically_zero;
use crate::msfs::{
    certified_msfs_resumable, certified_set_msfs, euler_angles, identically_singular, paper_msfs,
    Active, Msfs, MsfsError, MsfsOptions, MsfsRun, MsfsState,
};
use crate::orientation::Orientation;
use crate::orientation_set::OrientationSet;
use crate::predicates::{
    default_region_any, RegionDefault, RegionError, Singularity, Workspace, WorkspaceMethod,
};
use crate::robot::Robot;
use crate::set_predicates::{SetMode, SetSingularity, SetTree, SetWorkspaceSep};
use gough_core::{
    pave_resumable, point, resolve_threads, Counts, Flow, IntervalBox, Order, PaveError,
    PaveOptions, PaveRun, PaveState, PaveSummary, SepFromTest, Separator, Sink, Status,
    WORK_ITEM_BYTES,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::{Duration, Instant};
use thiserror::Error;

/// Version of the JSON documents written by [`PavingReport`], [`Paving`] and [`MsfsReport`].
pub const SCHEMA_VERSION: u32 = 1;

/// Errors of the analyses.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error(transparent)]
    Region(#[from] RegionError),
    #[error(transparent)]
    Pave(#[from] PaveError),
    #[error(transparent)]
    Msfs(#[from] MsfsError),
    /// An option out of range, e.g. `eps must be a positive number of mm, got -1`.
    #[error("{0}")]
    Option(String),
}

/// A robot at one orientation, with the workspace, the det J cubic and the region of interest.
#[derive(Clone, Debug)]
pub struct Model {
    robot: Robot,
    orientation: Orientation,
    workspace: Workspace,
    cubic: DetCubic,
    region: IntervalBox,
    /// Which default the region is, `None` for a region given by the caller.
    region_default: Option<RegionDefault>,
    det_zero: bool,
    /// det J ≡ 0 at the identity although not provable at this orientation: a hint that the
    /// robot is architecturally singular.
    arch_hint: bool,
    /// An orientation set instead of one orientation (`orientation` then encloses the set).
    set: Option<SetModel>,
}

/// The orientation set of a [`Model`], its mode and its tree of sub-boxes.
#[derive(Clone, Debug)]
struct SetModel {
    set: OrientationSet,
    mode: SetMode,
    tree: Arc<SetTree>,
}

/// The default region over an orientation set (see [`Model::with_orientation_set`]).
fn set_default_region(
    robot: &Robot,
    set: &OrientationSet,
    tree: &SetTree,
) -> Result<(IntervalBox, RegionDefault), RegionError> {
    let workspaces: Vec<Workspace> = tree
        .cover(SET_REGION_DEPTH)
        .iter()
        .map(|n| Workspace::new(robot, &set.enclose(&n.angles)))
        .collect();
    let hull = |f: fn(&Workspace) -> Result<IntervalBox, RegionError>,
                empty: RegionError|
     -> Result<Option<IntervalBox>, RegionError> {
        let mut hull: Option<IntervalBox> = None;
        for ws in &workspaces {
            match f(ws) {
                Ok(r) => hull = Some(hull.map_or(r, |h| h.hull(&r))),
                Err(e) if e == empty => {}
                Err(e) => return Err(e),
            }
        }
        Ok(hull)
    };
    if let Some(h) = hull(
        crate::predicates::default_region,
        RegionError::EmptyWorkspace,
    )? {
        return Ok((h, RegionDefault::UpperComponent));
    }
    hull(
        crate::predicates::whole_workspace_region,
        RegionError::EmptyWholeWorkspace,
    )?
    .map(|h| (h, RegionDefault::WholeWorkspace))
    .ok_or(RegionError::EmptyWholeWorkspace)
}

/// The message of the paper's MSFS over an orientation set.
pub const SET_PAPER_UNSUPPORTED: &str = "the paper's MSFS (--method paper) is not available over \
                                         an orientation set: use the certified method";

/// The message of checkpoints of an MSFS over an orientation set.
pub const SET_CHECKPOINT_UNSUPPORTED: &str = "checkpoints (--checkpoint, --resume) of an MSFS \
                                              over an orientation set are not available yet";

/// The message of the paper's MSFS for a family of robots (tolerances).
pub const FAMILY_UNSUPPORTED: &str = "tolerances are not supported by the paper's MSFS \
                                      (--method paper): use the certified method, which gives \
                                      the robust MSFS of the family (the robot file has \
                                      intervals or a [tolerance] table)";

/// The message of analyses that do not honour passive-joint limits yet.
pub const JOINTS_UNSUPPORTED: &str = "passive-joint limits (a [joints] table, base_joint or \
                                      platform_joint) and leg interference (leg_diameter, \
                                      diameter) are honoured by workspace pavings (also over an \
                                      orientation set), singularity pavings and the certified \
                                      MSFS (also over a set) and the orientation workspace: the \
                                      paper's MSFS is not available for such a robot yet";

/// Refuses a robot with passive-joint limits.
fn refuse_joints(robot: &Robot) -> Result<(), ModelError> {
    if robot.has_limits() {
        Err(ModelError::Option(JOINTS_UNSUPPORTED.into()))
    } else {
        Ok(())
    }
}

/// The reason given when det J vanishes identically at the orientation.
pub const DET_ZERO_REASON: &str = "det J vanishes identically at this orientation (every pose \
                                   is singular: Fichter's torsion singularity or an \
                                   architecturally singular robot)";

/// The reason given when det J of a family's nominal member vanishes identically.
pub const FAMILY_DET_ZERO_REASON: &str = "det J of the nominal member of the family vanishes \
                                          identically at this orientation (every pose is \
                                          singular for that member)";

/// The reason given when no centre of the region is proved inside the workspace.
pub const NO_WORKSPACE_REASON: &str = "no point of the region is proved inside the workspace";

/// The reason given when a budget stopped the MSFS search before a centre was proved.
pub const BUDGET_REASON: &str =
    "a budget stopped the search before a centre was proved (the bracket is [0, hi])";

/// What a paving decides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PavingTarget {
    /// The workspace W (Alg. A on the strokes).
    Workspace(WorkspaceMethod),
    /// The sign of det J: Inner det J > 0, Outer det J < 0, Boundary covers det J = 0.
    Singularity(DetMethod),
}

impl PavingTarget {
    /// `"workspace"` or `"singularity"` (the JSON `command`).
    #[must_use]
    pub fn command(self) -> &'static str {
        match self {
            PavingTarget::Workspace(_) => "workspace",
            PavingTarget::Singularity(_) => "singularity",
        }
    }
    /// The method's name (the JSON `method`).
    #[must_use]
    pub fn method_name(self) -> &'static str {
        match self {
            PavingTarget::Workspace(m) => m.name(),
            PavingTarget::Singularity(m) => m.name(),
        }
    }
}

/// Options of [`Model::pave`] and [`Model::paving`].
#[derive(Clone, Debug)]
pub struct PavingOptions {
    pub target: PavingTarget,
    /// Stop width (mm).
    pub eps: f64,
    pub order: Order,
    /// Box budget (then Pending).
    pub max_boxes: Option<u64>,
    /// Time budget (then Pending).
    pub time_limit: Option<Duration>,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Memory budget in bytes for the work list and the kept boxes (then Pending).
    pub max_memory: Option<u64>,
    /// Who separates the paver's chunks (`None`: this process's threads); see
    /// [`gough_core::ChunkRunner`].
    pub runner: Option<std::sync::Arc<dyn gough_core::ChunkRunner>>,
    /// Bisections of an undecided rest before its pieces are separated
    /// ([`gough_core::PaveOptions::split_levels`]); `None`: [`PavingOptions::default_split_levels`].
    pub split_levels: Option<u32>,
}

impl PavingOptions {
    /// The split levels used when [`PavingOptions::split_levels`] is `None`: 1 (Alg. A) for
    /// the paper's plain method and for robots with joint limits, whose cone contractions
    /// pay at every level; 2 otherwise (the last separation before eps is skipped: for the
    /// shells and det J this takes fewer separations for as tight a bracket).
    #[must_use]
    pub fn default_split_levels(&self, robot: &Robot) -> u32 {
        match self.target {
            PavingTarget::Workspace(WorkspaceMethod::Plain) => 1,
            PavingTarget::Workspace(_) if robot.has_joint_limits() => 1,
            _ => 2,
        }
    }

    /// Defaults for `target`: eps 2 mm, breadth-first, 10⁷ boxes, no time limit, all cores.
    #[must_use]
    pub fn new(target: PavingTarget) -> Self {
        Self {
            target,
            eps: DEFAULT_EPS,
            order: Order::BreadthFirst,
            max_boxes: Some(DEFAULT_MAX_BOXES),
            time_limit: None,
            threads: 0,
            max_memory: None,
            runner: None,
            split_levels: None,
        }
    }
}

/// A safe default memory budget: half of the physical memory or of the address-space limit,
/// whichever is smaller (Linux `/proc`; 4 GiB where neither can be read).
#[must_use]
pub fn default_max_memory() -> u64 {
    let field = |text: &str, key: &str, col: usize| -> Option<u64> {
        text.lines()
            .find(|l| l.starts_with(key))?
            .split_whitespace()
            .nth(col)?
            .parse()
            .ok()
    };
    let phys = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| field(&t, "MemTotal:", 1))
        .map(|kb| kb * 1024);
    let limit = std::fs::read_to_string("/proc/self/limits")
        .ok()
        .and_then(|t| field(&t, "Max address space", 3));
    [phys, limit]
        .into_iter()
        .flatten()
        .min()
        .map_or(4 << 30, |b| b / 2)
}

/// Depth of the cover of an orientation set whose default regions are hulled (64 sub-boxes).
pub const SET_REGION_DEPTH: u32 = 6;

/// Default stop width of the pavings (mm).
pub const DEFAULT_EPS: f64 = 2.0;
/// Default box budget of the pavings.
pub const DEFAULT_MAX_BOXES: u64 = 10_000_000;

/// Options of [`Model::paper_msfs`] (the paper's Alg. A + B + C).
#[derive(Clone, Debug)]
pub struct PaperOptions {
    /// Alg. A stop width (mm).
    pub eps: f64,
    /// det J enclosure of its Alg. A.
    pub det_method: DetMethod,
    /// Initial guess box (default: a cube around the largest inner box).
    pub guess: Option<IntervalBox>,
    /// Worker threads (0 = all cores).
    pub threads: usize,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            eps: DEFAULT_EPS,
            det_method: DetMethod::Bernstein,
            guess: None,
            threads: 0,
        }
    }
}

/// A region `[[x0, x1], [y0, y1], [z0, z1]]` (mm).
pub type Region = [[f64; 2]; 3];

/// How the orientation was given, and its enclosure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct OrientationInfo {
    /// E.g. `euler zyx (phi=10, theta=5, psi=0) deg`.
    pub label: String,
    /// Midpoint matrix, rows.
    pub matrix: [[f64; 3]; 3],
    /// Interval enclosure `[lo, hi]` of each entry, rows.
    pub matrix_enclosure: [[[f64; 2]; 3]; 3],
}

/// `[vol(Inner), vol(Inner ∪ Boundary ∪ Pending)]` (mm³), a certified bracket of vol(S ∩ region).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct VolumeBracket {
    pub inner: f64,
    pub inner_plus_boundary: f64,
}

/// Summary of a paving: everything of the JSON output but the boxes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PavingReport {
    pub schema_version: u32,
    /// `"workspace"` or `"singularity"`.
    pub command: String,
    pub robot: Robot,
    pub orientation: OrientationInfo,
    pub region: Region,
    pub region_is_default: bool,
    /// Which default region was used (`"upper component"`, or `"whole workspace"` when the
    /// upper component is empty); absent for a region given by the caller.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region_default: Option<RegionDefault>,
    pub eps: f64,
    pub method: String,
    pub order: Order,
    /// Bisections of an undecided box before its pieces were separated (1 in files written
    /// before this field existed).
    #[serde(default = "one_split_level")]
    pub split_levels: u32,
    /// Worker threads that ran.
    pub threads: usize,
    pub counts: Counts,
    pub volume: VolumeBracket,
    /// No box is Pending.
    pub converged: bool,
    /// Boxes separated.
    pub processed: u64,
    pub elapsed_s: f64,
    /// Why the paving is degenerate, e.g. det J ≡ 0: the region is one Boundary box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The orientation set, when the paving is over one (`orientation` then encloses it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_set: Option<OrientationSet>,
    /// `"total"` or `"inclusive"`: the workspace over the set (workspace pavings over a set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<SetMode>,
    /// Singularity pavings: `counts` under the names of what they count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_named: Option<SingularCounts>,
    /// Singularity pavings: `volume` as the bracket of the volume of {det J > 0}.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume_named: Option<SingularVolume>,
}

fn one_split_level() -> u32 {
    1
}

/// The counts of a singularity paving by what they count (the `counts` inner, outer, boundary,
/// pending).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct SingularCounts {
    pub det_j_positive: u64,
    pub det_j_negative: u64,
    pub may_vanish: u64,
    pub pending: u64,
}

/// The volume bracket of {det J > 0} (`[volume.inner, volume.inner_plus_boundary]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SingularVolume {
    pub det_j_positive: [f64; 2],
}

/// One output box of a paving, as written to files.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PavedBox {
    pub class: Status,
    /// Bisection depth.
    pub depth: u32,
    /// `[x0, x1, y0, y1, z0, z1]` (mm).
    #[serde(rename = "box")]
    pub bounds: [f64; 6],
}

impl PavedBox {
    /// From a paver box (`−0` printed as `0`).
    #[must_use]
    pub fn new(b: &IntervalBox, class: Status, depth: u32) -> Self {
        let e = b.edges();
        let bounds = std::array::from_fn(|k| {
            let v = if k % 2 == 0 {
                e[k / 2].inf()
            } else {
                e[k / 2].sup()
            };
            v + 0.0
        });
        Self {
            class,
            depth,
            bounds,
        }
    }
    /// The box (refused when a bound is not finite or inverted).
    pub fn interval_box(&self) -> Result<IntervalBox, gough_core::BoxError> {
        let b = self.bounds;
        IntervalBox::from_bounds(&[(b[0], b[1]), (b[2], b[3]), (b[4], b[5])])
    }
}

/// A paving kept in memory. Serialised, it is the `--output` JSON file: `boxes` (as
/// [`PavedBox`] records) then the summary's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Paving {
    /// `(box, class, depth)`.
    #[serde(with = "paved_boxes")]
    #[schemars(with = "Vec<PavedBox>")]
    pub boxes: Vec<(IntervalBox, Status, u32)>,
    #[serde(flatten)]
    pub report: PavingReport,
}

impl Paving {
    /// Boxes of one class.
    pub fn of_class(&self, class: Status) -> impl Iterator<Item = &IntervalBox> {
        self.boxes
            .iter()
            .filter(move |b| b.1 == class)
            .map(|(b, _, _)| b)
    }
}

/// `(box, class, depth)` lists as [`PavedBox`] records.
mod paved_boxes {
    use super::PavedBox;
    use gough_core::{IntervalBox, Status};
    use serde::ser::SerializeSeq;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(
        v: &[(IntervalBox, Status, u32)],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for (b, c, d) in v {
            seq.serialize_element(&PavedBox::new(b, *c, *d))?;
        }
        seq.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(IntervalBox, Status, u32)>, D::Error> {
        Vec::<PavedBox>::deserialize(d)?
            .into_iter()
            .map(|p| {
                p.interval_box()
                    .map(|b| (b, p.class, p.depth))
                    .map_err(serde::de::Error::custom)
            })
            .collect()
    }
}

/// A radius bracket (mm): `hi` is `null` for the paper's method (it proves no upper bound).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Radius {
    pub lo: f64,
    pub hi: Option<f64>,
}

/// The certified MSFS's part of [`MsfsReport`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CertifiedResult {
    /// Some centre of the region admits a ball.
    pub feasible: bool,
    pub center: Option<[f64; 3]>,
    /// Proved: `B(center, lo)` is in W and free of det J = 0; no centre admits more than `hi`.
    pub radius: Option<Radius>,
    /// `hi`, also when no centre is feasible.
    pub radius_upper_bound: Option<f64>,
    pub tol: f64,
    /// `hi − lo ≤ tol` was reached.
    pub converged: bool,
    /// Touching constraints as text (`leg 3 at rho_max`, `singularity`, `region z max`).
    pub active: Vec<String>,
    /// Their touching points (same order).
    pub touching_points: Vec<[f64; 3]>,
    /// The same, typed.
    pub constraints: Vec<Active>,
    /// det J = 0 meets the workspace near the region (over an orientation set always true:
    /// the singular set is examined by the ball proofs only, and `singular_cover_boxes` is 0).
    pub singular_relevant: bool,
    pub singular_cover_boxes: usize,
    /// Centre boxes processed.
    pub center_boxes: u64,
    /// Why no centre is feasible, when it is not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl CertifiedResult {
    /// The final answer "no admissible ball": det J vanishes identically (`reason` says where).
    fn det_zero(tol: f64, reason: String) -> Self {
        Self {
            feasible: false,
            center: None,
            radius: None,
            radius_upper_bound: None,
            tol,
            converged: true,
            active: Vec::new(),
            touching_points: Vec::new(),
            constraints: Vec::new(),
            singular_relevant: true,
            singular_cover_boxes: 0,
            center_boxes: 0,
            reason: Some(reason),
        }
    }
}

/// The paper's Alg. A + B + C part of [`MsfsReport`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PaperResult {
    pub feasible: bool,
    pub center: Option<[f64; 3]>,
    /// `lo` = the paper's `r_f`; `hi` null.
    pub radius: Option<Radius>,
    pub paper_radius: Option<f64>,
    pub eps: f64,
    /// Whether the centre is proved inside W (`null`: undecided).
    pub center_in_workspace: Option<bool>,
    /// Alg. C's guess boxes.
    pub guess_boxes: Vec<Region>,
    /// Boundary boxes used (workspace + singularity).
    pub boundary_boxes: usize,
    pub note: String,
    /// Why no centre is feasible, when it is not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Result of a method, tagged by `method` in JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum MsfsResult {
    Certified(CertifiedResult),
    Paper(PaperResult),
}

/// An MSFS run: the `gough msfs --output` JSON document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MsfsReport {
    pub schema_version: u32,
    /// `"msfs"`.
    pub command: String,
    #[serde(flatten)]
    pub result: MsfsResult,
    pub robot: Robot,
    pub orientation: OrientationInfo,
    pub region: Region,
    pub region_is_default: bool,
    /// Which default region was used (`"upper component"`, or `"whole workspace"` when the
    /// upper component is empty); absent for a region given by the caller.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region_default: Option<RegionDefault>,
    /// The ball, not only its centre, must lie in the region.
    pub ball_in_region: bool,
    /// Worker threads that ran.
    pub threads: usize,
    pub elapsed_s: f64,
    /// The orientation set, when the MSFS is over one (`orientation` then encloses it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_set: Option<OrientationSet>,
}

impl MsfsReport {
    /// The centre, when feasible.
    #[must_use]
    pub fn center(&self) -> Option<[f64; 3]> {
        match &self.result {
            MsfsResult::Certified(c) => c.center,
            MsfsResult::Paper(p) => p.center,
        }
    }
    /// The radius bracket, when feasible.
    #[must_use]
    pub fn radius(&self) -> Option<Radius> {
        match &self.result {
            MsfsResult::Certified(c) => c.radius,
            MsfsResult::Paper(p) => p.radius,
        }
    }
    /// Touching points (certified method only).
    #[must_use]
    pub fn touching_points(&self) -> &[[f64; 3]] {
        match &self.result {
            MsfsResult::Certified(c) => &c.touching_points,
            MsfsResult::Paper(_) => &[],
        }
    }
    /// Finished: bracket within tol, or infeasibility proved (the paper's method always).
    #[must_use]
    pub fn converged(&self) -> bool {
        match &self.result {
            MsfsResult::Certified(c) => c.converged,
            MsfsResult::Paper(_) => true,
        }
    }
}

/// A box's bounds as a [`Region`] (`−0` as `0`).
#[must_use]
pub fn region_of(b: &IntervalBox) -> Region {
    let e = b.edges();
    std::array::from_fn(|k| [e[k].inf() + 0.0, e[k].sup() + 0.0])
}

impl OrientationInfo {
    /// From an orientation.
    #[must_use]
    pub fn new(o: &Orientation) -> Self {
        Self {
            label: o.label.clone(),
            matrix: o.mid(),
            matrix_enclosure: o.q.map(|r| r.map(|e| [e.inf() + 0.0, e.sup() + 0.0])),
        }
    }
}

fn positive(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::Option(format!(
            "{name} must be a positive number of mm, got {v}"
        )))
    }
}

/// Keeps every box but the Outer ones (unless asked), and passes the stop hook on.
struct Keep<'a> {
    boxes: Vec<(IntervalBox, Status, u32)>,
    outer: bool,
    inner: &'a mut dyn Sink,
}
impl Sink for Keep<'_> {
    fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
        if s != Status::Outer || self.outer {
            self.boxes.push((*b, s, d));
        }
        self.inner.push(b, s, d);
    }
    fn progress(&mut self, p: &gough_core::Progress) {
        self.inner.progress(p);
    }
    fn stop(&mut self) -> bool {
        self.inner.stop()
    }
    fn checkpoint(&mut self, state: &dyn Fn() -> PaveState) -> Flow {
        self.inner.checkpoint(state)
    }
    fn retained_bytes(&self) -> u64 {
        (self.boxes.capacity() * std::mem::size_of::<(IntervalBox, Status, u32)>()) as u64
            + self.inner.retained_bytes()
    }
}

/// Stops the paving when the work list and the kept boxes would outgrow `limit` bytes.
struct MemoryGuard<'a> {
    inner: &'a mut dyn Sink,
    limit: Option<u64>,
    waiting: u64,
    tripped: bool,
}
impl Sink for MemoryGuard<'_> {
    fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
        self.inner.push(b, s, d);
    }
    fn progress(&mut self, p: &gough_core::Progress) {
        self.waiting = p.waiting;
        self.inner.progress(p);
    }
    fn stop(&mut self) -> bool {
        let used = self.waiting * WORK_ITEM_BYTES + self.inner.retained_bytes();
        // A chunk can double what waits: keep that much head-room.
        if self.limit.is_some_and(|l| used.saturating_mul(2) > l) {
            self.tripped = true;
        }
        self.tripped || self.inner.stop()
    }
    fn checkpoint(&mut self, state: &dyn Fn() -> PaveState) -> Flow {
        self.inner.checkpoint(state)
    }
    fn retained_bytes(&self) -> u64 {
        self.inner.retained_bytes()
    }
}

/// Added when a search could not end and det J ≡ 0 holds at the identity orientation.
pub const ARCH_HINT: &str = "det J vanishes identically at the identity orientation: the robot \
                             is probably architecturally singular (singular at every pose)";

/// Result of [`Model::pave_resumable`].
#[derive(Clone, Debug)]
pub enum PavingRun {
    /// The paving ended: its report.
    Finished(Box<PavingReport>),
    /// The sink asked to stop at a checkpoint: the paver's state to resume from.
    Suspended(PaveState),
}

/// Result of [`Model::msfs_resumable`].
#[derive(Clone, Debug)]
pub enum MsfsReportRun {
    /// The search ended: its report.
    Finished(Box<MsfsReport>),
    /// The checkpoint hook asked to stop: the state to resume from.
    Suspended(MsfsState),
}

/// The note of a paving stopped by its memory budget.
pub const MEMORY_NOTE: &str = "stopped at the memory budget: the rest is Pending (a larger \
                               eps, depth-first order or a larger budget goes further)";

impl Model {
    /// A model; `region` `None` means the default region: a box proved to contain the upper
    /// workspace component ([`crate::default_region`]), or, when that component is empty (e.g.
    /// legs pointing downwards), one proved to contain the whole workspace
    /// ([`crate::whole_workspace_region`]); see [`default_region_any`].
    pub fn new(
        robot: Robot,
        orientation: Orientation,
        region: Option<IntervalBox>,
    ) -> Result<Self, ModelError> {
        let workspace = Workspace::new(&robot, &orientation);
        let cubic = DetCubic::new(&robot, &orientation);
        let (region, region_default) = match region {
            Some(r) if r.dim() != 3 || r.is_empty() => {
                return Err(ModelError::Option(
                    "the region must be a non-empty 3-dimensional box".into(),
                ))
            }
            Some(r) => (r, None),
            None => {
                let (r, kind) = default_region_any(&workspace)?;
                (r, Some(kind))
            }
        };
        let exact = det_identically_zero(&robot, &orientation);
        let det_zero = exact == Some(true);
        let arch_hint =
            exact.is_none() && det_identically_zero(&robot, &Orientation::identity()) == Some(true);
        Ok(Self {
            robot,
            orientation,
            workspace,
            cubic,
            region,
            region_default,
            det_zero,
            arch_hint,
            set: None,
        })
    }

    /// A model over an orientation set: workspace pavings give the total or inclusive
    /// orientation workspace (`mode`), singularity pavings the sign of det J over box × set.
    /// `region` `None` means the hull of the default regions of the set's sub-boxes at depth
    /// [`SET_REGION_DEPTH`]: each contains `W(Q) ∩ {z ≥ max_i c_i,z(Q)}` for every Q of its
    /// sub-box (interval centres), so the hull contains the upper component of the inclusive
    /// workspace, hence of the total one. When every sub-box's upper component is empty, the
    /// hull of boxes proved to contain the whole workspace of each sub-box (every component).
    /// For a family of robots every claim holds for every member (the MSFS over the set too).
    pub fn with_orientation_set(
        robot: Robot,
        set: OrientationSet,
        mode: SetMode,
        region: Option<IntervalBox>,
    ) -> Result<Self, ModelError> {
        // A family is fine: the tree's enclosures and the sub-boxes' default regions take the
        // family's intervals (the cut at max_i inf c_i,z), so they hold for every member.
        let tree = Arc::new(SetTree::new(&robot, set));
        let (region, region_default) = match region {
            Some(r) => (Some(r), None),
            None => {
                let (r, kind) = set_default_region(&robot, &set, &tree)?;
                (Some(r), Some(kind))
            }
        };
        // The enclosure of the whole set (thin for a degenerate set, so that the exact
        // det J ≡ 0 test applies there as for one orientation).
        let orientation = set.enclose(&set.angles());
        let mut m = Self::new(robot, orientation, region)?;
        m.region_default = region_default;
        m.set = Some(SetModel { set, mode, tree });
        Ok(m)
    }

    /// The orientation set and its mode, for a model built by [`Model::with_orientation_set`].
    #[must_use]
    pub fn orientation_set(&self) -> Option<(&OrientationSet, SetMode)> {
        self.set.as_ref().map(|s| (&s.set, s.mode))
    }

    /// Nodes of the orientation set's tree built so far (0 without a set).
    #[must_use]
    pub fn set_nodes(&self) -> u64 {
        self.set.as_ref().map_or(0, |s| s.tree.nodes())
    }

    /// Refuses passive-joint limits, and a family of robots (the paper's method).
    fn refuse_family(&self) -> Result<(), ModelError> {
        refuse_joints(&self.robot)?;
        if self.robot.is_family() {
            Err(ModelError::Option(FAMILY_UNSUPPORTED.into()))
        } else {
            Ok(())
        }
    }

    /// det J is proved to vanish identically at this orientation (see [`crate::exact`]).
    #[must_use]
    pub fn det_identically_zero(&self) -> bool {
        self.det_zero
    }

    #[must_use]
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    #[must_use]
    pub fn orientation(&self) -> &Orientation {
        &self.orientation
    }
    /// The workspace predicate (shells at this orientation).
    #[must_use]
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }
    /// det J as a cubic in the position.
    #[must_use]
    pub fn cubic(&self) -> &DetCubic {
        &self.cubic
    }
    #[must_use]
    pub fn region(&self) -> &IntervalBox {
        &self.region
    }
    #[must_use]
    pub fn region_is_default(&self) -> bool {
        self.region_default.is_some()
    }
    /// Which default region the model uses, `None` for a region given by the caller.
    #[must_use]
    pub fn region_default(&self) -> Option<RegionDefault> {
        self.region_default
    }

    /// The separator a paving of `target` uses.
    #[must_use]
    pub fn separator(&self, target: PavingTarget) -> Box<dyn Separator + '_> {
        if let Some(s) = &self.set {
            return match target {
                PavingTarget::Workspace(_) => Box::new(SetWorkspaceSep::new(&s.tree, s.mode)),
                PavingTarget::Singularity(method) => Box::new(SepFromTest(SetSingularity {
                    tree: &s.tree,
                    method,
                })),
            };
        }
        match target {
            PavingTarget::Workspace(m) => self.workspace.separator(m),
            PavingTarget::Singularity(m) => Box::new(SepFromTest(self.singularity(m))),
        }
    }

    /// The det J sign test with enclosure `method`.
    #[must_use]
    pub fn singularity(&self, method: DetMethod) -> Singularity {
        Singularity {
            robot: self.robot.clone(),
            q: self.orientation.q,
            cubic: self.cubic.clone(),
            method,
        }
    }

    /// Paves the region, streaming every box to `sink`; returns the summary.
    pub fn pave(
        &self,
        opts: &PavingOptions,
        sink: &mut dyn Sink,
    ) -> Result<PavingReport, ModelError> {
        /// Never suspends, whatever the sink's own checkpoint says.
        struct NoCheckpoint<'a>(&'a mut dyn Sink);
        impl Sink for NoCheckpoint<'_> {
            fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
                self.0.push(b, s, d);
            }
            fn progress(&mut self, p: &gough_core::Progress) {
                self.0.progress(p);
            }
            fn stop(&mut self) -> bool {
                self.0.stop()
            }
            fn retained_bytes(&self) -> u64 {
                self.0.retained_bytes()
            }
        }
        match self.pave_resumable(opts, &mut NoCheckpoint(sink), None)? {
            PavingRun::Finished(r) => Ok(*r),
            PavingRun::Suspended(_) => unreachable!("the sink never suspends"),
        }
    }

    /// [`Model::pave`] that offers its state to [`Sink::checkpoint`] between chunks, and may
    /// continue from a state saved by a run of the same model and options (`resume`): the boxes
    /// streamed are then the rest of the uninterrupted run's, and the report is its report.
    pub fn pave_resumable(
        &self,
        opts: &PavingOptions,
        sink: &mut dyn Sink,
        resume: Option<PaveState>,
    ) -> Result<PavingRun, ModelError> {
        positive("eps", opts.eps)?;
        if self.set.is_some() {
            match opts.target {
                PavingTarget::Workspace(WorkspaceMethod::Plain) => {
                    return Err(ModelError::Option(
                        "over an orientation set the workspace is paved with the contract \
                         method only (--method plain is not available)"
                            .into(),
                    ))
                }
                PavingTarget::Singularity(DetMethod::Paper) => {
                    return Err(ModelError::Option(
                        "over an orientation set det J is enclosed by its cubic (bernstein, \
                         centered or natural), not the paper's 6x6 determinant"
                            .into(),
                    ))
                }
                _ => {}
            }
        }
        let degenerate = matches!(opts.target, PavingTarget::Singularity(_)) && self.det_zero;
        let split_levels = opts
            .split_levels
            .unwrap_or_else(|| opts.default_split_levels(&self.robot))
            .clamp(1, gough_core::MAX_SPLIT_LEVELS);
        let mut memory_stop = false;
        let s = if degenerate {
            // det J ≡ 0: the whole region is the singular set; one Boundary box says so.
            let start = Instant::now();
            sink.push(&self.region, Status::Boundary, 0);
            PaveSummary {
                counts: Counts {
                    boundary: 1,
                    ..Counts::default()
                },
                volume_inner: point(0.0),
                volume_boundary: self.region.volume(),
                volume_pending: point(0.0),
                processed: 0,
                peak_waiting: 0,
                converged: true,
                elapsed: start.elapsed(),
                threads: resolve_threads(opts.threads),
            }
        } else {
            let sep = self.separator(opts.target);
            let popts = PaveOptions {
                eps: opts.eps,
                order: opts.order,
                max_boxes: opts.max_boxes,
                time_budget: opts.time_limit,
                threads: opts.threads,
                runner: opts.runner.clone(),
                split_levels,
            };
            let mut guard = MemoryGuard {
                inner: sink,
                limit: opts.max_memory,
                waiting: 0,
                tripped: false,
            };
            let run = pave_resumable(&self.region, resume, sep.as_ref(), &popts, &mut guard)?;
            memory_stop = guard.tripped;
            match run {
                PaveRun::Finished(s) => s,
                PaveRun::Suspended(st) => return Ok(PavingRun::Suspended(st)),
            }
        };
        let (inner, all) = s.volume_bracket();
        Ok(PavingRun::Finished(Box::new(PavingReport {
            schema_version: SCHEMA_VERSION,
            command: opts.target.command().into(),
            robot: self.robot.clone(),
            orientation: OrientationInfo::new(&self.orientation),
            region: region_of(&self.region),
            region_is_default: self.region_default.is_some(),
            region_default: self.region_default,
            eps: opts.eps,
            method: opts.target.method_name().into(),
            order: opts.order,
            split_levels,
            threads: s.threads,
            counts: s.counts,
            volume: VolumeBracket {
                inner,
                inner_plus_boundary: all,
            },
            converged: s.converged,
            processed: s.processed,
            elapsed_s: s.elapsed.as_secs_f64(),
            note: if degenerate {
                Some(DET_ZERO_REASON.to_string())
            } else if memory_stop {
                Some(MEMORY_NOTE.to_string())
            } else {
                (!s.converged
                    && self.arch_hint
                    && matches!(opts.target, PavingTarget::Singularity(_)))
                .then(|| ARCH_HINT.to_string())
            },
            orientation_set: self.set.as_ref().map(|s| s.set),
            mode: self
                .set
                .as_ref()
                .filter(|_| matches!(opts.target, PavingTarget::Workspace(_)))
                .map(|s| s.mode),
            counts_named: matches!(opts.target, PavingTarget::Singularity(_)).then_some(
                SingularCounts {
                    det_j_positive: s.counts.inner,
                    det_j_negative: s.counts.outer,
                    may_vanish: s.counts.boundary,
                    pending: s.counts.pending,
                },
            ),
            volume_named: matches!(opts.target, PavingTarget::Singularity(_)).then_some(
                SingularVolume {
                    det_j_positive: [inner, all],
                },
            ),
        })))
    }

    /// Paves the region and keeps the boxes (Outer ones only with `keep_outer`); `observer`
    /// sees every box and progress, and may stop the run.
    pub fn paving(
        &self,
        opts: &PavingOptions,
        keep_outer: bool,
        observer: &mut dyn Sink,
    ) -> Result<Paving, ModelError> {
        let mut keep = Keep {
            boxes: Vec::new(),
            outer: keep_outer,
            inner: observer,
        };
        let report = self.pave(opts, &mut keep)?;
        Ok(Paving {
            boxes: keep.boxes,
            report,
        })
    }

    fn msfs_report(
        &self,
        result: MsfsResult,
        ball_in_region: bool,
        threads: usize,
        start: Instant,
    ) -> MsfsReport {
        MsfsReport {
            schema_version: SCHEMA_VERSION,
            command: "msfs".into(),
            result,
            robot: self.robot.clone(),
            orientation: OrientationInfo::new(&self.orientation),
            region: region_of(&self.region),
            region_is_default: self.region_default.is_some(),
            region_default: self.region_default,
            ball_in_region,
            threads: resolve_threads(threads),
            elapsed_s: start.elapsed().as_secs_f64(),
            orientation_set: self.set.as_ref().map(|s| s.set),
        }
    }

    /// The certified MSFS over centres in the region (see [`crate::msfs`]).
    pub fn msfs(&self, opts: &MsfsOptions) -> Result<MsfsReport, ModelError> {
        match self.msfs_resumable(opts, None, None, &mut |_| Flow::Continue)? {
            MsfsReportRun::Finished(r) => Ok(*r),
            MsfsReportRun::Suspended(_) => unreachable!("the hook never suspends"),
        }
    }

    /// [`Model::msfs`] with checkpoints and resume (see
    /// [`crate::msfs::certified_msfs_resumable`]): `checkpoint` is asked before each centre
    /// box, `resume` is a state saved by a run of the same model and options.
    pub fn msfs_resumable(
        &self,
        opts: &MsfsOptions,
        resume: Option<MsfsState>,
        interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
        checkpoint: &mut dyn FnMut(&dyn Fn() -> MsfsState) -> Flow,
    ) -> Result<MsfsReportRun, ModelError> {
        // Families, joint limits and interference are honoured at one orientation and over a
        // set.
        let start = Instant::now();
        if !(opts.tol.is_finite() && opts.tol > 0.0) {
            return Err(ModelError::Option(format!(
                "tol must be a positive number of mm, got {}",
                opts.tol
            )));
        }
        if let Some(s) = &self.set {
            if resume.is_some() {
                return Err(ModelError::Option(SET_CHECKPOINT_UNSUPPORTED.into()));
            }
            return Ok(MsfsReportRun::Finished(Box::new(
                self.set_msfs(s, opts, start)?,
            )));
        }
        // A family whose nominal member is singular everywhere admits no ball either.
        let nominal_zero = self.robot.is_family()
            && det_identically_zero(&self.robot.nominal(), &self.orientation) == Some(true);
        if self.det_zero || nominal_zero {
            let reason = if self.det_zero {
                DET_ZERO_REASON
            } else {
                FAMILY_DET_ZERO_REASON
            };
            let result = CertifiedResult::det_zero(opts.tol, reason.into());
            return Ok(MsfsReportRun::Finished(Box::new(self.msfs_report(
                MsfsResult::Certified(result),
                opts.ball_in_region,
                opts.threads,
                start,
            ))));
        }
        let r = match certified_msfs_resumable(
            &self.workspace,
            self.cubic.clone(),
            &self.region,
            opts,
            resume,
            interrupt,
            checkpoint,
        )? {
            MsfsRun::Finished(r) => r,
            MsfsRun::Suspended(st) => return Ok(MsfsReportRun::Suspended(st)),
        };
        let result = self.certified_result(r, opts);
        Ok(MsfsReportRun::Finished(Box::new(self.msfs_report(
            MsfsResult::Certified(result),
            opts.ball_in_region,
            opts.threads,
            start,
        ))))
    }

    /// The certified MSFS over the orientation set (see [`crate::msfs::set`]).
    fn set_msfs(
        &self,
        s: &SetModel,
        opts: &MsfsOptions,
        start: Instant,
    ) -> Result<MsfsReport, ModelError> {
        if let Some(a) = identically_singular(&self.robot, &s.set) {
            let e = euler_angles(&s.set, a);
            let result = CertifiedResult::det_zero(
                opts.tol,
                format!(
                    "det J vanishes identically at orientation (phi={}, theta={}, psi={}) deg \
                     of the set (every pose is singular there: Fichter's torsion singularity \
                     or an architecturally singular robot)",
                    e[0], e[1], e[2]
                ),
            );
            return Ok(self.msfs_report(
                MsfsResult::Certified(result),
                opts.ball_in_region,
                opts.threads,
                start,
            ));
        }
        let r = certified_set_msfs(&s.tree, &self.workspace, &self.region, opts)?;
        let result = self.certified_result(r, opts);
        Ok(self.msfs_report(
            MsfsResult::Certified(result),
            opts.ball_in_region,
            opts.threads,
            start,
        ))
    }

    /// The report's part of a certified search.
    fn certified_result(&self, r: Msfs, opts: &MsfsOptions) -> CertifiedResult {
        let feasible = r.center.is_some();
        // No centre proved: a proved infeasibility (hi = −∞), or a bracket [0, hi] when a
        // budget stopped the search or every admissible radius is below tol.
        let bracket = r.hi > f64::NEG_INFINITY;
        let reason = match (feasible, bracket, r.stopped) {
            (true, _, _) => None,
            (false, false, _) => Some(NO_WORKSPACE_REASON.to_string()),
            (false, true, true) if self.arch_hint => Some(format!("{BUDGET_REASON}; {ARCH_HINT}")),
            (false, true, true) => Some(BUDGET_REASON.to_string()),
            (false, true, false) => Some(format!(
                "no centre was proved, and no centre admits a radius above {:.6e} mm (within tol of 0)",
                r.hi
            )),
        };
        CertifiedResult {
            feasible,
            center: r.center,
            radius: bracket.then_some(Radius {
                lo: if feasible { r.lo } else { 0.0 },
                hi: Some(r.hi),
            }),
            radius_upper_bound: r.hi.is_finite().then_some(r.hi),
            tol: opts.tol,
            // Without a centre, the answer is final unless a budget cut the search short.
            converged: r.converged || (!feasible && !r.stopped),
            active: r.active.iter().map(Active::describe).collect(),
            touching_points: r.active.iter().map(Active::point).collect(),
            constraints: r.active,
            singular_relevant: r.singular_relevant,
            singular_cover_boxes: r.singular_cover,
            center_boxes: r.boxes,
            reason,
        }
    }

    /// The paper's Alg. A + B + C (greedy; radius known to about eps).
    pub fn paper_msfs(&self, opts: &PaperOptions) -> Result<MsfsReport, ModelError> {
        self.refuse_family()?;
        if self.set.is_some() {
            return Err(ModelError::Option(SET_PAPER_UNSUPPORTED.into()));
        }
        let start = Instant::now();
        positive("eps", opts.eps)?;
        let sing = self.singularity(opts.det_method);
        let note = "greedy (Alg. B/C): may miss the global optimum; radius is a distance to \
                    boundary boxes, known to about eps";
        let infeasible = |reason: &str| PaperResult {
            feasible: false,
            center: None,
            radius: None,
            paper_radius: None,
            eps: opts.eps,
            center_in_workspace: None,
            guess_boxes: Vec::new(),
            boundary_boxes: 0,
            note: note.into(),
            reason: Some(reason.into()),
        };
        if self.det_zero {
            return Ok(self.msfs_report(
                MsfsResult::Paper(infeasible(DET_ZERO_REASON)),
                false,
                opts.threads,
                start,
            ));
        }
        if let Some(g) = &opts.guess {
            if g.dim() != 3 || !g.intersects(&self.region) {
                return Err(ModelError::Option(
                    "the guess box does not meet the region".into(),
                ));
            }
        }
        // r_f is a distance to boundary boxes: never more than the half-stroke bound.
        let bound = self.robot.max_ball_bound();
        let result = match paper_msfs(
            &self.workspace,
            &sing,
            &self.region,
            opts.eps,
            opts.guess,
            opts.threads,
        ) {
            Err(MsfsError::NoWorkspace) => infeasible(NO_WORKSPACE_REASON),
            Err(e) => return Err(e.into()),
            Ok(r) => PaperResult {
                feasible: true,
                center: Some(r.center),
                radius: Some(Radius {
                    lo: r.radius.min(bound),
                    hi: None,
                }),
                paper_radius: Some(r.radius.min(bound)),
                eps: opts.eps,
                center_in_workspace: r.center_in_workspace,
                guess_boxes: r.guesses.iter().map(region_of).collect(),
                boundary_boxes: r.boundary_boxes,
                note: note.into(),
                reason: None,
            },
        };
        Ok(self.msfs_report(MsfsResult::Paper(result), false, opts.threads, start))
    }
}
