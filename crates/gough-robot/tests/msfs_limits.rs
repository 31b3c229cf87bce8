//! The certified MSFS with pose limits: balls limited by passive-joint limits against an
//! independent reference, points of the proved balls checked with independent f64 kinematics
//! (joint angles and an independent segment distance), and the no-op cases.

use gough_robot::{Active, Model, MsfsOptions, MsfsResult, Orientation, Robot};
use gough_test_support::geom::{dot, mul as rot, segment_distance_grid, sub};
use gough_test_support::{reference, Rng};

const JOINTS: &str = include_str!("../../../robots/table4-joints.toml");
const LEGS: &str = include_str!("../../../robots/table4-legs.toml");

fn joints(alpha: f64) -> Robot {
    Robot::from_toml_str(&JOINTS.replace("max_angle = 20", &format!("max_angle = {alpha}")))
        .unwrap()
}

fn euler(e: &serde_json::Value) -> Orientation {
    let v: Vec<f64> = e
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Orientation::from_euler_deg(v[0], v[1], v[2]).unwrap()
}

struct Ball {
    center: [f64; 3],
    lo: f64,
    hi: f64,
    converged: bool,
    constraints: Vec<Active>,
    relevant: bool,
}

fn msfs(robot: Robot, o: Orientation, opts: &MsfsOptions) -> Ball {
    let m = Model::new(robot, o, None).unwrap();
    let r = m.msfs(opts).unwrap();
    let MsfsResult::Certified(c) = r.result else {
        panic!("certified")
    };
    let rad = c.radius.unwrap();
    Ball {
        center: c.center.unwrap(),
        lo: rad.lo,
        hi: rad.hi.unwrap(),
        converged: c.converged,
        constraints: c.constraints,
        relevant: c.singular_relevant,
    }
}

