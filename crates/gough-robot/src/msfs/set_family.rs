//! The stroke part of the robust MSFS over an orientation set S of a family of robots.
//!
//! Leg `i` of a member has `a ∈ A_i`, `b ∈ B_i` (boxes) and its strokes in intervals; the
//! orientation is common. At `Q`, the shell centres of leg `i` over the family fill
//! `C_i(Q) = A_i − Q B_i`, and `B(c, r)` lies in the workspace of every member at every Q of S
//! iff, for every leg and Q, `r ≤ dmin(c, C_i(Q)) − sup ρ_min,i` and
//! `r ≤ inf ρ_max,i − dmax(c, C_i(Q))`. Over an angle sub-box N, per point c:
//! - `dmax`: the maximum of a convex function over `A_i × B_i` is at a vertex pair `(α, β)`:
//!   `dmax(c, C_i(Q)) = max_{α, β} |c − α + Q β|`, each an exact leg, enclosed over N as the
//!   nominal legs are (mean-value form in the angles). An end `α_k` is skipped where the other
//!   end is proved farther over N.
//! - `dmin`: for a direction `n` (in f64: from the closest member at N's midpoint, found by
//!   alternating projections), `|c − a + Q b| ≥ n·(c − a + Q b)/|n|` and
//!   `n·(c − a + Q b) ≥ n·(c − α_n) + min_β n·Q β`, `α_n` the vertex of `A_i` maximising
//!   `n·α` and β over the vertices of `B_i` (the function is linear in b). Each `n·Q(θ) β` is
//!   enclosed in mean-value form, so the bound is exact at the midpoint up to the error of `n`
//!   and second-order in N's width; it is intersected with the distance to the interval hull.
//!
//! Upper bounds use members: the farthest vertex pair (exact) and the closest member found in
//! f64; any member at any Q of S bounds the robust radius from above.

use super::limits::corners;
use crate::kin::{self, M3};
use crate::orientation_set::{AngleBox, OrientationSet};
use crate::robot::Robot;
use gough_core::{iv, point, Interval};

/// Steps of the alternating projections of the closest member.
const CLOSEST_STEPS: usize = 40;
/// No split direction.
pub(super) const NO_SPLIT: usize = 3;

/// One leg over the family.
#[derive(Clone, Debug)]
pub(super) struct LegFam {
    a: [[f64; 2]; 3],
    b: [[f64; 2]; 3],
    /// The distinct vertices of `B_i`.
    verts: Vec<[f64; 3]>,
    /// `b` of the nominal member (start of the closest-member search).
    b0: [f64; 3],
}

/// The legs of a family, with the strokes of the worst member: `[sup ρ_min, inf ρ_max]`.
#[derive(Clone, Debug)]
pub(super) struct SetFamily {
    legs: Vec<LegFam>,
}

fn rot(q: &M3<f64>, b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| q[r][0] * b[0] + q[r][1] * b[1] + q[r][2] * b[2])
}

fn rot_t(q: &M3<f64>, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| q[0][r] * v[0] + q[1][r] * v[1] + q[2][r] * v[2])
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Where the bound of a function with slope `g` over `[lo, hi]` is expanded: the end where its
/// smallest (`low`) or largest value is when the sign of `g` is certified, else `None`.
fn face(g: Interval, [lo, hi]: [f64; 2], low: bool) -> Option<f64> {
    if lo == hi {
        return Some(lo);
    }
    let rising = g.inf() >= 0.0;
    let falling = g.sup() <= 0.0;
    match (rising, falling, low) {
        (true, _, true) | (_, true, false) => Some(lo),
        (true, _, false) | (_, true, true) => Some(hi),
        _ => None,
    }
}

/// The angles of N enclosed once per node.
pub(super) struct NodeForms {
    q: M3<Interval>,
    dq: [M3<Interval>; 3],
    mid: [f64; 3],
    q_mid: M3<f64>,
    theta: [Interval; 3],
    angles: AngleBox,
    /// Thin rotations at the 27 face/midpoint combinations, built on use.
    thin: [Option<M3<Interval>>; 27],
}

