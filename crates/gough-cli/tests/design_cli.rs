//! `gough design optimize | map | check`: output contracts, exit codes, the optimum's robot
//! file against `gough msfs`.

mod support;
use support::{code, gough_in, read_json, stderr, stdout};

const FAMILY: &str = r#"
name = "two radii"
family = "semi-regular"
[parameters]
base_radius = [120, 160]
base_half_angle = 17.102
platform_radius = [60, 100]
platform_half_angle = 22.34
base_z = 23.1
platform_z = -37.1
stroke = [454.5, 504.5]
[nominal]
base_radius = 136.013
platform_radius = 78.924
[objective]
maximize = "msfs"
orientation = { tilt_max = 5 }
region = [[-250, 250], [-250, 250], [300, 700]]
"#;

fn msfs_bracket(dir: &std::path::Path, robot: &str) -> (f64, f64) {
    let out = gough_in(
        &[
            "msfs",
            "--robot",
            robot,
            "--tilt-max",
            "5",
            "--region=-250:250,-250:250,300:700",
            "-q",
            "-o",
            "m.json",
        ],
        dir,
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let m = read_json(&dir.join("m.json"));
    (
        m["radius"]["lo"].as_f64().unwrap(),
        m["radius"]["hi"].as_f64().unwrap(),
    )
}

#[test]
fn optimize_writes_the_contract_keys_and_a_robot_file_msfs_agrees_with() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("d.toml"), FAMILY).unwrap();
    let out = gough_in(
        &["design", "optimize", "d.toml", "-q", "-o", "opt.json"],
        dir.path(),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stdout(&out).contains("objective in ["));
    let j = read_json(&dir.path().join("opt.json"));
    let (lo, hi) = (
        j["objective"]["lo"].as_f64().unwrap(),
        j["objective"]["hi"].as_f64().unwrap(),
    );
    assert!(j["converged"].as_bool().unwrap() && lo <= hi && hi - lo <= 1e-3 * hi);
    assert!(j["design"]["base_radius"].as_f64().is_some());
    assert!(j["design"]["platform_radius"].as_f64().is_some());
    let robot = j["robot_file"].as_str().unwrap();
    assert_eq!(robot, "opt.robot.toml");
    // The robot file is a valid robot whose certified MSFS brackets agree with [lo, hi].
    let (mlo, mhi) = msfs_bracket(dir.path(), robot);
    assert!(
        lo <= mhi && mlo <= hi,
        "[{lo}, {hi}] vs msfs [{mlo}, {mhi}]"
    );
    let check = gough_in(&["robot", "check", robot], dir.path());
    assert_eq!(code(&check), 0);
}

#[test]
fn one_design_reproduces_gough_msfs() {
    let dir = tempfile::tempdir().unwrap();
    let one = FAMILY
        .replace("[120, 160]", "136.013")
        .replace("[60, 100]", "78.924")
        .replace(
            "[nominal]\nbase_radius = 136.013\nplatform_radius = 78.924\n",
            "",
        );
    std::fs::write(dir.path().join("one.toml"), one).unwrap();
    let out = gough_in(
        &["design", "optimize", "one.toml", "-q", "-o", "one.json"],
        dir.path(),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let j = read_json(&dir.path().join("one.json"));
    let (mlo, mhi) = msfs_bracket(dir.path(), "one.robot.toml");
    assert_eq!(j["objective"]["lo"].as_f64().unwrap(), mlo);
    assert_eq!(j["objective"]["hi"].as_f64().unwrap(), mhi);
}

#[test]
fn budgets_leave_a_valid_bracket_and_exit_3() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("d.toml"), FAMILY).unwrap();
    let out = gough_in(
        &[
            "design",
            "optimize",
            "d.toml",
            "-q",
            "--max-boxes",
            "40",
            "-o",
            "b.json",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), 3, "{}", stderr(&out));
    let j = read_json(&dir.path().join("b.json"));
    assert!(!j["converged"].as_bool().unwrap());
    let (lo, hi) = (
        j["objective"]["lo"].as_f64().unwrap(),
        j["objective"]["hi"].as_f64().unwrap(),
    );
    // hi bounds the corner member (160, 60), whose objective over 5° tilts is at least its
    // 16.0295 mm over 10° (reference); the nominal member is certified at once.
    assert!(lo > 10.0 && lo <= hi && hi >= 16.0, "[{lo}, {hi}]");
    assert!(dir.path().join("b.robot.toml").exists());
}

#[test]
fn bad_design_files_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    for (text, want) in [
        (
            FAMILY.replace("semi-regular", "hexagonal"),
            "unknown family",
        ),
        (FAMILY.replace("[120, 160]", "[160, 120]"), "lo > hi"),
        (
            FAMILY.replace("base_z = 23.1", "base_z = 23.1\nbase_angle = 3"),
            "unknown parameter",
        ),
        (
            FAMILY.replace(
                "\"msfs\"",
                "\"total-workspace-volume\"\nball_in_region = true",
            ),
            "ball_in_region applies",
        ),
    ] {
        std::fs::write(dir.path().join("bad.toml"), text).unwrap();
        for cmd in [
            vec!["design", "optimize", "bad.toml", "-q"],
            vec!["design", "check", "bad.toml"],
        ] {
            let out = gough_in(&cmd, dir.path());
            assert_eq!(code(&out), 2, "{cmd:?}: {}", stderr(&out));
            assert!(stderr(&out).contains(want), "{}", stderr(&out));
        }
    }
    std::fs::write(dir.path().join("d.toml"), FAMILY).unwrap();
    let out = gough_in(
        &[
            "design",
            "map",
            "d.toml",
            "--vary",
            "base_half_angle",
            "--steps",
            "3",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), 2);
    assert!(stderr(&out).contains("fixed"), "{}", stderr(&out));
    let out = gough_in(
        &[
            "design",
            "map",
            "d.toml",
            "--vary",
            "base_radius",
            "--steps",
            "3,3",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), 2);
}

#[test]
fn map_writes_csv_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("d.toml"), FAMILY).unwrap();
    let out = gough_in(
        &[
            "design",
            "map",
            "d.toml",
            "--vary",
            "platform_radius,base_radius",
            "--steps",
            "3,2",
            "-q",
            "-o",
            "m.csv",
            "--plot",
            "m.svg",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.path().join("m.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "platform_radius,base_radius,lo,hi,converged");
    assert_eq!(lines.len(), 7);
    // Smaller platforms do better at every base radius (first parameter fastest).
    let lo = |l: &str| l.split(',').nth(2).unwrap().parse::<f64>().unwrap();
    assert!(lo(lines[1]) > lo(lines[2]) && lo(lines[2]) > lo(lines[3]));
    let svg = std::fs::read_to_string(dir.path().join("m.svg")).unwrap();
    assert!(svg.contains("grid optimum") && svg.contains("nominal design"));
    let out = gough_in(
        &[
            "design",
            "map",
            "d.toml",
            "--vary",
            "base_radius",
            "--steps",
            "3",
            "-q",
            "-o",
            "m.json",
            "--plot",
            "b.png",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let j = read_json(&dir.path().join("m.json"));
    assert_eq!(j["points"].as_array().unwrap().len(), 3);
    assert_eq!(j["best"].as_u64(), Some(2));
    assert!(dir.path().join("b.png").exists());
}
