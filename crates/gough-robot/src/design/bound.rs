//! An upper bound of the MSFS over a box of centres × a box of designs.
//!
//! For a member d, an orientation Q of the objective and a centre c, the admissible radius is at
//! most the slack `s_j` of each stroke constraint j = (leg i, end) at Q:
//! `|c − c_i(Q)| − ρ_min,i` and `ρ_max,i − |c − c_i(Q)|` with `c_i = a_i − Q b_i`
//! (`r_S(c) ≤ g_T(c) ≤ g_{W(Q)}(c)`), and, with the ball in the region, the distance to its
//! faces. So over a node C × D, `sup_{c, d} r ≤ min_j sup_{c, d} s_j(c, Q_j, d)` for any choice of
//! one thin `Q_j` per constraint (picked by an f64 search for the worst orientation at the
//! node's midpoint; only convergence depends on it). Each `sup` is that of the natural
//! interval enclosure intersected with the mean-value form at the midpoint (derivatives of
//! `|v|`, `v = c − a + Q b`, are `v/|v|` times those of v). det J = 0 is not used: the bound
//! is that of the strokes (and region), valid for every member of the box.

use super::family::Geometry;
use super::file::{Constraints, Design, DesignOrientation};
use super::lp;
use crate::kin::{rotate, M3};
use crate::orientation_set::OrientationSet;
use gough_core::{point, Interval};

/// The worst orientation per constraint (angles of the set; unused at one orientation).
pub type Worst = [[f64; 3]; 12];

/// Evaluation of one node.
#[derive(Clone, Debug)]
pub struct NodeBound {
    /// Upper bound of the MSFS over the node (−∞: no member of the node meets the design
    /// constraints).
    pub ub: f64,
    pub worst: Worst,
    /// Coordinate to split (smear of the binding constraint).
    pub split: usize,
}

/// The fixed parts of the bound: design, free parameters, region, orientation.
pub struct Bounder<'a> {
    pub design: &'a Design,
    pub free: Vec<usize>,
    pub region: [[f64; 2]; 3],
    /// The thin rotation at one orientation.
    point_q: Option<(M3<Interval>, M3<f64>)>,
    set: Option<OrientationSet>,
}

/// Bound on the change of `|v|` between an exact member and its binary64 coordinates (mm).
const MEMBER_SLACK: f64 = 1e-8;

