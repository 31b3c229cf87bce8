//! The certified orientation workspace at a point, checked against independent f64 evaluations
//! written here (rotation formulas, leg vectors, a 6×6 LU determinant) and against the
//! independent Python reference `data/reference/orientation_ws.json`.

use gough_robot::orientation_ws::{Limit, OrientationWsReport, DET_ZERO_AT_CENTRE};
use gough_robot::{orientation_workspace, OrientationWsOptions, Robot, Shape};
use gough_test_support::{reference, Rng};

type M = [[f64; 3]; 3];

fn mul(a: &M, b: &M) -> M {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn rz(d: f64) -> M {
    let (s, c) = d.to_radians().sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}
fn ry(d: f64) -> M {
    let (s, c) = d.to_radians().sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}
fn rx(d: f64) -> M {
    let (s, c) = d.to_radians().sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Q of the shape's angles: box (phi, theta, psi), cone (azimuth, tilt, torsion).
fn q_of(shape: &Shape, a: [f64; 3]) -> M {
    match shape {
        Shape::Box { .. } => mul(&rz(a[2]), &mul(&ry(a[1]), &rx(a[0]))),
        _ => mul(&rz(a[0]), &mul(&ry(a[1]), &rz(a[2] - a[0]))),
    }
}

/// Leg lengths and det J (rows `[l_i, (Q b_i) × l_i]`, Gaussian elimination with pivoting).
fn eval(r: &Robot, p: [f64; 3], q: &M) -> ([f64; 6], f64) {
    let mut rho = [0.0; 6];
    let mut j = [[0.0f64; 6]; 6];
    for (i, leg) in r.legs.iter().enumerate() {
        let b = leg.platform;
        let u: [f64; 3] = std::array::from_fn(|k| (0..3).map(|m| q[k][m] * b[m]).sum());
        let l: [f64; 3] = std::array::from_fn(|k| p[k] + u[k] - leg.base[k]);
        rho[i] = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        let c = [
            u[1] * l[2] - u[2] * l[1],
            u[2] * l[0] - u[0] * l[2],
            u[0] * l[1] - u[1] * l[0],
        ];
        j[i] = [l[0], l[1], l[2], c[0], c[1], c[2]];
    }
    let mut det = 1.0;
    for col in 0..6 {
        let piv = (col..6)
            .max_by(|&x, &y| j[x][col].abs().total_cmp(&j[y][col].abs()))
            .unwrap();
        if j[piv][col] == 0.0 {
            return (rho, 0.0);
        }
        if piv != col {
            j.swap(piv, col);
            det = -det;
        }
        det *= j[col][col];
        for row in col + 1..6 {
            let f = j[row][col] / j[col][col];
            let pivot = j[col];
            for (x, y) in j[row][col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * y;
            }
        }
    }
    (rho, det)
}

fn run(p: [f64; 3], shape: Shape, tol: f64) -> OrientationWsReport {
    let mut o = OrientationWsOptions::new(shape);
    o.tol = tol;
    orientation_workspace(&Robot::table4(), p, &o).unwrap()
}

fn centre(shape: &Shape) -> [f64; 3] {
    match *shape {
        Shape::Box { psi } => [0.0, 0.0, psi],
        Shape::Cone { torsion } => [0.0, 0.0, 0.5 * (torsion[0] + torsion[1])],
    }
}

/// Orientations of shape(α): random ones, and for the box its corners and edges.
fn samples(shape: &Shape, alpha: f64, rng: &mut Rng) -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    match *shape {
        Shape::Box { psi } => {
            for _ in 0..400 {
                v.push([rng.range(-alpha, alpha), rng.range(-alpha, alpha), psi]);
            }
            for _ in 0..200 {
                let t = rng.range(-alpha, alpha);
                let s = if rng.unit() < 0.5 { -alpha } else { alpha };
                v.push([t, s, psi]);
                v.push([s, t, psi]);
            }
            for sx in [-alpha, alpha] {
                for sy in [-alpha, alpha] {
                    v.push([sx, sy, psi]);
                }
            }
        }
        Shape::Cone { torsion } => {
            for k in 0..600 {
                let tilt = if k % 2 == 0 {
                    alpha
                } else {
                    rng.range(0.0, alpha)
                };
                let s = if k % 3 == 0 {
                    torsion[k % 2]
                } else {
                    rng.range(torsion[0], torsion[1])
                };
                v.push([rng.range(0.0, 360.0), tilt, s]);
            }
        }
    }
    v
}

fn check_case(p: [f64; 3], shape: Shape) {
    let r = Robot::table4();
    let rep = run(p, shape, 1e-6);
    assert!(rep.feasible && rep.converged, "{rep:?}");
    let a = rep.alpha.unwrap();
    assert!(0.0 < a.lo && a.lo <= a.hi && a.hi - a.lo <= 1e-6, "{a:?}");
    let (_, d0) = eval(&r, p, &q_of(&shape, centre(&shape)));
    assert_eq!(rep.det_sign, Some(if d0 > 0.0 { 1 } else { -1 }));
    // Every orientation of shape(α_lo) is feasible in f64.
    let mut rng = Rng::new(7);
    for s in samples(&shape, a.lo, &mut rng) {
        let (rho, det) = eval(&r, p, &q_of(&shape, s));
        for (i, leg) in r.legs.iter().enumerate() {
            let [lo, hi] = leg.stroke;
            assert!(
                lo - 1e-9 <= rho[i] && rho[i] <= hi + 1e-9,
                "{shape:?} {s:?} leg {} {}",
                i + 1,
                rho[i]
            );
        }
        assert!(det * d0 > 0.0, "{shape:?} {s:?} det {det}");
    }
    // The binding orientation lies at α_hi and violates (or lies on) its constraint.
    let b = rep.binding.unwrap();
    let ang = match shape {
        Shape::Box { .. } => b.euler,
        _ => {
            let t = b.tilt_torsion.unwrap();
            [t.azimuth, t.tilt, t.torsion]
        }
    };
    let nu = match shape {
        Shape::Box { .. } => ang[0].abs().max(ang[1].abs()),
        _ => ang[1],
    };
    assert_eq!(nu, a.hi);
    let q = q_of(&shape, ang);
    // The Euler angles given for the binding orientation name the same rotation.
    let qe = mul(&rz(b.euler[2]), &mul(&ry(b.euler[1]), &rx(b.euler[0])));
    for i in 0..3 {
        for k in 0..3 {
            assert!((q[i][k] - qe[i][k]).abs() < 1e-12);
        }
    }
    let (rho, det) = eval(&r, p, &q);
    match b.limit {
        Limit::RhoMin { leg } => assert!(rho[leg - 1] <= r.legs[leg - 1].stroke[0] + 1e-9),
        Limit::RhoMax { leg } => assert!(rho[leg - 1] >= r.legs[leg - 1].stroke[1] - 1e-9),
        Limit::Singularity => assert!(det * d0 <= 1e-9 * d0.abs()),
        l => panic!("a plain robot has no pose limit: {l:?}"),
    }
}

#[test]
fn shape_at_alpha_lo_is_feasible_and_the_binding_orientation_is_not() {
    for p in [[0.0, 0.0, 520.0], [30.0, -20.0, 530.0]] {
        for shape in [
            Shape::Box { psi: 0.0 },
            Shape::Box { psi: -25.0 },
            Shape::Cone {
                torsion: [0.0, 0.0],
            },
            Shape::Cone {
                torsion: [5.0, 20.0],
            },
        ] {
            check_case(p, shape);
        }
    }
}

#[test]
fn brackets_for_several_tolerances_agree() {
    for shape in [
        Shape::Box { psi: 10.0 },
        Shape::Cone {
            torsion: [0.0, 0.0],
        },
    ] {
        let reps: Vec<_> = [1e-1, 1e-3, 1e-6]
            .iter()
            .map(|t| (*t, run([10.0, 5.0, 525.0], shape, *t)))
            .collect();
        for (t, r) in &reps {
            let a = r.alpha.unwrap();
            assert!(r.converged && a.hi - a.lo <= *t, "{t} {a:?}");
        }
        for (_, x) in &reps {
            for (_, y) in &reps {
                let (x, y) = (x.alpha.unwrap(), y.alpha.unwrap());
                assert!(x.lo <= y.hi, "{x:?} {y:?}");
            }
        }
        // Finer tolerances cost more boxes.
        assert!(reps[0].1.boxes <= reps[2].1.boxes);
    }
}

#[test]
fn degenerate_centres_are_answered() {
    // Fichter's torsion singularity: det J ≡ 0 at psi = 90.
    for shape in [
        Shape::Box { psi: 90.0 },
        Shape::Cone {
            torsion: [90.0, 90.0],
        },
    ] {
        let r = run([0.0, 0.0, 520.0], shape, 1e-6);
        assert!(!r.feasible && r.alpha.is_none(), "{r:?}");
        assert_eq!(r.reason.as_deref(), Some(DET_ZERO_AT_CENTRE));
    }
    // A torsion range through 90°: det J changes sign at tilt 0, so α = 0.
    let r = run(
        [0.0, 0.0, 520.0],
        Shape::Cone {
            torsion: [80.0, 95.0],
        },
        1e-6,
    );
    assert!(!r.feasible, "{r:?}");
    let a = r.alpha.unwrap();
    assert_eq!((a.lo, a.hi), (0.0, 0.0));
    assert_eq!(r.binding.unwrap().limit, Limit::Singularity);
    // Outside the workspace.
    let r = run([0.0, 0.0, 300.0], Shape::Box { psi: 0.0 }, 1e-6);
    assert!(!r.feasible && r.alpha.is_none());
    assert!(r.reason.unwrap().contains("outside the workspace"));
}

#[test]
fn a_budget_gives_a_valid_wider_bracket() {
    let mut o = OrientationWsOptions::new(Shape::Cone {
        torsion: [0.0, 0.0],
    });
    o.max_boxes = 20;
    let r = orientation_workspace(&Robot::table4(), [0.0, 0.0, 520.0], &o).unwrap();
    let full = run([0.0, 0.0, 520.0], o.shape, 1e-6).alpha.unwrap();
    let a = r.alpha.unwrap();
    assert!(
        !r.converged && a.lo <= full.lo && full.hi <= a.hi,
        "{a:?} {full:?}"
    );
}

#[test]
fn reference_values_lie_in_the_certified_brackets() {
    let doc = reference("orientation_ws.json");
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 8);
    for c in cases {
        let p: Vec<f64> = c["point"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let shape: Shape = serde_json::from_value(c["shape"].clone()).unwrap();
        let want = c["alpha"].as_f64().unwrap();
        let err = c["abs_err"].as_f64().unwrap();
        let r = run([p[0], p[1], p[2]], shape, 1e-6);
        let a = r.alpha.unwrap();
        assert!(
            a.lo - err <= want && want <= a.hi + err,
            "{shape:?} at {p:?}: reference {want} not in [{}, {}]",
            a.lo,
            a.hi
        );
        assert_eq!(
            r.det_sign,
            Some(c["det_sign_at_centre"].as_i64().unwrap() as i8)
        );
    }
}

#[test]
fn no_violation_up_to_the_cap_is_capped() {
    for shape in [
        Shape::Box { psi: 0.0 },
        Shape::Cone {
            torsion: [0.0, 0.0],
        },
    ] {
        let mut o = OrientationWsOptions::new(shape);
        o.cap = Some(3.0);
        let r = orientation_workspace(&Robot::table4(), [0.0, 0.0, 520.0], &o).unwrap();
        assert!(
            r.feasible && r.capped && r.converged && r.binding.is_none(),
            "{r:?}"
        );
        assert_eq!(r.cap, 3.0);
        let a = r.alpha.unwrap();
        assert_eq!((a.lo, a.hi), (3.0, 3.0));
        o.cap = Some(if matches!(shape, Shape::Box { .. }) {
            91.0
        } else {
            0.0
        });
        assert!(orientation_workspace(&Robot::table4(), [0.0, 0.0, 520.0], &o).is_err());
    }
}

#[test]
fn hostile_inputs_never_panic() {
    let mut rng = Rng::new(11);
    let pick = |rng: &mut Rng, v: &[f64]| v[(rng.next_u64() % v.len() as u64) as usize];
    let odd = [
        0.0,
        -0.0,
        1e-300,
        1e9,
        -1e9,
        2e9,
        f64::NAN,
        f64::INFINITY,
        90.0,
        180.0,
        360.0,
        500.0,
    ];
    for _ in 0..96 {
        let p = [0, 1, 2].map(|k| {
            if rng.unit() < 0.2 {
                pick(&mut rng, &odd)
            } else if k == 2 {
                rng.range(400.0, 600.0)
            } else {
                rng.range(-150.0, 150.0)
            }
        });
        let shape = if rng.unit() < 0.5 {
            Shape::Box {
                psi: if rng.unit() < 0.2 {
                    pick(&mut rng, &odd)
                } else {
                    rng.range(-180.0, 180.0)
                },
            }
        } else {
            let t0 = rng.range(-200.0, 200.0);
            let t1 = if rng.unit() < 0.2 {
                pick(&mut rng, &odd)
            } else {
                t0 + rng.range(0.0, 40.0)
            };
            Shape::Cone { torsion: [t0, t1] }
        };
        let mut o = OrientationWsOptions::new(shape);
        o.tol = if rng.unit() < 0.1 {
            pick(&mut rng, &odd)
        } else {
            10f64.powf(rng.range(-9.0, 0.0))
        };
        o.max_boxes = 300;
        if rng.unit() < 0.2 {
            o.cap = Some(pick(&mut rng, &odd));
        }
        if let Ok(r) = orientation_workspace(&Robot::table4(), p, &o) {
            if let Some(a) = r.alpha {
                assert!(
                    0.0 <= a.lo && a.lo <= a.hi && a.hi <= r.cap,
                    "{p:?} {shape:?} {a:?}"
                );
            } else {
                assert!(!r.feasible && r.reason.is_some());
            }
            assert!(r.boxes <= 300);
        }
    }
}
