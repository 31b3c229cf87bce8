//! Certified pavings of the Table IV robot checked against plain f64 kinematics, against each
//! other (contract vs plain, 1 vs 2 threads) and against independent reference values.

use gough_test_support::{reference, Rng};

use gough_core::{
    pave, Collect, IntervalBox, Order, PaveOptions, PaveSummary, SepFromTest, Status,
};
use gough_robot::kin::{det6_lu, jacobian, leg_lengths_sq};
use gough_robot::{
    default_region, default_region_any, whole_workspace_region, DetMethod, Model, Orientation,
    RegionDefault, RegionError, Robot, Singularity, Workspace, WorkspaceMethod,
};

/// Sampling in 3D boxes with the shared generator.
trait PointIn {
    /// A point of the box; strictly inside every edge of positive width when `interior`.
    fn point_in(&mut self, b: &IntervalBox, interior: bool) -> [f64; 3];
}

impl PointIn for Rng {
    fn point_in(&mut self, b: &IntervalBox, interior: bool) -> [f64; 3] {
        std::array::from_fn(|k| {
            let (lo, hi) = (b.get(k).inf(), b.get(k).sup());
            let t = if interior {
                1e-6 + (1.0 - 2e-6) * self.unit()
            } else {
                self.unit()
            };
            (lo + (hi - lo) * t).clamp(lo, hi)
        })
    }
}

fn euler() -> Orientation {
    Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap()
}

fn orientations() -> [Orientation; 2] {
    [Orientation::identity(), euler()]
}

fn bx(b: [(f64, f64); 3]) -> IntervalBox {
    IntervalBox::from_bounds(&b).unwrap()
}

fn modest_box() -> IntervalBox {
    bx([(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)])
}

/// The paver's options; the model's default split levels (2 but for the plain method).
fn opts(eps: f64, threads: usize) -> PaveOptions {
    PaveOptions {
        eps,
        order: Order::BreadthFirst,
        max_boxes: None,
        time_budget: None,
        threads,
        runner: None,
        split_levels: 2,
    }
}

fn pave_ws(
    ws: &Workspace,
    m: WorkspaceMethod,
    x0: &IntervalBox,
    eps: f64,
    threads: usize,
) -> (PaveSummary, Collect) {
    let sep = ws.separator(m);
    let mut c = Collect::default();
    let o = PaveOptions {
        split_levels: if m == WorkspaceMethod::Plain { 1 } else { 2 },
        ..opts(eps, threads)
    };
    let s = pave(x0, sep.as_ref(), &o, &mut c).expect("paving runs");
    assert!(s.converged);
    (s, c)
}

const REL: f64 = 1e-9;