/// Pattern-search steps for the worst orientation (halvings of the initial step).
const HALVINGS: u32 = 30;

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl<'a> Bounder<'a> {
    pub fn new(design: &'a Design, region: [[f64; 2]; 3]) -> Self {
        let (point_q, set) = match &design.objective.orientation {
            DesignOrientation::Point(o) => (Some((o.q, o.mid())), None),
            DesignOrientation::Set(s) => (None, Some(*s)),
        };
        Self {
            design,
            free: design.free(),
            region,
            point_q,
            set,
        }
    }

    /// Dimension of a node: 3 centre coordinates, then the free parameters.
    pub fn dim(&self) -> usize {
        3 + self.free.len()
    }

    /// The root node's bounds.
    pub fn root(&self) -> Vec<[f64; 2]> {
        let mut x: Vec<[f64; 2]> = self.region.to_vec();
        x.extend(self.free.iter().map(|&k| self.design.params[k].range));
        x
    }

    /// Every parameter at the node's design part (fixed ones at their value).
    pub fn design_box(&self, x: &[[f64; 2]]) -> Vec<Interval> {
        let mut d = self.design.range_box();
        for (j, &k) in self.free.iter().enumerate() {
            d[k] = gough_core::iv(x[3 + j][0], x[3 + j][1]);
        }
        d
    }

    /// Every parameter at the node's design midpoint.
    pub fn design_mid(&self, x: &[[f64; 2]]) -> Vec<f64> {
        let mut d = self.design.nominal();
        for (k, p) in self.design.params.iter().enumerate() {
            if !p.is_free() {
                d[k] = p.range[0];
            }
        }
        for (j, &k) in self.free.iter().enumerate() {
            d[k] = mid(x[3 + j]);
        }
        d
    }

    /// f64 slack of constraint j at centre c, rotation q.
    fn slack_f64(g: &Geometry, q: &M3<f64>, c: [f64; 3], j: usize) -> f64 {
        let i = j / 2;
        let a = g.a[i].map(|v| v.mid());
        let b = g.b[i].map(|v| v.mid());
        let qb = rotate(q, b);
        let r = norm([0, 1, 2].map(|k| c[k] - a[k] + qb[k]));
        if j % 2 == 0 {
            r - g.rho[i][0].mid()
        } else {
            g.rho[i][1].mid() - r
        }
    }

    /// The angles of the set minimising slack j at c (pattern search from `start`, plus the
    /// set's corners, midpoint and, for a tilt set, azimuths at the largest tilt when
    /// `global`).
    fn worst_angles(
        &self,
        set: &OrientationSet,
        g: &Geometry,
        c: [f64; 3],
        j: usize,
        start: [f64; 3],
        global: bool,
    ) -> [f64; 3] {
        let b = set.angles();
        let f = |a: [f64; 3]| Self::slack_f64(g, &set.matrix_f64(a), c, j);
        let mut best = start;
        let mut val = f(start);
        if global {
            let mut cands: Vec<[f64; 3]> = (0..8)
                .map(|m| std::array::from_fn(|k| b[k][(m >> k) & 1]))
                .collect();
            cands.push(OrientationSet::mid(&b));
            if matches!(set, OrientationSet::TiltTorsion { .. }) {
                for m in 0..24 {
                    let az = 15.0 * f64::from(m);
                    for s in [b[2][0], mid(b[2]), b[2][1]] {
                        cands.push([az, b[1][1], s]);
                    }
                }
            }
            for a in cands {
                let v = f(a);
                if v < val {
                    (best, val) = (a, v);
                }
            }
        }
        let mut step: [f64; 3] = std::array::from_fn(|k| (b[k][1] - b[k][0]) / 16.0);
        for _ in 0..HALVINGS {
            let mut moved = true;
            while moved {
                moved = false;
                for k in 0..3 {
                    if step[k] == 0.0 {
                        continue;
                    }
                    for s in [-1.0, 1.0] {
                        let mut a = best;
                        a[k] = (a[k] + s * step[k]).clamp(b[k][0], b[k][1]);
                        let v = f(a);
                        if v < val {
                            (best, val) = (a, v);
                            moved = true;
                        }
                    }
                }
            }
            step = step.map(|s| s * 0.5);
        }
        best
    }

    /// The bound over the node `x` (`start`: the parent's worst angles; `global`: also try
    /// the set's corners and azimuths).
    pub fn bound(&self, x: &[[f64; 2]], start: &Worst, global: bool) -> NodeBound {
        let n = self.dim();
        let dbox = self.design_box(x);
        let g = self.design.geometry(&dbox, &self.free);
        let infeasible = NodeBound {
            ub: f64::NEG_INFINITY,
            worst: *start,
            split: 0,
        };
        let held = self.design.constraints_hold(&g);
        if held == Some(false) {
            return infeasible;
        }
        let m: Vec<f64> = x.iter().map(|&r| mid(r)).collect();
        let dm: Vec<Interval> = {
            let mut d = dbox.clone();
            for (j, &k) in self.free.iter().enumerate() {
                d[k] = point(m[3 + j]);
            }
            d
        };
        let gm = self.design.geometry(&dm, &[]);
        let cm = [m[0], m[1], m[2]];
        let cx: [Interval; 3] = std::array::from_fn(|k| gough_core::iv(x[k][0], x[k][1]));
        let cp: [Interval; 3] = cm.map(point);
        let mut worst = *start;
        let mut ub = f64::INFINITY;
        let mut split = (0..n)
            .max_by(|&a, &b| (x[a][1] - x[a][0]).total_cmp(&(x[b][1] - x[b][0])))
            .unwrap_or(0);
        let mut best_ub = f64::INFINITY;
        // Each constraint's slack at the midpoint and gradient over the node, for the
        // Lagrangian bound.
        let mut pieces: Vec<(Interval, Vec<Interval>)> = Vec::with_capacity(18);
        for j in 0..12 {
            let i = j / 2;
            let qi = match (&self.point_q, &self.set) {
                (Some((qi, _)), _) => *qi,
                (None, Some(set)) => {
                    let a = self.worst_angles(set, &gm, cm, j, start[j], global);
                    worst[j] = a;
                    set.enclose_q(&a.map(|v| [v, v]))
                }
                (None, None) => unreachable!("an objective has an orientation"),
            };
            // Natural form over the node.
            let qb = rotate(&qi, g.b[i]);
            let v: [Interval; 3] = std::array::from_fn(|k| cx[k] - g.a[i][k] + qb[k]);
            let r = (v[0].sqr() + v[1].sqr() + v[2].sqr()).sqrt();
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let slack = |r: Interval, rho: &[Interval; 2]| {
                if sign > 0.0 {
                    r - rho[0]
                } else {
                    rho[1] - r
                }
            };
            let nat = slack(r, &g.rho[i]);
            // Mean-value form at the midpoint.
            let qbm = rotate(&qi, gm.b[i]);
            let vm: [Interval; 3] = std::array::from_fn(|k| cp[k] - gm.a[i][k] + qbm[k]);
            let rm = (vm[0].sqr() + vm[1].sqr() + vm[2].sqr()).sqrt();
            let mut mv = slack(rm, &gm.rho[i]);
            // The slack at the midpoint (for the Lagrangian bound), when its gradient is known.
            let mut at_mid = None;
            let mut grads: Vec<Interval> = Vec::with_capacity(n);
            if r.inf() > 0.0 {
                let u = v.map(|vk| vk / r);
                for k in 0..3 {
                    grads.push(point(sign) * u[k]);
                }
                for jj in 0..self.free.len() {
                    let qdb = rotate(&qi, g.db[jj][i]);
                    let dv = (0..3)
                        .map(|k| u[k] * (qdb[k] - g.da[jj][i][k]))
                        .fold(point(0.0), |s, t| s + t);
                    grads.push(if sign > 0.0 {
                        dv - g.drho[jj][i][0]
                    } else {
                        g.drho[jj][i][1] - dv
                    });
                }
                // The binary64 members lie within `MEMBER_SLACK` of the exact ones.
                mv += gough_core::iv(-MEMBER_SLACK, MEMBER_SLACK);
                at_mid = Some(mv);
                for k in 0..n {
                    let w = gough_core::iv(x[k][0], x[k][1]) - point(m[k]);
                    mv += grads[k] * w;
                }
            } else {
                mv = gough_core::iv(f64::NEG_INFINITY, f64::INFINITY);
            }
            let e = nat.intersection(mv);
            let u = if e.is_empty() { nat.sup() } else { e.sup() };
            ub = ub.min(u);
            if u < best_ub && !grads.is_empty() {
                best_ub = u;
                split = (0..n)
                    .max_by(|&a, &b| {
                        let s = |k: usize| grads[k].mag() * (x[k][1] - x[k][0]);
                        s(a).total_cmp(&s(b))
                    })
                    .unwrap_or(split);
            }
            if let Some(v) = at_mid {
                pieces.push((v, grads));
            }
        }
        if held.is_none() {
            // Undecided design constraints: split the design coordinate widest relative to
            // its range, when that is at least the centre's relative width.
            let rel = |k: usize| {
                let r = if k < 3 {
                    self.region[k]
                } else {
                    self.design.params[self.free[k - 3]].range
                };
                (x[k][1] - x[k][0]) / (r[1] - r[0])
            };
            let by = |a: &usize, b: &usize| rel(*a).total_cmp(&rel(*b));
            let centre = (0..3).map(rel).fold(0.0, f64::max);
            if let Some(k) = (3..n).max_by(by).filter(|&k| rel(k) >= centre) {
                split = k;
            }
        }
        if self.design.objective.ball_in_region {
            for k in 0..3 {
                let lo = (cx[k] - point(self.region[k][0])).sup();
                let hi = (point(self.region[k][1]) - cx[k]).sup();
                ub = ub.min(lo).min(hi);
                for (side, s) in [
                    (point(m[k]) - point(self.region[k][0]), 1.0),
                    (point(self.region[k][1]) - point(m[k]), -1.0),
                ] {
                    let mut e = vec![point(0.0); n];
                    e[k] = point(s);
                    pieces.push((side, e));
                }
            }
        }
        if pieces.len() >= 2 {
            if let Some((lub, lsplit)) = lagrangian_bound(&pieces, x, &m) {
                if lub < ub {
                    ub = lub;
                    if held.is_some() {
                        split = lsplit;
                    }
                }
            }
        }
        NodeBound { ub, worst, split }
    }
}

