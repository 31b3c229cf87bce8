//! A 2D analogue of the paper's Fig. 2, with the generic core engine only.
//!
//! Workspace: the ellipse E = { ((x − 0.5)/4)² + (y/2.5)² ≤ 1 }; singular curve: the hyperbola
//! H = { x·y = 1 } (both branches); centre region R = [−4, 5] × [−3, 3]. The largest disc
//! B(c, r) ⊆ E with B ∩ H = ∅ and c ∈ R is wanted: r(c) = dist(c, Z) for Z = (ℝ² \ E) ∪ H.
//!
//! 1. Alg. A: paving of E and of H (boundary boxes at eps 0.02) with two `Test`s.
//! 2. The paper's greedy Alg. C (re-centred Alg. B) from a guess box away from the optimum.
//! 3. A certified branch-and-bound (`maximize`) whose `BallProblem` is built from the
//!    `gough_core::ball` toolkit: `Witnesses` (points proved outside E, boxes proved to hold a
//!    zero of x·y − 1) bound r from above; `BallProver` proves discs free of Z, driven by
//!    `free_radius`.
//!
//! Run: `cargo run --release -p gough-core --example fig2 [tol]` (default tol 1e-7, about 2 s;
//! the disc proofs need about `tol^(-1/2)` sub-boxes near each touching point, so much smaller
//! tolerances exhaust their budget).
#![allow(dead_code)]

use gough_core::ball::{
    alg_c, ball_cube, corner_sign_change, free_radius, maximize, point_box, zero_on_segment,
    BallProblem, BallProver, BoxVerdict, GreedyBall, MaxBall, ProofStats, Witnesses,
};
use gough_core::{
    iv, pave, point, Interval, IntervalBox, Order, PaveOptions, PaveSummary, SepFromTest, Sink,
    Status, Test, Verdict,
};
use std::f64::consts::TAU;
use std::time::Instant;

/// Centre region R.
pub const REGION: [(f64, f64); 2] = [(-4.0, 5.0), (-3.0, 3.0)];
/// Largest disc that fits in E at all (the semi-minor axis).
pub const RADIUS_BOUND: f64 = 2.5;
/// Alg. A stop width.
pub const PAVE_EPS: f64 = 0.02;
/// Guess box of Alg. C, away from the optimum.
pub const GUESS: [(f64, f64); 2] = [(1.5, 3.5), (-1.0, 1.0)];
/// Most guess boxes of Alg. C.
const ALG_C_MAX_ITER: usize = 50;
/// Seed witnesses on ∂E and on H.
const SEED_ELLIPSE: usize = 2000;
const SEED_HYPERBOLA: usize = 2400;
/// Centre boxes budget of `maximize`.
const MAX_BOXES: u64 = 2_000_000;
/// Undecided sub-boxes one disc proof may meet.
const PROOF_BUDGET: u32 = 400_000;
/// Disc proofs stop at sub-boxes narrower than this times `1 + max_k |c_k|`.
const PROOF_REL_WIDTH: f64 = 1e-14;
/// The first radius tried is `tol / TRY_BELOW` under the proved upper bound.
const TRY_BELOW: f64 = 4.0;

#[must_use]
pub fn bx2(b: [(f64, f64); 2]) -> IntervalBox {
    IntervalBox::from_bounds(&b).expect("finite box")
}

/// `((x − 0.5)/4)² + (y/2.5)²` (each variable once: the natural extension is the exact range,
/// up to outward rounding).
#[must_use]
pub fn ellipse_f(x: Interval, y: Interval) -> Interval {
    ((x - point(0.5)) / point(4.0)).sqr() + (y / point(2.5)).sqr()
}

/// `x·y − 1`.
#[must_use]
pub fn hyperbola_g(x: Interval, y: Interval) -> Interval {
    x * y - point(1.0)
}

/// f64 versions (sampling checks).
#[must_use]
pub fn ellipse_f64(p: [f64; 2]) -> f64 {
    ((p[0] - 0.5) / 4.0).powi(2) + (p[1] / 2.5).powi(2)
}

