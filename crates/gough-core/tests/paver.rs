//! The paver: determinism across thread counts and orders, budgets, argument errors,
//! dimensions 1 to 6; and algebraic properties of `IntervalBox`.

use gough_test_support::Rng;

use gough_core::{
    iv, pave, point, BoxError, Collect, CtcSqDist, Discard, IntervalBox, Order, PaveError,
    PaveOptions, PaveSummary, SepFromCtc, SepFromTest, Separator, Status, Test, Verdict, MAX_DIM,
};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Separator of the ball / shell `r0 ≤ |x_dims − c| ≤ r1` from two contractors.
fn shell_sep(dims: &[usize], c: &[f64], r0: f64, r1: f64) -> SepFromCtc<CtcSqDist, CtcSqDist> {
    let center: Vec<_> = c.iter().map(|&v| point(v)).collect();
    let (a, b) = (r0 * r0, r1 * r1);
    let mut comp = vec![iv(b, f64::INFINITY)];
    if a > 0.0 {
        comp.insert(0, iv(0.0, a));
    }
    SepFromCtc {
        ctc_in: CtcSqDist {
            dims: dims.to_vec(),
            center: center.clone(),
            ranges: comp,
        },
        ctc_out: CtcSqDist {
            dims: dims.to_vec(),
            center,
            ranges: vec![iv(a, b)],
        },
    }
}

fn d2(c: &[f64], p: &[f64]) -> f64 {
    c.iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum()
}

fn bx(b: &[(f64, f64)]) -> IntervalBox {
    IntervalBox::from_bounds(b).unwrap()
}

fn opts(eps: f64, order: Order, threads: usize) -> PaveOptions {
    PaveOptions {
        eps,
        order,
        max_boxes: None,
        time_budget: None,
        threads,
        runner: None,
        split_levels: 1,
    }
}

fn run<S: Separator + ?Sized>(x0: &IntervalBox, s: &S, o: &PaveOptions) -> (PaveSummary, Collect) {
    let mut c = Collect::default();
    let sum = pave(x0, s, o, &mut c).expect("paving runs");
    (sum, c)
}

/// A disc paving with many more boxes than one parallel chunk (2048), so that threads really
/// share the work.
fn big_case() -> (IntervalBox, SepFromCtc<CtcSqDist, CtcSqDist>, f64) {
    (
        bx(&[(-2.0, 2.0), (-2.0, 2.0)]),
        shell_sep(&[0, 1], &[0.1, 0.3], 0.4, 1.3),
        1.5e-3,
    )
}

#[test]
fn output_does_not_depend_on_thread_count() {
    let (x0, sep, eps) = big_case();
    for (order, split_levels) in [
        (Order::BreadthFirst, 1),
        (Order::DepthFirst, 1),
        (Order::BreadthFirst, 3),
    ] {
        let o = |threads| PaveOptions {
            split_levels,
            ..opts(eps, order, threads)
        };
        let (s1, c1) = run(&x0, &sep, &o(1));
        let (s2, c2) = run(&x0, &sep, &o(2));
        assert!(
            c1.boxes.len() > 20_000,
            "{order:?}: only {} boxes",
            c1.boxes.len()
        );
        assert_eq!(s1.counts, s2.counts, "{order:?}");
        assert_eq!(s1.processed, s2.processed);
        assert_eq!(s1.peak_waiting, s2.peak_waiting);
        assert_eq!(s1.volume_inner, s2.volume_inner);
        assert_eq!(s1.volume_boundary, s2.volume_boundary);
        // Same boxes, same statuses, same depths, same order.
        assert!(
            c1.boxes == c2.boxes,
            "{order:?}: outputs differ between 1 and 2 threads"
        );
        // And it is repeatable.
        let (_, c3) = run(&x0, &sep, &o(2));
        assert!(c2.boxes == c3.boxes);
    }
}

