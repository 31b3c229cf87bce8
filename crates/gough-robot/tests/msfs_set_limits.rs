//! The certified MSFS over an orientation set with pose limits: the independent reference
//! (`msfs_set_limits.json`) lies in the brackets, points of the proved balls meet every
//! constraint at sampled orientations of the set (independent f64 kinematics), limits that
//! never bind change nothing, and a tighter limit never admits a larger ball.

use gough_robot::{
    Active, CertifiedResult, Model, MsfsOptions, MsfsReport, MsfsResult, OrientationSet, Robot,
    SetMode,
};
use gough_test_support::geom::{euler_zyx as rot, mul, segment_distance_grid};
use gough_test_support::{reference, Rng};

const JOINTS: &str = include_str!("../../../robots/table4-joints.toml");
const LEGS: &str = include_str!("../../../robots/table4-legs.toml");

fn joints(alpha: f64) -> Robot {
    Robot::from_toml_str(&JOINTS.replace("max_angle = 20", &format!("max_angle = {alpha}")))
        .unwrap()
}

fn run(robot: Robot, set: OrientationSet, opts: &MsfsOptions) -> MsfsReport {
    Model::with_orientation_set(robot, set, SetMode::Total, None)
        .unwrap()
        .msfs(opts)
        .unwrap()
}

fn certified(r: &MsfsReport) -> &CertifiedResult {
    match &r.result {
        MsfsResult::Certified(c) => c,
        MsfsResult::Paper(_) => panic!("certified"),
    }
}

fn bracket(r: &MsfsReport) -> (f64, f64) {
    let rad = certified(r).radius.as_ref().expect("a radius");
    (rad.lo, rad.hi.expect("hi"))
}

fn angle(l: [f64; 3], v: [f64; 3]) -> f64 {
    let dot = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
    let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt()
        * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (dot / n).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Stroke (mm) and joint-angle (degrees) slacks at `p` and rotation `q` (positive: holds).
fn slacks(r: &Robot, q: [[f64; 3]; 3], p: [f64; 3]) -> Vec<f64> {
    let mut out = Vec::new();
    for leg in &r.legs {
        let u = mul(q, leg.platform);
        let l: [f64; 3] = std::array::from_fn(|k| p[k] + u[k] - leg.base[k]);
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        out.push(len - leg.stroke[0]);
        out.push(leg.stroke[1] - len);
        if let Some(j) = leg.base_joint {
            out.push(j.max_angle - angle(l, j.axis));
        }
        if let Some(j) = leg.platform_joint {
            out.push(j.max_angle - angle(l, mul(q, j.axis)));
        }
    }
    out
}

fn euler_set(v: &serde_json::Value) -> OrientationSet {
    let r: Vec<[f64; 2]> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|e| [e[0].as_f64().unwrap(), e[1].as_f64().unwrap()])
        .collect();
    OrientationSet::euler_range(r[0], r[1], r[2]).unwrap()
}

fn robot_file(path: &str) -> Robot {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Robot::from_file(&root.join(path)).unwrap()
}

#[test]
fn joint_limited_set_balls_match_the_independent_reference() {
    let doc = reference("msfs_set_limits.json");
    let mut rng = Rng::new(11);
    let mut seen = 0;
    for case in doc["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        if !id.starts_with("joints") {
            continue;
        }
        seen += 1;
        let set = match case.get("euler_range") {
            Some(e) if !e.is_null() => euler_set(e),
            _ => {
                let t = &case["tilt_torsion"];
                let tor = &t["torsion"];
                OrientationSet::tilt_torsion(
                    t["tilt_max"].as_f64().unwrap(),
                    [tor[0].as_f64().unwrap(), tor[1].as_f64().unwrap()],
                )
                .unwrap()
            }
        };
        let robot = robot_file(case["robot"].as_str().unwrap());
        let r = run(robot.clone(), set, &MsfsOptions::default());
        let c = certified(&r);
        let (lo, hi) = bracket(&r);
        let (value, upper) = (
            case["value"].as_f64().unwrap(),
            case["upper"].as_f64().unwrap(),
        );
        assert!(r.converged() && hi - lo <= 1e-6, "{id}: [{lo}, {hi}]");
        assert!(
            lo <= upper && value <= hi + 1e-9,
            "{id}: [{lo}, {hi}] vs reference {value} (<= {upper})"
        );
        // A joint limit touches, at an orientation of the set.
        assert!(
            c.constraints.iter().any(|a| matches!(
                a,
                Active::PlatformJoint {
                    orientation: Some(_),
                    ..
                } | Active::BaseJoint {
                    orientation: Some(_),
                    ..
                }
            )),
            "{id}: {:?}",
            c.constraints
        );
        // Points of the proved ball meet every constraint at sampled orientations of the set.
        let centre = r.center().unwrap();
        let b = set.angles();
        for _ in 0..400 {
            let a: [f64; 3] = std::array::from_fn(|k| rng.range(b[k][0], b[k][1]));
            let q = set.matrix_f64(a);
            let u = rng.in_ball();
            let p = [0, 1, 2].map(|k| centre[k] + lo * u[k]);
            let s = slacks(&robot, q, p);
            assert!(s.iter().all(|&v| v >= -1e-7), "{id}: {p:?} at {a:?}: {s:?}");
        }
        // The matrices of an Euler set agree with the independent rotation.
        if case.get("euler_range").is_some_and(|e| !e.is_null()) {
            let q = set.matrix_f64([1.0, -0.5, 0.0]);
            let e = rot([1.0, -0.5, 0.0]);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((q[i][j] - e[i][j]).abs() < 1e-12);
                }
            }
        }
    }
    assert!(seen >= 3);
}