fn angle(l: [f64; 3], v: [f64; 3]) -> f64 {
    let dot = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
    let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt()
        * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (dot / n).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Stroke and joint-angle slacks at `p` (mm and degrees; positive: holds).
fn joint_slacks(r: &Robot, q: [[f64; 3]; 3], p: [f64; 3]) -> Vec<f64> {
    let mut out = Vec::new();
    for leg in &r.legs {
        let u = rot(q, leg.platform);
        let l: [f64; 3] = std::array::from_fn(|k| p[k] + u[k] - leg.base[k]);
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        out.push(len - leg.stroke[0]);
        out.push(leg.stroke[1] - len);
        if let Some(j) = leg.base_joint {
            out.push(j.max_angle - angle(l, j.axis));
        }
        if let Some(j) = leg.platform_joint {
            out.push(j.max_angle - angle(l, rot(q, j.axis)));
        }
    }
    out
}

fn in_ball(c: [f64; 3], r: f64, rng: &mut Rng) -> [f64; 3] {
    let u = rng.in_ball();
    [0, 1, 2].map(|k| c[k] + r * u[k])
}

#[test]
fn joint_limited_balls_match_the_independent_reference() {
    let doc = reference("msfs_joints.json");
    let mut rng = Rng::new(3);
    for case in doc["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let alpha = case["max_angle_deg"].as_f64().unwrap();
        let value = case["value"].as_f64().unwrap();
        let upper = case["upper"].as_f64().unwrap();
        let o = euler(&case["euler_deg"]);
        let robot = joints(alpha);
        let b = msfs(robot.clone(), o.clone(), &MsfsOptions::default());
        // The reference omits det J = 0: the certified run proves it irrelevant.
        assert!(!b.relevant, "{id}");
        assert!(
            b.converged && b.hi - b.lo <= 1e-6,
            "{id}: [{}, {}]",
            b.lo,
            b.hi
        );
        assert!(
            b.lo <= upper && value <= b.hi,
            "{id}: [{}, {}] vs reference {value} (<= {upper})",
            b.lo,
            b.hi
        );
        // Limited by a joint: the nominal robot's ball is larger, and a joint touches.
        assert!(b.hi < 24.9, "{id}: {}", b.hi);
        assert!(
            b.constraints
                .iter()
                .any(|a| matches!(a, Active::BaseJoint { .. } | Active::PlatformJoint { .. })),
            "{id}: {:?}",
            b.constraints
        );
        // Points of the proved ball satisfy every constraint.
        let q = o.mid();
        for _ in 0..2000 {
            let p = in_ball(b.center, b.lo, &mut rng);
            let s = joint_slacks(&robot, q, p);
            assert!(s.iter().all(|&v| v >= -1e-7), "{id}: {p:?} {s:?}");
        }
    }
}

#[test]
fn limits_that_never_bind_reproduce_the_nominal_ball() {
    let o = || Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap();
    let nominal = msfs(Robot::table4(), o(), &MsfsOptions::default());
    for robot in [
        joints(179.9),
        Robot::from_toml_str(&LEGS.replace("leg_diameter = 45", "leg_diameter = 1e-6")).unwrap(),
    ] {
        let b = msfs(robot, o(), &MsfsOptions::default());
        assert!(b.converged);
        assert!(
            (b.lo - nominal.lo).abs() <= 1e-6 && (b.hi - nominal.hi).abs() <= 1e-6,
            "[{}, {}] vs [{}, {}]",
            b.lo,
            b.hi,
            nominal.lo,
            nominal.hi
        );
    }
}

#[test]
fn interference_limited_balls_match_the_reference_and_are_free_of_interference() {
    let robot = Robot::from_toml_str(LEGS).unwrap();
    let o = Orientation::from_euler_deg(20.0, 20.0, 0.0).unwrap();
    let b = msfs(robot.clone(), o.clone(), &MsfsOptions::default());
    let nominal = msfs(Robot::table4(), o.clone(), &MsfsOptions::default());
    assert!(b.converged && b.hi < nominal.lo, "[{}, {}]", b.lo, b.hi);
    // The independent reference (distance to a union of balls, checked by a direct
    // constrained minimisation) lies in the certified bracket.
    let doc = reference("msfs_interference.json");
    let (value, upper) = (
        doc["value"].as_f64().unwrap(),
        doc["upper"].as_f64().unwrap(),
    );
    assert!(
        b.lo <= upper && value <= b.hi + 1e-9 && b.lo <= value + 1e-6,
        "[{}, {}] vs {value} (<= {upper})",
        b.lo,
        b.hi
    );
    assert!(
        b.constraints
            .iter()
            .any(|a| matches!(a, Active::Interference { legs: [4, 5], .. })),
        "{:?}",
        b.constraints
    );
    let q = o.mid();
    let mut rng = Rng::new(5);
    for _ in 0..60 {
        let p = in_ball(b.center, b.lo, &mut rng);
        let tops = tops(&robot, q, p);
        for i in 0..6 {
            let len = dot(
                sub(tops[i], robot.legs[i].base),
                sub(tops[i], robot.legs[i].base),
            )
            .sqrt();
            assert!(
                (454.5 - 1e-7..=504.5 + 1e-7).contains(&len),
                "{p:?} leg {i}: {len}"
            );
            for j in i + 1..6 {
                let d = segment_distance_grid(
                    robot.legs[i].base,
                    tops[i],
                    robot.legs[j].base,
                    tops[j],
                    20_000,
                );
                assert!(d >= 45.0 - 1e-7, "{p:?} legs {i}-{j}: {d}");
            }
        }
    }
}

/// A random member of a family: every value drawn in its interval.
fn member(r: &Robot, rng: &mut Rng) -> Robot {
    let mut m = r.clone();
    for leg in &mut m.legs {
        let b = leg.bounds();
        leg.base = std::array::from_fn(|k| rng.range(b.base[k][0], b.base[k][1]));
        leg.platform = std::array::from_fn(|k| rng.range(b.platform[k][0], b.platform[k][1]));
        leg.stroke = std::array::from_fn(|k| rng.range(b.stroke[k][0], b.stroke[k][1]));
        leg.bounds = None;
    }
    m
}

/// The platform joints `p + Q b_i` of the exact robot `m`.
fn tops(m: &Robot, q: [[f64; 3]; 3], p: [f64; 3]) -> Vec<[f64; 3]> {
    m.legs
        .iter()
        .map(|l| {
            let u = rot(q, l.platform);
            [p[0] + u[0], p[1] + u[1], p[2] + u[2]]
        })
        .collect()
}

/// Every two legs of the exact robot `m` at `(q, p)` at least `reach` apart (grid segment
/// distance).
fn assert_legs_apart(m: &Robot, q: [[f64; 3]; 3], p: [f64; 3], reach: f64) {
    let tops = tops(m, q, p);
    for i in 0..6 {
        for j in i + 1..6 {
            let d = segment_distance_grid(m.legs[i].base, tops[i], m.legs[j].base, tops[j], 20_000);
            assert!(d >= reach - 1e-7, "{p:?} legs {i}-{j}: {d}");
        }
    }
}

#[test]
fn the_example_robot_gives_a_robust_ball_free_of_every_limit() {
    let robot = Robot::from_toml_str(include_str!("../../../robots/table4-real.toml")).unwrap();
    assert!(robot.is_family() && robot.has_joint_limits() && robot.has_interference_check());
    let o = Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap();
    let b = msfs(robot.clone(), o.clone(), &MsfsOptions::default());
    assert!(b.converged, "[{}, {}]", b.lo, b.hi);
    // Smaller than the joint-free family's ball: a joint limit binds.
    let free = Robot::from_toml_str(
        &include_str!("../../../robots/table4-real.toml")
            .replace("base_max_angle = 20", "")
            .replace("platform_max_angle = 25", ""),
    )
    .unwrap();
    let f = msfs(free, o.clone(), &MsfsOptions::default());
    assert!(b.hi < f.lo, "[{}, {}] vs [{}, {}]", b.lo, b.hi, f.lo, f.hi);
    assert!(
        b.constraints
            .iter()
            .any(|a| matches!(a, Active::BaseJoint { .. } | Active::PlatformJoint { .. })),
        "{:?}",
        b.constraints
    );
    let q = o.mid();
    let mut rng = Rng::new(9);
    for _ in 0..40 {
        let m = member(&robot, &mut rng);
        let p = in_ball(b.center, b.lo, &mut rng);
        let s = joint_slacks(&m, q, p);
        assert!(s.iter().all(|&v| v >= -1e-7), "{p:?} {s:?}");
        assert_legs_apart(&m, q, p, 30.0);
    }
}

#[test]
fn a_family_with_thick_legs_closes_its_bracket_near_the_nominal_ball() {
    // Table IV with 45 mm legs at (20°, 20°, 0°), where legs 4-5 touch the ball, and every
    // joint coordinate within ±1e-3 mm: the robust ball lies below the nominal one, within
    // what 1e-3 mm moves of the joints can take away, and is free of interference for
    // sampled members.
    let (head, legs) = LEGS.split_at(LEGS.find("[[legs]]").unwrap());
    let family = Robot::from_toml_str(&format!(
        "{head}\n[tolerance]\nbase = 1e-3\nplatform = 1e-3\n\n{legs}"
    ))
    .unwrap();
    let nominal = Robot::from_toml_str(LEGS).unwrap();
    let o = Orientation::from_euler_deg(20.0, 20.0, 0.0).unwrap();
    let opts = MsfsOptions {
        tol: 1e-3,
        ..MsfsOptions::default()
    };
    let n = msfs(nominal, o.clone(), &opts);
    let f = msfs(family.clone(), o.clone(), &opts);
    assert!(
        n.converged && f.converged,
        "[{}, {}] [{}, {}]",
        n.lo,
        n.hi,
        f.lo,
        f.hi
    );
    assert!(
        f.hi <= n.hi + 1e-9 && f.lo >= n.lo - 0.05,
        "[{}, {}] vs [{}, {}]",
        f.lo,
        f.hi,
        n.lo,
        n.hi
    );
    assert!(
        f.constraints
            .iter()
            .any(|a| matches!(a, Active::Interference { .. })),
        "{:?}",
        f.constraints
    );
    let q = o.mid();
    let mut rng = Rng::new(21);
    for _ in 0..40 {
        let m = member(&family, &mut rng);
        let p = in_ball(f.center, f.lo, &mut rng);
        assert_legs_apart(&m, q, p, 45.0);
    }
}
