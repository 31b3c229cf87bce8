//! `gough msfs` end to end: JSON schema, both methods, exit codes, infeasible regions and
//! the ball-in-region mode.

use serde_json::Value;
use std::process::Output;

mod support;
use support::{code, gough_in as gough, read_json, stderr, stdout};

/// Region of the paper's case: the default x, y range at identity, centre z ∈ [510, 530].
const CASE_B: &str = "-441.92:441.92,-463.62:436.98,510:530";

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    assert_eq!(a.len(), 3, "{v}");
    [f(&a[0]), f(&a[1]), f(&a[2])]
}

/// Runs `gough msfs --quiet --output out.json ARGS` in a fresh directory.
fn msfs_json(args: &[&str]) -> (Output, Value) {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut all = vec!["msfs", "--quiet", "--output", "out.json"];
    all.extend_from_slice(args);
    let o = gough(&all, dir.path());
    assert_eq!(code(&o), 0, "gough {all:?}: {}", stderr(&o));
    let j = read_json(&dir.path().join("out.json"));
    (o, j)
}

#[test]
fn certified_default_robot_json_schema() {
    let (o, j) = msfs_json(&[]);
    assert_eq!(j["method"], "certified");
    assert_eq!(j["command"], "msfs");
    assert_eq!(j["feasible"], true);
    assert_eq!(j["converged"], true);
    let c = vec3(&j["center"]);
    let (lo, hi) = (f(&j["radius"]["lo"]), f(&j["radius"]["hi"]));
    assert!(lo <= hi && hi - lo <= 1e-6, "[{lo}, {hi}]");
    // Reference (data/reference/msfs.json, case a): r* = 24.999852981695994.
    assert!(lo <= 24.999_852_981_695_994 + 1e-7 && 24.999_852_981_695_994 - 1e-7 <= hi);
    assert!(c[0].abs() < 1e-3 && (c[1] + 0.001_544_28).abs() < 1e-3);
    assert!((c[2] - 534.851_536_106).abs() < 1e-3, "{c:?}");
    let active: Vec<&str> = j["active"]
        .as_array()
        .expect("active is an array")
        .iter()
        .map(|v| v.as_str().expect("active entries are strings"))
        .collect();
    assert_eq!(
        active,
        [
            "leg 1 at rho_min",
            "leg 2 at rho_max",
            "leg 3 at rho_max",
            "leg 4 at rho_max",
            "leg 5 at rho_max",
            "leg 6 at rho_min"
        ]
    );
    let tps = j["touching_points"].as_array().expect("touching_points");
    assert_eq!(tps.len(), active.len());
    for t in tps {
        let p = vec3(t);
        let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
        assert!(
            (d - lo).abs() < 1e-5,
            "touching point {p:?} at {d} from the centre"
        );
    }
    assert!(f(&j["elapsed_s"]) >= 0.0);
    assert_eq!(j["robot"]["name"], "table4");
    assert_eq!(j["robot"]["legs"].as_array().map(Vec::len), Some(6));
    assert_eq!(j["orientation"]["label"], "identity");
    assert!(j["orientation"]["matrix"].is_array());
    assert_eq!(j["region_is_default"], true);
    // The summary line repeats the bracket.
    let s = stdout(&o);
    assert!(
        s.contains("msfs [certified]") && s.contains("radius in ["),
        "{s}"
    );
    assert!(s.contains("leg 1 at rho_min"), "{s}");
}

