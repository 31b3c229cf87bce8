//! The certified MSFS over an orientation set S.
//!
//! With `W(Q)` the workspace and `Z(Q) = { p : det J(p, Q) = 0 }` at one orientation, the ball
//! `B(c, r)` is admissible over S when `B(c, r) ⊆ T = ⋂_{Q ∈ S} W(Q)` and
//! `B(c, r) ∩ Z_S = ∅`, `Z_S = ⋃_{Q ∈ S} Z(Q)`. So `r_S(c) = min(g_T(c), dist(c, Z_S))` with
//! `g_T(c) = min_{Q ∈ S} g_{W(Q)}(c)`, and `r*_S = max_{c ∈ R} r_S(c)`.
//!
//! - **Upper bounds**: for any `Q₀ ∈ S`, `r_S(c) ≤ g_{W(Q₀)}(c)` and `r_S(c) ≤ dist(c, Z(Q₀))`.
//!   Per leg and stroke end an f64 search picks the worst `Q₀` at the centre box's midpoint;
//!   the bound itself is the interval closed form at the thin enclosure of that one rotation,
//!   and over a centre box also a λ-weighted mean of linear upper bounds of such pieces
//!   (second-order near an optimum, see `upper_gt`).
//!   Zeros of det J are proved at thin rotations of S (`Z(Q₀) ⊆ Z_S`).
//! - **Lower bound of g_T(c)**: per leg, branch and bound over sub-boxes N of the set's
//!   angles, with `ρ_i²(θ) = |c − c_i(θ)|²` enclosed over N in mean-value form (expanded at
//!   the midpoint, or at a face where `∂ρ_i²/∂θ_k` has a certified sign), intersected with the
//!   interval-centre form.
//! - **det J ≠ 0 on B(c, t) × S** (with `B(c, t) ⊆ T` proved): the ball proof of
//!   [`BallProver`] over position boxes X; X is excluded when, for every node N of a cover of
//!   S, det J has a certified sign on X × N or some component of `(q − c) × ∇_p det J(q, θ)`
//!   has one (det J over X × N from [`SetTree::mean_value_det`]). Sound: if Z_S met B(c, t),
//!   let q be a point of Z_S closest to c, q ∈ Z(θ*); as `Z(θ*) ⊆ Z_S`, q is also a point of
//!   Z(θ*) closest to c, so `(q − c) × ∇_p det J(q, θ*) = 0` (Lagrange), and (q, θ*) lies in
//!   some X × N, which then could not have been excluded.
//! - The proofs start from the ball's cube (the singular set is not paved up front: over a
//!   set that paving is costly, and the proofs look only where a ball is tried). For a
//!   tilt-and-torsion set det J is enclosed over an Euler box containing it
//!   ([`det_superset`]): proving det J ≠ 0 over a superset proves it over the set.
//! - For a family of robots the stroke part is [`super::set_family`]'s, zeros are proved for the
//!   nominal member, and ball proofs are cover proofs (no closest-zero exclusion).
//! - det J ≡ 0 at an exactly representable rotation of S (bounds and multiples of 90° of the
//!   angles; Fichter's psi = 90°) is detected with [`crate::exact`]: no ball is admissible.

use super::certify::{c3, has_proved_zero, project, zero_toward};
use super::limits::LimitKind;
use super::problem::{
    radius_cap, region_actives, Active, Msfs, MsfsError, MsfsOptions, ACTIVE_ABS, ACTIVE_SLACK,
    CELLS_PER_EPS, COVER_EPS_DIV, COVER_EPS_MIN, PROOF_REL_WIDTH, SING_ACTIVE_REL, TRY_BELOW,
};
use super::set_family::{NodeForms, SetFamily, NO_SPLIT};
use super::set_limits::SetLimits;
use crate::cubic::DetCubic;
use crate::exact::det_identically_zero;
use crate::kin::M3;
use crate::orientation_set::{AngleBox, OrientationSet};
use crate::predicates::Workspace;
use crate::robot::Robot;
use crate::set_predicates::{Node, SetTree};
use gough_core::ball::{
    ball_cube, dist_range, free_radius, maximize_with, BallProver, BoxGrid, BoxVerdict, Eval,
    FreeTest, Layered, ProofStats, SearchOptions, SharedBallProblem, WitnessSet, Witnesses,
};
use gough_core::{iv, point, Interval, IntervalBox};
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicU64, Ordering as AtomicOrdering};
use std::sync::Arc;
use std::time::Instant;

/// Undecided boxes one ball proof over a set may meet.
const SET_PROOF_BUDGET: u32 = 20_000;
/// Orientation nodes one ball proof may evaluate (then every box is left undecided and the
/// proof ends on its box budget).
const PROOF_NODE_BUDGET: u64 = 200_000;
/// Proof boxes an orientation-node evaluation counts for in `max_proof_boxes`.
const NODE_WORK: u64 = 10;
/// Angle sub-boxes one lower bound of `g_T(c)` may evaluate.
const ANGLE_NODE_BUDGET: u32 = 4_000;
/// Orientation nodes one position box of a ball proof (or one point's sign test) may split.
const DET_NODE_BUDGET: u32 = 64;
/// Deepest orientation node the det J tests use.
const DET_MAX_DEPTH: u32 = 18;
/// Angle sub-boxes one bracket of the pose limits' distance may evaluate.
const LIMIT_NODE_BUDGET: u32 = 4_000;
/// Sweeps of the f64 coordinate search for a worst orientation.
const SWEEPS: usize = 30;
/// Rounds of re-choosing a family's worst member at a new worst orientation.
const MEMBER_ROUNDS: usize = 3;
/// Samples of the 1D search along one angle.
const LINE_SAMPLES: usize = 24;

/// The stroke end of a leg constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum End {
    Min,
    Max,
}

/// A leg `(a, b)` in f64.
type Leg = ([f64; 3], [f64; 3]);

/// Constraint j = 2 i + (0: ρ_min, 1: ρ_max).
fn end_of(j: usize) -> End {
    if j % 2 == 0 {
        End::Min
    } else {
        End::Max
    }
}

/// The Euler angles `[phi, theta, psi]` (degrees, `Q = Rz(psi)·Ry(theta)·Rx(phi)`) of the
/// rotation at angles `a` of the set (for a tilt-and-torsion set, converted from its matrix).
#[must_use]
pub fn euler_angles(set: &OrientationSet, a: [f64; 3]) -> [f64; 3] {
    match set {
        OrientationSet::EulerRange { .. } => a.map(|v| v + 0.0),
        OrientationSet::TiltTorsion { .. } => {
            let q = set.matrix_f64(a);
            let theta = (-q[2][0]).clamp(-1.0, 1.0).asin();
            let (phi, psi) = if q[2][0].abs() < 1.0 - 1e-12 {
                (q[2][1].atan2(q[2][2]), q[1][0].atan2(q[0][0]))
            } else {
                // Gimbal lock: psi = 0 by convention.
                ((-q[1][2]).atan2(q[1][1]), 0.0)
            };
            [phi, theta, psi].map(|v| v.to_degrees() + 0.0)
        }
    }
}

