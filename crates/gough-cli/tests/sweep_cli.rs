//! `gough sweep msfs` and `gough sweep workspace`: rows equal single runs, the grid syntax,
//! determinism over thread counts, plots, cases files with robots, exit codes.

use serde_json::Value;
use std::path::Path;

mod support;
use support::{code, gough_in, read_json, stderr};

/// Runs `gough ARGS` in `dir` and checks the exit code.
fn ok(args: &[&str], dir: &Path, want: i32) -> std::process::Output {
    let o = gough_in(args, dir);
    assert_eq!(code(&o), want, "gough {args:?}: {}", stderr(&o));
    o
}

fn rows(p: &Path) -> Vec<Value> {
    read_json(p).as_array().expect("an array of rows").clone()
}

/// The rows without their timings.
fn untimed(mut v: Vec<Value>) -> Vec<Value> {
    for r in &mut v {
        r.as_object_mut()
            .expect("a row is an object")
            .remove("seconds");
    }
    v
}

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(p)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn msfs_rows_equal_single_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0:10:10,0:5:5,0",
            "-o",
            "rows.json",
        ],
        d,
        0,
    );
    let rows = rows(&d.join("rows.json"));
    assert_eq!(rows.len(), 4);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["case"], i);
        let e = format!("{},{},{}", r["phi"], r["theta"], r["psi"]);
        ok(&["msfs", "-q", "--euler", &e, "--output", "one.json"], d, 0);
        let one = read_json(&d.join("one.json"));
        assert_eq!(r["feasible"], one["feasible"], "case {i}");
        assert_eq!(r["converged"], one["converged"], "case {i}");
        assert_eq!(r["lo"], one["radius"]["lo"], "case {i}");
        assert_eq!(r["hi"], one["radius"]["hi"], "case {i}");
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            assert_eq!(r[*c], one["center"][k], "case {i} {c}");
        }
        let active: Vec<&str> = one["active"]
            .as_array()
            .expect("active")
            .iter()
            .map(|v| v.as_str().expect("text"))
            .collect();
        assert_eq!(r["active"], active.join(";"), "case {i}");
        assert_eq!(r["robot"], "table4");
    }
    // The CSV rows carry the same numbers in full precision.
    ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0:10:10,0:5:5,0",
            "-o",
            "rows.csv",
        ],
        d,
        0,
    );
    let csv = std::fs::read_to_string(d.join("rows.csv")).expect("csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        &header[..13],
        [
            "case",
            "phi",
            "theta",
            "psi",
            "robot",
            "feasible",
            "lo",
            "hi",
            "converged",
            "x",
            "y",
            "z",
            "active"
        ]
    );
    for (line, r) in lines.zip(&rows) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[6].parse::<f64>().ok(), r["lo"].as_f64());
        assert_eq!(f[7].parse::<f64>().ok(), r["hi"].as_f64());
        assert_eq!(f[11].parse::<f64>().ok(), r["z"].as_f64());
    }
}

#[test]
fn workspace_rows_equal_single_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    ok(
        &[
            "sweep",
            "workspace",
            "-q",
            "--eps",
            "10",
            "--euler",
            "0,0:10:10,5",
            "-o",
            "rows.json",
        ],
        d,
        0,
    );
    let rows = rows(&d.join("rows.json"));
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let e = format!("{},{},{}", r["phi"], r["theta"], r["psi"]);
        ok(
            &[
                "workspace",
                "-q",
                "--eps",
                "10",
                "--euler",
                &e,
                "--output",
                "one.json",
            ],
            d,
            0,
        );
        let one = read_json(&d.join("one.json"));
        for c in ["inner", "outer", "boundary", "pending"] {
            assert_eq!(r[c], one["counts"][c], "{c}");
        }
        assert_eq!(r["volume_lo"], one["volume"]["inner"]);
        assert_eq!(r["volume_hi"], one["volume"]["inner_plus_boundary"]);
    }
}

#[test]
fn grid_end_included_and_bad_grids_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let angles = |grid: &str| -> Vec<[f64; 3]> {
        ok(
            &[
                "sweep",
                "workspace",
                "-q",
                "--eps",
                "40",
                "--euler",
                grid,
                "-o",
                "g.json",
            ],
            d,
            0,
        );
        rows(&d.join("g.json"))
            .iter()
            .map(|r| ["phi", "theta", "psi"].map(|k| r[k].as_f64().expect("angle is a number")))
            .collect()
    };
    assert_eq!(
        angles("0:10:5,0,0"),
        [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [10.0, 0.0, 0.0]]
    );
    // Not on the grid: the end is left out.
    assert_eq!(angles("0,0:7:5,0"), [[0.0, 0.0, 0.0], [0.0, 5.0, 0.0]]);
    // On the grid up to rounding (3 × 0.1 ≠ 0.3): the end is included, as given.
    let v = angles("0,0,0:0.3:0.1");
    assert_eq!(v.len(), 4);
    assert_eq!(v[3][2], 0.3);
    // psi varies fastest.
    assert_eq!(
        angles("0:1:1,0,2:3:1"),
        [
            [0.0, 0.0, 2.0],
            [0.0, 0.0, 3.0],
            [1.0, 0.0, 2.0],
            [1.0, 0.0, 3.0]
        ]
    );
    for (grid, msg) in [
        ("0:10:0,0,0", "step must be positive"),
        ("0:10:-5,0,0", "step must be positive"),
        ("0,10:0:1,0", "below the start"),
        ("0:10,0,0", "LO:HI:STEP"),
        ("0,0", "3 components"),
        ("x,0,0", "not a number"),
        ("0:360:0.01,0:10:1,0", "more than 100000"),
    ] {
        for cmd in ["msfs", "workspace"] {
            let o = ok(
                &["sweep", cmd, "-q", "--euler", grid, "-o", "bad.json"],
                d,
                2,
            );
            assert!(stderr(&o).contains(msg), "{grid}: {}", stderr(&o));
        }
    }
    assert!(!d.join("bad.json").exists());
    // A single run points to the sweep.
    let o = ok(&["msfs", "-q", "--euler", "0:30:5,0,0"], d, 2);
    assert!(stderr(&o).contains("gough sweep"), "{}", stderr(&o));
}

