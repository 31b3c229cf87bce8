//! The stroke part of the robust MSFS of a family of robots (manufacturing tolerances).
//!
//! Leg `i` of a member has its base point `a ∈ A_i`, its platform point `b ∈ B_i` (boxes) and
//! its strokes `ρ_min ∈ [ρ_min]_i`, `ρ_max ∈ [ρ_max]_i`; the legs vary independently and the
//! orientation `Q` is common. The shell centres of leg `i` over the family fill the zonotope
//! `C_i = { a − Q b : a ∈ A_i, b ∈ B_i }` (a box at the identity). A ball `B(c, r)` lies in the
//! workspace of every member iff, for every leg, `r ≤ dmin(c, C_i) − sup ρ_min,i` and
//! `r ≤ inf ρ_max,i − dmax(c, C_i)`, so the robust radius function of the strokes is
//!
//! `g(c) = min_i min(dmin(c, C_i) − sup ρ_min,i, inf ρ_max,i − dmax(c, C_i))`,
//!
//! 1-Lipschitz in `c`. At a point `c` it is bracketed with interval arithmetic:
//! - `dmin` from below: the larger of the distance to the interval box enclosing `C_i` and the
//!   support-function bound `(n·c − h_{C_i}(n)) / |n|` with `n = c − x*` (`x*` a near-closest
//!   point of `C_i`, found in f64); from above: `|c − a* + Q b*|` for the member `(a*, b*)` of
//!   that point (a point of `C_i`);
//! - `dmax`: the maximum of a convex function over `C_i` is taken at a vertex: over the 8
//!   vertices of `B_i`, with `y = c + Q b`, the farthest `a ∈ A_i` is coordinate by coordinate
//!   the farther end; both ends of the interval maximum are used.
//!
//! Over a box of centres, `g` is the value at its midpoint widened by the half-diagonal
//! (Lipschitz), intersected with the plain interval evaluation on the enclosure boxes.

use crate::kin::M3;
use crate::robot::Robot;
use gough_core::ball::dist_range;
use gough_core::{iv, point, Interval, IntervalBox};

/// Block-coordinate steps of the closest-point search (stops earlier when it is stationary).
const CLOSEST_STEPS: usize = 60;

/// One leg over the family.
#[derive(Clone, Debug)]
struct LegFamily {
    /// Bounds of `a_i` and `b_i`, per coordinate.
    a: [[f64; 2]; 3],
    b: [[f64; 2]; 3],
    /// `sup ρ_min,i` and `inf ρ_max,i`: the strokes of the worst member.
    rho_min: f64,
    rho_max: f64,
    /// Interval box enclosing `C_i`.
    hull: IntervalBox,
    /// `Q b` at the 8 vertices `b` of `B_i` (enclosures).
    qb: [[Interval; 3]; 8],
    /// When `C_i` is a box (`Q` a signed permutation, e.g. the identity): a box inside it,
    /// `C_i` rounded inward (`hull` is it rounded outward).
    inner: Option<[[f64; 2]; 3]>,
}

/// The shells of every leg over a family, at one orientation.
#[derive(Clone, Debug)]
pub(super) struct FamilyShells {
    q: M3<Interval>,
    qm: [[f64; 3]; 3],
    legs: Vec<LegFamily>,
}

/// Bounds `[lo, hi]` of `dmin` and `dmax` at a point, and the f64 closest and farthest points.
pub(super) struct LegBounds {
    pub dmin: [f64; 2],
    pub dmax: [f64; 2],
    pub closest: [f64; 3],
    pub farthest: [f64; 3],
}

fn clamp([lo, hi]: [f64; 2], v: f64) -> f64 {
    v.clamp(lo, hi)
}

/// `max((y − lo)², (y − hi)²)` for every real `y` of the interval (an enclosure).
fn far_sq(y: Interval, [lo, hi]: [f64; 2]) -> Interval {
    let u = (y - point(lo)).sqr();
    let v = (y - point(hi)).sqr();
    iv(u.inf().max(v.inf()), u.sup().max(v.sup()))
}