/// Candidate values of one angle for the exact det J ≡ 0 test: its bounds and the multiples
/// of 90° inside.
fn exact_candidates(r: [f64; 2]) -> Vec<f64> {
    let mut v = vec![r[0], r[1]];
    let mut k = (r[0] / 90.0).ceil();
    while k * 90.0 <= r[1] {
        v.push(k * 90.0);
        k += 1.0;
    }
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// An orientation of the set (its angles) at which det J ≡ 0 is proved exactly, if any among
/// the candidates (per angle: bounds and multiples of 90°; for a tilt-and-torsion set also
/// tilt 0 with the torsion candidates). Only rotations with exactly representable entries
/// can be tested.
#[must_use]
pub fn identically_singular(robot: &Robot, set: &OrientationSet) -> Option<[f64; 3]> {
    let b = set.angles();
    let c: [Vec<f64>; 3] = std::array::from_fn(|k| exact_candidates(b[k]));
    let mut tried: Vec<[f64; 3]> = Vec::new();
    let mut cands: Vec<[f64; 3]> = Vec::new();
    if matches!(set, OrientationSet::TiltTorsion { .. }) {
        for &s in &c[2] {
            cands.push([0.0, 0.0, s]);
        }
    }
    for &x in &c[0] {
        for &y in &c[1] {
            for &z in &c[2] {
                cands.push([x, y, z]);
            }
        }
    }
    for a in cands {
        if tried.contains(&a) {
            continue;
        }
        tried.push(a);
        if det_identically_zero(robot, &set.at(a)) == Some(true) {
            return Some(a);
        }
    }
    None
}

/// A set of orientations containing `set` on which det J is enclosed: the set itself for an
/// Euler box; for a tilt-and-torsion set with `α < 90°` the Euler box
/// `[−α, α] × [−α, α] × [T0 − δ, T1 + δ]`, `tan δ = (1 − cos α)/(2 cos α)` (its azimuth
/// parametrisation makes the Taylor form of det J loose).
///
/// Why it contains the set: `Rz(a)·Ry(t)·Rz(s − a) = R_k(t)·Rz(s) = Rz(s)·R_k'(t)`, rotations
/// by t about the horizontal axes `k = (−sin a, cos a, 0)` and `k' = Rz(−s) k`. With
/// `k' = (x, y, 0)`, the ZYX angles of `R_k'(t)` are `theta' = asin(y sin t)`,
/// `phi' = atan2(x sin t, cos t)` (both at most t in size) and
/// `psi' = atan2((1 − cos t) x y, 1 − (1 − cos t) y²)`, `|tan psi'| ≤ (1 − cos t)/(2 cos t)`;
/// so `Q = Rz(s + psi')·Ry(theta')·Rx(phi')`.
#[must_use]
pub fn det_superset(set: &OrientationSet) -> OrientationSet {
    match set {
        OrientationSet::EulerRange { .. } => *set,
        OrientationSet::TiltTorsion { ranges } => {
            let alpha = ranges.tilt[1];
            if alpha >= 89.0 {
                return *set;
            }
            // δ rounded up generously (f64 here is only a few ulps off; the margin is 1e-9°
            // plus a relative 1e-9).
            let r = alpha.to_radians();
            let delta = ((1.0 - r.cos()) / (2.0 * r.cos())).atan().to_degrees();
            let delta = delta * (1.0 + 1e-9) + 1e-9;
            let a = alpha * (1.0 + 1e-12) + 1e-12;
            OrientationSet::euler_range(
                [-a, a],
                [-a, a],
                [ranges.torsion[0] - delta, ranges.torsion[1] + delta],
            )
            .unwrap_or(*set)
        }
    }
}

/// Trigonometric degree of the rotation in each angle of the set (Euler: 1, 1, 1; azimuth of
/// a tilt-and-torsion set: 2).
fn degrees(set: &OrientationSet) -> [usize; 3] {
    match set {
        OrientationSet::EulerRange { .. } => [1, 1, 1],
        OrientationSet::TiltTorsion { .. } => [2, 1, 1],
    }
}

/// f64 heuristic: angles of the set maximising `f` (a trigonometric polynomial of degree
/// `deg[k]` in each angle): the best of `starts`, then coordinate sweeps, each an exact fit of
/// the 1D trigonometric polynomial, sampled and refined by Newton inside the range.
fn maximise(
    b: &AngleBox,
    deg: [usize; 3],
    starts: &[[f64; 3]],
    f: &dyn Fn([f64; 3]) -> f64,
) -> ([f64; 3], f64) {
    let mut best = starts[0];
    let mut fb = f(best);
    for s in &starts[1..] {
        let v = f(*s);
        if v > fb {
            (best, fb) = (*s, v);
        }
    }
    for _ in 0..SWEEPS {
        let before = fb;
        for k in 0..3 {
            let [lo, hi] = b[k];
            if hi <= lo {
                continue;
            }
            // Fit f along angle k: equispaced samples over the full turn.
            let n = 2 * deg[k] + 1;
            let mut coef = [0.0f64; 5];
            let mut samples = [0.0f64; 5];
            for (j, s) in samples.iter_mut().enumerate().take(n) {
                let mut a = best;
                a[k] = 360.0 * j as f64 / n as f64;
                *s = f(a);
            }
            let xs: Vec<f64> = (0..n)
                .map(|j| (360.0 * j as f64 / n as f64).to_radians())
                .collect();
            coef[0] = samples[..n].iter().sum::<f64>() / n as f64;
            for m in 1..=deg[k] {
                let (mut c, mut s) = (0.0, 0.0);
                for j in 0..n {
                    c += samples[j] * (m as f64 * xs[j]).cos();
                    s += samples[j] * (m as f64 * xs[j]).sin();
                }
                coef[2 * m - 1] = 2.0 * c / n as f64;
                coef[2 * m] = 2.0 * s / n as f64;
            }
            let g = |x: f64, d: u32| -> f64 {
                // d-th derivative (in radians) of the fitted polynomial.
                let mut v = if d == 0 { coef[0] } else { 0.0 };
                for m in 1..=deg[k] {
                    let mf = m as f64;
                    let (c, s) = ((mf * x).cos(), (mf * x).sin());
                    let p = mf.powi(d as i32);
                    let (a1, b1) = (coef[2 * m - 1], coef[2 * m]);
                    v += p * match d % 4 {
                        0 => a1 * c + b1 * s,
                        1 => -a1 * s + b1 * c,
                        2 => -a1 * c - b1 * s,
                        _ => a1 * s - b1 * c,
                    };
                }
                v
            };
            let (rlo, rhi) = (lo.to_radians(), hi.to_radians());
            let mut xb = best[k].to_radians();
            let mut gb = g(xb, 0);
            for j in 0..=LINE_SAMPLES {
                let x = rlo + (rhi - rlo) * j as f64 / LINE_SAMPLES as f64;
                let v = g(x, 0);
                if v > gb {
                    (xb, gb) = (x, v);
                }
            }
            for _ in 0..8 {
                let (d1, d2) = (g(xb, 1), g(xb, 2));
                if d2.is_nan() || d2 >= 0.0 {
                    break;
                }
                let x = (xb - d1 / d2).clamp(rlo, rhi);
                let v = g(x, 0);
                if v >= gb {
                    (xb, gb) = (x, v);
                } else {
                    break;
                }
            }
            let mut a = best;
            a[k] = xb.to_degrees().clamp(lo, hi);
            let v = f(a);
            if v > fb {
                (best, fb) = (a, v);
            }
        }
        if fb - before <= 1e-15 * fb.abs().max(1.0) {
            break;
        }
    }
    (best, fb)
}

/// f64 heuristic: weights λ on the simplex minimising the f64 value of the bound
/// `Σ λ_p A_p + Σ_k h_k |Σ λ_p G_p,k|` (a small linear programme): Frank–Wolfe steps on a
/// smoothed objective, exact-enough line searches by ternary search.
fn dual_weights(pieces: &[(Interval, [Interval; 3])], y: &[Interval; 3]) -> Option<Vec<f64>> {
    let n = pieces.len();
    let h: [f64; 3] = y.map(|e| e.mag());
    let a: Vec<f64> = pieces.iter().map(|p| p.0.mid()).collect();
    let g: Vec<[f64; 3]> = pieces.iter().map(|p| p.1.map(|e| e.mid())).collect();
    let mu = 1e-9;
    let phi = |lam: &[f64]| -> f64 {
        let mut v = 0.0;
        let mut gg = [0.0; 3];
        for p in 0..n {
            v += lam[p] * a[p];
            for k in 0..3 {
                gg[k] += lam[p] * g[p][k];
            }
        }
        v + (0..3)
            .map(|k| h[k] * (gg[k] * gg[k] + mu * mu).sqrt())
            .sum::<f64>()
    };
    let best_a = (0..n).min_by(|&x, &z| a[x].total_cmp(&a[z]))?;
    let mut lam = vec![0.0; n];
    lam[best_a] = 1.0;
    let mut val = phi(&lam);
    for _ in 0..60 {
        let mut gg = [0.0; 3];
        for p in 0..n {
            for k in 0..3 {
                gg[k] += lam[p] * g[p][k];
            }
        }
        let w: [f64; 3] = std::array::from_fn(|k| h[k] * gg[k] / (gg[k] * gg[k] + mu * mu).sqrt());
        let s = (0..n)
            .min_by(|&x, &z| {
                let dx = a[x] + (0..3).map(|k| w[k] * g[x][k]).sum::<f64>();
                let dz = a[z] + (0..3).map(|k| w[k] * g[z][k]).sum::<f64>();
                dx.total_cmp(&dz)
            })
            .unwrap_or(0);
        let step = |t: f64| -> Vec<f64> {
            let mut l: Vec<f64> = lam.iter().map(|x| x * (1.0 - t)).collect();
            l[s] += t;
            l
        };
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..30 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if phi(&step(m1)) <= phi(&step(m2)) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        let t = 0.5 * (lo + hi);
        let cand = step(t);
        let v = phi(&cand);
        if v.is_nan() || v >= val - 1e-15 * val.abs().max(1.0) {
            break;
        }
        (lam, val) = (cand, v);
    }
    val.is_finite().then_some(lam)
}

/// The certified MSFS problem over an orientation set.
pub struct SetProblem<'a> {
    tree: &'a SetTree,
    set: OrientationSet,
    robot: &'a Robot,
    region: IntervalBox,
    opts: MsfsOptions,
    /// Shell centres over the whole set (interval).
    root_centers: [[Interval; 3]; 6],
    /// `Z_S ∩ T` may meet the admissible balls.
    relevant: bool,
    /// Stays empty (no cover is paved over a set); reported as `singular_cover`.
    cover: BoxGrid,
    witnesses: Witnesses,
    prover: BallProver,
    /// Thin det J cubics at reference rotations of the set (zeros are proved with them).
    refs: Vec<([f64; 3], DetCubic)>,
    /// Start angles of the f64 searches: corners, midpoint (and, for a tilt-and-torsion set,
    /// azimuths at the largest tilt), then the last worst angles per constraint.
    starts: Vec<[f64; 3]>,
    /// f64 rotations, their angle derivatives and thin enclosures at the starts.
    start_q: Vec<M3<f64>>,
    start_dq: Vec<[M3<f64>; 3]>,
    start_thin: Vec<M3<Interval>>,
    warm: [[f64; 3]; 12],
    work: Arc<AtomicU64>,
    /// Joint limits and leg interference (`None`: the robot has none).
    limits: Option<SetLimits>,
    /// For a family of robots: its legs (`None`: one robot).
    fam: Option<SetFamily>,
    /// Per leg `[sup ρ_min, inf ρ_max]`: the strokes of the worst member.
    stroke: [[f64; 2]; 6],
}

