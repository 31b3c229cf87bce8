//! The certified orientation workspace at a point: the largest α such that every orientation of
//! a shape of size α keeps the pose in the workspace and non-singular (Jiang–Gosselin's maximal
//! singularity-free orientation workspace).
//!
//! # Problem
//!
//! At a position p, an angle vector θ (a point of an [`OrientationSet`] box) is *feasible* when
//! every leg length `ρ_i(p, Q(θ))` lies in its stroke and `det J(p, Q(θ))` has the sign σ of det
//! J at the shape's centre θ₀. Shapes, with their norm ν:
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
//!   `[ρ_min², ρ_max²]`, and `σ·det J(B) > 0`. Both are enclosed twice and intersected: the
//!   natural interval form over `Q(B)`, and the mean-value form
//!   `f(θ) ∈ f(θ_m) + Σ_k ∂_k f(B)·(B_k − θ_m,k)` with `∂_k ρ_i² = 2 l_i·(∂Q/∂θ_k b_i)` and
//!   `∂_k det J = Σ_i det(J with row i replaced by [∂_k u_i, ∂_k u_i × (p − a_i)])`
//!   (`u_i = Q b_i`, row i of J is `[l_i, u_i × (p − a_i)]`). Each 6×6 interval determinant
//!   is also enclosed as `det(J·C)/det C` for an f64 matrix C ≈ mid(J)⁻¹ (exact as given).
//! - **Upper bound** U: θ ∈ F proved at one orientation (thin enclosure `set.at(θ)`): a leg with
//!   `ρ_i²` outside the outward-rounded stroke range, or `σ·det J < 0`; then `α* ≤ ν(θ)`. A box
//!   proved inside F gives its least-norm point. An f64 heuristic chooses the θ to try.
//! - **Lower bound** L = least `ν_lo` of the boxes left undecided. Boxes with `ν_lo ≥ U` cannot
//!   lower U and are dropped; a box proved inside F has `ν_lo ≥ U`. So a θ with `ν(θ) < L ≤ U`
//!   lies in a discarded box, and is feasible.
//!
//! So `α* ∈ [L, U]`, and the search ends when `U − L ≤ tol`, or, with no violation found, when
//! every box is discarded (then α* = cap, `capped`). A budget ends it with a wider bracket.
//! Before the search: the pose at θ₀ must be proved in the workspace with det J of a proved sign
//! (σ); det J ≡ 0 at an exactly known θ₀ (Fichter's torsion) is decided by
//! [`crate::exact::det_identically_zero`]. Otherwise the answer is `feasible: false`.

use crate::exact::det_identically_zero;
use crate::kin::{self, M3};
use crate::orientation_set::{AngleBox, OrientationSet, OrientationSetError};
use crate::robot::Robot;
use gough_core::{iv, point, sq_ranges, Interval};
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
}

impl Limit {
    /// `leg 3 at rho_max`, `singularity`.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::RhoMin { leg } => format!("leg {leg} at rho_min"),
            Self::RhoMax { leg } => format!("leg {leg} at rho_max"),
            Self::Singularity => "singularity".into(),
        }
    }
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
    /// `hi − lo ≤ tol` or capped (false: a budget stopped the search).
    pub converged: bool,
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
    /// Some leg out of its stroke at every orientation.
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

/// The robot at p, with the shape's set and σ.
struct Ctx<'a> {
    robot: &'a Robot,
    shape: Shape,
    set: OrientationSet,
    p: [Interval; 3],
    /// `p − a_i`.
    pa: [[Interval; 3]; 6],
    b: [[Interval; 3]; 6],
    outer: [Interval; 6],
    inner: [Interval; 6],
    sigma: f64,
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
        let both: [(Interval, Interval); 6] = std::array::from_fn(|i| {
            let [lo, hi] = robot.legs[i].stroke;
            sq_ranges(lo, hi)
        });
        Ok(Self {
            robot,
            shape,
            set,
            p: pi,
            pa: std::array::from_fn(|i| {
                let a = robot.legs[i].base;
                [0, 1, 2].map(|k| pi[k] - point(a[k]))
            }),
            b: std::array::from_fn(|i| robot.legs[i].platform.map(point)),
            outer: both.map(|r| r.0),
            inner: both.map(|r| r.1),
            sigma: 1.0,
        })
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
        let q = self.set.enclose(b).q;
        let (u, l) = self.legs(&q);
        let thin = OrientationSet::is_point(b);
        let vary: Vec<usize> = (0..3).filter(|&k| b[k][0] < b[k][1]).collect();
        let m = OrientationSet::mid(b);
        let (um, lm, d, off) = if thin {
            (u, l, None, [point(0.0); 3])
        } else {
            let qm = self.set.at(m).q;
            let (um, lm) = self.legs(&qm);
            let d = match self.shape {
                Shape::Box { .. } => self.set.enclose_derivatives(b),
                Shape::Cone { .. } => crate::orientation_set::tilt_torsion_derivatives(b),
            };
            let off = std::array::from_fn(|k| iv(b[k][0], b[k][1]) - point(m[k]));
            (um, lm, Some(d), off)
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
        if !all_in && !full {
            return Verdict::Unknown(smear);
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
            _ => Verdict::Unknown(smear),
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
        self.sigma * kin::det6_lu(&kin::jacobian(r, &q, p)) > 0.0
    }

    /// Certifies θ infeasible at one orientation.
    fn certify(&self, a: [f64; 3]) -> Option<Limit> {
        match self.test(&a.map(|v| [v, v]), true) {
            Verdict::Out(l) => Some(l),
            _ => None,
        }
    }

    /// From an f64-infeasible θ: bisection on the segment from its foot, then certification
    /// just past the crossing. Returns a certified infeasible θ.
    fn refine(&self, a: [f64; 3]) -> Option<([f64; 3], Limit)> {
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
    if robot.has_limits() {
        return Err(OrientationWsError::Option(
            crate::model::JOINTS_UNSUPPORTED.into(),
        ));
    }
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
    let mut best: Option<([f64; 3], Limit)> = None;
    let mut stuck = f64::INFINITY;
    let mut stopped = false;
    let mut boxes = 0u64;
    let update = |a: [f64; 3], l: Limit, upper: &mut f64, best: &mut Option<_>| {
        let n = shape.norm(a);
        if n < *upper || best.is_none() && n <= *upper {
            *upper = n;
            *best = Some((a, l));
        }
    };
    while let Some(top) = heap.peek() {
        if best.is_some() && top.key >= upper - opts.tol {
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
                update(a, l, &mut upper, &mut best);
                continue;
            }
            Verdict::Unknown(sm) => sm,
        };
        for s in ctx.samples(&b) {
            if shape.norm(s) < upper && !ctx.feasible_f64(s) {
                if let Some((a, l)) = ctx.refine(s) {
                    update(a, l, &mut upper, &mut best);
                }
            }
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
    let left = heap.peek().map_or(f64::INFINITY, |t| t.key);
    let lo = upper.min(left).min(stuck);
    report.boxes = boxes;
    report.converged = !stopped && stuck == f64::INFINITY;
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
        Some((a, limit)) => {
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
    if robot.has_limits() {
        return Err(OrientationWsError::Option(
            crate::model::JOINTS_UNSUPPORTED.into(),
        ));
    }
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