/// Any split levels keep the promise (the brackets hold the annulus's area, π(1.3² − 0.4²)),
/// Boundary boxes are no wider than eps, and depths count bisections. (Whether more levels
/// take fewer separations depends on the separator: here, in 2-D, they take more.)
#[test]
fn split_levels_keep_the_bracket_of_the_area() {
    let (x0, sep, eps) = big_case();
    let exact = std::f64::consts::PI * (1.3f64.powi(2) - 0.4f64.powi(2));
    let mut processed = Vec::new();
    for split_levels in 1..=gough_core::MAX_SPLIT_LEVELS + 1 {
        let o = PaveOptions {
            split_levels,
            ..opts(eps, Order::BreadthFirst, 2)
        };
        let (s, c) = run(&x0, &sep, &o);
        let (lo, hi) = s.volume_bracket();
        assert!(lo <= exact && exact <= hi, "{split_levels}: [{lo}, {hi}]");
        assert!(hi - lo < 0.02 * exact, "{split_levels}: [{lo}, {hi}]");
        for (b, st, d) in &c.boxes {
            if *st == Status::Boundary {
                assert!(b.max_width() <= eps);
            }
            // A box of depth d has edges of at most 4 / 2^(d / 2) (two edges, bisected in turn).
            assert!(b.max_width() <= 4.0 / 2f64.powi((*d / 2) as i32) * (1.0 + 1e-12));
        }
        processed.push(s.processed);
    }
    assert!(
        processed[1] != processed[0] && processed[2] != processed[1],
        "{processed:?}"
    );
    // Levels above the maximum are the maximum.
    assert_eq!(processed[4], processed[3]);
}

fn key(b: &IntervalBox) -> Vec<(u64, u64)> {
    b.edges()
        .iter()
        .map(|e| (e.inf().to_bits(), e.sup().to_bits()))
        .collect()
}

#[test]
fn bfs_and_dfs_give_the_same_set_of_boxes() {
    let (x0, sep, eps) = big_case();
    let (sb, cb) = run(&x0, &sep, &opts(eps, Order::BreadthFirst, 2));
    let (sd, cd) = run(&x0, &sep, &opts(eps, Order::DepthFirst, 2));
    assert_eq!(sb.counts, sd.counts);
    assert_eq!(sb.processed, sd.processed);
    let sorted = |c: &Collect| {
        let mut v: Vec<_> = c.boxes.iter().map(|(b, s, d)| (key(b), *s, *d)).collect();
        v.sort();
        v
    };
    let (vb, vd) = (sorted(&cb), sorted(&cd));
    assert!(vb == vd, "the two orders produced different boxes");
    // The orders themselves differ (otherwise the test above says nothing about DFS).
    assert!(cb.boxes != cd.boxes);
    // Volume enclosures are sums in different orders: they must overlap.
    assert!(!sb.volume_inner.intersection(sd.volume_inner).is_empty());
    // BFS emits depths in non-decreasing order chunk by chunk; depths stay within bounds.
    let max_depth = cb.boxes.iter().map(|(_, _, d)| *d).max().unwrap();
    assert!(max_depth <= 2 * ((4.0f64 / eps).log2().ceil() as u32));
}

#[test]
fn box_budget_gives_pending_boxes_that_cover_the_set() {
    let (x0, sep, eps) = big_case();
    for order in [Order::BreadthFirst, Order::DepthFirst] {
        for budget in [1u64, 50, 3_000] {
            let mut o = opts(eps, order, 2);
            o.max_boxes = Some(budget);
            let (s, c) = run(&x0, &sep, &o);
            assert!(!s.converged, "{order:?} {budget}");
            assert!(s.counts.pending > 0);
            let pend = c
                .boxes
                .iter()
                .filter(|(_, st, _)| *st == Status::Pending)
                .count();
            assert_eq!(pend as u64, s.counts.pending);
            assert!(s.volume_pending.inf() > 0.0);
            // Pending boxes come last, after everything decided.
            let first_pending = c.boxes.iter().position(|(_, st, _)| *st == Status::Pending);
            assert!(c.boxes[first_pending.unwrap()..]
                .iter()
                .all(|(_, st, _)| *st == Status::Pending));
            // The budget is checked between chunks, so it is overshot by at most one chunk's
            // output (in 2D each box gives at most 4 + 4 pieces, or pieces and two children).
            assert!(
                s.counts.total() <= budget + 2048 * 10,
                "{}",
                s.counts.total()
            );
            let (lo, hi) = s.volume_bracket();
            let exact = PI * (1.3f64.powi(2) - 0.4f64.powi(2));
            assert!(lo <= exact && exact <= hi, "[{lo}, {hi}] vs {exact}");
            // Coverage of S by inner ∪ boundary ∪ pending.
            let keep: Vec<_> = c
                .boxes
                .iter()
                .filter(|(_, st, _)| *st != Status::Outer)
                .map(|(b, _, _)| *b)
                .collect();
            let mut rng = Rng::new(budget);
            let mut n = 0;
            while n < 3_000 {
                let p = [4.0 * rng.unit() - 2.0, 4.0 * rng.unit() - 2.0];
                let r2 = d2(&[0.1, 0.3], &p);
                if !(r2 > 0.16 * (1.0 + 1e-12) && r2 < 1.69 * (1.0 - 1e-12)) {
                    continue;
                }
                n += 1;
                assert!(keep.iter().any(|b| b.contains_point(&p)), "{p:?} uncovered");
            }
        }
        // budget 1: the initial box itself comes back as the only Pending box.
        let mut o = opts(eps, order, 1);
        o.max_boxes = Some(1);
        let (s, c) = run(&x0, &sep, &o);
        assert_eq!(s.counts.pending, 1);
        assert_eq!(s.counts.total(), 1);
        assert_eq!(c.boxes[0].0, x0);
        assert_eq!(s.processed, 0);
    }
}

