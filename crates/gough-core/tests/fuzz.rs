//! Fuzz suite of the interval core, run as ordinary tests on stable Rust (proptest).
//!
//! The promise checked: no input makes these calls panic; every call returns a clear error or a
//! result whose certified claims hold. Covered: `IntervalBox::from_bounds` with hostile bounds
//! (NaN, ±∞, ±0, subnormals, ±f64::MAX, inverted edges, dimensions 0 to 8); `bisect`,
//! `difference`, `intersection`, `hull` and `volume` on boxes with huge, tiny, degenerate and
//! subnormal edges (set identities and volume sums within rounding); `pave` with hostile eps,
//! regions and budgets on a ball separator (errors for bad options, counts and the volume
//! bracket consistent, sampled points agree with the Inner and Outer claims); and
//! `ball::maximize_with` on a disc problem with random tolerances, budgets and caps.
//!
//! Case counts: `GOUGH_FUZZ_CASES` (default 1024) sets the number of cases of the cheap
//! properties; the pavings and searches run a quarter of it. The default keeps this file at a
//! few seconds in release mode. A longer run:
//!
//! ```sh
//! GOUGH_FUZZ_CASES=100000 cargo test --release -p gough-core --test fuzz
//! ```
//!
//! Failures are recorded by proptest under `proptest-regressions/` (checked in) and replayed
//! first on every run. See `docs/fuzzing.md`.

use gough_core::ball::{dist_range, maximize_with, BallProblem, SearchOptions};
use gough_core::{
    pave, point, BoxError, Collect, Interval, IntervalBox, Order, PaveError, PaveOptions, SepShell,
    Status, MAX_DIM,
};
use gough_test_support::fuzz_config;
use proptest::prelude::*;
use std::time::Duration;

/// Special values that break naive code.
const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    f64::MIN,
    1e308,
    -1e308,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    f64::EPSILON,
];

/// Any f64, special values included (NaN and ±∞ too).
fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => proptest::sample::select(SPECIAL.to_vec()),
        3 => any::<f64>(),
        2 => -1e3..1e3f64,
        1 => (-1.0..1.0f64, -320i32..308).prop_map(|(m, e)| m * 10f64.powi(e)),
    ]
}

/// A finite f64 of any magnitude, subnormals and ±f64::MAX included.
fn finite_f64() -> impl Strategy<Value = f64> {
    hostile_f64().prop_filter("finite", |v| v.is_finite())
}

/// A finite edge `lo ≤ hi`: degenerate, one ulp, tiny, ordinary, huge.
fn edge() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        3 => (finite_f64(), finite_f64()).prop_map(|(a, b)| (a.min(b), a.max(b))),
        2 => (-1e3..1e3f64, 0.0..1e3f64).prop_map(|(a, w)| (a, a + w)),
        1 => finite_f64().prop_map(|a| (a, a)),
        1 => finite_f64().prop_map(|a| (a, a.next_up().min(f64::MAX).max(a))),
        1 => (-1e3..1e3f64, -320i32..0).prop_map(|(a, e)| (a, a + 10f64.powi(e))),
    ]
}

fn arb_box() -> impl Strategy<Value = IntervalBox> {
    (1..=MAX_DIM)
        .prop_flat_map(|n| proptest::collection::vec(edge(), n))
        .prop_map(|b| IntervalBox::from_bounds(&b).unwrap())
}

