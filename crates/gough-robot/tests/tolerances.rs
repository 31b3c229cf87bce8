//! Robot families (manufacturing tolerances): robot files, exactness of the degenerate cases,
//! the robust semantics of the pavings checked with independent f64 kinematics on sampled
//! members, monotonicity, and an independent reference volume.

use gough_core::{IntervalBox, Status};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{
    DetMethod, Model, ModelError, MsfsOptions, Orientation, Paving, PavingOptions, PavingTarget,
    Robot, RobotError, WorkspaceMethod,
};
use gough_test_support::{reference, Rng};

const FAMILY: &str = include_str!("../../../robots/table4-tolerances.toml");

fn with_tolerance(base: f64, platform: f64, stroke: f64) -> Robot {
    Robot::from_toml_str(&tolerance_table(
        TABLE4_TOML,
        &format!("base = {base:?}\nplatform = {platform:?}\nstroke = {stroke:?}"),
    ))
    .unwrap()
}

/// `file` with a `[tolerance]` table of `body` appended.
fn tolerance_table(file: &str, body: &str) -> String {
    format!("{file}\n[tolerance]\n{body}\n")
}

fn modest_box() -> IntervalBox {
    IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap()
}

fn pave(robot: &Robot, target: PavingTarget, region: IntervalBox, eps: f64) -> Paving {
    let m = Model::new(robot.clone(), Orientation::identity(), Some(region)).unwrap();
    let mut o = PavingOptions::new(target);
    o.eps = eps;
    o.threads = 2;
    m.paving(&o, true, &mut gough_core::Discard).unwrap()
}

fn ws_target() -> PavingTarget {
    PavingTarget::Workspace(WorkspaceMethod::Contract)
}

/// Every number of the `[[legs]]` of Table IV written as a degenerate interval `[v, v]`.
fn degenerate_table4() -> String {
    let mut out = String::new();
    for line in TABLE4_TOML.lines() {
        match line.split_once(" = [") {
            Some((key, rest)) if ["base", "platform", "stroke"].contains(&key) => {
                let nums: Vec<&str> = rest
                    .trim_end_matches(']')
                    .split(',')
                    .map(str::trim)
                    .collect();
                let iv: Vec<String> = nums.iter().map(|v| format!("[{v}, {v}]")).collect();
                out.push_str(&format!("{key} = [{}]\n", iv.join(", ")));
            }
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

#[test]
fn zero_tolerance_and_degenerate_intervals_are_the_nominal_robot() {
    let nominal = Robot::table4();
    let deg = degenerate_table4();
    assert!(deg.contains("base = [[92.58, 92.58], [99.64, 99.64], [23.10, 23.10]]"));
    for r in [
        with_tolerance(0.0, 0.0, 0.0),
        Robot::from_toml_str(&deg).unwrap(),
    ] {
        assert_eq!(r, nominal);
        assert!(!r.is_family());
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            serde_json::to_string(&nominal).unwrap()
        );
        let region =
            IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (0.0, 560.0)]).unwrap();
        for (target, eps) in [
            (ws_target(), 4.0),
            (PavingTarget::Workspace(WorkspaceMethod::Plain), 8.0),
            (PavingTarget::Singularity(DetMethod::Bernstein), 8.0),
        ] {
            let a = pave(&r, target, region, eps);
            let b = pave(&nominal, target, region, eps);
            assert_eq!(a.boxes, b.boxes, "{target:?}");
            assert_eq!(a.report.volume, b.report.volume);
        }
    }
}

