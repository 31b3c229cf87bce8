//! Leg interference as a workspace constraint, and its certified test.
//!
//! Leg `i` is the capsule of diameter `d_i` around the segment `S_i = [a_i, p + Q b_i]`. Legs
//! `i` and `j` (both with a diameter) interfere when `δ_ij(p) = dist(S_i, S_j) < D_ij =
//! (d_i + d_j)/2`; the constraint is `δ_ij ≥ D_ij`. With `w = a_i − a_j` and
//! `E_i = p + Q b_i − a_i`, `S_i − S_j = { w + s E_i − t E_j : s, t ∈ [0, 1] }`.
//!
//! **Soundness.** Over a position box (for every member of a family and the true rotation:
//! `a_i`, `Q b_i` are interval enclosures):
//! - *upper*: for any fixed `(s, t)`, `δ_ij(p) ≤ |w + s E_i − t E_j|`, enclosed in intervals;
//! - *lower*: for any `n ≠ 0`, `δ_ij(p) ≥ min_{s,t} n·(w + s E_i − t E_j) / |n|
//!   = (n·w + min(0, n·E_i) − max(0, n·E_j)) / |n|` (a linear function on the unit square is
//!   smallest at a corner), with the numerator's lower end and `|n|`'s upper end.
//!
//! `(s, t)` and `n` are f64 choices (closest points of the segments at the box midpoint): they
//! only decide how tight the bounds are. Inner when every checked pair's lower bound is at
//! least `D_ij` (rounded up), Outer when one pair's upper bound is below `D_ij` (rounded down).

use crate::kin::{self, M3, V3};
use crate::robot::Robot;
use gough_core::{point, Interval, IntervalBox, Test, Verdict};
use std::collections::BinaryHeap;

/// One checked pair of legs.
#[derive(Clone, Debug)]
struct Pair {
    i: usize,
    j: usize,
    /// `a_i − a_j`.
    w: V3<Interval>,
    /// `Q b_i − a_i`, `Q b_j − a_j` (so `E = p + e`).
    ei: V3<Interval>,
    ej: V3<Interval>,
    /// `D_ij = (d_i + d_j)/2`.
    reach: Interval,
    /// The joint boxes and the rotation, for a family at one (interval) rotation.
    members: Option<Members>,
}

/// `A_i`, `A_j` (base joint boxes), `B_i`, `B_j` (platform joint boxes) and `Q`: every member
/// and rotation has `a ∈ A`, `b ∈ B`, `Q ∈ q`.
#[derive(Clone, Debug)]
struct Members {
    a: [V3<Interval>; 2],
    b: [V3<Interval>; 2],
    q: M3<Interval>,
}

/// Evaluations of the compass search for the segment parameters (a heuristic).
const BEST_ST_EVALS: u32 = 400;

/// f64 parameters `(s, t)` of the closest points of `[p1, p1 + d1]` and `[p2, p2 + d2]`
/// (`r = p1 − p2`).
#[must_use]
pub fn closest_params(r: [f64; 3], d1: [f64; 3], d2: [f64; 3]) -> (f64, f64) {
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let clamp = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let tiny = 1e-300;
    if a <= tiny && e <= tiny {
        return (0.0, 0.0);
    }
    if a <= tiny {
        return (0.0, clamp(f / e));
    }
    let c = dot(d1, r);
    if e <= tiny {
        return (clamp(-c / a), 0.0);
    }
    let b = dot(d1, d2);
    let denom = a * e - b * b;
    let s = if denom > 0.0 {
        clamp((b * f - c * e) / denom)
    } else {
        0.0
    };
    let t = (b * s + f) / e;
    if t < 0.0 {
        (clamp(-c / a), 0.0)
    } else if t > 1.0 {
        (clamp((b - c) / a), 1.0)
    } else {
        (s, t)
    }
}

/// `[lo, hi]` bounds of an f64 expression evaluated with every operation rounded outward.
#[derive(Clone, Copy)]
struct Lh(f64, f64);

impl Lh {
    fn of(x: Interval) -> Self {
        Self(x.inf(), x.sup())
    }
    fn add(self, o: Self) -> Self {
        Self((self.0 + o.0).next_down(), (self.1 + o.1).next_up())
    }
    /// `c · self` for an f64 `c`.
    fn scale(self, c: f64) -> Self {
        let (x, y) = (c * self.0, c * self.1);
        let (lo, hi) = if c >= 0.0 { (x, y) } else { (y, x) };
        Self(lo.next_down(), hi.next_up())
    }
    fn mid(self) -> f64 {
        0.5 * self.0 + 0.5 * self.1
    }
    /// An upper bound of `x²` over the interval.
    fn sqr_hi(self) -> f64 {
        let m = self.0.abs().max(self.1.abs());
        (m * m).next_up()
    }
}