impl Bounder<'_> {
    /// f64 estimate of the objective of member `d` near the centre `c0`: the largest
    /// `min_j s_j(c, Q_j, d)` found over centres in `cb` by sequential linear programming from
    /// `c0`, with `Q_j` the member's worst orientations at `c0` (searched from the node's
    /// `worst`); −∞ when `d` fails the design constraints.
    fn estimate(&self, d: &[f64], worst: &Worst, cb: &[[f64; 2]], c0: [f64; 3]) -> f64 {
        if self.design.constraints != Constraints::default() && !self.design.meets(d) {
            return f64::NEG_INFINITY;
        }
        let legs = self.design.family.legs_f64(d);
        // The worst orientations of this member at the current centre (from the node's),
        // then sequential linear programming over the region from there; twice.
        let thin: Vec<Interval> = d.iter().map(|&v| point(v)).collect();
        let g = self.design.geometry(&thin, &[]);
        let mut start = *worst;
        let (mut c, mut val) = (c0, f64::NEG_INFINITY);
        for _ in 0..2 {
            let qs: Vec<M3<f64>> = (0..12)
                .map(|j| match (&self.point_q, &self.set) {
                    (Some((_, qf)), _) => *qf,
                    (None, Some(set)) => {
                        start[j] = self.worst_angles(set, &g, c, j, start[j], false);
                        set.matrix_f64(start[j])
                    }
                    (None, None) => unreachable!("an objective has an orientation"),
                })
                .collect();
            (c, val) = self.slp(&legs, &qs, cb, c);
        }
        val
    }

    /// Sequential linear programming for `max_c min_j s_j(c, Q_j)` over the region, from
    /// `c0` with a first trust region the size of `cb`.
    fn slp(
        &self,
        legs: &[([f64; 3], [f64; 3], [f64; 2]); 6],
        qs: &[M3<f64>],
        cb: &[[f64; 2]],
        c0: [f64; 3],
    ) -> ([f64; 3], f64) {
        // Sequential linear programming with a trust region inside `cb`: the slacks and
        // their gradients at c.
        let grad = |c: [f64; 3]| -> Vec<(f64, [f64; 3])> {
            (0..12)
                .map(|j| {
                    let (a, b, rho) = legs[j / 2];
                    let qb = rotate(&qs[j], b);
                    let v = [0, 1, 2].map(|k| c[k] - a[k] + qb[k]);
                    let r = norm(v);
                    let u = v.map(|x| x / r);
                    if j % 2 == 0 {
                        (r - rho[0], u)
                    } else {
                        (rho[1] - r, u.map(|x| -x))
                    }
                })
                .collect()
        };
        let f = |c: [f64; 3]| {
            let mut v = grad(c).iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            if self.design.objective.ball_in_region {
                for k in 0..3 {
                    v = v
                        .min(c[k] - self.region[k][0])
                        .min(self.region[k][1] - c[k]);
                }
            }
            v
        };
        let rg = &self.region;
        let (mut c, mut val) = (c0, f(c0));
        let mut delta: [f64; 3] = std::array::from_fn(|k| (0.5 * (cb[k][1] - cb[k][0])).max(1.0));
        for _ in 0..SLP_STEPS {
            let lo: [f64; 3] = std::array::from_fn(|k| (rg[k][0] - c[k]).max(-delta[k]));
            let hi: [f64; 3] = std::array::from_fn(|k| (rg[k][1] - c[k]).min(delta[k]));
            let pieces = grad(c);
            let a: Vec<f64> = pieces.iter().map(|p| p.0).collect();
            let g: Vec<Vec<f64>> = pieces.iter().map(|p| p.1.to_vec()).collect();
            let Some(sol) = lp::maxmin(&a, &g, &lo, &hi) else {
                break;
            };
            let step = [sol.step[0], sol.step[1], sol.step[2]];
            let z = [0, 1, 2].map(|k| (c[k] + step[k]).clamp(rg[k][0], rg[k][1]));
            let v = f(z);
            if v > val {
                (c, val) = (z, v);
            } else {
                delta = delta.map(|d| 0.5 * d);
            }
        }
        (c, val)
    }

    /// A member of the node's design box with a large f64 estimate ([`Self::estimate`] with
    /// the node's worst orientations), the candidate whose MSFS is then certified: the best
    /// of the design midpoint, the midpoint moved to either end in each free parameter, and
    /// the midpoint moved to the better end in every parameter.
    pub fn polish(&self, x: &[[f64; 2]], worst: &Worst) -> (Vec<f64>, f64) {
        let c0 = [mid(x[0]), mid(x[1]), mid(x[2])];
        let m = self.design_mid(x);
        let est = |d: &[f64]| self.estimate(d, worst, &x[..3], c0);
        let em = est(&m);
        let mut best = (m.clone(), em);
        let mut greedy = m.clone();
        for (j, &k) in self.free.iter().enumerate() {
            let mut side = (m[k], em);
            for e in x[3 + j] {
                let mut d = m.clone();
                d[k] = e;
                let v = est(&d);
                if v > side.1 {
                    side = (e, v);
                }
                if v > best.1 {
                    best = (d, v);
                }
            }
            greedy[k] = side.0;
        }
        let v = est(&greedy);
        if v > best.1 {
            best = (greedy, v);
        }
        best
    }
}

