//! Design families and the certified design optimum: parsing, the family formulas against an
//! independent evaluation, the upper bound's promise on sampled members, the optimum against
//! sampled members and against the independent reference grid (`design_grid.json`).

use gough_core::{iv, point, Interval};
use gough_robot::design::{
    evaluate, map, optimize, Bounder, Design, DesignError, MapOptions, OptimizeOptions,
};
use gough_robot::Robot;
use gough_test_support::{reference, Rng};
use std::path::PathBuf;

fn designs_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../designs")
}

/// The semi-regular family written out independently: leg i's base and platform joints.
fn semi_regular(d: &[f64]) -> [([f64; 3], [f64; 3]); 6] {
    std::array::from_fn(|i| {
        let pair = (i / 2) as f64;
        let tb = 30.0 - 120.0 * pair + if i % 2 == 0 { d[1] } else { -d[1] };
        let tp = 90.0 - 120.0 * i.div_ceil(2) as f64 + if i % 2 == 0 { -d[3] } else { d[3] };
        let (sb, cb) = tb.to_radians().sin_cos();
        let (sp, cp) = tp.to_radians().sin_cos();
        ([d[0] * cb, d[0] * sb, d[4]], [d[2] * cp, d[2] * sp, d[5]])
    })
}

/// A small design text: the 2-parameter family over a tilt set of `tilt` degrees.
fn two_param(tilt: f64, extra: &str) -> String {
    format!(
        r#"
name = "test"
family = "semi-regular"
[parameters]
base_radius = [120, 160]
base_half_angle = 17.102
platform_radius = [60, 100]
platform_half_angle = 22.34
base_z = 23.1
platform_z = -37.1
stroke = [454.5, 504.5]
[nominal]
base_radius = 136.013
platform_radius = 78.924
[objective]
maximize = "msfs"
orientation = {{ tilt_max = {tilt} }}
region = [[-250, 250], [-250, 250], [300, 700]]
{extra}
"#
    )
}

#[test]
fn table_iv_is_the_nominal_member_of_the_example_family() {
    for f in [
        "semi-regular.toml",
        "semi-regular-2.toml",
        "semi-regular-4.toml",
    ] {
        let d = Design::from_file(&designs_dir().join(f)).unwrap();
        let r = d.robot_at(&d.nominal()).unwrap();
        let t = Robot::table4();
        for (a, b) in r.legs.iter().zip(&t.legs) {
            for k in 0..3 {
                assert!((a.base[k] - b.base[k]).abs() < 0.01, "{f}: {a:?} vs {b:?}");
                assert!((a.platform[k] - b.platform[k]).abs() < 0.01, "{f}");
            }
            assert_eq!(a.stroke, b.stroke);
        }
    }
}

#[test]
fn members_follow_the_family_formula() {
    let d = Design::from_file(&designs_dir().join("semi-regular.toml")).unwrap();
    let mut rng = Rng::new(7);
    for _ in 0..50 {
        let p: Vec<f64> = d
            .params
            .iter()
            .map(|q| {
                if q.is_free() {
                    rng.range(q.range[0], q.range[1])
                } else {
                    q.range[0]
                }
            })
            .collect();
        let r = d.robot_at(&p).unwrap();
        let want = semi_regular(&p);
        for (l, (a, b)) in r.legs.iter().zip(want) {
            for k in 0..3 {
                assert!((l.base[k] - a[k]).abs() < 1e-9);
                assert!((l.platform[k] - b[k]).abs() < 1e-9);
            }
            assert_eq!(l.stroke, [p[6], p[7]]);
        }
    }
}

/// Random sub-box of the family and a random point in it.
fn sub_box(d: &Design, rng: &mut Rng) -> (Vec<Interval>, Vec<f64>) {
    let mut bx = Vec::new();
    let mut pt = Vec::new();
    for q in &d.params {
        if q.is_free() {
            let a = rng.range(q.range[0], q.range[1]);
            let b = rng.range(q.range[0], q.range[1]);
            let (lo, hi) = (a.min(b), a.max(b));
            bx.push(iv(lo, hi));
            pt.push(if hi > lo { rng.range(lo, hi) } else { lo });
        } else {
            bx.push(point(q.range[0]));
            pt.push(q.range[0]);
        }
    }
    (bx, pt)
}

