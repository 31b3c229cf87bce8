//! Certified MSFS (`certified_msfs`) against the independent reference values of
//! data/reference/msfs.json, a sampling check of what the lower bound claims, the paper's
//! greedy method (`paper_msfs`) against the certified bracket, the half-stroke bound and
//! degenerate inputs.

use gough_test_support as support;
use support::Rng;

use gough_core::{pave, IntervalBox, Order, PaveOptions, Sink, Status};
use gough_robot::kin::{det6_lu, jacobian, leg_lengths_sq};
use gough_robot::msfs::{certified_msfs, paper_msfs, Active, Msfs, MsfsError, MsfsOptions};
use gough_robot::{DetMethod, Model, Orientation, Robot, Singularity, Workspace, WorkspaceMethod};

use serde_json::Value;
use std::path::PathBuf;
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn repo_path(parts: &[&str]) -> PathBuf {
    let mut p = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    p.push("..");
    p.push("..");
    for s in parts {
        p.push(s);
    }
    p
}

fn reference() -> &'static Value {
    static REF: OnceLock<Value> = OnceLock::new();
    REF.get_or_init(|| support::reference("msfs.json"))
}

fn case(id: &str) -> &'static Value {
    reference()["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no case {id:?} in msfs.json"))
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(num)
        .collect()
}

fn bx(b: [(f64, f64); 3]) -> IntervalBox {
    IntervalBox::from_bounds(&b).unwrap()
}

/// `[x0, x1, y0, y1, z0, z1]` as a box.
fn region_of(v: &Value) -> IntervalBox {
    let r = nums(v);
    assert_eq!(r.len(), 6);
    bx([(r[0], r[1]), (r[2], r[3]), (r[4], r[5])])
}

fn robot_named(name: &str) -> Robot {
    match name {
        "table4" => Robot::table4(),
        "generic" => Robot::from_file(&repo_path(&["robots", "generic.toml"])).expect("generic"),
        other => panic!("unknown robot {other:?}"),
    }
}

fn orientation_of(e: &[f64]) -> Orientation {
    if e.iter().all(|&v| v == 0.0) {
        Orientation::identity()
    } else {
        Orientation::from_euler_deg(e[0], e[1], e[2]).unwrap()
    }
}

fn dist(a: [f64; 3], b: &[f64]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// The reference's name of an active constraint.
fn ref_name(a: &Active) -> String {
    match a {
        Active::RhoMin { leg, .. } => format!("leg{leg}_rho_min"),
        Active::RhoMax { leg, .. } => format!("leg{leg}_rho_max"),
        Active::Singularity { .. } => "singularity".into(),
        Active::Region { axis, upper, .. } => format!(
            "region_{}_{}",
            ["x", "y", "z"][*axis],
            if *upper { "hi" } else { "lo" }
        ),
        other => other.describe(),
    }
}

// ---------------------------------------------------------------------------------------------
// Reference cases, each solved once per test binary
// ---------------------------------------------------------------------------------------------

struct Solved {
    robot: Robot,
    orientation: Orientation,
    ws: Workspace,
    region: IntervalBox,
    m: Msfs,
}

const IDS: [&str; 6] = ["a", "b", "c", "d", "e", "f"];
const TOL: f64 = 1e-6;

/// The model of the front door (robot, orientation, region; `None`: the default region).
fn model(robot: &Robot, o: &Orientation, region: Option<IntervalBox>) -> Model {
    Model::new(robot.clone(), o.clone(), region).expect("model")
}

/// The certified MSFS of a model.
fn certified(m: &Model, opts: &MsfsOptions) -> Result<Msfs, MsfsError> {
    certified_msfs(m.workspace(), m.cubic().clone(), m.region(), opts)
}

fn setup(id: &str) -> (Robot, Orientation, Workspace, IntervalBox) {
    let c = case(id);
    let robot = robot_named(c["robot"].as_str().expect("robot"));
    let orientation = orientation_of(&nums(&c["euler"]));
    // b and c use an explicit region (default x, y range, z ∈ [510, 530]); the others the
    // default region, compared with the reference's in `default_region_*` below.
    let m = model(
        &robot,
        &orientation,
        matches!(id, "b" | "c").then(|| region_of(&c["region"])),
    );
    let (ws, region) = (m.workspace().clone(), *m.region());
    (robot, orientation, ws, region)
}

fn solved(id: &str) -> &'static Solved {
    static CELLS: [OnceLock<Solved>; 6] = [const { OnceLock::new() }; 6];
    let i = IDS.iter().position(|&x| x == id).expect("known id");
    CELLS[i].get_or_init(|| {
        let (robot, orientation, ws, region) = setup(id);
        let opts = MsfsOptions {
            tol: TOL,
            ball_in_region: case(id)["ball_in_region"].as_bool().expect("flag"),
            ..MsfsOptions::default()
        };
        let m = certified(&model(&robot, &orientation, Some(region)), &opts).expect("msfs runs");
        Solved {
            robot,
            orientation,
            ws,
            region,
            m,
        }
    })
}