/// Two boxes of the same dimension, the second often overlapping the first.
fn arb_pair() -> impl Strategy<Value = (IntervalBox, IntervalBox)> {
    (1..=MAX_DIM)
        .prop_flat_map(|n| {
            (
                proptest::collection::vec(edge(), n),
                proptest::collection::vec(edge(), n),
                proptest::collection::vec((0.0..=1.0f64, 0.0..=1.0f64), n),
                any::<bool>(),
            )
        })
        .prop_map(|(a, b, t, near)| {
            let b = if near {
                // A sub-box of a's hull stretched a little: overlaps are the interesting case.
                a.iter()
                    .zip(&t)
                    .map(|(&(lo, hi), &(s, u))| {
                        let (s, u) = (s.min(u), s.max(u));
                        let w = hi - lo;
                        let f = |r: f64| {
                            let v = lo + (r * 1.2 - 0.1) * w;
                            if v.is_finite() {
                                v
                            } else {
                                lo
                            }
                        };
                        (f(s), f(u).max(f(s)))
                    })
                    .collect()
            } else {
                b
            };
            (
                IntervalBox::from_bounds(&a).unwrap(),
                IntervalBox::from_bounds(&b).unwrap(),
            )
        })
}

/// A point of the box at relative position `t ∈ [0, 1]` per edge (clamped to the box).
fn at(b: &IntervalBox, t: &[f64]) -> Vec<f64> {
    b.edges()
        .iter()
        .zip(t.iter().cycle())
        .map(|(e, &s)| {
            let v = e.inf() + s * (e.sup() - e.inf());
            let v = if v.is_finite() {
                v
            } else {
                // Width overflowed: go through halves.
                e.inf() * (1.0 - s) + e.sup() * s
            };
            v.clamp(e.inf(), e.sup())
        })
        .collect()
}

/// Do two sums of volume enclosures agree (they enclose the same exact number)?
fn same_volume(a: Interval, b: Interval) -> bool {
    !a.intersection(b).is_empty()
}

proptest! {
    #![proptest_config(fuzz_config(1))]

    #[test]
    fn from_bounds_accepts_exactly_finite_ordered_edges(
        b in proptest::collection::vec((hostile_f64(), hostile_f64()), 0..=8)
    ) {
        let r = IntervalBox::from_bounds(&b);
        let ok_dim = (1..=MAX_DIM).contains(&b.len());
        let bad_edge = b
            .iter()
            .position(|&(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo <= hi));
        match r {
            Ok(x) => {
                prop_assert!(ok_dim && bad_edge.is_none());
                prop_assert_eq!(x.dim(), b.len());
                prop_assert!(!x.is_empty());
                for (e, &(lo, hi)) in x.edges().iter().zip(&b) {
                    prop_assert!(e.inf() == lo && e.sup() == hi);
                }
                let v = x.volume();
                prop_assert!(v.inf() >= 0.0 && !v.is_empty());
                prop_assert!(x.max_width() >= 0.0);
                let m = x.midpoint();
                prop_assert!(x.contains_point(&m), "midpoint {:?} of {}", m, x);
            }
            Err(BoxError::Dimension(n)) => prop_assert!(!ok_dim && n == b.len()),
            Err(BoxError::Edge { index, .. }) => {
                prop_assert!(ok_dim && bad_edge == Some(index));
            }
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    #[test]
    fn bisect_halves_tile_the_box(b in arb_box()) {
        let (l, r) = b.bisect();
        prop_assert!(l.subset(&b) && r.subset(&b), "{} -> {} | {}", b, l, r);
        prop_assert_eq!(l.hull(&r), b);
        prop_assert!(!l.is_empty() && !r.is_empty());
        // The halves share at most the cut plane, and their volumes add up.
        let i = l.intersection(&r);
        prop_assert!(i.edges().iter().any(|e| e.wid() == 0.0));
        prop_assert!(same_volume(l.volume() + r.volume(), b.volume()),
            "{:?} + {:?} vs {:?}", l.volume(), r.volume(), b.volume());
        prop_assert!(l.max_width() <= b.max_width() && r.max_width() <= b.max_width());
    }

    #[test]
    fn difference_and_intersection_tile_the_box(
        pair in arb_pair(),
        t in proptest::collection::vec(0.0..=1.0f64, 1..=MAX_DIM),
    ) {
        let (a, b) = pair;
        let pieces = a.difference(&b);
        let inter = a.intersection(&b);
        prop_assert!(pieces.len() <= 2 * a.dim());
        let mut total = inter.volume();
        for q in &pieces {
            prop_assert!(!q.is_empty() && q.subset(&a), "piece {} of {} \\ {}", q, a, b);
            // Interiors avoid b.
            let qi = q.intersection(&b);
            prop_assert!(qi.is_empty() || qi.edges().iter().any(|e| e.wid() == 0.0));
            total += q.volume();
        }
        for (k, q) in pieces.iter().enumerate() {
            for r in &pieces[k + 1..] {
                let m = q.intersection(r);
                prop_assert!(m.is_empty() || m.edges().iter().any(|e| e.wid() == 0.0));
            }
        }
        prop_assert!(same_volume(total, a.volume()), "{:?} vs {:?}", total, a.volume());
        // Every sampled point of a is in b or in a piece.
        let p = at(&a, &t);
        prop_assert!(a.contains_point(&p));
        prop_assert!(b.contains_point(&p) || pieces.iter().any(|q| q.contains_point(&p)));
        prop_assert_eq!(inter.contains_point(&p), b.contains_point(&p));
        let h = a.hull(&b);
        prop_assert!(a.subset(&h) && b.subset(&h));
        prop_assert!(h.volume().sup() >= a.volume().inf());
        prop_assert!(a.difference(&h).is_empty());
        let e = IntervalBox::empty(a.dim());
        prop_assert_eq!(a.difference(&e).len(), 1);
        prop_assert!(e.difference(&a).is_empty());
    }
}

/// The ball `|x − c| ≤ r` (3-D) as a separator, and its exact membership in f64 with slack.
struct Ball {
    c: [f64; 3],
    r: f64,
}

impl Ball {
    fn sep(&self) -> SepShell {
        SepShell::new([0, 1, 2], self.c.map(point), 0.0, self.r)
    }
    /// `Some(true)`: surely inside, `Some(false)`: surely outside, `None`: too close to call.
    fn classify(&self, p: &[f64]) -> Option<bool> {
        let d =
            ((p[0] - self.c[0]).powi(2) + (p[1] - self.c[1]).powi(2) + (p[2] - self.c[2]).powi(2))
                .sqrt();
        let slack = 1e-9 * (1.0 + self.r + p.iter().map(|v| v.abs()).fold(0.0, f64::max));
        if !d.is_finite() {
            return None;
        }
        if d < self.r - slack {
            Some(true)
        } else if d > self.r + slack {
            Some(false)
        } else {
            None
        }
    }
}

fn arb_eps() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => hostile_f64(),
        4 => (-8i32..12).prop_map(|e| 2f64.powi(e)),
    ]
}

