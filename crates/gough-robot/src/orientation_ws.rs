//! The certified orientation workspace at a point: the largest α such that every orientation of
//! a shape of size α keeps the pose in the workspace and non-singular (Jiang–Gosselin's maximal
//! singularity-free orientation workspace).
//!
//! # Problem
//!
//! At a position p, an angle vector θ (a point of an [`OrientationSet`] box) is *feasible* when
//! every leg length `ρ_i(p, Q(θ))` lies in its stroke, `det J(p, Q(θ))` has the sign σ of det
//! J at the shape's centre θ₀, every passive-joint limit holds (`angle(l_i, u) ≤ α` at the base,
//! `angle(l_i, Q w) ≤ α` at the platform, `l_i = p + Q b_i − a_i`) and no checked pair of legs
//! interferes (segment distance at least the mean diameter). For a family of robots
//! (tolerances) θ is feasible when it is so for every member. Shapes, with their norm ν:
//! - **box** at torsion psi: θ = (phi, theta, psi), `Q = Rz(psi)·Ry(theta)·Rx(phi)`,
//!   `ν(θ) = max(|phi|, |theta|)`; shape(α) = `{ν ≤ α}`, θ₀ = (0, 0, psi);
//! - **cone** with torsion [T0, T1]: θ = (a, t, s), `Q = Rz(a)·Ry(t)·Rz(s − a)`, `ν(θ) = t`;
//!   shape(α) = `OrientationSet::tilt_torsion(α, [T0, T1])`, θ₀ = (0, 0, (T0 + T1)/2).
//!
//! With D the domain `{ν ≤ cap}` (cap at most [`BOX_CAP`], [`CONE_CAP`]) and `F ⊆ D` the
//! infeasible angles, the answer is `α* = min(cap, inf { ν(θ) : θ ∈ F })`: every θ with
//! `ν(θ) < α*` is feasible.
//!
//! # Certificate (branch and bound over angle sub-boxes B of D, best-first on `ν_lo(B)`)
//!
//! - **Discard** B when `B ∩ F = ∅` is proved: every `ρ_i²(B)` inside the inward-rounded
//!   `[ρ_min², ρ_max²]`, every limit proved over `Q(B)` ([`JointTest`] and [`InterferenceTest`]
//!   at p, with the shell centres and `Q b_i` enclosed over B; a limit undecided there also in
//!   mean-value form in the angles: `Ctx::joint_mean_value`,
//!   [`InterferenceTest::lower_bound_mean_value`]), and `σ·det J(B) > 0`. For a family
//!   every enclosure holds for every member (`a_i`, `b_i` as intervals, the outer stroke range
//!   from `[inf ρ_min, sup ρ_max]`, the inner one from `[sup ρ_min, inf ρ_max]`). The strokes
//!   and det J are enclosed twice and intersected: the
//!   natural interval form over `Q(B)`, and the mean-value form
//!   `f(θ) ∈ f(θ_m) + Σ_k ∂_k f(B)·(B_k − θ_m,k)` with `∂_k ρ_i² = 2 l_i·(∂Q/∂θ_k b_i)` and
//!   `∂_k det J = Σ_i det(J with row i replaced by [∂_k u_i, ∂_k u_i × (p − a_i)])`
//!   (`u_i = Q b_i`, row i of J is `[l_i, u_i × (p − a_i)]`). Each 6×6 interval determinant
//!   is also enclosed as `det(J·C)/det C` for an f64 matrix C ≈ mid(J)⁻¹ (exact as given).
//! - **Upper bound** U: θ ∈ F proved at one orientation (thin enclosure `set.at(θ)`): a leg with
//!   `ρ_i²` outside the outward-rounded stroke range, a limit proved violated, or
//!   `σ·det J < 0`; then `α* ≤ ν(θ)`. For a family the proof is for one concrete member (the
//!   nominal one or a corner of the tolerances, as an exact robot), or for all members at once;
//!   a violation of the family's enclosure alone proves nothing. A box proved inside F gives
//!   its least-norm point. An f64 heuristic (every constraint in f64) chooses the θ to try.
//! - **Lower bound** L = least `ν_lo` of the boxes left undecided. Boxes with `ν_lo ≥ U` cannot
//!   lower U and are dropped; a box proved inside F has `ν_lo ≥ U`. So a θ with `ν(θ) < L ≤ U`
//!   lies in a discarded box, and is feasible.
//!
//! So `α* ∈ [L, U]`, and the search ends when `U − L ≤ tol`, or, with no violation found, when
//! every box is discarded (then α* = cap, `capped`). A budget ends it with a wider bracket. For a
//! family the enclosure over the members does not shrink with the angles: a box left undecided
//! where a sample orientation is undecided too is not split below `FAMILY_STALL` × `(U − ν_lo)`
//! and stays in L (`stalled`).
//! Before the search: the pose at θ₀ must be proved in the workspace, within its limits, with det
//! J of a proved sign (σ); det J ≡ 0 at an exactly known θ₀ (Fichter's torsion) is decided by
//! [`crate::exact::det_identically_zero`]. Otherwise the answer is `feasible: false`.

use crate::exact::det_identically_zero;
use crate::interference::{closest_params, InterferenceTest};
use crate::joints::JointTest;
use crate::kin::{self, M3};
use crate::orientation_set::{AngleBox, OrientationSet, OrientationSetError};
use crate::robot::Robot;
use gough_core::{iv, point, sq_ranges, Interval, IntervalBox, Verdict as GVerdict};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};
use thiserror::Error;

/// Largest α searched for the box shape (degrees).
pub const BOX_CAP: f64 = 90.0;
/// Largest α searched for the cone shape (degrees; tilt 180° reaches every platform normal).
pub const CONE_CAP: f64 = 180.0;
/// Default bracket width (degrees).
pub const DEFAULT_TOL: f64 = 1e-6;
/// For a family: the constraints (least nominal margin in angle first) whose worst corner
/// member is sought at a candidate orientation.
const WORST_RANKED: usize = 4;
/// For a family: an undecided box with a sample orientation undecided too (the family's
/// enclosure, not the angles, is what is left) is not split once its width is below this
/// fraction of `U − ν_lo`; it then bounds the bracket's lower end, and the search ends when
/// the least key left reaches it.
const FAMILY_STALL: f64 = 0.5;
/// For a family that stalled: the boxes left (least key first) searched for witnesses.
const FAMILY_WITNESS_BOXES: usize = 2000;
/// Default budget of angle boxes.
pub const DEFAULT_MAX_BOXES: u64 = 200_000;

/// Errors of the orientation-workspace search.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OrientationWsError {
    /// An option out of range.
    #[error("{0}")]
    Option(String),
    #[error(transparent)]
    Set(#[from] OrientationSetError),
}

/// The family of orientation sets whose size α is maximised.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Shape {
    /// `(phi, theta) ∈ [−α, α]²` at this psi (degrees), `Q = Rz(psi)·Ry(theta)·Rx(phi)`.
    Box { psi: f64 },
    /// `OrientationSet::tilt_torsion(α, torsion)`: tilt ≤ α, every azimuth, torsion in range.
    Cone { torsion: [f64; 2] },
}