/// The checks of one reference case.
fn check_case(id: &str) {
    let c = case(id);
    let s = solved(id);
    let m = &s.m;
    let r_ref = num(&c["r_star"]);
    let acc = num(&c["accuracy"]["local_estimate_abs"]).max(1e-7);
    assert!(m.converged, "{id}: not converged: {m:?}");
    assert!(m.lo <= m.hi, "{id}: lo > hi: {m:?}");
    assert!(
        m.lo <= r_ref + acc && r_ref - acc <= m.hi,
        "{id}: reference r* = {r_ref} (± {acc}) outside the certified bracket [{}, {}]",
        m.lo,
        m.hi
    );
    assert!(m.hi - m.lo <= TOL, "{id}: bracket too wide: {m:?}");
    // The reference branch-and-bound bracket (a sampling argument) overlaps ours.
    let (bl, bu) = (
        num(&c["accuracy"]["bnb_lower"]),
        num(&c["accuracy"]["bnb_upper"]),
    );
    assert!(
        bl <= m.hi && m.lo <= bu,
        "{id}: reference bnb [{bl}, {bu}] vs {m:?}"
    );

    let center = m.center.expect("a feasible centre");
    assert!(
        s.region.contains_point(&center),
        "{id}: centre {center:?} outside the region"
    );
    assert_eq!(
        s.ws.contains_point(center),
        Some(true),
        "{id}: centre not in W"
    );
    let ref_c = nums(&c["center"]);
    if c["maximizer_unique"].as_bool().unwrap_or(false) {
        let d = dist(center, &ref_c);
        assert!(
            d <= 5e-3,
            "{id}: centre {center:?} is {d} mm from the reference {ref_c:?}"
        );
    }

    // Same active set as the reference.
    let mut got: Vec<String> = m.active.iter().map(ref_name).collect();
    got.sort();
    got.dedup();
    let mut want: Vec<String> = c["active"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    want.sort();
    assert_eq!(got, want, "{id}: active constraints");

    // Every touching point is at distance ~lo from the centre; where the touching point is
    // unique (not the region faces of case c), it matches the reference's.
    let tps = c["touching_points"].as_array().unwrap();
    for a in &m.active {
        let p = a.point();
        let d = dist(p, &center);
        assert!(
            (d - m.lo).abs() <= 1e-5 * (1.0 + m.lo),
            "{id}: {a:?} is {d} from the centre, radius {}",
            m.lo
        );
        if matches!(a, Active::Region { .. }) {
            continue;
        }
        let name = ref_name(a);
        let t = tps
            .iter()
            .find(|t| t["constraint"] == name.as_str())
            .unwrap_or_else(|| panic!("{id}: no reference touching point for {name}"));
        let q = nums(&t["point"]);
        let e = dist(p, &q);
        assert!(
            e <= 1e-4,
            "{id}: touching point of {name}: {p:?} vs reference {q:?} ({e} mm)"
        );
    }
    // Where the reference finds the singularity active, the certified run must have found
    // det J = 0 to meet the workspace near the region.
    let sing_active = c["singularity_active"].as_bool().unwrap_or(false);
    if sing_active {
        assert!(m.singular_relevant, "{id}: singular set should be relevant");
    }
}

#[test]
fn case_a_identity_default_region() {
    check_case("a");
}

#[test]
fn case_b_identity_z_510_530() {
    check_case("b");
    // The reference's centre sits on the region face z = 530 (an active centre bound).
    let c = solved("b").m.center.unwrap();
    assert!((c[2] - 530.0).abs() < 1e-3, "{c:?}");
}

#[test]
fn case_c_ball_in_region() {
    check_case("c");
    // r* = (530 − 510)/2 exactly; the centre is on the plane z = 520 and g_W ≥ 10 there.
    let s = solved("c");
    let c = s.m.center.unwrap();
    assert!(s.m.lo <= 10.0 && 10.0 <= s.m.hi, "{:?}", s.m);
    assert!((c[2] - 520.0).abs() < 1e-5, "{c:?}");
    let g = g_ws(s, c);
    assert!(g >= 10.0 - 1e-6, "g_W at the centre {c:?} is {g}");
}

#[test]
fn case_d_euler_10_5_0() {
    check_case("d");
}

#[test]
fn case_e_singular_active() {
    check_case("e");
    // Ignoring Z the optimum is larger: the singular surface really cuts into it.
    let w = num(&case("e")["without_singularity"]["r_star"]);
    assert!(solved("e").m.hi < w - 0.1);
}

#[test]
fn case_f_generic_robot() {
    check_case("f");
    let w = num(&case("f")["without_singularity"]["r_star"]);
    assert!(solved("f").m.hi < w - 1.0);
}

// ---------------------------------------------------------------------------------------------
// Default region against the reference's definition
// ---------------------------------------------------------------------------------------------

#[derive(Default)]
struct Census {
    inner: u64,
    undecided: u64,
}
impl Sink for Census {
    fn push(&mut self, _b: &IntervalBox, s: Status, _d: u32) {
        match s {
            Status::Inner => self.inner += 1,
            Status::Boundary | Status::Pending => self.undecided += 1,
            Status::Outer => {}
        }
    }
}

/// The reference's default region is the stroke-sphere bounding box cut at `max c_iz`; the Rust
/// one is that box contracted by the shell contractors, rounded outward by 1–2 µm. At identity
/// the contraction changes nothing; elsewhere the Rust box is smaller, and the part of the
/// reference box it drops is proved to hold no workspace point (so `R ∩ W`, hence r*, agree).
#[test]
fn default_region_matches_reference_definition() {
    for id in ["a", "d", "e", "f"] {
        let c = case(id);
        let (_, _, ws, region) = setup(id);
        let jr = region_of(&c["region"]);
        let grown = bx(std::array::from_fn(|k| {
            (jr.get(k).inf() - 2.5e-3, jr.get(k).sup() + 2.5e-3)
        }));
        assert!(region.subset(&grown), "{id}: {region} not in {jr}");
        if id == "a" {
            for k in 0..3 {
                let (a, b) = (region.get(k), jr.get(k));
                assert!(
                    (a.inf() - b.inf()).abs() <= 2.5e-3 && (a.sup() - b.sup()).abs() <= 2.5e-3,
                    "{id}: edge {k}: {a:?} vs {b:?}"
                );
            }
        }
        assert!(region.contains_point(&nums(&c["center"])), "{id}");
        let sep = ws.separator(WorkspaceMethod::Contract);
        for piece in jr.difference(&region) {
            let mut census = Census::default();
            let opts = PaveOptions {
                eps: 1e-4,
                order: Order::DepthFirst,
                max_boxes: Some(2_000_000),
                time_budget: None,
                threads: 1,
                runner: None,
                split_levels: 2,
            };
            pave(&piece, sep.as_ref(), &opts, &mut census).expect("paving runs");
            assert!(
                census.inner == 0 && census.undecided == 0,
                "{id}: piece {piece} of the reference region outside the default region: \
                 {} inner, {} undecided boxes",
                census.inner,
                census.undecided
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// What the lower bound claims, checked by sampling in f64
// ---------------------------------------------------------------------------------------------

fn check_ball_by_sampling(id: &str, seed: u64) {
    let s = solved(id);
    let c = s.m.center.expect("centre");
    let r = s.m.lo;
    assert!(r > 0.0);
    let q = s.orientation.mid();
    let strokes: Vec<[f64; 2]> = s.robot.legs.iter().map(|l| l.stroke).collect();
    let det_at = |p: [f64; 3]| det6_lu(&jacobian(&s.robot, &q, p));
    let d0 = det_at(c);
    assert!(d0 != 0.0 && d0.is_finite());
    let mut rng = Rng::new(seed);
    let check = |p: [f64; 3], what: &str| {
        let rho2 = leg_lengths_sq::<f64>(&s.robot, &q, p);
        for (i, (r2, st)) in rho2.iter().zip(&strokes).enumerate() {
            let (lo2, hi2) = (st[0] * st[0], st[1] * st[1]);
            assert!(
                *r2 >= lo2 * (1.0 - 1e-12) && *r2 <= hi2 * (1.0 + 1e-12),
                "{id}: {what} point {p:?} of B({c:?}, {r}): leg {} length² {r2} outside [{lo2}, {hi2}]",
                i + 1
            );
        }
        let d = det_at(p);
        assert!(
            d.is_finite() && d.signum() == d0.signum() && d != 0.0,
            "{id}: {what} point {p:?}: det J = {d}, {d0} at the centre"
        );
    };
    for _ in 0..2500 {
        let u = rng.in_ball();
        check([0, 1, 2].map(|k| c[k] + r * u[k]), "inner");
    }
    for _ in 0..2500 {
        let u = rng.on_sphere();
        check([0, 1, 2].map(|k| c[k] + r * u[k]), "sphere");
    }
    // And just outside the certified ball, towards each touching point, the constraint is
    // violated (the ball cannot be grown by much more than hi − lo).
    for a in &s.m.active {
        let t = a.point();
        let n = dist(t, &c);
        let p = [0, 1, 2].map(|k| c[k] + (t[k] - c[k]) / n * (r + 1e-3));
        let rho2 = leg_lengths_sq::<f64>(&s.robot, &q, p);
        let violated = match a {
            Active::RhoMin { leg, .. } => rho2[leg - 1] < strokes[leg - 1][0].powi(2),
            Active::RhoMax { leg, .. } => rho2[leg - 1] > strokes[leg - 1][1].powi(2),
            Active::Singularity { .. } => det_at(p).signum() != d0.signum(),
            _ => true,
        };
        assert!(
            violated,
            "{id}: 1e-3 beyond the radius towards {a:?} nothing is violated"
        );
    }
}

#[test]
fn certified_ball_is_feasible_by_sampling_a() {
    check_ball_by_sampling("a", 1);
}

#[test]
fn certified_ball_is_feasible_by_sampling_d() {
    check_ball_by_sampling("d", 2);
}

#[test]
fn certified_ball_is_feasible_by_sampling_e() {
    check_ball_by_sampling("e", 3);
}

// ---------------------------------------------------------------------------------------------
// The paper's greedy method against the certified bracket
// ---------------------------------------------------------------------------------------------

/// Alg. A at eps 4 + Alg. C from the default guess: its centre is proved in W, its radius is
/// a proved lower bound of a distance to boundary boxes, hence never above the certified
/// `hi`. It is also well below the optimum: the boundary boxes are up to `eps` wide, so the
/// distance to them underestimates the distance to the boundary by up to about `eps·√3`, and
/// the greedy bisection may stop at a sub-optimal centre. The gap seen is 1.2–1.4 eps.
#[test]
fn paper_method_stays_below_certified_bound() {
    let eps = 4.0;
    for id in ["a", "d"] {
        let s = solved(id);
        let sing = Singularity::new(&s.robot, &s.orientation, DetMethod::Bernstein);
        let p = paper_msfs(&s.ws, &sing, &s.region, eps, None, 0).expect("paper method runs");
        assert_eq!(p.center_in_workspace, Some(true), "{id}: {p:?}");
        assert!(s.region.contains_point(&p.center), "{id}: {p:?}");
        assert!(!p.guesses.is_empty() && p.boundary_boxes > 0);
        assert!(p.radius >= 0.0, "{id}: {p:?}");
        assert!(
            p.radius <= s.m.hi,
            "{id}: paper radius {} above the certified upper bound {}",
            p.radius,
            s.m.hi
        );
        let gap = s.m.lo - p.radius;
        assert!(
            gap <= 2.0 * eps,
            "{id}: paper radius {} more than 2 eps below the certified {}",
            p.radius,
            s.m.lo
        );
    }
}

/// `g_W` in f64 (distance from `c` to the complement of W, negative outside W).
fn g_ws(s: &Solved, c: [f64; 3]) -> f64 {
    let cm = s.ws.centers_mid();
    (0..6)
        .map(|i| {
            let d = dist(cm[i], &c);
            let [lo, hi] = s.robot.legs[i].stroke;
            (d - lo).min(hi - d)
        })
        .fold(f64::INFINITY, f64::min)
}

fn cube(c: [f64; 3], h: f64) -> IntervalBox {
    bx(std::array::from_fn(|k| (c[k] - h, c[k] + h)))
}

/// Case b (z ∈ [510, 530]) from a guess box around (0, −100, 515), far from the optimum near
/// (0, 0, 530): Alg. C re-centres a couple of times and stops at a centre that is not within
/// eps of its guess box's edges, well away from the optimum. Its radius is worse than the
/// certified one by more than the discretisation gap of
/// `paper_method_stays_below_certified_bound`, and its centre is itself sub-optimal (the true
/// `g_W` there is far below r*). (The same holds at eps 2.)
#[test]
fn paper_method_from_a_far_guess_misses_the_optimum() {
    let eps = 4.0;
    let s = solved("b");
    let sing = Singularity::new(&s.robot, &s.orientation, DetMethod::Bernstein);
    let guess = cube([0.0, -100.0, 515.0], 10.0);
    let p = paper_msfs(&s.ws, &sing, &s.region, eps, Some(guess), 0).expect("runs");
    assert_eq!(p.center_in_workspace, Some(true), "{p:?}");
    assert!(p.guesses.len() < 51, "Alg. C hit its iteration cap: {p:?}");
    assert!(p.center[1] < -50.0, "{p:?}");
    assert!(p.radius <= s.m.hi);
    assert!(
        p.radius < s.m.lo - 2.0 * eps,
        "paper radius {} vs certified {}",
        p.radius,
        s.m.lo
    );
    let g = g_ws(s, p.center);
    assert!(
        g < s.m.lo - 5.0,
        "g_W at the paper centre {:?} is {g}",
        p.center
    );
}

/// The greedy's radius is a distance to boundary boxes only: from a guess box where the
/// bisection drifts out of the workspace (around (150, 50, 520), half-width 25), Alg. C ends
/// far outside W, with a "radius" far above the certified bound. `center_in_workspace`
/// flags it, which is why the comparison above requires `Some(true)`.
#[test]
fn paper_radius_is_meaningless_outside_the_workspace() {
    let eps = 4.0;
    let s = solved("b");
    let sing = Singularity::new(&s.robot, &s.orientation, DetMethod::Bernstein);
    let guess = cube([150.0, 50.0, 520.0], 25.0);
    let p = paper_msfs(&s.ws, &sing, &s.region, eps, Some(guess), 0).expect("runs");
    assert_eq!(p.center_in_workspace, Some(false), "{p:?}");
    assert!(g_ws(s, p.center) < 0.0, "{p:?}");
    assert!(p.radius > s.m.hi, "{p:?}");
}

// ---------------------------------------------------------------------------------------------
// Half-stroke bound
// ---------------------------------------------------------------------------------------------

#[test]
fn radius_never_exceeds_half_stroke_bound() {
    let mut rng = Rng::new(7);
    let robot = Robot::table4();
    for _ in 0..4 {
        let e = [0, 1, 2].map(|_| rng.range(-15.0, 15.0));
        let o = Orientation::from_euler_deg(e[0], e[1], e[2]).unwrap();
        let m = certified(&model(&robot, &o, None), &MsfsOptions::default()).unwrap();
        assert!(m.converged, "{e:?}: {m:?}");
        assert!(m.center.is_some(), "{e:?}");
        assert!(m.lo <= m.hi, "{e:?}: {m:?}");
        assert!(m.hi <= robot.max_ball_bound() + 1e-9, "{e:?}: {m:?}");
        assert!(m.lo > 0.0, "{e:?}: {m:?}");
    }
    for id in ["a", "d", "e", "f"] {
        let s = solved(id);
        assert!(s.m.lo <= s.m.hi);
        assert!(s.m.hi <= s.robot.max_ball_bound() + 1e-9, "{id}: {:?}", s.m);
    }
    // Case c: the ball-in-region bound (half the z extent) is reached exactly.
    assert!(solved("c").m.hi <= 10.0 + 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Degenerate inputs
// ---------------------------------------------------------------------------------------------

#[test]
fn region_outside_workspace_has_no_centre() {
    let robot = Robot::table4();
    let o = Orientation::identity();
    let m0 = model(
        &robot,
        &o,
        Some(bx([(-10.0, 10.0), (-10.0, 10.0), (100.0, 110.0)])),
    );
    for bir in [false, true] {
        let opts = MsfsOptions {
            ball_in_region: bir,
            ..MsfsOptions::default()
        };
        let m = certified(&m0, &opts).unwrap();
        assert!(m.center.is_none(), "{m:?}");
        assert!(m.active.is_empty(), "{m:?}");
        assert!(!m.converged, "{m:?}");
        assert!(m.lo == f64::NEG_INFINITY && m.hi < 0.0, "{m:?}");
    }
}

#[test]
fn bad_tolerance_is_refused() {
    let robot = Robot::table4();
    let o = Orientation::identity();
    let m0 = model(&robot, &o, None);
    for tol in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let opts = MsfsOptions {
            tol,
            ..MsfsOptions::default()
        };
        let e = certified(&m0, &opts).expect_err("bad tol must be refused");
        match e {
            MsfsError::Tol(v) => assert!(v == tol || (v.is_nan() && tol.is_nan()), "{v}"),
            other => panic!("tol {tol}: unexpected error {other:?}"),
        }
    }
}