/// The sign of det J on `x × n` (true: positive), refining the node within `budget`.
fn det_sign(tree: &SetTree, x: &IntervalBox, n: &Node, budget: &mut u32) -> Option<bool> {
    let e = tree.det_range(x, n);
    if e.inf() > 0.0 {
        return Some(true);
    }
    if e.sup() < 0.0 {
        return Some(false);
    }
    if *budget == 0 || n.depth >= DET_MAX_DEPTH {
        return None;
    }
    let [a, b] = tree.children(n)?;
    *budget -= 1;
    let sa = det_sign(tree, x, a, budget)?;
    let sb = det_sign(tree, x, b, budget)?;
    (sa == sb).then_some(sa)
}

/// The per-box test of "det J(·, Q) has no zero in B(c, t) for any Q of S".
struct SetNoZeroTest<'a> {
    tree: &'a SetTree,
    refs: &'a [([f64; 3], DetCubic)],
    c: [f64; 3],
    /// The closest-zero exclusion is used (one robot; a family's proof is a cover proof).
    lagrange: bool,
    /// Orientation nodes evaluated.
    evals: u64,
}

impl SetNoZeroTest<'_> {
    /// Every Q of `n`: det J has a certified sign on x, or x holds no point closest to c of
    /// `Z(Q)` (a component of `(q − c) × ∇_p det J(q, Q)` has a certified sign).
    fn excluded(&mut self, x: &IntervalBox, n: &Node, budget: &mut u32) -> bool {
        self.evals += 1;
        let e = self.tree.det_range(x, n);
        if e.inf() > 0.0 || e.sup() < 0.0 {
            return true;
        }
        if !self.lagrange {
            return self.excluded_cover(x, n, budget);
        }
        let mv = self.tree.mean_value_det(n);
        let g = [0, 1, 2].map(|k| mv.grad[k].bernstein_range(x));
        let v = [0, 1, 2].map(|k| x.get(k) - point(self.c[k]));
        let cross = [
            v[1] * g[2] - v[2] * g[1],
            v[2] * g[0] - v[0] * g[2],
            v[0] * g[1] - v[1] * g[0],
        ];
        if cross.iter().any(|x| !x.contains(0.0)) {
            return true;
        }
        if *budget == 0 || n.depth >= DET_MAX_DEPTH {
            return false;
        }
        let Some([a, b]) = self.tree.children(n) else {
            return false;
        };
        *budget -= 1;
        self.excluded(x, a, budget) && self.excluded(x, b, budget)
    }

    /// [`SetNoZeroTest::excluded`] by certified signs only (past the node `n`'s own test).
    fn excluded_cover(&mut self, x: &IntervalBox, n: &Node, budget: &mut u32) -> bool {
        if *budget == 0 || n.depth >= DET_MAX_DEPTH {
            return false;
        }
        let Some([a, b]) = self.tree.children(n) else {
            return false;
        };
        *budget -= 1;
        self.excluded(x, a, budget) && self.excluded(x, b, budget)
    }
}

/// The reference cubic whose zero set looks closest to `c` (f64 first-order estimate).
fn nearest_ref(refs: &[([f64; 3], DetCubic)], c: [f64; 3]) -> Option<usize> {
    let est = |cu: &DetCubic| {
        let f = cu.eval_f64(c);
        let g = cu.grad_f64(c);
        let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if gn > 0.0 && f.is_finite() {
            f.abs() / gn
        } else {
            f64::INFINITY
        }
    };
    (0..refs.len()).min_by(|&a, &b| est(&refs[a].1).total_cmp(&est(&refs[b].1)))
}