proptest! {
    #![proptest_config(fuzz_config(4))]

    #[test]
    fn pave_counts_volumes_and_claims_are_consistent(
        c in proptest::array::uniform3(-10.0..10.0f64),
        r in prop_oneof![Just(0.0), 1e-6..20.0f64],
        region in proptest::collection::vec(edge(), 3),
        eps in arb_eps(),
        max_boxes in prop_oneof![Just(None), (0u64..5000).prop_map(Some)],
        dfs in any::<bool>(),
        timed in any::<bool>(),
        t in proptest::collection::vec(0.0..=1.0f64, 3),
        split_levels in 0u32..6,
    ) {
        let ball = Ball { c, r };
        let x0 = IntervalBox::from_bounds(&region).unwrap();
        let opts = PaveOptions {
            eps,
            order: if dfs { Order::DepthFirst } else { Order::BreadthFirst },
            max_boxes,
            time_budget: timed.then(|| Duration::from_millis(200)),
            threads: 1,
            runner: None,
            split_levels,
        };
        // Without a box budget, keep the run short: at most 2^12 splits per edge.
        let width = x0.max_width();
        prop_assume!(max_boxes.is_some() || !(width / eps > 4096.0));
        let mut out = Collect::default();
        match pave(&x0, &ball.sep(), &opts, &mut out) {
            Err(PaveError::Eps(e)) => prop_assert!(!(eps.is_finite() && eps > 0.0) && e.to_bits() == eps.to_bits()),
            Err(PaveError::EpsTooSmall { .. }) => prop_assert!(!((width / eps).log2() <= 60.0)),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
            Ok(s) => {
                prop_assert!(eps.is_finite() && eps > 0.0);
                let n = |k: Status| out.boxes.iter().filter(|b| b.1 == k).count() as u64;
                prop_assert_eq!(s.counts.inner, n(Status::Inner));
                prop_assert_eq!(s.counts.outer, n(Status::Outer));
                prop_assert_eq!(s.counts.boundary, n(Status::Boundary));
                prop_assert_eq!(s.counts.pending, n(Status::Pending));
                prop_assert_eq!(s.converged, s.counts.pending == 0);
                if let (Some(m), false) = (max_boxes, timed) {
                    // The budget is checked between chunks of 2048 boxes.
                    // The budget is checked between chunks: one chunk of 2048 boxes may add up
                    // to six boxes each (four pieces and two halves).
                    prop_assert!(s.counts.total() <= m.max(1) + 6 * 2048,
                        "{} boxes for a budget of {}", s.counts.total(), m);
                }
                let (lo, hi) = s.volume_bracket();
                prop_assert!(lo <= hi, "volume bracket [{lo}, {hi}]");
                prop_assert!(lo >= 0.0);
                // The Inner volume never exceeds the ball's; inner+boundary+pending never falls
                // below the volume of the ball inside the region, bounded by the smaller of both.
                let ball_vol = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
                prop_assert!(lo <= ball_vol * (1.0 + 1e-12) + 1e-300, "inner {lo} > ball {ball_vol}");
                if x0.contains_point(&[c[0] - r, c[1] - r, c[2] - r])
                    && x0.contains_point(&[c[0] + r, c[1] + r, c[2] + r]) {
                    prop_assert!(hi >= ball_vol * (1.0 - 1e-12), "cover {hi} < ball {ball_vol}");
                }
                let sum = out.boxes.iter().fold(point(0.0), |v, b| v + b.0.volume());
                prop_assert!(same_volume(sum, x0.volume()) || !x0.volume().sup().is_finite(),
                    "boxes {:?} vs region {:?}", sum, x0.volume());
                for (b, st, _) in &out.boxes {
                    prop_assert!(b.subset(&x0), "{} not in {}", b, x0);
                    if *st == Status::Boundary {
                        // No wider than eps, or too narrow to bisect (the convention).
                        let e = b.get(b.largest_edge());
                        let m = e.mid();
                        prop_assert!(b.max_width() <= eps || !(e.inf() < m && m < e.sup()), "boundary {}", b);
                    }
                    let p = at(b, &t);
                    match (st, ball.classify(&p)) {
                        (Status::Inner, Some(false)) => prop_assert!(false, "outside point {:?} in inner {}", p, b),
                        (Status::Outer, Some(true)) => {
                            // An Outer piece may share a face with the ball: only interior points count.
                            let interior = b.edges().iter().zip(&p).all(|(e, &v)| e.inf() < v && v < e.sup());
                            prop_assert!(!interior, "inside point {:?} in outer {}", p, b);
                        }
                        _ => {}
                    }
                }
            }
        }
    }
}