/// A member of the family: each value uniform in its bounds, or one of its ends.
fn member(r: &Robot, rng: &mut Rng) -> [([f64; 3], [f64; 3], [f64; 2]); 6] {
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

/// Leg lengths at identity, in f64: `|p + b_i − a_i|`.
fn lengths(m: &[([f64; 3], [f64; 3], [f64; 2]); 6], p: [f64; 3]) -> [f64; 6] {
    m.map(|(a, b, _)| {
        ((p[0] + b[0] - a[0]).powi(2) + (p[1] + b[1] - a[1]).powi(2) + (p[2] + b[2] - a[2]).powi(2))
            .sqrt()
    })
}

fn point_in(b: &IntervalBox, rng: &mut Rng) -> [f64; 3] {
    std::array::from_fn(|k| {
        let (lo, hi) = (b.get(k).inf(), b.get(k).sup());
        (lo + (hi - lo) * (1e-6 + (1.0 - 2e-6) * rng.unit())).clamp(lo, hi)
    })
}

/// Slack in mm for the f64 evaluation of a length near 500 mm.
const SLACK: f64 = 1e-9;

#[test]
fn inner_and_outer_boxes_hold_for_sampled_members() {
    let r = Robot::from_toml_str(FAMILY).unwrap();
    assert!(r.is_family());
    let p = pave(&r, ws_target(), modest_box(), 4.0);
    let nominal = pave(&Robot::table4(), ws_target(), modest_box(), 4.0);
    assert!(p.report.counts.inner > 1000 && p.report.counts.outer > 1000);
    // The family's bracket is wider than the nominal robot's on both sides.
    assert!(p.report.volume.inner < nominal.report.volume.inner);
    assert!(p.report.volume.inner_plus_boundary > nominal.report.volume.inner_plus_boundary);
    let mut rng = Rng::new(7);
    let members: Vec<_> = (0..24).map(|_| member(&r, &mut rng)).collect();
    let inner: Vec<&IntervalBox> = p.of_class(Status::Inner).collect();
    let outer: Vec<&IntervalBox> = p.of_class(Status::Outer).collect();
    for k in 0..2000 {
        let m = &members[k % members.len()];
        let b = inner[(rng.next_u64() % inner.len() as u64) as usize];
        let x = point_in(b, &mut rng);
        for (i, l) in lengths(m, x).iter().enumerate() {
            let [lo, hi] = m[i].2;
            assert!(
                *l >= lo - SLACK && *l <= hi + SLACK,
                "inner {b:?} {x:?} leg {i}: {l}"
            );
        }
        let b = outer[(rng.next_u64() % outer.len() as u64) as usize];
        let x = point_in(b, &mut rng);
        let out = lengths(m, x)
            .iter()
            .enumerate()
            .any(|(i, l)| *l < m[i].2[0] + SLACK || *l > m[i].2[1] - SLACK);
        assert!(out, "outer {b:?} {x:?} is inside a member");
    }
}

/// f64 det J at identity for one member, rows `[l_i, b_i × l_i]`, by LU with partial pivoting.
fn det_member(m: &[([f64; 3], [f64; 3], [f64; 2]); 6], p: [f64; 3]) -> f64 {
    let mut a = [[0.0f64; 6]; 6];
    for (i, (base, plat, _)) in m.iter().enumerate() {
        let l = [0, 1, 2].map(|k| p[k] + plat[k] - base[k]);
        let u = plat;
        let c = [
            u[1] * l[2] - u[2] * l[1],
            u[2] * l[0] - u[0] * l[2],
            u[0] * l[1] - u[1] * l[0],
        ];
        a[i] = [l[0], l[1], l[2], c[0], c[1], c[2]];
    }
    let mut det = 1.0;
    for c in 0..6 {
        let piv = (c..6)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        if piv != c {
            a.swap(piv, c);
            det = -det;
        }
        det *= a[c][c];
        if a[c][c] == 0.0 {
            return 0.0;
        }
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
        }
    }
    det
}

#[test]
fn singularity_boxes_hold_for_sampled_members() {
    let r = Robot::from_toml_str(FAMILY).unwrap();
    let region =
        IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (0.0, 560.0)]).unwrap();
    let p = pave(
        &r,
        PavingTarget::Singularity(DetMethod::Bernstein),
        region,
        16.0,
    );
    let inner: Vec<&IntervalBox> = p.of_class(Status::Inner).collect();
    let outer: Vec<&IntervalBox> = p.of_class(Status::Outer).collect();
    assert!(inner.len() > 100, "{:?}", p.report.counts);
    let mut rng = Rng::new(11);
    for k in 0..3000 {
        let m = member(&r, &mut rng);
        let b = inner[(rng.next_u64() % inner.len() as u64) as usize];
        let x = point_in(b, &mut rng);
        assert!(det_member(&m, x) > 0.0, "inner {b:?} {x:?}");
        if !outer.is_empty() && k % 2 == 0 {
            let b = outer[(rng.next_u64() % outer.len() as u64) as usize];
            let x = point_in(b, &mut rng);
            assert!(det_member(&m, x) < 0.0, "outer {b:?} {x:?}");
        }
    }
}