/// All legs within stroke, with a relative margin in favour of "inside".
fn in_strokes_loose(r: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> bool {
    let l = leg_lengths_sq::<f64>(r, q, p);
    l.iter().zip(&r.legs).all(|(&l2, leg)| {
        let (lo, hi) = (leg.stroke[0] * leg.stroke[0], leg.stroke[1] * leg.stroke[1]);
        l2 >= lo * (1.0 - REL) && l2 <= hi * (1.0 + REL)
    })
}

/// All legs within stroke, with a relative margin in favour of "outside".
fn in_strokes_strict(r: &Robot, q: &[[f64; 3]; 3], p: [f64; 3]) -> bool {
    let l = leg_lengths_sq::<f64>(r, q, p);
    l.iter().zip(&r.legs).all(|(&l2, leg)| {
        let (lo, hi) = (leg.stroke[0] * leg.stroke[0], leg.stroke[1] * leg.stroke[1]);
        l2 > lo * (1.0 + REL) && l2 < hi * (1.0 - REL)
    })
}

/// Random points of Inner boxes are in W; random interior points of Outer boxes are not.
fn check_workspace_classes(r: &Robot, o: &Orientation, c: &Collect, seed: u64) -> (usize, usize) {
    let q = o.mid();
    let mut rng = Rng::new(seed);
    let (mut ni, mut no) = (0, 0);
    for (b, st, _) in &c.boxes {
        match st {
            Status::Inner => {
                for _ in 0..3 {
                    let p = rng.point_in(b, false);
                    assert!(
                        in_strokes_loose(r, &q, p),
                        "{}: point {p:?} of Inner box {b} violates a stroke: {:?}",
                        o.label,
                        leg_lengths_sq::<f64>(r, &q, p).map(f64::sqrt)
                    );
                    ni += 1;
                }
            }
            Status::Outer => {
                for _ in 0..3 {
                    let p = rng.point_in(b, true);
                    assert!(
                        !in_strokes_strict(r, &q, p),
                        "{}: interior point {p:?} of Outer box {b} is in the workspace",
                        o.label
                    );
                    no += 1;
                }
            }
            _ => {}
        }
    }
    assert!(
        ni > 100 && no > 100,
        "{}: {ni} inner / {no} outer samples",
        o.label
    );
    (ni, no)
}

/// Every sampled workspace point of x0 is in an Inner or Boundary box.
fn check_cover(r: &Robot, o: &Orientation, x0: &IntervalBox, c: &Collect, seed: u64) {
    let q = o.mid();
    let keep: Vec<&IntervalBox> = c
        .boxes
        .iter()
        .filter(|(_, s, _)| *s != Status::Outer)
        .map(|(b, _, _)| b)
        .collect();
    let mut rng = Rng::new(seed);
    let mut hits = 0;
    for _ in 0..200_000 {
        let p = rng.point_in(x0, false);
        if !in_strokes_strict(r, &q, p) {
            continue;
        }
        hits += 1;
        assert!(
            keep.iter().any(|b| b.contains_point(&p)),
            "{}: workspace point {p:?} is in no Inner/Boundary box",
            o.label
        );
        if hits == 1_000 {
            break;
        }
    }
    assert!(hits >= 200, "{}: only {hits} workspace samples", o.label);
}

#[test]
fn workspace_boxes_agree_with_f64_leg_lengths() {
    let r = Robot::table4();
    for (k, o) in orientations().iter().enumerate() {
        let ws = Workspace::new(&r, o);
        for m in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
            let x0 = modest_box();
            let (s, c) = pave_ws(&ws, m, &x0, 8.0, 2);
            assert!(s.counts.inner > 0 && s.counts.outer > 0 && s.counts.boundary > 0);
            check_workspace_classes(&r, o, &c, 10 + k as u64);
            check_cover(&r, o, &x0, &c, 20 + k as u64);
            for (b, st, _) in &c.boxes {
                assert!(b.subset(&x0));
                if *st == Status::Boundary {
                    assert!(b.max_width() <= 8.0);
                }
            }
        }
    }
}

#[test]
fn workspace_on_a_smaller_box_at_eps_2() {
    let r = Robot::table4();
    let o = euler();
    let ws = Workspace::new(&r, &o);
    let x0 = bx([(-60.0, 60.0), (-60.0, 60.0), (480.0, 560.0)]);
    let (s, c) = pave_ws(&ws, WorkspaceMethod::Contract, &x0, 2.0, 2);
    assert!(s.counts.inner > 0);
    check_workspace_classes(&r, &o, &c, 31);
    check_cover(&r, &o, &x0, &c, 32);
}

#[test]
fn contract_beats_plain() {
    let r = Robot::table4();
    for o in orientations() {
        let ws = Workspace::new(&r, &o);
        let x0 = modest_box();
        let (sc, _) = pave_ws(&ws, WorkspaceMethod::Contract, &x0, 8.0, 2);
        let (sp, _) = pave_ws(&ws, WorkspaceMethod::Plain, &x0, 8.0, 2);
        let (cl, ch) = sc.volume_bracket();
        let (pl, ph) = sp.volume_bracket();
        assert!(
            cl >= pl * (1.0 - 1e-12),
            "{}: contract inner volume {cl} < plain {pl}",
            o.label
        );
        assert!(
            sc.counts.boundary < sp.counts.boundary,
            "{}: contract has {} boundary boxes, plain {}",
            o.label,
            sc.counts.boundary,
            sp.counts.boundary
        );
        assert!(
            ch <= ph * (1.0 + 1e-12),
            "{}: contract upper {ch} > plain {ph}",
            o.label
        );
        // Both brackets enclose the same volume, so they overlap.
        assert!(
            cl <= ph && pl <= ch,
            "{}: [{cl}, {ch}] vs [{pl}, {ph}]",
            o.label
        );
    }
}

