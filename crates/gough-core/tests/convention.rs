//! The inner/outer convention of the crate docs, checked once against sets whose membership
//! and measure are known exactly:
//! - Inner boxes lie in S (every sampled point satisfies the exact predicate);
//! - the interior of an Outer box misses S (test-produced Outer boxes miss it outright);
//! - Inner ∪ Boundary ∪ Pending covers S ∩ x0;
//! - the volume bracket of the summary contains the exact measure of S ∩ x0;
//! - the summary counts and volumes match what the sink received.

use gough_core::{
    iv, pave, point, Collect, Contractor, CtcSqDist, Interval, IntervalBox, Order, PaveOptions,
    PaveSummary, SepFromCtc, SepFromTest, SepShell, Separator, Status, Test, Verdict,
};
use gough_test_support::Rng;
use std::f64::consts::PI;

/// A random point of the box (closed box when `interior` is false; strictly inside each edge
/// of positive width otherwise).
fn point_in(b: &IntervalBox, rng: &mut Rng, interior: bool) -> Vec<f64> {
    b.edges()
        .iter()
        .map(|e| {
            let (lo, hi) = (e.inf(), e.sup());
            let t = if interior {
                rng.open_unit()
            } else {
                rng.unit()
            };
            let v = lo + (hi - lo) * t;
            v.clamp(lo, hi)
        })
        .collect()
}

/// Exact description of a set `{ x : r0² ≤ Σ_k (x_{d_k} − c_k)² ≤ r1² }` for sampling.
#[derive(Clone, Debug)]
struct Shell {
    dims: Vec<usize>,
    center: Vec<f64>,
    r0: f64,
    r1: f64,
}

/// Relative slack on the squared distance: f64 evaluation of the predicate is only trusted
/// when the point is farther than this from the boundary spheres.
const MARGIN: f64 = 1e-12;

impl Shell {
    fn d2(&self, p: &[f64]) -> f64 {
        self.dims
            .iter()
            .zip(&self.center)
            .map(|(&k, &c)| (p[k] - c) * (p[k] - c))
            .sum()
    }
    /// Point in S, allowing a rounding margin (used for points that must be in S).
    fn contains_loose(&self, p: &[f64]) -> bool {
        let d2 = self.d2(p);
        d2 >= self.r0 * self.r0 * (1.0 - MARGIN) - MARGIN
            && d2 <= self.r1 * self.r1 * (1.0 + MARGIN) + MARGIN
    }
    /// Point clearly in S (used to pick points that any cover of S must contain).
    fn contains_strict(&self, p: &[f64]) -> bool {
        let d2 = self.d2(p);
        d2 > self.r0 * self.r0 * (1.0 + MARGIN) + MARGIN
            && d2 < self.r1 * self.r1 * (1.0 - MARGIN) - MARGIN
    }
    fn sq_ranges(&self) -> (f64, f64) {
        (self.r0 * self.r0, self.r1 * self.r1)
    }
    /// Contractor of S.
    fn ctc(&self) -> CtcSqDist {
        let (a, b) = self.sq_ranges();
        CtcSqDist {
            dims: self.dims.clone(),
            center: self.center.iter().map(|&c| point(c)).collect(),
            ranges: vec![point(a).convex_hull(point(b))],
        }
    }
    /// Contractor of the (closure of the) complement of S.
    fn ctc_complement(&self) -> CtcSqDist {
        let (a, b) = self.sq_ranges();
        let mut ranges = vec![iv(b, f64::INFINITY)];
        if a > 0.0 {
            ranges.insert(0, iv(0.0, a));
        }
        CtcSqDist {
            dims: self.dims.clone(),
            center: self.center.iter().map(|&c| point(c)).collect(),
            ranges,
        }
    }
    fn sep(&self) -> SepFromCtc<CtcSqDist, CtcSqDist> {
        SepFromCtc {
            ctc_in: self.ctc_complement(),
            ctc_out: self.ctc(),
        }
    }
}