impl FreeTest for SetNoZeroTest<'_> {
    fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict {
        if self.evals > PROOF_NODE_BUDGET {
            return BoxVerdict::Undecided;
        }
        let mut budget = DET_NODE_BUDGET;
        if self.excluded(b, self.tree.root(), &mut budget) {
            return BoxVerdict::Excluded;
        }
        if inside && self.refs.iter().any(|(_, cu)| has_proved_zero(cu, b)) {
            BoxVerdict::Zero
        } else {
            BoxVerdict::Undecided
        }
    }

    fn zero_near(&mut self, b: &IntervalBox) -> Option<IntervalBox> {
        let m = c3(b);
        let r = nearest_ref(self.refs, m)?;
        zero_toward(&self.refs[r].1, m, 0.0)
    }
}

/// One angle sub-box of the lower-bound search with its per-constraint lower bounds.
struct AngleItem {
    key: f64,
    angles: AngleBox,
    lb: [f64; 12],
    split: [usize; 12],
    open: u16,
}
impl PartialEq for AngleItem {
    fn eq(&self, o: &Self) -> bool {
        self.key == o.key
    }
}
impl Eq for AngleItem {}
impl PartialOrd for AngleItem {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for AngleItem {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // Smallest key first.
        o.key.total_cmp(&self.key)
    }
}

impl<'a> SetProblem<'a> {
    /// Builds the problem over the set `set`; det J is enclosed over the nodes of `tree`, a
    /// tree over `set` or over a superset of it ([`det_superset`]). `ws` encloses the workspace
    /// over the whole set.
    pub fn new(
        set: OrientationSet,
        tree: &'a SetTree,
        ws: &Workspace,
        region: &IntervalBox,
        opts: MsfsOptions,
    ) -> Result<Self, MsfsError> {
        if !(opts.tol.is_finite() && opts.tol > 0.0) {
            return Err(MsfsError::Tol(opts.tol));
        }
        if region.dim() != 3 || region.is_empty() {
            return Err(MsfsError::Region);
        }
        let robot = &tree.robot;
        let bound = robot.max_ball_bound();
        let b = set.angles();
        let mut starts: Vec<[f64; 3]> = (0..8)
            .map(|j| std::array::from_fn(|k| b[k][(j >> k) & 1]))
            .collect();
        starts.push(OrientationSet::mid(&b));
        if matches!(set, OrientationSet::TiltTorsion { .. }) {
            for k in 0..8 {
                let a = 45.0 * f64::from(k);
                for s in [b[2][0], OrientationSet::mid(&b)[2], b[2][1]] {
                    starts.push([a, b[1][1], s]);
                }
            }
        }
        starts.dedup();
        // Zeros are proved for one member: the nominal one (the robot itself when it is not a
        // family).
        let nominal = robot.nominal();
        let mut refs: Vec<([f64; 3], DetCubic)> = Vec::new();
        for a in &starts {
            if refs.iter().all(|(r, _)| r != a) {
                refs.push((*a, DetCubic::new(&nominal, &set.at(*a))));
            }
        }
        // The singular set is examined lazily, by the ball proofs (from the ball's cube).
        let _ = ws;
        let eps = (bound / COVER_EPS_DIV).max(COVER_EPS_MIN);
        let cover = BoxGrid::new(eps * CELLS_PER_EPS);
        let witnesses = Witnesses::near(eps * CELLS_PER_EPS, bound);
        let start_q: Vec<M3<f64>> = starts.iter().map(|a| set.matrix_f64(*a)).collect();
        let start_dq: Vec<[M3<f64>; 3]> = starts
            .iter()
            .map(|a| {
                set.enclose_derivatives(&a.map(|v| [v, v]))
                    .map(|d| d.map(|r| r.map(|e| e.mid())))
            })
            .collect();
        let start_thin: Vec<M3<Interval>> = starts.iter().map(|a| set.at_q(*a)).collect();
        let root_centers = Workspace::new(robot, &set.enclose(&b)).centers;
        let warm = [OrientationSet::mid(&b); 12];
        let limits = SetLimits::new(robot, set, &starts);
        let stroke = std::array::from_fn(|i| {
            let s = robot.legs[i].bounds().stroke;
            [s[0][1], s[1][0]]
        });
        Ok(Self {
            tree,
            set,
            robot,
            region: *region,
            opts,
            root_centers,
            relevant: true,
            cover,
            witnesses,
            prover: BallProver::new(SET_PROOF_BUDGET, PROOF_REL_WIDTH),
            refs,
            starts,
            start_q,
            start_dq,
            start_thin,
            warm,
            work: Arc::new(AtomicU64::new(0)),
            limits,
            fam: SetFamily::new(robot),
            stroke,
        })
    }

    /// f64: the leg `(a, b)` of the member worst for constraint j at c and angles a (the
    /// robot's own leg when it is not a family).
    fn member(&self, j: usize, c: [f64; 3], a: [f64; 3]) -> Leg {
        let i = j / 2;
        match &self.fam {
            None => (self.robot.legs[i].base, self.robot.legs[i].platform),
            Some(f) => {
                let q = self.set.matrix_f64(a);
                match end_of(j) {
                    End::Max => f.farthest(i, c, &q),
                    End::Min => f.closest(i, c, &q),
                }
            }
        }
    }

    /// f64: `v · Q(θ) b` with `v = c − a` for the leg `(a, b)` (`ρ² = |v|² + |b|² + 2 v·Q b`).
    fn lever(&self, (base, b): Leg, c: [f64; 3], a: [f64; 3]) -> f64 {
        let q = self.set.matrix_f64(a);
        (0..3)
            .map(|r| (c[r] - base[r]) * (q[r][0] * b[0] + q[r][1] * b[1] + q[r][2] * b[2]))
            .sum()
    }

    /// f64 heuristic: the angles of the worst orientation of constraint j at the point c: the
    /// best start when it satisfies the first-order conditions of a maximum on the angle box
    /// (and beats the last answer), else coordinate sweeps from it and the last answer.
    ///
    /// For a family, the worst orientation of each candidate member (for ρ_max the vertices of
    /// `B_i`, each with its farthest `a`; for ρ_min the closest member), re-chosen at the new
    /// orientation until it stays, and the least slack of them.
    fn worst(&self, j: usize, c: [f64; 3], warm: &mut [[f64; 3]; 12]) -> [f64; 3] {
        let Some(f) = &self.fam else {
            return self.worst_for(self.member(j, c, warm[j]), j, c, warm);
        };
        let i = j / 2;
        let legs = match end_of(j) {
            End::Max => f
                .vertex_members(i, c, &self.set.matrix_f64(warm[j]))
                .collect(),
            End::Min => vec![self.member(j, c, warm[j])],
        };
        let mut best: Option<([f64; 3], f64)> = None;
        for mut leg in legs {
            let mut w = *warm;
            let mut a = self.worst_for(leg, j, c, &mut w);
            for _ in 0..MEMBER_ROUNDS {
                let next = self.member(j, c, a);
                if next == leg {
                    break;
                }
                leg = next;
                a = self.worst_for(leg, j, c, &mut w);
            }
            let s = self.slack_f64(j, c, a);
            if best.is_none_or(|(_, bs)| s < bs) {
                best = Some((a, s));
            }
        }
        let a = best.map_or(warm[j], |b| b.0);
        warm[j] = a;
        a
    }