/// Lower end of `n·v` (`n` f64).
fn dot_lo(n: [f64; 3], v: &[Lh; 3]) -> f64 {
    let t = |k: usize| v[k].scale(n[k]).0;
    ((t(0) + t(1)).next_down() + t(2)).next_down()
}

/// Upper end of `n·v`.
fn dot_hi(n: [f64; 3], v: &[Lh; 3]) -> f64 {
    let t = |k: usize| v[k].scale(n[k]).1;
    ((t(0) + t(1)).next_up() + t(2)).next_up()
}

impl Pair {
    /// Certified `[lower, upper]` bounds of `δ_ij` over the box `p` (see the module docs); the
    /// upper bound only when the lower one is below `skip_upper` (else `+∞`).
    fn bounds(&self, p: &[Lh; 3], skip_upper: f64) -> (f64, f64) {
        let w = self.w.map(Lh::of);
        let ei: [Lh; 3] = std::array::from_fn(|k| p[k].add(Lh::of(self.ei[k])));
        let ej: [Lh; 3] = std::array::from_fn(|k| p[k].add(Lh::of(self.ej[k])));
        let mid = |v: &[Lh; 3]| v.map(Lh::mid);
        let (wm, d1, d2) = (mid(&w), mid(&ei), mid(&ej));
        let (s, t) = closest_params(wm, d1, d2);
        let v = [0, 1, 2].map(|k| wm[k] + s * d1[k] - t * d2[k]);
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let lower = if len.is_finite() && len > 0.0 {
            let n = v.map(|x| x / len);
            let num = ((dot_lo(n, &w) + dot_lo(n, &ei).min(0.0)).next_down()
                - dot_hi(n, &ej).max(0.0))
            .next_down();
            let nn = ((n[0] * n[0]).next_up() + (n[1] * n[1]).next_up()).next_up();
            let nn = (nn + (n[2] * n[2]).next_up()).next_up();
            let norm = nn.sqrt().next_up();
            if num > 0.0 && norm.is_finite() {
                (num / norm).next_down().max(0.0)
            } else {
                0.0
            }
        } else {
            0.0
        };
        if lower >= skip_upper {
            return (lower, f64::INFINITY);
        }
        let mut sum = 0.0f64;
        for k in 0..3 {
            let c = w[k].add(ei[k].scale(s)).add(ej[k].scale(-t));
            sum = (sum + c.sqr_hi()).next_up();
        }
        let upper = if sum.is_finite() {
            sum.sqrt().next_up()
        } else {
            f64::INFINITY
        };
        (lower, upper)
    }
}

/// The box's first three edges as bounds.
fn position(x: &IntervalBox) -> [Lh; 3] {
    [0, 1, 2].map(|k| Lh::of(x.get(k)))
}

/// The distance from a centre to the interference set of a pair, `Z_ij = { p : δ_ij(p) < D_ij }`.
///
/// With `v(s, t) = w + s e_i − t e_j` (`e = Q b − a`), the points of the segments at parameters
/// `s, t` differ by `(s − t) p + v`, so `Z_ij = ⋃_{s ≠ t} B°(−v/(s − t), D/|s − t|)` (the set
/// `s = t` adds nothing while `|v(s, s)| ≥ D`, checked). The signed distance from `c` to `Z_ij`
/// is therefore `min_{s,t} φ(s, t)`, `φ = (|(s − t) c + v| − D) / |s − t|` (negative: `c ∈ Z_ij`).
/// Lower bound: branch and bound over cells of `[0, 1]²` with the natural interval extension
/// and the mean-value form of `φ` (cells not meeting `s = t`); upper bound: `φ` at cell
/// midpoints. Both are enclosures over every centre of the box, member and rotation.
#[derive(Clone, Copy, Debug)]
pub struct PairDistance {
    pub legs: (usize, usize),
    /// `lower ≤ dist(c, Z_ij) ≤ upper` (signed) for every centre of the box.
    pub lower: f64,
    pub upper: f64,
    /// The parameters `(s, t)` of the best upper bound (touching points).
    pub st: (f64, f64),
}

/// `φ` and its lower bound over a cell (ordered for a min-heap on `lower`).
struct PhiCell {
    s: Interval,
    t: Interval,
    lower: f64,
}

