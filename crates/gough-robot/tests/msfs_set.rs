//! Certified MSFS over orientation sets: a degenerate set against the single orientation,
//! monotonicity in the set, the set bracket against single orientations sampled in the set,
//! an independent f64 check of the certified ball, det J ≡ 0 sets, budgets, and the
//! independent reference values of data/reference/msfs_set.json.

use gough_robot::msfs::euler_angles;
use gough_robot::{
    Active, CertifiedResult, Model, MsfsOptions, MsfsReport, MsfsResult, Orientation,
    OrientationSet, Robot, SetMode,
};
use gough_test_support::geom::euler_zyx as rot;
use gough_test_support::{reference, Rng};

const TOL: f64 = 1e-6;

fn euler(s: &str) -> OrientationSet {
    OrientationSet::parse_euler_range(s).unwrap()
}

fn certified(r: &MsfsReport) -> &CertifiedResult {
    match &r.result {
        MsfsResult::Certified(c) => c,
        MsfsResult::Paper(_) => panic!("not certified"),
    }
}

fn set_msfs(set: OrientationSet, opts: &MsfsOptions) -> MsfsReport {
    Model::with_orientation_set(Robot::table4(), set, SetMode::Total, None)
        .unwrap()
        .msfs(opts)
        .unwrap()
}

fn single_msfs(q: [f64; 3]) -> MsfsReport {
    let o = Orientation::from_euler_deg(q[0], q[1], q[2]).unwrap();
    Model::new(Robot::table4(), o, None)
        .unwrap()
        .msfs(&MsfsOptions::default())
        .unwrap()
}

fn bracket(r: &MsfsReport) -> (f64, f64) {
    let rad = r.radius().expect("a bracket");
    (rad.lo, rad.hi.expect("hi"))
}

/// Leg vectors `l_i = p + Q b_i − a_i` and `u_i = Q b_i`.
fn legs(robot: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> [([f64; 3], [f64; 3]); 6] {
    std::array::from_fn(|i| {
        let (a, b) = (robot.legs[i].base, robot.legs[i].platform);
        let u: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| q[r][c] * b[c]).sum());
        (std::array::from_fn(|r| p[r] + u[r] - a[r]), u)
    })
}