    /// [`SetProblem::worst`] for the leg `(a, b)` of one robot.
    fn worst_for(&self, leg: Leg, j: usize, c: [f64; 3], warm: &mut [[f64; 3]; 12]) -> [f64; 3] {
        let sign = if end_of(j) == End::Max { 1.0 } else { -1.0 };
        let (base, b) = leg;
        let v: [f64; 3] = std::array::from_fn(|r| c[r] - base[r]);
        let dot = |q: &M3<f64>| -> f64 {
            sign * (0..3)
                .map(|r| v[r] * (q[r][0] * b[0] + q[r][1] * b[1] + q[r][2] * b[2]))
                .sum::<f64>()
        };
        let (s, fs) = (0..self.starts.len())
            .map(|s| (s, dot(&self.start_q[s])))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or((0, f64::NEG_INFINITY));
        let range = self.set.angles();
        let last = warm[j];
        let fw = sign * self.lever(leg, c, last);
        if fw <= fs {
            let a = self.starts[s];
            // The azimuth of a tilt-and-torsion set is periodic: its ends are no bounds.
            let periodic = matches!(self.set, OrientationSet::TiltTorsion { .. });
            let kkt = (0..3).all(|k| {
                if range[k][1] <= range[k][0] {
                    return true;
                }
                let g = dot(&self.start_dq[s][k]);
                if periodic && k == 0 {
                    return g == 0.0;
                }
                (a[k] == range[k][1] && g >= 0.0) || (a[k] == range[k][0] && g <= 0.0)
            });
            if kkt {
                warm[j] = a;
                return a;
            }
        }
        let starts = [self.starts[s], last];
        let f = |a: [f64; 3]| sign * self.lever(leg, c, a);
        let (a, _) = maximise(&range, degrees(&self.set), &starts, &f);
        warm[j] = a;
        a
    }

    /// f64 heuristic: [`SetProblem::worst`] warm started from each worst angle kept and each
    /// start; the angles of least slack of constraint j at c, and that slack.
    fn worst_from_all(&self, j: usize, c: [f64; 3]) -> ([f64; 3], f64) {
        let mut best = (self.warm[j], self.slack_f64(j, c, self.warm[j]));
        for w in self.warm.iter().chain(&self.starts) {
            let mut warm = self.warm;
            warm[j] = *w;
            let a = self.worst(j, c, &mut warm);
            let s = self.slack_f64(j, c, a);
            if s < best.1 {
                best = (a, s);
            }
        }
        best
    }

    /// The thin enclosure of the rotation at angles a (precomputed at the starts).
    fn thin_q(&self, a: [f64; 3]) -> M3<Interval> {
        match self.starts.iter().position(|s| *s == a) {
            Some(k) => self.start_thin[k],
            None => self.set.at_q(a),
        }
    }

    /// f64: the slack of constraint j at c and angles a.
    fn slack_f64(&self, j: usize, c: [f64; 3], a: [f64; 3]) -> f64 {
        let i = j / 2;
        let q = self.set.matrix_f64(a);
        let (base, b) = self.member(j, c, a);
        let l: [f64; 3] = std::array::from_fn(|r| {
            c[r] - base[r] + q[r][0] * b[0] + q[r][1] * b[1] + q[r][2] * b[2]
        });
        let d = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        let [lo, hi] = self.stroke[i];
        match end_of(j) {
            End::Min => d - lo,
            End::Max => hi - d,
        }
    }

    /// Interval shell centre of the leg `(a, b)` at the thin rotation `q`.
    fn thin_center(&self, (base, b): Leg, q: &M3<Interval>) -> [Interval; 3] {
        let b = b.map(point);
        let u = crate::kin::rotate(q, b);
        [0, 1, 2].map(|k| point(base[k]) - u[k])
    }

    /// Enclosure of `min(g over the whole set, [faces])` over centres `c` from the interval
    /// centres over the set (both ends valid; the upper end is loose).
    fn cheap(&self, c: &IntervalBox) -> Interval {
        let mut g = point(f64::MAX);
        for (i, ci) in self.root_centers.iter().enumerate() {
            let cb = IntervalBox::new(ci).expect("3D");
            let d = dist_range(c, &cb);
            let [lo, hi] = self.stroke[i];
            g = g.min((d - point(lo)).min(point(hi) - d));
        }
        g.min(self.faces(c))
    }

    /// Distance to the region's faces (ball-in-region), else +∞.
    fn faces(&self, c: &IntervalBox) -> Interval {
        let mut g = point(f64::MAX);
        if self.opts.ball_in_region {
            for (x, r) in c.edges().iter().zip(self.region.edges()) {
                g = g.min((*x - point(r.inf())).min(point(r.sup()) - *x));
            }
        }
        g
    }

