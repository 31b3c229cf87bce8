//! Fuzz suite of the robot library, run as ordinary tests on stable Rust (proptest).
//!
//! The promise checked: no input makes the library panic; every call returns a clear error or a
//! certified result. Covered:
//! - robot files: TOML documents with hostile values (±inf, nan, 1e308, −0.0, subnormals,
//!   huge integers, strings and booleans for numbers, arrays of the wrong length, missing and
//!   extra keys, 0 to 8 legs, equal points, inverted strokes, long and unicode names) and
//!   byte-level mutations of `robots/table4.toml` (flips, insertions, deletions, truncations).
//!   `Robot::from_toml_str` must return; an accepted robot then goes through `Model::new` (a
//!   small region and the default one), a short paving of the workspace and of det J (all
//!   methods) and a budgeted certified MSFS, whose results must be ordered brackets;
//! - the corpus `tests/fuzz-corpus/*.toml`, each file run through the same checks (its first
//!   line says `# expect: ok` or `# expect: err`); `tests/fuzz-corpus/known/` holds inputs of
//!   known, unfixed failures and is skipped;
//! - orientation and region strings: random and near-valid text for `Orientation::parse_euler`,
//!   `parse_quaternion`, `parse_matrix` and `parse_region`; accepted values give finite
//!   enclosures, Euler angles enclose the f64 rotation computed here within 1e-12;
//! - det J enclosures (`bernstein_range`, `enclose_centered`, `enclose_natural`, the interval
//!   Bernstein form and the paper's 6×6 form) on degenerate, tiny, ordinary and huge boxes
//!   contain det J sampled at points of the box (an f64 Jacobian and LU determinant, with a
//!   bound of its rounding error);
//! - workspace verdicts (the paper's test and the contractor separator) agree with the f64 leg
//!   lengths at sampled points;
//! - the table4 model on hostile regions and orientations (short paving, budgeted MSFS).
//!
//! Case counts: `GOUGH_FUZZ_CASES` (default 1024) sets the number of cases of the cheap
//! properties; det J and workspace verdicts use a half of it, those that build models and run
//! analyses an eighth (the paper's MSFS a sixteenth). A longer run:
//!
//! ```sh
//! GOUGH_FUZZ_CASES=100000 cargo test --release -p gough-robot --test fuzz
//! ```
//!
//! Failures are recorded by proptest in `proptest-regressions/fuzz.txt` (checked in) and
//! replayed first on every run. See `docs/fuzzing.md`.

use gough_core::{Discard, Interval, IntervalBox, Separator, Test, Verdict};
use gough_robot::cubic::enclose_paper;
use gough_robot::kin::{det6_lu, jacobian, M3};
use gough_robot::robot::TABLE4_TOML;
use gough_robot::{
    parse_region, DetCubic, DetMethod, Leg, Model, ModelError, MsfsOptions, Orientation,
    PaperOptions, PavingOptions, PavingTarget, RegionError, Robot, Workspace, WorkspaceMethod,
};
use gough_test_support::{fuzz_config, Rng};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// Robot files

/// Number spellings that are hostile in TOML or to the validation.
const HOSTILE_NUMBERS: &[&str] = &[
    "inf",
    "-inf",
    "+inf",
    "nan",
    "-nan",
    "+nan",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "1e309",
    "5e-324",
    "-5e-324",
    "2.2250738585072014e-308",
    "1e-320",
    "-0.0",
    "0.0",
    "0",
    "-0",
    "1e9",
    "1000000000.0000001",
    "1000000001",
    "-1e9",
    "1e10",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "0x7fffffffffffffff",
    "0o777",
    "0b101",
    "1_000.5",
    "1__0",
    "01.5",
    ".5",
    "5.",
    "1e",
    "\"12.5\"",
    "'x'",
    "true",
    "[]",
    "[1.0, [2.0]]",
    "{}",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
    "NaN",
    "Infinity",
    "١",
    "",
];

/// A number token: mostly table4-like, sometimes of any magnitude or hostile (rate `h` each).
fn number(rng: &mut Rng, typical: f64, h: f64) -> String {
    let u = rng.unit();
    if u < h {
        HOSTILE_NUMBERS[(rng.next_u64() % HOSTILE_NUMBERS.len() as u64) as usize].to_string()
    } else if u < 2.0 * h {
        // Any magnitude, any sign.
        let e = rng.range(-320.0, 308.0);
        let v = rng.range(-1.0, 1.0) * 10f64.powf(e);
        if v.is_finite() {
            format!("{v:e}")
        } else {
            "0.5".into()
        }
    } else if u < 0.6 {
        format!("{typical:?}")
    } else {
        // A perturbed value, printed as a TOML float.
        format!("{:?}", typical + rng.range(-20.0, 20.0))
    }
}

/// An array of numbers, usually of length `n`.
fn array(rng: &mut Rng, typical: &[f64], h: f64) -> String {
    let n = if rng.unit() < h {
        (rng.next_u64() % 6) as usize
    } else {
        typical.len()
    };
    let items: Vec<String> = (0..n)
        .map(|k| number(rng, typical[k % typical.len()], h))
        .collect();
    format!("[{}]", items.join(", "))
}