/// det of the 6×6 matrix of rows `[l_i, u_i × l_i]` by Gaussian elimination with partial
/// pivoting (f64).
fn det_j(robot: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let mut m: Vec<[f64; 6]> = legs(robot, q, p)
        .iter()
        .map(|(l, u)| {
            [
                l[0],
                l[1],
                l[2],
                u[1] * l[2] - u[2] * l[1],
                u[2] * l[0] - u[0] * l[2],
                u[0] * l[1] - u[1] * l[0],
            ]
        })
        .collect();
    let mut det = 1.0;
    for c in 0..6 {
        let p = (c..6)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..6 {
            let f = m[r][c] / m[c][c];
            for k in c..6 {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    det
}

/// The second-order Taylor form of det J over orientation nodes (`SetTree::mean_value_det`)
/// holds det J at sampled positions and orientations of the node (f64 determinant written
/// here; slack: its rounding, relative to the row-norm product).
#[test]
fn det_over_a_node_holds_sampled_determinants() {
    use gough_robot::set_predicates::SetTree;
    let robot = Robot::table4();
    let sets = [
        euler("-5:5,-5:5,-5:5"),
        euler("-5:5,-5:5,20:30"),
        OrientationSet::tilt_torsion(5.0, [20.0, 30.0]).unwrap(),
    ];
    let mut rng = Rng::new(11);
    for set in sets {
        let tree = SetTree::new(&robot, set);
        for depth in [0, 2, 4] {
            for n in tree.cover(depth) {
                let mv = tree.mean_value_det(n);
                let c = [
                    rng.range(-150.0, 150.0),
                    rng.range(-150.0, 150.0),
                    rng.range(400.0, 560.0),
                ];
                let w = [0.0, 3.0, 30.0][depth as usize / 2];
                let x = gough_core::IntervalBox::from_bounds(&[
                    (c[0], c[0] + w),
                    (c[1], c[1] + w),
                    (c[2], c[2] + w),
                ])
                .unwrap();
                let e = mv.det.bernstein_range(&x);
                let g = [0, 1, 2].map(|k| mv.grad[k].bernstein_range(&x));
                for _ in 0..20 {
                    let p: [f64; 3] = std::array::from_fn(|k| c[k] + w * rng.unit());
                    let a: [f64; 3] = std::array::from_fn(|k| {
                        rng.range(n.angles[k][0], n.angles[k][1])
                            .clamp(n.angles[k][0], n.angles[k][1])
                    });
                    let q = set.matrix_f64(a);
                    let d = det_j(&robot, &q, p);
                    let scale: f64 = legs(&robot, &q, p)
                        .iter()
                        .map(|(l, u)| {
                            let m = [
                                u[1] * l[2] - u[2] * l[1],
                                u[2] * l[0] - u[0] * l[2],
                                u[0] * l[1] - u[1] * l[0],
                            ];
                            l.iter().chain(&m).map(|v| v * v).sum::<f64>().sqrt()
                        })
                        .product();
                    let slack = 1e-12 * scale;
                    assert!(
                        e.inf() - slack <= d && d <= e.sup() + slack,
                        "{set:?} node {:?}: det {d:e} at {p:?}, {a:?} not in [{:e}, {:e}]",
                        n.angles,
                        e.inf(),
                        e.sup()
                    );
                    // The p-gradient, by central differences.
                    for k in 0..3 {
                        let h = 1e-3;
                        let (mut pp, mut pm) = (p, p);
                        pp[k] += h;
                        pm[k] -= h;
                        let fd = (det_j(&robot, &q, pp) - det_j(&robot, &q, pm)) / (2.0 * h);
                        let gs = 1e-6 * scale / 100.0;
                        assert!(
                            g[k].inf() - gs <= fd && fd <= g[k].sup() + gs,
                            "{set:?} grad {k}: {fd:e} not in [{:e}, {:e}]",
                            g[k].inf(),
                            g[k].sup()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_degenerate_set_gives_the_single_orientation_bracket() {
    for q in [[0.0, 0.0, 0.0], [10.0, 5.0, 0.0]] {
        let s = format!("{0}:{0},{1}:{1},{2}:{2}", q[0], q[1], q[2]);
        let a = set_msfs(euler(&s), &MsfsOptions::default());
        let b = single_msfs(q);
        let ((la, ha), (lb, hb)) = (bracket(&a), bracket(&b));
        assert!(a.converged() && b.converged());
        assert!(la <= hb && lb <= ha, "{s}: [{la}, {ha}] vs [{lb}, {hb}]");
        assert!((la - lb).abs() <= TOL && (ha - hb).abs() <= TOL, "{s}");
        assert!(a.orientation_set.is_some() && b.orientation_set.is_none());
        // Every touching constraint names the one orientation of the set.
        for c in &certified(&a).constraints {
            let e = c.orientation().expect("an orientation over a set");
            assert!(e.iter().zip(&q).all(|(x, y)| x == y), "{c:?}");
        }
        // The single-orientation constraints carry none.
        assert!(certified(&b)
            .constraints
            .iter()
            .all(|c| c.orientation().is_none()));
    }
}

#[test]
fn a_larger_set_never_admits_a_larger_ball() {
    let sets = [
        "0:0,0:0,0:0",
        "-1:1,-1:1,-1:1",
        "-2:2,-2:2,-2:2",
        "-5:5,-5:5,-5:5",
    ];
    let runs: Vec<(f64, f64)> = sets
        .iter()
        .map(|s| {
            let r = set_msfs(euler(s), &MsfsOptions::default());
            assert!(r.converged(), "{s}");
            bracket(&r)
        })
        .collect();
    for k in 1..runs.len() {
        // S_{k-1} ⊆ S_k: lo(S_k) ≤ hi(S_{k-1}).
        assert!(
            runs[k].0 <= runs[k - 1].1,
            "{} vs {}: {:?} {:?}",
            sets[k],
            sets[k - 1],
            runs[k],
            runs[k - 1]
        );
    }
    // And strictly smaller here (the set matters): 25 mm at identity, about 15.2 over ±5°.
    assert!(runs[3].1 < runs[0].0 - 5.0, "{runs:?}");
}

#[test]
fn the_set_bracket_is_below_each_orientation_of_the_set() {
    let set = euler("-5:5,-5:5,20:30");
    let r = set_msfs(set, &MsfsOptions::default());
    assert!(r.converged());
    let (lo, _) = bracket(&r);
    let mut rng = Rng::new(7);
    let mut qs = vec![[-5.0, -5.0, 20.0], [5.0, 5.0, 30.0], [0.0, 0.0, 25.0]];
    for _ in 0..3 {
        qs.push([
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
            rng.range(20.0, 30.0),
        ]);
    }
    for q in qs {
        let (_, hi) = bracket(&single_msfs(q));
        assert!(lo <= hi, "{q:?}: set lo {lo} > single hi {hi}");
    }
    // The active constraints' orientations lie in the set.
    let c = certified(&r);
    assert!(!c.constraints.is_empty());
    for a in &c.constraints {
        let e = a.orientation().expect("orientation");
        assert!((-5.0..=5.0).contains(&e[0]) && (-5.0..=5.0).contains(&e[1]));
        assert!((20.0..=30.0).contains(&e[2]), "{a:?}");
    }
}

#[test]
fn the_certified_ball_is_free_for_sampled_orientations_f64() {
    let robot = Robot::table4();
    for (s, seed) in [("-5:5,-5:5,-5:5", 1u64), ("-5:5,-5:5,20:30", 2)] {
        let set = euler(s);
        let r = set_msfs(set, &MsfsOptions::default());
        let c = r.center().expect("a centre");
        let (lo, _) = bracket(&r);
        let b = set.angles();
        let mut rng = Rng::new(seed);
        let mut sign = 0.0f64;
        for k in 0..3000 {
            let v = if k < 200 {
                rng.on_sphere()
            } else {
                rng.in_ball()
            };
            let p: [f64; 3] = std::array::from_fn(|i| c[i] + lo * v[i]);
            // Corners of the set first (where the legs are worst), then random orientations.
            let e: [f64; 3] = if k % 3 == 0 {
                std::array::from_fn(|i| b[i][((k / 3) >> i) & 1])
            } else {
                std::array::from_fn(|i| rng.range(b[i][0], b[i][1]))
            };
            let q = rot(e);
            for (i, (l, _)) in legs(&robot, &q, p).iter().enumerate() {
                let rho = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
                let [rmin, rmax] = robot.legs[i].stroke;
                assert!(
                    rho >= rmin - 1e-9 && rho <= rmax + 1e-9,
                    "{s}: leg {} length {rho} at {p:?}, {e:?}",
                    i + 1
                );
            }
            let d = det_j(&robot, &q, p);
            assert!(d != 0.0 && d.is_finite());
            if sign == 0.0 {
                sign = d.signum();
            }
            assert_eq!(d.signum(), sign, "{s}: det J changes sign at {p:?}, {e:?}");
        }
    }
}

#[test]
fn a_set_holding_fichters_orientation_is_infeasible_at_once() {
    let sets = [
        euler("-2:2,-2:2,85:95"),
        OrientationSet::tilt_torsion(3.0, [80.0, 100.0]).unwrap(),
    ];
    for set in sets {
        let r = set_msfs(set, &MsfsOptions::default());
        let c = certified(&r);
        assert!(!c.feasible && c.converged && c.radius.is_none(), "{set:?}");
        let reason = c.reason.as_deref().unwrap();
        assert!(
            reason.contains("vanishes identically") && reason.contains("psi=90"),
            "{reason}"
        );
        assert_eq!(c.center_boxes, 0);
    }
}

#[test]
fn a_budget_ends_a_set_search_with_a_valid_bracket() {
    let set = OrientationSet::tilt_torsion(3.0, [20.0, 30.0]).unwrap();
    let r = set_msfs(
        set,
        &MsfsOptions {
            max_boxes: 20,
            ..MsfsOptions::default()
        },
    );
    let c = certified(&r);
    assert!(!c.converged);
    let (lo, hi) = bracket(&r);
    assert!(0.0 <= lo && lo <= hi && hi <= 25.0, "[{lo}, {hi}]");
    // The identity is in the set: no set admits more than its ball.
    assert!(lo <= 24.999_853_601);
    // Checkpoints over a set are refused, not ignored.
    let m = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, None).unwrap();
    let st = gough_robot::msfs::MsfsState {
        search: gough_core::ball::SearchState {
            heap: Vec::new(),
            best_lo: None,
            best_center: None,
            boxes: 0,
            elapsed_s: 0.0,
        },
        problem: gough_robot::msfs::ProblemState {
            witnesses: Vec::new(),
            proofs: 0,
            proved: 0,
            proof_boxes: 0,
            started: 0,
        },
    };
    let e = m.msfs_resumable(&MsfsOptions::default(), Some(st), None, &mut |_| {
        gough_core::Flow::Continue
    });
    assert!(e.is_err());
}

#[test]
fn tilt_torsion_orientations_are_reported_as_euler_angles() {
    let set = OrientationSet::tilt_torsion(12.0, [-5.0, 40.0]).unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let a = [
            rng.range(0.0, 360.0),
            rng.range(0.0, 12.0),
            rng.range(-5.0, 40.0),
        ];
        let e = euler_angles(&set, a);
        let (q, r) = (set.matrix_f64(a), rot(e));
        for i in 0..3 {
            for j in 0..3 {
                assert!((q[i][j] - r[i][j]).abs() < 1e-12, "{a:?} -> {e:?}");
            }
        }
    }
}

#[test]
fn the_euler_superset_of_a_tilt_torsion_set_contains_it() {
    let mut rng = Rng::new(5);
    for (alpha, t) in [
        (3.0, [20.0, 30.0]),
        (12.0, [-5.0, 40.0]),
        (45.0, [0.0, 0.0]),
    ] {
        let set = OrientationSet::tilt_torsion(alpha, t).unwrap();
        let sup = gough_robot::msfs::set::det_superset(&set);
        let b = sup.angles();
        let mut psi_extra: f64 = 0.0;
        for k in 0..2000 {
            let tilt = if k % 2 == 0 {
                alpha
            } else {
                rng.range(0.0, alpha)
            };
            let a = [rng.range(0.0, 360.0), tilt, rng.range(t[0], t[1])];
            let e = euler_angles(&set, a);
            for i in 0..3 {
                assert!(
                    b[i][0] <= e[i] && e[i] <= b[i][1],
                    "{set:?}: {a:?} -> {e:?} outside {b:?}"
                );
            }
            psi_extra = psi_extra.max((e[2] - a[2]).abs());
        }
        // The psi margin is needed (and nearly attained).
        let margin = b[2][1] - t[1];
        assert!(
            psi_extra <= margin && psi_extra > 0.5 * margin,
            "{psi_extra} vs {margin}"
        );
    }
}

#[test]
fn reference_radii_lie_in_the_certified_brackets() {
    let refs = reference("msfs_set.json");
    let cases = refs["cases"].as_array().expect("cases");
    assert!(cases.len() >= 3);
    for case in cases {
        let id = case["id"].as_str().unwrap();
        let set = OrientationSet::parse_euler_range(case["euler_range"].as_str().unwrap())
            .unwrap_or_else(|e| panic!("{id}: {e}"));
        let r = set_msfs(set, &MsfsOptions::default());
        let c = certified(&r);
        if case["det_identically_zero"].as_bool() == Some(true) {
            assert!(!c.feasible && c.converged, "{id}");
            continue;
        }
        let rstar = case["r_star"].as_f64().unwrap();
        let err = case["abs_err"].as_f64().unwrap();
        let (lo, hi) = bracket(&r);
        assert!(r.converged(), "{id}");
        assert!(
            lo - err <= rstar && rstar <= hi + err,
            "{id}: r* = {rstar} ± {err} outside [{lo}, {hi}]"
        );
        // The centres agree too (the optimum is unique in these cases).
        let cr: Vec<f64> = case["center"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let cc = r.center().unwrap();
        let dist = (0..3).map(|k| (cc[k] - cr[k]).powi(2)).sum::<f64>().sqrt();
        assert!(dist < 1e-2, "{id}: centre {cc:?} vs {cr:?}");
        let kinds: Vec<String> = c
            .constraints
            .iter()
            .map(|a| match a {
                Active::RhoMin { leg, .. } => format!("leg{leg}_rho_min"),
                Active::RhoMax { leg, .. } => format!("leg{leg}_rho_max"),
                Active::Singularity { .. } => "singularity".into(),
                Active::Region { .. } => "region".into(),
                other => other.describe(),
            })
            .collect();
        for a in case["active"].as_array().unwrap() {
            let a = a.as_str().unwrap();
            assert!(kinds.iter().any(|k| k == a), "{id}: {a} not in {kinds:?}");
        }
    }
}
