//! Families of robots (tolerances) over orientation sets: the robust total and inclusive
//! workspaces and the det J sign, checked with independent f64 kinematics on sampled members
//! and orientations, against the plain robot (zero tolerance), against the one-orientation
//! pavings (degenerate sets), for monotonicity in the tolerance, and against an independent
//! reference volume; the robust MSFS over a set against independent references, with f64
//! checks of its ball and monotonicity in the tolerance.

use gough_core::{Discard, IntervalBox, Status};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{
    CertifiedResult, DetMethod, Model, MsfsOptions, MsfsResult, OrientationSet, Paving,
    PavingOptions, PavingTarget, Robot, SetMode, WorkspaceMethod,
};
use gough_test_support::{reference, Rng};

const FAMILY: &str = include_str!("../../../robots/table4-tolerances.toml");
const WS: PavingTarget = PavingTarget::Workspace(WorkspaceMethod::Contract);
const SING: PavingTarget = PavingTarget::Singularity(DetMethod::Bernstein);

fn family() -> Robot {
    Robot::from_toml_str(FAMILY).unwrap()
}

fn with_tolerance(base: f64, platform: f64, stroke: f64) -> Robot {
    Robot::from_toml_str(&format!(
        "{TABLE4_TOML}\n[tolerance]\nbase = {base:?}\nplatform = {platform:?}\nstroke = {stroke:?}\n"
    ))
    .unwrap()
}