/// `r(c) = R − |c − c0|`: the largest disc around `c` inside the disc `(c0, R)`.
struct InDisc {
    c0: IntervalBox,
    big_r: f64,
}

impl BallProblem for InDisc {
    fn enclose(&mut self, centres: &IntervalBox) -> Interval {
        point(self.big_r) - dist_range(centres, &self.c0)
    }
}

proptest! {
    #![proptest_config(fuzz_config(4))]

    #[test]
    fn maximize_brackets_the_optimum_under_any_budget(
        c0 in proptest::array::uniform2(-5.0..5.0f64),
        big_r in prop_oneof![Just(0.0), 1e-9..10.0f64, Just(1e300)],
        region in proptest::collection::vec(edge(), 2),
        tol in prop_oneof![hostile_f64(), (1e-12..1.0f64)],
        max_boxes in prop_oneof![0u64..4, 0u64..3000],
        cap in prop_oneof![Just(f64::INFINITY), hostile_f64()],
        timed in any::<bool>(),
    ) {
        let region = IntervalBox::from_bounds(&region).unwrap();
        let mut p = InDisc {
            c0: IntervalBox::from_bounds(&[(c0[0], c0[0]), (c0[1], c0[1])]).unwrap(),
            big_r,
        };
        let opts = SearchOptions {
            time_limit: timed.then(|| Duration::from_millis(50)),
            cap,
            ..SearchOptions::new(tol, max_boxes)
        };
        let m = maximize_with(&mut p, &region, &opts);
        // The exact optimum: R − dist(c0, region).
        let d = dist_range(&p.c0, &region);
        let opt = point(big_r) - d;
        prop_assert!(!(m.lo > m.hi), "bracket [{}, {}]", m.lo, m.hi);
        match &m.center {
            Some(c) => {
                prop_assert!(m.lo >= 0.0 && m.lo.is_finite());
                prop_assert!(region.contains_point(c), "centre {:?} outside {}", c, region);
                // r(centre) ≥ lo, checked in f64 with slack.
                let rc = big_r - (c[0] - c0[0]).hypot(c[1] - c0[1]);
                prop_assert!(rc >= m.lo - 1e-9 * (1.0 + big_r.abs()), "r(centre) {rc} < lo {}", m.lo);
                prop_assert!(m.lo <= opt.sup());
            }
            None => prop_assert_eq!(m.lo, f64::NEG_INFINITY),
        }
        // hi bounds the optimum, unless the optimum is negative (no admissible centre) or the
        // caller's cap is below it (the cap is a promise of the caller).
        if opt.inf() >= 0.0 && !(cap < opt.sup()) {
            prop_assert!(m.hi >= opt.inf() * (1.0 - 1e-12), "hi {} < optimum {:?}", m.hi, opt);
        }
        prop_assert!(m.boxes >= 1);
        if m.converged {
            prop_assert!(!m.stopped);
        }
    }
}

