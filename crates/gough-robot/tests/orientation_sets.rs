//! Workspaces and det J signs over orientation sets, checked against the constant-orientation
//! pavings, against each other (monotonicity) and against an independent f64 evaluation of the
//! leg lengths at sampled orientations.

use gough_core::{Discard, IntervalBox, Status};
use gough_robot::{
    DetMethod, Model, Orientation, OrientationSet, Paving, PavingOptions, PavingTarget, Robot,
    SetMode, WorkspaceMethod,
};
use gough_test_support::{reference, Rng};

const WS: PavingTarget = PavingTarget::Workspace(WorkspaceMethod::Contract);

fn region() -> IntervalBox {
    IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap()
}

fn opts(target: PavingTarget, eps: f64) -> PavingOptions {
    PavingOptions {
        eps,
        ..PavingOptions::new(target)
    }
}

fn set_paving(set: OrientationSet, mode: SetMode, eps: f64, outer: bool) -> Paving {
    let m = Model::with_orientation_set(Robot::table4(), set, mode, Some(region())).unwrap();
    m.paving(&opts(WS, eps), outer, &mut Discard).unwrap()
}

fn euler(s: &str) -> OrientationSet {
    OrientationSet::parse_euler_range(s).unwrap()
}

/// f64 leg lengths at a rotation matrix (independent of the interval code).
fn rho(robot: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let (a, b) = (robot.legs[i].base, robot.legs[i].platform);
        let l: [f64; 3] =
            std::array::from_fn(|r| p[r] + (0..3).map(|c| q[r][c] * b[c]).sum::<f64>() - a[r]);
        (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt()
    })
}

/// How far p is outside W(Q) (mm; ≤ 0 inside).
fn violation(robot: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    rho(robot, q, p)
        .iter()
        .zip(&robot.legs)
        .map(|(r, l)| (r - l.stroke[1]).max(l.stroke[0] - r))
        .fold(f64::NEG_INFINITY, f64::max)
}

fn point_in(rng: &mut Rng, b: &IntervalBox) -> [f64; 3] {
    std::array::from_fn(|k| {
        let (lo, hi) = (b.get(k).inf(), b.get(k).sup());
        (lo + (hi - lo) * (1e-6 + (1.0 - 2e-6) * rng.unit())).clamp(lo, hi)
    })
}

fn angles_in(rng: &mut Rng, set: &OrientationSet) -> [f64; 3] {
    let b = set.angles();
    std::array::from_fn(|k| rng.range(b[k][0], b[k][1]).clamp(b[k][0], b[k][1]))
}

/// Dense grid of the set's angles (corners included; 25 points on an axis wider than 90°, else
/// 7), then pattern searches of `score` (maximised) from the five best grid points, kept
/// inside the set.
fn search(set: &OrientationSet, score: impl Fn([f64; 3]) -> f64) -> f64 {
    let b = set.angles();
    let n: [usize; 3] = std::array::from_fn(|k| if b[k][1] - b[k][0] > 90.0 { 25 } else { 7 });
    let mut pts: Vec<([f64; 3], f64)> = Vec::new();
    for i in 0..n[0] * n[1] * n[2] {
        let j = [i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])];
        let a: [f64; 3] = std::array::from_fn(|k| {
            b[k][0] + (b[k][1] - b[k][0]) * j[k] as f64 / (n[k] - 1) as f64
        });
        pts.push((a, score(a)));
    }
    pts.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut overall = f64::NEG_INFINITY;
    for start in pts.iter().take(5) {
        let mut best = *start;
        let mut step: [f64; 3] = std::array::from_fn(|k| (b[k][1] - b[k][0]) / (n[k] - 1) as f64);
        while step.iter().any(|s| *s > 1e-9) {
            let mut moved = false;
            for k in 0..3 {
                for d in [-1.0, 1.0] {
                    let mut a = best.0;
                    a[k] = (a[k] + d * step[k]).clamp(b[k][0], b[k][1]);
                    let v = score(a);
                    if v > best.1 {
                        best = (a, v);
                        moved = true;
                    }
                }
            }
            if !moved {
                step = step.map(|s| s / 2.0);
            }
        }
        overall = overall.max(best.1);
    }
    overall
}