#[test]
fn geometry_encloses_members_and_their_derivatives() {
    let d = Design::from_file(&designs_dir().join("semi-regular.toml")).unwrap();
    let free = d.free();
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let (bx, pt) = sub_box(&d, &mut rng);
        let g = d.geometry(&bx, &free);
        let want = semi_regular(&pt);
        for i in 0..6 {
            for k in 0..3 {
                assert!(g.a[i][k].contains(want[i].0[k]), "a {i} {k}");
                assert!(g.b[i][k].contains(want[i].1[k]), "b {i} {k}");
            }
            assert!(g.rho[i][0].contains(pt[6]) && g.rho[i][1].contains(pt[7]));
        }
        // Central differences (step h) lie within the derivative enclosure widened by O(h²).
        for (j, &k) in free.iter().enumerate() {
            let h = 1e-4;
            let (mut p1, mut p0) = (pt.clone(), pt.clone());
            p1[k] += h;
            p0[k] -= h;
            let (w1, w0) = (semi_regular(&p1), semi_regular(&p0));
            let hull = |x: Interval| iv(x.inf() - 1e-6, x.sup() + 1e-6);
            // The enclosure over a box containing p ± h.
            let mut bb = bx.clone();
            bb[k] = iv(bx[k].inf().min(p0[k]), bx[k].sup().max(p1[k]));
            let gg = d.geometry(&bb, &free);
            for i in 0..6 {
                for c in 0..3 {
                    let fa = (w1[i].0[c] - w0[i].0[c]) / (2.0 * h);
                    let fb = (w1[i].1[c] - w0[i].1[c]) / (2.0 * h);
                    assert!(hull(gg.da[j][i][c]).contains(fa), "da {k} {i} {c}");
                    assert!(hull(gg.db[j][i][c]).contains(fb), "db {k} {i} {c}");
                }
            }
        }
    }
}

/// f64 rotation of the tilt set: `Rz(a)·Ry(t)·Rz(−a)`.
fn tilt_rot(a: f64, t: f64) -> [[f64; 3]; 3] {
    let (sa, ca) = a.to_radians().sin_cos();
    let (st, ct) = t.to_radians().sin_cos();
    let rz = |s: f64, c: f64| [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let ry = [[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]];
    let mul = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| x[i][k] * y[k][j]).sum()))
    };
    mul(mul(rz(sa, ca), ry), rz(-sa, ca))
}