impl NodeForms {
    pub fn new(set: &OrientationSet, a: &AngleBox) -> Self {
        let mid = OrientationSet::mid(a);
        Self {
            q: set.enclose_q(a),
            dq: set.enclose_derivatives(a),
            mid,
            q_mid: set.matrix_f64(mid),
            theta: [0, 1, 2].map(|k| iv(a[k][0], a[k][1])),
            angles: *a,
            thin: [None; 27],
        }
    }

    /// `ψ(θ) ∋ v + Σ_k g_k (θ_k − θ*_k)` over N for `ψ = f(Q(θ))` with slopes `g_k` over N, `θ*`
    /// chosen per angle by [`face`] (`low`: for a lower bound), `value(Q(θ*))` enclosing
    /// `f(Q(θ*))`; returns the enclosure, the angle whose term is widest ([`NO_SPLIT`] when
    /// none) and `θ*`.
    fn expand(
        &mut self,
        set: &OrientationSet,
        g: [Interval; 3],
        low: bool,
        value: impl Fn(&M3<Interval>) -> Interval,
    ) -> (Interval, usize, [f64; 3]) {
        let mut code = 0usize;
        let mut star = self.mid;
        let mut free = [false; 3];
        for k in 0..3 {
            let digit = match face(g[k], self.angles[k], low) {
                Some(v) => {
                    star[k] = v;
                    if v == self.angles[k][0] {
                        0
                    } else {
                        2
                    }
                }
                None => {
                    free[k] = true;
                    1
                }
            };
            code = code * 3 + digit;
        }
        let qs = *self.thin[code].get_or_insert_with(|| set.at_q(star));
        let mut h = value(&qs);
        let mut widest = (NO_SPLIT, 0.0);
        for k in 0..3 {
            if free[k] {
                let t = g[k] * (self.theta[k] - point(star[k]));
                if t.wid() > widest.1 {
                    widest = (k, t.wid());
                }
                h += t;
            }
        }
        (h, widest.0, star)
    }
}

impl SetFamily {
    /// `None` for one robot.
    pub fn new(robot: &Robot) -> Option<Self> {
        if !robot.is_family() {
            return None;
        }
        let legs = robot
            .legs
            .iter()
            .map(|l| {
                let bd = l.bounds();
                LegFam {
                    a: bd.base,
                    b: bd.platform,
                    verts: corners(&bd.platform),
                    b0: l.platform,
                }
            })
            .collect();
        Some(Self { legs })
    }