#[test]
fn budget_is_deterministic_across_threads() {
    let (x0, sep, eps) = big_case();
    let mut o1 = opts(eps, Order::BreadthFirst, 1);
    o1.max_boxes = Some(5_000);
    let mut o2 = o1.clone();
    o2.threads = 2;
    let (s1, c1) = run(&x0, &sep, &o1);
    let (s2, c2) = run(&x0, &sep, &o2);
    assert_eq!(s1.counts, s2.counts);
    assert!(c1.boxes == c2.boxes);
}

struct Always(Verdict);
impl Test for Always {
    fn test(&self, _x: &IntervalBox) -> Verdict {
        self.0
    }
}

#[test]
fn bad_arguments_give_the_right_errors() {
    let x0 = bx(&[(-50.0, 50.0), (0.0, 1.0)]);
    let sep = SepFromTest(Always(Verdict::Boundary));
    let err = |eps: f64, x: &IntervalBox| {
        pave(x, &sep, &opts(eps, Order::BreadthFirst, 1), &mut Discard).unwrap_err()
    };
    assert_eq!(err(0.0, &x0), PaveError::Eps(0.0));
    assert_eq!(err(-0.0, &x0), PaveError::Eps(-0.0));
    assert_eq!(err(-1.0, &x0), PaveError::Eps(-1.0));
    assert!(matches!(err(f64::NAN, &x0), PaveError::Eps(e) if e.is_nan()));
    assert_eq!(err(f64::INFINITY, &x0), PaveError::Eps(f64::INFINITY));
    assert_eq!(err(1.0, &IntervalBox::empty(2)), PaveError::EmptyBox);
    let half_empty = IntervalBox::new(&[iv(0.0, 1.0), gough_core::Interval::EMPTY]).unwrap();
    assert_eq!(err(1.0, &half_empty), PaveError::EmptyBox);
    assert_eq!(
        err(1e-30, &x0),
        PaveError::EpsTooSmall {
            eps: 1e-30,
            width: 100.0
        }
    );
    // The depth limit is 60 bisections of the widest edge: 2^-60 of it is accepted,
    // 2^-61 is refused.
    assert!(matches!(
        err(100.0 / 2f64.powi(61), &x0),
        PaveError::EpsTooSmall { .. }
    ));
    let inner = SepFromTest(Always(Verdict::Inner));
    let s = pave(
        &x0,
        &inner,
        &opts(100.0 / 2f64.powi(60), Order::BreadthFirst, 1),
        &mut Discard,
    )
    .unwrap();
    assert_eq!(s.counts.inner, 1);
    assert!(s.converged);
    // Error messages say what is wrong.
    assert!(err(-1.0, &x0).to_string().contains("eps"));
    assert!(err(1e-30, &x0).to_string().contains("too small"));
    assert!(err(1.0, &IntervalBox::empty(1))
        .to_string()
        .contains("empty"));
}

#[test]
fn eps_larger_than_the_box_decides_in_one_step() {
    let x0 = bx(&[(0.0, 1.0), (0.0, 2.0)]);
    let sep = SepFromTest(Always(Verdict::Boundary));
    let mut c = Collect::default();
    let s = pave(&x0, &sep, &opts(5.0, Order::DepthFirst, 1), &mut c).unwrap();
    assert_eq!(s.counts.boundary, 1);
    assert_eq!(s.processed, 1);
    assert_eq!(c.boxes, vec![(x0, Status::Boundary, 0)]);
    // An always-undecided set at eps 0.25 is the full grid of the bisection tree.
    let s = pave(&x0, &sep, &opts(0.25, Order::BreadthFirst, 2), &mut Discard).unwrap();
    assert_eq!(s.counts.boundary, 4 * 8);
    assert!(s.volume_boundary.contains(2.0));
    let (lo, hi) = s.volume_bracket();
    assert!(lo == 0.0 && hi >= 2.0);
}