fn region() -> IntervalBox {
    IntervalBox::from_bounds(&[(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]).unwrap()
}

fn euler(s: &str) -> OrientationSet {
    OrientationSet::parse_euler_range(s).unwrap()
}

fn opts(target: PavingTarget, eps: f64) -> PavingOptions {
    PavingOptions {
        eps,
        ..PavingOptions::new(target)
    }
}

fn set_paving(
    robot: &Robot,
    set: OrientationSet,
    mode: SetMode,
    target: PavingTarget,
    eps: f64,
    r: IntervalBox,
) -> Paving {
    let m = Model::with_orientation_set(robot.clone(), set, mode, Some(r)).unwrap();
    m.paving(&opts(target, eps), true, &mut Discard).unwrap()
}

/// One member of the family, written independently of the library: per leg `(a, b, stroke)`,
/// each value uniform in its bounds or at one of its ends.
type Member = [([f64; 3], [f64; 3], [f64; 2]); 6];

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

/// The member as an exact robot (for the f64 Jacobian).
fn member_robot(r: &Robot, m: &Member) -> Robot {
    let mut out = r.nominal();
    for (leg, (a, b, s)) in out.legs.iter_mut().zip(m) {
        leg.base = *a;
        leg.platform = *b;
        leg.stroke = *s;
    }
    out
}

/// Leg vectors `p + Q b_i − a_i` of a member, in f64.
fn legs(m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> [[f64; 3]; 6] {
    m.map(|(a, b, _)| {
        std::array::from_fn(|r| p[r] + (0..3).map(|c| q[r][c] * b[c]).sum::<f64>() - a[r])
    })
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// How far p is outside the member's W(Q) by the strokes (mm; ≤ 0 inside).
fn violation(m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    legs(m, q, p)
        .iter()
        .zip(m)
        .map(|(l, (_, _, s))| {
            let d = norm(*l);
            (d - s[1]).max(s[0] - d)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The two corner members of leg i at (p, Q) that push `|p + Q b − a|` up and down the most to
/// first order (each coordinate of a and b at the end that moves the leg vector along itself),
/// with the worst stroke ends: the largest violation over them (mm; ≤ 0 inside).
fn corner_violation(r: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for leg in &r.legs {
        let bd = leg.bounds();
        let mid = |[lo, hi]: [f64; 2]| 0.5 * (lo + hi);
        let (a0, b0) = (bd.base.map(mid), bd.platform.map(mid));
        let v0: [f64; 3] =
            std::array::from_fn(|k| p[k] + (0..3).map(|c| q[k][c] * b0[c]).sum::<f64>() - a0[k]);
        for up in [true, false] {
            // Raising a_k moves v by −e_k; raising b_k by Q e_k.
            let a: [f64; 3] = std::array::from_fn(|k| {
                let [lo, hi] = bd.base[k];
                if (v0[k] < 0.0) == up {
                    hi
                } else {
                    lo
                }
            });
            let b: [f64; 3] = std::array::from_fn(|k| {
                let [lo, hi] = bd.platform[k];
                let d: f64 = (0..3).map(|r| q[r][k] * v0[r]).sum();
                if (d > 0.0) == up {
                    hi
                } else {
                    lo
                }
            });
            let v: [f64; 3] =
                std::array::from_fn(|k| p[k] + (0..3).map(|c| q[k][c] * b[c]).sum::<f64>() - a[k]);
            let d = norm(v);
            worst = worst.max(if up {
                d - bd.stroke[1][0]
            } else {
                bd.stroke[0][1] - d
            });
        }
    }
    worst
}

/// The eight corners of a box.
fn corners(b: &IntervalBox) -> Vec<[f64; 3]> {
    (0..8)
        .map(|j| {
            std::array::from_fn(|k| {
                if (j >> k) & 1 == 0 {
                    b.get(k).inf()
                } else {
                    b.get(k).sup()
                }
            })
        })
        .collect()
}

/// Joint-limit violation (degrees; ≤ 0 inside): the angle between `l_i` and the base axis, and
/// between `l_i` and `Q w`, minus the limits.
fn joint_violation(r: &Robot, m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let angle = |l: [f64; 3], v: [f64; 3]| {
        let c = (l[0] * v[0] + l[1] * v[1] + l[2] * v[2]) / (norm(l) * norm(v));
        c.clamp(-1.0, 1.0).acos().to_degrees()
    };
    let mut worst = f64::NEG_INFINITY;
    for (l, leg) in legs(m, q, p).iter().zip(&r.legs) {
        if let Some(j) = leg.base_joint {
            worst = worst.max(angle(*l, j.axis) - j.max_angle);
        }
        if let Some(j) = leg.platform_joint {
            let w = j.axis;
            let qw = std::array::from_fn(|r| (0..3).map(|c| q[r][c] * w[c]).sum::<f64>());
            worst = worst.max(angle(*l, qw) - j.max_angle);
        }
    }
    worst
}

fn point_in(rng: &mut Rng, b: &IntervalBox) -> [f64; 3] {
    std::array::from_fn(|k| {
        let (lo, hi) = (b.get(k).inf(), b.get(k).sup());
        (lo + (hi - lo) * (1e-6 + (1.0 - 2e-6) * rng.unit())).clamp(lo, hi)
    })
}

fn angles_in(rng: &mut Rng, set: &OrientationSet) -> [f64; 3] {
    let b = set.angles();
    std::array::from_fn(|k| rng.range(b[k][0], b[k][1]).clamp(b[k][0], b[k][1]))
}

/// The set's corners and random angles of it.
fn orientations(rng: &mut Rng, set: &OrientationSet, random: usize) -> Vec<[f64; 3]> {
    let b = set.angles();
    let mut out: Vec<[f64; 3]> = (0..8)
        .map(|j| std::array::from_fn(|k| b[k][(j >> k) & 1]))
        .collect();
    out.extend((0..random).map(|_| angles_in(rng, set)));
    out
}

/// Max of `score` over a 7-point grid per angle (corners included), then pattern searches from
/// the three best grid points, inside the set.
fn search(set: &OrientationSet, score: impl Fn([f64; 3]) -> f64) -> f64 {
    let b = set.angles();
    let n = 7usize;
    let mut pts: Vec<([f64; 3], f64)> = Vec::new();
    for i in 0..n * n * n {
        let j = [i % n, (i / n) % n, i / (n * n)];
        let a: [f64; 3] =
            std::array::from_fn(|k| b[k][0] + (b[k][1] - b[k][0]) * j[k] as f64 / (n - 1) as f64);
        pts.push((a, score(a)));
    }
    pts.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut overall = f64::NEG_INFINITY;
    for start in pts.iter().take(3) {
        let mut best = *start;
        let mut step: [f64; 3] = std::array::from_fn(|k| (b[k][1] - b[k][0]) / (n - 1) as f64);
        while step.iter().any(|s| *s > 1e-9) {
            let mut moved = false;
            for k in 0..3 {
                for d in [-1.0, 1.0] {
                    let mut a = best.0;
                    a[k] = (a[k] + d * step[k]).clamp(b[k][0], b[k][1]);
                    let v = score(a);
                    if v > best.1 {
                        best = (a, v);
                        moved = true;
                    }
                }
            }
            if !moved {
                step = step.map(|s| s / 2.0);
            }
        }
        overall = overall.max(best.1);
    }
    overall
}

#[test]
fn zero_tolerance_over_a_set_is_the_plain_robot() {
    let zero = with_tolerance(0.0, 0.0, 0.0);
    let plain = Robot::table4();
    assert!(!zero.is_family());
    let set = euler("-2:2,-2:2,-2:2");
    for (mode, target, eps) in [
        (SetMode::Total, WS, 4.0),
        (SetMode::Inclusive, WS, 8.0),
        (SetMode::Total, SING, 16.0),
    ] {
        let a = set_paving(&zero, set, mode, target, eps, region());
        let b = set_paving(&plain, set, mode, target, eps, region());
        assert_eq!(a.report.counts, b.report.counts, "{mode:?} {target:?}");
        assert_eq!(a.report.volume, b.report.volume, "{mode:?} {target:?}");
        assert_eq!(a.boxes, b.boxes, "{mode:?} {target:?}");
    }
}

#[test]
fn a_degenerate_set_of_a_family_is_the_one_orientation_paving() {
    let fam = family();
    for (angles, range) in [
        ([0.0, 0.0, 0.0], "0:0,0:0,0:0"),
        ([10.0, 5.0, 0.0], "10:10,5:5,0:0"),
    ] {
        let o = gough_robot::Orientation::from_euler_deg(angles[0], angles[1], angles[2]).unwrap();
        let one = Model::new(fam.clone(), o, Some(region())).unwrap();
        for (target, eps) in [(WS, 4.0), (SING, 8.0)] {
            let r1 = one.pave(&opts(target, eps), &mut Discard).unwrap();
            for mode in [SetMode::Total, SetMode::Inclusive] {
                let r2 = set_paving(&fam, euler(range), mode, target, eps, region()).report;
                assert_eq!(r1.counts, r2.counts, "{range} {target:?} {mode:?}");
                assert_eq!(r1.volume, r2.volume, "{range} {target:?} {mode:?}");
            }
        }
    }
    // Tilt 0 with one torsion is one rotation too.
    let o = gough_robot::Orientation::from_euler_deg(0.0, 0.0, 20.0).unwrap();
    let r1 = Model::new(fam.clone(), o, Some(region()))
        .unwrap()
        .pave(&opts(WS, 4.0), &mut Discard)
        .unwrap();
    let set = OrientationSet::tilt_torsion(0.0, [20.0, 20.0]).unwrap();
    let r2 = set_paving(&fam, set, SetMode::Total, WS, 4.0, region()).report;
    assert_eq!((r1.counts, r1.volume), (r2.counts, r2.volume));
}

#[test]
fn total_workspace_of_a_family_checks_in_f64() {
    let fam = family();
    let mut rng = Rng::new(17);
    for set in [
        euler("-2:2,-2:2,-2:2"),
        OrientationSet::tilt_torsion(2.0, [0.0, 0.0]).unwrap(),
    ] {
        let p = set_paving(&fam, set, SetMode::Total, WS, 4.0, region());
        assert!(p.report.converged);
        let mut n_inner = 0;
        for b in p.of_class(Status::Inner).step_by(61).take(120) {
            // Inner boxes are closed: their corners (where the longest leg is) are inside
            // W_R(Q) of the corner members too.
            for x in corners(b) {
                for a in orientations(&mut rng, &set, 2) {
                    let v = corner_violation(&fam, &set.matrix_f64(a), x);
                    assert!(
                        v <= 1e-9,
                        "{set:?} {x:?} {a:?}: corner member violation {v}"
                    );
                }
                let worst = search(&set, |a| corner_violation(&fam, &set.matrix_f64(a), x));
                assert!(
                    worst <= 1e-9,
                    "{set:?} {x:?}: corner member violates by {worst}"
                );
            }
            let x = point_in(&mut rng, b);
            // Inside W_R(Q) for random members R and orientations Q, and the worst Q found.
            for _ in 0..3 {
                let m = member(&fam, &mut rng);
                for a in orientations(&mut rng, &set, 4) {
                    let v = violation(&m, &set.matrix_f64(a), x);
                    assert!(v <= 1e-9, "{set:?} {x:?} {a:?}: violation {v}");
                }
                let worst = search(&set, |a| violation(&m, &set.matrix_f64(a), x));
                assert!(worst <= 1e-9, "{set:?} {x:?} violates by {worst}");
            }
            n_inner += 1;
        }
        assert!(n_inner > 50, "{set:?}");
        let mut n_outer = 0;
        for b in p.of_class(Status::Outer).step_by(53).take(120) {
            let x = point_in(&mut rng, b);
            // For every member, some Q of the set puts x outside W_R(Q).
            for _ in 0..3 {
                let m = member(&fam, &mut rng);
                let worst = search(&set, |a| violation(&m, &set.matrix_f64(a), x));
                assert!(
                    worst > -1e-9,
                    "{set:?} {x:?}: inside every W_R(Q) ({worst})"
                );
            }
            n_outer += 1;
        }
        assert!(n_outer > 50, "{set:?}");
    }
}

#[test]
fn inclusive_workspace_of_a_family_checks_in_f64() {
    let fam = family();
    let mut rng = Rng::new(23);
    let set = euler("-2:2,-2:2,-2:2");
    let p = set_paving(&fam, set, SetMode::Inclusive, WS, 8.0, region());
    let mut n = 0;
    for b in p.of_class(Status::Inner).step_by(29).take(100) {
        // Inner boxes lie in W_R(Q*) of every member for one Q*: at some grid orientation the
        // corner members should fit at the box's corners (first-order worst members; a
        // failure of this weaker check would be reported as a wrong Inner claim).
        let cs = corners(b);
        let fits = search(&set, |a| {
            let q = set.matrix_f64(a);
            -cs.iter()
                .map(|x| corner_violation(&fam, &q, *x))
                .fold(f64::NEG_INFINITY, f64::max)
        });
        assert!(
            fits >= -1e-6,
            "{b}: no orientation fits every corner member ({fits})"
        );
        let x = point_in(&mut rng, b);
        // Every member reaches x with some orientation of the set.
        for _ in 0..3 {
            let m = member(&fam, &mut rng);
            let best = search(&set, |a| -violation(&m, &set.matrix_f64(a), x));
            assert!(best >= -1e-9, "{x:?}: outside every W_R(Q) ({best})");
        }
        n += 1;
    }
    assert!(n > 50);
    let mut n = 0;
    for b in p.of_class(Status::Outer).step_by(29).take(100) {
        let x = point_in(&mut rng, b);
        // No member reaches x with any orientation (random ones, corners, the best found).
        for _ in 0..3 {
            let m = member(&fam, &mut rng);
            for a in orientations(&mut rng, &set, 4) {
                assert!(violation(&m, &set.matrix_f64(a), x) >= -1e-9, "{x:?} {a:?}");
            }
            let best = search(&set, |a| -violation(&m, &set.matrix_f64(a), x));
            assert!(best <= 1e-9, "{x:?} is inside W_R(Q) for some Q ({best})");
        }
        n += 1;
    }
    assert!(n > 50);
}

#[test]
fn joint_limits_of_a_family_over_a_set_check_in_f64() {
    let fam = Robot::from_toml_str(&format!(
        "{FAMILY}\n[joints]\nbase_max_angle = 20\nplatform_max_angle = 25\n"
    ))
    .unwrap();
    assert!(fam.is_family() && fam.has_limits());
    let set = euler("-2:2,-2:2,-2:2");
    let p = set_paving(&fam, set, SetMode::Total, WS, 4.0, region());
    let mut rng = Rng::new(29);
    let mut n = 0;
    for b in p.of_class(Status::Inner).step_by(37).take(100) {
        for x in corners(b) {
            for a in orientations(&mut rng, &set, 1) {
                let v = corner_violation(&fam, &set.matrix_f64(a), x);
                assert!(v <= 1e-9, "{x:?} {a:?}: corner member violation {v}");
            }
        }
        let x = point_in(&mut rng, b);
        for _ in 0..3 {
            let m = member(&fam, &mut rng);
            for a in orientations(&mut rng, &set, 4) {
                let q = set.matrix_f64(a);
                assert!(violation(&m, &q, x) <= 1e-9, "{x:?} {a:?}");
                assert!(joint_violation(&fam, &m, &q, x) <= 1e-9, "{x:?} {a:?}");
            }
        }
        n += 1;
    }
    assert!(n > 30, "{n}");
    let mut n = 0;
    for b in p.of_class(Status::Outer).step_by(37).take(100) {
        let x = point_in(&mut rng, b);
        for _ in 0..3 {
            let m = member(&fam, &mut rng);
            let worst = search(&set, |a| {
                let q = set.matrix_f64(a);
                violation(&m, &q, x).max(joint_violation(&fam, &m, &q, x))
            });
            assert!(worst > -1e-9, "{x:?}: feasible at every Q ({worst})");
        }
        n += 1;
    }
    assert!(n > 30, "{n}");
}

/// det J of a member at (p, Q) in f64.
fn det(r: &Robot, m: &Member, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let j = gough_robot::kin::jacobian(&member_robot(r, m), q, p);
    gough_robot::kin::det6_lu(&j)
}

/// f64 heuristic: the smallest det J found over members at (p, Q): from the nominal member,
/// each base and platform coordinate in turn set to the end of its bounds that lowers det J.
fn min_det(r: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> f64 {
    let mid = |[lo, hi]: [f64; 2]| 0.5 * (lo + hi);
    let mut m: Member = std::array::from_fn(|i| {
        let b = r.legs[i].bounds();
        (b.base.map(mid), b.platform.map(mid), b.stroke.map(mid))
    });
    let mut best = det(r, &m, q, p);
    for i in 0..6 {
        let b = r.legs[i].bounds();
        for k in 0..6 {
            let [lo, hi] = if k < 3 { b.base[k] } else { b.platform[k - 3] };
            for v in [lo, hi] {
                let mut t = m;
                if k < 3 {
                    t[i].0[k] = v;
                } else {
                    t[i].1[k - 3] = v;
                }
                let d = det(r, &t, q, p);
                if d < best {
                    (best, m) = (d, t);
                }
            }
        }
    }
    best
}

#[test]
fn singularity_of_a_family_over_a_set_checks_in_f64() {
    // Towards the nominal singular plane z = 60.2 the members' det J differ most.
    let fam = family();
    let set = euler("-2:2,-2:2,-2:2");
    let r = IntervalBox::from_bounds(&[(-60.0, 60.0), (-60.0, 60.0), (100.0, 400.0)]).unwrap();
    let m = Model::with_orientation_set(fam.clone(), set, SetMode::Total, Some(r)).unwrap();
    let mut o = opts(SING, 16.0);
    o.max_boxes = Some(1024);
    let p = m.paving(&o, true, &mut Discard).unwrap();
    let v = p.report.volume;
    assert!(v.inner > 0.1 * v.inner_plus_boundary, "{v:?}");
    let mut inner: Vec<&IntervalBox> = p.of_class(Status::Inner).collect();
    assert!(inner.len() > 20);
    // The lowest Inner boxes first (closest to the singular surfaces).
    inner.sort_by(|a, b| a.get(2).inf().total_cmp(&b.get(2).inf()));
    let mut rng = Rng::new(31);
    for b in inner.iter().take(40) {
        for x in corners(b).into_iter().take(4) {
            for a in orientations(&mut rng, &set, 1) {
                let q = set.matrix_f64(a);
                let d = min_det(&fam, &q, x);
                assert!(d > 0.0, "{x:?} {a:?}: det J {d} for a member");
                let d = det(&fam, &member(&fam, &mut rng), &q, x);
                assert!(d > 0.0, "{x:?} {a:?}: det J {d} for a member");
            }
        }
    }
}

#[test]
fn a_wider_tolerance_gives_no_larger_robust_workspace() {
    let set = euler("-2:2,-2:2,-2:2");
    let narrow = with_tolerance(0.2, 0.2, 0.1);
    let wide = with_tolerance(0.5, 0.5, 0.2);
    let plain = Robot::table4();
    let t = |r: &Robot, mode, eps| set_paving(r, set, mode, WS, eps, region()).report.volume;
    let (tp, tn, tw) = (
        t(&plain, SetMode::Total, 4.0),
        t(&narrow, SetMode::Total, 4.0),
        t(&wide, SetMode::Total, 4.0),
    );
    // Provable: vol(inner(F₂)) ≤ vol(⋂_{F₂} T_R) ≤ vol(⋂_{F₁} T_R) ≤ vol(inner ∪ boundary(F₁)),
    // and vol(⋃_{F₁} T_R) ≤ vol(⋃_{F₂} T_R) for F₁ ⊆ F₂.
    assert!(tw.inner <= tn.inner_plus_boundary && tn.inner <= tp.inner_plus_boundary);
    assert!(tp.inner <= tw.inner_plus_boundary && tn.inner <= tw.inner_plus_boundary);
    // Observed on these pavings (not a theorem about the paver): the inner volume shrinks.
    assert!(
        tw.inner < tn.inner && tn.inner < tp.inner,
        "{tp:?} {tn:?} {tw:?}"
    );
    let (ip, iw) = (
        t(&plain, SetMode::Inclusive, 8.0),
        t(&wide, SetMode::Inclusive, 8.0),
    );
    // Inclusive: vol(inner(F)) ≤ vol(⋂_F I_R) ≤ vol(I_nominal) ≤ vol(⋃_F I_R) ≤ all(F).
    assert!(iw.inner <= ip.inner_plus_boundary);
    assert!(ip.inner <= iw.inner_plus_boundary);
    // Total ⊆ inclusive for every member.
    assert!(tw.inner <= iw.inner_plus_boundary);
}

#[test]
fn default_region_over_a_set_contains_every_members_region() {
    let fam = family();
    let set = euler("-3:3,-3:3,-3:3");
    let m = Model::with_orientation_set(fam.clone(), set, SetMode::Total, None).unwrap();
    assert!(m.region_is_default());
    let mut rng = Rng::new(37);
    for _ in 0..6 {
        let mr = member_robot(&fam, &member(&fam, &mut rng));
        let one = Model::new(mr, set.at(angles_in(&mut rng, &set)), None).unwrap();
        let a = one.region();
        let shrunk = IntervalBox::from_bounds(
            &a.edges()
                .iter()
                .map(|e| (e.inf() + 0.01, e.sup() - 0.01))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert!(shrunk.subset(m.region()), "{a} vs {}", m.region());
    }
}

/// The robust MSFS over `set` (converged).
fn robust_result(robot: &Robot, set: OrientationSet, r: Option<IntervalBox>) -> CertifiedResult {
    let m = Model::with_orientation_set(robot.clone(), set, SetMode::Total, r).unwrap();
    let rep = m.msfs(&MsfsOptions::default()).unwrap();
    let MsfsResult::Certified(c) = rep.result else {
        panic!("certified")
    };
    assert!(c.converged, "{:?}", c.reason);
    c
}

/// [`robust_result`]'s bracket and centre.
fn robust_msfs(robot: &Robot, set: OrientationSet, r: Option<IntervalBox>) -> (f64, f64, [f64; 3]) {
    let c = robust_result(robot, set, r);
    let rad = c.radius.expect("a radius");
    (rad.lo, rad.hi.expect("hi"), c.center.expect("a centre"))
}

fn reference_region(case: &serde_json::Value) -> IntervalBox {
    let r: Vec<f64> = case["region"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    IntervalBox::from_bounds(&[(r[0], r[1]), (r[2], r[3]), (r[4], r[5])]).unwrap()
}

#[test]
fn the_robust_msfs_over_a_set_holds_the_reference() {
    // data/reference/robust_msfs_set.json (scripts/reference/ref_robust_msfs_set.py): the
    // exchange method over orientations and worst members, with a Lipschitz branch and bound.
    let r = reference("robust_msfs_set.json");
    let mut seen = 0;
    for case in r["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let robot = if id.ends_with("_tol") {
            family()
        } else {
            Robot::table4()
        };
        let set = euler(case["euler_range"].as_str().unwrap());
        let (lo, hi, _) = robust_msfs(&robot, set, Some(reference_region(case)));
        let (star, err) = (
            case["r_star"].as_f64().unwrap(),
            case["abs_err"].as_f64().unwrap(),
        );
        assert!(
            lo <= star + err && star - err <= hi,
            "{id}: [{lo}, {hi}] vs {star}"
        );
        assert!(hi - lo <= 2e-6, "{id}: [{lo}, {hi}]");
        seen += 1;
    }
    assert_eq!(seen, 3);
    // A degenerate set is one orientation: the robust MSFS at the identity
    // (data/reference/robust_msfs.json, an independent branch and bound).
    let a = &reference("robust_msfs.json")["cases"][0];
    assert_eq!(a["id"], "a");
    let (lo, hi, _) = robust_msfs(&family(), euler("0:0,0:0,0:0"), None);
    let (best, upper) = (
        a["best_found"].as_f64().unwrap(),
        a["upper"].as_f64().unwrap(),
    );
    assert!(
        lo <= upper && best <= hi,
        "[{lo}, {hi}] vs [{best}, {upper}]"
    );
}

#[test]
fn the_robust_ball_over_a_set_checks_in_f64() {
    let fam = family();
    let mut rng = Rng::new(97);
    for set in [
        euler("-2:2,-2:2,-2:2"),
        OrientationSet::tilt_torsion(2.0, [0.0, 0.0]).unwrap(),
    ] {
        let res = robust_result(&fam, set, None);
        let (lo, c) = (res.radius.as_ref().unwrap().lo, res.center.unwrap());
        assert!(lo > 15.0, "{lo}");
        for _ in 0..400 {
            let u = rng.in_ball();
            let p: [f64; 3] = std::array::from_fn(|k| c[k] + lo * u[k]);
            for a in orientations(&mut rng, &set, 1) {
                let q = set.matrix_f64(a);
                let m = member(&fam, &mut rng);
                assert!(violation(&m, &q, p) <= 1e-9, "{p:?} {a:?}: {m:?}");
                assert!(corner_violation(&fam, &q, p) <= 1e-9, "{p:?} {a:?}");
                assert!(det(&fam, &m, &q, p) > 0.0, "{p:?} {a:?}");
            }
        }
        // Beyond each touching point, 1e-3 mm farther from the centre, a stroke is violated by
        // some member at some orientation of the set (f64 search).
        assert!(res.touching_points.len() >= 2, "{:?}", res.active);
        for t in &res.touching_points {
            let v: [f64; 3] = std::array::from_fn(|k| t[k] - c[k]);
            let d = norm(v);
            assert!(
                (d - lo).abs() < 1e-5,
                "{t:?} at {d} from the centre, radius {lo}"
            );
            let p: [f64; 3] = std::array::from_fn(|k| c[k] + (lo + 1e-3) * v[k] / d);
            let worst = search(&set, |a| corner_violation(&fam, &set.matrix_f64(a), p));
            assert!(worst > 0.0, "{t:?}: {worst}");
        }
    }
}

#[test]
fn a_wider_tolerance_gives_no_larger_robust_msfs_over_a_set() {
    let set = euler("-2:2,-2:2,0:0");
    let (wide_lo, wide_hi, _) = robust_msfs(&family(), set, None);
    let (half_lo, half_hi, _) = robust_msfs(&with_tolerance(0.25, 0.25, 0.1), set, None);
    let (tiny_lo, tiny_hi, _) = robust_msfs(&with_tolerance(1e-9, 1e-9, 1e-9), set, None);
    let (lo, hi, _) = robust_msfs(&Robot::table4(), set, None);
    assert!(wide_lo <= half_hi && half_lo <= tiny_hi && tiny_lo <= hi);
    // Strictly smaller here: the strokes alone lose 0.2 mm of each end.
    assert!(
        wide_hi < half_lo && half_hi < lo,
        "{wide_hi} {half_lo} {half_hi} {lo}"
    );
    // A tolerance of 1e-9 mm changes the radius by about that.
    assert!((tiny_lo - lo).abs() < 1e-5 && (tiny_hi - hi).abs() < 1e-5);
    // No member has a smaller MSFS than the robust one.
    let fam = family();
    let mut rng = Rng::new(5);
    for _ in 0..3 {
        let m = member_robot(&fam, &member(&fam, &mut rng));
        let (_, m_hi, _) = robust_msfs(&m, set, None);
        assert!(wide_lo <= m_hi, "{wide_lo} > {m_hi}");
    }
}

const JOINTS_FAMILY: &str =
    include_str!("../../../data/reference/table4-joints-12-tolerances.toml");

#[test]
fn the_robust_msfs_over_a_set_with_joint_limits_checks_in_f64() {
    let fam = Robot::from_toml_str(JOINTS_FAMILY).unwrap();
    assert!(fam.is_family() && fam.has_joint_limits());
    // data/reference/robust_msfs_set_joints.json (scripts/reference/ref_robust_msfs_set_joints.py:
    // the exchange method over orientations and the 64 vertex members of each joint).
    let r = reference("robust_msfs_set_joints.json");
    let case = &r["cases"][0];
    assert_eq!(case["id"], "euler2_tol");
    let set = euler(case["euler_range"].as_str().unwrap());
    let res = robust_result(&fam, set, Some(reference_region(case)));
    let rad = res.radius.as_ref().unwrap();
    let (lo, hi, c) = (rad.lo, rad.hi.unwrap(), res.center.unwrap());
    assert!(hi - lo <= 2e-6, "[{lo}, {hi}]");
    let (star, err) = (
        case["r_star"].as_f64().unwrap(),
        case["abs_err"].as_f64().unwrap(),
    );
    assert!(
        lo <= star + err && star - err <= hi,
        "[{lo}, {hi}] vs {star}"
    );
    // A joint limit is active, at an orientation of the set.
    assert!(
        res.active.iter().any(|a| a.contains("joint")),
        "{:?}",
        res.active
    );
    // Below the family without limits and the nominal robot with them.
    let (_, free_hi, _) = robust_msfs(&family(), set, None);
    let nominal = Robot::from_toml_str(include_str!(
        "../../../data/reference/table4-joints-12.toml"
    ))
    .unwrap();
    let (nom_lo, _, _) = robust_msfs(&nominal, set, None);
    assert!(hi < free_hi && hi < nom_lo, "{hi} {free_hi} {nom_lo}");
    // Points of the ball meet every stroke and joint limit for random members and orientations.
    let mut rng = Rng::new(41);
    for _ in 0..600 {
        let u = rng.in_ball();
        let p: [f64; 3] = std::array::from_fn(|k| c[k] + lo * u[k]);
        for a in orientations(&mut rng, &set, 1) {
            let q = set.matrix_f64(a);
            let m = member(&fam, &mut rng);
            assert!(violation(&m, &q, p) <= 1e-9, "{p:?} {a:?}");
            assert!(
                joint_violation(&fam, &m, &q, p) <= 1e-9,
                "{p:?} {a:?}: {m:?}"
            );
        }
    }
}

#[test]
fn the_robust_total_volume_brackets_the_reference() {
    // data/reference/set_family.json (scripts/reference/ref_set_family.py): cells of a grid
    // classified against the corner members × a grid of orientations with Lipschitz margins.
    let r = reference("set_family.json");
    let v = |k: &str| r[k].as_f64().unwrap();
    let (lower, upper, est) = (v("lower"), v("upper"), v("estimate"));
    let b = &r["region"];
    let e = |k: usize| (b[k][0].as_f64().unwrap(), b[k][1].as_f64().unwrap());
    let reg = IntervalBox::from_bounds(&[e(0), e(1), e(2)]).unwrap();
    let set = euler(r["euler_range"].as_str().unwrap());
    let eps = v("eps_certified");
    let p = set_paving(&family(), set, SetMode::Total, WS, eps, reg);
    let c = p.report.volume;
    assert!(p.report.converged);
    // Both brackets contain the robust volume vol(⋂_R T_R ∩ region): they overlap, and the
    // reference's estimate lies in the certified bracket.
    assert!(c.inner <= upper, "{c:?} vs reference upper {upper}");
    assert!(
        lower <= c.inner_plus_boundary,
        "{c:?} vs reference lower {lower}"
    );
    assert!(
        c.inner <= est && est <= c.inner_plus_boundary,
        "{c:?} vs {est}"
    );
}

#[test]
fn det_j_enclosures_over_nodes_contain_every_members_det_j() {
    // `SetTree::det_range` on small position boxes × orientation nodes against f64 det J of
    // sampled members (random ones and the greedy det-lowering one) at sampled poses.
    use gough_robot::set_predicates::SetTree;
    let fam = family();
    let mut rng = Rng::new(41);
    for set in [euler("-2:2,-2:2,-2:2"), euler("3:5,-1:1,10:12")] {
        let tree = SetTree::new(&fam, set);
        for n in tree.cover(3) {
            for _ in 0..6 {
                let c = [
                    rng.range(-100.0, 100.0),
                    rng.range(-100.0, 100.0),
                    rng.range(150.0, 560.0),
                ];
                let x = IntervalBox::from_bounds(&c.map(|v| (v - 1.0, v + 1.0))).unwrap();
                let e = tree.det_range(&x, n);
                for _ in 0..4 {
                    let p = point_in(&mut rng, &x);
                    let a: [f64; 3] = std::array::from_fn(|k| {
                        let [lo, hi] = n.angles[k];
                        rng.range(lo, hi).clamp(lo, hi)
                    });
                    let q = set.matrix_f64(a);
                    for d in [
                        min_det(&fam, &q, p),
                        det(&fam, &member(&fam, &mut rng), &q, p),
                    ] {
                        let slack = 1e-9 * d.abs();
                        assert!(
                            e.inf() - slack <= d && d <= e.sup() + slack,
                            "{set:?} {x} {a:?}: det J {d} outside {e:?}"
                        );
                    }
                }
            }
        }
    }
}