impl PartialEq for PhiCell {
    fn eq(&self, o: &Self) -> bool {
        self.lower.total_cmp(&o.lower).is_eq()
    }
}
impl Eq for PhiCell {}
impl PartialOrd for PhiCell {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for PhiCell {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.lower.total_cmp(&self.lower)
    }
}

impl Pair {
    /// `u = (s − t) c + v(s, t)` and `m = s − t`.
    fn u(&self, s: Interval, t: Interval, c: &V3<Interval>) -> (V3<Interval>, Interval) {
        let d = s - t;
        (
            std::array::from_fn(|k| d * c[k] + self.w[k] + s * self.ei[k] - t * self.ej[k]),
            d,
        )
    }

    /// Enclosure of `φ` at the point `(s, t)` (`None` on the diagonal).
    fn phi_point(&self, s: f64, t: f64, c: &V3<Interval>) -> Option<Interval> {
        if s == t {
            return None;
        }
        let (u, d) = self.u(point(s), point(t), c);
        Some((kin::norm2(u).sqrt() - self.reach) / d.abs())
    }

    /// An upper bound of `min φ` at `(s, t)` over the members, for every centre of `c`: `φ` of
    /// the hull, and of the member whose joints are the corners of their boxes nearest along
    /// the f64 direction of `u` at the midpoint (any member bounds the least one).
    fn phi_upper(&self, s: f64, t: f64, c: &V3<Interval>) -> Option<f64> {
        let hull = self.phi_point(s, t, c)?.sup();
        let Some(m) = &self.members else {
            return Some(hull);
        };
        let Some(n) = self.direction(s, t, c) else {
            return Some(hull);
        };
        let [ai, aj, bi, bj] = member_corners(m, n).map(|v| v.map(point));
        let (bi, bj) = (kin::rotate(&m.q, bi), kin::rotate(&m.q, bj));
        let (si, ti, d) = (point(s), point(t), point(s) - point(t));
        let one = point(1.0);
        let u: V3<Interval> = std::array::from_fn(|k| {
            d * c[k] + (one - si) * ai[k] - (one - ti) * aj[k] + si * bi[k] - ti * bj[k]
        });
        let member = ((kin::norm2(u).sqrt() - point(self.reach.sup())) / d.abs()).sup();
        Some(hull.min(member))
    }

    /// f64 unit direction of `u(s, t)` at the midpoint of `c` (`None` at 0): nominal, then,
    /// for a family, that of the member chosen by the previous direction ([`member_corners`]),
    /// a few times.
    fn direction(&self, s: f64, t: f64, c: &V3<Interval>) -> Option<[f64; 3]> {
        let d = s - t;
        let unit = |u: [f64; 3]| {
            let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            (len.is_finite() && len > 0.0).then(|| u.map(|x| x / len))
        };
        let mut n = unit([0, 1, 2].map(|k| {
            d * c[k].mid() + self.w[k].mid() + s * self.ei[k].mid() - t * self.ej[k].mid()
        }))?;
        if let Some(m) = &self.members {
            let qm = m.q.map(|r| r.map(|x| x.mid()));
            for _ in 0..MEMBER_ROUNDS {
                let [ai, aj, bi, bj] = member_corners(m, n);
                let (qbi, qbj) = (kin::rotate(&qm, bi), kin::rotate(&qm, bj));
                let u = [0, 1, 2].map(|k| {
                    d * c[k].mid() + (1.0 - s) * ai[k] - (1.0 - t) * aj[k] + s * qbi[k] - t * qbj[k]
                });
                match unit(u) {
                    Some(v) if v != n => n = v,
                    _ => break,
                }
            }
        }
        Some(n)
    }

