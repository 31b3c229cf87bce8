//! Leg interference: robot files, the no-op cases, the semantics of the workspace paving
//! checked with an independent f64 segment distance, monotonicity, an independent reference
//! volume, and the refusals.

use gough_core::{IntervalBox, Status};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{
    Model, ModelError, Orientation, Paving, PavingOptions, PavingTarget, Robot, RobotError,
    WorkspaceMethod,
};
use gough_test_support::{reference, Rng};

const LEGS: &str = include_str!("../../../robots/table4-legs.toml");

/// Table IV with `leg_diameter = d`.
fn with_diameter(d: f64) -> Robot {
    Robot::from_toml_str(&format!("leg_diameter = {d}\n{TABLE4_TOML}")).unwrap()
}

fn modest_box() -> IntervalBox {
    IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap()
}

fn tilted() -> Orientation {
    Orientation::from_euler_deg(20.0, 20.0, 0.0).unwrap()
}

fn pave(robot: &Robot, o: Orientation, eps: f64, m: WorkspaceMethod) -> Paving {
    let model = Model::new(robot.clone(), o, Some(modest_box())).unwrap();
    let mut opts = PavingOptions::new(PavingTarget::Workspace(m));
    opts.eps = eps;
    opts.threads = 2;
    model.paving(&opts, true, &mut gough_core::Discard).unwrap()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Distance from `x` to the segment `[a, b]`.
fn point_segment(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(b, a);
    let t = (dot(sub(x, a), d) / dot(d, d)).clamp(0.0, 1.0);
    norm(sub(x, [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]]))
}

/// Segment distance by the ternary search of the convex function t ↦ dist(S1(t), S2) (an
/// independent method: no closest-point formula).
fn segment_distance(p1: [f64; 3], q1: [f64; 3], p2: [f64; 3], q2: [f64; 3]) -> f64 {
    let f = |t: f64| {
        let x = [0, 1, 2].map(|k| p1[k] + t * (q1[k] - p1[k]));
        point_segment(x, p2, q2)
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(m1) <= f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

/// Slack of every constraint at `p` (positive: holds), f64, mm.
fn slacks(r: &Robot, q: [[f64; 3]; 3], p: [f64; 3]) -> Vec<f64> {
    let rot = |v: [f64; 3]| [0, 1, 2].map(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2]);
    let top: Vec<[f64; 3]> = r
        .legs
        .iter()
        .map(|l| {
            let u = rot(l.platform);
            [p[0] + u[0], p[1] + u[1], p[2] + u[2]]
        })
        .collect();
    let mut out = Vec::new();
    for (leg, t) in r.legs.iter().zip(&top) {
        let len = norm(sub(*t, leg.base));
        out.push(len - leg.stroke[0]);
        out.push(leg.stroke[1] - len);
    }
    for i in 0..6 {
        for j in i + 1..6 {
            if let (Some(di), Some(dj)) = (r.legs[i].diameter, r.legs[j].diameter) {
                let d = segment_distance(r.legs[i].base, top[i], r.legs[j].base, top[j]);
                out.push(d - 0.5 * (di + dj));
            }
        }
    }
    out
}

fn point_in(b: &IntervalBox, rng: &mut Rng) -> [f64; 3] {
    std::array::from_fn(|k| {
        let (lo, hi) = (b.get(k).inf(), b.get(k).sup());
        (lo + (hi - lo) * (1e-6 + (1.0 - 2e-6) * rng.unit())).clamp(lo, hi)
    })
}

#[test]
fn the_example_file_loads_with_every_leg_checked() {
    let r = Robot::from_toml_str(LEGS).unwrap();
    assert!(r.has_interference_check() && r.has_limits() && !r.has_joint_limits());
    assert!(r.legs.iter().all(|l| l.diameter == Some(45.0)));
    // A leg's own diameter overrides the default; one leg with a diameter checks no pair.
    let own = Robot::from_toml_str(&format!(
        "leg_diameter = 30\n{}",
        TABLE4_TOML.replacen(
            "stroke = [454.5, 504.5]",
            "stroke = [454.5, 504.5]\ndiameter = 20",
            1
        )
    ))
    .unwrap();
    assert_eq!(own.legs[0].diameter, Some(20.0));
    assert_eq!(own.legs[1].diameter, Some(30.0));
    let one = Robot::from_toml_str(&TABLE4_TOML.replacen(
        "stroke = [454.5, 504.5]",
        "stroke = [454.5, 504.5]\ndiameter = 20",
        1,
    ))
    .unwrap();
    assert!(!one.has_interference_check());
}

#[test]
fn a_diameter_of_1e_6_changes_nothing() {
    let nominal = Robot::table4();
    let thin = with_diameter(1e-6);
    for (o, eps) in [(Orientation::identity(), 4.0), (tilted(), 2.0)] {
        for m in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
            let a = pave(&nominal, o.clone(), eps * 2.0, m);
            let b = pave(&thin, o.clone(), eps * 2.0, m);
            assert_eq!(a.boxes, b.boxes);
            assert_eq!(a.report.volume, b.report.volume);
        }
    }
}