/// `C = { a − Q b }` rounded inward when `Q` is a thin signed permutation (then `C` is the box
/// `A − Q B`); `None` otherwise, or when rounding leaves it empty.
fn inner_box(q: &M3<Interval>, a: &[[f64; 2]; 3], b: &[[f64; 2]; 3]) -> Option<[[f64; 2]; 3]> {
    let mut out = [[0.0; 2]; 3];
    let mut used = [false; 3];
    for r in 0..3 {
        // Row r of Q: one entry ±1, the others 0 (all thin).
        let mut col = None;
        for j in 0..3 {
            let e = q[r][j];
            if e.inf() != e.sup() {
                return None;
            }
            match e.inf() {
                0.0 => {}
                v @ (1.0 | -1.0) if col.is_none() => col = Some((j, v)),
                _ => return None,
            }
        }
        let (j, s) = col?;
        // A permutation: each column once (otherwise the coordinates of C are coupled).
        if std::mem::replace(&mut used[j], true) {
            return None;
        }
        // (Q b)_r = s b_j ranges over [qlo, qhi].
        let (qlo, qhi) = if s > 0.0 {
            (b[j][0], b[j][1])
        } else {
            (-b[j][1], -b[j][0])
        };
        let lo = (point(a[r][0]) - point(qhi)).sup();
        let hi = (point(a[r][1]) - point(qlo)).inf();
        if !(lo <= hi) {
            return None;
        }
        out[r] = [lo, hi];
    }
    Some(out)
}

/// `max(0, lo − v, v − hi)` rounded up.
fn gap_up(v: f64, [lo, hi]: [f64; 2]) -> f64 {
    (point(lo) - point(v))
        .sup()
        .max((point(v) - point(hi)).sup())
        .max(0.0)
}

/// Bounds of `dmin` and `dmax` over the centre box `x` when `C` is a box with `inner ⊆ C ⊆
/// hull`: per coordinate closed forms (the gap to an interval is convex, so its maximum over
/// `x_k` is at an end; the distance to the farther end is at least half the width, and
/// monotone on each side of the middle).
fn box_bounds(x: &IntervalBox, hull: &IntervalBox, inner: &[[f64; 2]; 3]) -> ([f64; 2], [f64; 2]) {
    let d = dist_range(x, hull);
    let (mut gap, mut far) = (point(0.0), point(0.0));
    for (k, i) in inner.iter().enumerate() {
        let e = x.get(k);
        let g = gap_up(e.inf(), *i).max(gap_up(e.sup(), *i));
        gap += point(g).sqr();
        let mid = (point(i[0]) + point(i[1])) / point(2.0);
        let mut f = ((point(i[1]) - point(i[0])) / point(2.0)).inf();
        if e.inf() >= mid.sup() {
            f = f.max((point(e.inf()) - point(i[0])).inf());
        } else if e.sup() <= mid.inf() {
            f = f.max((point(i[1]) - point(e.sup())).inf());
        }
        far += point(f.max(0.0)).sqr();
    }
    (
        [d.inf(), gap.sqrt().sup().max(d.inf())],
        [far.sqrt().inf().min(d.sup()), d.sup()],
    )
}

impl FamilyShells {
    /// The shells of `robot` at the orientation enclosed by `q`, with `centres` the interval
    /// enclosures of the shell centres (those of [`crate::predicates::Workspace`]).
    pub(super) fn new(robot: &Robot, q: &M3<Interval>, centres: &[[Interval; 3]; 6]) -> Self {
        let legs = robot
            .legs
            .iter()
            .zip(centres)
            .map(|(l, c)| {
                let b = l.bounds();
                let [rmin, rmax] = l.stroke_iv();
                LegFamily {
                    a: b.base,
                    b: b.platform,
                    rho_min: rmin.sup(),
                    rho_max: rmax.inf(),
                    hull: IntervalBox::new(c).expect("3D"),
                    qb: std::array::from_fn(|v| {
                        let bv: [f64; 3] = std::array::from_fn(|j| b.platform[j][(v >> j) & 1]);
                        std::array::from_fn(|k| {
                            q[k][0] * point(bv[0]) + q[k][1] * point(bv[1]) + q[k][2] * point(bv[2])
                        })
                    }),
                    inner: inner_box(q, &b.base, &b.platform),
                }
            })
            .collect();
        Self {
            q: *q,
            qm: q.map(|r| r.map(|v| v.mid())),
            legs,
        }
    }

    /// `x = a − Q b` in f64 (heuristics).
    fn centre_f64(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let m = &self.qm;
        [0, 1, 2].map(|r| a[r] - (m[r][0] * b[0] + m[r][1] * b[1] + m[r][2] * b[2]))
    }