#[test]
fn a_wider_tolerance_never_gives_a_tighter_bracket() {
    let mut prev: Option<(f64, f64)> = None;
    for t in [0.0, 0.25, 0.5, 1.0] {
        let p = pave(
            &with_tolerance(t, t, t / 2.0),
            ws_target(),
            modest_box(),
            4.0,
        );
        let v = p.report.volume;
        if let Some((inner, all)) = prev {
            assert!(v.inner <= inner, "t = {t}: {} > {inner}", v.inner);
            assert!(v.inner_plus_boundary >= all, "t = {t}");
        }
        prev = Some((v.inner, v.inner_plus_boundary));
    }
}

#[test]
fn robust_volume_matches_the_independent_reference() {
    let doc = reference("tolerance.json");
    assert_eq!(doc["robot"], "robots/table4-tolerances.toml");
    let (lo, hi) = (
        doc["lower"].as_f64().unwrap(),
        doc["upper"].as_f64().unwrap(),
    );
    assert!(lo < hi);
    let r = Robot::from_toml_str(FAMILY).unwrap();
    let p = pave(&r, ws_target(), modest_box(), 2.0);
    let v = p.report.volume;
    assert!(
        v.inner <= hi,
        "certified inner {} > reference upper {hi}",
        v.inner
    );
    assert!(
        v.inner <= hi && lo <= v.inner_plus_boundary,
        "[{}, {}] vs [{lo}, {hi}]",
        v.inner,
        v.inner_plus_boundary
    );
}

fn refused(toml: &str) -> RobotError {
    Robot::from_toml_str(toml).unwrap_err()
}