/// An inclusion test for the same kind of set, written directly with inari intervals.
struct ShellTest(Shell);
impl Test for ShellTest {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let s = &self.0;
        let mut d2 = point(0.0);
        for (&k, &c) in s.dims.iter().zip(&s.center) {
            d2 += (x.get(k) - point(c)).sqr();
        }
        let r = point(s.r0).sqr().convex_hull(point(s.r1).sqr());
        if d2.subset(r) {
            Verdict::Inner
        } else if d2.disjoint(r) {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

fn boxed(b: &[(f64, f64)]) -> IntervalBox {
    IntervalBox::from_bounds(b).unwrap()
}

fn run<S: Separator + ?Sized>(
    x0: &IntervalBox,
    sep: &S,
    eps: f64,
    max_boxes: Option<u64>,
) -> (PaveSummary, Collect) {
    let opts = PaveOptions {
        eps,
        order: Order::BreadthFirst,
        max_boxes,
        time_budget: None,
        threads: 2,
        runner: None,
        split_levels: 1,
    };
    let mut sink = Collect::default();
    let summary = pave(x0, sep, &opts, &mut sink).expect("paving runs");
    (summary, sink)
}

/// Counts and volumes of the summary agree with the boxes the sink received; every box is a
/// non-empty subset of x0; undecided boxes respect eps; all the boxes together tile x0.
fn check_bookkeeping(x0: &IntervalBox, s: &PaveSummary, c: &Collect, eps: f64) {
    let count = |st: Status| c.boxes.iter().filter(|(_, s, _)| *s == st).count() as u64;
    assert_eq!(count(Status::Inner), s.counts.inner);
    assert_eq!(count(Status::Outer), s.counts.outer);
    assert_eq!(count(Status::Boundary), s.counts.boundary);
    assert_eq!(count(Status::Pending), s.counts.pending);
    assert_eq!(c.boxes.len() as u64, s.counts.total());
    assert_eq!(s.converged, s.counts.pending == 0);
    let vol = |st: Status| {
        c.boxes
            .iter()
            .filter(|(_, s, _)| *s == st)
            .fold(point(0.0), |v, (b, _, _)| v + b.volume())
    };
    for (st, reported) in [
        (Status::Inner, s.volume_inner),
        (Status::Boundary, s.volume_boundary),
        (Status::Pending, s.volume_pending),
    ] {
        let mine = vol(st);
        // Both are enclosures of the same exact sum.
        assert!(
            !mine.intersection(reported).is_empty(),
            "{st:?}: sink volume {mine:?} vs summary {reported:?}"
        );
        assert!((mine.mid() - reported.mid()).abs() <= 1e-9 * (1.0 + mine.mid().abs()));
    }
    let (lo, hi) = s.volume_bracket();
    assert!(lo <= hi);
    assert!(lo <= s.volume_inner.mid() && hi >= s.volume_inner.mid());
    let mut total = point(0.0);
    for (b, st, _) in &c.boxes {
        assert!(!b.is_empty(), "empty output box");
        assert!(b.subset(x0), "{b} is not inside x0");
        if *st == Status::Boundary {
            assert!(
                b.max_width() <= eps,
                "boundary box {b} wider than eps {eps}"
            );
        }
        total += b.volume();
    }
    // The output boxes tile x0 (they only share faces), so their volumes add up to vol(x0).
    let v0 = x0.volume().mid();
    assert!(
        (total.mid() - v0).abs() <= 1e-9 * v0,
        "output volume {} vs initial box {}",
        total.mid(),
        v0
    );
}

/// Inner boxes ⊆ S and int(Outer) ∩ S = ∅ on random points; for test-produced Outer boxes the
/// closed box is checked.
fn check_classes(s: &Shell, c: &Collect, rng: &mut Rng, per_box: usize, outer_closed: bool) {
    let (mut n_in, mut n_out) = (0, 0);
    for (b, st, _) in &c.boxes {
        match st {
            Status::Inner => {
                for _ in 0..per_box {
                    let p = point_in(b, rng, false);
                    assert!(
                        s.contains_loose(&p),
                        "point {p:?} of Inner box {b} is not in S (d² = {})",
                        s.d2(&p)
                    );
                    n_in += 1;
                }
                // The corners too: they are the extreme points of the box.
                let corners = 1usize << b.dim();
                for m in 0..corners {
                    let p: Vec<f64> = b
                        .edges()
                        .iter()
                        .enumerate()
                        .map(|(k, e)| if m >> k & 1 == 1 { e.sup() } else { e.inf() })
                        .collect();
                    assert!(s.contains_loose(&p), "corner {p:?} of Inner box {b}");
                }
            }
            Status::Outer => {
                for _ in 0..per_box {
                    let p = point_in(b, rng, !outer_closed);
                    assert!(
                        !s.contains_strict(&p),
                        "point {p:?} of Outer box {b} is in S (d² = {})",
                        s.d2(&p)
                    );
                    n_out += 1;
                }
            }
            _ => {}
        }
    }
    assert!(n_in > 0 && n_out > 0, "both classes must be exercised");
}

/// Every sampled point of S ∩ x0 lies in an Inner, Boundary or Pending box.
fn check_cover(s: &Shell, x0: &IntervalBox, c: &Collect, rng: &mut Rng, samples: usize) {
    let keep: Vec<&IntervalBox> = c
        .boxes
        .iter()
        .filter(|(_, st, _)| *st != Status::Outer)
        .map(|(b, _, _)| b)
        .collect();
    let mut hits = 0;
    let mut tries = 0;
    while hits < samples {
        tries += 1;
        assert!(tries < 1000 * samples, "S ∩ x0 too small to sample");
        let p = point_in(x0, rng, false);
        if !s.contains_strict(&p) {
            continue;
        }
        hits += 1;
        assert!(
            keep.iter().any(|b| b.contains_point(&p)),
            "point {p:?} of S is in no Inner/Boundary/Pending box"
        );
    }
}

fn check_bracket(s: &PaveSummary, exact: f64, max_gap: f64) {
    let (lo, hi) = s.volume_bracket();
    assert!(
        lo <= exact && exact <= hi,
        "volume bracket [{lo}, {hi}] misses the exact value {exact}"
    );
    assert!(
        hi - lo <= max_gap,
        "bracket [{lo}, {hi}] is wider than {max_gap}"
    );
}

fn disc() -> Shell {
    Shell {
        dims: vec![0, 1],
        center: vec![0.3, -0.2],
        r0: 0.0,
        r1: 1.25,
    }
}

#[test]
fn disc_by_contractors() {
    let s = disc();
    let x0 = boxed(&[(-2.0, 2.0), (-2.0, 2.0)]);
    let eps = 0.02;
    let (sum, c) = run(&x0, &s.sep(), eps, None);
    assert!(sum.converged);
    assert!(sum.counts.inner > 0 && sum.counts.outer > 0 && sum.counts.boundary > 0);
    check_bookkeeping(&x0, &sum, &c, eps);
    let mut rng = Rng::new(1);
    check_classes(&s, &c, &mut rng, 4, false);
    check_cover(&s, &x0, &c, &mut rng, 20_000);
    // Boundary boxes sit along the circle: a strip of width about 2·√2·eps.
    let exact = PI * s.r1 * s.r1;
    check_bracket(&sum, exact, 2.0 * PI * s.r1 * 2.0 * 2f64.sqrt() * eps);
}

#[test]
fn disc_clipped_by_the_initial_box() {
    // x0 cuts the disc along the vertical line through its centre: S ∩ x0 is a half disc.
    let s = disc();
    let x0 = boxed(&[(0.3, 3.0), (-2.5, 2.0)]);
    let eps = 0.02;
    let (sum, c) = run(&x0, &s.sep(), eps, None);
    check_bookkeeping(&x0, &sum, &c, eps);
    let mut rng = Rng::new(2);
    check_classes(&s, &c, &mut rng, 4, false);
    check_cover(&s, &x0, &c, &mut rng, 10_000);
    check_bracket(
        &sum,
        PI * s.r1 * s.r1 / 2.0,
        PI * s.r1 * 2.0 * 2f64.sqrt() * eps + 0.01,
    );
}

#[test]
fn annulus_by_contractors_uses_the_chosen_coordinates() {
    // 3D boxes, the set only constrains coordinates 0 and 2: a cylinder over an annulus.
    let s = Shell {
        dims: vec![0, 2],
        center: vec![-0.5, 1.0],
        r0: 0.6,
        r1: 1.4,
    };
    let x0 = boxed(&[(-2.5, 1.5), (0.0, 0.5), (-1.0, 3.0)]);
    let eps = 0.05;
    let (sum, c) = run(&x0, &s.sep(), eps, None);
    check_bookkeeping(&x0, &sum, &c, eps);
    let mut rng = Rng::new(3);
    check_classes(&s, &c, &mut rng, 2, false);
    check_cover(&s, &x0, &c, &mut rng, 10_000);
    let exact = PI * (s.r1 * s.r1 - s.r0 * s.r0) * 0.5;
    check_bracket(
        &sum,
        exact,
        0.5 * 2.0 * PI * (s.r0 + s.r1) * 2.0 * 2f64.sqrt() * eps,
    );
    // Coordinate 1 is free: only bisection ever cuts it, so its bounds stay on the dyadic
    // grid of [0, 0.5] (here 0.5 / 16, the width reached at eps 0.05).
    for (b, _, _) in &c.boxes {
        for v in [b.get(1).inf(), b.get(1).sup()] {
            let k = v * 32.0;
            assert_eq!(k, k.round(), "{b}: coordinate 1 was contracted");
        }
    }
}

#[test]
fn spherical_shell_by_sep_shell() {
    let s = Shell {
        dims: vec![0, 1, 2],
        center: vec![0.25, -0.5, 1.0],
        r0: 1.0,
        r1: 2.0,
    };
    let sep = SepShell::new([0, 1, 2], [point(0.25), point(-0.5), point(1.0)], 1.0, 2.0);
    let x0 = boxed(&[(-2.0, 2.5), (-2.75, 1.75), (-1.25, 3.25)]);
    let eps = 0.15;
    let (sum, c) = run(&x0, &sep, eps, None);
    assert!(sum.converged);
    check_bookkeeping(&x0, &sum, &c, eps);
    let mut rng = Rng::new(4);
    check_classes(&s, &c, &mut rng, 2, false);
    check_cover(&s, &x0, &c, &mut rng, 10_000);
    let exact = 4.0 / 3.0 * PI * (s.r1.powi(3) - s.r0.powi(3));
    let surface = 4.0 * PI * (s.r0 * s.r0 + s.r1 * s.r1);
    check_bracket(&sum, exact, surface * 2.0 * 3f64.sqrt() * eps);
}

#[test]
fn sep_shell_and_contractor_separator_agree_on_membership() {
    // Same shell, two separators: the two pavings must not contradict each other.
    let s = Shell {
        dims: vec![0, 1, 2],
        center: vec![0.0, 0.0, 0.0],
        r0: 0.5,
        r1: 1.5,
    };
    let shell = SepShell::new([0, 1, 2], [point(0.0); 3], 0.5, 1.5);
    let x0 = boxed(&[(-2.0, 2.0), (-2.0, 2.0), (-2.0, 2.0)]);
    let eps = 0.2;
    let (_, a) = run(&x0, &shell, eps, None);
    let (_, b) = run(&x0, &s.sep(), eps, None);
    let mut rng = Rng::new(5);
    let strictly_in = |bx: &IntervalBox, p: &[f64]| {
        bx.edges()
            .iter()
            .zip(p)
            .all(|(e, &v)| e.inf() < v && v < e.sup())
    };
    // For each point: (covered, strictly inside an Inner box, strictly inside an Outer box).
    let classify = |c: &Collect, p: &[f64]| {
        let (mut cov, mut inn, mut out) = (false, false, false);
        for (bx, st, _) in &c.boxes {
            if bx.contains_point(p) {
                cov = true;
                if strictly_in(bx, p) {
                    inn |= *st == Status::Inner;
                    out |= *st == Status::Outer;
                }
            }
        }
        (cov, inn, out)
    };
    let mut decided = 0;
    for _ in 0..2_000 {
        let p = point_in(&x0, &mut rng, false);
        let (cov_a, in_a, out_a) = classify(&a, &p);
        let (cov_b, in_b, out_b) = classify(&b, &p);
        assert!(cov_a && cov_b, "{p:?} not covered");
        // A point strictly inside an Inner box of one paving cannot be strictly inside an
        // Outer box of the other.
        assert!(!(in_a && out_b || out_a && in_b), "{p:?}");
        if (in_a || out_a) && (in_b || out_b) {
            decided += 1;
        }
    }
    assert!(decided > 1_000);
}

#[test]
fn test_based_separator_obeys_the_convention() {
    // Annulus in 2D through a hand-written interval test; Outer boxes from a test miss S
    // outright, so the closed box is sampled.
    let s = Shell {
        dims: vec![0, 1],
        center: vec![0.1, 0.2],
        r0: 0.5,
        r1: 1.0,
    };
    let sep = SepFromTest(ShellTest(s.clone()));
    let x0 = boxed(&[(-1.5, 1.5), (-1.5, 1.5)]);
    let eps = 0.01;
    let (sum, c) = run(&x0, &sep, eps, None);
    assert!(sum.converged);
    check_bookkeeping(&x0, &sum, &c, eps);
    let mut rng = Rng::new(6);
    check_classes(&s, &c, &mut rng, 4, true);
    check_cover(&s, &x0, &c, &mut rng, 20_000);
    let exact = PI * (s.r1 * s.r1 - s.r0 * s.r0);
    check_bracket(
        &sum,
        exact,
        2.0 * PI * (s.r0 + s.r1) * 2.0 * 2f64.sqrt() * eps,
    );
    // A test decides whole boxes: every output box is a node of the bisection tree, so its
    // depth determines its widths.
    for (b, _, d) in &c.boxes {
        let w = 3.0 / f64::from(1u32 << d.div_ceil(2));
        let h = 3.0 / f64::from(1u32 << (d / 2));
        assert_eq!((b.get(0).wid(), b.get(1).wid()), (w, h), "{b} at depth {d}");
    }
}

#[test]
fn closed_outer_boxes_of_a_test_miss_the_set_at_their_faces() {
    // With a test, an Outer box may not even touch S: check box faces against the exact
    // predicate along the whole boundary of each Outer box near the circle.
    let s = Shell {
        dims: vec![0, 1],
        center: vec![0.0, 0.0],
        r0: 0.0,
        r1: 1.0,
    };
    let sep = SepFromTest(ShellTest(s.clone()));
    let x0 = boxed(&[(-1.0, 1.0), (-1.0, 1.0)]);
    let (_, c) = run(&x0, &sep, 1.0 / 64.0, None);
    let mut checked = 0;
    for (b, st, _) in &c.boxes {
        if *st != Status::Outer {
            continue;
        }
        // The nearest point of the closed box to the centre is outside the closed disc.
        let near: Vec<f64> = b
            .edges()
            .iter()
            .map(|e| 0f64.clamp(e.inf(), e.sup()))
            .collect();
        let d2 = s.d2(&near);
        assert!(
            d2 > 1.0,
            "Outer box {b} touches the closed disc (nearest d² = {d2})"
        );
        checked += 1;
    }
    assert!(checked > 100);
}

#[test]
fn budget_leaves_pending_boxes_that_still_cover() {
    let s = disc();
    let x0 = boxed(&[(-2.0, 2.0), (-2.0, 2.0)]);
    let (sum, c) = run(&x0, &s.sep(), 1e-3, Some(500));
    assert!(!sum.converged);
    assert!(sum.counts.pending > 0);
    check_bookkeeping(&x0, &sum, &c, 1e-3);
    let mut rng = Rng::new(7);
    check_classes(&s, &c, &mut rng, 4, false);
    check_cover(&s, &x0, &c, &mut rng, 20_000);
    check_bracket(&sum, PI * s.r1 * s.r1, 16.0);
    // Pending boxes are undecided, so wider than eps is allowed; none of them may be empty.
    assert!(c
        .boxes
        .iter()
        .filter(|(_, st, _)| *st == Status::Pending)
        .all(|(b, _, _)| !b.is_empty()));
}

#[test]
fn contractor_never_loses_points_of_its_set() {
    // The contractors under the separators keep every point of their set (spot check on
    // random boxes, for S and for its complement).
    let s = Shell {
        dims: vec![0, 1, 2],
        center: vec![0.5, 0.0, -0.5],
        r0: 0.75,
        r1: 1.5,
    };
    let (ctc, comp) = (s.ctc(), s.ctc_complement());
    let mut rng = Rng::new(8);
    for _ in 0..20_000 {
        let b: Vec<(f64, f64)> = (0..3)
            .map(|_| {
                let lo = rng.range(-2.5, 2.5);
                (lo, lo + rng.range(0.0, 2.0))
            })
            .collect();
        let b = boxed(&b);
        let p = point_in(&b, &mut rng, false);
        let (mut x, mut y) = (b, b);
        ctc.contract(&mut x);
        comp.contract(&mut y);
        assert!(x.is_empty() || x.subset(&b));
        assert!(y.is_empty() || y.subset(&b));
        if s.contains_strict(&p) {
            assert!(x.contains_point(&p), "{b}: S-contractor lost {p:?}");
        }
        if !s.contains_loose(&p) {
            assert!(
                y.contains_point(&p),
                "{b}: complement contractor lost {p:?}"
            );
        }
    }
}

#[test]
fn interval_enclosures_used_above_are_sound() {
    // Volumes enclose the f64 product of widths; the test verdicts agree with the predicate at
    // degenerate (point) boxes away from the boundary.
    let s = disc();
    let t = ShellTest(s.clone());
    let mut rng = Rng::new(9);
    for _ in 0..10_000 {
        let p = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let b = boxed(&[(p[0], p[0]), (p[1], p[1])]);
        let v = t.test(&b);
        if s.contains_strict(&p) {
            assert_eq!(v, Verdict::Inner, "{p:?}");
        } else if !s.contains_loose(&p) {
            assert_eq!(v, Verdict::Outer, "{p:?}");
        }
        let w = [rng.range(0.0, 3.0), rng.range(0.0, 3.0)];
        let b = boxed(&[(p[0], p[0] + w[0]), (p[1], p[1] + w[1])]);
        let vol: Interval = b.volume();
        let approx = (p[0] + w[0] - p[0]) * (p[1] + w[1] - p[1]);
        assert!(vol.inf() <= approx * (1.0 + 1e-15) && approx * (1.0 - 1e-15) <= vol.sup());
    }
}