#[test]
fn degenerate_sets_give_the_constant_orientation_pavings() {
    let robot = Robot::table4();
    for (angles, range) in [
        ([0.0, 0.0, 0.0], "0:0,0:0,0:0"),
        ([10.0, 5.0, 0.0], "10:10,5:5,0:0"),
        ([-3.0, 7.0, 25.0], "-3:-3,7:7,25:25"),
    ] {
        let one = Model::new(
            robot.clone(),
            Orientation::from_euler_deg(angles[0], angles[1], angles[2]).unwrap(),
            Some(region()),
        )
        .unwrap();
        for target in [WS, PavingTarget::Singularity(DetMethod::Bernstein)] {
            let eps = if matches!(target, PavingTarget::Workspace(_)) {
                4.0
            } else {
                8.0
            };
            let r1 = one.pave(&opts(target, eps), &mut Discard).unwrap();
            for mode in [SetMode::Total, SetMode::Inclusive] {
                let m =
                    Model::with_orientation_set(robot.clone(), euler(range), mode, Some(region()))
                        .unwrap();
                let r2 = m.pave(&opts(target, eps), &mut Discard).unwrap();
                assert_eq!(r1.counts, r2.counts, "{range} {target:?} {mode:?}");
                assert_eq!(r1.volume, r2.volume, "{range} {target:?} {mode:?}");
                assert_eq!(
                    r1.orientation.matrix_enclosure,
                    r2.orientation.matrix_enclosure
                );
                assert_eq!(r2.orientation_set, Some(euler(range)));
            }
        }
    }
    // Tilt 0 with one torsion is one rotation too.
    let one = Model::new(
        robot.clone(),
        Orientation::from_euler_deg(0.0, 0.0, 20.0).unwrap(),
        Some(region()),
    )
    .unwrap();
    let r1 = one.pave(&opts(WS, 4.0), &mut Discard).unwrap();
    let set = OrientationSet::tilt_torsion(0.0, [20.0, 20.0]).unwrap();
    let m = Model::with_orientation_set(robot, set, SetMode::Total, Some(region())).unwrap();
    let r2 = m.pave(&opts(WS, 4.0), &mut Discard).unwrap();
    assert_eq!((r1.counts, r1.volume), (r2.counts, r2.volume));
}

#[test]
fn a_larger_set_never_gives_a_larger_total_workspace() {
    let small = set_paving(euler("-2:2,-2:2,-2:2"), SetMode::Total, 4.0, false);
    let large = set_paving(euler("-5:5,-5:5,-5:5"), SetMode::Total, 4.0, false);
    let point = Model::new(Robot::table4(), Orientation::identity(), Some(region()))
        .unwrap()
        .pave(&opts(WS, 4.0), &mut Discard)
        .unwrap();
    let (s, l) = (small.report.volume, large.report.volume);
    assert!(l.inner <= s.inner_plus_boundary, "{l:?} vs {s:?}");
    assert!(s.inner <= point.volume.inner_plus_boundary);
    // The brackets are informative: the large set's total workspace is clearly smaller.
    assert!(l.inner_plus_boundary < s.inner, "{l:?} vs {s:?}");
    assert!(large.report.mode == Some(SetMode::Total) && large.report.converged);
    // Inclusive: the other way round.
    let si = set_paving(euler("-2:2,-2:2,-2:2"), SetMode::Inclusive, 8.0, false);
    let li = set_paving(euler("-5:5,-5:5,-5:5"), SetMode::Inclusive, 8.0, false);
    assert!(si.report.volume.inner <= li.report.volume.inner_plus_boundary);
    assert!(point.volume.inner <= si.report.volume.inner_plus_boundary);
    // Total ⊆ inclusive.
    assert!(l.inner <= li.report.volume.inner_plus_boundary);
}

#[test]
fn the_inclusive_workspace_contains_each_constant_orientation_workspace() {
    let set = euler("-5:5,-5:5,-5:5");
    let incl = set_paving(set, SetMode::Inclusive, 8.0, true);
    let outer: Vec<&IntervalBox> = incl.of_class(Status::Outer).collect();
    let robot = Robot::table4();
    let mut rng = Rng::new(11);
    for _ in 0..4 {
        let a = angles_in(&mut rng, &set);
        let w = Model::new(robot.clone(), set.at(a), Some(region()))
            .unwrap()
            .paving(&opts(WS, 8.0), false, &mut Discard)
            .unwrap();
        assert!(w.report.volume.inner <= incl.report.volume.inner_plus_boundary);
        // No point proved inside W(Q) lies inside an Outer box of the inclusive paving.
        for b in w.of_class(Status::Inner).step_by(97).take(300) {
            let p = point_in(&mut rng, b);
            if let Some(o) = outer.iter().find(|o| o.contains_point(&p)) {
                // Outer boxes are disjoint from I in their interior; faces may be shared.
                let e = o.edges();
                assert!(
                    (0..3).any(|k| p[k] == e[k].inf() || p[k] == e[k].sup()),
                    "{p:?} in W({a:?}) and in Outer {o}"
                );
            }
        }
    }
}