impl Shape {
    /// `"box"` or `"cone"`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Box { .. } => "box",
            Self::Cone { .. } => "cone",
        }
    }

    /// The largest cap of α (degrees).
    #[must_use]
    pub fn max_cap(&self) -> f64 {
        match self {
            Self::Box { .. } => BOX_CAP,
            Self::Cone { .. } => CONE_CAP,
        }
    }

    /// The orientation set of the search domain, shape(cap).
    pub fn domain(&self, cap: f64) -> Result<OrientationSet, OrientationWsError> {
        Ok(match *self {
            Self::Box { psi } => OrientationSet::euler_range([-cap, cap], [-cap, cap], [psi, psi])?,
            Self::Cone { torsion } => OrientationSet::tilt_torsion(cap, torsion)?,
        })
    }

    /// The centre θ₀ (angles of the domain set).
    #[must_use]
    pub fn centre(&self) -> [f64; 3] {
        match *self {
            Self::Box { psi } => [0.0, 0.0, psi],
            Self::Cone { torsion } => [0.0, 0.0, torsion[0] + 0.5 * (torsion[1] - torsion[0])],
        }
    }

    /// ν(θ), exact.
    #[must_use]
    pub fn norm(&self, a: [f64; 3]) -> f64 {
        match self {
            Self::Box { .. } => a[0].abs().max(a[1].abs()),
            Self::Cone { .. } => a[1],
        }
    }

    /// The least ν over a sub-box, exact.
    #[must_use]
    pub fn norm_lo(&self, b: &AngleBox) -> f64 {
        self.norm(self.least_norm_point(b))
    }

    /// A point of the sub-box where ν is least.
    #[must_use]
    pub fn least_norm_point(&self, b: &AngleBox) -> [f64; 3] {
        match self {
            Self::Box { .. } => [0, 1, 2].map(|k| 0.0f64.clamp(b[k][0], b[k][1])),
            Self::Cone { .. } => [b[0][0], b[1][0], b[2][0]],
        }
    }

    /// The point on the way from the centre's axis to `a` where ν is 0 (the start of the
    /// segment searched by the heuristic).
    fn foot(&self, a: [f64; 3]) -> [f64; 3] {
        match self {
            Self::Box { psi } => [0.0, 0.0, *psi],
            Self::Cone { .. } => [a[0], 0.0, a[2]],
        }
    }
}

/// Options of [`orientation_workspace`].
#[derive(Clone, Debug)]
pub struct OrientationWsOptions {
    pub shape: Shape,
    /// Stop when `hi − lo ≤ tol` (degrees).
    pub tol: f64,
    /// Budget of angle boxes (then the bracket so far).
    pub max_boxes: u64,
    /// Time budget (then the bracket so far).
    pub time_limit: Option<Duration>,
    /// Largest α searched (degrees); `None`: [`BOX_CAP`] or [`CONE_CAP`].
    pub cap: Option<f64>,
}

impl OrientationWsOptions {
    /// Defaults: tol [`DEFAULT_TOL`], [`DEFAULT_MAX_BOXES`] boxes, no time limit.
    #[must_use]
    pub fn new(shape: Shape) -> Self {
        Self {
            shape,
            tol: DEFAULT_TOL,
            max_boxes: DEFAULT_MAX_BOXES,
            time_limit: None,
            cap: None,
        }
    }
}

/// A certified bracket of α* (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AlphaBracket {
    pub lo: f64,
    pub hi: f64,
}

/// The constraint a proved-infeasible orientation violates (JSON: tagged by `kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Limit {
    /// Leg `leg` (1-based) shorter than its stroke.
    RhoMin { leg: usize },
    /// Leg `leg` (1-based) longer than its stroke.
    RhoMax { leg: usize },
    /// det J with the sign opposite to the centre's.
    Singularity,
    /// The base joint limit of leg `leg` (1-based).
    BaseJoint { leg: usize },
    /// The platform joint limit of leg `leg` (1-based).
    PlatformJoint { leg: usize },
    /// Legs `legs[0] < legs[1]` (1-based) interfere.
    Interference { legs: [usize; 2] },
}

impl Limit {
    /// `leg 3 at rho_max`, `singularity`.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::RhoMin { leg } => format!("leg {leg} at rho_min"),
            Self::RhoMax { leg } => format!("leg {leg} at rho_max"),
            Self::Singularity => "singularity".into(),
            Self::BaseJoint { leg } => format!("leg {leg} base joint"),
            Self::PlatformJoint { leg } => format!("leg {leg} platform joint"),
            Self::Interference { legs } => format!("legs {}-{} interference", legs[0], legs[1]),
        }
    }
}

/// For a family: whose violation the binding orientation proves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum WitnessMember {
    /// Every member (the family's enclosure is violated as a whole).
    EveryMember,
    /// The nominal member.
    Nominal,
    /// A corner of the tolerances: the nominal member with every value of the legs the
    /// constraint depends on at one end of its bounds.
    Corner,
}

/// Azimuth, tilt and torsion (degrees) of a cone orientation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TiltTorsionAngles {
    pub azimuth: f64,
    pub tilt: f64,
    pub torsion: f64,
}

/// Where the bracket's upper end binds: an orientation proved infeasible, with `ν = alpha.hi`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Binding {
    pub limit: Limit,
    /// `limit` as text.
    pub constraint: String,
    /// Euler angles `[phi, theta, psi]` (degrees; for the cone computed in f64 from the rotation).
    pub euler: [f64; 3],
    /// The cone's own angles (cone only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_torsion: Option<TiltTorsionAngles>,
    /// For a family: the member proved to violate `limit` there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub member: Option<WitnessMember>,
}

/// The `gough orientation --output` document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct OrientationWsReport {
    pub schema_version: u32,
    /// `"orientation"`.
    pub command: String,
    pub robot: Robot,
    /// The position p (mm).
    pub point: [f64; 3],
    pub shape: Shape,
    /// The centre orientation's pose is feasible: in the workspace, det J of a proved sign, and
    /// (cone) no orientation at tilt 0 proved infeasible.
    pub feasible: bool,
    /// Why not, when not feasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Certified: every orientation with ν < lo is feasible; one with ν = hi is proved
    /// infeasible (unless `capped`). Absent when the centre pose is not feasible; `[0, 0]` when
    /// the cone's tilt-0 torsion range already holds an infeasible orientation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<AlphaBracket>,
    /// The largest α searched (degrees).
    pub cap: f64,
    /// No infeasible orientation up to the cap: `alpha = [cap, cap]`.
    pub capped: bool,
    pub tol: f64,
    /// `hi − lo ≤ tol` or capped (false: a budget stopped the search, or `stalled`).
    pub converged: bool,
    /// A family whose bracket is kept wider than `tol` by the enclosure over its members, not
    /// by a budget (a larger budget does not narrow it; a smaller tolerance table does).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stalled: bool,
    /// The orientation proved infeasible at `alpha.hi`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binding: Option<Binding>,
    /// The sign of det J at the centre orientation (+1 / −1), when proved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub det_sign: Option<i8>,
    /// Angle boxes processed.
    pub boxes: u64,
    pub elapsed_s: f64,
}

/// A sub-box's class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum AngleClass {
    /// Every orientation feasible.
    Inside,
    /// Some leg out of its stroke, or a pose limit violated, at every orientation.
    Outside,
    /// det J of the sign opposite to the centre's at every orientation (legs not proved out).
    Singular,
    /// Undecided.
    Boundary,
}

/// A certified 2D paving of a slice of angles: box shape (phi, theta) at psi; cone (azimuth,
/// tilt) at torsion T0.
#[derive(Clone, Debug, PartialEq)]
pub struct AnglePaving {
    /// `([[u0, u1], [v0, v1]], class)`.
    pub cells: Vec<([[f64; 2]; 2], AngleClass)>,
    /// The slice was cut short by its cell budget (the rest is Boundary).
    pub truncated: bool,
}

/// Result of one sub-box test.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Verdict {
    Inside,
    Out(Limit),
    /// Undecided, with the smear `Σ |∂_k f|·wid(B_k)` of the undecided constraints per angle
    /// (the split heuristic).
    Unknown([f64; 3]),
}

fn mag(x: Interval) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.inf().abs().max(x.sup().abs())
    }
}

/// Right preconditioning of an interval 6×6 matrix `A`: `C ≈ mid(A)⁻¹` (f64, taken as exact),
/// `B ⊇ A·C`, and `det C` enclosed; then `det A = det(A·C) / det C ∈ det6(B) / det C` for every
/// real `A` of the enclosure. `B` is near the identity, so its expansion loses far less to
/// cancellation than that of `A` near a singularity. Replacing row i of A by r replaces row i
/// of A·C by r·C.
struct Precond {
    c: [[Interval; 6]; 6],
    b: [[Interval; 6]; 6],
    det_c: Interval,
}

impl Precond {
    fn new(a: &[[Interval; 6]; 6]) -> Option<Self> {
        let m = a.map(|r| r.map(|e| e.mid()));
        let inv = invert6(&m)?;
        let c = inv.map(|r| r.map(point));
        let det_c = kin::det6(&c);
        if !(det_c.inf() > 0.0 || det_c.sup() < 0.0) {
            return None;
        }
        let b = std::array::from_fn(|i| Self::times(&c, &a[i]));
        Some(Self { c, b, det_c })
    }