/// Paves a shell in `dims.len()` dimensions and checks the bracket against the exact measure.
fn check_dim(n: usize, r0: f64, r1: f64, exact: f64, eps: f64, half: f64) -> PaveSummary {
    let c: Vec<f64> = (0..n).map(|k| 0.1 * k as f64 - 0.2).collect();
    let dims: Vec<usize> = (0..n).collect();
    let sep = shell_sep(&dims, &c, r0, r1);
    let b: Vec<(f64, f64)> = c.iter().map(|&v| (v - half, v + half)).collect();
    let x0 = bx(&b);
    let (s, col) = run(&x0, &sep, &opts(eps, Order::DepthFirst, 2));
    assert!(s.converged);
    let (lo, hi) = s.volume_bracket();
    assert!(
        lo <= exact && exact <= hi,
        "dim {n}: [{lo}, {hi}] misses {exact}"
    );
    assert!(lo > 0.0, "dim {n}: no inner volume");
    // Random points of Inner boxes are in the shell, of Outer interiors outside it.
    let mut rng = Rng::new(n as u64);
    for (b, st, _) in col.boxes.iter().step_by(7) {
        let p: Vec<f64> = b
            .edges()
            .iter()
            .map(|e| e.inf() + (e.sup() - e.inf()) * (0.001 + 0.998 * rng.unit()))
            .collect();
        let r2 = d2(&c, &p);
        match st {
            Status::Inner => assert!(
                r2 >= r0 * r0 * (1.0 - 1e-12) && r2 <= r1 * r1 * (1.0 + 1e-12),
                "dim {n}: Inner {b} has {p:?}"
            ),
            Status::Outer => assert!(
                r2 <= r0 * r0 * (1.0 + 1e-12) || r2 >= r1 * r1 * (1.0 - 1e-12),
                "dim {n}: Outer {b} has {p:?}"
            ),
            _ => {}
        }
    }
    s
}

#[test]
fn dimension_one() {
    // { x : 0.5 ≤ |x − c| ≤ 1 }: two segments of total length 1.
    let s = check_dim(1, 0.5, 1.0, 1.0, 1e-6, 2.0);
    let (lo, hi) = s.volume_bracket();
    // Four endpoints, each inside one boundary segment of length ≤ eps.
    assert!(hi - lo <= 4.0 * 1e-6 + 1e-12, "[{lo}, {hi}]");
    assert!(s.counts.boundary <= 8);
}

#[test]
fn dimension_two() {
    let s = check_dim(2, 0.0, 1.0, PI, 0.01, 1.5);
    let (lo, hi) = s.volume_bracket();
    assert!(
        hi - lo < 2.0 * PI * 2.0 * 2f64.sqrt() * 0.01,
        "[{lo}, {hi}]"
    );
}

#[test]
fn dimension_three() {
    let s = check_dim(3, 0.5, 1.0, 4.0 / 3.0 * PI * (1.0 - 0.125), 0.05, 1.25);
    let (lo, hi) = s.volume_bracket();
    assert!(hi - lo < 0.6 * (hi + lo) / 2.0, "[{lo}, {hi}]");
}

#[test]
fn dimension_six() {
    // Unit ball of ℝ⁶: volume π³/6.
    let exact = PI.powi(3) / 6.0;
    let s = check_dim(6, 0.0, 1.0, exact, 0.3, 1.2);
    let (lo, hi) = s.volume_bracket();
    assert!(lo > 0.1 * exact && hi < 10.0 * exact, "[{lo}, {hi}]");
}

