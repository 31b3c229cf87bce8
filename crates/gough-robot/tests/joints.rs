//! Passive-joint limits: robot files, exactness of the no-op cases, the semantics of the
//! workspace paving checked with independent f64 kinematics, monotonicity, an independent
//! reference volume, and the refusals.

use gough_core::{IntervalBox, Status};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{
    Model, ModelError, MsfsOptions, Orientation, OrientationSet, Paving, PavingOptions,
    PavingTarget, Robot, RobotError, WorkspaceMethod,
};
use gough_test_support::{reference, Rng};
use proptest::prelude::*;

const JOINTS: &str = include_str!("../../../robots/table4-joints.toml");

/// Table IV with a `[joints]` table of `body`.
fn with_joints(body: &str) -> Robot {
    Robot::from_toml_str(&joints_file(body)).unwrap()
}

fn joints_file(body: &str) -> String {
    TABLE4_TOML.replacen("[[legs]]", &format!("[joints]\n{body}\n\n[[legs]]"), 1)
}

fn modest_box() -> IntervalBox {
    IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap()
}

fn pave_at(
    robot: &Robot,
    o: Orientation,
    region: IntervalBox,
    eps: f64,
    m: WorkspaceMethod,
) -> Paving {
    let model = Model::new(robot.clone(), o, Some(region)).unwrap();
    let mut opts = PavingOptions::new(PavingTarget::Workspace(m));
    opts.eps = eps;
    opts.threads = 2;
    // One level for every robot (the default for robots with limits), so that robots with
    // and without limits are paved alike.
    opts.split_levels = Some(1);
    model.paving(&opts, true, &mut gough_core::Discard).unwrap()
}

fn pave(robot: &Robot, eps: f64) -> Paving {
    pave_at(
        robot,
        Orientation::identity(),
        modest_box(),
        eps,
        WorkspaceMethod::Contract,
    )
}

#[test]
fn a_limit_of_179_9_degrees_and_absent_limits_change_nothing() {
    let nominal = Robot::table4();
    let empty = with_joints("");
    assert!(!empty.has_joint_limits());
    let wide = with_joints(
        "base_max_angle = 179.9\nplatform_axis = [0.3, -0.2, 1]\nplatform_max_angle = 179.9",
    );
    assert!(wide.has_joint_limits());
    for method in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
        let eps = if method == WorkspaceMethod::Plain {
            8.0
        } else {
            4.0
        };
        let o = || Orientation::from_euler_deg(10.0, -5.0, 3.0).unwrap();
        let a = pave_at(&nominal, o(), modest_box(), eps, method);
        for r in [&empty, &wide] {
            let b = pave_at(r, o(), modest_box(), eps, method);
            assert_eq!(a.boxes, b.boxes);
            assert_eq!(a.report.volume, b.report.volume);
        }
    }
    // No limit: the JSON is that of the plain robot.
    assert_eq!(
        serde_json::to_string(&empty).unwrap(),
        serde_json::to_string(&Robot {
            name: empty.name.clone(),
            ..nominal
        })
        .unwrap()
    );
}