    /// `|c − a + Q b|` enclosed (the distance from `c` to the centre of member `(a, b)`).
    fn dist_to_member(&self, c: [f64; 3], a: [f64; 3], b: [f64; 3]) -> Interval {
        let q = &self.q;
        let mut s = point(0.0);
        for r in 0..3 {
            let v = point(c[r]) - point(a[r])
                + (q[r][0] * point(b[0]) + q[r][1] * point(b[1]) + q[r][2] * point(b[2]));
            s += v.sqr();
        }
        s.sqrt()
    }

    /// A near-closest member `(a*, b*)` to `c`: block-coordinate minimisation of
    /// `|c − a + Q b|²` (each block has a closed-form minimiser, a clamp), in f64.
    fn closest_member(&self, l: &LegFamily, c: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let m = &self.qm;
        let mut b: [f64; 3] = l.b.map(|[lo, hi]| 0.5 * (lo + hi));
        let mut a = [0.0; 3];
        for step in 0..CLOSEST_STEPS {
            // a = clamp(c + Q b), b = clamp(Qᵀ (a − c)).
            let qb = [0, 1, 2].map(|r| m[r][0] * b[0] + m[r][1] * b[1] + m[r][2] * b[2]);
            let na = [0, 1, 2].map(|k| clamp(l.a[k], c[k] + qb[k]));
            let d = [0, 1, 2].map(|k| na[k] - c[k]);
            let nb =
                [0, 1, 2].map(|k| clamp(l.b[k], m[0][k] * d[0] + m[1][k] * d[1] + m[2][k] * d[2]));
            let same = step > 0 && na == a && nb == b;
            a = na;
            b = nb;
            if same {
                break;
            }
        }
        (a, b)
    }

    /// A certified lower bound of `dmin(c, C)`: the distance to the enclosure box, and the
    /// support-function bound along `n`.
    fn dmin_lower(&self, l: &LegFamily, c: [f64; 3], n: [f64; 3]) -> f64 {
        let cb = IntervalBox::from_bounds(&c.map(|v| (v, v))).expect("finite");
        let mut lo = dist_range(&cb, &l.hull).inf();
        if n.iter().all(|v| v.is_finite()) && n.iter().any(|&v| v != 0.0) {
            // h_C(n) = max_{a ∈ A} n·a + max_{b ∈ B} −(Qᵀ n)·b, enclosed from above.
            let mut h = point(0.0);
            let mut nc = point(0.0);
            let mut nn = point(0.0);
            for k in 0..3 {
                let (x, y) = (
                    point(n[k]) * point(l.a[k][0]),
                    point(n[k]) * point(l.a[k][1]),
                );
                h += point(x.sup().max(y.sup()));
                nc += point(n[k]) * point(c[k]);
                nn += point(n[k]).sqr();
            }
            for j in 0..3 {
                let mj = self.q[0][j] * point(n[0])
                    + self.q[1][j] * point(n[1])
                    + self.q[2][j] * point(n[2]);
                let (x, y) = (-mj * point(l.b[j][0]), -mj * point(l.b[j][1]));
                h += point(x.sup().max(y.sup()));
            }
            let num = nc - h;
            if num.inf() > 0.0 {
                lo = lo.max((num / nn.sqrt()).inf());
            }
        }
        lo
    }

    /// Bounds of `dmin(c, C_i)` and `dmax(c, C_i)` at the point `c`.
    pub(super) fn leg_bounds(&self, i: usize, c: [f64; 3]) -> LegBounds {
        let l = &self.legs[i];
        let (a, b) = self.closest_member(l, c);
        let x = self.centre_f64(a, b);
        let n = [0, 1, 2].map(|k| c[k] - x[k]);
        let dmin_hi = self.dist_to_member(c, a, b).sup();
        let dmin_lo = self.dmin_lower(l, c, n).min(dmin_hi);
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        let mut far = (f64::NEG_INFINITY, [0.0; 3]);
        for v in 0..8 {
            let bv: [f64; 3] = std::array::from_fn(|j| l.b[j][(v >> j) & 1]);
            let mut s = point(0.0);
            let mut af = [0.0; 3];
            for k in 0..3 {
                let y = point(c[k]) + l.qb[v][k];
                s += far_sq(y, l.a[k]);
                let ym = y.mid();
                af[k] = if (ym - l.a[k][0]).abs() >= (ym - l.a[k][1]).abs() {
                    l.a[k][0]
                } else {
                    l.a[k][1]
                };
            }
            let d = s.sqrt();
            lo = lo.max(d.inf());
            hi = hi.max(d.sup());
            if d.mid() > far.0 {
                far = (d.mid(), self.centre_f64(af, bv));
            }
        }
        LegBounds {
            dmin: [dmin_lo, dmin_hi],
            dmax: [lo, hi],
            closest: x,
            farthest: far.1,
        }
    }