#[test]
fn workspace_paving_is_thread_independent() {
    let r = Robot::table4();
    for o in orientations() {
        let ws = Workspace::new(&r, &o);
        for m in [WorkspaceMethod::Contract, WorkspaceMethod::Plain] {
            let x0 = modest_box();
            let (s1, c1) = pave_ws(&ws, m, &x0, 4.0, 1);
            let (s2, c2) = pave_ws(&ws, m, &x0, 4.0, 2);
            assert!(
                c1.boxes.len() > 4096,
                "{} boxes: too few to use both threads",
                c1.boxes.len()
            );
            assert_eq!(s1.counts, s2.counts);
            assert_eq!(s1.volume_inner, s2.volume_inner);
            assert!(
                c1.boxes == c2.boxes,
                "{} {m:?}: 1 and 2 threads differ",
                o.label
            );
        }
    }
}

#[test]
fn axis_span_at_identity() {
    // Independent fact: at Q = I the axis x = y = 0 meets W for z ∈ [509.583, 560.093] mm.
    let r = Robot::table4();
    let ws = Workspace::new(&r, &Orientation::identity());
    let mut z = 509.6;
    let mut n = 0;
    while z <= 560.0 + 1e-9 {
        assert_eq!(ws.contains_point([0.0, 0.0, z]), Some(true), "z = {z}");
        z += 0.1;
        n += 1;
    }
    assert!(n > 500);
    assert_eq!(ws.contains_point([0.0, 0.0, 560.0]), Some(true));
    for z in [509.5, 560.2, 509.0, 561.0, 400.0, 60.2, 700.0] {
        assert_eq!(ws.contains_point([0.0, 0.0, z]), Some(false), "z = {z}");
    }
}

#[test]
fn default_region_contains_the_upper_component() {
    let r = Robot::table4();
    for (k, o) in orientations().iter().enumerate() {
        let ws = Workspace::new(&r, o);
        let region = default_region(&ws).expect("default region");
        let zmin = ws
            .centers
            .iter()
            .map(|c| c[2].sup())
            .fold(f64::NEG_INFINITY, f64::max);
        if k == 0 {
            assert!(
                (zmin - 60.2).abs() < 1e-9,
                "shell centres at z = 60.2 for Q = I"
            );
        }
        assert!(region.get(2).inf() >= zmin - 0.01);
        let q = o.mid();
        let mut rng = Rng::new(40 + k as u64);
        let mut hits = 0;
        for _ in 0..200_000 {
            let p = [
                rng.range(-600.0, 600.0),
                rng.range(-600.0, 600.0),
                rng.range(zmin, 700.0),
            ];
            if in_strokes_loose(&r, &q, p) {
                hits += 1;
                assert!(
                    region.contains_point(&p),
                    "{}: workspace point {p:?} outside the default region {region}",
                    o.label
                );
            }
        }
        assert!(hits > 50, "{}: only {hits} workspace samples", o.label);
        // It lies in the bounding box of the six outer stroke balls (rounded to 1 µm outward).
        for k in 0..3 {
            let lo = (0..6)
                .map(|i| ws.centers[i][k].inf() - r.legs[i].stroke[1])
                .fold(f64::NEG_INFINITY, f64::max);
            let hi = (0..6)
                .map(|i| ws.centers[i][k].sup() + r.legs[i].stroke[1])
                .fold(f64::INFINITY, f64::min);
            assert!(
                region.get(k).inf() >= lo - 0.003 && region.get(k).sup() <= hi + 0.003,
                "{}: axis {k} of {region} exceeds the balls' box [{lo}, {hi}]",
                o.label
            );
        }
    }
}

