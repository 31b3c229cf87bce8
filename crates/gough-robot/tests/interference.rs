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

/// `LEGS` with a symmetric tolerance (mm) on every joint coordinate.
fn legs_family(tol: f64) -> Robot {
    let (head, legs) = LEGS.split_at(LEGS.find("[[legs]]").unwrap());
    Robot::from_toml_str(&format!(
        "{head}\n[tolerance]\nbase = {tol}\nplatform = {tol}\n\n{legs}"
    ))
    .unwrap()
}

/// Joint coordinates of one member: each coordinate of the family's box at `pick(lo, hi)`.
fn member(r: &Robot, mut pick: impl FnMut(f64, f64) -> f64) -> Vec<([f64; 3], [f64; 3])> {
    r.legs
        .iter()
        .map(|l| {
            let b = l.bounds();
            (
                b.base.map(|[lo, hi]| pick(lo, hi)),
                b.platform.map(|[lo, hi]| pick(lo, hi)),
            )
        })
        .collect()
}

#[test]
fn family_pair_distances_hold_for_every_sampled_member_and_close() {
    // Legs 4-5 touch the optimal ball of Table IV with thick legs at (20°, 20°, 0°); the
    // family's robust distance from centres nearby: every member is free of interference
    // within `lower` of every centre of the box (points of the ball, and every corner
    // member's touching point, checked with the independent segment distance), and a corner
    // member interferes within `upper`.
    let robot = legs_family(0.5);
    let o = tilted();
    let q = o.mid();
    let rot = |v: [f64; 3]| [0, 1, 2].map(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2]);
    let test = gough_robot::interference::InterferenceTest::new(&robot, &o.q).unwrap();
    let reach = 45.0;
    let mut rng = Rng::new(11);
    let mut closed = 0;
    for n in 0..10 {
        let c0 = [-142.2, 92.1, 488.5].map(|v| v + rng.range(-3.0, 3.0));
        let w = if n % 2 == 0 { 0.0 } else { 0.5 };
        let cb = IntervalBox::from_bounds(&c0.map(|v| (v - w, v + w))).unwrap();
        // A large budget (closes) and a small one (the lower bound not capped by the upper).
        let budget = if n < 6 { 20_000 } else { 24 };
        for d in test.distances(&cb, 1e-4, budget, f64::INFINITY) {
            let (i, j) = d.legs;
            // Centres clear of interference for every member, and near enough to matter.
            if !(d.lower > 0.0 && d.upper.is_finite()) || d.upper > 30.0 {
                continue;
            }
            assert!(d.lower <= d.upper, "{d:?}");
            if d.upper - d.lower <= 1e-3 && budget > 24 {
                closed += 1;
            }
            // Lower: sampled members and points of the ball B(c, lower) around sampled centres.
            for m in 0..40 {
                let mem = if m < 8 {
                    member(&robot, |lo, hi| if rng.unit() < 0.5 { lo } else { hi })
                } else {
                    member(&robot, |lo, hi| rng.range(lo, hi))
                };
                let c = point_in(&cb, &mut rng);
                for _ in 0..10 {
                    let dir = [0; 3].map(|_| rng.range(-1.0, 1.0));
                    let r = d.lower.max(0.0) * rng.unit().sqrt() * (1.0 - 1e-9) / norm(dir);
                    let p = [0, 1, 2].map(|k| c[k] + r * dir[k]);
                    let top = |l: usize| {
                        let u = rot(mem[l].1);
                        [p[0] + u[0], p[1] + u[1], p[2] + u[2]]
                    };
                    let sd = segment_distance(mem[i].0, top(i), mem[j].0, top(j));
                    assert!(
                        sd >= reach - 1e-7,
                        "legs {i}-{j}: a member interferes at {p:?}, {r} from the centre; lower {}",
                        d.lower
                    );
                }
            }
            // Upper: the best corner member's touching point at the reported (s, t).
            let (s, t) = d.st;
            let c = point_in(&cb, &mut rng);
            let mut best = f64::INFINITY;
            for bits in 0u32..4096 {
                let mut k = 0;
                let mem = member(&robot, |lo, hi| {
                    k += 1;
                    if bits >> ((k - 1) % 12) & 1 == 1 {
                        hi
                    } else {
                        lo
                    }
                });
                // P_i(s) − P_j(t) = (s − t) p + v for the segments [a, p + Q b].
                let (bi, bj) = (rot(mem[i].1), rot(mem[j].1));
                let v = [0, 1, 2].map(|k| {
                    (1.0 - s) * mem[i].0[k] + s * bi[k] - (1.0 - t) * mem[j].0[k] - t * bj[k]
                });
                let dd = s - t;
                let z = v.map(|x| -x / dd);
                let g = sub(c, z);
                let p = [0, 1, 2].map(|k| z[k] + g[k] / norm(g) * reach / dd.abs());
                let top = |b: [f64; 3]| [p[0] + b[0], p[1] + b[1], p[2] + b[2]];
                let sd = segment_distance(mem[i].0, top(bi), mem[j].0, top(bj));
                assert!(sd <= reach + 1e-7, "{sd}");
                // An interfering (touching) point of this member: outside B(c, lower).
                let r = norm(sub(p, c));
                assert!(
                    r >= d.lower - 1e-7,
                    "legs {i}-{j}: corner member {bits} touches {r} from the centre; lower {}",
                    d.lower
                );
                best = best.min(r);
            }
            assert!(
                best <= d.upper + 1e-6,
                "legs {i}-{j}: no corner member interferes within {} (best {best})",
                d.upper
            );
        }
    }
    assert!(closed >= 3, "only {closed} brackets closed to 1e-3 mm");
}