#[test]
fn six_dimensional_boxes_with_a_partial_set() {
    // A 2D disc constraint on coordinates 3 and 5 of a 6D box: the measure is the disc area
    // times the widths of the four free coordinates.
    let sep = shell_sep(&[3, 5], &[0.0, 0.0], 0.0, 1.0);
    // The free edges are narrower than eps, so only the disc coordinates are ever bisected.
    let x0 = bx(&[
        (0.0, 0.04),
        (0.0, 0.03),
        (0.0, 0.02),
        (-1.0, 1.0),
        (0.0, 0.05),
        (-1.0, 1.0),
    ]);
    let (s, c) = run(&x0, &sep, &opts(0.05, Order::BreadthFirst, 2));
    let free = 0.04 * 0.03 * 0.02 * 0.05;
    let (lo, hi) = s.volume_bracket();
    assert!(lo <= PI * free && PI * free <= hi, "[{lo}, {hi}]");
    assert!(s.counts.inner > 0 && s.counts.boundary > 0);
    for (b, _, _) in &c.boxes {
        assert_eq!(b.dim(), 6);
        assert!(b.subset(&x0));
        for k in [0, 1, 2, 4] {
            assert_eq!(b.get(k), x0.get(k), "free edge {k} of {b} was cut");
        }
    }
}

