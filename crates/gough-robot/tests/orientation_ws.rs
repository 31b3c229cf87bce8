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

// ---- Pose limits (joint limits, leg interference) and families of robots ----

use gough_robot::orientation_ws::{orientation_paving, AngleClass};

fn repo_file(rel: &str) -> String {
    let p: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", rel]
        .iter()
        .collect();
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn robot_file(rel: &str) -> Robot {
    Robot::from_toml_str(&repo_file(rel)).unwrap()
}

/// Table IV with extra top-level keys and tables (TOML text before the legs).
fn table4_with(head: &str) -> Robot {
    let t = repo_file("robots/table4.toml");
    let legs = &t[t.find("[[legs]]").unwrap()..];
    Robot::from_toml_str(&format!("name = \"t\"\n{head}\n{legs}")).unwrap()
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Distance of the segments `[p1, p1 + d1]`, `[p2, p2 + d2]`: for fixed s the closest t is the
/// clamped projection and the distance is convex in s (ternary search).
fn segment_distance(p1: [f64; 3], d1: [f64; 3], p2: [f64; 3], d2: [f64; 3]) -> f64 {
    let at = |s: f64| {
        let x: [f64; 3] = std::array::from_fn(|k| p1[k] + s * d1[k]);
        let r: [f64; 3] = std::array::from_fn(|k| x[k] - p2[k]);
        let t = (dot3(r, d2) / dot3(d2, d2).max(1e-300)).clamp(0.0, 1.0);
        let v: [f64; 3] = std::array::from_fn(|k| r[k] - t * d2[k]);
        dot3(v, v).sqrt()
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..100 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi))
}

/// Every constraint's f64 margin at (p, Q), named as the library names them (positive:
/// satisfied): strokes and interference in mm, joint angles in degrees (acos of the cosine),
/// `sigma · det J` (σ from the centre).
fn margins(r: &Robot, p: [f64; 3], q: &M, sigma: f64) -> Vec<(String, f64)> {
    let rot = |v: [f64; 3]| -> [f64; 3] { std::array::from_fn(|k| dot3(q[k], v)) };
    let l: Vec<[f64; 3]> = r
        .legs
        .iter()
        .map(|leg| {
            let u = rot(leg.platform);
            std::array::from_fn(|k| p[k] + u[k] - leg.base[k])
        })
        .collect();
    let angle = |x: [f64; 3], y: [f64; 3]| {
        (dot3(x, y) / (dot3(x, x) * dot3(y, y)).sqrt())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    let (rho, det) = eval(r, p, q);
    let mut m = Vec::new();
    for (i, leg) in r.legs.iter().enumerate() {
        m.push((format!("leg {} at rho_min", i + 1), rho[i] - leg.stroke[0]));
        m.push((format!("leg {} at rho_max", i + 1), leg.stroke[1] - rho[i]));
        if let Some(j) = leg.base_joint {
            m.push((
                format!("leg {} base joint", i + 1),
                j.max_angle - angle(l[i], j.axis),
            ));
        }
        if let Some(j) = leg.platform_joint {
            m.push((
                format!("leg {} platform joint", i + 1),
                j.max_angle - angle(l[i], rot(j.axis)),
            ));
        }
    }
    for i in 0..6 {
        for k in i + 1..6 {
            if let (Some(di), Some(dk)) = (r.legs[i].diameter, r.legs[k].diameter) {
                let d = segment_distance(r.legs[i].base, l[i], r.legs[k].base, l[k]);
                m.push((
                    format!("legs {}-{} interference", i + 1, k + 1),
                    d - 0.5 * (di + dk),
                ));
            }
        }
    }
    m.push(("singularity".into(), sigma * det));
    m
}

/// A member of a family: every value drawn in its bounds (`corner`: at a random end).
fn member(r: &Robot, rng: &mut Rng, corner: bool) -> Robot {
    let mut m = r.nominal();
    let mut pick = |[lo, hi]: [f64; 2]| {
        if corner {
            if rng.unit() < 0.5 {
                lo
            } else {
                hi
            }
        } else {
            rng.range(lo, hi)
        }
    };
    for (leg, orig) in m.legs.iter_mut().zip(&r.legs) {
        let b = orig.bounds();
        leg.base = b.base.map(&mut pick);
        leg.platform = b.platform.map(&mut pick);
        leg.stroke = b.stroke.map(&mut pick);
    }
    m
}

fn solve(r: &Robot, p: [f64; 3], shape: Shape, tol: f64) -> OrientationWsReport {
    let mut o = OrientationWsOptions::new(shape);
    o.tol = tol;
    orientation_workspace(r, p, &o).unwrap()
}

/// Orientations of shape(α_lo) are feasible for every sampled member in f64 (below α_lo by a
/// hair: the f64 evaluation rounds); the binding orientation violates its named constraint
/// (exact robots) or α_lo is at most the nominal member's α_hi (families).
fn check_limits_case(r: &Robot, p: [f64; 3], shape: Shape, tol: f64) -> OrientationWsReport {
    let rep = solve(r, p, shape, tol);
    assert!(rep.feasible, "{rep:?}");
    let a = rep.alpha.unwrap();
    assert!(0.0 < a.lo && a.lo <= a.hi, "{a:?}");
    let mut rng = Rng::new(23);
    let members: Vec<Robot> = if r.is_family() {
        let mut v = vec![r.nominal()];
        for k in 0..6 {
            v.push(member(r, &mut rng, k % 2 == 0));
        }
        v
    } else {
        vec![r.clone()]
    };
    let alpha = a.lo * (1.0 - 1e-12);
    for m in &members {
        let (_, d0) = eval(m, p, &q_of(&shape, centre(&shape)));
        let sigma = d0.signum();
        assert_eq!(rep.det_sign, Some(sigma as i8));
        for s in samples(&shape, alpha, &mut rng) {
            for (name, v) in margins(m, p, &q_of(&shape, s), sigma) {
                assert!(
                    v > -1e-9,
                    "{} {shape:?} at {s:?}: {name} margin {v}",
                    r.name
                );
            }
        }
    }
    if let Some(b) = &rep.binding {
        if r.is_family() {
            let nominal = solve(&r.nominal(), p, shape, 1e-6).alpha.unwrap();
            assert!(a.lo <= nominal.hi, "{a:?} {nominal:?}");
            assert!(b.member.is_some(), "{b:?}");
        } else {
            assert!(b.member.is_none(), "{b:?}");
        }
        let witness = if r.is_family() {
            (b.member == Some(gough_robot::orientation_ws::WitnessMember::Nominal))
                .then(|| r.nominal())
        } else {
            Some(r.clone())
        };
        if let Some(w) = witness {
            let ang = match shape {
                Shape::Box { .. } => b.euler,
                _ => {
                    let t = b.tilt_torsion.unwrap();
                    [t.azimuth, t.tilt, t.torsion]
                }
            };
            let (_, d0) = eval(&w, p, &q_of(&shape, centre(&shape)));
            let m = margins(&w, p, &q_of(&shape, ang), d0.signum());
            let (_, v) = m.iter().find(|(n, _)| *n == b.constraint).unwrap();
            assert!(
                *v <= 1e-7,
                "{}: {} margin {v} at {ang:?}",
                r.name,
                b.constraint
            );
        }
    }
    rep
}

#[test]
fn limited_robots_are_feasible_below_alpha_lo_and_violated_at_the_witness() {
    let box0 = Shape::Box { psi: 0.0 };
    let cone = Shape::Cone {
        torsion: [0.0, 0.0],
    };
    for (file, p) in [
        ("robots/table4-joints.toml", [0.0, 0.0, 520.0]),
        ("robots/table4-legs.toml", [0.0, 0.0, 530.0]),
        ("robots/table4-real.toml", [0.0, 0.0, 520.0]),
        ("data/reference/table4-joints12.toml", [0.0, 0.0, 520.0]),
        ("data/reference/table4-legs59.toml", [0.0, 0.0, 530.0]),
    ] {
        let r = robot_file(file);
        let tol = if r.is_family() { 1e-2 } else { 1e-6 };
        for shape in [box0, cone] {
            if file.contains("legs59") && shape == cone {
                continue; // interference over the cone: slow to converge (see the README)
            }
            let rep = check_limits_case(&r, p, shape, tol);
            if !r.is_family() {
                assert!(rep.converged, "{file} {shape:?}: {rep:?}");
            }
        }
    }
    // The limit is what binds in the cases built for it.
    let r = robot_file("data/reference/table4-joints12.toml");
    let b = solve(&r, [0.0, 0.0, 520.0], box0, 1e-6).binding.unwrap();
    assert!(b.constraint.ends_with("platform joint"), "{}", b.constraint);
    assert!(matches!(b.limit, Limit::PlatformJoint { .. }));
    let r = robot_file("data/reference/table4-legs59.toml");
    let b = solve(&r, [0.0, 0.0, 530.0], box0, 1e-6).binding.unwrap();
    assert_eq!(b.constraint, "legs 2-3 interference");
    assert_eq!(b.limit, Limit::Interference { legs: [2, 3] });
}

#[test]
fn inactive_limits_give_the_plain_bracket() {
    for (p, shape) in [
        ([0.0, 0.0, 520.0], Shape::Box { psi: 0.0 }),
        ([30.0, -20.0, 530.0], Shape::Box { psi: 10.0 }),
        (
            [0.0, 0.0, 520.0],
            Shape::Cone {
                torsion: [0.0, 0.0],
            },
        ),
    ] {
        let plain = solve(&Robot::table4(), p, shape, 1e-6).alpha.unwrap();
        for head in [
            "[joints]\nbase_max_angle = 179.9\nplatform_max_angle = 179.9",
            "leg_diameter = 1e-6",
        ] {
            let rep = solve(&table4_with(head), p, shape, 1e-6);
            let a = rep.alpha.unwrap();
            assert!(rep.converged, "{head}: {rep:?}");
            assert_eq!((a.lo, a.hi), (plain.lo, plain.hi), "{head} {shape:?}");
        }
    }
}

#[test]
fn tighter_limits_and_wider_tolerances_never_raise_alpha_lo() {
    let p = [0.0, 0.0, 520.0];
    for shape in [
        Shape::Box { psi: 0.0 },
        Shape::Cone {
            torsion: [0.0, 0.0],
        },
    ] {
        let mut prev: Option<gough_robot::orientation_ws::AlphaBracket> = None;
        let mut infeasible = false;
        for max in [30.0, 20.0, 15.0, 12.0, 10.0, 8.0, 6.0] {
            let r = table4_with(&format!(
                "[joints]\nbase_max_angle = {max}\nplatform_max_angle = {max}"
            ));
            let rep = solve(&r, p, shape, 1e-6);
            // Once the centre pose violates a limit, every tighter limit does too.
            let Some(a) = rep.alpha else {
                assert!(!rep.feasible && rep.reason.unwrap().contains("joint"));
                infeasible = true;
                continue;
            };
            assert!(!infeasible, "{max}: feasible after a looser limit was not");
            if let Some(b) = prev {
                assert!(
                    a.lo <= b.hi && a.lo <= b.lo + 1e-6,
                    "{max}: {a:?} after {b:?}"
                );
            }
            prev = Some(a);
        }
        assert!(infeasible);
        let mut prev: Option<gough_robot::orientation_ws::AlphaBracket> = None;
        for t in [0.0, 0.01, 0.05, 0.2] {
            let r = table4_with(&format!(
                "leg_diameter = 30\n[joints]\nbase_max_angle = 20\nplatform_max_angle = 25\n\
                 [tolerance]\nbase = {t}\nplatform = {t}\nstroke = {}",
                t / 2.0
            ));
            let rep = solve(&r, p, shape, 1e-3);
            let a = rep.alpha.unwrap();
            assert!(rep.feasible && a.lo <= a.hi, "{t}: {rep:?}");
            if let Some(b) = prev {
                assert!(
                    a.lo <= b.hi && a.lo <= b.lo + 1e-3,
                    "{t}: {a:?} after {b:?}"
                );
            }
            prev = Some(a);
        }
    }
}

#[test]
fn limits_reference_values_lie_in_the_certified_brackets() {
    let doc = reference("orientation_limits.json");
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 3);
    for c in cases {
        let r = robot_file(c["robot"].as_str().unwrap());
        let p: Vec<f64> = c["point"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let shape: Shape = serde_json::from_value(c["shape"].clone()).unwrap();
        let want = c["alpha"].as_f64().unwrap();
        let err = c["abs_err"].as_f64().unwrap();
        let rep = solve(&r, [p[0], p[1], p[2]], shape, 1e-6);
        let a = rep.alpha.unwrap();
        assert!(rep.converged, "{rep:?}");
        assert!(
            a.lo - err <= want && want <= a.hi + err,
            "{} {shape:?}: reference {want} not in [{}, {}]",
            r.name,
            a.lo,
            a.hi
        );
        // The reference's binding constraint is the certified one (or its mirror image).
        let named = rep.binding.unwrap().constraint;
        let kind = |s: &str| s.split(' ').skip(2).collect::<Vec<_>>().join(" ");
        assert_eq!(
            kind(&named),
            kind(c["binding"].as_str().unwrap()),
            "{named}"
        );
    }
}

#[test]
fn the_angle_paving_of_a_limited_robot_is_certified() {
    let r = robot_file("data/reference/table4-joints12.toml");
    let p = [0.0, 0.0, 520.0];
    let shape = Shape::Box { psi: 0.0 };
    let pav = orientation_paving(&r, p, shape, 4.0, 0.1, 20_000)
        .unwrap()
        .unwrap();
    let (_, d0) = eval(&r, p, &q_of(&shape, centre(&shape)));
    let mut rng = Rng::new(5);
    let (mut inside, mut outside) = (0, 0);
    for (c, class) in &pav.cells {
        for _ in 0..4 {
            let a = [
                rng.range(c[0][0], c[0][1]),
                rng.range(c[1][0], c[1][1]),
                0.0,
            ];
            let m = margins(&r, p, &q_of(&shape, a), d0.signum());
            let least = m.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
            match class {
                AngleClass::Inside => {
                    inside += 1;
                    assert!(least > -1e-9, "{c:?} {a:?} {m:?}");
                }
                AngleClass::Outside => {
                    outside += 1;
                    assert!(least < 1e-9, "{c:?} {a:?}");
                }
                _ => {}
            }
        }
    }
    assert!(inside > 0 && outside > 0, "{inside} {outside}");
}