    /// `r·C`.
    fn times(c: &[[Interval; 6]; 6], r: &[Interval; 6]) -> [Interval; 6] {
        std::array::from_fn(|col| {
            let mut acc = point(0.0);
            for (k, rk) in r.iter().enumerate() {
                acc += *rk * c[k][col];
            }
            acc
        })
    }

    fn det(&self) -> Interval {
        kin::det6(&self.b) / self.det_c
    }

    /// det of A with row i replaced by r.
    fn det_with_row(&self, i: usize, r: &[Interval; 6]) -> Interval {
        let mut b = self.b;
        b[i] = Self::times(&self.c, r);
        kin::det6(&b) / self.det_c
    }
}

/// f64 inverse by Gauss–Jordan with partial pivoting (a heuristic preconditioner).
fn invert6(m: &[[f64; 6]; 6]) -> Option<[[f64; 6]; 6]> {
    let mut a = *m;
    let mut inv = [[0.0; 6]; 6];
    for (i, r) in inv.iter_mut().enumerate() {
        r[i] = 1.0;
    }
    for col in 0..6 {
        let p = (col..6).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[p][col] == 0.0 || !a[p][col].is_finite() {
            return None;
        }
        a.swap(p, col);
        inv.swap(p, col);
        let d = a[col][col];
        for k in 0..6 {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for r in 0..6 {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    let (ac, ic) = (a[col], inv[col]);
                    for k in 0..6 {
                        a[r][k] -= f * ac[k];
                        inv[r][k] -= f * ic[k];
                    }
                }
            }
        }
    }
    inv.iter().flatten().all(|v| v.is_finite()).then_some(inv)
}

/// The robot at p, with the shape's set and σ. For a family, `a_i`, `b_i` and the stroke ranges
/// are enclosures over every member (`outer` ⊇ and `inner` ⊆ every member's `[ρ_min², ρ_max²]`).
struct Ctx<'a> {
    robot: &'a Robot,
    shape: Shape,
    cap: f64,
    set: OrientationSet,
    p: [Interval; 3],
    /// p as a point box.
    px: IntervalBox,
    /// `a_i`.
    a: [[Interval; 3]; 6],
    /// `p − a_i`.
    pa: [[Interval; 3]; 6],
    b: [[Interval; 3]; 6],
    outer: [Interval; 6],
    inner: [Interval; 6],
    sigma: f64,
    /// Joint limits or an interference check.
    limits: bool,
    /// The joint limits and interference pairs (f64 heuristics).
    pose_limits: Vec<Limit>,
    family: bool,
}

/// The enclosures of one box that the mean-value forms use.
struct MeanValue<'a> {
    q: &'a M3<Interval>,
    qm: &'a M3<Interval>,
    l: &'a [[Interval; 3]; 6],
    lm: &'a [[Interval; 3]; 6],
    d: &'a [M3<Interval>; 3],
    du: &'a [[[Interval; 3]; 6]; 3],
    off: &'a [Interval; 3],
    vary: &'a [usize],
}

/// What the pose limits say over an interval rotation.
enum LimitsVerdict {
    Inside,
    Out(Limit),
    /// The limits not decided.
    Unknown(Vec<Limit>),
}

fn dot(a: [Interval; 3], b: [Interval; 3]) -> Interval {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn row(u: [Interval; 3], l: [Interval; 3], pa: [Interval; 3]) -> [Interval; 6] {
    let m = kin::cross(u, pa);
    [l[0], l[1], l[2], m[0], m[1], m[2]]
}

fn meet(a: Interval, b: Interval) -> Interval {
    let m = a.intersection(b);
    if m.is_empty() {
        // Both contain the exact value, so they meet; keep one if rounding says otherwise.
        a
    } else {
        m
    }
}

impl<'a> Ctx<'a> {
    fn new(
        robot: &'a Robot,
        shape: Shape,
        cap: f64,
        p: [f64; 3],
    ) -> Result<Self, OrientationWsError> {
        let set = shape.domain(cap)?;
        let pi = p.map(point);
        // Outer range from [inf ρ_min, sup ρ_max] (rounded outward), inner range from
        // [sup ρ_min, inf ρ_max] (rounded inward), as in `Workspace::new`.
        let both: [(Interval, Interval); 6] = std::array::from_fn(|i| {
            let [lo, hi] = robot.legs[i].stroke_iv();
            (
                sq_ranges(lo.inf(), hi.sup()).0,
                sq_ranges(lo.sup(), hi.inf()).1,
            )
        });
        let a: [[Interval; 3]; 6] = std::array::from_fn(|i| kin::base(&robot.legs[i]));
        Ok(Self {
            robot,
            shape,
            cap,
            set,
            p: pi,
            px: IntervalBox::new(&pi)
                .map_err(|e| OrientationWsError::Option(format!("the point: {e}")))?,
            a,
            pa: std::array::from_fn(|i| [0, 1, 2].map(|k| pi[k] - a[i][k])),
            b: std::array::from_fn(|i| kin::platform(&robot.legs[i])),
            outer: both.map(|r| r.0),
            inner: both.map(|r| r.1),
            sigma: 1.0,
            limits: robot.has_limits(),
            pose_limits: constraints(robot)
                .into_iter()
                .filter(Limit::is_pose_limit)
                .collect(),
            family: robot.is_family(),
        })
    }

    /// The context of one member robot (same shape, point and σ).
    fn member<'b>(&self, m: &'b Robot) -> Option<Ctx<'b>> {
        let mut c = Ctx::new(m, self.shape, self.cap, self.p.map(|v| v.inf())).ok()?;
        c.sigma = self.sigma;
        Some(c)
    }

    /// The joint limits and the interference check at the interval rotation `q` (`u_i = Q b_i`
    /// enclosed), with the existing certified tests ([`JointTest`], [`InterferenceTest`]) at
    /// the point p: `Out` when one is violated at every rotation of `q` and every member,
    /// `Inside` when all hold at all of them. `u` may be tighter than `Q b_i` over `q` (it must
    /// enclose `Q b_i` for every rotation of the set and every member).
    fn limits_verdict(&self, q: &M3<Interval>, u: &[[Interval; 3]; 6]) -> LimitsVerdict {
        let centers: [[Interval; 3]; 6] =
            std::array::from_fn(|i| [0, 1, 2].map(|k| self.a[i][k] - u[i][k]));
        let x = &self.px;
        let mut open = Vec::new();
        if let Some(j) = JointTest::new(self.robot, q, &centers) {
            for (i, platform, v) in j.verdicts(x) {
                let leg = i + 1;
                let l = if platform {
                    Limit::PlatformJoint { leg }
                } else {
                    Limit::BaseJoint { leg }
                };
                match v {
                    GVerdict::Outer => return LimitsVerdict::Out(l),
                    GVerdict::Boundary => open.push(l),
                    GVerdict::Inner => {}
                }
            }
        }
        if let Some(t) = InterferenceTest::from_platform_points(self.robot, u) {
            for ((i, j), v) in t.verdicts(x) {
                let l = Limit::Interference {
                    legs: [i + 1, j + 1],
                };
                match v {
                    GVerdict::Outer => return LimitsVerdict::Out(l),
                    GVerdict::Boundary => open.push(l),
                    GVerdict::Inner => {}
                }
            }
        }
        if open.is_empty() {
            LimitsVerdict::Inside
        } else {
            LimitsVerdict::Unknown(open)
        }
    }

    /// A joint limit `g = l·v − k|l| ≥ 0` (`v` the base axis or `Q w`, `k = cos α·|w|`, as in
    /// [`JointTest`]) in mean-value form over the box:
    /// `g(B) ⊆ g(θ_m) + Σ_k ∂_k g(B)·(B_k − θ_m,k)`, `∂_k g = ∂_k l·v + l·∂_k v − k (l·∂_k l)/|l|`
    /// with `∂_k l = ∂_k u_i`, `∂_k v = (∂Q/∂θ_k) w`, every factor enclosed over the box (and
    /// every member). `Some(true)`: the limit holds on the box; `Some(false)`: violated on all
    /// of it; `None` for an interference pair or undecided.
    fn joint_mean_value(&self, lim: Limit, f: &MeanValue) -> Option<bool> {
        let (leg, platform) = match lim {
            Limit::BaseJoint { leg } => (leg - 1, false),
            Limit::PlatformJoint { leg } => (leg - 1, true),
            _ => return None,
        };
        let jl = if platform {
            self.robot.legs[leg].platform_joint
        } else {
            self.robot.legs[leg].base_joint
        }?;
        let w = jl.axis.map(point);
        let (_, c) = gough_core::interval::sin_cos_deg(jl.max_angle);
        let k = c * kin::norm2(w).sqrt();
        let v = |q: &M3<Interval>| if platform { kin::rotate(q, w) } else { w };
        let (l, lm) = (f.l[leg], f.lm[leg]);
        let (vb, vm) = (v(f.q), v(f.qm));
        let nl = kin::norm2(l).sqrt();
        let mut g = dot(lm, vm) - k * kin::norm2(lm).sqrt();
        for &j in f.vary {
            let dl = f.du[j][leg];
            let dv = if platform {
                kin::rotate(&f.d[j], w)
            } else {
                [point(0.0); 3]
            };
            let dg = dot(dl, vb) + dot(l, dv) - k * dot(l, dl) / nl;
            g += dg * f.off[j];
        }
        if g.is_empty() {
            None
        } else if g.inf() >= 0.0 {
            Some(true)
        } else if g.sup() < 0.0 {
            Some(false)
        } else {
            None
        }
    }

    /// The smear `|∂g/∂θ_k|·wid(B_k)` of undecided limits, by f64 central differences at the
    /// midpoint (heuristic).
    fn limit_smear(&self, b: &AngleBox, open: &[Limit]) -> [f64; 3] {
        let m = OrientationSet::mid(b);
        let p = self.p.map(|v| v.inf());
        let mut sm = [0.0f64; 3];
        for k in 0..3 {
            let w = b[k][1] - b[k][0];
            if w <= 0.0 {
                continue;
            }
            let h = (0.25 * w).min(1e-3);
            let (mut ap, mut am) = (m, m);
            ap[k] += h;
            am[k] -= h;
            let (qp, qm) = (self.set.matrix_f64(ap), self.set.matrix_f64(am));
            for l in open {
                let g = (margin_f64(self.robot, &qp, p, *l, self.sigma)
                    - margin_f64(self.robot, &qm, p, *l, self.sigma))
                    / (2.0 * h);
                if g.is_finite() {
                    sm[k] += g.abs() * w;
                }
            }
        }
        sm
    }

    /// Every constraint of the robot (strokes, limits, singularity).
    fn constraints(&self) -> Vec<Limit> {
        constraints(self.robot)
    }
}

