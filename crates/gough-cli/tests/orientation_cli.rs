//! `gough orientation` end to end: JSON keys, the typed result, plots, infeasible points and
//! bad input.

use gough_robot::OrientationWsReport;
use serde_json::Value;

mod support;
use support::{code, gough, read_json, stderr, stdout};

fn run_json(args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("o.json");
    let mut a = vec!["orientation", "--quiet", "-o", file.to_str().unwrap()];
    a.extend_from_slice(args);
    let o = gough(&a);
    assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
    let v = read_json(&file);
    let typed: OrientationWsReport =
        serde_json::from_value(v.clone()).expect("the file reads back as the typed result");
    assert_eq!(typed.command, "orientation");
    (v, stdout(&o))
}

#[test]
fn box_json_keys_and_text() {
    let (v, text) = run_json(&["--at", "0,0,520"]);
    for k in [
        "schema_version",
        "command",
        "robot",
        "point",
        "shape",
        "feasible",
        "alpha",
        "cap",
        "capped",
        "tol",
        "converged",
        "binding",
        "det_sign",
        "boxes",
        "elapsed_s",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    assert_eq!(v["shape"], serde_json::json!({"kind": "box", "psi": 0.0}));
    assert_eq!(v["feasible"], true);
    assert_eq!(v["capped"], false);
    assert_eq!(v["cap"], 90.0);
    let (lo, hi) = (
        v["alpha"]["lo"].as_f64().unwrap(),
        v["alpha"]["hi"].as_f64().unwrap(),
    );
    assert!(0.0 < lo && lo <= hi && hi - lo <= 1e-6);
    let b = &v["binding"];
    assert!(b["limit"]["kind"].as_str().unwrap().starts_with("rho_"));
    assert!(b["constraint"].as_str().unwrap().starts_with("leg "));
    assert_eq!(b["euler"].as_array().unwrap().len(), 3);
    assert!(b.get("tilt_torsion").is_none());
    assert!(text.starts_with("orientation robot table4 | point (0, 0, 520) mm | box"));
    assert!(text.contains("alpha in [") && text.contains("limit: leg "));
}

#[test]
fn cone_json_names_azimuth_tilt_and_torsion() {
    let (v, text) = run_json(&[
        "--at=30,-20,530",
        "--shape",
        "cone",
        "--torsion=-5:5",
        "--tol",
        "1e-4",
    ]);
    assert_eq!(v["shape"]["kind"], "cone");
    assert_eq!(v["shape"]["torsion"], serde_json::json!([-5.0, 5.0]));
    assert_eq!(v["cap"], 180.0);
    let t = &v["binding"]["tilt_torsion"];
    let tilt = t["tilt"].as_f64().unwrap();
    assert_eq!(tilt, v["alpha"]["hi"].as_f64().unwrap());
    let s = t["torsion"].as_f64().unwrap();
    assert!((-5.0..=5.0).contains(&s));
    assert!(t["azimuth"].as_f64().is_some());
    assert!(text.contains("azimuth") && text.contains("torsion -5:5"));
}

#[test]
fn capped_search_says_so() {
    let (v, text) = run_json(&["--at", "0,0,520", "--cap", "2.5"]);
    assert_eq!(v["capped"], true);
    assert_eq!(v["alpha"], serde_json::json!({"lo": 2.5, "hi": 2.5}));
    assert!(v.get("binding").is_none());
    assert!(text.contains("capped at 2.5 deg"));
}

#[test]
fn infeasible_points_are_answered_with_a_reason() {
    // Fichter's torsion singularity.
    let (v, text) = run_json(&["--at", "0,0,520", "--psi", "90"]);
    assert_eq!(v["feasible"], false);
    assert!(v.get("alpha").is_none());
    assert!(v["reason"].as_str().unwrap().contains("identically"));
    assert!(text.contains("not feasible"));
    // Outside the workspace.
    let (v, _) = run_json(&["--at", "0,0,300", "--shape", "cone"]);
    assert_eq!(v["feasible"], false);
    assert!(v["reason"]
        .as_str()
        .unwrap()
        .contains("outside the workspace"));
}

#[test]
fn plot_writes_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    for (shape, name) in [("box", "p.svg"), ("cone", "p.png"), ("cone", "c.svg")] {
        let f = dir.path().join(name);
        let o = gough(&[
            "orientation",
            "--quiet",
            "--at",
            "0,0,520",
            "--shape",
            shape,
            "--tol",
            "1e-3",
            "--plot",
            f.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let bytes = std::fs::read(&f).unwrap();
        if name.ends_with(".svg") {
            let s = String::from_utf8(bytes).unwrap();
            assert!(s.starts_with("<svg"));
            for w in ["inside", "outside", "boundary", "alpha_lo"] {
                assert!(s.contains(w), "{name}: {w}");
            }
            if shape == "cone" {
                assert!(s.contains("torsion 0 deg") && s.contains("tilt * cos(azimuth)"));
            } else {
                assert!(s.contains("phi [deg]") && s.contains("psi = 0 deg"));
            }
        } else {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
    }
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let cases: [(&[&str], &str); 9] = [
        (&["--at", "0,0,520", "--cap", "100"], "cap of alpha"),
        (&["--at", "1,2"], "--at must be three"),
        (&["--at", "1,2,x"], "not a finite number"),
        (
            &["--at", "0,0,520", "--shape", "foo"],
            "invalid value 'foo'",
        ),
        (
            &["--at", "0,0,520", "--shape", "cone", "--psi", "3"],
            "--psi applies to --shape box",
        ),
        (
            &["--at", "0,0,520", "--torsion", "0:5"],
            "--torsion applies to --shape cone",
        ),
        (
            &["--at", "0,0,520", "--tol", "0"],
            "--tol must be a positive",
        ),
        (
            &["--at", "0,0,520", "--shape", "cone", "--torsion", "5:1"],
            "inverted",
        ),
        (&["--at", "0,0,520", "--plot", "x.pdf"], ".svg or .png"),
    ];
    for (args, msg) in cases {
        let mut a = vec!["orientation"];
        a.extend_from_slice(args);
        let o = gough(&a);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(msg), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_budget_exits_3_with_the_bracket_so_far() {
    let (dir, f) = {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("b.json");
        (d, f)
    };
    let o = gough(&[
        "orientation",
        "--quiet",
        "--at",
        "0,0,520",
        "--shape",
        "cone",
        "--max-boxes",
        "10",
        "-o",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    let v = read_json(&f);
    assert_eq!(v["converged"], false);
    assert!(v["alpha"]["lo"].as_f64().unwrap() <= v["alpha"]["hi"].as_f64().unwrap());
    assert!(stdout(&o).contains("NOT CONVERGED"));
    drop(dir);
}

const REAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/table4-real.toml");
const JOINTS12: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/reference/table4-joints12.toml"
);
const LEGS59: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/reference/table4-legs59.toml"
);

#[test]
fn limits_and_tolerances_are_honoured_and_the_limit_is_named() {
    // A family with joint limits and interference: a robust bracket, held by the tolerances.
    let (v, text) = run_json(&["--robot", REAL, "--at", "0,0,520"]);
    let a = &v["alpha"];
    let (lo, hi) = (a["lo"].as_f64().unwrap(), a["hi"].as_f64().unwrap());
    assert!(v["feasible"] == true && 0.0 < lo && lo <= hi, "{v}");
    assert!(
        hi < 5.927829,
        "the robust bracket lies below the nominal robot's: {hi}"
    );
    assert_eq!(v["stalled"], true);
    let c = v["binding"]["constraint"].as_str().unwrap();
    assert!(text.contains(&format!("limit: {c}")), "{text}");
    assert!(text.contains("held by the tolerances"), "{text}");
    // Joint limits and interference as the binding constraint, named as in the MSFS.
    for (robot, at, kind, name) in [
        (JOINTS12, "0,0,520", "platform_joint", "platform joint"),
        (LEGS59, "0,0,530", "interference", "legs 2-3 interference"),
    ] {
        let (v, text) = run_json(&["--robot", robot, "--at", at]);
        assert_eq!(v["converged"], true, "{v}");
        assert_eq!(v["binding"]["limit"]["kind"], kind, "{v}");
        let c = v["binding"]["constraint"].as_str().unwrap();
        assert!(c.ends_with(name), "{c}");
        assert!(text.contains(&format!("limit: {c}")), "{text}");
    }
    // A centre pose that violates a limit is answered with the reason.
    let dir = tempfile::tempdir().unwrap();
    let thick = dir.path().join("thick.toml");
    let text = std::fs::read_to_string(LEGS59).unwrap();
    std::fs::write(
        &thick,
        text.replace("leg_diameter = 59", "leg_diameter = 64"),
    )
    .unwrap();
    let (v, text) = run_json(&["--robot", thick.to_str().unwrap(), "--at", "0,0,520"]);
    assert_eq!(v["feasible"], false);
    assert!(v.get("alpha").is_none(), "{v}");
    let why = v["reason"].as_str().unwrap();
    assert!(why.contains("legs 1-6 interference"), "{why}");
    assert!(text.contains("not feasible"), "{text}");
}