/// A TOML basic string holding `s`, escaped.
fn toml_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if c.is_control() => o.push_str(&format!("\\u{:04X}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// Random text: ASCII, unicode, control characters.
fn random_text(rng: &mut Rng, max: usize) -> String {
    let n = (rng.next_u64() as usize) % (max + 1);
    (0..n)
        .map(|_| match rng.next_u64() % 4 {
            0 => char::from(b' ' + (rng.next_u64() % 95) as u8),
            1 => char::from_u32((rng.next_u64() % 0x11_0000) as u32).unwrap_or('\u{FFFD}'),
            2 => [
                'é', 'π', '∞', '𝔐', '\u{202E}', '\u{0}', '\n', '"', '\\', '\u{FEFF}',
            ][(rng.next_u64() % 10) as usize],
            _ => char::from(b'a' + (rng.next_u64() % 26) as u8),
        })
        .collect()
}

/// A robot file built from table4 with hostile edits; `h` is the hostility rate.
fn hostile_toml(rng: &mut Rng, h: f64) -> String {
    let t4 = Robot::table4();
    let mut s = String::new();
    match rng.next_u64() % 8 {
        0 => {}
        1 => s.push_str(&format!("name = {}\n", toml_string(&random_text(rng, 40)))),
        2 => s.push_str(&format!("name = \"{}\"\n", "x".repeat(20_000))),
        3 => s.push_str(&format!(
            "name = {}\n",
            ["5", "true", "[1]", "{}", "\"\\uD800\""][(rng.next_u64() % 5) as usize]
        )),
        _ => s.push_str("name = \"fuzz\"\n"),
    }
    if rng.unit() < h {
        s.push_str(&format!(
            "description = {}\n",
            toml_string(&random_text(rng, 200))
        ));
    }
    if rng.unit() < 0.3 {
        let v = ["true", "false", "1", "\"yes\""][(rng.next_u64() % 4) as usize];
        s.push_str(&format!("allow_shared_joints = {v}\n"));
    }
    if rng.unit() < h * 0.5 {
        s.push_str(&format!("extra_{} = 1\n", rng.next_u64() % 100));
    }
    let legs = if rng.unit() < h {
        (rng.next_u64() % 9) as usize
    } else {
        6
    };
    // Equal points: reuse the previous leg's value now and then.
    let mut prev: Option<(String, String)> = None;
    for i in 0..legs {
        let l = &t4.legs[i % 6];
        s.push_str("\n[[legs]]\n");
        let mut base = array(rng, &l.base, h);
        let mut platform = array(rng, &l.platform, h);
        if let Some((pb, pp)) = &prev {
            if rng.unit() < h {
                base = pb.clone();
            }
            if rng.unit() < h {
                platform = pp.clone();
            }
        }
        let stroke = if rng.unit() < h {
            // Inverted, empty or negative strokes.
            let a = rng.range(-10.0, 600.0);
            let b = [a, a - 1.0, -a, a.next_up(), a * 2.0][(rng.next_u64() % 5) as usize];
            format!("[{a:?}, {b:?}]")
        } else {
            array(rng, &l.stroke, h)
        };
        for (key, v) in [
            ("base", &base),
            ("platform", &platform),
            ("stroke", &stroke),
        ] {
            if rng.unit() >= h * 0.3 {
                s.push_str(&format!("{key} = {v}\n"));
            }
        }
        if rng.unit() < h * 0.2 {
            s.push_str("unknown = 0\n");
        }
        prev = Some((base, platform));
    }
    s
}

/// `TABLE4_TOML` with random byte-level edits (the result made valid UTF-8, lossily).
fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut b = text.as_bytes().to_vec();
    // Mostly one edit (the robot often stays valid), up to eight.
    let edits = if rng.unit() < 0.6 {
        1
    } else {
        1 + rng.next_u64() % 8
    };
    for _ in 0..edits {
        if b.is_empty() {
            break;
        }
        let at = (rng.next_u64() as usize) % b.len();
        match rng.next_u64() % 6 {
            0 => b[at] ^= 1 << (rng.next_u64() % 8),
            1 => {
                let set = b"0123456789.-+eE[],=\"\n #in";
                b[at] = set[(rng.next_u64() as usize) % set.len()];
            }
            2 => b.insert(at, (rng.next_u64() % 256) as u8),
            3 => {
                let n = 1 + (rng.next_u64() as usize) % 8;
                b.drain(at..(at + n).min(b.len()));
            }
            4 => b.truncate(at),
            _ => {
                // Duplicate a slice (e.g. a whole [[legs]] table).
                let n = 1 + (rng.next_u64() as usize) % 120;
                let end = (at + n).min(b.len());
                let piece = b[at..end].to_vec();
                let to = (rng.next_u64() as usize) % b.len();
                b.splice(to..to, piece);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// A small region near the upper workspace of `robot` at identity (a guess; may miss W).
fn small_region(robot: &Robot, rng: &mut Rng) -> IntervalBox {
    let mut c = [0.0; 3];
    for l in &robot.legs {
        for k in 0..3 {
            c[k] += (l.base[k] - l.platform[k]) / 6.0;
        }
        c[2] += (l.stroke[0] + l.stroke[1]) / 12.0;
    }
    let w = 10f64.powf(rng.range(-3.0, 2.0));
    let b: Vec<(f64, f64)> = c
        .iter()
        .map(|&v| {
            let v = v + rng.range(-20.0, 20.0);
            (v - w, v + w)
        })
        .collect();
    IntervalBox::from_bounds(&b).unwrap_or_else(|_| {
        IntervalBox::from_bounds(&[(-1.0, 1.0), (-1.0, 1.0), (500.0, 510.0)]).unwrap()
    })
}

/// Longest an analysis with a budget may take before we call it a hang.
const HANG: Duration = Duration::from_secs(30);

/// Short pavings (every target) and a budgeted MSFS of a model; their results must be ordered.
fn check_model(m: &Model, rng: &mut Rng) -> Result<(), String> {
    let region = *m.region();
    let targets = [
        PavingTarget::Workspace(WorkspaceMethod::Contract),
        PavingTarget::Workspace(WorkspaceMethod::Plain),
        PavingTarget::Singularity(DetMethod::Bernstein),
        PavingTarget::Singularity(DetMethod::Centered),
        PavingTarget::Singularity(DetMethod::Natural),
        PavingTarget::Singularity(DetMethod::Paper),
    ];
    for target in targets {
        let eps = if rng.unit() < 0.1 {
            // Refused: not positive, not finite, or finer than 2⁻⁶⁰ of the region.
            [f64::NAN, 0.0, -1.0, f64::INFINITY, 5e-324][(rng.next_u64() % 5) as usize]
        } else {
            (region.max_width() / 4.0).max(1e-300)
        };
        let opts = PavingOptions {
            eps,
            max_boxes: Some(1 + rng.next_u64() % 600),
            threads: 1,
            ..PavingOptions::new(target)
        };
        let start = Instant::now();
        match m.paving(&opts, true, &mut Discard) {
            Err(ModelError::Pave(_) | ModelError::Option(_)) => {}
            Err(e) => return Err(format!("{target:?}: unexpected error {e}")),
            Ok(p) => {
                let r = &p.report;
                let v = r.volume;
                if !(v.inner <= v.inner_plus_boundary) {
                    return Err(format!("{target:?}: volume bracket {v:?}"));
                }
                if r.counts.total() != p.boxes.len() as u64 {
                    return Err(format!(
                        "{target:?}: counts {:?} vs {}",
                        r.counts,
                        p.boxes.len()
                    ));
                }
                if r.converged != (r.counts.pending == 0) {
                    return Err(format!(
                        "{target:?}: converged {} with {:?}",
                        r.converged, r.counts
                    ));
                }
                if let Some(b) = p.boxes.iter().find(|b| !b.0.subset(&region)) {
                    return Err(format!(
                        "{target:?}: box {} outside the region {region}",
                        b.0
                    ));
                }
            }
        }
        if start.elapsed() > HANG {
            return Err(format!(
                "{target:?}: a paving with a budget took {:?}",
                start.elapsed()
            ));
        }
    }
    let tol = if rng.unit() < 0.1 {
        [f64::NAN, 0.0, -1e-6, f64::INFINITY][(rng.next_u64() % 4) as usize]
    } else {
        10f64.powf(rng.range(-6.0, 0.0))
    };
    let opts = MsfsOptions {
        tol,
        ball_in_region: rng.unit() < 0.3,
        max_boxes: rng.next_u64() % 300,
        threads: 1,
        time_limit: Some(Duration::from_millis(50 + rng.next_u64() % 100)),
        ..MsfsOptions::default()
    };
    let start = Instant::now();
    let res = m.msfs(&opts);
    let tol_ok = tol.is_finite() && tol > 0.0;
    if !tol_ok && !matches!(res, Err(ModelError::Option(_))) {
        return Err(format!("msfs accepted tol {tol}"));
    }
    if start.elapsed() > HANG {
        return Err(format!("msfs with a budget took {:?}", start.elapsed()));
    }
    match res {
        Err(ModelError::Msfs(_) | ModelError::Pave(_) | ModelError::Option(_)) => {}
        Err(e) => return Err(format!("msfs: unexpected error {e}")),
        Ok(s) => {
            if let Some(r) = s.radius() {
                let hi = r.hi.ok_or("certified radius without hi")?;
                if !(0.0 <= r.lo && r.lo <= hi) {
                    return Err(format!("msfs: radius bracket [{}, {hi}]", r.lo));
                }
            }
            if let Some(c) = s.center() {
                if !region.contains_point(&c) {
                    return Err(format!("msfs: centre {c:?} outside the region {region}"));
                }
                if s.radius().is_none() {
                    return Err("msfs: a centre without a radius".into());
                }
            }
        }
    }
    Ok(())
}

/// Parses a robot file; when accepted, builds models and runs the short analyses. Returns
/// whether the file was accepted, or the violated promise.
fn check_robot_text(text: &str, rng: &mut Rng) -> Result<bool, String> {
    let robot = match Robot::from_toml_str(text) {
        Err(e) => {
            let msg = e.to_string();
            if msg.is_empty() {
                return Err("empty error message".into());
            }
            return Ok(false);
        }
        Ok(r) => r,
    };
    for l in &robot.legs {
        let all = l.base.iter().chain(&l.platform).chain(&l.stroke);
        if !all.clone().all(|v| v.is_finite() && v.abs() <= 1e9) {
            return Err(format!("accepted a leg with a bad value: {l:?}"));
        }
        if !(0.0 <= l.stroke[0] && l.stroke[0] < l.stroke[1]) {
            return Err(format!("accepted a bad stroke: {l:?}"));
        }
    }
    let region = small_region(&robot, rng);
    match Model::new(robot.clone(), Orientation::identity(), Some(region)) {
        Ok(m) => check_model(&m, rng)?,
        Err(e) => return Err(format!("Model::new with an explicit region failed: {e}")),
    }
    match Model::new(robot, Orientation::identity(), None) {
        Ok(m) => check_model(&m, rng)?,
        Err(ModelError::Region(RegionError::EmptyWholeWorkspace)) => {}
        Err(e) => return Err(format!("Model::new with the default region: {e}")),
    }
    Ok(true)
}

proptest! {
    #![proptest_config(fuzz_config(8))]

    #[test]
    fn hostile_robot_files_never_panic(seed in any::<u64>(), level in 0usize..4) {
        let mut rng = Rng::new(seed);
        let h = [0.0, 0.01, 0.05, 0.3][level];
        let text = hostile_toml(&mut rng, h);
        let r = check_robot_text(&text, &mut rng);
        prop_assert!(r.is_ok(), "{}\n--- input ---\n{}", r.unwrap_err(), text);
    }

    #[test]
    fn mutated_table4_files_never_panic(seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        let text = mutate(&mut rng, TABLE4_TOML);
        let r = check_robot_text(&text, &mut rng);
        prop_assert!(r.is_ok(), "{}\n--- input ---\n{}", r.unwrap_err(), text);
    }
}

/// The corpus directory (its `known/` subfolder is not read).
fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-corpus")
}

#[test]
fn corpus_files_behave_as_labelled() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/fuzz-corpus exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "corpus has {} files", files.len());
    for (k, f) in files.iter().enumerate() {
        let text = std::fs::read_to_string(f).unwrap();
        let expect_ok = match text.lines().next() {
            Some("# expect: ok") => true,
            Some(l) if l.starts_with("# expect: err") => false,
            _ => panic!(
                "{}: first line must be `# expect: ok` or `# expect: err …`",
                f.display()
            ),
        };
        let mut rng = Rng::new(k as u64);
        match check_robot_text(&text, &mut rng) {
            Ok(ok) => assert_eq!(ok, expect_ok, "{}: accepted = {ok}", f.display()),
            Err(e) => panic!("{}: {e}", f.display()),
        }
        // The same through the file reader.
        assert_eq!(Robot::from_file(f).is_ok(), expect_ok, "{}", f.display());
    }
}

// ---------------------------------------------------------------------------------------------
// Orientation and region strings

/// Tokens for near-valid lists.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-720.0..720.0f64).prop_map(|v| format!("{v}")),
        2 => proptest::sample::select(HOSTILE_NUMBERS.to_vec()).prop_map(String::from),
        2 => any::<f64>().prop_map(|v| format!("{v}")),
        1 => any::<f64>().prop_map(|v| format!("{v:e}")),
        1 => proptest::sample::select(vec![
            " 1", "1 ", "+1", "1e-400", "1e400", "-1e-400", "0.1e1", "1,", "∞", "1e+3", "  ",
        ]).prop_map(String::from),
        1 => "\\PC{0,8}",
    ]
}