/// Every constraint of a robot (strokes, limits, singularity).
fn constraints(r: &Robot) -> Vec<Limit> {
    {
        let mut v = Vec::new();
        for leg in 1..=6 {
            v.push(Limit::RhoMin { leg });
            v.push(Limit::RhoMax { leg });
            if r.legs[leg - 1].base_joint.is_some() {
                v.push(Limit::BaseJoint { leg });
            }
            if r.legs[leg - 1].platform_joint.is_some() {
                v.push(Limit::PlatformJoint { leg });
            }
        }
        if r.has_interference_check() {
            for i in 0..6 {
                for j in i + 1..6 {
                    if r.legs[i].diameter.is_some() && r.legs[j].diameter.is_some() {
                        v.push(Limit::Interference {
                            legs: [i + 1, j + 1],
                        });
                    }
                }
            }
        }
        v.push(Limit::Singularity);
        v
    }
}

impl Ctx<'_> {
    /// A member of the family that seems worst at θ (f64 heuristic): the constraint with the
    /// least linearised worst-case margin over the tolerances, measured in angle (the margin
    /// over its angle gradient), and the corner of the parameters that lowers it.
    fn worst_member(&self, a: [f64; 3]) -> Option<Robot> {
        if !self.family {
            return None;
        }
        let nominal = self.robot.nominal();
        let p = self.p.map(|v| v.inf());
        let q = self.set.matrix_f64(a);
        let h = 1e-4;
        let qs: Vec<M3<f64>> = (0..3)
            .flat_map(|k| {
                let (mut ap, mut am) = (a, a);
                ap[k] += h;
                am[k] -= h;
                [self.set.matrix_f64(ap), self.set.matrix_f64(am)]
            })
            .collect();
        // The nominal margins in angle; the tolerances are weighed for the few least.
        let mut ranked: Vec<(f64, Limit, f64, f64)> = self
            .constraints()
            .into_iter()
            .map(|c| {
                let m0 = margin_f64(&nominal, &q, p, c, self.sigma);
                let g2: f64 = (0..3)
                    .map(|k| {
                        let d = (margin_f64(&nominal, &qs[2 * k], p, c, self.sigma)
                            - margin_f64(&nominal, &qs[2 * k + 1], p, c, self.sigma))
                            / (2.0 * h);
                        d * d
                    })
                    .sum();
                let g = g2.sqrt().max(1e-300);
                (m0 / g, c, m0, g)
            })
            .filter(|t| t.0.is_finite())
            .collect();
        ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut best: Option<(f64, Robot)> = None;
        let mut m = nominal.clone();
        for &(_, c, m0, g) in ranked.iter().take(WORST_RANKED) {
            let mut corner = nominal.clone();
            let mut worst = m0;
            for i in c.legs() {
                for (kind, k) in PARAMS {
                    let (lo, hi) = param_bounds(self.robot, i, kind, k);
                    if lo >= hi {
                        continue;
                    }
                    let v0 = param_bounds(&nominal, i, kind, k).0;
                    set_param(&mut m, i, kind, k, lo);
                    let gl = margin_f64(&m, &q, p, c, self.sigma);
                    set_param(&mut m, i, kind, k, hi);
                    let gh = margin_f64(&m, &q, p, c, self.sigma);
                    set_param(&mut m, i, kind, k, v0);
                    set_param(&mut corner, i, kind, k, if gl < gh { lo } else { hi });
                    worst += gl.min(gh) - m0;
                }
            }
            let score = worst / g;
            if score.is_finite() && best.as_ref().is_none_or(|(s, _)| score < *s) {
                best = Some((score, corner));
            }
        }
        best.map(|(_, r)| r)
    }

    fn legs(&self, q: &M3<Interval>) -> ([[Interval; 3]; 6], [[Interval; 3]; 6]) {
        let u: [[Interval; 3]; 6] = std::array::from_fn(|i| kin::rotate(q, self.b[i]));
        let l = std::array::from_fn(|i| [0, 1, 2].map(|k| self.pa[i][k] + u[i][k]));
        (u, l)
    }

    /// det J of the rows `[l_i, u_i × (p − a_i)]`.
    fn det(&self, u: &[[Interval; 3]; 6], l: &[[Interval; 3]; 6]) -> Interval {
        let j: [[Interval; 6]; 6] = std::array::from_fn(|i| row(u[i], l[i], self.pa[i]));
        kin::det6(&j)
    }

    /// The sign test `σ·det > 0` / `< 0`.
    fn det_verdict(&self, d: Interval) -> Option<bool> {
        if d.is_empty() {
            return None;
        }
        let (lo, hi) = if self.sigma > 0.0 {
            (d.inf(), d.sup())
        } else {
            (-d.sup(), -d.inf())
        };
        if lo > 0.0 {
            Some(true)
        } else if hi < 0.0 {
            Some(false)
        } else {
            None
        }
    }

    /// Certified test of a sub-box (a point box at one orientation included). With `full`, det
    /// J is also tried when a leg is undecided (to find singular boxes).
    fn test(&self, b: &AngleBox, full: bool) -> Verdict {
        let q = self.set.enclose_q(b);
        let (u, l) = self.legs(&q);
        let thin = OrientationSet::is_point(b);
        let vary: Vec<usize> = (0..3).filter(|&k| b[k][0] < b[k][1]).collect();
        let m = OrientationSet::mid(b);
        let (qm, um, lm, d, off) = if thin {
            (q, u, l, None, [point(0.0); 3])
        } else {
            let qm = self.set.at_q(m);
            let (um, lm) = self.legs(&qm);
            let d = match self.shape {
                Shape::Box { .. } => self.set.enclose_derivatives(b),
                Shape::Cone { .. } => crate::orientation_set::tilt_torsion_derivatives(b),
            };
            let off = std::array::from_fn(|k| iv(b[k][0], b[k][1]) - point(m[k]));
            (qm, um, lm, Some(d), off)
        };
        // ∂_k u_i over the box.
        let du: Option<[[[Interval; 3]; 6]; 3]> = d.map(|d| {
            std::array::from_fn(|k| std::array::from_fn(|i| kin::rotate(&d[k], self.b[i])))
        });
        let mut all_in = true;
        let mut smear = [0.0f64; 3];
        for i in 0..6 {
            let mut r = kin::norm2(l[i]);
            let mut sm = [0.0f64; 3];
            if let Some(du) = &du {
                let mut mv = kin::norm2(lm[i]);
                for &k in &vary {
                    let g = point(2.0) * dot(l[i], du[k][i]);
                    sm[k] = mag(g) * off[k].wid();
                    mv += g * off[k];
                }
                r = meet(r, mv);
            }
            if r.is_empty() {
                return Verdict::Unknown(smear);
            }
            if r.disjoint(self.outer[i]) {
                let leg = i + 1;
                return Verdict::Out(if r.sup() < self.outer[i].inf() {
                    Limit::RhoMin { leg }
                } else {
                    Limit::RhoMax { leg }
                });
            }
            if !r.subset(self.inner[i]) {
                all_in = false;
                for k in 0..3 {
                    smear[k] += sm[k];
                }
            }
        }
        let mut lim_smear = [0.0f64; 3];
        if self.limits {
            // u_i in mean-value form too (tight in the azimuth of a cone).
            let ut: [[Interval; 3]; 6] = match &du {
                Some(du) => std::array::from_fn(|i| {
                    std::array::from_fn(|c| {
                        let mut v = um[i][c];
                        for &k in &vary {
                            v += du[k][i][c] * off[k];
                        }
                        meet(u[i][c], v)
                    })
                }),
                None => u,
            };
            match self.limits_verdict(&q, &ut) {
                LimitsVerdict::Out(lim) => return Verdict::Out(lim),
                LimitsVerdict::Unknown(mut open) => {
                    if let (Some(d), Some(du)) = (&d, &du) {
                        let mf = MeanValue {
                            q: &q,
                            qm: &qm,
                            l: &l,
                            lm: &lm,
                            d,
                            du,
                            off: &off,
                            vary: &vary,
                        };
                        let mut left = Vec::new();
                        // Interference pairs: the lower bound in mean-value form in the angles.
                        let pairs = open
                            .iter()
                            .any(|l| matches!(l, Limit::Interference { .. }))
                            .then(|| {
                                let em: [[Interval; 3]; 6] = std::array::from_fn(|k| {
                                    std::array::from_fn(|c| um[k][c] - self.a[k][c])
                                });
                                let de: Vec<[[Interval; 3]; 6]> =
                                    vary.iter().map(|&k| du[k]).collect();
                                let of: Vec<Interval> = vary.iter().map(|&k| off[k]).collect();
                                (
                                    InterferenceTest::from_platform_points(self.robot, &ut),
                                    em,
                                    de,
                                    of,
                                )
                            });
                        for lim in open {
                            if let Limit::Interference { legs: [i, j] } = lim {
                                let key = (i - 1, j - 1);
                                let p = self.p.map(|v| v.inf());
                                let proved = pairs.as_ref().is_some_and(|(t, em, de, of)| {
                                    t.as_ref().is_some_and(|t| {
                                        match (
                                            t.lower_bound_mean_value(key, p, em, de, of),
                                            t.reach(key),
                                        ) {
                                            (Some(lo), Some(r)) => lo >= r.sup(),
                                            _ => false,
                                        }
                                    })
                                });
                                if !proved {
                                    left.push(lim);
                                }
                                continue;
                            }
                            match self.joint_mean_value(lim, &mf) {
                                Some(true) => {}
                                Some(false) => return Verdict::Out(lim),
                                None => left.push(lim),
                            }
                        }
                        open = left;
                    }
                    if !open.is_empty() {
                        if !thin {
                            lim_smear = self.limit_smear(b, &open);
                        }
                        all_in = false;
                    }
                }
                LimitsVerdict::Inside => {}
            }
        }
        if !all_in && !full {
            return Verdict::Unknown(combine(smear, lim_smear));
        }
        let j: [[Interval; 6]; 6] = std::array::from_fn(|i| row(u[i], l[i], self.pa[i]));
        let mut det = kin::det6(&j);
        let pre = if thin { None } else { Precond::new(&j) };
        if let Some(pc) = &pre {
            det = meet(det, pc.det());
        }
        if self.det_verdict(det).is_none() {
            if let Some(du) = &du {
                let mut mv = self.det(&um, &lm);
                for &k in &vary {
                    let mut g = point(0.0);
                    for i in 0..6 {
                        let dk = du[k][i];
                        let c = kin::cross(dk, self.pa[i]);
                        let r = [dk[0], dk[1], dk[2], c[0], c[1], c[2]];
                        g += match &pre {
                            Some(pc) => pc.det_with_row(i, &r),
                            None => {
                                let mut jj = j;
                                jj[i] = r;
                                kin::det6(&jj)
                            }
                        };
                    }
                    if all_in {
                        smear[k] = mag(g) * off[k].wid();
                    }
                    mv += g * off[k];
                }
                det = meet(det, mv);
            }
        }
        match self.det_verdict(det) {
            Some(false) => Verdict::Out(Limit::Singularity),
            Some(true) if all_in => Verdict::Inside,
            _ => Verdict::Unknown(combine(smear, lim_smear)),
        }
    }

    /// f64 feasibility (heuristics only).
    fn feasible_f64(&self, a: [f64; 3]) -> bool {
        let q = self.set.matrix_f64(a);
        let r = self.robot;
        let p = self.p.map(|v| v.inf());
        let rho2 = kin::leg_lengths_sq(r, &q, p);
        for (i, v) in rho2.iter().enumerate() {
            let [lo, hi] = r.legs[i].stroke;
            if !(lo * lo <= *v && *v <= hi * hi) {
                return false;
            }
        }
        if self.limits {
            for c in &self.pose_limits {
                if !(margin_f64(r, &q, p, *c, self.sigma) > 0.0) {
                    return false;
                }
            }
        }
        self.sigma * kin::det6_lu(&kin::jacobian(r, &q, p)) > 0.0
    }

    /// Certifies θ infeasible at one orientation.
    fn certify(&self, a: [f64; 3]) -> Option<Limit> {
        match self.test(&a.map(|v| [v, v]), true) {
            Verdict::Out(l) => Some(l),
            _ => None,
        }
    }

    /// A certified infeasible θ near an f64-infeasible one (see [`Ctx::refine_one`]). For a
    /// family, of a concrete member (the nominal one or [`Ctx::worst_member`] at θ) as an exact
    /// robot: that member violates a constraint at θ, so α* ≤ ν(θ).
    fn refine(&self, a: [f64; 3]) -> Option<([f64; 3], Limit, WitnessMember)> {
        if !self.family {
            return self
                .refine_one(a)
                .map(|(t, l)| (t, l, WitnessMember::EveryMember));
        }
        let mut members = vec![(self.robot.nominal(), WitnessMember::Nominal)];
        members.extend(self.worst_member(a).map(|m| (m, WitnessMember::Corner)));
        let mut best: Option<([f64; 3], Limit, WitnessMember)> = None;
        for (m, tag) in &members {
            let Some(c) = self.member(m) else { continue };
            if c.feasible_f64(a) {
                continue;
            }
            if let Some((t, l)) = c.refine_one(a) {
                if best.is_none_or(|(b, _, _)| self.shape.norm(t) < self.shape.norm(b)) {
                    best = Some((t, l, *tag));
                }
            }
        }
        best
    }

    /// For a family: the box is narrower than [`FAMILY_STALL`] × `gap` and the family's
    /// enclosure decides neither way at one of its sample orientations (midpoint, least-norm
    /// point, corners): splitting the angles cannot decide it there.
    fn stalled(&self, b: &AngleBox, gap: f64) -> bool {
        let w = (0..3).map(|k| b[k][1] - b[k][0]).fold(0.0, f64::max);
        if !(w <= FAMILY_STALL * gap) {
            return false;
        }
        self.samples(b)
            .into_iter()
            .any(|a| matches!(self.test(&a.map(|v| [v, v]), true), Verdict::Unknown(_)))
    }

    /// For a family: the f64 test of the member [`Ctx::worst_member`] at θ (heuristic).
    fn worst_infeasible_f64(&self, a: [f64; 3]) -> bool {
        self.worst_member(a)
            .is_some_and(|m| self.member(&m).is_some_and(|c| !c.feasible_f64(a)))
    }

    /// From an f64-infeasible θ: bisection on the segment from its foot, then certification
    /// just past the crossing. Returns a certified infeasible θ.
    fn refine_one(&self, a: [f64; 3]) -> Option<([f64; 3], Limit)> {
        let f = self.shape.foot(a);
        let at = |t: f64| -> [f64; 3] { std::array::from_fn(|k| f[k] + t * (a[k] - f[k])) };
        if !self.feasible_f64(f) {
            if let Some(l) = self.certify(f) {
                return Some((f, l));
            }
        }
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for _ in 0..64 {
            let t = 0.5 * (t0 + t1);
            if !(t0 < t && t < t1) {
                break;
            }
            if self.feasible_f64(at(t)) {
                t0 = t;
            } else {
                t1 = t;
            }
        }
        let mut step = 1e-13;
        while t1 <= 1.0 {
            let c = at(t1);
            if let Some(l) = self.certify(c) {
                return Some((c, l));
            }
            t1 += step;
            step *= 4.0;
        }
        self.certify(a).map(|l| (a, l))
    }

    /// Splits along the angle of largest smear (geometric width when the smear says nothing).
    fn split(&self, b: &AngleBox, smear: [f64; 3]) -> Option<(AngleBox, AngleBox)> {
        let w: [f64; 3] = std::array::from_fn(|k| b[k][1] - b[k][0]);
        let eff = if smear.iter().all(|v| v.is_finite()) && smear.iter().any(|v| *v > 0.0) {
            smear
        } else {
            match self.shape {
                Shape::Box { .. } => [w[0], w[1], 0.0],
                Shape::Cone { .. } => {
                    let t = b[1][1].min(90.0).to_radians().sin();
                    [w[0].min(120.0) * t, w[1], w[2]]
                }
            }
        };
        let k = (0..3)
            .filter(|&k| w[k] > 0.0)
            .max_by(|&i, &j| eff[i].total_cmp(&eff[j]))?;
        let m = b[k][0] + 0.5 * w[k];
        if !(b[k][0] < m && m < b[k][1]) {
            return None;
        }
        let (mut l, mut h) = (*b, *b);
        l[k][1] = m;
        h[k][0] = m;
        Some((l, h))
    }

    fn samples(&self, b: &AngleBox) -> Vec<[f64; 3]> {
        let mut v = vec![OrientationSet::mid(b), self.shape.least_norm_point(b)];
        for j in 0..8 {
            let c: [f64; 3] = std::array::from_fn(|k| b[k][(j >> k) & 1]);
            if !v.contains(&c) {
                v.push(c);
            }
        }
        v
    }
}