    /// A proved upper bound of `g_T` over centres `c`, and the angles chosen per constraint.
    ///
    /// Pieces: pairs (constraint j, thin rotation θ of S), θ the f64 worst at the midpoint m
    /// and the two worst starts (corners); each gives `g_T(c) ≤ f_j(c, θ)`. Per piece, over
    /// the box (`y = c − m`, `v₀ = m − c_i(θ)`, `r₀ = |v₀|`, `n = v₀/r₀`):
    /// `ρ_max − |c − c_i| ≤ ρ_max − r₀ − n·y` (Cauchy–Schwarz) and
    /// `|c − c_i| − ρ_min ≤ r₀ − ρ_min + n·y + |y|²/(2r₀)` (concavity of √). For weights
    /// `λ ≥ 0`, `min_p L_p ≤ Σ λ_p L_p / Σ λ_p`, whose maximum over the box is explicit: with
    /// λ near the KKT multipliers the gradients cancel and the bound is second-order tight
    /// near an optimum (λ from an f64 min-norm search). The plain bound `sup f_j(·, θ)` over
    /// the box is also taken.
    fn upper_gt(&self, c: &IntervalBox, warm: &mut [[f64; 3]; 12]) -> (f64, [[f64; 3]; 12]) {
        let m = c3(c);
        let angles: [[f64; 3]; 12] = std::array::from_fn(|j| self.worst(j, m, warm));
        let est: [f64; 12] = std::array::from_fn(|j| self.slack_f64(j, m, angles[j]));
        let lowest = est.iter().copied().fold(f64::INFINITY, f64::min);
        let y: [Interval; 3] = [0, 1, 2].map(|k| c.get(k) - point(m[k]));
        let half: f64 = y.iter().map(|e| e.mag() * e.mag()).sum::<f64>().sqrt();
        let hd2 = y.iter().fold(point(0.0), |s, e| s + point(e.mag()).sqr());
        let mut cache: Vec<([f64; 3], M3<Interval>)> = Vec::new();
        let mut up = f64::INFINITY;
        // (A, G) of each piece: f ≤ A + G·y on the box (A includes the |y|² term).
        let mut pieces: Vec<(Interval, [Interval; 3])> = Vec::new();
        for j in 0..12 {
            if est[j].is_nan() || est[j] > lowest + 2.5 * half + 1e-6 * (1.0 + lowest.abs()) {
                continue;
            }
            let i = j / 2;
            let sign = if end_of(j) == End::Max { 1.0 } else { -1.0 };
            let mut cands = vec![angles[j]];
            if half > 0.0 {
                let (base, bi) = self.member(j, m, angles[j]);
                let mut by: Vec<(f64, [f64; 3])> = (0..8.min(self.starts.len()))
                    .map(|s| {
                        let q = &self.start_q[s];
                        let l: f64 = (0..3)
                            .map(|r| {
                                (m[r] - base[r])
                                    * (q[r][0] * bi[0] + q[r][1] * bi[1] + q[r][2] * bi[2])
                            })
                            .sum();
                        (sign * l, self.starts[s])
                    })
                    .collect();
                by.sort_by(|x, z| z.0.total_cmp(&x.0));
                for (_, a) in by.into_iter().take(2) {
                    if !cands.contains(&a) {
                        cands.push(a);
                    }
                }
            }
            let [lo, hi] = self.stroke[i];
            for a in cands {
                let q = match cache.iter().find(|(b, _)| *b == a) {
                    Some((_, q)) => *q,
                    None => {
                        let q = self.thin_q(a);
                        cache.push((a, q));
                        q
                    }
                };
                let leg = self.member(j, m, a);
                let c0 = self.thin_center(leg, &q);
                let cc = IntervalBox::new(&c0).expect("3D");
                let d = dist_range(c, &cc);
                let u = match end_of(j) {
                    End::Min => (d - point(lo)).sup(),
                    End::Max => (point(hi) - point(d.inf())).sup(),
                };
                up = up.min(u);
                if half == 0.0 {
                    continue;
                }
                let v0: [Interval; 3] = [0, 1, 2].map(|k| point(m[k]) - c0[k]);
                let r0 = (v0[0].sqr() + v0[1].sqr() + v0[2].sqr()).sqrt();
                if r0.is_empty() || r0.inf() <= 0.0 {
                    continue;
                }
                let n = v0.map(|e| e / r0);
                pieces.push(match end_of(j) {
                    End::Max => (point(hi) - r0, n.map(|e| -e)),
                    End::Min => (r0 - point(lo) + hd2 / (point(2.0) * r0), n),
                });
            }
        }
        if pieces.len() > 1 {
            if let Some(lam) = dual_weights(&pieces, &y) {
                let mut a = point(0.0);
                let mut g = [point(0.0); 3];
                let mut sum = point(0.0);
                for (l, (pa, pg)) in lam.iter().zip(&pieces) {
                    if *l == 0.0 {
                        continue;
                    }
                    let l = point(*l);
                    a += l * *pa;
                    for k in 0..3 {
                        g[k] += l * pg[k];
                    }
                    sum += l;
                }
                let b = (a + g[0] * y[0] + g[1] * y[1] + g[2] * y[2]) / sum;
                if b.sup().is_finite() {
                    up = up.min(b.sup());
                }
            }
        }
        (up, angles)
    }

    /// Lower bounds of the 12 constraints' slacks at c over the angle box `a` (entries not in
    /// `open` are +∞), and per constraint the angle to split (or [`NO_SPLIT`]).
    fn angle_node(&self, c: [f64; 3], a: &AngleBox, open: u16) -> ([f64; 12], [usize; 12]) {
        if let Some(f) = &self.fam {
            return self.angle_node_family(f, c, a, open);
        }
        let q = self.set.enclose_q(a);
        let dq = self.set.enclose_derivatives(a);
        let mid = OrientationSet::mid(a);
        let mut lb = [f64::INFINITY; 12];
        let mut split = [NO_SPLIT; 12];
        let mut thin: [Option<M3<Interval>>; 27] = [None; 27];
        let theta = [0, 1, 2].map(|k| iv(a[k][0], a[k][1]));
        for i in 0..6 {
            if open & (0b11 << (2 * i)) == 0 {
                continue;
            }
            let b = self.robot.legs[i].platform.map(point);
            let base = self.robot.legs[i].base;
            let u = crate::kin::rotate(&q, b);
            let l: [Interval; 3] = [0, 1, 2].map(|k| point(c[k]) - point(base[k]) + u[k]);
            let nat = l[0].sqr() + l[1].sqr() + l[2].sqr();
            let g: [Interval; 3] = [0, 1, 2].map(|k| {
                let d = crate::kin::rotate(&dq[k], b);
                point(2.0) * (l[0] * d[0] + l[1] * d[1] + l[2] * d[2])
            });
            let [rlo, rhi] = self.robot.legs[i].stroke;
            for end in [End::Min, End::Max] {
                let j = 2 * i + usize::from(end == End::Max);
                if open & (1 << j) == 0 {
                    continue;
                }
                // Expansion point: a face where the slope has a certified sign, else the
                // midpoint.
                let mut code = 0usize;
                let mut star = mid;
                let mut free = [false; 3];
                for k in 0..3 {
                    let up_side = match end {
                        End::Max => g[k].inf() >= 0.0,
                        End::Min => g[k].sup() <= 0.0,
                    };
                    let down_side = match end {
                        End::Max => g[k].sup() <= 0.0,
                        End::Min => g[k].inf() >= 0.0,
                    };
                    let digit = if a[k][0] == a[k][1] {
                        star[k] = a[k][0];
                        0
                    } else if up_side {
                        star[k] = a[k][1];
                        2
                    } else if down_side {
                        star[k] = a[k][0];
                        0
                    } else {
                        free[k] = true;
                        1
                    };
                    code = code * 3 + digit;
                }
                let qs = *thin[code].get_or_insert_with(|| self.set.at_q(star));
                let us = crate::kin::rotate(&qs, b);
                let ls: [Interval; 3] = [0, 1, 2].map(|k| point(c[k]) - point(base[k]) + us[k]);
                let mut h = ls[0].sqr() + ls[1].sqr() + ls[2].sqr();
                let mut widest = (NO_SPLIT, 0.0);
                for k in 0..3 {
                    if free[k] {
                        let t = g[k] * (theta[k] - point(star[k]));
                        if t.wid() > widest.1 {
                            widest = (k, t.wid());
                        }
                        h += t;
                    }
                }
                let (v, s) = match end {
                    End::Max => {
                        let hu = h.sup().min(nat.sup());
                        ((point(rhi) - point(hu).sqrt()).inf(), widest.0)
                    }
                    End::Min => {
                        let hl = h.inf().max(nat.inf()).max(0.0);
                        ((point(hl).sqrt() - point(rlo)).inf(), widest.0)
                    }
                };
                lb[j] = if v.is_nan() { f64::NEG_INFINITY } else { v };
                split[j] = s;
            }
        }
        (lb, split)
    }

    /// [`SetProblem::angle_node`] for a family (see [`super::set_family`]).
    fn angle_node_family(
        &self,
        f: &SetFamily,
        c: [f64; 3],
        a: &AngleBox,
        open: u16,
    ) -> ([f64; 12], [usize; 12]) {
        let mut nf = NodeForms::new(&self.set, a);
        let mut lb = [f64::INFINITY; 12];
        let mut split = [NO_SPLIT; 12];
        for i in 0..6 {
            let [rlo, rhi] = self.stroke[i];
            if open & (1 << (2 * i)) != 0 {
                (lb[2 * i], split[2 * i]) = f.min_end(&self.set, &mut nf, i, c, rlo);
            }
            if open & (1 << (2 * i + 1)) != 0 {
                (lb[2 * i + 1], split[2 * i + 1]) = f.max_end(&self.set, &mut nf, i, c, rhi);
            }
        }
        (lb, split)
    }