    /// f64: per vertex `β` of `B_i`, the member `(α, β)` of leg i farthest from c at the
    /// rotation q (`α` the farther end of `A_i` per coordinate).
    pub fn vertex_members<'a>(
        &'a self,
        i: usize,
        c: [f64; 3],
        q: &'a M3<f64>,
    ) -> impl Iterator<Item = ([f64; 3], [f64; 3])> + 'a {
        let f = &self.legs[i];
        f.verts.iter().map(move |&v| {
            let u = rot(q, v);
            let y: [f64; 3] = std::array::from_fn(|k| c[k] + u[k]);
            let a: [f64; 3] = std::array::from_fn(|k| {
                let [lo, hi] = f.a[k];
                if (y[k] - lo).abs() >= (y[k] - hi).abs() {
                    lo
                } else {
                    hi
                }
            });
            (a, v)
        })
    }

    /// f64: the member `(a, b)` of leg i farthest from c at the rotation q (a vertex pair:
    /// exact).
    pub fn farthest(&self, i: usize, c: [f64; 3], q: &M3<f64>) -> ([f64; 3], [f64; 3]) {
        let d = |(a, b): &([f64; 3], [f64; 3])| {
            let u = rot(q, *b);
            norm(std::array::from_fn(|k| c[k] + u[k] - a[k]))
        };
        self.vertex_members(i, c, q)
            .max_by(|x, y| d(x).total_cmp(&d(y)))
            .expect("a box has a vertex")
    }

    /// f64 heuristic: the member `(a, b)` of leg i closest to c at the rotation q (alternating
    /// projections between `A_i` and `c + Q B_i`).
    pub fn closest(&self, i: usize, c: [f64; 3], q: &M3<f64>) -> ([f64; 3], [f64; 3]) {
        let f = &self.legs[i];
        let clamp3 = |v: [f64; 3], bx: &[[f64; 2]; 3]| -> [f64; 3] {
            std::array::from_fn(|k| v[k].clamp(bx[k][0], bx[k][1]))
        };
        let mut b = f.b0;
        let mut a = clamp3(std::array::from_fn(|k| c[k] + rot(q, b)[k]), &f.a);
        for _ in 0..CLOSEST_STEPS {
            // |c − a + Q b| = |b − Qᵀ(a − c)|.
            let nb = clamp3(rot_t(q, std::array::from_fn(|k| a[k] - c[k])), &f.b);
            let u = rot(q, nb);
            let na = clamp3(std::array::from_fn(|k| c[k] + u[k]), &f.a);
            let moved = (0..3).any(|k| nb[k] != b[k] || na[k] != a[k]);
            (a, b) = (na, nb);
            if !moved {
                break;
            }
        }
        (a, b)
    }

    /// Lower bound, over every Q of the node and every member, of `dmin(c, C_i(Q)) − rho_min`
    /// (`rho_min` = sup ρ_min), and the angle to split.
    pub fn min_end(
        &self,
        set: &OrientationSet,
        nf: &mut NodeForms,
        i: usize,
        c: [f64; 3],
        rho_min: f64,
    ) -> (f64, usize) {
        let f = &self.legs[i];
        // The distance to the interval hull of the centres over N.
        let bi = f.b.map(|[lo, hi]| iv(lo, hi));
        let u = kin::rotate(&nf.q, bi);
        let hull: Interval = (0..3)
            .map(|k| (point(c[k]) - iv(f.a[k][0], f.a[k][1]) + u[k]).sqr())
            .fold(point(0.0), |s, e| s + e);
        let natural = point(hull.inf().max(0.0)).sqrt().inf();
        // The hull's bound narrows with any split: the widest angle.
        let widest = (0..3)
            .filter(|&k| nf.angles[k][1] > nf.angles[k][0])
            .max_by(|&x, &y| {
                let w = |k: usize| nf.angles[k][1] - nf.angles[k][0];
                w(x).total_cmp(&w(y))
            })
            .unwrap_or(NO_SPLIT);
        let mut best = (natural, widest);
        // n from the closest member at the midpoint, then at the expansion point of the least
        // bound (where the bound is taken: exact there up to the error of n).
        let mut q_at = nf.q_mid;
        for _ in 0..2 {
            let (low, star) = self.support_bound(set, nf, i, c, &q_at);
            if low.0 > best.0 {
                best = low;
            }
            if star == nf.mid {
                break;
            }
            q_at = set.matrix_f64(star);
        }
        let v = (point(best.0) - point(rho_min)).inf();
        (if v.is_nan() { f64::NEG_INFINITY } else { v }, best.1)
    }

    /// `dmin` over the node from below by the support bound with `n` from the closest member
    /// at the rotation `q_at` (`(−∞, NO_SPLIT)` when it gives nothing), with the angle to split
    /// and the expansion point of the least vertex term.
    fn support_bound(
        &self,
        set: &OrientationSet,
        nf: &mut NodeForms,
        i: usize,
        c: [f64; 3],
        q_at: &M3<f64>,
    ) -> ((f64, usize), [f64; 3]) {
        let f = &self.legs[i];
        let (a0, b0) = self.closest(i, c, q_at);
        let u0 = rot(q_at, b0);
        let n: [f64; 3] = std::array::from_fn(|k| c[k] - a0[k] + u0[k]);
        let nn = (point(n[0]).sqr() + point(n[1]).sqr() + point(n[2]).sqr()).sqrt();
        let mut low = (f64::INFINITY, NO_SPLIT, nf.mid);
        if !(nn.inf() > 0.0) {
            return ((f64::NEG_INFINITY, NO_SPLIT), nf.mid);
        }
        // α_n maximises n·a over A_i.
        let alpha: [f64; 3] = std::array::from_fn(|k| f.a[k][usize::from(n[k] > 0.0)]);
        let base: Interval = (0..3)
            .map(|k| point(n[k]) * (point(c[k]) - point(alpha[k])))
            .fold(point(0.0), |s, e| s + e);
        let nv = n.map(point);
        for &v in &f.verts {
            let vb = v.map(point);
            let g: [Interval; 3] = std::array::from_fn(|k| {
                let d = kin::rotate(&nf.dq[k], vb);
                nv[0] * d[0] + nv[1] * d[1] + nv[2] * d[2]
            });
            let (h, s, star) = nf.expand(set, g, true, |qs| {
                let w = kin::rotate(qs, vb);
                base + nv[0] * w[0] + nv[1] * w[1] + nv[2] * w[2]
            });
            if !(h.inf() >= low.0) {
                low = (h.inf(), s, star);
            }
        }
        let d = if low.0 > 0.0 {
            (point(low.0) / nn).inf()
        } else {
            f64::NEG_INFINITY
        };
        (
            (if d.is_nan() { f64::NEG_INFINITY } else { d }, low.1),
            low.2,
        )
    }

    /// Lower bound, over every Q of the node and every member, of `rho_max − dmax(c, C_i(Q))`
    /// (`rho_max` = inf ρ_max), and the angle to split.
    pub fn max_end(
        &self,
        set: &OrientationSet,
        nf: &mut NodeForms,
        i: usize,
        c: [f64; 3],
        rho_max: f64,
    ) -> (f64, usize) {
        let f = &self.legs[i];
        let mut worst = (f64::INFINITY, NO_SPLIT);
        for &v in &f.verts {
            let vb = v.map(point);
            let u = kin::rotate(&nf.q, vb);
            let y: [Interval; 3] = std::array::from_fn(|k| point(c[k]) + u[k]);
            // Ends of A_i that may be the farther one over N.
            let ends: [Vec<f64>; 3] = std::array::from_fn(|k| {
                let [lo, hi] = f.a[k];
                let m = lo + 0.5 * (hi - lo);
                if y[k].inf() >= m {
                    vec![lo]
                } else if y[k].sup() <= m {
                    vec![hi]
                } else {
                    vec![lo, hi]
                }
            });
            let d: [[Interval; 3]; 3] = std::array::from_fn(|k| kin::rotate(&nf.dq[k], vb));
            for &x in &ends[0] {
                for &yy in &ends[1] {
                    for &z in &ends[2] {
                        let alpha = [x, yy, z];
                        let l: [Interval; 3] = std::array::from_fn(|k| y[k] - point(alpha[k]));
                        let nat = l[0].sqr() + l[1].sqr() + l[2].sqr();
                        let g: [Interval; 3] = std::array::from_fn(|k| {
                            point(2.0) * (l[0] * d[k][0] + l[1] * d[k][1] + l[2] * d[k][2])
                        });
                        let (h, s, _) = nf.expand(set, g, false, |qs| {
                            let w = kin::rotate(qs, vb);
                            (0..3)
                                .map(|k| (point(c[k]) - point(alpha[k]) + w[k]).sqr())
                                .fold(point(0.0), |acc, e| acc + e)
                        });
                        let hu = h.sup().min(nat.sup());
                        let v = (point(rho_max) - point(hu).sqrt()).inf();
                        let v = if v.is_nan() { f64::NEG_INFINITY } else { v };
                        if v < worst.0 {
                            worst = (v, s);
                        }
                    }
                }
            }
        }
        worst
    }
}
