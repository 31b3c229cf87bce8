//! Maximal singularity-free sphere (MSFS) at a fixed orientation.
//!
//! Problem: given W (the workspace), Z = { det J = 0 } and a centre region R, find
//! `r* = max_{c ∈ R} r(c)`, `r(c) = min(g_W(c), dist(c, Z) [, dist(c, ∂R)])`, where
//! `g_W(c) = min_i min(|c − c_i| − ρ_min,i, ρ_max,i − |c − c_i|)` is the distance from `c` to
//! the complement of W (closed form for an intersection of spherical shells; negative outside
//! W). The certified method brackets `r*` with proofs:
//! - lower: `B(c*, r_lo) ⊆ W` from the interval closed form, and det J ≠ 0 on it, proved by
//!   covering the ball with boxes on which det J has a certified sign, or which contain no
//!   point `q` with `(q − c*) × ∇det J(q) = 0` (the closest zero of det J to `c*` satisfies it);
//! - upper: branch-and-bound over centre boxes with interval bounds of `g_W`, and of
//!   `dist(c, Z)` from proved zeros (boxes where det J has opposite certified signs).

use crate::cubic::DetCubic;
use crate::predicates::Workspace;
use gough_core::ball::{dist_range, maximize, BallProblem};
use gough_core::{
    iv, pave, point, Interval, IntervalBox, Order, PaveOptions, SepFromTest, Sink, Status, Test,
    Verdict,
};
use std::collections::HashMap;
use thiserror::Error;

/// Errors of the MSFS search.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MsfsError {
    #[error("tol must be a positive finite number of mm, got {0}")]
    Tol(f64),
    #[error("the centre region is empty or not 3-dimensional")]
    Region,
    #[error("the workspace does not meet the region")]
    NoWorkspace,
    #[error("internal paving failed: {0}")]
    Pave(String),
}

/// Options of [`certified_msfs`].
#[derive(Clone, Debug)]
pub struct MsfsOptions {
    /// Stop when `r_hi − r_lo ≤ tol` (mm).
    pub tol: f64,
    /// Also require `B(c, r) ⊆ R`.
    pub ball_in_region: bool,
    /// Centre boxes budget.
    pub max_boxes: u64,
    /// Worker threads for the singular-set cover.
    pub threads: usize,
}

impl Default for MsfsOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            ball_in_region: false,
            max_boxes: 2_000_000,
            threads: 0,
        }
    }
}

/// A constraint touching the optimal ball (JSON: tagged by `kind`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Active {
    /// Leg `leg` (1-based) at its minimal length.
    RhoMin { leg: usize, point: [f64; 3] },
    /// Leg `leg` (1-based) at its maximal length.
    RhoMax { leg: usize, point: [f64; 3] },
    /// The singular surface det J = 0 (the point is a proved-zero box centre).
    Singularity { point: [f64; 3] },
    /// A face of the region (ball-in-region mode); axis 0..3, `upper` face or lower.
    Region {
        axis: usize,
        upper: bool,
        point: [f64; 3],
    },
}

impl Active {
    /// Text such as `leg 3 at rho_max`.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Active::RhoMin { leg, .. } => format!("leg {leg} at rho_min"),
            Active::RhoMax { leg, .. } => format!("leg {leg} at rho_max"),
            Active::Singularity { .. } => "singularity".into(),
            Active::Region { axis, upper, .. } => {
                format!(
                    "region {} {}",
                    ["x", "y", "z"][*axis],
                    if *upper { "max" } else { "min" }
                )
            }
        }
    }
    /// The touching point.
    #[must_use]
    pub fn point(&self) -> [f64; 3] {
        match self {
            Active::RhoMin { point, .. }
            | Active::RhoMax { point, .. }
            | Active::Singularity { point }
            | Active::Region { point, .. } => *point,
        }
    }
}

/// A certified MSFS.
#[derive(Clone, Debug)]
pub struct Msfs {
    /// Proved centre `c*` (None when no admissible centre exists in R).
    pub center: Option<[f64; 3]>,
    /// Proved: `B(c*, lo)` is in W and free of det J = 0.
    pub lo: f64,
    /// Proved: no centre in R admits a radius above `hi`.
    pub hi: f64,
    pub converged: bool,
    pub active: Vec<Active>,
    /// Centre boxes processed.
    pub boxes: u64,
    /// Whether det J = 0 meets the workspace near R (false: the singular set is provably
    /// irrelevant and the bracket comes from the closed form alone).
    pub singular_relevant: bool,
    /// Boxes of the cover of `Z ∩ W` near R.
    pub singular_cover: usize,
}