#[test]
fn inner_points_are_free_of_interference_and_outer_points_violate_a_constraint() {
    let r = Robot::from_toml_str(LEGS).unwrap();
    let o = tilted();
    let q = o.mid();
    let mut rng = Rng::new(11);
    for m in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
        let p = pave(&r, o.clone(), 1.0, m);
        let (mut inner, mut outer, mut interfering) = (0, 0, 0);
        for (b, s, _) in &p.boxes {
            if rng.unit() > 0.05 {
                continue;
            }
            for _ in 0..3 {
                let x = point_in(b, &mut rng);
                let sl = slacks(&r, q, x);
                match s {
                    Status::Inner => {
                        inner += 1;
                        assert!(sl.iter().all(|&v| v >= -1e-7), "{x:?} {sl:?}");
                    }
                    Status::Outer => {
                        outer += 1;
                        assert!(sl.iter().any(|&v| v <= 1e-7), "{x:?} {sl:?}");
                        // Outer by interference alone (the strokes hold there).
                        if sl[..12].iter().all(|&v| v > 0.0) {
                            interfering += 1;
                        }
                    }
                    _ => {}
                }
            }
        }
        assert!(
            inner > 100 && outer > 100 && interfering > 10,
            "{m:?}: {inner} {outer} {interfering}"
        );
    }
}

#[test]
fn a_wider_leg_never_gives_a_larger_volume() {
    let mut prev: Option<(f64, f64)> = None;
    for d in [30.0, 40.0, 45.0, 50.0] {
        let v = pave(&with_diameter(d), tilted(), 4.0, WorkspaceMethod::Contract)
            .report
            .volume;
        if let Some((i, u)) = prev {
            assert!(
                v.inner <= i && v.inner_plus_boundary <= u,
                "{d}: {v:?} vs [{i}, {u}]"
            );
        }
        prev = Some((v.inner, v.inner_plus_boundary));
    }
    let nominal = pave(&Robot::table4(), tilted(), 4.0, WorkspaceMethod::Contract)
        .report
        .volume;
    assert!(prev.unwrap().1 < nominal.inner_plus_boundary);
}

#[test]
fn volume_matches_the_independent_reference() {
    let doc = reference("interference.json");
    assert_eq!(doc["robot"], "robots/table4-legs.toml");
    let f = |k: &str| doc[k].as_f64().unwrap();
    let (lo, hi, est) = (f("lower"), f("upper"), f("estimate"));
    assert!(lo < est && est < hi);
    let v = pave(
        &Robot::from_toml_str(LEGS).unwrap(),
        tilted(),
        1.0,
        WorkspaceMethod::Contract,
    )
    .report
    .volume;
    assert!(
        v.inner <= hi && lo <= v.inner_plus_boundary,
        "[{}, {}] vs [{lo}, {hi}]",
        v.inner,
        v.inner_plus_boundary
    );
    // The midpoint-rule estimate (0.5 mm cells) lies in the certified bracket; without the
    // interference check the inner volume alone would exceed it.
    assert!(
        v.inner <= est && est <= v.inner_plus_boundary,
        "{v:?} vs {est}"
    );
    let nominal = pave(&Robot::table4(), tilted(), 1.0, WorkspaceMethod::Contract)
        .report
        .volume;
    assert!(nominal.inner > est, "{nominal:?} vs {est}");
}

fn refused(toml: &str) -> String {
    match Robot::from_toml_str(toml) {
        Err(e @ (RobotError::Diameter { .. } | RobotError::SharedJointDiameter { .. })) => {
            e.to_string()
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_diameters_are_refused() {
    for (v, msg) in [
        (
            "0",
            "leg_diameter: the leg diameter must be a finite number > 0 mm, got 0",
        ),
        ("-3", "got -3"),
        ("nan", "got NaN"),
        ("inf", "got inf"),
    ] {
        let e = refused(&format!("leg_diameter = {v}\n{TABLE4_TOML}"));
        assert!(e.contains(msg), "{v}: {e}");
        let e = refused(&TABLE4_TOML.replacen(
            "stroke = [454.5, 504.5]",
            &format!("stroke = [454.5, 504.5]\ndiameter = {v}"),
            2,
        ));
        assert!(e.contains("leg 1: the leg diameter"), "{v}: {e}");
    }
    // Legs sharing a joint always interfere.
    let shared = TABLE4_TOML.replacen(
        "base = [132.58, 30.36, 23.10]",
        "base = [92.58, 99.64, 23.10]",
        1,
    );
    let e = refused(&format!(
        "allow_shared_joints = true\nleg_diameter = 10\n{shared}"
    ));
    assert!(e.contains("legs 1 and 2 share their base joint"), "{e}");
}

#[test]
fn the_paper_msfs_refuses_interference() {
    let m = Model::new(
        Robot::from_toml_str(LEGS).unwrap(),
        Orientation::identity(),
        None,
    )
    .unwrap();
    assert!(matches!(
        m.paper_msfs(&gough_robot::PaperOptions::default()),
        Err(ModelError::Option(_))
    ));
}