fn pave_sing(o: &Orientation, m: DetMethod, x0: &IntervalBox, eps: f64) -> (PaveSummary, Collect) {
    let r = Robot::table4();
    let sep = SepFromTest(Singularity::new(&r, o, m));
    let mut c = Collect::default();
    let s = pave(x0, &sep, &opts(eps, 2), &mut c).expect("paving runs");
    assert!(s.converged);
    (s, c)
}

#[test]
fn identity_singularity_is_one_layer_at_z_60_2() {
    // det J = K (z − 60.2)³ at Q = I: the singular set is the plane z = 60.2.
    let x0 = bx([(-150.0, 150.0), (-150.0, 150.0), (0.0, 560.0)]);
    let o = Orientation::identity();
    let (s, c) = pave_sing(&o, DetMethod::Bernstein, &x0, 2.0);
    // Edges end at 300/256 (x, y) and 560/512 (z): one layer of 256 × 256 boxes.
    assert_eq!(s.counts.boundary, 65_536);
    let mut rng = Rng::new(50);
    for (b, st, _) in &c.boxes {
        let z = b.get(2);
        match st {
            Status::Boundary => {
                assert!(z.contains(60.2), "boundary box {b} misses z = 60.2");
                assert_eq!(z.wid(), 560.0 / 512.0);
            }
            Status::Inner => assert!(z.inf() > 60.2, "det > 0 box {b} reaches below 60.2"),
            Status::Outer => assert!(z.sup() < 60.2, "det < 0 box {b} reaches above 60.2"),
            Status::Pending => panic!("pending box"),
        }
        if *st != Status::Boundary && rng.unit() < 0.05 {
            let p = rng.point_in(b, false);
            let d = det6_lu(&jacobian(&Robot::table4(), &o.mid(), p));
            assert_eq!(d > 0.0, *st == Status::Inner, "{b} at {p:?}: det {d}");
        }
    }
    // The classified volume above and below the plane.
    let area = 300.0 * 300.0;
    let (lo, hi) = s.volume_bracket();
    assert!(lo <= area * (560.0 - 60.2) && area * (560.0 - 60.2) <= hi);
}

#[test]
fn natural_evaluation_leaves_more_boundary_boxes() {
    // Same grid as above (edges 75/64 and 560/512 at eps 2) on a central column, which keeps
    // the much slower natural paving small: Bernstein still gives exactly one layer.
    let x0 = bx([(-37.5, 37.5), (-37.5, 37.5), (0.0, 560.0)]);
    let o = Orientation::identity();
    let (sb, _) = pave_sing(&o, DetMethod::Bernstein, &x0, 2.0);
    assert_eq!(sb.counts.boundary, 64 * 64);
    let (sn, cn) = pave_sing(&o, DetMethod::Natural, &x0, 2.0);
    assert!(
        sn.counts.boundary > sb.counts.boundary,
        "natural {} vs bernstein {}",
        sn.counts.boundary,
        sb.counts.boundary
    );
    // Looser, but still certified: the signs it decides are right.
    for (b, st, _) in &cn.boxes {
        match st {
            Status::Inner => assert!(b.get(2).inf() > 60.2, "{b}"),
            Status::Outer => assert!(b.get(2).sup() < 60.2, "{b}"),
            _ => {}
        }
    }
    let (lo, hi) = sn.volume_bracket();
    let exact = 75.0 * 75.0 * (560.0 - 60.2);
    assert!(lo <= exact && exact <= hi);
}