impl Limit {
    /// A joint limit or an interference pair.
    fn is_pose_limit(&self) -> bool {
        matches!(
            self,
            Self::BaseJoint { .. } | Self::PlatformJoint { .. } | Self::Interference { .. }
        )
    }

    /// The legs (0-based) whose parameters the constraint depends on.
    fn legs(&self) -> Vec<usize> {
        match *self {
            Self::RhoMin { leg }
            | Self::RhoMax { leg }
            | Self::BaseJoint { leg }
            | Self::PlatformJoint { leg } => vec![leg - 1],
            Self::Interference { legs } => vec![legs[0] - 1, legs[1] - 1],
            Self::Singularity => (0..6).collect(),
        }
    }
}

/// The parameters of a leg: (0 base, 1 platform, 2 stroke; coordinate).
const PARAMS: [(u8, usize); 8] = [
    (0, 0),
    (0, 1),
    (0, 2),
    (1, 0),
    (1, 1),
    (1, 2),
    (2, 0),
    (2, 1),
];

fn param_bounds(r: &Robot, i: usize, kind: u8, k: usize) -> (f64, f64) {
    let b = r.legs[i].bounds();
    let [lo, hi] = match kind {
        0 => b.base[k],
        1 => b.platform[k],
        _ => b.stroke[k],
    };
    (lo, hi)
}