    /// Enclosure of `g` at the point `c`.
    pub(super) fn at_point(&self, c: [f64; 3]) -> Interval {
        let (mut lo, mut hi) = (f64::MAX, f64::MAX);
        let cb = IntervalBox::from_bounds(&c.map(|v| (v, v))).expect("finite");
        for (i, l) in self.legs.iter().enumerate() {
            let g = match &l.inner {
                Some(inner) => {
                    let (dmin, dmax) = box_bounds(&cb, &l.hull, inner);
                    self.leg_g(i, dmin, dmax)
                }
                None => {
                    let d = self.leg_bounds(i, c);
                    self.leg_g(i, d.dmin, d.dmax)
                }
            };
            lo = lo.min(g.inf());
            hi = hi.min(g.sup());
        }
        iv(lo, hi.max(lo))
    }

    /// Enclosure of `min(dmin − sup ρ_min, inf ρ_max − dmax)` of leg `i` from bounds of `dmin`
    /// and `dmax`.
    fn leg_g(&self, i: usize, dmin: [f64; 2], dmax: [f64; 2]) -> Interval {
        let l = &self.legs[i];
        let (rmin, rmax) = (point(l.rho_min), point(l.rho_max));
        let lo = (point(dmin[0]) - rmin)
            .inf()
            .min((rmax - point(dmax[1])).inf());
        let hi = (point(dmin[1]) - rmin)
            .sup()
            .min((rmax - point(dmax[0])).sup());
        iv(lo, hi.max(lo))
    }

    /// Enclosure of `g` over the centre box `c`, per leg the tighter of the interval evaluation
    /// on the enclosure box and a mean-value form at the midpoint `m`: `dmin` and `dmax` are
    /// convex and Lipschitz, with (sub)gradients `(c − x)/|c − x|` for points `x ∈ C_i`, so
    /// their change from `m` lies in `Σ_k N_k (c_k − m_k)` with `N = (c − H)/dist(c, H)`, `H`
    /// the enclosure box (or, when `c` meets `H`, within the half-diagonal of `m`).
    pub(super) fn over_box(&self, c: &IntervalBox) -> Interval {
        let m = c.midpoint();
        let m = [m[0], m[1], m[2]];
        let mb = IntervalBox::from_bounds(&m.map(|v| (v, v))).expect("finite");
        let h = dist_range(&mb, c).sup();
        let mut g = point(f64::MAX);
        for (i, l) in self.legs.iter().enumerate() {
            if let Some(inner) = &l.inner {
                let (dmin, dmax) = box_bounds(c, &l.hull, inner);
                g = g.min(self.leg_g(i, dmin, dmax));
                continue;
            }
            let d = dist_range(c, &l.hull);
            let plain = (d - point(l.rho_min)).min(point(l.rho_max) - d);
            let p = self.leg_bounds(i, m);
            let delta = if d.inf() > 0.0 {
                let mut s = point(0.0);
                for k in 0..3 {
                    s += ((c.get(k) - l.hull.get(k)) / d) * (c.get(k) - point(m[k]));
                }
                s
            } else {
                iv(-h, h)
            };
            let dmin = [
                (point(p.dmin[0]) + point(delta.inf())).inf(),
                (point(p.dmin[1]) + point(delta.sup())).sup(),
            ];
            let dmax = [
                (point(p.dmax[0]) + point(delta.inf())).inf(),
                (point(p.dmax[1]) + point(delta.sup())).sup(),
            ];
            let mv = self.leg_g(i, dmin, dmax);
            let lo = mv.inf().max(plain.inf());
            let hi = mv.sup().min(plain.sup());
            let gi = if lo <= hi { iv(lo, hi) } else { plain };
            g = g.min(gi);
        }
        g
    }

    /// The worst strokes of leg `i`: `(sup ρ_min, inf ρ_max)`.
    pub(super) fn strokes(&self, i: usize) -> (f64, f64) {
        (self.legs[i].rho_min, self.legs[i].rho_max)
    }

    /// Legs.
    pub(super) fn len(&self) -> usize {
        self.legs.len()
    }
}