#[test]
fn bad_families_are_refused() {
    let inverted = TABLE4_TOML.replacen("92.58, 99.64", "[93.08, 92.08], 99.64", 1);
    assert!(matches!(
        refused(&inverted),
        RobotError::Inverted {
            leg: 1,
            field: "base",
            ..
        }
    ));
    for (t, field) in [("-0.5", "base"), ("nan", "base"), ("inf", "base")] {
        let e = refused(&tolerance_table(TABLE4_TOML, &format!("{field} = {t}")));
        assert!(matches!(e, RobotError::Tolerance { .. }), "{e}");
        assert!(e.to_string().contains("tolerance.base"), "{e}");
    }
    let e = refused(&tolerance_table(TABLE4_TOML, "basis = 1"));
    assert!(matches!(e, RobotError::Toml(_)), "{e}");
    // rho_max − rho_min = 50: a stroke tolerance of 25 makes sup rho_min = inf rho_max.
    let e = refused(&tolerance_table(TABLE4_TOML, "stroke = 25"));
    assert!(matches!(e, RobotError::StrokeFamily { leg: 1, .. }), "{e}");
    assert!(e.to_string().contains("too wide"), "{e}");
    assert!(Robot::from_toml_str(&tolerance_table(TABLE4_TOML, "stroke = 24.9")).is_ok());
    let e = refused(&TABLE4_TOML.replacen("[454.5, 504.5]", "[[-0.1, 1], 504.5]", 1));
    assert!(matches!(e, RobotError::StrokeFamily { leg: 1, .. }), "{e}");
    let e = refused(&TABLE4_TOML.replacen("[454.5, 504.5]", "[454.5, [450, 460]]", 1));
    assert!(matches!(e, RobotError::StrokeFamily { leg: 1, .. }), "{e}");
    let e = refused(&TABLE4_TOML.replacen("92.58, 99.64", "[1, 2, 3], 99.64", 1));
    assert!(e.to_string().contains("exactly 2 numbers"), "{e}");
    // Base boxes of legs 1 and 2 that meet: a member shares a base point.
    let e = refused(&TABLE4_TOML.replacen(
        "base = [92.58, 99.64, 23.10]",
        "base = [[92.58, 132.58], [30.36, 99.64], 23.10]",
        1,
    ));
    assert!(
        matches!(
            e,
            RobotError::SharedJoint {
                a: 1,
                b: 2,
                which: "base",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn explicit_intervals_and_the_table_add_up() {
    let r = Robot::from_toml_str(&tolerance_table(
        &TABLE4_TOML
            .replacen("92.58, 99.64", "[92.08, 93.08], 99.64", 1)
            .replacen("[454.5, 504.5]", "[[454.3, 454.7], 504.5]", 1),
        "base = 0.5",
    ))
    .unwrap();
    let b = r.legs[0].bounds();
    assert!((b.base[0][0] - 91.58).abs() < 1e-12 && b.base[0][0] <= 92.08 - 0.5);
    assert!((b.base[0][1] - 93.58).abs() < 1e-12 && b.base[0][1] >= 93.08 + 0.5);
    assert_eq!(b.stroke[0], [454.3, 454.7]);
    assert_eq!(b.stroke[1], [504.5, 504.5]);
    assert_eq!(b.platform[0], [30.0, 30.0]);
    assert!((r.legs[0].base[0] - 92.58).abs() < 1e-12);
    assert!(r.legs[0].base_iv(0).inf() == b.base[0][0]);
    assert!(r.legs[1].platform_iv(0).is_singleton());
}

#[test]
fn json_round_trips_and_exact_robots_serialise_as_before() {
    let fam = Robot::from_toml_str(FAMILY).unwrap();
    let text = serde_json::to_string(&fam).unwrap();
    // Outward rounding: 454.5 − 0.2 is not a double, its lower neighbour is kept.
    assert!(
        text.contains("\"base\":[[92.08,93.08],[99.14,100.14],[22.6,23.6]]")
            && text.contains("\"stroke\":[[454.29999999999995,454.70000000000005],"),
        "{text}"
    );
    let back: Robot = serde_json::from_str(&text).unwrap();
    assert_eq!(back, fam);
    // The embedded robot of a paving file reads back as the same family.
    let p = pave(&fam, ws_target(), modest_box(), 16.0);
    let back: Paving = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back.report.robot, fam);
    // Exact robots: the JSON of the former `[f64; 3]` / `[f64; 2]` arrays.
    #[derive(serde::Serialize)]
    struct OldLeg {
        base: [f64; 3],
        platform: [f64; 3],
        stroke: [f64; 2],
    }
    #[derive(serde::Serialize)]
    struct OldRobot {
        name: String,
        legs: Vec<OldLeg>,
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        let r = Robot::from_file(&path).unwrap();
        if r.is_family() || r.has_limits() {
            // Families, joint limits and diameters are serialised (tests/joints.rs,
            // tests/interference.rs, above).
            continue;
        }
        n += 1;
        assert!(!r.is_family(), "{}", path.display());
        let old = OldRobot {
            name: r.name.clone(),
            legs: r
                .legs
                .iter()
                .map(|l| OldLeg {
                    base: l.base,
                    platform: l.platform,
                    stroke: l.stroke,
                })
                .collect(),
        };
        assert_eq!(
            serde_json::to_string_pretty(&r).unwrap(),
            serde_json::to_string_pretty(&old).unwrap()
        );
        let back: Robot = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
    }
    assert!(n >= 3);
}

#[test]
fn the_paper_msfs_refuses_a_family_and_the_msfs_over_a_set_is_robust() {
    let fam = Robot::from_toml_str(FAMILY).unwrap();
    let m = Model::new(fam.clone(), Orientation::identity(), None).unwrap();
    // The certified MSFS gives the robust ball (see tests/robust_msfs.rs).
    let o = MsfsOptions {
        tol: 1e-3,
        ..MsfsOptions::default()
    };
    assert!(m.msfs(&o).unwrap().radius().is_some());
    let e = m
        .paper_msfs(&gough_robot::PaperOptions::default())
        .unwrap_err();
    assert!(
        matches!(&e, ModelError::Option(s) if s.contains("tolerances")),
        "{e}"
    );
    let set =
        gough_robot::OrientationSet::euler_range([-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]).unwrap();
    // Pavings and the MSFS over a set are robust (tests/set_family.rs): the ball over the set
    // is no larger than at the identity.
    let sm = Model::with_orientation_set(fam, set, gough_robot::SetMode::Total, None).unwrap();
    let over_set = sm.msfs(&o).unwrap().radius().unwrap();
    let at_identity = m.msfs(&o).unwrap().radius().unwrap();
    assert!(over_set.lo <= at_identity.hi.unwrap());
    // The exact det J ≡ 0 test needs exact inputs.
    assert!(!m.det_identically_zero());
}