#[test]
fn sampled_points_of_total_pavings_check_in_f64() {
    let robot = Robot::table4();
    let mut rng = Rng::new(7);
    for set in [
        euler("-5:5,-5:5,-5:5"),
        euler("0:3,-4:0,10:20"),
        OrientationSet::tilt_torsion(5.0, [20.0, 30.0]).unwrap(),
    ] {
        let p = set_paving(set, SetMode::Total, 4.0, true);
        let mut n_inner = 0;
        for b in p.of_class(Status::Inner).step_by(41).take(150) {
            let x = point_in(&mut rng, b);
            // Inside W(Q) for every Q: random orientations and the worst one found.
            for _ in 0..8 {
                let q = set.matrix_f64(angles_in(&mut rng, &set));
                assert!(violation(&robot, &q, x) <= 1e-9, "{set:?} {x:?}");
            }
            let worst = search(&set, |a| violation(&robot, &set.matrix_f64(a), x));
            assert!(worst <= 1e-9, "{set:?} {x:?} violates by {worst}");
            n_inner += 1;
        }
        assert!(n_inner > 50, "{set:?}");
        let mut n_outer = 0;
        for b in p.of_class(Status::Outer).step_by(53).take(150) {
            let x = point_in(&mut rng, b);
            // Some Q of the set puts x outside W(Q).
            let worst = search(&set, |a| violation(&robot, &set.matrix_f64(a), x));
            assert!(
                worst > -1e-9,
                "{set:?} {x:?}: inside every sampled W(Q) ({worst})"
            );
            n_outer += 1;
        }
        assert!(n_outer > 50, "{set:?}");
    }
}

#[test]
fn sampled_points_of_inclusive_pavings_check_in_f64() {
    let robot = Robot::table4();
    let mut rng = Rng::new(5);
    let set = euler("-3:3,-3:3,-3:3");
    let p = set_paving(set, SetMode::Inclusive, 8.0, true);
    for b in p.of_class(Status::Inner).step_by(37).take(100) {
        let x = point_in(&mut rng, b);
        let best = search(&set, |a| -violation(&robot, &set.matrix_f64(a), x));
        assert!(best >= -1e-9, "{x:?}: outside every sampled W(Q) ({best})");
    }
    for b in p.of_class(Status::Outer).step_by(37).take(100) {
        let x = point_in(&mut rng, b);
        let best = search(&set, |a| -violation(&robot, &set.matrix_f64(a), x));
        assert!(best <= 1e-9, "{x:?} is inside W(Q) for some Q ({best})");
    }
}

#[test]
fn singularity_over_a_small_set_checks_in_f64() {
    // Table IV: det J = K cos ψ (z − 60.2)³ at pure torsion, positive above the base; a small
    // set keeps the sign on most of the workspace.
    let set = euler("-0.01:0.01,-0.01:0.01,0:0");
    let r = IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (0.0, 560.0)]).unwrap();
    let m = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, Some(r)).unwrap();
    let target = PavingTarget::Singularity(DetMethod::Bernstein);
    let p = m.paving(&opts(target, 16.0), true, &mut Discard).unwrap();
    assert!(p.report.counts.inner > 0 && p.report.counts.outer > 0);
    assert_eq!(p.report.mode, None);
    let robot = Robot::table4();
    let mut rng = Rng::new(3);
    for (class, sign) in [(Status::Inner, 1.0), (Status::Outer, -1.0)] {
        for b in p.of_class(class).step_by(13).take(60) {
            let x = point_in(&mut rng, b);
            for _ in 0..4 {
                let q = set.matrix_f64(angles_in(&mut rng, &set));
                let j = gough_robot::kin::jacobian(&robot, &q, x);
                assert!(sign * gough_robot::kin::det6_lu(&j) > 0.0, "{x:?}");
            }
        }
    }
}

