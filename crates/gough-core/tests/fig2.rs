//! The 2D Fig. 2 problem of examples/fig2.rs (ellipse workspace, hyperbola x·y = 1 as the
//! singular curve) against the independent reference of data/reference/fig2.json.

#[path = "../examples/fig2.rs"]
mod fig2;

use fig2::{
    bx2, ellipse_at, ellipse_f64, hyperbola_f64, Fig2, Fig2Problem, PAVE_EPS, REF_CENTER,
    REF_R_STAR, REGION,
};
use gough_core::ball::BallProblem;
use gough_core::IntervalBox;
use gough_test_support::Rng;
use serde_json::Value;
use std::sync::OnceLock;

const TOL: f64 = 1e-6;
/// Accuracy of the reference r* (a 50-digit Newton solve; stated error < 1e-20).
const REF_ACC: f64 = 1e-9;

fn reference() -> &'static Value {
    static R: OnceLock<Value> = OnceLock::new();
    R.get_or_init(|| gough_test_support::reference("fig2.json"))
}

fn result() -> &'static Fig2 {
    static R: OnceLock<Fig2> = OnceLock::new();
    R.get_or_init(|| fig2::run(TOL, false))
}

fn pt(v: &Value) -> [f64; 2] {
    let a = v.as_array().expect("point");
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap()]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Dense f64 samples of ∂E and of H (both branches, |x| ≤ 12): an independent, slightly
/// pessimistic (too large) estimate of the distances to the curves.
fn curve_samples() -> &'static Vec<[f64; 2]> {
    static S: OnceLock<Vec<[f64; 2]>> = OnceLock::new();
    S.get_or_init(|| {
        let mut v = Vec::new();
        let n = 200_000;
        for k in 0..n {
            v.push(ellipse_at(std::f64::consts::TAU * k as f64 / n as f64));
        }
        for k in 0..=n {
            // Arc-length-like parameter: x = tan(a) for a ∈ (0, π/2).
            let a = 1e-3 + (std::f64::consts::FRAC_PI_2 - 2e-3) * k as f64 / n as f64;
            let x = a.tan().min(1e3);
            for s in [1.0, -1.0] {
                v.push([s * x, s / x]);
            }
        }
        v
    })
}

