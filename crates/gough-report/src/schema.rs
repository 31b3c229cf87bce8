//! The `gough-report/1` data as Rust types.
//!
//! Every struct rejects unknown keys. Optional sections are `null` (or
//! absent) when not computed; lists default to empty.

use schemars::JsonSchema;
use serde::de::IgnoredAny;
use serde::{Deserialize, Serialize};

/// The schema identifier this crate renders.
pub const SCHEMA: &str = "gough-report/1";

/// A point `[x, y, z]` in mm.
pub type Point = [f64; 3];

/// An axis-aligned box `[x0, x1, y0, y1, z0, z1]` in mm, `x0 <= x1` etc.
pub type Bounds = [f64; 6];

/// The data of one report (`gough-report/1`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "gough-report/1")]
pub struct ReportData {
    /// Always `"gough-report/1"` (see [`SCHEMA`]); another value is an error.
    #[serde(default = "schema_id")]
    pub schema: String,
    /// Title of the page.
    #[serde(default = "default_title")]
    pub title: String,
    /// The robot (six legs).
    pub robot: Option<Robot>,
    /// The platform orientation of the analysis (over an orientation set: an enclosure of
    /// the set).
    pub orientation: Option<Orientation>,
    /// The orientation set, when the analysis is over one, and the workspace shown.
    #[serde(default)]
    pub orientation_set: Option<OrientationSet>,
    /// The search region `[x0, x1, y0, y1, z0, z1]` (mm).
    pub region: Option<Bounds>,
    /// The workspace paving.
    pub workspace: Option<Paving>,
    /// The paving of det J = 0 (its boundary boxes cover the singularity).
    pub singularity: Option<Paving>,
    /// The maximal singularity-free sphere.
    pub msfs: Option<Msfs>,
    /// 2D slices, each an SVG document.
    #[serde(default)]
    pub slices: Vec<Slice>,
    /// Wall-clock times of the computations.
    pub timings: Option<Timings>,
    /// Remarks on the results, e.g. what could not be computed.
    #[serde(default)]
    pub notes: Vec<String>,
}

fn schema_id() -> String {
    SCHEMA.to_string()
}

fn default_title() -> String {
    "gough report".to_string()
}

impl Default for ReportData {
    /// An empty report: the schema, the default title, no sections.
    fn default() -> Self {
        ReportData {
            schema: schema_id(),
            title: default_title(),
            robot: None,
            orientation: None,
            orientation_set: None,
            region: None,
            workspace: None,
            singularity: None,
            msfs: None,
            slices: Vec::new(),
            timings: None,
            notes: Vec::new(),
        }
    }
}

/// A robot: its name and six legs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Name of the robot.
    pub name: String,
    /// Exactly six legs.
    pub legs: Vec<Leg>,
}

/// One leg of the robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Leg {
    /// Base joint `a_i` in the fixed frame (mm).
    pub base: Point,
    /// Platform joint `b_i` in the moving frame (mm).
    pub platform: Point,
    /// Stroke `[rho_min, rho_max]` (mm).
    pub stroke: [f64; 2],
}

/// A platform orientation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Orientation {
    /// How the orientation was given (e.g. `identity`).
    pub label: String,
    /// Rotation matrix, rows (the midpoint of the enclosure).
    pub matrix: [[f64; 3]; 3],
    /// Each entry of the matrix as an enclosing interval `[lo, hi]`, rows.
    pub matrix_enclosure: Option<[[[f64; 2]; 3]; 3]>,
}

/// A set of platform orientations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OrientationSet {
    /// `euler-range` or `tilt-torsion`.
    pub kind: String,
    /// E.g. `euler-range zyx (phi=-5:5, theta=-5:5, psi=-5:5) deg`.
    pub label: String,
    /// The angle ranges `[lo, hi]` (degrees) by name: `phi`, `theta`, `psi` (euler-range) or
    /// `tilt`, `torsion` (tilt-torsion).
    #[serde(default)]
    pub ranges: std::collections::BTreeMap<String, [f64; 2]>,
    /// The workspace shown: `total` (positions reachable with every orientation of the set)
    /// or `inclusive` (with some orientation).
    pub mode: Option<String>,
}

/// One paving (workspace or singularity) and its boxes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Paving {
    /// Stop width (mm).
    pub eps: f64,
    /// Enclosure method (e.g. `contract`, `bernstein`).
    pub method: String,
    /// How many boxes of each class the paving produced.
    pub counts: Counts,
    /// Certified bracket of the volume of the set in the region (mm³).
    pub volume: Volume,
    /// Wall-clock time (s).
    pub elapsed_s: f64,
    /// Boundary boxes (undecided, no wider than eps).
    #[serde(default)]
    pub boundary: Vec<Bounds>,
    /// Inner boxes (proved inside the set).
    #[serde(default)]
    pub inner: Vec<Bounds>,
}