/// Samples of random small nodes of `text`'s family: the least stroke slack at the node's
/// orientations (and, with the ball in the region, the distance to its faces) never exceeds
/// the node's bound. `free` maps node coordinates 3.. to `semi_regular`'s parameters.
fn check_node_bounds(text: &str, free: &[usize], seed: u64) {
    let d = Design::from_toml_str(text, None).unwrap();
    let region = [[-250.0, 250.0], [-250.0, 250.0], [300.0, 700.0]];
    let b = Bounder::new(&d, region);
    let mut rng = Rng::new(seed);
    let root = b.root();
    for n in 0..300 {
        // A random node around a random point, from 5 % of the ranges down to 5e-5.
        let scale = 0.05 * 10f64.powi(-(n % 4));
        let x: Vec<[f64; 2]> = root
            .iter()
            .map(|r| {
                let c = rng.range(r[0], r[1]);
                let w = (r[1] - r[0]) * rng.range(0.0, scale);
                [(c - w).max(r[0]), (c + w).min(r[1])]
            })
            .collect();
        let nb = b.bound(&x, &[[0.0; 3]; 12], true);
        for _ in 0..20 {
            let y: Vec<f64> = x.iter().map(|r| rng.range(r[0], r[1])).collect();
            let mut p = vec![136.013, 17.102, 78.924, 22.34, 23.1, -37.1, 454.5, 504.5];
            for (j, &k) in free.iter().enumerate() {
                p[k] = y[3 + j];
            }
            let legs = semi_regular(&p);
            // min over constraints at the node's chosen orientations: r(c) is below it.
            let mut m = f64::INFINITY;
            for j in 0..12 {
                let (a, bb) = legs[j / 2];
                let q = tilt_rot(nb.worst[j][0], nb.worst[j][1]);
                let qb: Vec<f64> = (0..3)
                    .map(|r| q[r][0] * bb[0] + q[r][1] * bb[1] + q[r][2] * bb[2])
                    .collect();
                let len = (0..3)
                    .map(|k| (y[k] - a[k] + qb[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                m = m.min(if j % 2 == 0 { len - 454.5 } else { 504.5 - len });
            }
            if d.objective.ball_in_region {
                for k in 0..3 {
                    m = m.min(y[k] - region[k][0]).min(region[k][1] - y[k]);
                }
            }
            assert!(m <= nb.ub + 1e-9, "sampled {m} above the bound {}", nb.ub);
        }
    }
}

#[test]
fn node_bound_is_above_every_sampled_stroke_slack() {
    check_node_bounds(&two_param(10.0, ""), &[0, 2], 3);
    check_node_bounds(&two_param(4.0, "ball_in_region = true"), &[0, 2], 4);
    let four = std::fs::read_to_string(designs_dir().join("semi-regular-4.toml")).unwrap();
    check_node_bounds(&four, &[0, 1, 2, 3], 5);
}

#[test]
fn bad_design_files_are_refused() {
    let base = two_param(5.0, "");
    let cases: Vec<(String, &str)> = vec![
        (base.replace("semi-regular", "hexagonal"), "unknown family"),
        (
            base.replace("base_z = 23.1", "base_z = 23.1\nbase_radiuss = 3"),
            "unknown parameter",
        ),
        (base.replace("[120, 160]", "[160, 120]"), "lo > hi"),
        (
            base.replace("\"msfs\"", "\"dexterity\""),
            "unknown objective",
        ),
        (base.replace("platform_radius = [60, 100]\n", ""), "missing"),
        (
            base.replace(
                "stroke = [454.5, 504.5]",
                "stroke = [[440, 500], [490, 510]]",
            ),
            "too wide",
        ),
        (base.replace("[60, 100]", "[-5, 100]"), "radius"),
        (base.replace("22.34\n", "65\n"), "half angle"),
        (
            base.replace("{ tilt_max = 5 }", "{ tilt_max = 5, euler = [0, 0, 0] }"),
            "exactly one",
        ),
        (
            base.replace("platform_radius = 78.924", "platform_radius = 178.924"),
            "outside the range",
        ),
        (
            base.clone() + "\n[constraints]\nmin_stroke_ratio = -1\n",
            "> 0",
        ),
    ];
    for (text, want) in cases {
        let e = Design::from_toml_str(&text, None).expect_err(want);
        assert!(
            e.to_string().contains(want),
            "expected {want:?} in the error, got {e}"
        );
    }
    let general = "name = \"g\"\nfamily = \"general\"\n[objective]\nmaximize = \"msfs\"\norientation = { euler = [0, 0, 0] }\n";
    assert!(matches!(
        Design::from_toml_str(general, None),
        Err(DesignError::NoRobot)
    ));
}

#[test]
fn the_optimum_bounds_every_sampled_member_and_is_certified() {
    let d = Design::from_toml_str(&two_param(5.0, ""), None).unwrap();
    let r = optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    assert!(r.converged && r.lo <= r.hi && r.hi - r.lo <= 1e-3 * r.hi);
    // d* is a member: its robot is the family formula at d*, inside the ranges.
    for (q, v) in d.params.iter().zip(&r.design) {
        assert!(q.range[0] <= *v && *v <= q.range[1]);
    }
    let want = semi_regular(&r.design);
    for (l, (a, b)) in r.robot.legs.iter().zip(want) {
        for k in 0..3 {
            assert!((l.base[k] - a[k]).abs() < 1e-9 && (l.platform[k] - b[k]).abs() < 1e-9);
        }
    }
    // Its certified objective is lo.
    let gough_robot::design::Optimum::Msfs(m) = &r.optimum else {
        panic!("an MSFS objective")
    };
    assert_eq!(m.radius().unwrap().lo, r.lo);
    // No sampled member has a certified objective above hi.
    let region = d.region().unwrap();
    let mut rng = Rng::new(5);
    let mut samples = vec![d.nominal()];
    for _ in 0..6 {
        let mut p = d.nominal();
        p[0] = rng.range(120.0, 160.0);
        p[2] = rng.range(60.0, 100.0);
        samples.push(p);
    }
    let mut corner = d.nominal();
    (corner[0], corner[2]) = (160.0, 60.0);
    samples.push(corner);
    for p in samples {
        let (e, _) = evaluate(&d, &region, &p, 1e-4, None).unwrap();
        assert!(e.lo <= r.hi, "member {p:?}: {} above hi {}", e.lo, r.hi);
    }
}

#[test]
fn a_family_of_one_design_is_that_robots_msfs() {
    let one = two_param(5.0, "")
        .replace("[120, 160]", "136.013")
        .replace("[60, 100]", "78.924");
    let d = Design::from_toml_str(&one, None).unwrap();
    assert!(d.free().is_empty());
    let r = optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    let set = gough_robot::OrientationSet::tilt_torsion(5.0, [0.0, 0.0]).unwrap();
    let m = gough_robot::Model::with_orientation_set(
        d.robot_at(&d.nominal()).unwrap(),
        set,
        gough_robot::SetMode::Total,
        Some(d.region().unwrap()),
    )
    .unwrap();
    let s = m.msfs(&gough_robot::MsfsOptions::default()).unwrap();
    let rad = s.radius().unwrap();
    assert_eq!((r.lo, r.hi), (rad.lo, rad.hi.unwrap()));
    assert!(r.converged);
}

#[test]
fn the_search_does_not_depend_on_the_thread_count() {
    let d = Design::from_toml_str(&two_param(5.0, ""), None).unwrap();
    let run = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!((a.lo, a.hi, a.nodes), (b.lo, b.hi, b.nodes));
    assert_eq!(a.design, b.design);
}

#[test]
fn design_constraints_prune_and_are_met() {
    // The joints of a pair are 2 R sin(h) apart (the other pairs farther): a spacing of 55 mm
    // holds on the base and needs R_p ≥ 55 / (2 sin 22.34°) ≈ 72.35 mm on the platform, which
    // cuts off the unconstrained optimum (R_p = 60).
    let d = Design::from_toml_str(
        &two_param(5.0, "[constraints]\nmin_joint_spacing = 55\n"),
        None,
    )
    .unwrap();
    let r = optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    let legs = semi_regular(&r.design);
    for i in 0..6 {
        for j in i + 1..6 {
            for (p, q) in [(legs[i].0, legs[j].0), (legs[i].1, legs[j].1)] {
                let dist = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
                assert!(dist >= 55.0 - 1e-9, "joints {i}, {j}: {dist}");
            }
        }
    }
    // The objective falls by about 0.19 mm per mm of R_p: within tol, R_p is near 72.35.
    assert!(
        r.converged && (r.design[2] - 72.35).abs() < 0.25,
        "{:?}",
        r.design
    );
    // 61 mm needs R_p ≥ 80.25 > 80: no member meets it.
    let none = Design::from_toml_str(
        &two_param(5.0, "[constraints]\nmin_joint_spacing = 61\n").replace("[60, 100]", "[60, 80]"),
        None,
    )
    .unwrap();
    assert!(optimize(&none, &OptimizeOptions::default(), &mut |_| {}).is_err());
}

#[test]
fn the_reference_grid_lies_under_the_bracket_and_inside_the_map() {
    let refv = reference("design_grid.json");
    let d = Design::from_toml_str(&two_param(10.0, ""), None).unwrap();
    let r = optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    let best = refv["max"]["r_star"].as_f64().unwrap();
    let err = refv["max"]["abs_err"].as_f64().unwrap();
    assert!(
        r.lo - err <= best && best <= r.hi + err,
        "reference max {best} outside [{}, {}]",
        r.lo,
        r.hi
    );
    let grid = &refv["grid"];
    let rb: Vec<f64> = serde_json::from_value(grid["base_radius"].clone()).unwrap();
    let rp: Vec<f64> = serde_json::from_value(grid["platform_radius"].clone()).unwrap();
    let vals: Vec<Vec<f64>> = serde_json::from_value(grid["r_star"].clone()).unwrap();
    let errs: Vec<Vec<f64>> = serde_json::from_value(grid["abs_err"].clone()).unwrap();
    for (i, row) in vals.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            assert!(
                *v <= r.hi + errs[i][j],
                "grid ({}, {}) {v} above hi",
                rb[i],
                rp[j]
            );
        }
    }
    // A 3 × 3 map on the reference grid's corners and centre: every bracket holds the value.
    let m = map(
        &d,
        &MapOptions {
            vary: vec!["base_radius".into(), "platform_radius".into()],
            steps: vec![3, 3],
            tol: 1e-4,
            cancel: None,
            exchange: None,
        },
        &|_, _| {},
    )
    .unwrap();
    for p in &m.points {
        let i = rb.iter().position(|&x| x == p.values[0]).unwrap();
        let j = rp.iter().position(|&x| x == p.values[1]).unwrap();
        let [lo, hi] = p.bracket.unwrap();
        let (v, e) = (vals[i][j], errs[i][j]);
        assert!(
            lo - e <= v && v <= hi + e,
            "{:?}: {v} outside [{lo}, {hi}]",
            p.values
        );
    }
}

/// The 2-parameter family with the volume objective at one orientation, box A, eps 4.
fn volume_family(extra: &str) -> String {
    two_param(5.0, extra)
        .replace("\"msfs\"", "\"total-workspace-volume\"")
        .replace("{ tilt_max = 5 }", "{ euler = [10, 5, 0] }\neps = 4")
        .replace(
            "[[-250, 250], [-250, 250], [300, 700]]",
            "[[-150, 150], [-150, 150], [400, 560]]",
        )
}

#[test]
fn the_volume_optimum_bounds_every_sampled_member() {
    let d = Design::from_toml_str(&volume_family(""), None).unwrap();
    let opts = OptimizeOptions {
        max_boxes: 24,
        ..OptimizeOptions::default()
    };
    let r = optimize(&d, &opts, &mut |_| {}).unwrap();
    assert!(r.lo <= r.hi);
    let gough_robot::design::Optimum::Volume(p) = &r.optimum else {
        panic!("a volume objective")
    };
    assert_eq!(p.volume.inner, r.lo);
    // Every sampled member's proved inner volume is at most hi.
    let region = d.region().unwrap();
    let mut rng = Rng::new(9);
    for _ in 0..6 {
        let mut q = d.nominal();
        q[0] = rng.range(120.0, 160.0);
        q[2] = rng.range(60.0, 100.0);
        let m = gough_robot::Model::new(
            d.robot_at(&q).unwrap(),
            gough_robot::Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap(),
            Some(region),
        )
        .unwrap();
        let opts = gough_robot::PavingOptions {
            eps: 2.0,
            ..gough_robot::PavingOptions::new(gough_robot::PavingTarget::Workspace(
                gough_robot::WorkspaceMethod::Contract,
            ))
        };
        let v = m.pave(&opts, &mut gough_core::Discard).unwrap().volume;
        assert!(
            v.inner <= r.hi,
            "member {q:?}: {} above hi {}",
            v.inner,
            r.hi
        );
    }
}

#[test]
fn the_volume_over_a_set_bounds_every_sampled_members_total_workspace() {
    let text = volume_family("").replace(
        "{ euler = [10, 5, 0] }",
        "{ euler_range = [[-2, 2], [-2, 2], [0, 0]] }",
    );
    let d = Design::from_toml_str(&text, None).unwrap();
    let opts = OptimizeOptions {
        max_boxes: 2,
        ..OptimizeOptions::default()
    };
    let r = optimize(&d, &opts, &mut |_| {}).unwrap();
    assert!(r.lo <= r.hi && r.lo > 0.0, "[{}, {}]", r.lo, r.hi);
    let gough_robot::design::Optimum::Volume(p) = &r.optimum else {
        panic!("a volume objective")
    };
    assert_eq!(p.volume.inner, r.lo);
    let set =
        gough_robot::OrientationSet::euler_range([-2.0, 2.0], [-2.0, 2.0], [0.0, 0.0]).unwrap();
    let region = d.region().unwrap();
    let mut rng = Rng::new(21);
    let mut at_identity = 0.0f64;
    for k in 0..3 {
        let mut q = d.nominal();
        if k > 0 {
            q[0] = rng.range(120.0, 160.0);
            q[2] = rng.range(60.0, 100.0);
        }
        let robot = d.robot_at(&q).unwrap();
        let popts = gough_robot::PavingOptions {
            eps: 4.0,
            ..gough_robot::PavingOptions::new(gough_robot::PavingTarget::Workspace(
                gough_robot::WorkspaceMethod::Contract,
            ))
        };
        let m = gough_robot::Model::with_orientation_set(
            robot.clone(),
            set,
            gough_robot::SetMode::Total,
            Some(region),
        )
        .unwrap();
        let v = m.pave(&popts, &mut gough_core::Discard).unwrap().volume;
        assert!(
            v.inner <= r.hi,
            "member {q:?}: {} above hi {}",
            v.inner,
            r.hi
        );
        if k == 0 {
            // The total workspace is smaller than the workspace at one orientation of the set.
            let one =
                gough_robot::Model::new(robot, gough_robot::Orientation::identity(), Some(region))
                    .unwrap()
                    .pave(&popts, &mut gough_core::Discard)
                    .unwrap()
                    .volume;
            at_identity = one.inner_plus_boundary;
            assert!(v.inner < at_identity, "{} vs {at_identity}", v.inner);
        }
    }
    assert!(at_identity > 0.0);
}

#[test]
fn one_member_volume_holds_the_reference_volume() {
    // Table IV (to 0.005 mm) at the identity on box A: 1989711.14 ± 10 mm³ (independent).
    let one = volume_family("")
        .replace("[120, 160]", "136.013")
        .replace("[60, 100]", "78.924")
        .replace("euler = [10, 5, 0]", "euler = [0, 0, 0]")
        .replace(
            "[nominal]\nbase_radius = 136.013\nplatform_radius = 78.924\n",
            "",
        );
    let d = Design::from_toml_str(&one, None).unwrap();
    let r = optimize(&d, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    let v = reference("workspace_volume.json");
    let want = v["cases"][0]["value"].as_f64().unwrap();
    assert!(
        r.lo <= want + 2000.0 && want - 2000.0 <= r.hi,
        "[{}, {}] vs {want}",
        r.lo,
        r.hi
    );
}

#[test]
fn a_general_family_has_the_robot_files_intervals_as_parameters() {
    // Leg 1's longest length free: the ball grows with it until other legs bind (a flat
    // objective above that, which the search must still bound everywhere).
    let robot = gough_robot::robot::TABLE4_TOML.replacen(
        "stroke = [454.5, 504.5]",
        "stroke = [454.5, [495, 508]]",
        1,
    );
    let dir = std::env::temp_dir().join(format!("gough-design-general-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("r.toml"), robot).unwrap();
    let text = r#"
name = "general"
family = "general"
robot = "r.toml"
[objective]
maximize = "msfs"
orientation = { tilt_max = 5 }
region = [[-250, 250], [-250, 250], [300, 700]]
"#;
    let d = Design::from_toml_str(text, Some(&dir)).unwrap();
    let free: Vec<&str> = d
        .free()
        .iter()
        .map(|&k| d.params[k].name.as_str())
        .collect();
    assert_eq!(free, ["leg1.stroke.max"]);
    let opts = OptimizeOptions {
        tol: 1e-2,
        ..OptimizeOptions::default()
    };
    let r = optimize(&d, &opts, &mut |_| {}).unwrap();
    assert!(r.converged && r.lo <= r.hi);
    // d* is a member: the robot's values are its parameters.
    for (i, l) in r.robot.legs.iter().enumerate() {
        let p = &r.design[8 * i..8 * i + 8];
        assert_eq!(l.base, [p[0], p[1], p[2]]);
        assert_eq!(l.platform, [p[3], p[4], p[5]]);
        assert_eq!(l.stroke, [p[6], p[7]]);
    }
    for (q, v) in d.params.iter().zip(&r.design) {
        assert!(q.range[0] <= *v && *v <= q.range[1], "{}", q.name);
    }
    // Sampled members stay under hi.
    let region = d.region().unwrap();
    let mut rng = Rng::new(21);
    for _ in 0..4 {
        let mut p = d.nominal();
        for &k in &d.free() {
            p[k] = rng.range(d.params[k].range[0], d.params[k].range[1]);
        }
        let (e, _) = evaluate(&d, &region, &p, 1e-4, None).unwrap();
        assert!(e.lo <= r.hi, "{p:?}: {} above {}", e.lo, r.hi);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