#[test]
fn tilted_singularity_signs_match_f64_determinants() {
    let r = Robot::table4();
    let o = euler();
    let q = o.mid();
    let x0 = bx([(-150.0, 150.0), (-150.0, 150.0), (0.0, 560.0)]);
    let (s, c) = pave_sing(&o, DetMethod::Bernstein, &x0, 4.0);
    assert!(s.counts.inner > 0 && s.counts.outer > 0 && s.counts.boundary > 0);
    let scale = det6_lu(&jacobian(&r, &q, [0.0, 0.0, 500.0])).abs();
    assert!(scale > 1e19);
    let mut rng = Rng::new(60);
    let (mut pos, mut neg, mut skipped) = (0, 0, 0);
    for (b, st, _) in &c.boxes {
        if *st == Status::Boundary {
            continue;
        }
        for _ in 0..2 {
            let p = rng.point_in(b, false);
            let d = det6_lu(&jacobian(&r, &q, p));
            if d.abs() < 1e-6 * scale {
                skipped += 1;
                continue;
            }
            match st {
                Status::Inner => {
                    assert!(d > 0.0, "det > 0 box {b}: det {d} at {p:?}");
                    pos += 1;
                }
                Status::Outer => {
                    assert!(d < 0.0, "det < 0 box {b}: det {d} at {p:?}");
                    neg += 1;
                }
                _ => {}
            }
        }
    }
    assert!(
        pos > 100 && neg > 100,
        "{pos} positive, {neg} negative samples"
    );
    assert!(skipped < (pos + neg) / 10);
    // Boundary boxes cover every sign change found on random segments of the region.
    let keep: Vec<&IntervalBox> = c
        .boxes
        .iter()
        .filter(|(_, st, _)| *st == Status::Boundary)
        .map(|(b, _, _)| b)
        .collect();
    let mut found = 0;
    for _ in 0..400 {
        let a = rng.point_in(&x0, false);
        let mut bpt = a;
        bpt[2] = rng.range(0.0, 560.0);
        let (da, db) = (
            det6_lu(&jacobian(&r, &q, a)),
            det6_lu(&jacobian(&r, &q, bpt)),
        );
        if da.abs() < 1e-6 * scale || db.abs() < 1e-6 * scale || (da > 0.0) == (db > 0.0) {
            continue;
        }
        // Bisect the vertical segment to a sign change.
        let (mut lo, mut hi) = (a, bpt);
        for _ in 0..60 {
            let mut mid = lo;
            mid[2] = 0.5 * (lo[2] + hi[2]);
            let dm = det6_lu(&jacobian(&r, &q, mid));
            if (dm > 0.0) == (da > 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        found += 1;
        assert!(
            keep.iter()
                .any(|b| b.contains_point(&lo) || b.contains_point(&hi)),
            "sign change of det J near {lo:?} not covered by boundary boxes"
        );
    }
    assert!(found > 20, "only {found} sign changes sampled");
}

// ---------------------------------------------------------------------------------------------
// Independent references (data/reference, computed outside this code base).

fn f(v: &serde_json::Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("reference field {what} is not a number: {v}"))
}

#[test]
fn reference_axis_span() {
    let j = reference("axis_span.json");
    assert_eq!(j["robot"], "table4");
    let e = &j["euler_deg"];
    let ang = [0, 1, 2].map(|k| f(&e[k], "euler_deg"));
    let o = Orientation::from_euler_deg(ang[0], ang[1], ang[2]).unwrap();
    let zi = &j["z_interval"];
    let (zlo, zhi) = (f(&zi[0], "z_interval[0]"), f(&zi[1], "z_interval[1]"));
    // The closed forms recorded next to the values, evaluated here.
    let exact_lo = 301.0 / 5.0 + 3.0 * 14023910f64.sqrt() / 25.0;
    let exact_hi = 301.0 / 5.0 + 156183582f64.sqrt() / 25.0;
    if ang == [0.0; 3] {
        assert!((zlo - exact_lo).abs() < 1e-9 && (zhi - exact_hi).abs() < 1e-9);
    }
    let ws = Workspace::new(&Robot::table4(), &o);
    let d = 1e-6;
    assert_eq!(
        ws.contains_point([0.0, 0.0, zlo + d]),
        Some(true),
        "just above z_lo"
    );
    assert_eq!(
        ws.contains_point([0.0, 0.0, zhi - d]),
        Some(true),
        "just below z_hi"
    );
    assert_eq!(
        ws.contains_point([0.0, 0.0, zlo - d]),
        Some(false),
        "just below z_lo"
    );
    assert_eq!(
        ws.contains_point([0.0, 0.0, zhi + d]),
        Some(false),
        "just above z_hi"
    );
    // The certified paving of a thin column around the axis brackets the span.
    let col = bx([(-1e-3, 1e-3), (-1e-3, 1e-3), (500.0, 570.0)]);
    let (_, c) = pave_ws(&ws, WorkspaceMethod::Contract, &col, 1e-4, 2);
    let on_axis = |s: Status| {
        c.boxes
            .iter()
            .filter(move |(b, st, _)| *st == s && b.get(0).contains(0.0) && b.get(1).contains(0.0))
            .map(|(b, _, _)| b.get(2))
    };
    let (ilo, ihi) = on_axis(Status::Inner).fold((f64::INFINITY, f64::NEG_INFINITY), |a, z| {
        (a.0.min(z.inf()), a.1.max(z.sup()))
    });
    assert!(
        zlo <= ilo && ihi <= zhi,
        "inner span [{ilo}, {ihi}] vs [{zlo}, {zhi}]"
    );
    assert!(
        ilo - zlo < 0.01 && zhi - ihi < 0.01,
        "inner span [{ilo}, {ihi}] too short"
    );
    // Limiting legs: at z_lo legs 1 and 6 are at rho_min, at z_hi legs 3 and 4 at rho_max.
    let r = Robot::table4();
    let q = o.mid();
    let at = |z: f64| leg_lengths_sq::<f64>(&r, &q, [0.0, 0.0, z]).map(f64::sqrt);
    let lo_legs = at(zlo);
    let hi_legs = at(zhi);
    for leg in j["limiting_legs"]["z_lo"].as_array().expect("z_lo legs") {
        let i = leg.as_u64().expect("leg index") as usize - 1;
        assert!(
            (lo_legs[i] - r.legs[i].stroke[0]).abs() < 1e-6,
            "leg {} at z_lo",
            i + 1
        );
    }
    for leg in j["limiting_legs"]["z_hi"].as_array().expect("z_hi legs") {
        let i = leg.as_u64().expect("leg index") as usize - 1;
        assert!(
            (hi_legs[i] - r.legs[i].stroke[1]).abs() < 1e-6,
            "leg {} at z_hi",
            i + 1
        );
    }
}

#[test]
fn reference_identity_determinant() {
    let j = reference("axis_span.json");
    let d = &j["detJ_identity"];
    let k = f(&d["K"], "K");
    let r = Robot::table4();
    let o = Orientation::identity();
    let cubic = gough_robot::DetCubic::new(&r, &o);
    assert!((cubic.coeff(0, 0, 3).mid() / k - 1.0).abs() < 1e-12);
    for c in d["checks"].as_array().expect("checks") {
        let p = [0, 1, 2].map(|i| f(&c["p"][i], "p"));
        let v = f(&c["det"], "det");
        let e = cubic.eval_point(p);
        // The certified enclosure contains the reference value (to its own f64 rounding).
        let tol = 1e-15 * v.abs();
        assert!(
            e.inf() <= v + tol && v - tol <= e.sup(),
            "det at {p:?}: enclosure {e:?} vs reference {v}"
        );
        let lu = det6_lu(&jacobian(&r, &o.mid(), p));
        assert!(
            (lu - v).abs() <= 1e-9 * 1e22,
            "LU det at {p:?}: {lu} vs {v}"
        );
    }
}

#[test]
fn reference_workspace_volume() {
    let j = reference("workspace_volume.json");
    let cases = j["cases"].as_array().expect("cases");
    assert!(!cases.is_empty());
    let r = Robot::table4();
    let mut checked = 0;
    for case in cases {
        assert_eq!(case["robot"], "table4");
        let e = &case["euler"];
        let ang = [0, 1, 2].map(|k| f(&e[k], "euler"));
        let o = Orientation::from_euler_deg(ang[0], ang[1], ang[2]).unwrap();
        let b = &case["box"];
        let v = [0, 1, 2, 3, 4, 5].map(|k| f(&b[k], "box"));
        let x0 = bx([(v[0], v[1]), (v[2], v[3]), (v[4], v[5])]);
        let value = f(&case["value"], "value");
        let err = f(&case["abs_err"], "abs_err");
        assert!(value > 0.0 && err >= 0.0 && err < 1e-3 * value);
        let ws = Workspace::new(&r, &o);
        let (s, _) = pave_ws(&ws, WorkspaceMethod::Contract, &x0, 2.0, 2);
        let (lo, hi) = s.volume_bracket();
        assert!(
            lo <= value + err && value - err <= hi,
            "{}: certified bracket [{lo}, {hi}] misses the reference {value} ± {err}",
            o.label
        );
        // At eps 2 the bracket is tight enough to mean something.
        assert!(hi - lo < 0.2 * value, "[{lo}, {hi}] vs {value}");
        // The paper's plain test (coarser, it is slower) brackets it too.
        let (sp, _) = pave_ws(&ws, WorkspaceMethod::Plain, &x0, 4.0, 2);
        let (pl, ph) = sp.volume_bracket();
        assert!(
            pl <= value + err && value - err <= ph,
            "{} plain: [{pl}, {ph}] misses {value} ± {err}",
            o.label
        );
        checked += 1;
    }
    assert!(checked >= 1);
}

/// Legs 1, 3, 5 from floor joints, legs 2, 4, 6 from frame joints 600 mm higher: three legs
/// point downwards everywhere in the workspace, whose upper component is empty.
fn floor_and_frame() -> Robot {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/floor-and-frame.toml"
    );
    Robot::from_file(std::path::Path::new(path)).expect("robots/floor-and-frame.toml")
}