/// Test for the cover: Inner when the box misses `Z ∩ W` (W-outer or det J of one sign).
struct ZinW<'a> {
    ws: &'a Workspace,
    cubic: &'a DetCubic,
}
impl Test for ZinW<'_> {
    fn test(&self, x: &IntervalBox) -> Verdict {
        if self.ws.test(x) == Verdict::Outer {
            return Verdict::Inner;
        }
        let e = self.cubic.bernstein_range(x);
        if e.inf() > 0.0 || e.sup() < 0.0 {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

struct CoverSink(Vec<IntervalBox>);
impl Sink for CoverSink {
    fn push(&mut self, b: &IntervalBox, s: Status, _d: u32) {
        if matches!(s, Status::Boundary | Status::Pending) {
            self.0.push(*b);
        }
    }
}

/// Uniform grid of boxes for neighbourhood queries.
struct Grid {
    cell: f64,
    map: HashMap<(i64, i64, i64), Vec<usize>>,
    items: Vec<IntervalBox>,
}

impl Grid {
    fn new(cell: f64) -> Self {
        Self {
            cell,
            map: HashMap::new(),
            items: Vec::new(),
        }
    }
    fn key(&self, v: f64) -> i64 {
        (v / self.cell).floor() as i64
    }
    fn insert(&mut self, b: IntervalBox) {
        let id = self.items.len();
        self.items.push(b);
        let e = b.edges();
        for i in self.key(e[0].inf())..=self.key(e[0].sup()) {
            for j in self.key(e[1].inf())..=self.key(e[1].sup()) {
                for k in self.key(e[2].inf())..=self.key(e[2].sup()) {
                    self.map.entry((i, j, k)).or_default().push(id);
                }
            }
        }
    }
    /// Items whose cells meet `b` grown by `r`; `None` when that is too many cells.
    fn near(&self, b: &IntervalBox, r: f64, out: &mut Vec<usize>) -> bool {
        out.clear();
        let e = b.edges();
        let lo: Vec<i64> = (0..3).map(|k| self.key(e[k].inf() - r)).collect();
        let hi: Vec<i64> = (0..3).map(|k| self.key(e[k].sup() + r)).collect();
        let cells: i64 = (0..3).map(|k| hi[k] - lo[k] + 1).product();
        if cells > 4096 {
            return false;
        }
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    if let Some(v) = self.map.get(&(i, j, k)) {
                        out.extend_from_slice(v);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        true
    }
}

/// The certified MSFS problem.
pub struct Problem<'a> {
    ws: &'a Workspace,
    cubic: DetCubic,
    grad: [DetCubic; 3],
    region: IntervalBox,
    opts: MsfsOptions,
    bound: f64,
    relevant: bool,
    cover: Grid,
    witnesses: Grid,
    scratch: Vec<usize>,
}

/// `region` grown by `r` on every side (every ball of radius ≤ r centred in it lies inside),
/// cut to a box containing W (admissible balls lie in W); `None` when that is empty.
fn grown(ws: &Workspace, region: &IntervalBox, r: f64) -> Result<Option<IntervalBox>, MsfsError> {
    let b: Vec<(f64, f64)> = region
        .edges()
        .iter()
        .map(|e| ((e.inf() - r).next_down(), (e.sup() + r).next_up()))
        .collect();
    let g = IntervalBox::from_bounds(&b).map_err(|_| MsfsError::Region)?;
    Ok(crate::predicates::workspace_bbox(ws)
        .map(|w| w.intersection(&g))
        .filter(|d| !d.is_empty()))
}

/// Does det J take certified opposite signs at two corners of `b` (so `b` holds a zero)?
fn has_proved_zero(cubic: &DetCubic, b: &IntervalBox) -> bool {
    let e = b.edges();
    let (mut pos, mut neg) = (false, false);
    for m in 0..8 {
        let p = [0, 1, 2].map(|k| {
            if m & (1 << k) == 0 {
                e[k].inf()
            } else {
                e[k].sup()
            }
        });
        let v = cubic.eval_point(p);
        pos |= v.inf() > 0.0;
        neg |= v.sup() < 0.0;
    }
    pos && neg
}

fn pbox(c: [f64; 3]) -> IntervalBox {
    IntervalBox::from_bounds(&c.map(|v| (v, v))).expect("finite point")
}

fn c3(b: &IntervalBox) -> [f64; 3] {
    let m = b.midpoint();
    [m[0], m[1], m[2]]
}

impl<'a> Problem<'a> {
    /// Builds the problem; paves `Z ∩ W` near the region once.
    pub fn new(
        ws: &'a Workspace,
        orientation_cubic: DetCubic,
        region: &IntervalBox,
        opts: MsfsOptions,
    ) -> Result<Self, MsfsError> {
        if !(opts.tol.is_finite() && opts.tol > 0.0) {
            return Err(MsfsError::Tol(opts.tol));
        }
        if region.dim() != 3 || region.is_empty() {
            return Err(MsfsError::Region);
        }
        let bound = ws.robot.max_ball_bound();
        let grad = [0, 1, 2].map(|k| orientation_cubic.derivative(k));
        let d = grown(ws, region, bound)?;
        let eps = (bound / 8.0).max(1e-3);
        let test = ZinW {
            ws,
            cubic: &orientation_cubic,
        };
        let mut sink = CoverSink(Vec::new());
        let popts = PaveOptions {
            eps,
            order: Order::DepthFirst,
            max_boxes: Some(20_000_000),
            time_budget: None,
            threads: opts.threads,
        };
        if let Some(d) = d {
            pave(&d, &SepFromTest(&test), &popts, &mut sink)
                .map_err(|e| MsfsError::Pave(e.to_string()))?;
        }
        let mut cover = Grid::new(eps * 2.0);
        let mut witnesses = Grid::new(eps * 2.0);
        for b in &sink.0 {
            cover.insert(*b);
            // Proved zeros among the cover boxes: corners of opposite certified sign.
            if has_proved_zero(&orientation_cubic, b) {
                witnesses.insert(*b);
            }
        }
        Ok(Self {
            ws,
            cubic: orientation_cubic,
            grad,
            region: *region,
            opts,
            bound,
            relevant: !sink.0.is_empty(),
            cover,
            witnesses,
            scratch: Vec::new(),
        })
    }

    /// Interval enclosure of `min(g_W, [dist to ∂R])` over centres `c`.
    fn cheap(&self, c: &IntervalBox) -> Interval {
        let mut g = point(f64::MAX);
        for (i, ci) in self.ws.centers.iter().enumerate() {
            let cb = IntervalBox::new(ci).expect("3D");
            let d = dist_range(c, &cb);
            let [lo, hi] = self.ws.robot.legs[i].stroke;
            g = g.min((d - point(lo)).min(point(hi) - d));
        }
        if self.opts.ball_in_region {
            for (x, r) in c.edges().iter().zip(self.region.edges()) {
                g = g.min((*x - point(r.inf())).min(point(r.sup()) - *x));
            }
        }
        g
    }

    /// Upper bound of `dist(c, Z)` over `c` from the proved zeros.
    fn sing_up(&mut self, c: &IntervalBox) -> f64 {
        let mut best = f64::INFINITY;
        let mut ids = std::mem::take(&mut self.scratch);
        if self.witnesses.near(c, self.bound, &mut ids) {
            // f64 screening of the farthest-point distances, then the rigorous bound for the
            // few candidates near the smallest one.
            let far2 = |w: &IntervalBox| -> f64 {
                c.edges()
                    .iter()
                    .zip(w.edges())
                    .map(|(x, y)| {
                        let d = (y.sup() - x.inf()).max(x.sup() - y.inf());
                        d * d
                    })
                    .sum()
            };
            let approx = ids
                .iter()
                .map(|&i| far2(&self.witnesses.items[i]))
                .fold(f64::INFINITY, f64::min);
            let cut = approx * (1.0 + 1e-9) + 1e-300;
            for &i in &ids {
                let w = &self.witnesses.items[i];
                if far2(w) <= cut {
                    best = best.min(dist_range(c, w).sup());
                }
            }
        }
        self.scratch = ids;
        best
    }

    /// f64 closest-point search on Z from `c` (heuristic), multi-start.
    fn project(&self, c: [f64; 3], reach: f64) -> Option<[f64; 3]> {
        let mut best: Option<([f64; 3], f64)> = None;
        let dirs: [[f64; 3]; 7] = [
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        for d in dirs {
            let mut q = [0, 1, 2].map(|k| c[k] + reach * d[k]);
            let mut ok = false;
            for _ in 0..80 {
                let f = self.cubic.eval_f64(q);
                let g = self.cubic.grad_f64(q);
                let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                if !(g2 > 0.0) || !f.is_finite() {
                    break;
                }
                for k in 0..3 {
                    q[k] -= f / g2 * g[k];
                }
                let g = self.cubic.grad_f64(q);
                let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                if !(gn > 0.0) {
                    break;
                }
                let n = g.map(|v| v / gn);
                let v = [0, 1, 2].map(|k| c[k] - q[k]);
                let vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
                let step = [0, 1, 2].map(|k| v[k] - vn * n[k]);
                let sl = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
                for k in 0..3 {
                    q[k] += step[k];
                }
                ok = true;
                if sl < 1e-12 * (1.0 + reach) {
                    // Final projection back onto Z.
                    let f = self.cubic.eval_f64(q);
                    let g = self.cubic.grad_f64(q);
                    let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                    if g2 > 0.0 {
                        for k in 0..3 {
                            q[k] -= f / g2 * g[k];
                        }
                    }
                    break;
                }
            }
            if ok && q.iter().all(|v| v.is_finite()) {
                let dd =
                    ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2)).sqrt();
                if best.is_none_or(|(_, b)| dd < b) {
                    best = Some((q, dd));
                }
            }
        }
        best.map(|(q, _)| q)
    }

    /// A tiny box around `q` proved to contain a zero of det J (a sign change along ∇det J).
    fn certify_zero(&self, q: [f64; 3]) -> Option<IntervalBox> {
        let g = self.cubic.grad_f64(q);
        let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let n = if gn > 0.0 {
            g.map(|v| v / gn)
        } else {
            [0.0, 0.0, 1.0]
        };
        let scale = 1.0 + q.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let mut delta = 1e-12 * scale;
        while delta < 1e-2 * scale {
            let a = [0, 1, 2].map(|k| q[k] - delta * n[k]);
            let b = [0, 1, 2].map(|k| q[k] + delta * n[k]);
            let (fa, fb) = (self.cubic.eval_point(a), self.cubic.eval_point(b));
            if (fa.sup() < 0.0 && fb.inf() > 0.0) || (fa.inf() > 0.0 && fb.sup() < 0.0) {
                let bx: Vec<(f64, f64)> =
                    (0..3).map(|k| (a[k].min(b[k]), a[k].max(b[k]))).collect();
                return IntervalBox::from_bounds(&bx).ok();
            }
            delta *= 8.0;
        }
        None
    }

    /// Proves that det J has no zero in the closed ball `B(c, t)` (given `B(c, t) ⊆ W`).
    /// On failure, returns the proved zeros met.
    fn prove_free(&mut self, c: [f64; 3], t: f64) -> Result<(), Vec<IntervalBox>> {
        let cb = pbox(c);
        let mut ids = std::mem::take(&mut self.scratch);
        let mut stack: Vec<IntervalBox> = Vec::new();
        if !self.cover.near(&cb, t, &mut ids) {
            // Too large a query: start from the cube around the ball.
            stack.push(
                IntervalBox::from_bounds(&c.map(|v| ((v - t).next_down(), (v + t).next_up())))
                    .expect("finite"),
            );
        } else {
            for &i in &ids {
                let b = self.cover.items[i];
                if dist_range(&cb, &b).inf() <= t {
                    stack.push(b);
                }
            }
        }
        self.scratch = ids;
        let tt = point(t);
        let min_w = 1e-13 * (1.0 + c.iter().map(|v| v.abs()).fold(0.0, f64::max));
        let mut zeros = Vec::new();
        let mut budget = 200_000u32;
        while let Some(b) = stack.pop() {
            let d = dist_range(&cb, &b);
            if d.inf() > tt.sup() {
                continue;
            }
            let e = self.cubic.bernstein_range(&b);
            if e.inf() > 0.0 || e.sup() < 0.0 {
                continue;
            }
            // (q − c) × ∇det J(q) ≠ 0 on b: b holds no closest zero.
            let g = [0, 1, 2].map(|k| self.grad[k].bernstein_range(&b));
            let v = [0, 1, 2].map(|k| b.get(k) - point(c[k]));
            let cross = [
                v[1] * g[2] - v[2] * g[1],
                v[2] * g[0] - v[0] * g[2],
                v[0] * g[1] - v[1] * g[0],
            ];
            if cross.iter().any(|x| !x.contains(0.0)) {
                continue;
            }
            if d.sup() <= tt.inf() && has_proved_zero(&self.cubic, &b) {
                zeros.push(b);
                return Err(zeros);
            }
            budget = budget.saturating_sub(1);
            if budget == 0 || b.max_width() < min_w {
                if let Some(z) = self.project(c3(&b), 0.0).and_then(|q| self.certify_zero(q)) {
                    zeros.push(z);
                }
                return Err(zeros);
            }
            let (l, r) = b.bisect();
            stack.push(l);
            stack.push(r);
        }
        Ok(())
    }

    fn add_witness(&mut self, w: IntervalBox) {
        self.witnesses.insert(w);
    }

    /// Active constraints at `c` for radius `r` (within `slack`).
    fn actives(&mut self, c: [f64; 3], r: f64, slack: f64) -> Vec<Active> {
        let mut out = Vec::new();
        let cm = self.ws.centers_mid();
        for (i, ci) in cm.iter().enumerate() {
            let v = [0, 1, 2].map(|k| c[k] - ci[k]);
            let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let [lo, hi] = self.ws.robot.legs[i].stroke;
            if (d - lo - r).abs() <= slack {
                out.push(Active::RhoMin {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * lo),
                });
            }
            if (hi - d - r).abs() <= slack {
                out.push(Active::RhoMax {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * hi),
                });
            }
        }
        if self.relevant {
            if let Some(q) = self.project(c, 0.0) {
                let d =
                    ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2)).sqrt();
                if (d - r).abs() <= slack.max(1e-6 * (1.0 + r)) {
                    out.push(Active::Singularity { point: q });
                }
            }
        }
        if self.opts.ball_in_region {
            for (k, e) in self.region.edges().iter().enumerate() {
                if (c[k] - e.inf() - r).abs() <= slack {
                    let mut p = c;
                    p[k] = e.inf();
                    out.push(Active::Region {
                        axis: k,
                        upper: false,
                        point: p,
                    });
                }
                if (e.sup() - c[k] - r).abs() <= slack {
                    let mut p = c;
                    p[k] = e.sup();
                    out.push(Active::Region {
                        axis: k,
                        upper: true,
                        point: p,
                    });
                }
            }
        }
        out
    }
}

