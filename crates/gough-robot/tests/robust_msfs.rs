//! The robust MSFS of a family of robots (manufacturing tolerances): the largest ball in the
//! workspace of every member and free of the singular poses of every member. Checked against
//! an independent reference (a Lipschitz grid search in Python), the nominal robot for a zero or
//! tiny tolerance, monotonicity in the tolerance, random members and points of the ball with
//! independent f64 kinematics, and a rotated orientation.

use gough_core::IntervalBox;
use gough_robot::model::{CertifiedResult, MsfsResult};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{Model, MsfsOptions, Orientation, Robot};
use gough_test_support::geom::euler_zyx as rot;
use gough_test_support::{reference, Rng};

const FAMILY: &str = include_str!("../../../robots/table4-tolerances.toml");

fn with_tolerance(base: f64, platform: f64, stroke: f64) -> Robot {
    Robot::from_toml_str(&format!(
        "{TABLE4_TOML}\n[tolerance]\nbase = {base:?}\nplatform = {platform:?}\nstroke = {stroke:?}\n"
    ))
    .unwrap()
}

fn certified(robot: &Robot, o: Orientation, opts: &MsfsOptions) -> CertifiedResult {
    let m = Model::new(robot.clone(), o, None).unwrap();
    match m.msfs(opts).unwrap().result {
        MsfsResult::Certified(c) => c,
        MsfsResult::Paper(_) => unreachable!(),
    }
}

fn bracket(c: &CertifiedResult) -> (f64, f64) {
    let r = c.radius.expect("a bracket");
    (r.lo, r.hi.unwrap())
}

type Member = [([f64; 3], [f64; 3], [f64; 2]); 6];

/// A member of the family: each value uniform in its bounds, or one of its ends.
fn member(r: &Robot, rng: &mut Rng) -> Member {
    let mut pick = |[lo, hi]: [f64; 2]| match rng.next_u64() % 3 {
        0 => lo,
        1 => hi,
        _ => rng.range(lo, hi).clamp(lo, hi),
    };
    std::array::from_fn(|i| {
        let b = r.legs[i].bounds();
        (
            b.base.map(&mut pick),
            b.platform.map(&mut pick),
            b.stroke.map(&mut pick),
        )
    })
}

