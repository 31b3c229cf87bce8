//! `--euler-range`, `--tilt-max`, `--torsion` and `--mode` end to end.

use serde_json::Value;

mod support;
use support::{gough, read_json, stderr, stdout};

const REGION: &str = "--region=-150:150,-150:150,400:560";

fn json(args: &[&str]) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("out.json");
    let mut a = args.to_vec();
    let f = file.to_str().unwrap();
    a.extend(["--quiet", "--output", f]);
    let o = gough(&a);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    read_json(&file)
}

#[test]
fn a_degenerate_range_gives_the_euler_result() {
    let a = json(&["workspace", REGION, "--eps", "8", "--euler", "10,5,0"]);
    let b = json(&[
        "workspace",
        REGION,
        "--eps",
        "8",
        "--euler-range",
        "10:10,5:5,0:0",
    ]);
    assert_eq!(a["counts"], b["counts"]);
    assert_eq!(a["volume"], b["volume"]);
    assert_eq!(a["boxes"], b["boxes"]);
    assert_eq!(
        a["orientation"]["matrix_enclosure"],
        b["orientation"]["matrix_enclosure"]
    );
    assert!(a.get("orientation_set").is_none() && a.get("mode").is_none());
    assert_eq!(b["orientation_set"]["kind"], "euler-range");
    assert_eq!(
        b["orientation_set"]["ranges"]["phi"],
        serde_json::json!([10.0, 10.0])
    );
    assert_eq!(b["mode"], "total");
}

#[test]
fn json_and_text_name_the_set_and_the_mode() {
    let v = json(&[
        "workspace",
        REGION,
        "--eps",
        "8",
        "--euler-range=-5:5,-5:5,-5:5",
        "--mode",
        "inclusive",
    ]);
    assert_eq!(v["mode"], "inclusive");
    assert_eq!(
        v["orientation_set"]["ranges"]["psi"],
        serde_json::json!([-5.0, 5.0])
    );
    assert!(v["orientation"]["label"]
        .as_str()
        .unwrap()
        .starts_with("euler-range"));
    let t = json(&[
        "workspace",
        REGION,
        "--eps",
        "8",
        "--tilt-max",
        "5",
        "--torsion",
        "20:30",
    ]);
    assert_eq!(t["orientation_set"]["kind"], "tilt-torsion");
    assert_eq!(
        t["orientation_set"]["ranges"]["tilt"],
        serde_json::json!([0.0, 5.0])
    );
    assert_eq!(
        t["orientation_set"]["ranges"]["torsion"],
        serde_json::json!([20.0, 30.0])
    );
    assert_eq!(t["mode"], "total");
    let o = gough(&[
        "workspace",
        REGION,
        "--eps",
        "8",
        "--quiet",
        "--tilt-max",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let line = stdout(&o);
    assert!(
        line.contains("tilt-torsion (tilt=0:3, torsion=0:0) deg | mode total"),
        "{line}"
    );
    // Total ⊆ inclusive, in the brackets.
    let tot = json(&[
        "workspace",
        REGION,
        "--eps",
        "8",
        "--euler-range=-5:5,-5:5,-5:5",
    ]);
    assert!(
        tot["volume"]["inner"].as_f64().unwrap()
            <= v["volume"]["inner_plus_boundary"].as_f64().unwrap()
    );
    // The singularity paving over a set names the set, without a mode.
    let s = json(&[
        "singularity",
        "--eps",
        "64",
        "--euler-range=-0.01:0.01,0:0,0:0",
    ]);
    assert_eq!(s["orientation_set"]["kind"], "euler-range");
    assert!(s.get("mode").is_none());
}

#[test]
fn refused_sets_exit_2_with_a_clear_message() {
    for (args, needle) in [
        (
            vec!["workspace", "--euler-range", "5:-5,0:0,0:0"],
            "inverted",
        ),
        (
            vec!["workspace", "--euler-range", "0:0,0:nan,0:0"],
            "finite",
        ),
        (
            vec!["workspace", "--euler-range", "0:0,0:0,0:inf"],
            "finite",
        ),
        (
            vec!["workspace", "--euler-range=-180:181,0:0,0:0"],
            "wider than 360",
        ),
        (vec!["workspace", "--euler-range", "0:0,0:0"], "ranges"),
        (vec!["workspace", "--euler-range", "1,2,3"], "LO:HI"),
        (vec!["workspace", "--tilt-max=-1"], "tilt"),
        (vec!["workspace", "--tilt-max", "200"], "tilt"),
        (
            vec!["workspace", "--tilt-max", "5", "--torsion", "30:20"],
            "inverted",
        ),
        (
            vec!["workspace", "--mode", "inclusive"],
            "--euler-range or --tilt-max",
        ),
        (
            vec![
                "singularity",
                "--euler-range",
                "0:1,0:0,0:0",
                "--mode",
                "total",
            ],
            "applies to `gough workspace`",
        ),
        (
            vec![
                "workspace",
                "--euler-range",
                "0:1,0:0,0:0",
                "--method",
                "plain",
            ],
            "contract",
        ),
        (
            vec![
                "singularity",
                "--euler-range",
                "0:1,0:0,0:0",
                "--method",
                "paper",
            ],
            "cubic",
        ),
        (
            vec!["msfs", "--euler-range", "0:1,0:0,0:0", "--method", "paper"],
            "orientation set",
        ),
        (
            vec![
                "workspace",
                "--euler-range",
                "0:1,0:0,0:0",
                "--euler",
                "1,2,3",
            ],
            "cannot be used",
        ),
        (vec!["workspace", "--torsion", "0:1"], "--tilt-max"),
    ] {
        let o = gough(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
}