    /// For a family, a lower bound of `φ` over the cell and every member (`−∞`: none): for
    /// a fixed direction n, `|u| ≥ n·u/|n|` and `n·u = (s − t) n·c + N(s, t)` with
    /// `N ≥ (1 − s) min n·A_i − (1 − t) max n·A_j + s min n·Q B_i − t max n·Q B_j`, linear in
    /// `(s, t)`; `(N − D|n|)/|s − t|` is linear-fractional, least at a corner of the cell. Exact
    /// over the members (each joint box enters once), second order in the cell's size.
    fn support_lower(&self, s: Interval, t: Interval, c: &V3<Interval>) -> f64 {
        let none = f64::NEG_INFINITY;
        let Some(m) = &self.members else {
            return none;
        };
        let d = s - t;
        let sigma = if d.inf() > 0.0 {
            1.0
        } else if d.sup() < 0.0 {
            -1.0
        } else {
            return none;
        };
        let Some(n) = self.direction(s.mid(), t.mid(), c) else {
            return none;
        };
        let np = n.map(point);
        let nn = kin::norm2(np).sqrt();
        let qn = transpose_iv(&m.q, np);
        let al = dot_iv(np, m.a[0]).inf();
        let be = dot_iv(np, m.a[1]).sup();
        let ga = dot_iv(qn, m.b[0]).inf();
        let et = dot_iv(qn, m.b[1]).sup();
        let nc = dot_iv(np, *c);
        let centre = if sigma > 0.0 { nc.inf() } else { (-nc).inf() };
        let k = point((point(self.reach.sup()) * nn).sup());
        let one = point(1.0);
        let mut least = f64::INFINITY;
        for s0 in [s.inf(), s.sup()] {
            for t0 in [t.inf(), t.sup()] {
                let (sp, tp) = (point(s0), point(t0));
                let num = (one - sp) * point(al) - (one - tp) * point(be) + sp * point(ga)
                    - tp * point(et);
                least = least.min(((num - k) / (sp - tp).abs()).inf());
            }
        }
        let bracket = (point(centre) + point(least)).inf();
        let lower = (point(bracket) / nn).inf();
        if lower.is_nan() {
            none
        } else {
            lower
        }
    }

    /// A lower bound of `φ` over the cell `S × T` (`−∞`: none), and enclosures of `∂φ/∂s`,
    /// `∂φ/∂t` over it (`None` when the cell meets `s = t`).
    fn phi_lower(
        &self,
        s: Interval,
        t: Interval,
        c: &V3<Interval>,
    ) -> (f64, Option<(Interval, Interval)>) {
        let (u, d) = self.u(s, t, c);
        let n = kin::norm2(u).sqrt();
        let num = n - self.reach;
        let m = d.abs();
        if m.inf() <= 0.0 {
            // The cell meets s = t: φ ≥ num / max |s − t| when num > 0.
            let low = if num.inf() > 0.0 {
                (num.inf() / m.sup()).next_down()
            } else {
                f64::NEG_INFINITY
            };
            return (low, None);
        }
        let natural = (num / m).inf();
        // Mean-value form in (s, t).
        let sigma = if d.inf() > 0.0 { 1.0 } else { -1.0 };
        let (sm, tm) = (s.mid(), t.mid());
        let Some(at_mid) = self.phi_point(sm, tm, c) else {
            return (natural, None);
        };
        let du_s: V3<Interval> = std::array::from_fn(|k| c[k] + self.ei[k]);
        let du_t: V3<Interval> = std::array::from_fn(|k| -(c[k] + self.ej[k]));
        let dot = |a: &V3<Interval>, b: &V3<Interval>| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let (dn_s, dn_t) = (dot(&u, &du_s) / n, dot(&u, &du_t) / n);
        let sg = point(sigma);
        let m2 = m.sqr();
        let g_s = dn_s / m - num * sg / m2;
        let g_t = dn_t / m + num * sg / m2;
        let mv = at_mid + g_s * (s - point(sm)) + g_t * (t - point(tm));
        let support = self.support_lower(s, t, c);
        (natural.max(mv.inf()).max(support), Some((g_s, g_t)))
    }

    /// The cell `S × T` reduced by monotonicity (`None`: it cannot hold the minimum over
    /// `[0, 1]²`): where `∂φ/∂s > 0` on the cell the minimum over it lies on `s = inf S`,
    /// a face shared with the neighbouring cell unless `inf S = 0` (then the cell becomes
    /// that face); likewise for `∂φ/∂s < 0` and for t.
    fn cell(&self, mut s: Interval, mut t: Interval, c: &V3<Interval>) -> Option<PhiCell> {
        for _ in 0..3 {
            let (lower, grad) = self.phi_lower(s, t, c);
            let Some((gs, gt)) = grad else {
                return Some(PhiCell { s, t, lower });
            };
            let face = |x: Interval, g: Interval| -> Option<Option<Interval>> {
                if x.wid() > 0.0 && g.inf() > 0.0 {
                    Some((x.inf() == 0.0).then(|| point(0.0)))
                } else if x.wid() > 0.0 && g.sup() < 0.0 {
                    Some((x.sup() == 1.0).then(|| point(1.0)))
                } else {
                    None
                }
            };
            match (face(s, gs), face(t, gt)) {
                (None, None) => return Some(PhiCell { s, t, lower }),
                (Some(None), _) | (_, Some(None)) => return None,
                (fs, ft) => {
                    if let Some(Some(v)) = fs {
                        s = v;
                    }
                    if let Some(Some(v)) = ft {
                        t = v;
                    }
                }
            }
        }
        let (lower, _) = self.phi_lower(s, t, c);
        Some(PhiCell { s, t, lower })
    }