#[test]
fn default_region_contains_the_sets_workspace() {
    // The default region over a set contains each sub-box's default region... and so the
    // upper workspace component at sampled orientations.
    let set = euler("-5:5,-5:5,-5:5");
    let m = Model::with_orientation_set(Robot::table4(), set, SetMode::Inclusive, None).unwrap();
    assert!(m.region_is_default());
    let mut rng = Rng::new(2);
    for _ in 0..5 {
        let one = Model::new(Robot::table4(), set.at(angles_in(&mut rng, &set)), None).unwrap();
        let a = one.region();
        // The per-orientation default region is (up to its 1 µm rounding) inside.
        let grown = IntervalBox::from_bounds(
            &a.edges()
                .iter()
                .map(|e| (e.inf() + 0.01, e.sup() - 0.01))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert!(grown.subset(m.region()), "{a} vs {}", m.region());
    }
    // The paper's MSFS is not available over a set (the certified one is).
    assert!(m.paper_msfs(&gough_robot::PaperOptions::default()).is_err());
}

#[test]
fn total_volume_bracket_is_consistent_with_the_reference() {
    // data/reference/total_workspace.json: an independent estimate (position grid × dense
    // orientation grid). Its `upper` counts grid cells whose centre is inside W(Q) at every
    // grid orientation, an over-estimate of the cell count of T up to the grid's error; its
    // `lower` counts the cells whose centre has a margin covering both the position cell and
    // the orientation grid's spacing (Lipschitz bounds, see the script). Consistency: the
    // certified bracket and the reference bracket, each widened by the reference's stated
    // discretisation error, overlap, and the certified inner volume does not exceed the
    // reference's upper estimate plus that error.
    let r = reference("total_workspace.json");
    let case = &r["cases"][0];
    assert_eq!(case["mode"], "total");
    let v = |k: &str| case[k].as_f64().unwrap();
    let (lower, upper, err) = (v("lower"), v("upper"), v("discretisation_error"));
    let set = euler(case["euler_range"].as_str().unwrap());
    let p = set_paving(set, SetMode::Total, 2.0, false);
    let c = p.report.volume;
    assert!(
        c.inner <= upper + err,
        "{c:?} vs reference upper {upper} ± {err}"
    );
    assert!(
        lower - err <= c.inner_plus_boundary,
        "{c:?} vs reference lower {lower} ± {err}"
    );
    // The reference's midpoint estimate (cell centres inside W(Q) at every grid orientation)
    // is not a bound, but with 2 mm cells and a 0.625° grid it is within a few per cent of
    // vol(T): it must fall in the certified bracket widened by 3 %.
    let est = v("estimate");
    assert!(
        0.97 * c.inner <= est && est <= 1.03 * c.inner_plus_boundary,
        "{c:?} vs {est}"
    );
}

#[test]
fn inclusive_volume_bracket_is_consistent_with_the_reference() {
    // data/reference/total_workspace.json, the inclusive case: cells proved to lie in W(Q) at
    // one grid orientation (`lower`) and cells that may meet I (`upper`, with the orientation
    // grid's Lipschitz margin). Both brackets contain vol(I): they must overlap.
    let r = reference("total_workspace.json");
    let case = &r["cases"][1];
    assert_eq!(case["mode"], "inclusive");
    let v = |k: &str| case[k].as_f64().unwrap();
    let (lower, upper, err) = (v("lower"), v("upper"), v("discretisation_error"));
    let set = euler(case["euler_range"].as_str().unwrap());
    let p = set_paving(set, SetMode::Inclusive, 4.0, false);
    let c = p.report.volume;
    assert!(c.inner <= upper + err, "{c:?} vs reference upper {upper}");
    assert!(
        lower - err <= c.inner_plus_boundary,
        "{c:?} vs reference lower {lower}"
    );
    // Every constant-orientation workspace is inside I: the identity's inner volume too.
    let id = set_paving(euler("0:0,0:0,0:0"), SetMode::Inclusive, 4.0, false);
    assert!(id.report.volume.inner <= c.inner_plus_boundary);
}

#[test]
fn singularity_over_a_five_degree_set_is_mostly_decided_and_checks_in_f64() {
    // Over phi, theta, psi ∈ [−5°, 5°] the sign of det J is decided with the Taylor form in
    // the angles; every sampled (point, orientation) of an Inner box has det J > 0, including
    // the set's corners.
    let set = euler("-5:5,-5:5,-5:5");
    let r = IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap();
    let m = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, Some(r)).unwrap();
    let target = PavingTarget::Singularity(DetMethod::Bernstein);
    let p = m.paving(&opts(target, 16.0), false, &mut Discard).unwrap();
    let v = p.report.volume;
    assert!(v.inner > 0.5 * v.inner_plus_boundary, "{v:?}");
    let robot = Robot::table4();
    let mut rng = Rng::new(11);
    let b = set.angles();
    for bx in p.of_class(Status::Inner).step_by(7).take(80) {
        let x = point_in(&mut rng, bx);
        for j in 0..12 {
            let a = if j < 8 {
                std::array::from_fn(|k| b[k][(j >> k) & 1])
            } else {
                angles_in(&mut rng, &set)
            };
            let jac = gough_robot::kin::jacobian(&robot, &set.matrix_f64(a), x);
            assert!(gough_robot::kin::det6_lu(&jac) > 0.0, "{x:?} {a:?}");
        }
    }
}