#[must_use]
pub fn hyperbola_f64(p: [f64; 2]) -> f64 {
    p[0] * p[1] - 1.0
}

/// Inclusion test of E.
pub struct EllipseTest;
impl Test for EllipseTest {
    fn test(&self, b: &IntervalBox) -> Verdict {
        let f = ellipse_f(b.get(0), b.get(1));
        if f.sup() <= 1.0 {
            Verdict::Inner
        } else if f.inf() > 1.0 {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

/// Sign test of x·y − 1 (Inner: > 0, Outer: < 0); boundary boxes cover H.
pub struct HyperbolaTest;
impl Test for HyperbolaTest {
    fn test(&self, b: &IntervalBox) -> Verdict {
        let g = hyperbola_g(b.get(0), b.get(1));
        if g.inf() > 0.0 {
            Verdict::Inner
        } else if g.sup() < 0.0 {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

#[derive(Default)]
struct BoundarySink(Vec<IntervalBox>);
impl Sink for BoundarySink {
    fn push(&mut self, b: &IntervalBox, s: Status, _d: u32) {
        if matches!(s, Status::Boundary | Status::Pending) {
            self.0.push(*b);
        }
    }
}

/// Result of Alg. A on both sets.
pub struct Paving {
    /// The paving domain: R grown by the radius bound.
    pub domain: IntervalBox,
    pub ellipse: PaveSummary,
    pub ellipse_boundary: Vec<IntervalBox>,
    pub hyperbola: PaveSummary,
    pub hyperbola_boundary: Vec<IntervalBox>,
}

/// Alg. A on E and on x·y − 1 over R grown by the radius bound (balls centred in R lie there).
#[must_use]
pub fn pave_fig2(eps: f64) -> Paving {
    let domain = bx2(REGION.map(|(a, b)| (a - RADIUS_BOUND, b + RADIUS_BOUND)));
    let opts = PaveOptions {
        eps,
        order: Order::BreadthFirst,
        max_boxes: None,
        time_budget: None,
        threads: 1,
        runner: None,
        split_levels: 1,
    };
    let mut es = BoundarySink::default();
    let ellipse = pave(&domain, &SepFromTest(EllipseTest), &opts, &mut es).expect("paving");
    let mut hs = BoundarySink::default();
    let hyperbola = pave(&domain, &SepFromTest(HyperbolaTest), &opts, &mut hs).expect("paving");
    Paving {
        domain,
        ellipse,
        ellipse_boundary: es.0,
        hyperbola,
        hyperbola_boundary: hs.0,
    }
}

// ---------------------------------------------------------------------------------------------
// f64 nearest points (heuristics: they only choose where to look for proved bad points)
// ---------------------------------------------------------------------------------------------

/// Samples and Newton steps of the two nearest-point searches.
const ELLIPSE_SAMPLES: usize = 64;
const ELLIPSE_STEPS: usize = 40;
const HYPERBOLA_SAMPLES: usize = 240;
const HYPERBOLA_STEPS: usize = 60;

pub fn ellipse_at(th: f64) -> [f64; 2] {
    [0.5 + 4.0 * th.cos(), 2.5 * th.sin()]
}

/// Parameter of the point of ∂E nearest `c` (multi-start Newton).
pub fn nearest_on_ellipse(c: [f64; 2]) -> f64 {
    let phi = |th: f64| {
        let p = ellipse_at(th);
        (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)
    };
    let mut best = (0.0, f64::INFINITY);
    for k in 0..ELLIPSE_SAMPLES {
        let th = TAU * k as f64 / ELLIPSE_SAMPLES as f64;
        let v = phi(th);
        if v < best.1 {
            best = (th, v);
        }
    }
    let mut th = best.0;
    for _ in 0..ELLIPSE_STEPS {
        let (s, co) = th.sin_cos();
        let dx = 0.5 + 4.0 * co - c[0];
        let dy = 2.5 * s - c[1];
        let d1 = -4.0 * s * dx + 2.5 * co * dy;
        let d2 = 16.0 * s * s - 4.0 * co * dx + 6.25 * co * co - 2.5 * s * dy;
        let step = if d2 > 1e-12 { d1 / d2 } else { d1 * 0.05 };
        let next = th - step.clamp(-0.1, 0.1);
        if phi(next) <= phi(th) {
            th = next;
        } else {
            break;
        }
        if step.abs() < 1e-16 {
            break;
        }
    }
    th
}

/// Abscissa `t` of the point (t, 1/t) nearest `c` on the branch of sign `sign`.
pub fn nearest_on_hyperbola(c: [f64; 2], sign: f64) -> f64 {
    let psi = |t: f64| (t - c[0]).powi(2) + (1.0 / t - c[1]).powi(2);
    let mut best = (sign, f64::INFINITY);
    for k in 0..=HYPERBOLA_SAMPLES {
        let t = sign * (-4.0 + 7.0 * k as f64 / HYPERBOLA_SAMPLES as f64).exp();
        let v = psi(t);
        if v < best.1 {
            best = (t, v);
        }
    }
    let mut t = best.0;
    for _ in 0..HYPERBOLA_STEPS {
        let d1 = 2.0 * (t - c[0]) - 2.0 * (1.0 / t - c[1]) / (t * t);
        let d2 = 2.0 + 4.0 * (1.0 / t - c[1]) / (t * t * t) + 2.0 / (t * t * t * t);
        if d2.is_nan() || d2 <= 0.0 {
            break;
        }
        let next = t - d1 / d2;
        let (pn, pt) = (psi(next), psi(t));
        if next * sign <= 0.0 || pn.is_nan() || pn > pt {
            break;
        }
        let done = (next - t).abs() < 1e-16 * t.abs();
        t = next;
        if done {
            break;
        }
    }
    t
}

// ---------------------------------------------------------------------------------------------
// Proved bad points and the disc test
// ---------------------------------------------------------------------------------------------

/// Relative push-outs tried by [`ellipse_witness`]: from `PUSH_FROM`, times `PUSH_GROWTH`,
/// while below `PUSH_TO`.
const PUSH_FROM: f64 = 1e-9;
const PUSH_TO: f64 = 1e-5;
const PUSH_GROWTH: f64 = 4.0;
/// Half-lengths tried by [`hyperbola_witness`], times `1 + max(|x|, |y|)`.
const SEGMENT_FROM: f64 = 1e-12;
const SEGMENT_TO: f64 = 1e-4;

/// The ellipse point of parameter `th`, pushed out from the centre (0.5, 0) until it is proved
/// outside E.
pub fn ellipse_witness(th: f64) -> Option<IntervalBox> {
    let (s, c) = th.sin_cos();
    let mut k = PUSH_FROM;
    while k < PUSH_TO {
        let p = [0.5 + 4.0 * c * (1.0 + k), 2.5 * s * (1.0 + k)];
        if ellipse_f(point(p[0]), point(p[1])).inf() > 1.0 {
            return Some(point_box(&p));
        }
        k *= PUSH_GROWTH;
    }
    None
}

fn g_at(p: &[f64]) -> Interval {
    hyperbola_g(point(p[0]), point(p[1]))
}

/// A small box around (t, 1/t) proved to hold a zero of x·y − 1 (a sign change across H).
pub fn hyperbola_witness(t: f64) -> Option<IntervalBox> {
    let p = [t, 1.0 / t];
    let l = (p[1] * p[1] + p[0] * p[0]).sqrt();
    let n = [p[1] / l, p[0] / l];
    let scale = 1.0 + p[0].abs().max(p[1].abs());
    zero_on_segment(&p, &n, SEGMENT_FROM * scale, SEGMENT_TO * scale, g_at)
}

/// Per-box test of "the disc misses Z": excluded when the box lies in E with a certified sign
/// of x·y − 1; a point of Z when it lies outside E or x·y − 1 changes sign at its corners.
fn disc_test(b: &IntervalBox, inside: bool) -> BoxVerdict {
    let (x, y) = (b.get(0), b.get(1));
    let g = hyperbola_g(x, y);
    let f = ellipse_f(x, y);
    if f.sup() <= 1.0 && (g.inf() > 0.0 || g.sup() < 0.0) {
        BoxVerdict::Excluded
    } else if inside && (f.inf() > 1.0 || corner_sign_change(b, g_at)) {
        BoxVerdict::Zero
    } else {
        BoxVerdict::Undecided
    }
}

// ---------------------------------------------------------------------------------------------
// The certified problem
// ---------------------------------------------------------------------------------------------

/// `r(c) = sup { t ≥ 0 : B(c, t) ⊆ E, B(c, t) ∩ H = ∅ }` for `c ∈ E \ H`, and −1 otherwise.
pub struct Fig2Problem {
    /// Proved bad points (boxes each holding a point outside E or a zero of x·y − 1).
    pub witnesses: Witnesses,
    pub prover: BallProver,
    tol: f64,
}

impl Fig2Problem {
    /// Seeds the witnesses: `n_ellipse` points on ∂E, about `n_hyperbola` on H near R.
    #[must_use]
    pub fn new(tol: f64, n_ellipse: usize, n_hyperbola: usize) -> Self {
        let mut w = Witnesses::all();
        for k in 0..n_ellipse {
            w.extend(ellipse_witness(TAU * k as f64 / n_ellipse as f64));
        }
        // Per branch: x = t ∈ [1, 7] and y = 1/t ∈ [1, 5] (|slope| ≤ 1 on each piece), which
        // covers H within the radius bound of R ∩ E.
        let per = n_hyperbola / 4;
        for sign in [1.0, -1.0] {
            for k in 0..=per {
                let x = 1.0 + 6.0 * k as f64 / per as f64;
                let y = 1.0 + 4.0 * k as f64 / per as f64;
                for t in [sign * x, sign / y] {
                    w.extend(hyperbola_witness(t));
                }
            }
        }
        Self {
            witnesses: w,
            prover: BallProver::new(PROOF_BUDGET, PROOF_REL_WIDTH),
            tol,
        }
    }
}

impl BallProblem for Fig2Problem {
    fn enclose(&mut self, c: &IntervalBox) -> Interval {
        if ellipse_f(c.get(0), c.get(1)).inf() > 1.0 {
            return point(-1.0);
        }
        iv(-1.0, self.witnesses.upper(c).max(0.0))
    }

    fn enclose_point(&mut self, cb: &IntervalBox, best: f64) -> Interval {
        let c = [cb.get(0).mid(), cb.get(1).mid()];
        if ellipse_f(cb.get(0), cb.get(1)).inf() > 1.0 {
            return point(-1.0);
        }
        let floor = best.max(0.0);
        if self.witnesses.upper(cb) <= floor {
            return self.enclose(cb);
        }
        // Proved bad points at the (f64) nearest points of each curve tighten the upper bound.
        self.witnesses
            .extend(ellipse_witness(nearest_on_ellipse(c)));
        for sign in [1.0, -1.0] {
            self.witnesses
                .extend(hyperbola_witness(nearest_on_hyperbola(c, sign)));
        }
        let up = self.witnesses.upper(cb);
        let margin = self.tol / TRY_BELOW;
        let prover = &mut self.prover;
        let mut test = disc_test;
        let proved = free_radius(&mut self.witnesses, cb, up - margin, floor, margin, |t| {
            prover.prove(&c, t, vec![ball_cube(&c, t)], &mut test)
        });
        match proved {
            Some(t) => iv(t, up.max(t)),
            None => iv(-1.0, up.max(0.0)),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Driver
// ---------------------------------------------------------------------------------------------

/// Everything the example computes.
pub struct Fig2 {
    pub paving: Paving,
    pub greedy: GreedyBall,
    pub certified: MaxBall,
    pub witnesses: usize,
    pub proofs: ProofStats,
    pub times: [f64; 3],
}

/// Runs the three parts; prints them when `verbose`.
#[must_use]
pub fn run(tol: f64, verbose: bool) -> Fig2 {
    let t0 = Instant::now();
    let paving = pave_fig2(PAVE_EPS);
    let t_pave = t0.elapsed().as_secs_f64();
    if verbose {
        let area = std::f64::consts::PI * 4.0 * 2.5;
        let (lo, hi) = paving.ellipse.volume_bracket();
        println!("Alg. A over {} (eps {PAVE_EPS}):", paving.domain);
        println!(
            "  ellipse:   inner {} outer {} boundary {} boxes; area in [{lo:.4}, {hi:.4}] (exact {area:.4})",
            paving.ellipse.counts.inner, paving.ellipse.counts.outer, paving.ellipse.counts.boundary
        );
        println!(
            "  hyperbola: x·y > 1 {} x·y < 1 {} boundary {} boxes",
            paving.hyperbola.counts.inner,
            paving.hyperbola.counts.outer,
            paving.hyperbola.counts.boundary
        );
    }

    let t1 = Instant::now();
    let mut boundary = paving.ellipse_boundary.clone();
    boundary.extend_from_slice(&paving.hyperbola_boundary);
    let region = bx2(REGION);
    let greedy = alg_c(&boundary, &bx2(GUESS), &region, PAVE_EPS, ALG_C_MAX_ITER);
    let t_greedy = t1.elapsed().as_secs_f64();
    if verbose {
        println!("Alg. C from the guess box {}:", bx2(GUESS));
        for (i, g) in greedy.guesses.iter().enumerate() {
            println!("  guess box {i}: {g}");
        }
        println!(
            "  centre ({:.6}, {:.6}), radius r_f = {:.6} ({} guess boxes)",
            greedy.center[0],
            greedy.center[1],
            greedy.radius,
            greedy.guesses.len()
        );
    }

    let t2 = Instant::now();
    let mut prob = Fig2Problem::new(tol, SEED_ELLIPSE, SEED_HYPERBOLA);
    let certified = maximize(&mut prob, &region, tol, MAX_BOXES);
    let t_cert = t2.elapsed().as_secs_f64();
    let s = prob.prover.stats;
    if verbose {
        match &certified.center {
            Some(c) => println!(
                "certified: r* in [{:.12}, {:.12}] (width {:.2e}), centre ({:.10}, {:.10}), converged {}",
                certified.lo,
                certified.hi,
                certified.hi - certified.lo,
                c[0],
                c[1],
                certified.converged
            ),
            None => println!("certified: no centre proved"),
        }
        println!(
            "  {} centre boxes, {} proved bad points, {} disc proofs ({} succeeded, {} sub-boxes)",
            certified.boxes,
            prob.witnesses.len(),
            s.proofs,
            s.proved,
            s.boxes
        );
        println!("times: paving {t_pave:.3} s, Alg. C {t_greedy:.3} s, certified {t_cert:.3} s");
    }
    Fig2 {
        witnesses: prob.witnesses.len(),
        proofs: s,
        paving,
        greedy,
        certified,
        times: [t_pave, t_greedy, t_cert],
    }
}

/// Reference values (data/reference/fig2.json).
pub const REF_R_STAR: f64 = 1.645_814_270_551_083_6;
pub const REF_CENTER: [f64; 2] = [0.841_845_955_712_561, -0.841_845_955_712_561];

/// Smallest `tol` accepted on the command line (below, the disc proofs run out of budget).
const MIN_TOL: f64 = 1e-7;

fn main() {
    let tol: f64 = std::env::args()
        .nth(1)
        .map_or(MIN_TOL, |s| s.parse().expect("tol: a number"));
    if tol.is_nan() || tol < MIN_TOL || tol.is_infinite() {
        eprintln!("tol must be a finite number ≥ 1e-7 (below, the disc proofs run out of budget)");
        std::process::exit(2);
    }
    let r = run(tol, true);
    println!(
        "reference (independent, data/reference/fig2.json): r* = {REF_R_STAR:.12}, centre ({:.10}, {:.10})",
        REF_CENTER[0], REF_CENTER[1]
    );
    let m = &r.certified;
    println!(
        "reference r* inside the certified bracket: {}; Alg. C radius {:.6} ≤ certified r_hi: {}",
        m.lo <= REF_R_STAR && REF_R_STAR <= m.hi,
        r.greedy.radius,
        r.greedy.radius <= m.hi
    );
}