#[test]
fn rows_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    for (cmd, extra) in [("msfs", "--tol=1e-6"), ("workspace", "--eps=5")] {
        let run = |t: &str, out: &str| {
            ok(
                &[
                    "sweep",
                    cmd,
                    "-q",
                    extra,
                    "--euler",
                    "0:10:5,0:5:5,0",
                    "--threads",
                    t,
                    "-o",
                    out,
                ],
                d,
                0,
            );
            rows(&d.join(out))
        };
        let (one, two) = (run("1", "t1.json"), run("2", "t2.json"));
        assert_eq!(one.len(), 6);
        assert_eq!(untimed(one), untimed(two), "{cmd}");
    }
}

#[test]
fn plots_for_one_and_two_swept_angles_refused_for_three() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0:10:5,0,0",
            "--plot",
            "one.png",
            "-o",
            "a.csv",
        ],
        d,
        0,
    );
    let png = std::fs::read(d.join("one.png")).expect("the png is written");
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
    ok(
        &[
            "sweep",
            "workspace",
            "-q",
            "--eps",
            "20",
            "--euler",
            "0:10:5,0:10:5,0",
            "--plot",
            "two.svg",
            "-o",
            "b.csv",
        ],
        d,
        0,
    );
    let svg = std::fs::read_to_string(d.join("two.svg")).expect("the svg is written");
    assert!(svg.starts_with("<svg") && svg.contains("workspace volume"));
    ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0,0:10:5,0",
            "--plot",
            "one.svg",
            "-o",
            "c.csv",
        ],
        d,
        0,
    );
    assert!(std::fs::read_to_string(d.join("one.svg"))
        .expect("svg")
        .contains("MSFS radius"));
    let o = ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0:5:5,0:5:5,0:5:5",
            "--plot",
            "three.png",
            "-o",
            "d.csv",
        ],
        d,
        2,
    );
    assert!(stderr(&o).contains("all swept"), "{}", stderr(&o));
    assert!(!d.join("three.png").exists() && !d.join("d.csv").exists());
    let o = ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--euler",
            "0:5:5,0,0",
            "--plot",
            "x.pdf",
        ],
        d,
        2,
    );
    assert!(stderr(&o).contains(".png or .svg"), "{}", stderr(&o));
}

#[test]
fn cases_file_with_a_robot_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    std::fs::copy(repo("robots/generic.toml"), d.join("generic.toml")).expect("copy robot");
    std::fs::write(
        d.join("cases.csv"),
        "# phi, theta, psi in degrees; robot relative to this file\n\
         phi,theta,psi,robot\n\
         0,0,0,\n\
         5,0,0,generic.toml\n\
         0,5,0,generic.toml\n",
    )
    .expect("write cases");
    ok(
        &[
            "sweep",
            "workspace",
            "-q",
            "--eps",
            "20",
            "--cases",
            "cases.csv",
            "-o",
            "rows.json",
        ],
        d,
        0,
    );
    let rows = rows(&d.join("rows.json"));
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["robot"].as_str().expect("name"))
        .collect();
    assert_eq!(names, ["table4", "generic", "generic"]);
    assert_eq!(rows[1]["phi"], 5.0);
    // The generic robot's row is its single run.
    ok(
        &[
            "workspace",
            "-q",
            "--eps",
            "20",
            "--robot",
            "generic.toml",
            "--euler",
            "5,0,0",
            "--output",
            "one.json",
        ],
        d,
        0,
    );
    let one = read_json(&d.join("one.json"));
    assert_eq!(rows[1]["volume_lo"], one["volume"]["inner"]);
    assert_eq!(rows[1]["volume_hi"], one["volume"]["inner_plus_boundary"]);
    // A missing robot file, a bad number and an unknown column are refused (exit 2).
    for (text, msg) in [
        ("phi,theta,psi,robot\n0,0,0,nope.toml\n", "line 2"),
        ("phi,theta,psi\n0,x,0\n", "theta"),
        ("phi,theta,psi,zeta\n0,0,0,0\n", "unknown column"),
        ("phi,theta\n0,0\n", "no column \"psi\""),
    ] {
        std::fs::write(d.join("bad.csv"), text).expect("write");
        let o = ok(
            &[
                "sweep", "msfs", "-q", "--cases", "bad.csv", "-o", "bad.json",
            ],
            d,
            2,
        );
        assert!(stderr(&o).contains(msg), "{text:?}: {}", stderr(&o));
    }
}

#[test]
fn a_budget_reached_exits_3_with_the_rows() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    ok(
        &[
            "sweep",
            "msfs",
            "-q",
            "--max-boxes",
            "1",
            "--euler",
            "0:10:10,0,0",
            "-o",
            "rows.csv",
        ],
        d,
        3,
    );
    let csv = std::fs::read_to_string(d.join("rows.csv")).expect("rows written");
    assert_eq!(csv.lines().count(), 3);
    assert!(csv.lines().skip(1).all(|l| l.contains(",false,")));
}