/// Leg vectors `l_i = p + Q b_i − a_i` of a member.
fn legs(m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> [[f64; 3]; 6] {
    m.map(|(a, b, _)| {
        std::array::from_fn(|r| p[r] + (0..3).map(|k| q[r][k] * b[k]).sum::<f64>() - a[r])
    })
}

/// det J of a member in f64 (rows `[l_i, (Q b_i) × l_i]`, Gaussian elimination).
fn det_j(m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let l = legs(m, q, p);
    let mut a: [[f64; 6]; 6] = std::array::from_fn(|i| {
        let u: [f64; 3] = std::array::from_fn(|r| (0..3).map(|k| q[r][k] * m[i].1[k]).sum());
        let v = l[i];
        [
            v[0],
            v[1],
            v[2],
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    });
    let mut det = 1.0;
    for c in 0..6 {
        let p = (c..6)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        if p != c {
            a.swap(p, c);
            det = -det;
        }
        det *= a[c][c];
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
        }
    }
    det
}

/// Random members and random points of `B(c, r)` (and its surface): every leg length within
/// the member's strokes (f64, with `slack`), and det J of one sign over the points.
fn check_ball(robot: &Robot, euler: [f64; 3], c: [f64; 3], r: f64, seed: u64) {
    const SLACK: f64 = 1e-9;
    let q = rot(euler);
    let mut rng = Rng::new(seed);
    for _ in 0..200 {
        let m = member(robot, &mut rng);
        let mut sign = 0.0;
        for s in 0..200 {
            let d = if s % 2 == 0 {
                rng.on_sphere()
            } else {
                rng.in_ball()
            };
            let p = [0, 1, 2].map(|k| c[k] + r * d[k]);
            for (i, l) in legs(&m, &q, p).iter().enumerate() {
                let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
                let [lo, hi] = m[i].2;
                assert!(
                    len >= lo - SLACK && len <= hi + SLACK,
                    "leg {} length {len} outside [{lo}, {hi}] at {p:?}",
                    i + 1
                );
            }
            let det = det_j(&m, &q, p);
            assert!(det != 0.0 && det.is_finite());
            if sign == 0.0 {
                sign = det.signum();
            }
            assert_eq!(
                det.signum(),
                sign,
                "det J changes sign in the ball at {p:?}"
            );
        }
    }
}

#[test]
fn matches_the_independent_reference() {
    let doc = reference("robust_msfs.json");
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for case in cases {
        let path = case["robot"].as_str().unwrap();
        let robot = Robot::from_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(path),
        )
        .unwrap();
        assert!(robot.is_family(), "{path}");
        let t = std::time::Instant::now();
        let c = certified(&robot, Orientation::identity(), &MsfsOptions::default());
        let elapsed = t.elapsed();
        let (lo, hi) = bracket(&c);
        let (best, upper) = (
            case["best_found"].as_f64().unwrap(),
            case["upper"].as_f64().unwrap(),
        );
        // The singular set plays no part (the reference is the stroke part alone).
        assert!(!c.singular_relevant, "{path}");
        assert!(c.converged && hi - lo <= 1e-6, "{path}: [{lo}, {hi}]");
        // Both brackets contain r*: they meet.
        assert!(
            best <= hi && lo <= upper,
            "{path}: [{lo}, {hi}] vs [{best}, {upper}]"
        );
        // The centres agree to about the flatness of g near the optimum.
        let rc = c.center.unwrap();
        let pc: Vec<f64> = case["center"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let d = (0..3).map(|k| (rc[k] - pc[k]).powi(2)).sum::<f64>().sqrt();
        assert!(d < 0.05, "{path}: centres {rc:?} vs {pc:?}");
        eprintln!("{path}: [{lo}, {hi}] in {elapsed:?}");
    }
}

#[test]
fn zero_or_tiny_tolerance_is_the_nominal_bracket() {
    // data/reference/msfs.json, case a: the nominal certified bracket.
    let nominal = certified(
        &Robot::table4(),
        Orientation::identity(),
        &MsfsOptions::default(),
    );
    let (nlo, nhi) = bracket(&nominal);
    let r_star = reference("msfs.json")["cases"][0]["r_star"]
        .as_f64()
        .unwrap();
    assert!(nlo <= r_star && r_star <= nhi, "[{nlo}, {nhi}] vs {r_star}");
    assert!(nlo >= 24.9998526 && nhi <= 24.9998537, "[{nlo}, {nhi}]");
    // A zero tolerance is the nominal robot itself.
    let zero = with_tolerance(0.0, 0.0, 0.0);
    assert!(!zero.is_family());
    let c = certified(&zero, Orientation::identity(), &MsfsOptions::default());
    assert_eq!(bracket(&c), (nlo, nhi));
    // A tiny tolerance goes through the family's closed forms: a bracket of the same r* to
    // about the tolerance (the robust value is within 4 × 1e-9 of the nominal one).
    let tiny = with_tolerance(1e-9, 1e-9, 1e-9);
    assert!(tiny.is_family());
    let c = certified(&tiny, Orientation::identity(), &MsfsOptions::default());
    let (lo, hi) = bracket(&c);
    assert!(c.converged, "[{lo}, {hi}]");
    assert!(
        lo <= r_star && hi >= r_star - 1e-8,
        "[{lo}, {hi}] vs {r_star}"
    );
    assert!(hi <= r_star + 1e-6, "[{lo}, {hi}] vs {r_star}");
}

#[test]
fn a_wider_tolerance_never_gives_a_larger_ball() {
    let opts = MsfsOptions::default();
    let mut prev: Option<(f64, f64)> = None;
    for t in [0.0, 0.1, 0.25, 0.5, 1.0] {
        let c = certified(
            &with_tolerance(t, t, t / 2.0),
            Orientation::identity(),
            &opts,
        );
        let (lo, hi) = bracket(&c);
        assert!(lo <= hi, "{t}: [{lo}, {hi}]");
        if let Some((plo, phi)) = prev {
            assert!(hi <= phi + opts.tol, "{t}: hi {hi} > {phi}");
            assert!(lo <= phi, "{t}: lo {lo} > {phi}");
            assert!(
                hi < plo,
                "{t}: a wider tolerance shrinks the ball: {hi} vs {plo}"
            );
        }
        prev = Some((lo, hi));
    }
}

#[test]
fn random_members_and_points_of_the_robust_ball_are_admissible() {
    let fam = Robot::from_toml_str(FAMILY).unwrap();
    for (seed, euler) in [(1, [0.0, 0.0, 0.0]), (2, [10.0, 5.0, 0.0])] {
        let o = Orientation::from_euler_deg(euler[0], euler[1], euler[2]).unwrap();
        let c = certified(&fam, o, &MsfsOptions::default());
        let (lo, _) = bracket(&c);
        assert!(lo > 1.0, "{euler:?}: {lo}");
        check_ball(&fam, euler, c.center.unwrap(), lo, seed);
    }
}

#[test]
fn a_rotated_orientation_gives_a_bracket_below_the_nominal_one() {
    let euler = [10.0, 5.0, 0.0];
    let o = || Orientation::from_euler_deg(euler[0], euler[1], euler[2]).unwrap();
    let opts = MsfsOptions::default();
    let nominal = certified(&Robot::table4(), o(), &opts);
    let (nlo, nhi) = bracket(&nominal);
    let t = std::time::Instant::now();
    let c = certified(&Robot::from_toml_str(FAMILY).unwrap(), o(), &opts);
    let (lo, hi) = bracket(&c);
    assert!(t.elapsed().as_secs() < 120, "{:?}", t.elapsed());
    assert!(c.feasible && lo <= hi, "[{lo}, {hi}]");
    assert!(
        lo <= nlo && hi <= nhi + opts.tol,
        "[{lo}, {hi}] vs [{nlo}, {nhi}]"
    );
    assert!(c.converged || c.radius_upper_bound.is_some());
    // The touching constraints are legs at their worst member's strokes.
    assert!(!c.active.is_empty(), "{:?}", c.active);
}

#[test]
fn an_active_singular_surface_ends_on_a_budget_with_a_valid_bracket() {
    // Table IV at this orientation: det J = 0 crosses the workspace and bounds the nominal ball
    // (r* ≈ 4.719, data/reference/msfs.json case e2).
    let euler = [25.0, 35.0, 0.0];
    let o = || Orientation::from_euler_deg(euler[0], euler[1], euler[2]).unwrap();
    let region =
        IntervalBox::from_bounds(&[(-260.0, -225.0), (50.0, 90.0), (410.0, 445.0)]).unwrap();
    let opts = MsfsOptions {
        max_proof_boxes: 20_000,
        ..MsfsOptions::default()
    };
    let fam = Robot::from_toml_str(FAMILY).unwrap();
    let m = Model::new(fam.clone(), o(), Some(region)).unwrap();
    let t = std::time::Instant::now();
    let c = match m.msfs(&opts).unwrap().result {
        MsfsResult::Certified(c) => c,
        MsfsResult::Paper(_) => unreachable!(),
    };
    assert!(t.elapsed().as_secs() < 120, "{:?}", t.elapsed());
    assert!(c.singular_relevant && c.singular_cover_boxes > 0);
    let r = c.radius.expect("a bracket");
    let hi = r.hi.unwrap();
    assert!(r.lo <= hi && hi.is_finite());
    // The nominal robot is a member: the robust value is at most its r*, and the nominal
    // witnesses put hi below the stroke part's bound.
    assert!(r.lo <= 4.719013, "{r:?}");
    if let Some(centre) = c.center {
        check_ball(&fam, euler, centre, r.lo, 3);
    }
}

#[test]
fn a_nominal_member_singular_everywhere_admits_no_ball() {
    // Table IV at a 90° torsion: det J ≡ 0 (Fichter's singularity) for the nominal member.
    let o = Orientation::from_euler_deg(0.0, 0.0, 90.0).unwrap();
    let c = certified(
        &Robot::from_toml_str(FAMILY).unwrap(),
        o,
        &MsfsOptions::default(),
    );
    assert!(!c.feasible && c.radius.is_none() && c.converged, "{c:?}");
    assert!(c.reason.unwrap().contains("nominal member"));
}

#[test]
fn a_proved_ball_near_an_active_singular_surface_holds_for_sampled_members() {
    // robots/generic.toml at identity: det J = 0 bounds the nominal ball (r* ≈ 51.1026,
    // data/reference/msfs.json case f). With ±0.01 mm on the joints the run ends on its
    // proof budget, with a proved ball.
    let generic = include_str!("../../../robots/generic.toml");
    let fam = Robot::from_toml_str(&format!(
        "{generic}\n[tolerance]\nbase = 0.01\nplatform = 0.01\n"
    ))
    .unwrap();
    let t = std::time::Instant::now();
    let c = certified(&fam, Orientation::identity(), &MsfsOptions::default());
    assert!(t.elapsed().as_secs() < 120, "{:?}", t.elapsed());
    assert!(c.singular_relevant && c.singular_cover_boxes > 0);
    let (lo, hi) = bracket(&c);
    let r_star = reference("msfs.json")["cases"][6]["r_star"]
        .as_f64()
        .unwrap();
    assert!(
        lo > 40.0 && lo <= r_star && lo <= hi,
        "[{lo}, {hi}] vs {r_star}"
    );
    check_ball(&fam, [0.0; 3], c.center.unwrap(), lo, 4);
}