fn set_param(r: &mut Robot, i: usize, kind: u8, k: usize, v: f64) {
    let l = &mut r.legs[i];
    match kind {
        0 => l.base[k] = v,
        1 => l.platform[k] = v,
        _ => l.stroke[k] = v,
    }
}

/// The f64 margin of one constraint (positive: satisfied; heuristics only): strokes and
/// interference in mm, joint limits in degrees, the singularity as `σ·det J`.
fn margin_f64(r: &Robot, q: &M3<f64>, p: [f64; 3], c: Limit, sigma: f64) -> f64 {
    let l = |i: usize| -> [f64; 3] {
        let u = kin::rotate(q, r.legs[i].platform);
        let a = r.legs[i].base;
        [0, 1, 2].map(|k| p[k] + u[k] - a[k])
    };
    let len = |v: [f64; 3]| kin::norm2(v).sqrt();
    let angle = |x: [f64; 3], y: [f64; 3]| {
        let d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        (d / (len(x) * len(y))).clamp(-1.0, 1.0).acos().to_degrees()
    };
    match c {
        Limit::RhoMin { leg } => len(l(leg - 1)) - r.legs[leg - 1].stroke[0],
        Limit::RhoMax { leg } => r.legs[leg - 1].stroke[1] - len(l(leg - 1)),
        Limit::BaseJoint { leg } => r.legs[leg - 1]
            .base_joint
            .map_or(f64::INFINITY, |j| j.max_angle - angle(l(leg - 1), j.axis)),
        Limit::PlatformJoint { leg } => r.legs[leg - 1].platform_joint.map_or(f64::INFINITY, |j| {
            j.max_angle - angle(l(leg - 1), kin::rotate(q, j.axis))
        }),
        Limit::Interference { legs: [i, j] } => {
            let (i, j) = (i - 1, j - 1);
            let (Some(di), Some(dj)) = (r.legs[i].diameter, r.legs[j].diameter) else {
                return f64::INFINITY;
            };
            let (ai, aj) = (r.legs[i].base, r.legs[j].base);
            let w = [0, 1, 2].map(|k| ai[k] - aj[k]);
            let (ei, ej) = (l(i), l(j));
            let (s, t) = closest_params(w, ei, ej);
            len([0, 1, 2].map(|k| w[k] + s * ei[k] - t * ej[k])) - 0.5 * (di + dj)
        }
        Limit::Singularity => sigma * kin::det6_lu(&kin::jacobian(r, q, p)),
    }
}

/// The split smear of the strokes and det J with that of the limits, each scaled to a largest
/// entry of 1.
fn combine(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ma = a.iter().copied().fold(0.0, f64::max);
    let mb = b.iter().copied().fold(0.0, f64::max);
    if !(mb > 0.0 && mb.is_finite()) {
        return a;
    }
    if !(ma > 0.0 && ma.is_finite()) {
        return b;
    }
    std::array::from_fn(|k| a[k] / ma + b[k] / mb)
}

struct Item {
    key: f64,
    serial: u64,
    b: AngleBox,
}
impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    /// Reversed: the heap pops the least key first (ties: the oldest).
    fn cmp(&self, o: &Self) -> Ordering {
        o.key.total_cmp(&self.key).then(o.serial.cmp(&self.serial))
    }
}