impl BallProblem for Problem<'_> {
    fn enclose(&mut self, c: &IntervalBox) -> Interval {
        let g = self.cheap(c);
        if !self.relevant || g.sup() < 0.0 {
            return g;
        }
        let up = self.sing_up(c);
        g.min(iv(0.0, up.max(0.0)))
    }

    fn enclose_point(&mut self, cb: &IntervalBox, best: f64) -> Interval {
        let g = self.cheap(cb);
        if !self.relevant || g.sup() < 0.0 {
            return self.enclose(cb);
        }
        if g.inf() <= best.max(0.0) {
            return self.unproved(cb, g);
        }
        let c = c3(cb);
        // Tighten the upper bound with a proved zero near the closest point.
        if let Some(z) = self.project(c, g.inf()).and_then(|q| self.certify_zero(q)) {
            self.add_witness(z);
        }
        let up = self.sing_up(cb);
        let mut t = g.inf().min(up - self.opts.tol / 4.0);
        for _ in 0..4 {
            if t <= best.max(0.0) {
                break;
            }
            match self.prove_free(c, t) {
                Ok(()) => return g.min(iv(t, up.max(t))),
                Err(zs) => {
                    for z in zs {
                        self.add_witness(z);
                    }
                    let up2 = self.sing_up(cb);
                    let lo = best.max(0.0);
                    t = (up2 - self.opts.tol / 4.0).min(lo + (t - lo) / 2.0);
                }
            }
        }
        self.unproved(cb, g)
    }
}