/// Regression: `dist_range` panicked when a distance overflowed to +∞ (`point(+∞)` is not an
/// interval). Found by `maximize_brackets_the_optimum_under_any_budget`.
#[test]
fn dist_range_overflow() {
    let a =
        IntervalBox::from_bounds(&[(0.0, 0.0), (0.036975251980115, 0.036975251980115)]).unwrap();
    let b = IntervalBox::from_bounds(&[(0.0, 0.0), (-f64::MAX, 0.0)]).unwrap();
    let d = dist_range(&a, &b);
    assert!(d.inf() <= 0.036975251980115 && d.sup() == f64::INFINITY);
}

/// Regression: a box a few ulps wide with an eps that passes the 2⁻⁶⁰ floor never converged.
/// Once an edge is one ulp wide its midpoint is one of its ends, so bisection returned a
/// degenerate half and a copy of the box, forever (over a million Boundary boxes in 2 s from a
/// cube 4 ulps wide). Such a box is now Boundary.
#[test]
fn pave_ulp_wide_box_converges() {
    let u = 4.0 * f64::EPSILON;
    let x0 = IntervalBox::from_bounds(&[(1.0, 1.0 + u), (1.0, 1.0 + u), (1.0, 1.0 + u)]).unwrap();
    let ball = Ball {
        c: [0.7, 1.0, 1.0],
        r: 0.3,
    };
    let opts = PaveOptions {
        eps: 1e-30,
        max_boxes: None,
        time_budget: Some(Duration::from_secs(2)),
        threads: 1,
        order: Order::BreadthFirst,
        runner: None,
        split_levels: 1,
    };
    let s = pave(&x0, &ball.sep(), &opts, &mut gough_core::Discard).unwrap();
    assert!(s.converged, "{:?} after {:?}", s.counts, s.elapsed);
}