/// The reason given when det J vanishes identically at the centre orientation.
pub const DET_ZERO_AT_CENTRE: &str = "det J vanishes identically at the centre orientation \
                                      (Fichter's torsion singularity or an architecturally \
                                      singular robot): every pose there is singular";

fn check_point(p: [f64; 3]) -> Result<(), OrientationWsError> {
    if p.iter().all(|v| v.is_finite() && v.abs() <= 1e9) {
        Ok(())
    } else {
        Err(OrientationWsError::Option(format!(
            "the point must have finite coordinates within ±1e9 mm, got {p:?}"
        )))
    }
}

fn check_shape(s: &Shape) -> Result<(), OrientationWsError> {
    match *s {
        Shape::Box { psi } if !psi.is_finite() => Err(OrientationWsError::Option(format!(
            "psi must be a finite angle in degrees, got {psi}"
        ))),
        _ => s.domain(s.max_cap()).map(|_| ()),
    }
}

/// Euler angles `[phi, theta, psi]` (zyx) of a rotation (f64, for display).
#[must_use]
pub fn euler_of(q: &M3<f64>) -> [f64; 3] {
    let theta = (-q[2][0]).clamp(-1.0, 1.0).asin();
    let phi = q[2][1].atan2(q[2][2]);
    let psi = q[1][0].atan2(q[0][0]);
    [phi, theta, psi].map(|v| v.to_degrees() + 0.0)
}

/// The certified α bracket at position `p` (see the module docs).
pub fn orientation_workspace(
    robot: &Robot,
    p: [f64; 3],
    opts: &OrientationWsOptions,
) -> Result<OrientationWsReport, OrientationWsError> {
    let start = Instant::now();
    check_point(p)?;
    check_shape(&opts.shape)?;
    if !(opts.tol.is_finite() && opts.tol > 0.0) {
        return Err(OrientationWsError::Option(format!(
            "tol must be a positive number of degrees, got {}",
            opts.tol
        )));
    }
    let shape = opts.shape;
    let cap = opts.cap.unwrap_or(shape.max_cap());
    if !(cap.is_finite() && cap > 0.0 && cap <= shape.max_cap()) {
        return Err(OrientationWsError::Option(format!(
            "the cap of alpha must be in (0, {}] degrees for the {} shape, got {cap}",
            shape.max_cap(),
            shape.name()
        )));
    }
    let mut ctx = Ctx::new(robot, shape, cap, p)?;
    let mut report = OrientationWsReport {
        schema_version: crate::SCHEMA_VERSION,
        command: "orientation".into(),
        robot: robot.clone(),
        point: p.map(|v| v + 0.0),
        shape,
        feasible: false,
        reason: None,
        alpha: None,
        cap,
        capped: false,
        tol: opts.tol,
        converged: true,
        stalled: false,
        binding: None,
        det_sign: None,
        boxes: 0,
        elapsed_s: 0.0,
    };
    let finish = |mut r: OrientationWsReport| {
        r.elapsed_s = start.elapsed().as_secs_f64();
        Ok(r)
    };

    // The centre pose.
    let c = shape.centre();
    let oc = ctx.set.at(c);
    let (uc, lc) = ctx.legs(&oc.q);
    for (i, li) in lc.iter().enumerate() {
        let r = kin::norm2(*li);
        let [lo, hi] = robot.legs[i].stroke;
        if r.disjoint(ctx.outer[i]) {
            let (what, bound) = if r.sup() < ctx.outer[i].inf() {
                ("shorter", lo)
            } else {
                ("longer", hi)
            };
            report.reason = Some(format!(
                "the point is outside the workspace at the centre orientation: leg {} is {what} \
                 than its stroke bound {bound} mm (length {:.6} mm)",
                i + 1,
                r.mid().max(0.0).sqrt()
            ));
            return finish(report);
        }
        if !r.subset(ctx.inner[i]) {
            report.reason = Some(format!(
                "the point is on the workspace boundary at the centre orientation: leg {} is at \
                 its stroke bound within rounding, so no α > 0 is feasible",
                i + 1
            ));
            return finish(report);
        }
    }
    if ctx.limits {
        match ctx.limits_verdict(&oc.q, &uc) {
            LimitsVerdict::Inside => {}
            LimitsVerdict::Out(l) => {
                report.reason = Some(format!(
                    "the pose at the centre orientation violates a pose limit ({})",
                    l.describe()
                ));
                return finish(report);
            }
            LimitsVerdict::Unknown(open) => {
                report.reason = Some(format!(
                    "the pose at the centre orientation is not proved to satisfy its pose limits                      ({} undecided: at the limit within rounding{})",
                    open[0].describe(),
                    if ctx.family { " or for some member" } else { "" }
                ));
                return finish(report);
            }
        }
    }
    let d0 = ctx.det(&uc, &lc);
    if d0.inf() > 0.0 {
        ctx.sigma = 1.0;
    } else if d0.sup() < 0.0 {
        ctx.sigma = -1.0;
    } else {
        report.reason = Some(if det_identically_zero(robot, &oc) == Some(true) {
            DET_ZERO_AT_CENTRE.to_string()
        } else {
            "det J at the centre orientation is not proved non-zero (the pose is on or too near \
             the singularity)"
                .to_string()
        });
        return finish(report);
    }
    report.det_sign = Some(if ctx.sigma > 0.0 { 1 } else { -1 });

    // Branch and bound.
    let mut heap = BinaryHeap::new();
    let mut serial = 0u64;
    let root = ctx.set.angles();
    heap.push(Item {
        key: shape.norm_lo(&root),
        serial,
        b: root,
    });
    let mut upper = cap;
    let mut best: Option<([f64; 3], Limit, WitnessMember)> = None;
    let mut stuck = f64::INFINITY;
    let mut stopped = false;
    let mut boxes = 0u64;
    let update =
        |(a, l, m): ([f64; 3], Limit, WitnessMember), upper: &mut f64, best: &mut Option<_>| {
            let n = shape.norm(a);
            if n < *upper || best.is_none() && n <= *upper {
                *upper = n;
                *best = Some((a, l, m));
            }
        };
    while let Some(top) = heap.peek() {
        if best.is_some() && top.key >= upper - opts.tol {
            break;
        }
        if ctx.family && top.key >= stuck {
            break;
        }
        if boxes >= opts.max_boxes || opts.time_limit.is_some_and(|t| start.elapsed() >= t) {
            stopped = true;
            break;
        }
        let item = heap.pop().expect("peeked");
        if item.key >= upper && best.is_some() {
            continue;
        }
        boxes += 1;
        let b = item.b;
        let smear = match ctx.test(&b, false) {
            Verdict::Inside => continue,
            Verdict::Out(l) => {
                let a = shape.least_norm_point(&b);
                let l = ctx.certify(a).unwrap_or(l);
                update((a, l, WitnessMember::EveryMember), &mut upper, &mut best);
                continue;
            }
            Verdict::Unknown(sm) => sm,
        };
        for (j, s) in ctx.samples(&b).into_iter().enumerate() {
            if shape.norm(s) < upper
                && (!ctx.feasible_f64(s) || ctx.family && j < 2 && ctx.worst_infeasible_f64(s))
            {
                if let Some(w) = ctx.refine(s) {
                    update(w, &mut upper, &mut best);
                }
            }
        }
        if ctx.family && ctx.stalled(&b, upper - item.key) {
            stuck = stuck.min(item.key);
            continue;
        }
        match ctx.split(&b, smear) {
            Some((l, h)) => {
                for c in [l, h] {
                    let key = shape.norm_lo(&c);
                    if key < upper || best.is_none() {
                        serial += 1;
                        heap.push(Item { key, serial, b: c });
                    }
                }
            }
            None => stuck = stuck.min(item.key),
        }
    }
    // A stalled family: the boxes left are searched for witnesses only (they cannot raise L).
    if ctx.family && !stopped && stuck < f64::INFINITY {
        let mut rest: Vec<Item> = heap.drain().collect();
        rest.sort_by(|x, y| x.key.total_cmp(&y.key));
        for item in rest.iter().take(FAMILY_WITNESS_BOXES) {
            if item.key >= upper || opts.time_limit.is_some_and(|t| start.elapsed() >= t) {
                break;
            }
            for s in ctx.samples(&item.b) {
                if shape.norm(s) < upper && (!ctx.feasible_f64(s) || ctx.worst_infeasible_f64(s)) {
                    if let Some(w) = ctx.refine(s) {
                        update(w, &mut upper, &mut best);
                    }
                }
            }
        }
        heap.extend(rest);
    }
    let left = heap.peek().map_or(f64::INFINITY, |t| t.key);
    let lo = upper.min(left).min(stuck);
    report.boxes = boxes;
    report.converged = !stopped && stuck == f64::INFINITY;
    report.stalled = !stopped && ctx.family && stuck < f64::INFINITY;
    match best {
        None if report.converged && lo == cap => {
            report.feasible = true;
            report.capped = true;
            report.alpha = Some(AlphaBracket { lo: cap, hi: cap });
        }
        None => {
            report.feasible = true;
            report.alpha = Some(AlphaBracket { lo, hi: cap });
        }
        Some((a, limit, member)) => {
            report.alpha = Some(AlphaBracket { lo, hi: upper });
            report.converged = report.converged && upper - lo <= opts.tol;
            report.feasible = upper > 0.0;
            if upper == 0.0 {
                report.reason = Some(format!(
                    "an orientation of the torsion range at tilt 0 is infeasible ({})",
                    limit.describe()
                ));
            }
            let q = ctx.set.matrix_f64(a);
            report.binding = Some(Binding {
                limit,
                constraint: limit.describe(),
                euler: match shape {
                    Shape::Box { .. } => a.map(|v| v + 0.0),
                    Shape::Cone { .. } => euler_of(&q),
                },
                tilt_torsion: matches!(shape, Shape::Cone { .. }).then_some(TiltTorsionAngles {
                    azimuth: a[0] + 0.0,
                    tilt: a[1] + 0.0,
                    torsion: a[2] + 0.0,
                }),
                member: ctx.family.then_some(member),
            });
        }
    }
    finish(report)
}