/// Box counts of a paving.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Counts {
    /// Boxes proved inside.
    pub inner: u64,
    /// Boxes proved outside.
    pub outer: u64,
    /// Undecided boxes no wider than eps.
    pub boundary: u64,
    /// Undecided boxes left when a budget stopped the run.
    pub pending: u64,
}

/// Certified volume bracket: vol(S ∩ region) ∈ [inner, inner_plus_boundary].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Volume {
    /// Volume of the inner boxes, rounded down (mm³).
    pub inner: f64,
    /// Volume of the inner, boundary and pending boxes, rounded up (mm³).
    pub inner_plus_boundary: f64,
}

/// The MSFS section: what the report shows of an MSFS result.
///
/// Reading JSON, the other keys of a `gough msfs` document (`robot`,
/// `region`, `centre_boxes`, ...) are accepted and dropped.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = accept_msfs_document_keys)]
pub struct Msfs {
    /// `certified` or `paper`.
    pub method: String,
    /// False when no point of the region is proved inside the workspace.
    pub feasible: bool,
    /// Centre of the ball (mm).
    pub center: Option<Point>,
    /// Radius bracket (mm); the ball is drawn with radius `lo`.
    pub radius: Option<Radius>,
    /// The constraints the ball touches (e.g. `leg 3 at rho_max`).
    #[serde(default)]
    pub active: Vec<String>,
    /// Where the ball touches them (mm).
    #[serde(default)]
    pub touching_points: Vec<Point>,
    /// Whether the bracket reached the tolerance (certified method).
    pub converged: Option<bool>,
    /// Tolerance on the bracket width (mm, certified method).
    pub tol: Option<f64>,
    /// Stop width of the paving (mm, paper method).
    pub eps: Option<f64>,
    /// A remark on the result (e.g. what the paper's method guarantees).
    pub note: Option<String>,
    /// Wall-clock time (s).
    pub elapsed_s: f64,
}

/// A radius bracket `[lo, hi]`; `hi` is `null` when no upper bound is known.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Radius {
    /// Proved lower bound (mm).
    pub lo: f64,
    /// Proved upper bound (mm), if any.
    pub hi: Option<f64>,
}

/// The MSFS section as read from JSON: [`Msfs`] and the keys of a `gough msfs`
/// document that the report does not keep.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // the dropped keys are parsed, never read
struct MsfsDocument {
    method: String,
    feasible: bool,
    center: Option<Point>,
    radius: Option<Radius>,
    #[serde(default)]
    active: Vec<String>,
    #[serde(default)]
    touching_points: Vec<Point>,
    converged: Option<bool>,
    tol: Option<f64>,
    eps: Option<f64>,
    note: Option<String>,
    elapsed_s: f64,
    // Keys of the `gough msfs` document that the report accepts and drops.
    #[schemars(with = "Option<serde_json::Value>")]
    radius_upper_bound: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    singular_relevant: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    singular_cover_boxes: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    centre_boxes: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    paper_radius: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    center_in_workspace: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    guess_boxes: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    boundary_boxes: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    schema_version: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    command: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    robot: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    orientation: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    region: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    region_is_default: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    region_default: Option<IgnoredAny>,
    #[schemars(with = "Option<serde_json::Value>")]
    ball_in_region: Option<IgnoredAny>,
}

impl<'de> Deserialize<'de> for Msfs {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        let d = MsfsDocument::deserialize(de)?;
        Ok(Msfs {
            method: d.method,
            feasible: d.feasible,
            center: d.center,
            radius: d.radius,
            active: d.active,
            touching_points: d.touching_points,
            converged: d.converged,
            tol: d.tol,
            eps: d.eps,
            note: d.note,
            elapsed_s: d.elapsed_s,
        })
    }
}

/// Adds the keys that [`MsfsDocument`] accepts and [`Msfs`] drops to the
/// schema of [`Msfs`].
fn accept_msfs_document_keys(schema: &mut schemars::Schema) {
    let document = schemars::schema_for!(MsfsDocument);
    let extra = document.get("properties").and_then(|p| p.as_object());
    let props = schema.get_mut("properties").and_then(|p| p.as_object_mut());
    if let (Some(props), Some(extra)) = (props, extra) {
        for (key, s) in extra {
            props.entry(key.clone()).or_insert_with(|| s.clone());
        }
    }
}

/// A 2D slice of the results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Slice {
    /// Caption.
    pub title: String,
    /// An `<svg ...>...</svg>` document that loads and runs nothing.
    pub svg: String,
}

/// Wall-clock times (s) of the parts that were computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// Workspace paving.
    pub workspace_s: Option<f64>,
    /// Singularity paving.
    pub singularity_s: Option<f64>,
    /// MSFS.
    pub msfs_s: Option<f64>,
}