#[test]
fn default_region_is_unchanged_when_the_upper_component_is_not_empty() {
    let r = Robot::table4();
    for o in orientations() {
        let ws = Workspace::new(&r, &o);
        let (region, kind) = default_region_any(&ws).expect("default region");
        assert_eq!(kind, RegionDefault::UpperComponent);
        assert_eq!(region, default_region(&ws).unwrap());
        let m = Model::new(r.clone(), o.clone(), None).unwrap();
        assert_eq!(m.region(), &region);
        assert!(m.region_is_default());
        assert_eq!(m.region_default(), Some(RegionDefault::UpperComponent));
        // The whole-workspace box contains the upper component's.
        let whole = whole_workspace_region(&ws).unwrap();
        assert!((0..3).all(|k| whole.get(k).inf() <= region.get(k).inf()
            && whole.get(k).sup() >= region.get(k).sup()));
    }
    let given = Model::new(r, Orientation::identity(), Some(modest_box())).unwrap();
    assert!(!given.region_is_default());
    assert_eq!(given.region_default(), None);
}

#[test]
fn legs_pointing_downwards_get_a_region_containing_the_whole_workspace() {
    let r = floor_and_frame();
    for (k, o) in [
        Orientation::identity(),
        euler(),
        Orientation::from_euler_deg(-20.0, 10.0, 15.0).unwrap(),
    ]
    .iter()
    .enumerate()
    {
        let ws = Workspace::new(&r, o);
        assert_eq!(
            default_region(&ws),
            Err(RegionError::EmptyWorkspace),
            "{}",
            o.label
        );
        let (region, kind) = default_region_any(&ws).expect("a default region");
        assert_eq!(kind, RegionDefault::WholeWorkspace);
        let m = Model::new(r.clone(), o.clone(), None).expect("model");
        assert_eq!(m.region(), &region);
        assert_eq!(m.region_default(), Some(RegionDefault::WholeWorkspace));
        // Every sampled workspace point (in the balls' box, any z) is in the region.
        let q = o.mid();
        let mut rng = Rng::new(70 + k as u64);
        let mut hits = 0;
        for _ in 0..200_000 {
            let p = [
                rng.range(-500.0, 500.0),
                rng.range(-500.0, 500.0),
                rng.range(-500.0, 1100.0),
            ];
            if in_strokes_loose(&r, &q, p) {
                hits += 1;
                assert!(
                    region.contains_point(&p),
                    "{}: workspace point {p:?} outside the default region {region}",
                    o.label
                );
                // Floor legs point upwards, frame legs downwards.
                assert!(p[2] < 600.0 && p[2] > 0.0, "{p:?}");
            }
        }
        assert!(hits > 500, "{}: only {hits} workspace samples", o.label);
        // The paving of the default region finds the workspace.
        let (s, _) = pave_ws(&ws, WorkspaceMethod::Contract, &region, 8.0, 1);
        assert!(s.counts.inner > 0, "{}: {:?}", o.label, s.counts);
    }
}

