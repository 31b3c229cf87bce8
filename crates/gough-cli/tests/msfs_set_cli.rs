//! `gough msfs` over an orientation set end to end: JSON keys (`orientation_set`,
//! `constraints[].orientation`), the text summary, exit codes and det J ≡ 0 sets.

use serde_json::Value;
use std::process::Output;

mod support;
use support::{code, gough_in as gough, read_json, stderr, stdout};

/// Runs `gough msfs --quiet --output out.json ARGS` in a fresh directory.
fn msfs_json(args: &[&str]) -> (Output, Value) {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut all = vec!["msfs", "--quiet", "--output", "out.json"];
    all.extend_from_slice(args);
    let o = gough(&all, dir.path());
    let j = read_json(&dir.path().join("out.json"));
    (o, j)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn euler_box_json_has_the_set_and_the_active_orientations() {
    let (o, j) = msfs_json(&["--euler-range=-5:5,-5:5,-5:5"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(j["method"], "certified");
    assert_eq!(j["feasible"], true);
    assert_eq!(j["converged"], true);
    assert_eq!(j["orientation_set"]["kind"], "euler-range");
    assert_eq!(
        j["orientation_set"]["ranges"]["psi"],
        serde_json::json!([-5.0, 5.0])
    );
    let (lo, hi) = (f(&j["radius"]["lo"]), f(&j["radius"]["hi"]));
    assert!(lo <= hi && hi - lo <= 1e-6, "[{lo}, {hi}]");
    // data/reference/msfs_set.json, case euler5.
    assert!(lo - 1e-7 <= 15.208_196_299_8 && 15.208_196_299_8 <= hi + 1e-7);
    let cons = j["constraints"].as_array().expect("constraints");
    assert!(!cons.is_empty());
    assert_eq!(cons.len(), j["active"].as_array().unwrap().len());
    for c in cons {
        let e = c["orientation"]
            .as_array()
            .expect("an orientation per constraint");
        assert_eq!(e.len(), 3);
        // On this set every worst orientation is a corner.
        for v in e {
            assert!((f(v).abs() - 5.0).abs() < 1e-9, "{c}");
        }
    }
    let text = stdout(&o);
    assert!(
        text.contains("euler-range zyx (phi=-5:5, theta=-5:5, psi=-5:5) deg"),
        "{text}"
    );
    assert!(text.contains("at (phi="), "{text}");
}

#[test]
fn single_orientation_json_has_no_set_keys() {
    let (o, j) = msfs_json(&["--euler", "10,5,0"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(j.get("orientation_set").is_none());
    for c in j["constraints"].as_array().unwrap() {
        assert!(c.get("orientation").is_none(), "{c}");
    }
    // The degenerate set gives the same bracket within tol.
    let (o2, k) = msfs_json(&["--euler-range", "10:10,5:5,0:0"]);
    assert_eq!(code(&o2), 0, "{}", stderr(&o2));
    for key in ["lo", "hi"] {
        let (a, b) = (f(&j["radius"][key]), f(&k["radius"][key]));
        assert!((a - b).abs() <= 1e-6, "{key}: {a} vs {b}");
    }
    assert_eq!(k["orientation_set"]["kind"], "euler-range");
}

#[test]
fn fichter_sets_are_infeasible_with_the_orientation_named() {
    for args in [
        vec!["--euler-range=-2:2,-2:2,85:95"],
        vec!["--tilt-max", "3", "--torsion", "80:100"],
    ] {
        let (o, j) = msfs_json(&args);
        assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
        assert_eq!(j["feasible"], false);
        assert_eq!(j["converged"], true);
        let reason = j["reason"].as_str().expect("a reason");
        assert!(
            reason.contains("vanishes identically") && reason.contains("psi=90"),
            "{reason}"
        );
        assert!(stdout(&o).contains("vanishes identically"));
    }
    let (_, j) = msfs_json(&["--tilt-max", "3", "--torsion", "80:100"]);
    assert_eq!(j["orientation_set"]["kind"], "tilt-torsion");
}

#[test]
fn a_budget_gives_exit_3_and_refusals_exit_2() {
    let (o, j) = msfs_json(&["--tilt-max", "3", "--torsion", "20:30", "--max-boxes", "20"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert_eq!(j["converged"], false);
    assert_eq!(j["orientation_set"]["kind"], "tilt-torsion");
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (
            vec!["msfs", "--euler-range=-1:1,0:0,0:0", "--method", "paper"],
            "orientation set",
        ),
        (
            vec![
                "msfs",
                "--euler-range=-1:1,0:0,0:0",
                "--checkpoint",
                "ck.json",
            ],
            "orientation set",
        ),
    ] {
        let o = gough(&args, dir.path());
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn ball_in_region_over_a_set() {
    let (o, j) = msfs_json(&[
        "--euler-range=-2:2,-2:2,-2:2",
        "--region=-50:50,-50:50,525:535",
        "--ball-in-region",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(j["ball_in_region"], true);
    let (lo, hi) = (f(&j["radius"]["lo"]), f(&j["radius"]["hi"]));
    // The region is 10 mm high: the ball is at most 5 mm.
    assert!(
        lo <= hi && hi <= 5.0 + 1e-9 && hi - lo <= 1e-6,
        "[{lo}, {hi}]"
    );
    let cons = j["constraints"].as_array().unwrap();
    assert!(cons
        .iter()
        .any(|c| c["kind"] == "region" && c.get("orientation").is_none()));
}
