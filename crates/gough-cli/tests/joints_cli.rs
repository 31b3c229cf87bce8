//! Passive-joint limits through the `gough` binary: `robot check`, the refusals (exit 2), the
//! paving JSON and a view.

mod support;
use support::{code, gough, read_json, stderr, stdout};

const JOINTS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../robots/table4-joints.toml"
);
const TABLE4: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/table4.toml");

#[test]
fn robot_check_prints_the_limits() {
    let o = gough(&["robot", "check", JOINTS]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    for s in [
        "leg 1: base joint angle <= 20 deg from axis (0, 0, 1) (fixed frame)",
        "leg 6: platform joint angle <= 20 deg from axis (0, 0, 1) (moving frame)",
        "passive-joint limits / leg interference: workspace pavings (also over an orientation set), the certified MSFS (also over a set) and the orientation workspace honour them",
    ] {
        assert!(out.contains(s), "{s:?} missing from\n{out}");
    }
    assert!(!out.contains("MSFS radius bound"), "{out}");
    let out = stdout(&gough(&["robot", "check", TABLE4]));
    assert!(!out.contains("joint"), "{out}");
}

#[test]
fn bad_limits_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(JOINTS).unwrap();
    for (i, (edit, needle)) in [
        (
            text.replacen("base_max_angle = 20", "base_max_angle = 180", 1),
            "joints.base: max_angle must be in (0, 180) degrees, got 180",
        ),
        (
            text.replacen("platform_axis = [0, 0, 1]", "platform_axis = [0, 0, 0]", 1),
            "joints.platform: axis has zero length",
        ),
        (
            text.replacen(
                "stroke = [454.5, 504.5]",
                "stroke = [454.5, 504.5]\nbase_joint = { max_angle = 0 }",
                1,
            ),
            "leg 1: base_joint: max_angle must be in (0, 180) degrees, got 0",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let f = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&f, edit).unwrap();
        let o = gough(&["robot", "check", f.to_str().unwrap()]);
        assert_eq!(code(&o), 2, "{needle}");
        assert!(stderr(&o).contains(needle), "{needle}: {}", stderr(&o));
    }
}

#[test]
fn the_paper_msfs_is_refused_and_the_paving_honours_the_limits() {
    let args = ["msfs", "--quiet", "--method", "paper", "--robot", JOINTS];
    let o = gough(&args);
    assert_eq!(code(&o), 2, "{args:?}");
    assert!(
        stderr(&o).contains("passive-joint limits"),
        "{}",
        stderr(&o)
    );
    // The MSFS over a set honours them: a joint limit touches at an orientation of the set.
    let j12 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/reference/table4-joints-12.toml"
    );
    let o = gough(&[
        "msfs",
        "--quiet",
        "--robot",
        j12,
        "--euler-range=0:3,0:3,0:0",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("leg 5 base joint at (phi=0, theta=0, psi=0) deg"),
        "{out}"
    );
    // The orientation workspace honours them.
    let o = gough(&[
        "orientation",
        "--quiet",
        "--robot",
        JOINTS,
        "--at",
        "0,0,520",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let dir = tempfile::tempdir().unwrap();
    let run = |robot: &str, name: &str| {
        let out = dir.path().join(name);
        let o = gough(&[
            "workspace",
            "--quiet",
            "--robot",
            robot,
            "--eps",
            "8",
            "--region=-150:150,-150:150,400:560",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        read_json(&out)
    };
    let v = run(JOINTS, "j.json");
    let n = run(TABLE4, "n.json");
    assert_eq!(
        v["robot"]["legs"][0]["base_joint"],
        serde_json::json!({"axis": [0.0, 0.0, 1.0], "max_angle": 20.0})
    );
    assert!(n["robot"]["legs"][0].get("base_joint").is_none());
    let r: gough_robot::Robot = serde_json::from_value(v["robot"].clone()).unwrap();
    assert_eq!(
        r,
        gough_robot::Robot::from_file(std::path::Path::new(JOINTS)).unwrap()
    );
    let upper = |v: &serde_json::Value| v["volume"]["inner_plus_boundary"].as_f64().unwrap();
    assert!(
        upper(&v) < n["volume"]["inner"].as_f64().unwrap(),
        "the limits cut the workspace"
    );
    // A view draws the paving and says why there is no ball.
    let png = dir.path().join("s.png");
    let o = gough(&[
        "plot",
        "--quiet",
        "--robot",
        JOINTS,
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
}

#[test]
fn the_certified_msfs_honours_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let robot = dir.path().join("j9.toml");
    let text = std::fs::read_to_string(JOINTS).unwrap();
    std::fs::write(&robot, text.replace("max_angle = 20", "max_angle = 9")).unwrap();
    let out = dir.path().join("m.json");
    let o = gough(&[
        "msfs",
        "--quiet",
        "--robot",
        robot.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v = read_json(&out);
    let active: Vec<&str> = v["active"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert!(active.contains(&"leg 2 base joint"), "{active:?}");
    assert!(
        v["constraints"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["kind"] == "platform_joint" && c["leg"] == 3),
        "{}",
        v["constraints"]
    );
    assert!(v["radius"]["hi"].as_f64().unwrap() < 9.6);
}