#[test]
fn a_provably_empty_workspace_has_no_default_region() {
    let mut r = floor_and_frame();
    // The frame 1000 mm above the floor: floor and frame legs (at most 450 mm) cannot meet.
    for (i, leg) in r.legs.iter_mut().enumerate() {
        if i % 2 == 1 {
            leg.base[2] = 1000.0;
        }
    }
    let ws = Workspace::new(&r, &Orientation::identity());
    assert_eq!(
        default_region_any(&ws),
        Err(RegionError::EmptyWholeWorkspace)
    );
    let e = Model::new(r, Orientation::identity(), None).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("the upper workspace component is empty"),
        "{e}"
    );
}

#[test]
fn an_orientation_set_falls_back_to_the_whole_workspace_too() {
    let set = gough_robot::OrientationSet::parse_euler_range("-5:5,-5:5,-5:5").unwrap();
    let m = Model::with_orientation_set(floor_and_frame(), set, gough_robot::SetMode::Total, None)
        .expect("model over the set");
    assert_eq!(m.region_default(), Some(RegionDefault::WholeWorkspace));
    // It contains the whole-workspace box at the set's centre.
    let ws = Workspace::new(&floor_and_frame(), &Orientation::identity());
    let at_identity = whole_workspace_region(&ws).unwrap();
    let r = m.region();
    assert!((0..3).all(|k| r.get(k).inf() <= at_identity.get(k).inf()
        && r.get(k).sup() >= at_identity.get(k).sup()));
    let t4 = Model::with_orientation_set(Robot::table4(), set, gough_robot::SetMode::Total, None)
        .unwrap();
    assert_eq!(t4.region_default(), Some(RegionDefault::UpperComponent));
}