impl Problem<'_> {
    /// Enclosure at a centre whose ball was not proved free: only radius 0 can be claimed,
    /// and only when det J(c) has a certified sign; otherwise the lower end is −1 (no claim).
    fn unproved(&mut self, cb: &IntervalBox, g: Interval) -> Interval {
        let up = self.sing_up(cb).max(0.0);
        let d = self.cubic.eval_point(c3(cb));
        let floor = if d.inf() > 0.0 || d.sup() < 0.0 {
            0.0
        } else {
            -1.0
        };
        g.min(iv(floor, up))
    }
}

/// Certified MSFS over the centre region `region` (see the module docs).
pub fn certified_msfs(
    ws: &Workspace,
    cubic: DetCubic,
    region: &IntervalBox,
    opts: &MsfsOptions,
) -> Result<Msfs, MsfsError> {
    let mut p = Problem::new(ws, cubic, region, opts.clone())?;
    let m = maximize(&mut p, region, opts.tol, opts.max_boxes);
    let center = m.center.as_ref().map(|c| [c[0], c[1], c[2]]);
    let active = match center {
        Some(c) => p.actives(c, m.lo, (m.hi - m.lo).max(opts.tol) * 4.0 + 1e-9),
        None => Vec::new(),
    };
    Ok(Msfs {
        center,
        lo: m.lo,
        hi: m.hi,
        converged: m.converged,
        active,
        boxes: m.boxes,
        singular_relevant: p.relevant,
        singular_cover: p.cover.items.len(),
    })
}