fn list(n: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = String> {
    proptest::collection::vec(token(), n).prop_map(|v| v.join(","))
}

/// Checks an orientation: finite, non-empty entries; `tol` beyond [−1, 1] allowed.
fn check_orientation(o: &Orientation, tol: f64) -> Result<(), String> {
    for row in &o.q {
        for e in row {
            if e.is_empty() || !e.inf().is_finite() || !e.sup().is_finite() {
                return Err(format!("entry {e:?} of {}", o.label));
            }
            if e.inf() < -1.0 - tol || e.sup() > 1.0 + tol {
                return Err(format!("entry {e:?} beyond [-1, 1] in {}", o.label));
            }
        }
    }
    let m = o.mid();
    if !m.iter().flatten().all(|v| v.is_finite()) {
        return Err(format!("midpoint matrix {m:?}"));
    }
    Ok(())
}

/// `Rz(psi)·Ry(theta)·Rx(phi)` in f64 (angles in degrees, reduced exactly mod 360 first).
fn euler_f64(phi: f64, theta: f64, psi: f64) -> M3<f64> {
    let sc = |d: f64| {
        (
            (d % 360.0).to_radians().sin(),
            (d % 360.0).to_radians().cos(),
        )
    };
    let (sa, ca) = sc(phi);
    let (sb, cb) = sc(theta);
    let (sg, cg) = sc(psi);
    [
        [cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
        [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
        [-sb, cb * sa, cb * ca],
    ]
}

fn within(e: Interval, v: f64, tol: f64) -> bool {
    e.inf() - tol <= v && v <= e.sup() + tol
}

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -720.0..720.0f64,
        1 => proptest::sample::select(vec![
            0.0, -0.0, 45.0, 90.0, 135.0, 180.0, -180.0, 270.0, 360.0, -360.0, 1e-300, 5e-324,
            1e308, -1e308, f64::MAX, 44.99999999999999, 45.00000000000001, 3.0e15,
        ]),
        1 => any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

proptest! {
    #![proptest_config(fuzz_config(1))]

    #[test]
    fn euler_strings_never_panic(s in prop_oneof![list(0..=5), "\\PC{0,30}"], conv in prop_oneof![4 => Just("zyx".to_string()), 1 => "\\PC{0,4}"]) {
        if let Ok(o) = Orientation::parse_euler(&s, &conv) {
            prop_assert_eq!(conv.as_str(), "zyx");
            let r = check_orientation(&o, 0.0);
            prop_assert!(r.is_ok(), "{:?}: {}", s, r.unwrap_err());
        }
    }

    #[test]
    fn euler_angles_enclose_the_f64_rotation(phi in angle(), theta in angle(), psi in angle()) {
        let s = format!("{phi:?},{theta:?},{psi:?}");
        let o = Orientation::parse_euler(&s, "zyx").unwrap();
        let r = check_orientation(&o, 0.0);
        prop_assert!(r.is_ok(), "{}: {}", s, r.unwrap_err());
        let m = euler_f64(phi, theta, psi);
        for i in 0..3 {
            for j in 0..3 {
                prop_assert!(within(o.q[i][j], m[i][j], 1e-12),
                    "{}: Q[{}][{}] = {:?}, f64 {}", s, i, j, o.q[i][j], m[i][j]);
                prop_assert!(o.q[i][j].wid() < 1e-12, "{}: wide entry {:?}", s, o.q[i][j]);
            }
        }
    }

    #[test]
    fn quaternion_strings_never_panic(s in prop_oneof![list(0..=6), "\\PC{0,30}"]) {
        if let Ok(o) = Orientation::parse_quaternion(&s) {
            let r = check_orientation(&o, 0.0);
            prop_assert!(r.is_ok(), "{:?}: {}", s, r.unwrap_err());
        }
    }

    #[test]
    fn quaternions_enclose_the_f64_rotation(
        q in proptest::array::uniform4(-1.0..1.0f64),
        e in prop_oneof![Just(0i32), -300i32..300],
    ) {
        let q = q.map(|v| v * 10f64.powi(e));
        let n = (q.iter().map(|v| v * v).sum::<f64>()).sqrt();
        prop_assume!(n.is_finite() && n > 0.0 && q.iter().all(|v| v.is_finite()));
        let s = format!("{:?},{:?},{:?},{:?}", q[0], q[1], q[2], q[3]);
        let o = Orientation::parse_quaternion(&s).unwrap();
        let r = check_orientation(&o, 0.0);
        prop_assert!(r.is_ok(), "{}: {}", s, r.unwrap_err());
        // f64 reference after normalising (only where the squares stay normal numbers).
        if (1e-100..1e100).contains(&n) {
            let [w, x, y, z] = q.map(|v| v / n);
            let m = [
                [w * w + x * x - y * y - z * z, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), w * w - x * x + y * y - z * z, 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), w * w - x * x - y * y + z * z],
            ];
            for i in 0..3 {
                for j in 0..3 {
                    prop_assert!(within(o.q[i][j], m[i][j], 1e-12),
                        "{}: Q[{}][{}] = {:?}, f64 {}", s, i, j, o.q[i][j], m[i][j]);
                }
            }
        }
    }

    #[test]
    fn matrix_strings_never_panic(s in prop_oneof![list(0..=10), "\\PC{0,40}"]) {
        if let Ok(o) = Orientation::parse_matrix(&s) {
            // Entries are taken as given, orthonormal within 1e-9: |entry| ≤ √(1 + 1e-9).
            let r = check_orientation(&o, 1e-9);
            prop_assert!(r.is_ok(), "{:?}: {}", s, r.unwrap_err());
        }
    }

    #[test]
    fn near_rotation_matrices_never_panic(
        phi in angle(), theta in angle(), psi in angle(),
        noise in proptest::array::uniform9(prop_oneof![Just(0.0), -1e-9..1e-9f64, -1.0..1.0f64]),
        sign in prop_oneof![Just(1.0), Just(-1.0)],
    ) {
        let m = euler_f64(phi, theta, psi);
        let v: Vec<String> = (0..9).map(|k| format!("{:?}", sign * m[k / 3][k % 3] + noise[k])).collect();
        let s = v.join(",");
        if let Ok(o) = Orientation::parse_matrix(&s) {
            let r = check_orientation(&o, 1e-9);
            prop_assert!(r.is_ok(), "{:?}: {}", s, r.unwrap_err());
        }
    }

    #[test]
    fn region_strings_never_panic(
        s in prop_oneof![
            "\\PC{0,40}",
            proptest::collection::vec((token(), token()), 0..=4).prop_map(|v| v
                .iter()
                .map(|(a, b)| format!("{a}:{b}"))
                .collect::<Vec<_>>()
                .join(",")),
            proptest::collection::vec(token(), 0..=7).prop_map(|v| v.join(":")),
        ]
    ) {
        if let Ok(b) = parse_region(&s) {
            prop_assert_eq!(b.dim(), 3);
            for e in b.edges() {
                prop_assert!(e.inf().is_finite() && e.sup().is_finite() && e.inf() < e.sup(), "{:?}: {}", s, b);
                prop_assert!((e.sup() - e.inf()).is_finite());
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// det J enclosures and workspace verdicts on random boxes

/// A valid robot: table4, generic, or random legs.
fn arb_robot() -> impl Strategy<Value = Robot> {
    prop_oneof![
        1 => Just(Robot::table4()),
        1 => Just(Robot::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/generic.toml")).unwrap()),
        2 => proptest::collection::vec(
            (
                proptest::array::uniform3(-200.0..200.0f64),
                proptest::array::uniform3(-100.0..100.0f64),
                0.0..500.0f64,
                1e-3..200.0f64,
            ),
            6,
        )
        .prop_filter_map("valid robot", |legs| {
            let legs = legs
                .into_iter()
                .map(|(base, platform, lo, w)| Leg::exact(base, platform, [lo, lo + w]))
                .collect();
            Robot::from_legs("random".into(), legs, true).ok()
        }),
    ]
}

fn arb_orientation() -> impl Strategy<Value = (f64, f64, f64)> {
    (angle(), angle(), angle())
}

/// A box: near the workspace, far, or astronomically far; degenerate to huge widths.
fn arb_box3() -> impl Strategy<Value = IntervalBox> {
    let centre = prop_oneof![
        4 => (-300.0..300.0f64, -300.0..300.0f64, 0.0..700.0f64).prop_map(|(x, y, z)| [x, y, z]),
        1 => proptest::array::uniform3(-1e6..1e6f64),
        1 => proptest::array::uniform3(-1e12..1e12f64),
        1 => proptest::array::uniform3(-1e60..1e60f64),
    ];
    let width = prop_oneof![
        1 => Just(0.0),
        1 => (-15i32..-3).prop_map(|e| 10f64.powi(e)),
        4 => 1e-3..1e2f64,
        1 => 1e2..1e6f64,
    ];
    (centre, proptest::array::uniform3(width)).prop_map(|(c, w)| {
        IntervalBox::from_bounds(&[0, 1, 2].map(|k| (c[k] - w[k] / 2.0, c[k] + w[k] / 2.0)))
            .unwrap()
    })
}

/// Sample points: the corners and random points of the box.
fn samples(b: &IntervalBox, rng: &mut Rng, n: usize) -> Vec<[f64; 3]> {
    let e = b.edges();
    let mut v: Vec<[f64; 3]> = (0..8)
        .map(|m| {
            [0, 1, 2].map(|k| {
                if m >> k & 1 == 0 {
                    e[k].inf()
                } else {
                    e[k].sup()
                }
            })
        })
        .collect();
    for _ in 0..n {
        v.push([0, 1, 2].map(|k| {
            (e[k].inf() + rng.unit() * (e[k].sup() - e[k].inf())).clamp(e[k].inf(), e[k].sup())
        }));
    }
    v
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// det J at `p` in f64 (LU), with a bound of its error: each entry of row i is off by at most
/// `e_i` (the f64 rotation, the sums `p + Q b − a`, the cross product), and a perturbation of
/// one row changes det J by at most its norm times the other rows' norms (Hadamard).
fn det_f64(robot: &Robot, q: &M3<f64>, p: [f64; 3]) -> (f64, f64) {
    let j = jacobian(robot, q, p);
    let d = det6_lu(&j);
    let np = norm(&p);
    let rows: Vec<(f64, f64)> = (0..6)
        .map(|i| {
            let l = &robot.legs[i];
            let nb = norm(&l.platform);
            let scale = (np + nb + norm(&l.base)) * (1.0 + nb);
            (norm(&j[i]) + 1e-12 * scale, 1e-12 * scale)
        })
        .collect();
    let mut err = 0.0;
    for i in 0..6 {
        err += rows[i].1
            * (0..6)
                .filter(|&k| k != i)
                .map(|k| rows[k].0)
                .product::<f64>();
    }
    // LU itself: backward error of a few ulps of the rows' scale.
    let all: f64 = rows.iter().map(|r| r.0).product();
    (d, err + 1e-12 * all)
}

/// A robot, Euler angles, a box and a sampling seed.
fn arb_box_case() -> impl Strategy<Value = (Robot, (f64, f64, f64), IntervalBox, u64)> {
    (arb_robot(), arb_orientation(), arb_box3(), any::<u64>())
}

/// The certified orientation and the f64 rotation of the same angles.
fn orientation_pair((phi, theta, psi): (f64, f64, f64)) -> (Orientation, M3<f64>) {
    (
        Orientation::from_euler_deg(phi, theta, psi).unwrap(),
        euler_f64(phi, theta, psi),
    )
}

fn contains_sample(e: Interval, d: f64, err: f64) -> bool {
    !(d.is_finite() && err.is_finite()) || (e.inf() - err <= d && d <= e.sup() + err)
}

proptest! {
    #![proptest_config(fuzz_config(2))]

    #[test]
    fn det_enclosures_contain_sampled_det(
        (robot, angles, b, seed) in arb_box_case(),
    ) {
        let (o, q) = orientation_pair(angles);
        let cubic = DetCubic::new(&robot, &o);
        let encl = [
            ("bernstein_range", cubic.bernstein_range(&b)),
            ("bernstein_interval", cubic.enclose_bernstein_interval(&b)),
            ("centered", cubic.enclose_centered(&b)),
            ("natural", cubic.enclose_natural(&b)),
            ("paper", enclose_paper(&robot, &o.q, &b)),
        ];
        for (name, e) in &encl {
            prop_assert!(!e.is_empty(), "{}: empty enclosure on {}", name, b);
        }
        let mut rng = Rng::new(seed);
        for p in samples(&b, &mut rng, 8) {
            let (d, err) = det_f64(&robot, &q, p);
            for (name, e) in &encl {
                prop_assert!(contains_sample(*e, d, err),
                    "{}: det J({:?}) = {} ± {} not in {:?} over {}", name, p, d, err, e, b);
            }
        }
    }

    #[test]
    fn workspace_verdicts_agree_with_sampled_leg_lengths(
        (robot, angles, b, seed) in arb_box_case(),
    ) {
        let (o, q) = orientation_pair(angles);
        let ws = Workspace::new(&robot, &o);
        // Per leg: how far p is inside its stroke (> 0 inside), with a rounding slack.
        let margins = |p: [f64; 3]| -> Vec<(f64, f64)> {
            (0..6).map(|i| {
                let l = &robot.legs[i];
                let u = [0, 1, 2].map(|r| q[r][0] * l.platform[0] + q[r][1] * l.platform[1] + q[r][2] * l.platform[2]);
                let v = [0, 1, 2].map(|k| p[k] + u[k] - l.base[k]);
                let rho = norm(&v);
                let slack = 1e-9 * (1.0 + norm(&p) + norm(&l.base) + norm(&l.platform) + l.stroke[1]);
                ((rho - l.stroke[0]).min(l.stroke[1] - rho), slack)
            }).collect()
        };
        let mut rng = Rng::new(seed);
        let verdict = ws.test(&b);
        for p in samples(&b, &mut rng, 8) {
            let m = margins(p);
            match verdict {
                Verdict::Inner => prop_assert!(m.iter().all(|&(g, s)| g >= -s),
                    "point {:?} of Inner box {} has margins {:?}", p, b, m),
                Verdict::Outer => prop_assert!(m.iter().any(|&(g, s)| g <= s),
                    "point {:?} of Outer box {} has margins {:?}", p, b, m),
                Verdict::Boundary => {}
            }
        }
        // The contractor separator: b \ x_in ⊆ W and (b \ x_out) ∩ W has no interior point.
        let sep = ws.separator(WorkspaceMethod::Contract);
        let (xin, xout) = sep.separate(&b);
        prop_assert!(xin.is_empty() || xin.subset(&b));
        prop_assert!(xout.is_empty() || xout.subset(&b));
        for piece in b.difference(&xin) {
            for p in samples(&piece, &mut rng, 4) {
                let m = margins(p);
                prop_assert!(m.iter().all(|&(g, s)| g >= -s),
                    "point {:?} of an inner piece {} of {} has margins {:?}", p, piece, b, m);
            }
        }
        for piece in b.difference(&xout) {
            for p in samples(&piece, &mut rng, 4) {
                let m = margins(p);
                prop_assert!(m.iter().any(|&(g, s)| g <= s),
                    "point {:?} of an outer piece {} of {} has margins {:?}", p, piece, b, m);
            }
        }
        // Point membership agrees with the test on the degenerate box.
        let c = [0, 1, 2].map(|k| b.get(k).mid());
        if let Some(inside) = ws.contains_point(c) {
            let m = margins(c);
            if inside {
                prop_assert!(m.iter().all(|&(g, s)| g >= -s));
            } else {
                prop_assert!(m.iter().any(|&(g, s)| g <= s));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The table4 model on hostile regions and orientations

/// A region string: near the workspace, huge, tiny, far away or degenerate-ish.
fn region_string() -> impl Strategy<Value = String> {
    let edge = prop_oneof![
        3 => (-300.0..300.0f64, 1e-3..100.0f64).prop_map(|(a, w)| (a, a + w)),
        1 => (-1e6..1e6f64, 1e-9..1e7f64).prop_map(|(a, w)| (a, a + w)),
        1 => Just((-1e300, 1e300)),
        1 => Just((-1e307, 1e307)),
        1 => (-1e3..1e3f64).prop_map(|a| (a, a.next_up())),
        1 => Just((5e-324, 1e-323)),
    ];
    let z = prop_oneof![
        3 => (400.0..600.0f64, 1e-3..100.0f64).prop_map(|(a, w)| (a, a + w)),
        1 => (-1e6..1e6f64, 1e-9..1e7f64).prop_map(|(a, w)| (a, a + w)),
        1 => Just((-1e300, 1e300)),
        1 => (400.0..600.0f64).prop_map(|a| (a, a.next_up())),
    ];
    (edge.clone(), edge, z).prop_map(|(x, y, z)| {
        format!(
            "{:?}:{:?},{:?}:{:?},{:?}:{:?}",
            x.0, x.1, y.0, y.1, z.0, z.1
        )
    })
}

proptest! {
    #![proptest_config(fuzz_config(8))]

    #[test]
    fn table4_model_on_hostile_regions_and_orientations(
        region in region_string(),
        (phi, theta, psi) in prop_oneof![3 => (-60.0..60.0f64, -60.0..60.0f64, -60.0..60.0f64), 1 => arb_orientation()],
        seed in any::<u64>(),
    ) {
        let b = parse_region(&region);
        prop_assert!(b.is_ok(), "{:?}: {:?}", region, b);
        let o = Orientation::from_euler_deg(phi, theta, psi).unwrap();
        let m = Model::new(Robot::table4(), o, b.ok());
        prop_assert!(m.is_ok(), "{:?}", m.err());
        let mut rng = Rng::new(seed);
        let r = check_model(&m.unwrap(), &mut rng);
        prop_assert!(r.is_ok(), "region {:?}, euler {},{},{}: {}", region, phi, theta, psi, r.unwrap_err());
    }
}

proptest! {
    #![proptest_config(fuzz_config(16))]

    #[test]
    fn table4_paper_msfs_on_hostile_regions(
        region in region_string(),
        (phi, theta, psi) in (-40.0..40.0f64, -40.0..40.0f64, -40.0..40.0f64),
        det in proptest::sample::select(vec![DetMethod::Bernstein, DetMethod::Centered, DetMethod::Natural, DetMethod::Paper]),
        div in 2.0..16.0f64,
    ) {
        let b = parse_region(&region).unwrap();
        let o = Orientation::from_euler_deg(phi, theta, psi).unwrap();
        let m = Model::new(Robot::table4(), o, Some(b)).unwrap();
        // Alg. A has no budget: keep eps a fraction of the region (at least 2 mm, so that
        // the region grown by the radius bound stays cheap).
        let eps = (b.max_width() / div).max(2.0);
        let opts = PaperOptions { eps, det_method: det, guess: None, threads: 1 };
        let start = Instant::now();
        match m.paper_msfs(&opts) {
            Err(ModelError::Msfs(_) | ModelError::Pave(_) | ModelError::Option(_)) => {}
            Err(e) => prop_assert!(false, "unexpected error {}", e),
            Ok(s) => {
                if let Some(r) = s.radius() {
                    prop_assert!(r.lo.is_finite() && r.lo >= 0.0 && r.hi.is_none(), "{:?}", r);
                    prop_assert!(s.center().is_some());
                }
            }
        }
        prop_assert!(start.elapsed() < HANG, "paper MSFS took {:?} on {}", start.elapsed(), region);
    }
}

/// Regression: the paper's method reported a feasible ball of radius +∞ for a region below the
/// workspace (the paving of the grown region finds no Boundary box and `alg_c` took the
/// distance to an empty set); `gough msfs --method paper --region=-10:10,-10:10,300:310`
/// printed "radius inf mm". It now reports no feasible centre.
#[test]
fn paper_msfs_outside_the_workspace_is_infeasible() {
    let b = parse_region("-10:10,-10:10,300:310").unwrap();
    let m = Model::new(Robot::table4(), Orientation::identity(), Some(b)).unwrap();
    let s = m
        .paper_msfs(&PaperOptions {
            threads: 1,
            ..PaperOptions::default()
        })
        .unwrap();
    if let Some(r) = s.radius() {
        assert!(r.lo.is_finite(), "feasible with radius {:?}", r);
    }
    assert!(
        s.radius().is_none(),
        "no point of this region is in the workspace"
    );
}

#[test]
fn degenerate_regions_are_refused_or_handled() {
    // A region given as an empty box is refused by Model::new with a typed error.
    let e = IntervalBox::empty(3);
    assert!(matches!(
        Model::new(Robot::table4(), Orientation::identity(), Some(e)),
        Err(ModelError::Option(_))
    ));
    let two = IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0)]).unwrap();
    assert!(matches!(
        Model::new(Robot::table4(), Orientation::identity(), Some(two)),
        Err(ModelError::Option(_))
    ));
    // A degenerate (point) region is a box: the analyses must return.
    let p = IntervalBox::from_bounds(&[(0.0, 0.0), (0.0, 0.0), (520.0, 520.0)]).unwrap();
    let m = Model::new(Robot::table4(), Orientation::identity(), Some(p)).unwrap();
    check_model(&m, &mut Rng::new(1)).unwrap();
}