/// Platform points above the base points: legs 2, 4, 6 end on a mast 600 mm above the
/// platform's origin, which works below the base joints, so legs 1, 3, 5 point downwards.
#[test]
fn platform_points_above_the_base_points() {
    let mut text = String::from("name = 'mast'\n");
    for i in 0..6 {
        let a = (60.0 * i as f64).to_radians();
        let pa = (60.0 * i as f64 + if i % 2 == 0 { 25.0 } else { -25.0 }).to_radians();
        let bz = if i % 2 == 0 { 0.0 } else { 600.0 };
        text += &format!(
            "[[legs]]\nbase = [{}, {}, 0]\nplatform = [{}, {}, {bz}]\nstroke = [250, 450]\n",
            250.0 * a.cos(),
            250.0 * a.sin(),
            100.0 * pa.cos(),
            100.0 * pa.sin()
        );
    }
    let r = Robot::from_toml_str(&text).expect("robot");
    let m = Model::new(r.clone(), Orientation::identity(), None).expect("a default region");
    assert_eq!(m.region_default(), Some(RegionDefault::WholeWorkspace));
    let z = m.region().get(2);
    assert!(z.sup() < 0.0 && z.inf() > -600.0, "{z:?}");
    let mut rng = Rng::new(90);
    let q = Orientation::identity().mid();
    let mut hits = 0;
    for _ in 0..100_000 {
        let p = [
            rng.range(-500.0, 500.0),
            rng.range(-500.0, 500.0),
            rng.range(-1100.0, 500.0),
        ];
        if in_strokes_loose(&r, &q, p) {
            hits += 1;
            assert!(m.region().contains_point(&p), "{p:?}");
        }
    }
    assert!(hits > 200, "{hits}");
}