impl Bounder<'_> {
    /// Coordinate ascent of [`Self::estimate`] from the member `d` (centre `c0`) over the
    /// whole family: each free parameter tried at its range's ends and halfway to them.
    pub fn improve(&self, d: &[f64], c0: [f64; 3], worst: &Worst) -> (Vec<f64>, f64) {
        let cb = [[c0[0], c0[0]], [c0[1], c0[1]], [c0[2], c0[2]]];
        let est = |d: &[f64]| self.estimate(d, worst, &cb, c0);
        let mut best = (d.to_vec(), est(d));
        for &k in &self.free {
            let r = self.design.params[k].range;
            let x = best.0[k];
            for v in [r[0], 0.5 * (r[0] + x), 0.5 * (x + r[1]), r[1]] {
                let mut e = best.0.clone();
                e[k] = v;
                let val = est(&e);
                if val > best.1 {
                    best = (e, val);
                }
            }
        }
        best
    }
}

/// `sup min_j s_j` over the node `x` (midpoint `m`) from `s_j(x) ∈ s_j(m) + G_j·(x − m)`:
/// for multipliers `λ ≥ 0`, `min_j s_j ≤ Σ λ_j s_j / Σ λ_j`, whose enclosure is second order
/// in the node's width at a maximum where the gradients cancel. λ comes from the f64
/// linearisation ([`lp::maxmin`]); any λ gives a valid bound. Also the coordinate
/// of largest smear `|Σ λ_j G_jk| w_k`.
fn lagrangian_bound(
    pieces: &[(Interval, Vec<Interval>)],
    x: &[[f64; 2]],
    m: &[f64],
) -> Option<(f64, usize)> {
    let n = x.len();
    let a: Vec<f64> = pieces.iter().map(|p| p.0.mid()).collect();
    let g: Vec<Vec<f64>> = pieces
        .iter()
        .map(|p| p.1.iter().map(|v| v.mid()).collect())
        .collect();
    let hi: Vec<f64> = x.iter().zip(m).map(|(v, c)| v[1] - c).collect();
    let lo: Vec<f64> = x.iter().zip(m).map(|(v, c)| v[0] - c).collect();
    let lam = lp::maxmin(&a, &g, &lo, &hi)?.multipliers;
    let mut total = point(0.0);
    let mut sum = point(0.0);
    let mut grad = vec![point(0.0); n];
    for (l, (s, gj)) in lam.iter().zip(pieces) {
        if *l > 0.0 {
            let l = point(*l);
            total += l;
            sum += l * *s;
            for k in 0..n {
                grad[k] += l * gj[k];
            }
        }
    }
    if !(total.inf() > 0.0) {
        return None;
    }
    for k in 0..n {
        sum += grad[k] * (gough_core::iv(x[k][0], x[k][1]) - point(m[k]));
    }
    let ub = (sum / total).sup();
    let split = (0..n).max_by(|&p, &q| {
        let s = |k: usize| grad[k].mag() * (x[k][1] - x[k][0]);
        s(p).total_cmp(&s(q))
    })?;
    ub.is_finite().then_some((ub, split))
}

/// Trust-region steps of the f64 estimate of a member's objective.
const SLP_STEPS: usize = 25;

/// The midpoint of `[lo, hi]`.
pub fn mid(r: [f64; 2]) -> f64 {
    0.5 * r[0] + 0.5 * r[1]
}