    /// f64 `φ` at `c` (heuristics; `+∞` on the diagonal).
    fn phi_f64(&self, s: f64, t: f64, c: [f64; 3]) -> f64 {
        let d = s - t;
        if d == 0.0 {
            return f64::INFINITY;
        }
        let u = [0, 1, 2]
            .map(|k| d * c[k] + self.w[k].mid() + s * self.ei[k].mid() - t * self.ej[k].mid());
        ((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() - self.reach.mid()) / d.abs()
    }

    /// f64 minimiser of `φ` at `c` (heuristic): the best of a 6 × 6 grid, then a compass
    /// search in the unit square (axes and diagonals, at most [`BEST_ST_EVALS`] evaluations).
    fn best_st(&self, c: [f64; 3]) -> (f64, f64) {
        let mut best = (f64::INFINITY, (0.0, 1.0));
        for a in 0..=5 {
            for b in 0..=5 {
                let (s, t) = (f64::from(a) / 5.0, f64::from(b) / 5.0);
                let v = self.phi_f64(s, t, c);
                if v < best.0 {
                    best = (v, (s, t));
                }
            }
        }
        let mut step = 0.1;
        // Capped: near the diagonal s = t, φ may keep decreasing in ever smaller steps.
        let mut evals = 0u32;
        while step > 1e-9 && evals < BEST_ST_EVALS {
            let (s, t) = best.1;
            let mut moved = false;
            for (ds, dt) in [
                (step, 0.0),
                (-step, 0.0),
                (0.0, step),
                (0.0, -step),
                (step, step),
                (-step, -step),
                (step, -step),
                (-step, step),
            ] {
                evals += 1;
                let (s2, t2) = ((s + ds).clamp(0.0, 1.0), (t + dt).clamp(0.0, 1.0));
                let v = self.phi_f64(s2, t2, c);
                if v < best.0 {
                    best = (v, (s2, t2));
                    moved = true;
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        best.1
    }

    /// A certified upper bound of `min φ` over every centre of `c`: `φ` at the f64 minimiser
    /// for the box's midpoint.
    fn upper_bound(&self, c: &V3<Interval>) -> (f64, (f64, f64)) {
        let st = self.best_st(c.map(|x| x.mid()));
        match self.phi_upper(st.0, st.1, c) {
            Some(v) => (v, st),
            None => (f64::INFINITY, st),
        }
    }

    /// Certified bounds of the signed distance from the centres `c` to `Z_ij`, refined until
    /// `upper − lower ≤ gap` or `budget` cells.
    fn distance(&self, c: &V3<Interval>, gap: f64, budget: u32) -> (f64, f64, (f64, f64)) {
        // s = t: the difference v(s, s) does not depend on p; |v(s, s)| < D for some s
        // would make every pose interfere (checked on [0, 1] in intervals).
        let unit = gough_core::iv(0.0, 1.0);
        let diag: V3<Interval> =
            std::array::from_fn(|k| self.w[k] + unit * (self.ei[k] - self.ej[k]));
        if kin::norm2(diag).sqrt().inf() < self.reach.sup() {
            // Not excluded: no certified lower bound from this formula.
            let mut best = (f64::INFINITY, (0.5, 0.5));
            for (s, t) in [(0.0, 1.0), (1.0, 0.0)] {
                if let Some(v) = self.phi_upper(s, t, c) {
                    if v < best.0 {
                        best = (v, (s, t));
                    }
                }
            }
            return (f64::NEG_INFINITY, best.0, best.1);
        }
        let mut upper = self.upper_bound(c);
        let mut heap: BinaryHeap<PhiCell> = BinaryHeap::new();
        let push = |heap: &mut BinaryHeap<PhiCell>,
                    upper: &mut (f64, (f64, f64)),
                    s: Interval,
                    t: Interval| {
            let (sm, tm) = (s.mid(), t.mid());
            if let Some(v) = self.phi_upper(sm, tm, c) {
                if v < upper.0 {
                    *upper = (v, (sm, tm));
                }
            }
            if let Some(cell) = self.cell(s, t, c) {
                heap.push(cell);
            }
        };
        // Start from a 4 × 4 grid of cells.
        for a in 0..4 {
            for b in 0..4 {
                let q = |k: i32| gough_core::iv(f64::from(k) / 4.0, f64::from(k + 1) / 4.0);
                push(&mut heap, &mut upper, q(a), q(b));
            }
        }
        let mut cells = 16u32;
        loop {
            // The cell of smallest lower bound.
            let Some(cell) = heap.pop() else {
                return (upper.0, upper.0, upper.1);
            };
            let low = cell.lower;
            if upper.0 - low <= gap || cells >= budget || low >= upper.0 {
                return (low.min(upper.0), upper.0, upper.1);
            }
            let (s, t) = (cell.s, cell.t);
            if s.wid() >= t.wid() && s.wid() > 0.0 {
                let m = s.mid();
                push(&mut heap, &mut upper, gough_core::iv(s.inf(), m), t);
                push(&mut heap, &mut upper, gough_core::iv(m, s.sup()), t);
            } else {
                let m = t.mid();
                push(&mut heap, &mut upper, s, gough_core::iv(t.inf(), m));
                push(&mut heap, &mut upper, s, gough_core::iv(m, t.sup()));
            }
            cells += 2;
        }
    }
}

/// Bounds of one pair's segment distance over a box: `lower ≤ δ_ij ≤ upper` on the box.
#[derive(Clone, Copy, Debug)]
pub struct PairBounds {
    /// The legs, 0-based.
    pub legs: (usize, usize),
    pub lower: f64,
    pub upper: f64,
    /// `D_ij`, the mean of the two diameters.
    pub reach: Interval,
}

/// The interference constraints of a robot at an (interval) orientation: Inner when no
/// checked pair interferes anywhere on the box, Outer when one pair interferes on all of it.
#[derive(Clone, Debug)]
pub struct InterferenceTest {
    pairs: Vec<Pair>,
}

impl InterferenceTest {
    /// The test of `robot`'s legs at `q`; `None` when fewer than two legs have a diameter.
    #[must_use]
    pub fn new(robot: &Robot, q: &M3<Interval>) -> Option<Self> {
        let mut t = Self::from_platform_points(robot, &kin::platform_points::<Interval>(robot, q))?;
        if robot.legs.iter().any(|l| l.bounds.is_some()) {
            for pr in &mut t.pairs {
                pr.members = Some(Members {
                    a: [pr.i, pr.j].map(|i| kin::base::<Interval>(&robot.legs[i])),
                    b: [pr.i, pr.j].map(|i| kin::platform::<Interval>(&robot.legs[i])),
                    q: *q,
                });
            }
        }
        Some(t)
    }

    /// The test with given enclosures `u_i ⊇ { Q b_i }` (e.g. a mean-value enclosure over a
    /// set of rotations); `None` when fewer than two legs have a diameter.
    #[must_use]
    pub fn from_platform_points(robot: &Robot, u: &[V3<Interval>; 6]) -> Option<Self> {
        let a: [V3<Interval>; 6] = std::array::from_fn(|i| kin::base::<Interval>(&robot.legs[i]));
        let mut pairs = Vec::new();
        for i in 0..6 {
            for j in i + 1..6 {
                let (Some(di), Some(dj)) = (robot.legs[i].diameter, robot.legs[j].diameter) else {
                    continue;
                };
                pairs.push(Pair {
                    i,
                    j,
                    w: std::array::from_fn(|k| a[i][k] - a[j][k]),
                    ei: std::array::from_fn(|k| u[i][k] - a[i][k]),
                    ej: std::array::from_fn(|k| u[j][k] - a[j][k]),
                    reach: (point(di) + point(dj)) / point(2.0),
                    members: None,
                });
            }
        }
        (!pairs.is_empty()).then_some(Self { pairs })
    }

    /// Certified bounds of the signed distance from the centres `x` to each pair's
    /// interference set (see [`PairDistance`]; `budget` 0: the upper bound only, the lower
    /// one from the segment distance alone); pairs whose segment-distance lower bound
    /// already clears `skip` (`δ − D ≥ skip`, and `δ` is 1-Lipschitz in p) get
    /// `[δ_lo − D, +∞]` without refinement.
    #[must_use]
    pub fn distances(
        &self,
        x: &IntervalBox,
        gap: f64,
        budget: u32,
        skip: f64,
    ) -> Vec<PairDistance> {
        let p = position(x);
        let c = [x.get(0), x.get(1), x.get(2)];
        self.pairs
            .iter()
            .map(|pr| {
                let (lower, _) = pr.bounds(&p, f64::INFINITY);
                let clear = (point(lower) - pr.reach).inf();
                // `δ − D` bounds the distance to Z_ij from below only outside it.
                if lower > 0.0 && clear >= skip.max(0.0) {
                    return PairDistance {
                        legs: (pr.i, pr.j),
                        lower: clear,
                        upper: f64::INFINITY,
                        st: (0.0, 1.0),
                    };
                }
                let (lo, up, st) = if budget == 0 {
                    let (up, st) = pr.upper_bound(&c);
                    (f64::NEG_INFINITY, up, st)
                } else {
                    pr.distance(&c, gap, budget)
                };
                PairDistance {
                    legs: (pr.i, pr.j),
                    lower: lo.max(if lower > 0.0 && clear >= 0.0 {
                        clear
                    } else {
                        f64::NEG_INFINITY
                    }),
                    upper: up,
                    st,
                }
            })
            .collect()
    }

    /// f64 touching point of the ball `B(c, r)` with pair `legs`'s interference set at the
    /// parameters `st` (the nearest point of the ball `B(−v/(s − t), D/|s − t|)`), nominal.
    #[must_use]
    pub fn touching_point(&self, legs: (usize, usize), st: (f64, f64), c: [f64; 3]) -> [f64; 3] {
        let Some(pr) = self.pairs.iter().find(|p| (p.i, p.j) == legs) else {
            return c;
        };
        let (s, t) = st;
        let d = s - t;
        if d == 0.0 {
            return c;
        }
        let v = [0, 1, 2].map(|k| pr.w[k].mid() + s * pr.ei[k].mid() - t * pr.ej[k].mid());
        let centre = v.map(|x| -x / d);
        let radius = pr.reach.mid() / d.abs();
        let g = [0, 1, 2].map(|k| c[k] - centre[k]);
        let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if n > 0.0 {
            [0, 1, 2].map(|k| centre[k] + g[k] / n * radius)
        } else {
            c
        }
    }

    /// Certified bounds of the segment distance of each checked pair over the box.
    #[must_use]
    pub fn pair_bounds(&self, x: &IntervalBox) -> Vec<PairBounds> {
        let p = position(x);
        self.pairs
            .iter()
            .map(|pr| {
                let (lower, upper) = pr.bounds(&p, f64::INFINITY);
                PairBounds {
                    legs: (pr.i, pr.j),
                    lower,
                    upper,
                    reach: pr.reach,
                }
            })
            .collect()
    }
}

impl Pair {
    /// Inner: no interference on the box; Outer: interference everywhere on it.
    fn verdict(&self, p: &[Lh; 3]) -> Verdict {
        let (lower, upper) = self.bounds(p, self.reach.sup());
        if lower >= self.reach.sup() {
            Verdict::Inner
        } else if upper < self.reach.inf() {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

impl InterferenceTest {
    /// The verdict of each checked pair on `x` (the legs 0-based), as in the [`Test`].
    #[must_use]
    pub fn verdicts(&self, x: &IntervalBox) -> Vec<((usize, usize), Verdict)> {
        let p = position(x);
        self.pairs
            .iter()
            .map(|pr| ((pr.i, pr.j), pr.verdict(&p)))
            .collect()
    }
}

impl InterferenceTest {
    /// Certified lower bound of the segment distance of legs `legs` (0-based) at the point `p`
    /// over a set of rotations, in mean-value form in the angles: with `E = p + e`,
    /// `e_i = Q b_i − a_i`, and a fixed f64 direction n (closest points at the midpoint),
    /// `δ_ij ≥ (n·w + min(0, n·E_i) − max(0, n·E_j))/|n|` as in the module docs, each `n·E`
    /// enclosed as `n·(p + em_i) + Σ_k (n·de[k][i])·off[k]` (the scalar mean-value theorem:
    /// `em_i ⊇ e_i(θ_m)`, `de[k][i] ⊇ ∂_k(Q b_i)` over the set, `off[k] ⊇ θ_k − θ_m,k`)
    /// intersected with the stored enclosure. `None` for an unchecked pair; `0` when nothing
    /// is proved.
    #[must_use]
    pub fn lower_bound_mean_value(
        &self,
        legs: (usize, usize),
        p: [f64; 3],
        em: &[V3<Interval>; 6],
        de: &[[V3<Interval>; 6]],
        off: &[Interval],
    ) -> Option<f64> {
        let pr = self.pairs.iter().find(|q| (q.i, q.j) == legs)?;
        let pi = p.map(point);
        let ne = |i: usize, box_e: &V3<Interval>, n: [Interval; 3]| {
            let e: V3<Interval> = std::array::from_fn(|k| pi[k] + em[i][k]);
            let mut v = dot_iv(n, e);
            for (dk, ok) in de.iter().zip(off) {
                v += dot_iv(n, dk[i]) * *ok;
            }
            let whole = dot_iv(n, std::array::from_fn(|k| pi[k] + box_e[k]));
            let m = v.intersection(whole);
            if m.is_empty() {
                whole
            } else {
                m
            }
        };
        let mid = |v: &V3<Interval>| v.map(|x| x.mid());
        let wm = mid(&pr.w);
        let d1: [f64; 3] = std::array::from_fn(|k| p[k] + em[pr.i][k].mid());
        let d2: [f64; 3] = std::array::from_fn(|k| p[k] + em[pr.j][k].mid());
        let (s, t) = closest_params(wm, d1, d2);
        let v = [0, 1, 2].map(|k| wm[k] + s * d1[k] - t * d2[k]);
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(len.is_finite() && len > 0.0) {
            return Some(0.0);
        }
        let n = v.map(|x| point(x / len));
        let zero = point(0.0);
        let ni = ne(pr.i, &pr.ei, n);
        let nj = ne(pr.j, &pr.ej, n);
        let num = dot_iv(n, pr.w) + ni.min(zero) - nj.max(zero);
        let lower = (num / kin::norm2(n).sqrt()).inf();
        Some(if lower.is_finite() && lower > 0.0 {
            lower
        } else {
            0.0
        })
    }

    /// `D_ij` of a checked pair (0-based legs).
    #[must_use]
    pub fn reach(&self, legs: (usize, usize)) -> Option<Interval> {
        self.pairs
            .iter()
            .find(|q| (q.i, q.j) == legs)
            .map(|q| q.reach)
    }
}

fn dot_iv(a: V3<Interval>, b: V3<Interval>) -> Interval {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `Qᵀ n` enclosed.
fn transpose_iv(q: &M3<Interval>, n: V3<Interval>) -> V3<Interval> {
    std::array::from_fn(|k| q[0][k] * n[0] + q[1][k] * n[1] + q[2][k] * n[2])
}

/// Rounds of the worst-member direction (a heuristic).
const MEMBER_ROUNDS: usize = 3;

/// The member nearest along n: `a_i` minimising and `a_j` maximising `n·a`, `b_i` minimising
/// and `b_j` maximising `n·Q b` (`Q` at its midpoint), each a corner of its box.
fn member_corners(m: &Members, n: [f64; 3]) -> [[f64; 3]; 4] {
    let qn: [f64; 3] = std::array::from_fn(|k| {
        m.q[0][k].mid() * n[0] + m.q[1][k].mid() * n[1] + m.q[2][k].mid() * n[2]
    });
    let corner = |x: &V3<Interval>, g: [f64; 3], sign: f64| -> [f64; 3] {
        std::array::from_fn(|k| {
            if g[k] * sign > 0.0 {
                x[k].inf()
            } else {
                x[k].sup()
            }
        })
    };
    [
        corner(&m.a[0], n, 1.0),
        corner(&m.a[1], n, -1.0),
        corner(&m.b[0], qn, 1.0),
        corner(&m.b[1], qn, -1.0),
    ]
}

impl Test for InterferenceTest {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let p = position(x);
        let mut inner = true;
        for pr in &self.pairs {
            match pr.verdict(&p) {
                Verdict::Inner => {}
                Verdict::Outer => return Verdict::Outer,
                Verdict::Boundary => inner = false,
            }
        }
        if inner {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(r: [f64; 3], d1: [f64; 3], d2: [f64; 3]) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for a in 0..=n {
            for b in 0..=n {
                let (s, t) = (a as f64 / n as f64, b as f64 / n as f64);
                let v = [0, 1, 2].map(|k| r[k] + s * d1[k] - t * d2[k]);
                best = best.min((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            }
        }
        best
    }

    #[test]
    fn closest_params_match_a_grid_search() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..60 {
            let r = [rnd(), rnd(), rnd()].map(|v| v * 3.0);
            let d1 = [rnd(), rnd(), rnd()].map(|v| v * 4.0);
            let d2 = [rnd(), rnd(), rnd()].map(|v| v * 4.0);
            let (s, t) = closest_params(r, d1, d2);
            let v = [0, 1, 2].map(|k| r[k] + s * d1[k] - t * d2[k]);
            let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let g = brute(r, d1, d2);
            // The grid's value is at least the minimum and at most 8/400 mm above it.
            assert!(d <= g + 1e-9, "{d} > grid {g}");
            assert!(d >= g - 0.05, "{d} far below grid {g}");
        }
    }
}