#[test]
fn boxes_of_bad_dimension_are_refused() {
    assert_eq!(IntervalBox::from_bounds(&[]), Err(BoxError::Dimension(0)));
    assert_eq!(
        IntervalBox::from_bounds(&[(0.0, 1.0); MAX_DIM + 1]),
        Err(BoxError::Dimension(MAX_DIM + 1))
    );
    assert!(IntervalBox::from_bounds(&[(0.0, 1.0); MAX_DIM]).is_ok());
    assert_eq!(IntervalBox::new(&[]), Err(BoxError::Dimension(0)));
    assert!(matches!(
        IntervalBox::from_bounds(&[(0.0, 1.0), (2.0, 1.0)]),
        Err(BoxError::Edge { index: 1, .. })
    ));
    assert!(matches!(
        IntervalBox::from_bounds(&[(0.0, f64::INFINITY)]),
        Err(BoxError::Edge { index: 0, .. })
    ));
    assert!(matches!(
        IntervalBox::from_bounds(&[(f64::NAN, 1.0)]),
        Err(BoxError::Edge { index: 0, .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// IntervalBox properties.

fn arb_box(n: usize) -> impl Strategy<Value = IntervalBox> {
    prop::collection::vec((-100.0f64..100.0, 0.0f64..50.0), n)
        .prop_map(|v| bx(&v.iter().map(|&(lo, w)| (lo, lo + w)).collect::<Vec<_>>()))
}

fn arb_dim_box() -> impl Strategy<Value = IntervalBox> {
    (1usize..=MAX_DIM).prop_flat_map(arb_box)
}

fn arb_pair() -> impl Strategy<Value = (IntervalBox, IntervalBox, Vec<f64>)> {
    (1usize..=MAX_DIM).prop_flat_map(|n| {
        (
            arb_box(n),
            arb_box(n),
            prop::collection::vec(-110.0f64..160.0, n),
        )
    })
}

fn vol(b: &IntervalBox) -> f64 {
    b.volume().mid()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn bisect_splits_the_largest_edge_at_its_midpoint(b in arb_dim_box()) {
        let (l, r) = b.bisect();
        let i = b.largest_edge();
        prop_assert!(b.edges().iter().all(|e| e.wid() <= b.get(i).wid()));
        prop_assert!(l.subset(&b) && r.subset(&b));
        prop_assert_eq!(l.hull(&r), b);
        for k in 0..b.dim() {
            if k == i {
                prop_assert_eq!(l.get(k).sup(), r.get(k).inf());
                prop_assert_eq!(l.get(k).inf(), b.get(k).inf());
                prop_assert_eq!(r.get(k).sup(), b.get(k).sup());
                prop_assert_eq!(l.get(k).sup(), b.get(k).mid());
            } else {
                prop_assert_eq!(l.get(k), b.get(k));
                prop_assert_eq!(r.get(k), b.get(k));
            }
        }
        // Volumes add up (the halves share only the cut plane).
        let (vl, vr, vb) = (l.volume(), r.volume(), b.volume());
        prop_assert!(!(vl + vr).intersection(vb).is_empty());
        prop_assert!(l.intersection(&r).get(i).wid() == 0.0);
        prop_assert!(l.max_width() <= b.max_width() && r.max_width() <= b.max_width());
    }

    #[test]
    fn volume_encloses_the_product_of_widths(b in arb_dim_box()) {
        let v = b.volume();
        let approx: f64 = b.edges().iter().map(|e| e.sup() - e.inf()).product();
        prop_assert!(v.inf() <= approx * (1.0 + 1e-14) && approx * (1.0 - 1e-14) <= v.sup());
        prop_assert!(v.inf() >= 0.0);
        prop_assert!(v.wid() <= 1e-13 * v.sup().max(1e-300));
    }

    #[test]
    fn hull_and_intersection(pair in arb_pair()) {
        let (a, b, p) = pair;
        let h = a.hull(&b);
        prop_assert!(a.subset(&h) && b.subset(&h));
        prop_assert_eq!(h, b.hull(&a));
        prop_assert!(vol(&h) + 1e-9 >= vol(&a).max(vol(&b)));
        // The hull is the smallest such box: each bound is a bound of a or b.
        for k in 0..a.dim() {
            prop_assert_eq!(h.get(k).inf(), a.get(k).inf().min(b.get(k).inf()));
            prop_assert_eq!(h.get(k).sup(), a.get(k).sup().max(b.get(k).sup()));
        }
        let i = a.intersection(&b);
        prop_assert_eq!(i.is_empty(), !a.intersects(&b));
        prop_assert_eq!(i, b.intersection(&a));
        if !i.is_empty() {
            prop_assert!(i.subset(&a) && i.subset(&b));
        }
        prop_assert_eq!(i.contains_point(&p), a.contains_point(&p) && b.contains_point(&p));
        if a.contains_point(&p) || b.contains_point(&p) {
            prop_assert!(h.contains_point(&p));
        }
        let e = IntervalBox::empty(a.dim());
        prop_assert_eq!(a.hull(&e), a);
        prop_assert_eq!(e.hull(&a), a);
        prop_assert!(a.intersection(&e).is_empty());
        prop_assert_eq!(e.volume(), point(0.0));
        prop_assert_eq!(e.max_width(), 0.0);
    }

    #[test]
    fn difference_tiles_the_rest(pair in arb_pair()) {
        let (a, b, p) = pair;
        let pieces = a.difference(&b);
        prop_assert!(pieces.len() <= 2 * a.dim());
        let inter = a.intersection(&b);
        let mut total = if inter.is_empty() { 0.0 } else { vol(&inter) };
        for q in &pieces {
            prop_assert!(!q.is_empty());
            prop_assert!(q.subset(&a));
            total += vol(q);
            // Interiors avoid b: the intersection with b is at most a face.
            let qi = q.intersection(&b);
            prop_assert!(qi.is_empty() || qi.edges().iter().any(|e| e.wid() == 0.0));
        }
        prop_assert!((total - vol(&a)).abs() <= 1e-9 * (1.0 + vol(&a)), "{} vs {}", total, vol(&a));
        if a.contains_point(&p) && !b.contains_point(&p) {
            prop_assert!(pieces.iter().any(|q| q.contains_point(&p)));
        }
        if a.contains_point(&p) {
            prop_assert!(b.contains_point(&p) || pieces.iter().any(|q| q.contains_point(&p)));
        }
        // Pieces have pairwise disjoint interiors.
        for (x, q) in pieces.iter().enumerate() {
            for r in &pieces[x + 1..] {
                let m = q.intersection(r);
                prop_assert!(m.is_empty() || m.edges().iter().any(|e| e.wid() == 0.0));
            }
        }
        // Removing a superset leaves nothing; removing the empty box or a disjoint box leaves a.
        prop_assert!(a.difference(&a.hull(&b)).is_empty());
        let d = a.difference(&IntervalBox::empty(a.dim()));
        prop_assert_eq!(d.len(), 1);
        prop_assert_eq!(d[0], a);
    }

    #[test]
    fn bounds_midpoint_and_points(b in arb_dim_box(), t in prop::collection::vec(0.0f64..=1.0, MAX_DIM)) {
        let bd = b.bounds();
        prop_assert_eq!(bd.len(), b.dim());
        let rebuilt = IntervalBox::from_bounds(&bd).unwrap();
        prop_assert_eq!(rebuilt, b);
        let m = b.midpoint();
        prop_assert!(b.contains_point(&m));
        let p: Vec<f64> = bd.iter().zip(&t).map(|(&(lo, hi), &s)| (lo + (hi - lo) * s).clamp(lo, hi)).collect();
        prop_assert!(b.contains_point(&p));
        // Wrong dimension is never contained.
        prop_assert!(!b.contains_point(&p[..p.len() - 1]));
        let i = b.largest_edge();
        prop_assert_eq!(b.max_width(), b.get(i).wid());
    }
}