#[test]
fn paper_method_reports_centre_in_workspace() {
    let (o, j) = msfs_json(&["--method", "paper", "--eps", "4"]);
    assert_eq!(j["method"], "paper");
    assert_eq!(j["center_in_workspace"], true, "{j}");
    vec3(&j["center"]);
    let r = f(&j["paper_radius"]);
    assert_eq!(f(&j["radius"]["lo"]), r);
    assert!(j["radius"]["hi"].is_null());
    // Below the certified r* of the same case (24.99985), by about one eps here.
    assert!(r > 0.0 && r <= 24.999_853_601, "{r}");
    assert!(r >= 24.999_852 - 2.0 * 4.0, "{r}");
    assert_eq!(f(&j["eps"]), 4.0);
    assert!(!j["guess_boxes"].as_array().expect("guess boxes").is_empty());
    assert!(j["boundary_boxes"].as_u64().expect("count") > 0);
    assert!(
        stdout(&o).contains("centre in workspace: true"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn bad_tolerance_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for tol in [
        ["--tol", "0"],
        ["--tol", "-1"],
        ["--tol=-1", ""],
        ["--tol", "nan"],
    ] {
        let args: Vec<&str> = ["msfs", "--quiet", "--output", "out.json"]
            .into_iter()
            .chain(tol.into_iter().filter(|s| !s.is_empty()))
            .collect();
        let o = gough(&args, dir.path());
        assert_eq!(code(&o), 2, "gough {args:?}: {}", stderr(&o));
        assert!(!stderr(&o).is_empty());
        assert!(
            !dir.path().join("out.json").exists(),
            "{args:?} wrote an output file"
        );
    }
    // With the value attached, the message is the tolerance check's own.
    let o = gough(&["msfs", "--quiet", "--tol=-1"], dir.path());
    assert!(
        stderr(&o).contains("--tol must be a positive number"),
        "{}",
        stderr(&o)
    );
    let o = gough(&["msfs", "--quiet", "--tol", "0"], dir.path());
    assert!(
        stderr(&o).contains("--tol must be a positive number"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn region_outside_workspace_is_reported_infeasible() {
    let (o, j) = msfs_json(&["--region", "-10:10,-10:10,100:110"]);
    let s = stdout(&o);
    assert!(s.contains("no feasible centre"), "{s}");
    assert_eq!(j["feasible"], false);
    assert!(j["center"].is_null());
    assert!(j["radius"].is_null());
    assert_eq!(j["active"].as_array().map(Vec::len), Some(0));
    assert_eq!(j["region_is_default"], false);
}

#[test]
fn ball_in_region_radius_is_half_the_z_extent() {
    let (_, j) = msfs_json(&["--ball-in-region", "--region", CASE_B]);
    assert_eq!(j["ball_in_region"], true);
    let (lo, hi) = (f(&j["radius"]["lo"]), f(&j["radius"]["hi"]));
    assert!(
        (lo - 10.0).abs() < 1e-6 && (hi - 10.0).abs() < 1e-6,
        "[{lo}, {hi}]"
    );
    let c = vec3(&j["center"]);
    assert!((c[2] - 520.0).abs() < 1e-5, "{c:?}");
    let active: Vec<&str> = j["active"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        active.contains(&"region z min") && active.contains(&"region z max"),
        "{active:?}"
    );
    // Without the flag the same region gives case b (r* = 20.19795456, centre on z = 530).
    let (_, j) = msfs_json(&["--region", CASE_B]);
    let (lo, hi) = (f(&j["radius"]["lo"]), f(&j["radius"]["hi"]));
    assert!(
        lo <= 20.197_954_564_2 + 1e-7 && 20.197_954_564_2 - 1e-7 <= hi,
        "[{lo}, {hi}]"
    );
}

const FLOOR_AND_FRAME: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../robots/floor-and-frame.toml"
);

/// Three legs hang from an overhead frame: the upper component is empty, and the default
/// region is a box proved to contain the whole workspace, named in the JSON and the summary.
#[test]
fn legs_pointing_downwards_fall_back_to_the_whole_workspace() {
    let (o, j) = msfs_json(&["--robot", FLOOR_AND_FRAME]);
    assert_eq!(j["feasible"], true);
    assert_eq!(j["region_is_default"], true);
    assert_eq!(j["region_default"], "whole workspace");
    let c = vec3(&j["center"]);
    assert!(c[2] > 0.0 && c[2] < 600.0, "{c:?}");
    let z = &j["region"][2];
    assert!(
        f(&z[0]) < c[2] && c[2] < f(&z[1]) && f(&z[1]) < 600.0,
        "{z}"
    );
    assert!(f(&j["radius"]["lo"]) > 10.0);
    let s = stdout(&o);
    assert!(s.contains("| default region: whole workspace |"), "{s}");
    // The paving and `robot check` say so too.
    let dir = tempfile::tempdir().unwrap();
    let w = gough(
        &[
            "workspace",
            "--quiet",
            "--robot",
            FLOOR_AND_FRAME,
            "--eps",
            "20",
        ],
        dir.path(),
    );
    assert_eq!(code(&w), 0, "{}", stderr(&w));
    assert!(
        stdout(&w).contains("mm (default: whole workspace) | eps 20 mm"),
        "{}",
        stdout(&w)
    );
    let r = gough(&["robot", "check", FLOOR_AND_FRAME], dir.path());
    assert!(
        stdout(&r).contains("(default: whole workspace)"),
        "{}",
        stdout(&r)
    );
}

/// The usual robots keep the upper component; a given region has no `region_default`.
#[test]
fn region_default_names_the_upper_component() {
    let (o, j) = msfs_json(&[]);
    assert_eq!(j["region_default"], "upper component");
    assert!(!stdout(&o).contains("default region"), "{}", stdout(&o));
    let (_, j) = msfs_json(&["--region", CASE_B]);
    assert_eq!(j["region_is_default"], false);
    assert!(j.get("region_default").is_none(), "{j}");
}