fn sampled_r(c: [f64; 2]) -> f64 {
    if ellipse_f64(c) > 1.0 {
        return -1.0;
    }
    curve_samples()
        .iter()
        .map(|q| dist(c, *q))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn reference_file_matches_the_constants() {
    let r = reference();
    let rs: f64 = r["r_star"].as_f64().unwrap();
    assert!((rs - REF_R_STAR).abs() < 1e-15);
    let c = pt(&r["center"]);
    assert!(dist(c, REF_CENTER) < 1e-15);
    // The reference r* agrees with the dense-sampling estimate of r at the reference centre.
    assert!((sampled_r(c) - rs).abs() < 1e-6, "{}", sampled_r(c));
}

#[test]
fn certified_bracket_contains_the_reference() {
    let m = &result().certified;
    assert!(m.converged, "{m:?}");
    assert!(
        m.lo <= REF_R_STAR + REF_ACC && REF_R_STAR - REF_ACC <= m.hi,
        "reference r* {REF_R_STAR} outside [{}, {}]",
        m.lo,
        m.hi
    );
    assert!(m.hi - m.lo <= TOL, "bracket width {}", m.hi - m.lo);
    let c = m.center.as_ref().expect("a centre");
    let c = [c[0], c[1]];
    assert!(bx2(REGION).contains_point(&c));
    let e = dist(c, REF_CENTER);
    assert!(
        e <= 1e-3,
        "centre {c:?} is {e} from the reference {REF_CENTER:?}"
    );
}

#[test]
fn certified_disc_is_admissible_by_sampling() {
    let m = &result().certified;
    let c = m.center.as_ref().unwrap();
    let c = [c[0], c[1]];
    let r = m.lo;
    let s0 = hyperbola_f64(c).signum();
    assert!(ellipse_f64(c) < 1.0 && s0 != 0.0);
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let check = |p: [f64; 2]| {
        assert!(
            ellipse_f64(p) <= 1.0 + 1e-14,
            "{p:?} of B({c:?}, {r}) outside E"
        );
        let g = hyperbola_f64(p);
        assert!(g.signum() == s0 && g != 0.0, "{p:?}: x·y − 1 = {g}");
    };
    for _ in 0..5000 {
        let (a, u) = (rng.range(0.0, std::f64::consts::TAU), rng.unit());
        let rr = r * u.sqrt();
        check([c[0] + rr * a.cos(), c[1] + rr * a.sin()]);
    }
    for k in 0..5000 {
        let a = std::f64::consts::TAU * k as f64 / 5000.0;
        check([c[0] + r * a.cos(), c[1] + r * a.sin()]);
    }
    // The reference touching points: the hyperbola ones are zeros of x·y − 1 (up to the
    // rounding of the stored doubles), so the certified disc cannot reach them; all three are
    // at distance ≈ r* from the certified centre.
    for tp in reference()["touching_points"].as_array().unwrap() {
        let q = pt(&tp["point"]);
        let d = dist(c, q);
        assert!(d >= r - 1e-12, "{}: {q:?} at {d} < {r}", tp["curve"]);
        assert!(d <= m.hi + 1e-3, "{}: {q:?} at {d}", tp["curve"]);
    }
}

#[test]
fn greedy_alg_c_recentres_and_stays_below() {
    let f = result();
    let g = &f.greedy;
    let m = &f.certified;
    // Alg. C moved the guess box at least once (the first Alg. B centre was near its edge).
    assert!(g.guesses.len() >= 2, "{:?}", g.guesses);
    let c = [g.center[0], g.center[1]];
    assert!(ellipse_f64(c) < 1.0, "{c:?}");
    assert!(g.radius > 0.0);
    assert!(
        g.radius <= m.hi,
        "Alg. C radius {} above the certified {}",
        g.radius,
        m.hi
    );
    // It is a distance to boundary boxes: the disc misses all of them (so, its centre being in
    // E, it lies in E and misses H). Below the optimum by a few eps here (0.07 = 3.5 eps).
    let boundary = f
        .paving
        .ellipse_boundary
        .iter()
        .chain(&f.paving.hyperbola_boundary);
    let cb = IntervalBox::from_bounds(&[(c[0], c[0]), (c[1], c[1])]).unwrap();
    for b in boundary {
        assert!(gough_core::ball::dist_range(&cb, b).inf() >= g.radius);
    }
    assert!(
        g.radius >= m.lo - 5.0 * PAVE_EPS,
        "{} vs {}",
        g.radius,
        m.lo
    );
    assert!(sampled_r(c) >= g.radius - 1e-9);
}

#[test]
fn alg_a_paving_covers_the_curves() {
    let p = &result().paving;
    let area = std::f64::consts::PI * 4.0 * 2.5;
    let (lo, hi) = p.ellipse.volume_bracket();
    assert!(lo <= area && area <= hi, "[{lo}, {hi}] vs {area}");
    assert!(p.ellipse.converged && p.hyperbola.converged);
    for b in p.ellipse_boundary.iter().chain(&p.hyperbola_boundary) {
        assert!(b.max_width() <= PAVE_EPS);
    }
    // Every reference touching point is in (or within rounding of) a boundary box of its curve.
    let near = |set: &[IntervalBox], q: [f64; 2]| {
        let qb = IntervalBox::from_bounds(&[(q[0], q[0]), (q[1], q[1])]).unwrap();
        set.iter()
            .any(|b| gough_core::ball::dist_range(&qb, b).inf() <= 1e-12)
    };
    for tp in reference()["touching_points"].as_array().unwrap() {
        let q = pt(&tp["point"]);
        let set = if tp["curve"] == "ellipse" {
            &p.ellipse_boundary
        } else {
            &p.hyperbola_boundary
        };
        assert!(near(set, q), "{}: {q:?} not covered", tp["curve"]);
    }
    // Dense points of both curves inside the domain are covered too.
    let mut rng = Rng(99);
    for _ in 0..2000 {
        let e = ellipse_at(rng.range(0.0, std::f64::consts::TAU));
        assert!(near(&p.ellipse_boundary, e), "{e:?}");
        let x = rng.range(0.2, 7.4) * if rng.unit() < 0.5 { 1.0 } else { -1.0 };
        let h = [x, 1.0 / x];
        if p.domain.contains_point(&h) {
            assert!(near(&p.hyperbola_boundary, h), "{h:?}");
        }
    }
}

/// The problem's bounds against the dense-sampling estimate of r (which is ≥ the true r by at
/// most the sampling error, ~1e-9 here): upper bounds over boxes are never below it, proved
/// lower bounds at points never above it.
#[test]
fn ball_problem_bounds_are_consistent_with_sampling() {
    let mut prob = Fig2Problem::new(TOL, 2000, 2400);
    let mut rng = Rng(7);
    let (mut proved, mut tried) = (0, 0);
    for _ in 0..100 {
        let c = [rng.range(-3.0, 4.0), rng.range(-2.3, 2.3)];
        if ellipse_f64(c) > 0.95 {
            continue;
        }
        let h = rng.range(1e-4, 0.3);
        let b = bx2([(c[0] - h, c[0] + h), (c[1] - h, c[1] + h)]);
        let e = prob.enclose(&b);
        for k in 0..9 {
            let q = [c[0] - h + h * (k % 3) as f64, c[1] - h + h * (k / 3) as f64];
            assert!(e.sup() >= sampled_r(q) - 1e-6, "box {b}: {e:?} vs r({q:?})");
            assert!(e.inf() <= sampled_r(q) + 1e-12);
        }
        let pb = bx2([(c[0], c[0]), (c[1], c[1])]);
        let ep = prob.enclose_point(&pb, 0.0);
        let rs = sampled_r(c);
        tried += 1;
        assert!(ep.sup() >= rs - 1e-6, "{c:?}: {ep:?} vs {rs}");
        assert!(ep.inf() <= rs + 1e-12, "{c:?}: proved {ep:?} but r ≈ {rs}");
        if ep.inf() >= 0.0 {
            proved += 1;
            assert!(ep.sup() - ep.inf() <= 1e-5, "{c:?}: {ep:?}");
        }
    }
    assert!(
        tried > 40 && proved * 10 >= tried * 9,
        "{proved} of {tried} proved"
    );
}