#[test]
fn set_limits_that_never_bind_change_nothing() {
    let set = || OrientationSet::euler_range([-2.0, 2.0], [-2.0, 2.0], [0.0, 0.0]).unwrap();
    let opts = MsfsOptions::default();
    let nominal = bracket(&run(Robot::table4(), set(), &opts));
    for robot in [
        joints(179.9),
        Robot::from_toml_str(&LEGS.replace("leg_diameter = 45", "leg_diameter = 1e-6")).unwrap(),
    ] {
        let (lo, hi) = bracket(&run(robot, set(), &opts));
        assert!(
            (lo - nominal.0).abs() <= 1e-6 && (hi - nominal.1).abs() <= 1e-6,
            "[{lo}, {hi}] vs {nominal:?}"
        );
    }
}

#[test]
fn a_tighter_joint_limit_never_admits_a_larger_ball_over_a_set() {
    let set = || OrientationSet::euler_range([0.0, 3.0], [0.0, 3.0], [0.0, 0.0]).unwrap();
    let opts = MsfsOptions {
        tol: 1e-4,
        ..MsfsOptions::default()
    };
    let mut last_hi = f64::INFINITY;
    for alpha in [16.0, 13.0, 12.0, 11.5] {
        let (lo, hi) = bracket(&run(joints(alpha), set(), &opts));
        assert!(
            lo <= last_hi,
            "{alpha}: lo {lo} above the looser limit's hi {last_hi}"
        );
        last_hi = hi;
    }
    // The limit binds: below the plain robot's ball.
    let plain = bracket(&run(Robot::table4(), set(), &opts));
    assert!(last_hi < plain.0, "{last_hi} vs {plain:?}");
}

#[test]
fn an_interference_limited_set_ball_matches_the_reference_and_is_free_of_interference() {
    let doc = reference("msfs_set_limits.json");
    let case = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "legs_euler19_21")
        .expect("the interference case");
    let set = euler_set(&case["euler_range"]);
    let robot = robot_file(case["robot"].as_str().unwrap());
    let opts = MsfsOptions {
        tol: 1e-3,
        ..MsfsOptions::default()
    };
    let r = run(robot.clone(), set, &opts);
    let (lo, hi) = bracket(&r);
    let value = case["value"].as_f64().unwrap();
    assert!(r.converged() && hi - lo <= 1e-3, "[{lo}, {hi}]");
    assert!(lo <= value && value <= hi + 1e-9, "[{lo}, {hi}] vs {value}");
    // Interference binds: the robot without leg diameters admits a larger ball.
    let plain = bracket(&run(Robot::table4(), set, &opts));
    assert!(hi < plain.0, "[{lo}, {hi}] vs {plain:?}");
    // Sampled points of the ball at sampled orientations: every leg pair clears its reach
    // (the grid distance is at most ~1e-3 above the true one), every stroke holds.
    let centre = r.center().unwrap();
    let b = set.angles();
    let mut rng = Rng::new(12);
    let d = robot.legs[0].diameter.unwrap();
    for _ in 0..60 {
        let a: [f64; 3] = std::array::from_fn(|k| rng.range(b[k][0], b[k][1]));
        let q = rot(a);
        let u = rng.on_sphere();
        let p = [0, 1, 2].map(|k| centre[k] + lo * u[k]);
        let s = slacks(&robot, q, p);
        assert!(s.iter().all(|&v| v >= -1e-7), "{p:?} at {a:?}: {s:?}");
        let tops: Vec<[f64; 3]> = robot
            .legs
            .iter()
            .map(|l| {
                let w = mul(q, l.platform);
                [0, 1, 2].map(|k| p[k] + w[k])
            })
            .collect();
        for i in 0..6 {
            for j in i + 1..6 {
                let dist = segment_distance_grid(
                    robot.legs[i].base,
                    tops[i],
                    robot.legs[j].base,
                    tops[j],
                    4000,
                );
                assert!(dist >= d - 1e-6, "legs {i}-{j}: {dist} at {p:?}, {a:?}");
            }
        }
    }
}