    /// A proved lower bound of `g_T(c)` (faces excluded): branch and bound over the angles,
    /// stopping once every constraint is proved above `target` (or on the node budget).
    fn lower_gt(&self, c: [f64; 3], target: f64, work: &mut u64) -> f64 {
        let root = self.set.angles();
        let all: u16 = (1 << 12) - 1;
        let mut heap = BinaryHeap::new();
        let mut closed = f64::INFINITY;
        let mut evals = 0u64;
        let push = |heap: &mut BinaryHeap<AngleItem>,
                    closed: &mut f64,
                    angles: AngleBox,
                    lb: [f64; 12],
                    split: [usize; 12],
                    open: u16| {
            let mut still = 0u16;
            let mut key = f64::INFINITY;
            for (j, &v) in lb.iter().enumerate() {
                if open & (1 << j) == 0 {
                    continue;
                }
                if v >= target {
                    *closed = closed.min(v);
                } else {
                    still |= 1 << j;
                    key = key.min(v);
                }
            }
            if still != 0 {
                heap.push(AngleItem {
                    key,
                    angles,
                    lb,
                    split,
                    open: still,
                });
            }
        };
        let (lb, split) = self.angle_node(c, &root, all);
        evals += 1;
        push(&mut heap, &mut closed, root, lb, split, all);
        let result = loop {
            let Some(it) = heap.pop() else {
                break closed;
            };
            // The constraint holding the smallest bound decides the split.
            let j = (0..12)
                .filter(|&j| it.open & (1 << j) != 0)
                .min_by(|&x, &y| it.lb[x].total_cmp(&it.lb[y]))
                .unwrap_or(0);
            let mut k = it.split[j];
            if k == NO_SPLIT || evals >= u64::from(ANGLE_NODE_BUDGET) {
                break closed.min(it.key);
            }
            // The derivative enclosures widen with every angle's width: split the widest
            // angle (weighted as `OrientationSet::bisect` does) when it is much wider.
            let weight = |a: &AngleBox, k: usize| -> f64 {
                let w = a[k][1] - a[k][0];
                match (&self.set, k) {
                    (OrientationSet::TiltTorsion { .. }, 0) => {
                        w * a[1][1].min(90.0).to_radians().sin()
                    }
                    _ => w,
                }
            };
            let wide = (0..3)
                .max_by(|&x, &y| weight(&it.angles, x).total_cmp(&weight(&it.angles, y)))
                .unwrap_or(k);
            if weight(&it.angles, k) < 0.25 * weight(&it.angles, wide) {
                k = wide;
            }
            let [lo, hi] = it.angles[k];
            let m = lo + 0.5 * (hi - lo);
            if lo >= m || m >= hi {
                break closed.min(it.key);
            }
            let halves = [[lo, m], [m, hi]].map(|h| {
                let mut a = it.angles;
                a[k] = h;
                a
            });
            let node = |a: &AngleBox| self.angle_node(c, a, it.open);
            // The two halves at once on the search's workers (a pure function: the same
            // bounds on any thread count).
            let bounds = if self.opts.threads == 1 {
                [node(&halves[0]), node(&halves[1])]
            } else {
                let (x, y) = rayon::join(|| node(&halves[0]), || node(&halves[1]));
                [x, y]
            };
            for (a, (lb, split)) in halves.into_iter().zip(bounds) {
                evals += 1;
                push(&mut heap, &mut closed, a, lb, split, it.open);
            }
        };
        *work += evals;
        result
    }

    /// det J has a certified sign at the point c for every Q of S.
    fn sign_at(&self, cb: &IntervalBox) -> bool {
        let mut budget = DET_NODE_BUDGET;
        det_sign(self.tree, cb, self.tree.root(), &mut budget).is_some()
    }

    /// Enclosure at a centre whose ball was not proved: radius 0 is claimed only when c is
    /// proved in T with a certified det J sign over S there (lower end −1 otherwise).
    fn unproved(&self, cb: &IntervalBox, l: f64, up: f64) -> Interval {
        let floor = if l >= 0.0 && self.sign_at(cb) {
            0.0
        } else {
            -1.0
        };
        let lo = l.min(floor);
        iv(lo.min(up), up)
    }

    /// Active constraints at c for radius r (within `slack`), with their orientations.
    fn actives(&mut self, c: [f64; 3], r: f64, slack: f64) -> Vec<Active> {
        let mut out = Vec::new();
        for j in 0..12 {
            let (a, s) = self.worst_from_all(j, c);
            if (s - r).abs() > slack {
                continue;
            }
            let i = j / 2;
            let q = self.set.matrix_f64(a);
            let (base, b) = self.member(j, c, a);
            let ci: [f64; 3] = std::array::from_fn(|k| {
                base[k] - (q[k][0] * b[0] + q[k][1] * b[1] + q[k][2] * b[2])
            });
            let v = [0, 1, 2].map(|k| c[k] - ci[k]);
            let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let [lo, hi] = self.stroke[i];
            let orientation = Some(euler_angles(&self.set, a));
            out.push(match end_of(j) {
                End::Min => Active::RhoMin {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * lo),
                    orientation,
                },
                End::Max => Active::RhoMax {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * hi),
                    orientation,
                },
            });
        }
        if self.relevant {
            let mut best: Option<([f64; 3], f64, [f64; 3])> = None;
            for (a, cu) in &self.refs {
                if let Some(q) = project(cu, c, 0.0) {
                    let d = ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2))
                        .sqrt();
                    if best.is_none_or(|(_, bd, _)| d < bd) {
                        best = Some((q, d, *a));
                    }
                }
            }
            if let Some((q, d, a)) = best {
                if (d - r).abs() <= slack.max(SING_ACTIVE_REL * (1.0 + r)) {
                    out.push(Active::Singularity {
                        point: q,
                        orientation: Some(euler_angles(&self.set, a)),
                    });
                }
            }
        }
        if let Some(l) = &mut self.limits {
            // Limits proved farther than r + 2 slack are not active.
            let b = l.bracket(c, r + 2.0 * slack, slack / 4.0, LIMIT_NODE_BUDGET);
            l.remember(b.worst);
            for (kind, point, a) in l.actives(c, r, slack, b.worst) {
                let orientation = Some(euler_angles(&self.set, a));
                out.push(match kind {
                    LimitKind::BaseJoint(i) => Active::BaseJoint {
                        leg: i + 1,
                        point,
                        orientation,
                    },
                    LimitKind::PlatformJoint(i) => Active::PlatformJoint {
                        leg: i + 1,
                        point,
                        orientation,
                    },
                    LimitKind::Interference(i, j) => Active::Interference {
                        legs: [i + 1, j + 1],
                        point,
                        orientation,
                    },
                });
            }
        }
        if self.opts.ball_in_region {
            out.extend(region_actives(&self.region, c, r, slack));
        }
        out
    }
}

/// What one evaluation of a [`SetProblem`] reads and adds to (the problem itself is shared).
struct SetJob<'w> {
    witnesses: Layered<'w>,
    prover: BallProver,
    /// Proof work (boxes, and node evaluations counted as boxes).
    work: u64,
    /// The worst angles per constraint, from the problem's and then as this evaluation found
    /// them.
    warm: [[f64; 3]; 12],
    /// Worst angles of the limits, for their upper-bound candidates.
    remember: Vec<[f64; 3]>,
}

