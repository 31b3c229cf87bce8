//! Regression tests: degenerate robots and orientations, budgets, hostile input. Each case
//! must end promptly with a true answer (the hang guard only catches runs that never end).

mod support;
use support::{code, gough_guarded, read_json, stdout};

/// Base joints on a circle, platform joints the same hexagon scaled by 1/2: singular at every
/// pose (similar planar hexagons).
const SIMILAR_HEXAGONS: &str = r#"
name = "similar-hexagons"
[[legs]]
base = [100.0, 0.0, 0.0]
platform = [50.0, 0.0, 0.0]
stroke = [400, 600]
[[legs]]
base = [64.27876096865394, 76.60444431189781, 0.0]
platform = [32.13938048432697, 38.302222155948904, 0.0]
stroke = [400, 600]
[[legs]]
base = [-49.99999999999998, 86.60254037844388, 0.0]
platform = [-24.99999999999999, 43.30127018922194, 0.0]
stroke = [400, 600]
[[legs]]
base = [-98.4807753012208, 17.364817766693026, 0.0]
platform = [-49.2403876506104, 8.682408883346513, 0.0]
stroke = [400, 600]
[[legs]]
base = [-50.00000000000004, -86.60254037844383, 0.0]
platform = [-25.00000000000002, -43.30127018922192, 0.0]
stroke = [400, 600]
[[legs]]
base = [34.2020143325669, -93.96926207859083, 0.0]
platform = [17.10100716628345, -46.984631039295415, 0.0]
stroke = [400, 600]
"#;

fn robot_file(dir: &tempfile::TempDir, text: &str) -> String {
    let p = dir.path().join("robot.toml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn fichter_torsion_msfs_answers_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["certified", "paper"] {
        let f = dir.path().join(format!("{method}.json"));
        let o = gough_guarded(&[
            "msfs",
            "--quiet",
            "--euler",
            "0,0,90",
            "--method",
            method,
            "-o",
            f.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{method}");
        assert!(
            stdout(&o).contains("det J vanishes identically"),
            "{}",
            stdout(&o)
        );
        let v = read_json(&f);
        assert_eq!(v["feasible"], false);
        assert!(v["center"].is_null() && v["radius"].is_null());
        assert!(v["reason"]
            .as_str()
            .unwrap()
            .contains("architecturally singular"));
    }
}

#[test]
fn fichter_torsion_singularity_is_the_whole_region() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.json");
    let o = gough_guarded(&[
        "singularity",
        "--quiet",
        "--euler",
        "0,0,90",
        "-o",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0);
    let v = read_json(&f);
    assert_eq!(v["counts"]["boundary"], 1);
    assert_eq!(v["counts"]["inner"], 0);
    assert_eq!(v["counts"]["outer"], 0);
    let b = &v["boxes"][0]["box"];
    let r = &v["region"];
    for k in 0..3 {
        assert_eq!(b[2 * k], r[k][0]);
        assert_eq!(b[2 * k + 1], r[k][1]);
    }
    assert!(v["note"].as_str().unwrap().contains("vanishes identically"));
}

#[test]
fn architecturally_singular_robot_is_recognised() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(&dir, SIMILAR_HEXAGONS);
    let o = gough_guarded(&["msfs", "--quiet", "--robot", &robot]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("no feasible centre: det J vanishes identically"));
    let o = gough_guarded(&["singularity", "--quiet", "--robot", &robot]);
    assert_eq!(code(&o), 0);
    assert!(
        stdout(&o).contains("boundary 1 pending 0"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn a_non_degenerate_torsion_is_not_flagged() {
    // sin 60° is not a float: the exact test does not apply, det J = K cos 60° (z − 60.2)³.
    let o = gough_guarded(&["msfs", "--quiet", "--euler", "0,0,60"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("radius in ["), "{}", stdout(&o));
}