/// Keeps Boundary boxes and the largest Inner box with its centre in the region.
struct PaperSink {
    boundary: Vec<IntervalBox>,
    best_inner: Option<(IntervalBox, f64)>,
    region: IntervalBox,
}
impl Sink for PaperSink {
    fn push(&mut self, b: &IntervalBox, s: Status, _d: u32) {
        match s {
            Status::Boundary | Status::Pending => self.boundary.push(*b),
            Status::Inner if self.region.contains_point(&b.midpoint()) => {
                let v = b.volume().mid();
                if self.best_inner.is_none_or(|(_, bv)| v > bv) {
                    self.best_inner = Some((*b, v));
                }
            }
            _ => {}
        }
    }
}

/// Result of the paper's Alg. A + B + C.
#[derive(Clone, Debug)]
pub struct PaperMsfs {
    pub center: [f64; 3],
    /// `r_f`: lower bound of the interval distance to the boundary boxes.
    pub radius: f64,
    /// Guess boxes (Alg. C iterations).
    pub guesses: Vec<IntervalBox>,
    /// Boundary boxes used (workspace + singularity).
    pub boundary_boxes: usize,
    /// Whether the centre is proved inside W (the paper's distance is meaningless outside).
    pub center_in_workspace: Option<bool>,
}

/// The paper's method: Alg. A (plain tests) paves the workspace and det J = 0 over the region
/// grown by the radius bound, then Alg. C (re-centred Alg. B) runs from `guess` (default: a
/// cube of side twice the radius bound around the largest inner box).
pub fn paper_msfs(
    ws: &Workspace,
    sing: &crate::predicates::Singularity,
    region: &IntervalBox,
    eps: f64,
    guess: Option<IntervalBox>,
    threads: usize,
) -> Result<PaperMsfs, MsfsError> {
    let bound = ws.robot.max_ball_bound();
    let d = grown(ws, region, bound)?.ok_or(MsfsError::NoWorkspace)?;
    let popts = PaveOptions {
        eps,
        order: Order::DepthFirst,
        max_boxes: Some(50_000_000),
        time_budget: None,
        threads,
    };
    let mut wsink = PaperSink {
        boundary: Vec::new(),
        best_inner: None,
        region: *region,
    };
    pave(&d, &SepFromTest(ws), &popts, &mut wsink).map_err(|e| MsfsError::Pave(e.to_string()))?;
    let mut ssink = CoverSink(Vec::new());
    pave(&d, &SepFromTest(sing), &popts, &mut ssink).map_err(|e| MsfsError::Pave(e.to_string()))?;
    let mut boundary = wsink.boundary;
    boundary.extend(ssink.0);
    let guess = match guess {
        Some(g) => g,
        None => {
            let best = wsink.best_inner.map_or_else(|| c3(region), |(b, _)| c3(&b));
            let g: Vec<(f64, f64)> = best.iter().map(|&v| (v - bound, v + bound)).collect();
            IntervalBox::from_bounds(&g).map_err(|_| MsfsError::Region)?
        }
    };
    let r = gough_core::ball::alg_c(&boundary, &guess, region, eps, 50);
    let center = [r.center[0], r.center[1], r.center[2]];
    Ok(PaperMsfs {
        center,
        radius: r.radius,
        guesses: r.guesses,
        boundary_boxes: boundary.len(),
        center_in_workspace: ws.contains_point(center),
    })
}