/// A certified paving of the angle slice shown by `gough orientation --plot`: box shape
/// (phi, theta) ∈ [−half, half]² at psi; cone (azimuth, tilt) ∈ [0, 360] × [0, half] at torsion
/// T0. Cells are split until their (azimuth-weighted) width is at most `eps` degrees or
/// `max_cells` are made. `None` when the centre pose is not feasible (no σ).
pub fn orientation_paving(
    robot: &Robot,
    p: [f64; 3],
    shape: Shape,
    half: f64,
    eps: f64,
    max_cells: usize,
) -> Result<Option<AnglePaving>, OrientationWsError> {
    check_point(p)?;
    check_shape(&shape)?;
    if !(half.is_finite() && half > 0.0 && eps.is_finite() && eps > 0.0) {
        return Err(OrientationWsError::Option(format!(
            "the slice half-width and eps must be positive, got {half} and {eps}"
        )));
    }
    let mut ctx = Ctx::new(robot, shape, shape.max_cap(), p)?;
    let c = shape.centre();
    let oc = ctx.set.at(c);
    let (uc, lc) = ctx.legs(&oc.q);
    let d0 = ctx.det(&uc, &lc);
    ctx.sigma = if d0.inf() > 0.0 {
        1.0
    } else if d0.sup() < 0.0 {
        -1.0
    } else {
        return Ok(None);
    };
    let root: AngleBox = match shape {
        Shape::Box { psi } => {
            let h = half.min(BOX_CAP);
            [[-h, h], [-h, h], [psi, psi]]
        }
        Shape::Cone { torsion } => [[0.0, 360.0], [0.0, half.min(CONE_CAP)], [torsion[0]; 2]],
    };
    let mut cells = Vec::new();
    let mut stack = vec![root];
    let mut truncated = false;
    let width = |b: &AngleBox| match shape {
        Shape::Box { .. } => (b[0][1] - b[0][0]).max(b[1][1] - b[1][0]),
        Shape::Cone { .. } => ((b[0][1] - b[0][0]).to_radians() * b[1][1]).max(b[1][1] - b[1][0]),
    };
    while let Some(b) = stack.pop() {
        let (class, smear) = match ctx.test(&b, true) {
            Verdict::Inside => (Some(AngleClass::Inside), [0.0; 3]),
            Verdict::Out(Limit::Singularity) => (Some(AngleClass::Singular), [0.0; 3]),
            Verdict::Out(_) => (Some(AngleClass::Outside), [0.0; 3]),
            Verdict::Unknown(s) => (None, s),
        };
        let cell = [b[0], b[1]];
        match class {
            Some(c) => cells.push((cell, c)),
            None if width(&b) <= eps || truncated => cells.push((cell, AngleClass::Boundary)),
            None => match ctx.split(&b, smear) {
                Some((l, h)) => {
                    stack.push(h);
                    stack.push(l);
                }
                None => cells.push((cell, AngleClass::Boundary)),
            },
        }
        if cells.len() + stack.len() >= max_cells {
            truncated = true;
        }
    }
    Ok(Some(AnglePaving { cells, truncated }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table4_box_and_cone_brackets() {
        let r = Robot::table4();
        for shape in [
            Shape::Box { psi: 0.0 },
            Shape::Cone {
                torsion: [0.0, 0.0],
            },
        ] {
            let rep =
                orientation_workspace(&r, [0.0, 0.0, 520.0], &OrientationWsOptions::new(shape))
                    .unwrap();
            let a = rep.alpha.unwrap();
            assert!(rep.feasible && rep.converged, "{rep:?}");
            assert!(0.0 < a.lo && a.lo <= a.hi && a.hi - a.lo <= 1e-6, "{a:?}");
            assert!(rep.binding.is_some());
        }
    }

    #[test]
    fn cone_derivatives_enclose_finite_differences() {
        let s = OrientationSet::tilt_torsion(12.0, [-5.0, 15.0]).unwrap();
        for b in [
            [[30.0, 50.0], [0.0, 12.0], [-5.0, 15.0]],
            [[200.0, 201.0], [3.0, 3.5], [1.0, 1.0]],
        ] {
            let d = crate::orientation_set::tilt_torsion_derivatives(&b);
            for t in [0.1, 0.5, 0.9] {
                let a: [f64; 3] = std::array::from_fn(|k| b[k][0] + t * (b[k][1] - b[k][0]));
                for (k, dk) in d.iter().enumerate() {
                    let h = 1e-5;
                    let (mut ap, mut am) = (a, a);
                    ap[k] += h;
                    am[k] -= h;
                    let (qp, qm) = (s.matrix_f64(ap), s.matrix_f64(am));
                    for r in 0..3 {
                        for c in 0..3 {
                            let fd = (qp[r][c] - qm[r][c]) / (2.0 * h);
                            let e = dk[r][c];
                            assert!(e.inf() - 1e-9 <= fd && fd <= e.sup() + 1e-9, "{k} {r}{c}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn fichter_centre_is_infeasible() {
        let r = Robot::table4();
        let rep = orientation_workspace(
            &r,
            [0.0, 0.0, 520.0],
            &OrientationWsOptions::new(Shape::Box { psi: 90.0 }),
        )
        .unwrap();
        assert!(!rep.feasible && rep.alpha.is_none());
        assert_eq!(rep.reason.as_deref(), Some(DET_ZERO_AT_CENTRE));
    }

    #[test]
    fn bad_options() {
        let r = Robot::table4();
        let o = |s| OrientationWsOptions::new(s);
        assert!(
            orientation_workspace(&r, [0.0, f64::NAN, 520.0], &o(Shape::Box { psi: 0.0 })).is_err()
        );
        assert!(orientation_workspace(
            &r,
            [0.0, 0.0, 520.0],
            &o(Shape::Box { psi: f64::INFINITY })
        )
        .is_err());
        assert!(orientation_workspace(
            &r,
            [0.0, 0.0, 520.0],
            &o(Shape::Cone {
                torsion: [5.0, 1.0]
            })
        )
        .is_err());
        let mut t = o(Shape::Box { psi: 0.0 });
        t.tol = 0.0;
        assert!(orientation_workspace(&r, [0.0, 0.0, 520.0], &t).is_err());
    }
}
