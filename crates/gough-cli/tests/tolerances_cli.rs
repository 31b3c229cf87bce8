//! Robot families (manufacturing tolerances) through the `gough` binary: `robot check`, the
//! refusals (exit 2), the paving JSON and the views.

mod support;
use support::{code, gough, read_json, stderr, stdout};

const FAMILY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../robots/table4-tolerances.toml"
);
const TABLE4: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/table4.toml");

#[test]
fn robot_check_prints_the_family() {
    let o = gough(&["robot", "check", FAMILY]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    for s in [
        "table4-tolerances",
        "(92.58±0.5, 99.64±0.5, 23.1±0.5)",
        "(-78.22±0.5, -10.52±0.5, -37.1±0.5)",
        "[454.5±0.2, 504.5±0.2]",
        "a family of robots",
    ] {
        assert!(out.contains(s), "{s:?} missing from\n{out}");
    }
    assert!(!out.contains("MSFS radius bound"), "{out}");
    // Only the values with a tolerance carry one.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("one.toml");
    let text = std::fs::read_to_string(TABLE4).unwrap().replacen(
        "92.58, 99.64",
        "[92.08, 93.08], 99.64",
        1,
    );
    std::fs::write(&f, text).unwrap();
    let o = gough(&["robot", "check", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("(92.58±0.5, 99.64, 23.1)"), "{out}");
    assert!(out.contains("(132.58, 30.36, 23.1)"), "{out}");
    // The nominal robot is not a family.
    let out = stdout(&gough(&["robot", "check", TABLE4]));
    assert!(!out.contains("family") && !out.contains('±'), "{out}");
}

#[test]
fn bad_families_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let table4 = std::fs::read_to_string(TABLE4).unwrap();
    for (i, (text, needle)) in [
        (
            table4.replacen("92.58, 99.64", "[93.08, 92.08], 99.64", 1),
            "lo > hi",
        ),
        (
            format!("{table4}\n[tolerance]\nbase = -0.5\n"),
            "tolerance.base must be a finite number >= 0",
        ),
        (
            format!("{table4}\n[tolerance]\nstroke = 30\n"),
            "the family is too wide",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let f = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&f, text).unwrap();
        for cmd in [
            &["robot", "check", f.to_str().unwrap()][..],
            &["workspace", "--quiet", "--robot", f.to_str().unwrap()],
        ] {
            let o = gough(cmd);
            assert_eq!(code(&o), 2, "{cmd:?}");
            assert!(stderr(&o).contains(needle), "{}", stderr(&o));
        }
    }
}

#[test]
fn msfs_of_a_family_is_robust_and_the_paving_file_keeps_the_family() {
    // The certified MSFS gives the robust ball; the paper's method refuses a family.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("m.json");
    let o = gough(&[
        "msfs",
        "--robot",
        FAMILY,
        "--output",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("table4-tolerances"), "{}", stdout(&o));
    let v = read_json(&json);
    assert_eq!(v["converged"], true, "{v}");
    assert_eq!(v["singular_relevant"], false, "{v}");
    // data/reference/robust_msfs.json, case a: r* in [23.6118252260, 23.6118268778].
    let (lo, hi) = (
        v["radius"]["lo"].as_f64().unwrap(),
        v["radius"]["hi"].as_f64().unwrap(),
    );
    assert!(lo <= 23.6118268778 && hi >= 23.6118252260, "[{lo}, {hi}]");
    // The family is written with its bounds (rounded outward).
    let s = &v["robot"]["legs"][0]["stroke"][0];
    assert!(
        s[0].as_f64().unwrap() <= 454.3 && s[1].as_f64().unwrap() >= 454.7,
        "{s}"
    );
    let o = gough(&["msfs", "--quiet", "--robot", FAMILY, "--method", "paper"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("tolerances are not supported by the paper's MSFS"));
    let out = dir.path().join("w.json");
    let o = gough(&[
        "workspace",
        "--quiet",
        "--robot",
        FAMILY,
        "--eps",
        "16",
        "--region=-150:150,-150:150,400:560",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v = read_json(&out);
    assert_eq!(
        v["robot"]["legs"][0]["base"],
        serde_json::json!([[92.08, 93.08], [99.14, 100.14], [22.6, 23.6]])
    );
    let r: gough_robot::Robot = serde_json::from_value(v["robot"].clone()).unwrap();
    assert_eq!(
        r,
        gough_robot::Robot::from_file(std::path::Path::new(FAMILY)).unwrap()
    );
    // A view draws the pavings and the robust ball, and says the robot is a family.
    let png = dir.path().join("s.png");
    let o = gough(&[
        "plot",
        "--quiet",
        "--robot",
        FAMILY,
        "--eps",
        "8",
        "--plane",
        "z=520",
        "--no-singularity",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(png.exists());
    assert!(stderr(&o).contains("tolerances"), "{}", stderr(&o));
}

#[test]
fn orientation_sets_of_a_family() {
    let dir = tempfile::tempdir().unwrap();
    let ws = |robot: &str, name: &str| {
        let out = dir.path().join(name);
        let o = gough(&[
            "workspace",
            "--quiet",
            "--robot",
            robot,
            "--tilt-max",
            "2",
            "--eps",
            "8",
            "--region=-100:100,-100:100,450:560",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        read_json(&out)
    };
    let (f, p) = (ws(FAMILY, "f.json"), ws(TABLE4, "p.json"));
    assert_eq!(f["mode"], "total");
    assert_eq!(f["orientation_set"]["kind"], "tilt-torsion");
    assert_eq!(f["robot"]["name"], "table4-tolerances");
    let v = |j: &serde_json::Value, k: &str| j["volume"][k].as_f64().unwrap();
    // Robust total workspace ⊆ the nominal robot's total workspace ⊆ the union over members.
    assert!(v(&f, "inner") <= v(&p, "inner_plus_boundary"), "{f} {p}");
    assert!(v(&p, "inner") <= v(&f, "inner_plus_boundary"), "{f} {p}");
    assert!(v(&f, "inner") < v(&p, "inner"), "{f} {p}");
    // The det J sign over box × set, for every member.
    let o = gough(&[
        "singularity",
        "--robot",
        FAMILY,
        "--euler-range=-1:1,-1:1,-1:1",
        "--eps",
        "16",
        "--region=-60:60,-60:60,480:540",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("det J > 0"), "{}", stdout(&o));
    // The views: an export of the set's workspace with the robust MSFS ball over the set.
    let ex = dir.path().join("ex");
    let o = gough(&[
        "export",
        "--robot",
        FAMILY,
        "--euler-range=-1:1,-1:1,-1:1",
        "--eps",
        "16",
        "--no-singularity",
        "--region=-100:100,-100:100,450:560",
        "--out-dir",
        ex.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(ex.join("workspace.vtu").exists());
    assert!(ex.join("msfs-ball.vtp").exists());
    assert!(!stderr(&o).contains("no MSFS ball"), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("total orientation workspace"),
        "{}",
        stdout(&o)
    );
    // The robust MSFS over a set: below the nominal robot's, whose ball is wider.
    let msfs = |robot: &str, name: &str| {
        let out = dir.path().join(name);
        let o = gough(&[
            "msfs",
            "--quiet",
            "--robot",
            robot,
            "--euler-range=-2:2,-2:2,0:0",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        read_json(&out)
    };
    let (f, p) = (msfs(FAMILY, "fm.json"), msfs(TABLE4, "pm.json"));
    assert_eq!(f["converged"], true);
    let r = |j: &serde_json::Value, k: &str| j["radius"][k].as_f64().unwrap();
    assert!(r(&f, "hi") < r(&p, "lo"), "{f} {p}");
    assert_eq!(f["orientation_set"]["kind"], "euler-range");
    // With joint limits too: the ball is smaller still.
    let joints = dir.path().join("joints.toml");
    let text = std::fs::read_to_string(FAMILY).unwrap();
    std::fs::write(
        &joints,
        format!("{text}\n[joints]\nbase_max_angle = 12\nplatform_max_angle = 12\n"),
    )
    .unwrap();
    let j = msfs(joints.to_str().unwrap(), "jm.json");
    assert!(r(&j, "hi") < r(&f, "lo"), "{j} {f}");
    let active = j["active"].as_array().unwrap();
    assert!(
        active.iter().any(|a| a.as_str().unwrap().contains("joint")),
        "{j}"
    );
}

#[test]
fn a_larger_proof_budget_closes_a_rotated_familys_bracket() {
    // At (20°, 20°, 0°) the family's ball proofs are slow (a member's det J comes close to
    // zero): the default budget ends the run (exit 3); `--max-proof-boxes` lets it converge,
    // inside the first bracket.
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], name: &str| {
        let json = dir.path().join(name);
        let mut args = vec![
            "msfs",
            "--quiet",
            "--robot",
            FAMILY,
            "--euler",
            "20,20,0",
            "--tol",
            "1e-2",
            "--output",
            json.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = gough(&args);
        let v = read_json(&json);
        let r = |k: &str| v["radius"][k].as_f64().unwrap();
        (
            code(&o),
            r("lo"),
            r("hi"),
            v["converged"].as_bool().unwrap(),
        )
    };
    let (c0, lo0, hi0, conv0) = run(&[], "a.json");
    assert_eq!((c0, conv0), (3, false), "[{lo0}, {hi0}]");
    let (c1, lo1, hi1, conv1) = run(&["--max-proof-boxes", "2000000"], "b.json");
    assert_eq!((c1, conv1), (0, true), "[{lo1}, {hi1}]");
    assert!(
        hi1 - lo1 <= 1e-2 && lo1 >= lo0 && hi1 <= hi0,
        "[{lo1}, {hi1}] in [{lo0}, {hi0}]"
    );
}