/// What one evaluation of a [`SetProblem`] changed: witnesses found, proof counters and work,
/// the worst angles it ended with, the limits' worst angles.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct SetDelta {
    #[serde(with = "gough_core::state::boxes")]
    witnesses: Vec<IntervalBox>,
    stats: ProofStats,
    work: u64,
    warm: [[f64; 3]; 12],
    remember: Vec<[f64; 3]>,
}

impl SharedBallProblem for SetProblem<'_> {
    type Delta = SetDelta;

    fn enclose_shared(&self, eval: &Eval) -> (Interval, SetDelta) {
        let mut job = SetJob {
            witnesses: Layered::new(&self.witnesses),
            prover: BallProver::new(self.prover.budget, self.prover.rel_width),
            work: 0,
            warm: self.warm,
            remember: Vec::new(),
        };
        let e = match eval {
            Eval::Centres(c) => self.enclose_in(c, &mut job),
            Eval::Point(cb, best) => self.enclose_point_in(cb, *best, &mut job),
        };
        let d = SetDelta {
            stats: job.prover.stats,
            work: job.work,
            warm: job.warm,
            remember: job.remember,
            witnesses: job.witnesses.into_added(),
        };
        (e, d)
    }

    fn apply(&mut self, d: SetDelta) {
        self.witnesses.extend(d.witnesses);
        let s = &mut self.prover.stats;
        s.proofs += d.stats.proofs;
        s.proved += d.stats.proved;
        s.boxes += d.stats.boxes;
        self.work.fetch_add(d.work, AtomicOrdering::Relaxed);
        self.warm = d.warm;
        if let Some(l) = &mut self.limits {
            for a in d.remember {
                l.remember(a);
            }
        }
    }
}

impl SetProblem<'_> {
    /// [`BallProblem::enclose`] of one evaluation.
    fn enclose_in(&self, c: &IntervalBox, job: &mut SetJob) -> Interval {
        let g = self.cheap(c);
        if g.sup() < 0.0 {
            return g;
        }
        if self.limits.as_ref().is_some_and(|l| l.outer(c)) {
            // Every centre of the box violates a limit at some orientation: no ball.
            return point(-1.0);
        }
        let (u, _) = self.upper_gt(c, &mut job.warm);
        let mut up = u.min(g.sup());
        let mut lo = g.inf();
        if let Some(l) = &self.limits {
            up = up.min(l.upper(c, up).0);
            lo = lo.min(l.lower_box(c));
        }
        if self.relevant {
            up = up.min(job.witnesses.upper(c).max(0.0));
            lo = lo.min(0.0);
        }
        iv(lo.min(up), up)
    }

    /// [`BallProblem::enclose_point`] of one evaluation.
    fn enclose_point_in(&self, cb: &IntervalBox, best: f64, job: &mut SetJob) -> Interval {
        let g = self.cheap(cb);
        if g.sup() < 0.0 {
            return g;
        }
        if self.limits.as_ref().is_some_and(|l| l.outer(cb)) {
            return point(-1.0);
        }
        let c = c3(cb);
        let (u, _) = self.upper_gt(cb, &mut job.warm);
        let mut up = u.min(g.sup());
        // The limits' bracket (+∞ without limits).
        let mut lim = f64::INFINITY;
        if let Some(l) = &self.limits {
            let gap = self.opts.tol / (2.0 * TRY_BELOW);
            up = up.min(l.upper(cb, up).0);
            let margin = self.opts.tol / TRY_BELOW;
            if up > best.max(0.0) {
                let b = l.bracket(c, up - margin, gap, LIMIT_NODE_BUDGET);
                job.remember.push(b.worst);
                up = up.min(b.hi);
                lim = b.lo;
            } else {
                lim = l.lower_box(cb);
            }
        }
        if self.relevant {
            if let Some(r) = nearest_ref(&self.refs, c) {
                job.witnesses
                    .extend(zero_toward(&self.refs[r].1, c, up.max(0.0)));
            }
            up = up.min(job.witnesses.upper(cb).max(0.0));
        }
        if up <= best.max(0.0) {
            return self.unproved(cb, g.inf().min(lim), up);
        }
        let margin = self.opts.tol / TRY_BELOW;
        let l = self
            .lower_gt(c, up - margin, &mut job.work)
            .min(self.faces(cb).inf());
        let l = l.max(g.inf()).min(lim);
        if !self.relevant {
            return iv(l.min(up), up);
        }
        if l <= best.max(0.0) {
            return self.unproved(cb, l, up);
        }
        let up_s = job.witnesses.upper(cb);
        let mut test = SetNoZeroTest {
            tree: self.tree,
            refs: &self.refs,
            c,
            lagrange: self.fam.is_none(),
            evals: 0,
        };
        let prover = &mut job.prover;
        let mut started = 0u64;
        let proved = free_radius(
            &mut job.witnesses,
            cb,
            l.min(up_s - margin),
            best.max(0.0),
            margin,
            |t| {
                started += 1;
                prover.prove(&c, t, vec![ball_cube(&c, t)], &mut test)
            },
        );
        // A node evaluation counts as NODE_WORK proof boxes (it costs about as much).
        let evals = test.evals.saturating_mul(NODE_WORK);
        job.work += started + evals;
        let up = up
            .min(job.witnesses.upper(cb).max(0.0))
            .max(proved.unwrap_or(0.0));
        match proved {
            Some(t) => iv(t, up.max(t)),
            None => self.unproved(cb, l, up),
        }
    }
}

/// Certified MSFS over the orientation set of `tree` and centres in `region` (see the
/// module docs); `ws` encloses the workspace over the whole set. A budget ends the search
/// with the bracket so far (`stopped`).
pub fn certified_set_msfs(
    tree: &SetTree,
    ws: &Workspace,
    region: &IntervalBox,
    opts: &MsfsOptions,
) -> Result<Msfs, MsfsError> {
    let start = Instant::now();
    let sup = det_superset(&tree.set);
    let own;
    let det_tree = if sup == tree.set {
        tree
    } else {
        own = SetTree::new(&tree.robot, sup);
        &own
    };
    let mut p = SetProblem::new(tree.set, det_tree, ws, region, opts.clone())?;
    let cancel = opts.cancel.clone();
    let (work, max_work) = (Arc::clone(&p.work), opts.max_proof_boxes);
    let stop = move || {
        cancel
            .as_ref()
            .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
            || work.load(AtomicOrdering::Relaxed) > max_work
    };
    let m = maximize_with(
        &mut p,
        region,
        &SearchOptions {
            tol: opts.tol,
            max_boxes: opts.max_boxes,
            time_limit: opts.time_limit.map(|t| t.saturating_sub(start.elapsed())),
            cap: radius_cap(ws, region, opts.ball_in_region),
            stop: Some(&stop),
            threads: opts.threads,
            exchange: opts.exchange.as_deref(),
        },
    );
    let center = m.center.as_ref().map(|c| [c[0], c[1], c[2]]);
    let active = match center {
        Some(c) => p.actives(
            c,
            m.lo,
            (if m.converged { m.hi - m.lo } else { 0.0 }).max(opts.tol) * ACTIVE_SLACK + ACTIVE_ABS,
        ),
        None => Vec::new(),
    };
    Ok(Msfs {
        center,
        lo: m.lo,
        hi: m.hi,
        converged: m.converged,
        stopped: m.stopped,
        active,
        boxes: m.boxes,
        singular_relevant: p.relevant,
        singular_cover: p.cover.len(),
    })
}