/// The angle in degrees between `l` and `v`, in f64 (acos of the normalised dot product).
fn angle(l: [f64; 3], v: [f64; 3]) -> f64 {
    let dot = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
    let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt()
        * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (dot / n).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Slack of every constraint of `p` (positive: holds), f64: strokes in mm, angles in degrees.
fn slacks(r: &Robot, q: [[f64; 3]; 3], p: [f64; 3]) -> Vec<f64> {
    let rot = |v: [f64; 3]| [0, 1, 2].map(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2]);
    let mut out = Vec::new();
    for leg in &r.legs {
        let u = rot(leg.platform);
        let l: [f64; 3] = std::array::from_fn(|k| p[k] + u[k] - leg.base[k]);
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        out.push(len - leg.stroke[0]);
        out.push(leg.stroke[1] - len);
        if let Some(j) = leg.base_joint {
            out.push(j.max_angle - angle(l, j.axis));
        }
        if let Some(j) = leg.platform_joint {
            out.push(j.max_angle - angle(l, rot(j.axis)));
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
fn inner_points_satisfy_every_constraint_and_outer_points_violate_one() {
    let tilted = Robot::from_toml_str(&JOINTS.replacen(
        "base = [92.58, 99.64, 23.10]",
        "base = [92.58, 99.64, 23.10]\nplatform_joint = { axis = [1, 0, -0.1], max_angle = 100 }\n\
         base_joint = { axis = [0.1, 0.05, 1], max_angle = 22 }",
        1,
    ))
    .unwrap();
    let cases = [
        (
            Robot::from_toml_str(JOINTS).unwrap(),
            Orientation::identity(),
        ),
        (tilted, Orientation::from_euler_deg(5.0, -4.0, 8.0).unwrap()),
    ];
    let mut rng = Rng::new(7);
    for (r, o) in cases {
        let q = o.mid();
        for method in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
            let p = pave_at(&r, o.clone(), modest_box(), 8.0, method);
            let (mut inner, mut outer) = (0, 0);
            for (b, s, _) in &p.boxes {
                for _ in 0..4 {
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
                        }
                        _ => {}
                    }
                }
            }
            assert!(
                inner > 100 && outer > 100,
                "{} {method:?}: {inner} {outer}",
                r.name
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Random limits (tilted axes, acute or obtuse), orientation and sub-box of box A: random
    /// points of the Inner boxes of the contract paving satisfy every stroke and joint limit in
    /// independent f64, random points of its Outer boxes (pieces cut off by the cone and shell
    /// contractors included) violate one.
    #[test]
    fn random_limits_inner_and_outer_points(
        base_angle in 8.0f64..40.0,
        platform_angle in prop_oneof![8.0f64..40.0, 95.0f64..130.0],
        base_tilt in prop::array::uniform2(-0.3f64..0.3),
        platform_tilt in prop::array::uniform2(-0.3f64..0.3),
        euler in prop::array::uniform3(-8.0f64..8.0),
        lo in prop::array::uniform3(0.0f64..1.0),
        w in prop::array::uniform3(30.0f64..120.0),
        seed in 0u64..1 << 32,
    ) {
        let r = with_joints(&format!(
            "base_axis = [{}, {}, 1]\nbase_max_angle = {base_angle}\n\
             platform_axis = [{}, {}, 1]\nplatform_max_angle = {platform_angle}",
            base_tilt[0], base_tilt[1], platform_tilt[0], platform_tilt[1]
        ));
        let o = Orientation::from_euler_deg(euler[0], euler[1], euler[2]).unwrap();
        let q = o.mid();
        let a = [(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)];
        let b: Vec<(f64, f64)> = (0..3)
            .map(|k| {
                let (l, h) = a[k];
                let w = w[k].min(h - l);
                let x0 = l + lo[k] * (h - l - w);
                (x0, x0 + w)
            })
            .collect();
        let region = IntervalBox::from_bounds(&b).unwrap();
        let p = pave_at(&r, o, region, 6.0, WorkspaceMethod::Contract);
        let mut rng = Rng::new(seed);
        for (b, s, _) in &p.boxes {
            for _ in 0..2 {
                let x = point_in(b, &mut rng);
                let sl = slacks(&r, q, x);
                match s {
                    Status::Inner => {
                        prop_assert!(sl.iter().all(|&v| v >= -1e-7), "{:?} {:?}", x, sl);
                    }
                    Status::Outer => {
                        prop_assert!(sl.iter().any(|&v| v <= 1e-7), "{:?} {:?}", x, sl);
                    }
                    _ => {}
                }
            }
        }
    }
}

#[test]
fn a_smaller_max_angle_never_gives_a_larger_inner_volume() {
    let mut prev: Option<(f64, f64)> = None;
    for a in [25.0, 20.0, 17.5, 15.0] {
        let r = with_joints(&format!("base_max_angle = {a}\nplatform_max_angle = {a}"));
        let v = pave(&r, 4.0).report.volume;
        if let Some((i, u)) = prev {
            assert!(
                v.inner <= i && v.inner_plus_boundary <= u,
                "{a}: {v:?} vs [{i}, {u}]"
            );
        }
        prev = Some((v.inner, v.inner_plus_boundary));
    }
    let nominal = pave(&Robot::table4(), 4.0).report.volume;
    assert!(prev.unwrap().0 < nominal.inner);
}

#[test]
fn volume_matches_the_independent_reference() {
    let doc = reference("joints.json");
    assert_eq!(doc["robot"], "robots/table4-joints.toml");
    let (lo, hi) = (
        doc["lower"].as_f64().unwrap(),
        doc["upper"].as_f64().unwrap(),
    );
    assert!(lo < hi);
    let v = pave(&Robot::from_toml_str(JOINTS).unwrap(), 2.0)
        .report
        .volume;
    assert!(
        v.inner <= hi && lo <= v.inner_plus_boundary,
        "[{}, {}] vs [{lo}, {hi}]",
        v.inner,
        v.inner_plus_boundary
    );
}

fn refused(toml: &str) -> String {
    match Robot::from_toml_str(toml) {
        Err(e @ RobotError::JointLimit { .. }) => e.to_string(),
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_limits_are_refused() {
    for (body, msg) in [
        (
            "base_max_angle = 0",
            "joints.base: max_angle must be in (0, 180)",
        ),
        ("base_max_angle = 180", "max_angle must be in (0, 180)"),
        ("platform_max_angle = -5", "joints.platform: max_angle"),
        ("base_max_angle = nan", "max_angle must be in (0, 180)"),
        (
            "base_axis = [0, 0, 0]\nbase_max_angle = 20",
            "joints.base: axis has zero length",
        ),
        (
            "platform_axis = [0, inf, 1]",
            "joints.platform: axis [0.0, inf, 1.0] has a non-finite value",
        ),
    ] {
        let e = refused(&joints_file(body));
        assert!(e.contains(msg), "{body}: {e}");
    }
    let leg = |t: &str| {
        TABLE4_TOML.replacen(
            "stroke = [454.5, 504.5]",
            &format!("stroke = [454.5, 504.5]\n{t}"),
            2,
        )
    };
    let e = refused(&leg("base_joint = { axis = [0, 0, 0], max_angle = 30 }"));
    assert!(
        e.starts_with("leg 1: base_joint: axis has zero length"),
        "{e}"
    );
    let e = refused(&leg("platform_joint = { max_angle = 200 }"));
    assert!(e.starts_with("leg 1: platform_joint: max_angle"), "{e}");
    assert!(matches!(
        Robot::from_toml_str(&leg("base_joint = { angle = 30 }")),
        Err(RobotError::Toml(_))
    ));
    assert!(matches!(
        Robot::from_toml_str(&joints_file("base_angle = 30")),
        Err(RobotError::Toml(_))
    ));
}

#[test]
fn leg_tables_override_the_defaults_and_json_round_trips() {
    let r = Robot::from_toml_str(&JOINTS.replacen(
        "stroke = [454.5, 504.5]",
        "stroke = [454.5, 504.5]\nbase_joint = { max_angle = 30 }\nplatform_joint = { axis = [1, 0, 0] }",
        1,
    ))
    .unwrap();
    let b = r.legs[0].base_joint.unwrap();
    assert_eq!((b.axis, b.max_angle), ([0.0, 0.0, 1.0], 30.0));
    let p = r.legs[0].platform_joint.unwrap();
    assert_eq!((p.axis, p.max_angle), ([1.0, 0.0, 0.0], 20.0));
    assert_eq!(r.legs[1].base_joint.unwrap().max_angle, 20.0);
    // Only a platform default: the base joint is free.
    let only = with_joints("platform_max_angle = 20");
    assert!(only
        .legs
        .iter()
        .all(|l| l.base_joint.is_none() && l.platform_joint.is_some()));
    let text = serde_json::to_string(&r).unwrap();
    assert!(
        text.contains("\"base_joint\":{\"axis\":[0.0,0.0,1.0],\"max_angle\":30.0}"),
        "{text}"
    );
    let back: Robot = serde_json::from_str(&text).unwrap();
    assert_eq!(back, r);
    let p = pave(&r, 16.0);
    let back: Paving = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back.report.robot, r);
}

#[test]
fn analyses_that_ignore_the_limits_refuse_them() {
    let r = Robot::from_toml_str(JOINTS).unwrap();
    let joints =
        |e: &ModelError| matches!(e, ModelError::Option(s) if s.contains("passive-joint limits"));
    let m = Model::new(r.clone(), Orientation::identity(), None).unwrap();
    // The certified MSFS honours them (see tests/msfs_limits.rs).
    assert!(m.msfs(&MsfsOptions::default()).is_ok());
    let e = m
        .paper_msfs(&gough_robot::PaperOptions::default())
        .unwrap_err();
    assert!(joints(&e), "{e}");
    let set = OrientationSet::parse_euler_range("-5:5,-5:5,0:0").unwrap();
    // Pavings over a set honour them (below), and so does the MSFS over a set (see
    // tests/msfs_set_limits.rs).
    let m = Model::with_orientation_set(r.clone(), set, gough_robot::SetMode::Total, None).unwrap();
    let quick = MsfsOptions {
        max_boxes: 50,
        ..MsfsOptions::default()
    };
    assert!(m.msfs(&quick).is_ok());
    // The orientation workspace honours them (see tests/orientation_ws.rs).
    assert!(gough_robot::orientation_ws::orientation_workspace(
        &r,
        [0.0, 0.0, 520.0],
        &gough_robot::orientation_ws::OrientationWsOptions::new(
            gough_robot::orientation_ws::Shape::Box { psi: 0.0 },
        ),
    )
    .is_ok());
}

/// A member of a family: every value drawn in its bounds, the joint limits kept.
fn member(r: &Robot, rng: &mut Rng) -> Robot {
    let legs = r
        .legs
        .iter()
        .map(|l| {
            let b = l.bounds();
            let mut draw = |[lo, hi]: [f64; 2]| rng.range(lo, hi);
            let mut m = gough_robot::Leg::exact(
                b.base.map(&mut draw),
                b.platform.map(&mut draw),
                b.stroke.map(&mut draw),
            );
            m.base_joint = l.base_joint;
            m.platform_joint = l.platform_joint;
            m
        })
        .collect();
    Robot::from_legs("member".into(), legs, true).unwrap()
}

#[test]
fn a_family_with_limits_holds_for_sampled_members() {
    let family = include_str!("../../../robots/table4-tolerances.toml");
    let r = Robot::from_toml_str(&family.replacen(
        "[[legs]]",
        "[joints]\nbase_max_angle = 20\nplatform_axis = [0.1, 0, 1]\nplatform_max_angle = 22\n\n[[legs]]",
        1,
    ))
    .unwrap();
    assert!(r.is_family() && r.has_joint_limits());
    let o = Orientation::from_euler_deg(3.0, -2.0, 5.0).unwrap();
    let q = o.mid();
    let p = pave_at(&r, o, modest_box(), 8.0, WorkspaceMethod::Contract);
    let mut rng = Rng::new(11);
    let (mut inner, mut outer) = (0, 0);
    for (b, s, _) in &p.boxes {
        if *s == Status::Boundary {
            continue;
        }
        let m = member(&r, &mut rng);
        let x = point_in(b, &mut rng);
        let sl = slacks(&m, q, x);
        if *s == Status::Inner {
            inner += 1;
            assert!(sl.iter().all(|&v| v >= -1e-7), "{x:?} {sl:?}");
        } else {
            outer += 1;
            assert!(sl.iter().any(|&v| v <= 1e-7), "{x:?} {sl:?}");
        }
    }
    assert!(inner > 100 && outer > 100, "{inner} {outer}");
}

#[test]
fn total_pavings_over_a_set_honour_the_limits() {
    let r = Robot::from_toml_str(JOINTS).unwrap();
    let set = OrientationSet::parse_euler_range("-2:2,-2:2,-2:2").unwrap();
    let pave_set = |robot: &Robot| pave_over_set(robot, set, gough_robot::SetMode::Total);
    let p = pave_set(&r);
    // Points of Inner boxes satisfy every constraint at orientations drawn in the set.
    let mut rng = Rng::new(21);
    let mut inner = 0;
    for (b, s, _) in &p.boxes {
        if *s != Status::Inner {
            continue;
        }
        inner += 1;
        for _ in 0..3 {
            let x = point_in(b, &mut rng);
            let a = [0, 1, 2].map(|_| rng.range(-2.0, 2.0));
            let q = Orientation::from_euler_deg(a[0], a[1], a[2]).unwrap().mid();
            let sl = slacks(&r, q, x);
            assert!(sl.iter().all(|&v| v >= -1e-7), "{x:?} {a:?} {sl:?}");
        }
    }
    assert!(inner > 50, "{inner}");
    // T with limits ⊆ T without them, and ⊆ W(identity) with them.
    let v = p.report.volume;
    let free = pave_set(&Robot::table4()).report.volume;
    let one = pave(&r, 8.0).report.volume;
    assert!(
        v.inner_plus_boundary <= free.inner_plus_boundary,
        "{v:?} {free:?}"
    );
    assert!(v.inner <= one.inner_plus_boundary, "{v:?} {one:?}");
    assert!(
        v.inner_plus_boundary < free.inner,
        "the limits cut the total workspace"
    );
}

/// The largest smallest-slack over the orientations of `[-2, 2]³` (a 9³ grid, then a compass
/// search from the best), f64.
fn best_slack(r: &Robot, x: [f64; 3]) -> f64 {
    let f = |a: [f64; 3]| {
        let q = Orientation::from_euler_deg(a[0], a[1], a[2]).unwrap().mid();
        slacks(r, q, x).into_iter().fold(f64::INFINITY, f64::min)
    };
    let mut best = (f64::NEG_INFINITY, [0.0; 3]);
    for i in 0..9 {
        for j in 0..9 {
            for k in 0..9 {
                let a = [i, j, k].map(|v| -2.0 + 0.5 * f64::from(v));
                let v = f(a);
                if v > best.0 {
                    best = (v, a);
                }
            }
        }
    }
    let mut step = 0.25;
    while step > 1e-4 {
        let mut moved = false;
        for d in 0..6 {
            let mut a = best.1;
            a[d / 2] = (a[d / 2] + if d % 2 == 0 { step } else { -step }).clamp(-2.0, 2.0);
            let v = f(a);
            if v > best.0 {
                best = (v, a);
                moved = true;
            }
        }
        if !moved {
            step /= 2.0;
        }
    }
    best.0
}

#[test]
fn inclusive_pavings_over_a_set_honour_the_limits() {
    let r = Robot::from_toml_str(JOINTS).unwrap();
    let set = OrientationSet::parse_euler_range("-2:2,-2:2,-2:2").unwrap();
    let pave_set = |robot: &Robot| pave_over_set(robot, set, gough_robot::SetMode::Inclusive);
    let p = pave_set(&r);
    // Points of Inner boxes are feasible at some orientation of the set.
    let inner: Vec<_> = p
        .boxes
        .iter()
        .filter(|(_, s, _)| *s == Status::Inner)
        .map(|(b, _, _)| b)
        .collect();
    assert!(inner.len() > 20, "{}", inner.len());
    for b in inner.iter().step_by(inner.len() / 20) {
        let m = b.midpoint();
        let s = best_slack(&r, [m[0], m[1], m[2]]);
        assert!(s >= -1e-6, "{m:?}: {s}");
    }
    // I with limits ⊆ I without them; W(identity) with limits ⊆ I with limits.
    let v = p.report.volume;
    let free = pave_set(&Robot::table4()).report.volume;
    let one = pave(&r, 8.0).report.volume;
    assert!(v.inner <= free.inner_plus_boundary, "{v:?} {free:?}");
    assert!(one.inner <= v.inner_plus_boundary, "{v:?} {one:?}");
}

/// A paving over `set` in `mode`, box A, eps 8.
fn pave_over_set(robot: &Robot, set: OrientationSet, mode: gough_robot::SetMode) -> Paving {
    let m = Model::with_orientation_set(robot.clone(), set, mode, Some(modest_box())).unwrap();
    let mut opts = PavingOptions::new(PavingTarget::Workspace(WorkspaceMethod::Contract));
    opts.eps = 8.0;
    opts.threads = 2;
    m.paving(&opts, true, &mut gough_core::Discard).unwrap()
}
