//! The `gough` binary end to end: summaries, JSON/CSV output, exit codes and error messages.

use serde_json::Value;
use std::path::PathBuf;

mod support;
use support::{gough, gough_in, read_json, stderr, stdout};

const TABLE4: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/table4.toml");

/// Parses the run of words `inner N outer N boundary N pending N` from a summary line (the
/// set description and the budget note on the same line use some of these words too).
fn summary_counts(line: &str) -> [u64; 4] {
    let words: Vec<&str> = line.split_whitespace().collect();
    words
        .windows(8)
        .find_map(|w| {
            let names = [w[0], w[2], w[4], w[6]];
            if names != ["inner", "outer", "boundary", "pending"] {
                return None;
            }
            let n: Vec<u64> = [w[1], w[3], w[5], w[7]]
                .iter()
                .map(|v| v.parse().ok())
                .collect::<Option<_>>()?;
            Some([n[0], n[1], n[2], n[3]])
        })
        .unwrap_or_else(|| panic!("no counts in summary {line:?}"))
}

fn count(v: &Value, k: &str) -> u64 {
    v["counts"][k]
        .as_u64()
        .unwrap_or_else(|| panic!("counts.{k} missing"))
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn box_volume(b: &Value) -> f64 {
    let e: Vec<f64> = b.as_array().expect("box array").iter().map(num).collect();
    assert_eq!(e.len(), 6, "box has x_lo,x_hi,y_lo,y_hi,z_lo,z_hi");
    (e[1] - e[0]) * (e[3] - e[2]) * (e[5] - e[4])
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
}

/// `det J > 0 N | det J < 0 N | may vanish N | pending N` of a singularity summary line, as
/// `[inner, outer, boundary, pending]`.
fn singularity_counts(line: &str) -> [u64; 4] {
    let n = |key: &str| -> u64 {
        let rest = line
            .split_once(key)
            .unwrap_or_else(|| panic!("no {key:?} in {line:?}"))
            .1;
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    [
        n("det J > 0 "),
        n("det J < 0 "),
        n("may vanish "),
        n("| pending "),
    ]
}

#[test]
fn workspace_prints_a_summary() {
    let o = gough(&["workspace", "--eps", "8", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let out = stdout(&o);
    let line = out
        .lines()
        .find(|l| l.starts_with("workspace"))
        .expect("a summary line");
    let [inner, outer, boundary, pending] = summary_counts(line);
    assert!(inner > 0 && outer > 0 && boundary > 0, "{line}");
    assert_eq!(pending, 0);
    assert!(line.contains("eps 8 mm"), "{line}");
    assert!(line.contains("robot table4"), "{line}");
    assert!(line.contains("volume in ["), "{line}");
    assert!(!line.contains("NOT CONVERGED"));
}

#[test]
fn json_output_is_complete_and_consistent() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("out.json");
    let o = gough_in(
        &[
            "workspace",
            "--eps",
            "8",
            "--quiet",
            "--output",
            "out.json",
            "--format",
            "json",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let v = read_json(&file);
    for k in [
        "schema_version",
        "counts",
        "volume",
        "eps",
        "region",
        "orientation",
        "elapsed_s",
        "boxes",
        "robot",
        "method",
        "converged",
    ] {
        assert!(v.get(k).is_some(), "key {k} missing");
    }
    assert_eq!(v["schema_version"], 1);
    assert_eq!(num(&v["eps"]), 8.0);
    assert_eq!(v["method"], "contract");
    assert_eq!(v["converged"], true);
    assert!(num(&v["elapsed_s"]) >= 0.0);
    let m = v["orientation"]["matrix"]
        .as_array()
        .expect("orientation.matrix");
    assert_eq!(m.len(), 3);
    for (r, row) in m.iter().enumerate() {
        let row = row.as_array().expect("matrix row");
        assert_eq!(row.len(), 3);
        for (c, x) in row.iter().enumerate() {
            assert_eq!(num(x), if r == c { 1.0 } else { 0.0 });
        }
    }
    let region: Vec<(f64, f64)> = v["region"]
        .as_array()
        .expect("region")
        .iter()
        .map(|e| (num(&e[0]), num(&e[1])))
        .collect();
    assert_eq!(region.len(), 3);
    assert!(region.iter().all(|(lo, hi)| lo < hi));
    // The summary on stdout and the file agree.
    let line = stdout(&o);
    let [inner, outer, boundary, pending] = summary_counts(&line);
    assert_eq!(
        [inner, outer, boundary, pending],
        ["inner", "outer", "boundary", "pending"].map(|k| count(&v, k))
    );
    // Boxes: Outer ones are left out by default.
    let boxes = v["boxes"].as_array().expect("boxes array");
    assert_eq!(boxes.len() as u64, inner + boundary + pending);
    let (mut vi, mut vb) = (0.0, 0.0);
    for b in boxes {
        let class = b["class"].as_str().expect("class");
        assert!(b["depth"].as_u64().is_some(), "depth");
        let e: Vec<f64> = b["box"].as_array().unwrap().iter().map(num).collect();
        for k in 0..3 {
            assert!(e[2 * k] <= e[2 * k + 1]);
            assert!(
                e[2 * k] >= region[k].0 && e[2 * k + 1] <= region[k].1,
                "box {e:?} outside the region"
            );
        }
        let vol = box_volume(&b["box"]);
        match class {
            "inner" => vi += vol,
            "boundary" => {
                vb += vol;
                assert!((0..3).all(|k| e[2 * k + 1] - e[2 * k] <= 8.0));
            }
            other => panic!("unexpected class {other:?} in the default output"),
        }
    }
    let v_in = num(&v["volume"]["inner"]);
    let v_all = num(&v["volume"]["inner_plus_boundary"]);
    assert!(v_in > 0.0 && v_all > v_in);
    assert!(
        close(vi, v_in, 1e-9),
        "inner boxes sum to {vi}, reported {v_in}"
    );
    assert!(
        close(vi + vb, v_all, 1e-9),
        "boxes sum to {}, reported {v_all}",
        vi + vb
    );
}

#[test]
fn include_outer_tiles_the_region() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("all.json");
    let f = file.to_str().unwrap();
    let o = gough(&[
        "workspace",
        "--eps",
        "16",
        "--quiet",
        "--include-outer",
        "-o",
        f,
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let v = read_json(&file);
    let boxes = v["boxes"].as_array().unwrap();
    let total: u64 = ["inner", "outer", "boundary", "pending"]
        .iter()
        .map(|k| count(&v, k))
        .sum();
    assert_eq!(boxes.len() as u64, total);
    let outer = boxes.iter().filter(|b| b["class"] == "outer").count() as u64;
    assert_eq!(outer, count(&v, "outer"));
    // All boxes together tile the region.
    let region: Vec<f64> = v["region"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|e| [num(&e[0]), num(&e[1])])
        .collect();
    let vr = (region[1] - region[0]) * (region[3] - region[2]) * (region[5] - region[4]);
    let sum: f64 = boxes.iter().map(|b| box_volume(&b["box"])).sum();
    assert!(
        close(sum, vr, 1e-9),
        "boxes cover {sum} of the region's {vr}"
    );
}

#[test]
fn csv_output_has_a_header_and_one_row_per_box() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("out.csv");
    let f = file.to_str().unwrap();
    let o = gough(&[
        "workspace",
        "--eps",
        "8",
        "--quiet",
        "--output",
        f,
        "--format",
        "csv",
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let [inner, _, boundary, pending] = summary_counts(&stdout(&o));
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len() as u64, inner + boundary + pending);
    let mut n_inner = 0;
    for r in &rows {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f.len(), 8, "row {r:?}");
        assert!(
            ["inner", "boundary", "pending"].contains(&f[0]),
            "row {r:?}"
        );
        n_inner += u64::from(f[0] == "inner");
        f[1].parse::<u32>().expect("depth");
        let x: Vec<f64> = f[2..].iter().map(|s| s.parse().expect("number")).collect();
        assert!(x[0] <= x[1] && x[2] <= x[3] && x[4] <= x[5], "row {r:?}");
    }
    assert_eq!(n_inner, inner);
}

#[test]
fn output_dash_writes_json_to_stdout() {
    let o = gough(&["workspace", "--eps", "16", "--quiet", "--output", "-"]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("stdout is one JSON document");
    let n = v["boxes"].as_array().unwrap().len() as u64;
    assert_eq!(
        n,
        count(&v, "inner") + count(&v, "boundary") + count(&v, "pending")
    );
    // The summary line goes to stderr so that stdout stays valid JSON.
    let err = stderr(&o);
    let [inner, ..] = summary_counts(&err);
    assert_eq!(inner, count(&v, "inner"));
}

#[test]
fn box_budget_exits_3_with_pending_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("b.json");
    let f = file.to_str().unwrap();
    let o = gough(&[
        "workspace",
        "--eps",
        "8",
        "--quiet",
        "--max-boxes",
        "100",
        "-o",
        f,
    ]);
    assert_eq!(o.status.code(), Some(3), "stderr: {}", stderr(&o));
    let out = stdout(&o);
    let [_, _, _, pending] = summary_counts(&out);
    assert!(pending > 0, "{out}");
    assert!(out.contains("NOT CONVERGED"));
    let v = read_json(&file);
    assert_eq!(v["converged"], false);
    assert_eq!(count(&v, "pending"), pending);
    let np = v["boxes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["class"] == "pending")
        .count() as u64;
    assert_eq!(np, pending);
    // The bracket stays certified: its upper end counts the pending volume.
    assert!(num(&v["volume"]["inner_plus_boundary"]) > 1e6);
}

#[test]
fn threads_and_order_do_not_change_the_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| -> Value {
        let p = dir.path().join(name);
        let mut a = vec![
            "workspace",
            "--eps",
            "6",
            "--quiet",
            "-o",
            p.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        let o = gough(&a);
        assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
        read_json(&p)
    };
    let a = run("t1.json", &["--threads", "1"]);
    let b = run("t2.json", &["--threads", "2"]);
    assert!(a["boxes"].as_array().unwrap().len() > 4096);
    assert_eq!(a["boxes"], b["boxes"], "1 and 2 threads differ");
    assert_eq!(a["counts"], b["counts"]);
    let d = run("dfs.json", &["--order", "dfs"]);
    assert_eq!(d["order"], "dfs");
    assert_eq!(a["counts"], d["counts"]);
    // The split levels are recorded: 2 by default, as given otherwise; they change the boxes.
    assert_eq!(a["split_levels"], 2);
    let one = run("one.json", &["--split-levels", "1"]);
    assert_eq!(one["split_levels"], 1);
    assert_ne!(one["processed"], a["processed"]);
    let key = |v: &Value| {
        let mut k: Vec<String> = v["boxes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.to_string())
            .collect();
        k.sort();
        k
    };
    assert_eq!(key(&a), key(&d), "bfs and dfs give different box sets");
}

#[test]
fn orientations_and_methods_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("e.json");
    let f = p.to_str().unwrap();
    let o = gough(&[
        "workspace",
        "--eps",
        "16",
        "--quiet",
        "--euler",
        "10,5,0",
        "-o",
        f,
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let v = read_json(&p);
    let (a, b) = (10f64.to_radians(), 5f64.to_radians());
    let expect = [
        [b.cos(), b.sin() * a.sin(), b.sin() * a.cos()],
        [0.0, a.cos(), -a.sin()],
        [-b.sin(), b.cos() * a.sin(), b.cos() * a.cos()],
    ];
    for r in 0..3 {
        for c in 0..3 {
            let x = num(&v["orientation"]["matrix"][r][c]);
            assert!((x - expect[r][c]).abs() < 1e-12, "Q[{r}][{c}] = {x}");
        }
    }
    for args in [
        &["--rotation-matrix", "0,-1,0,1,0,0,0,0,1"][..],
        &["--quaternion", "1,0,0,0"],
        &["--method", "plain"],
        &["--robot", TABLE4, "--region", "-150:150,-150:150,400:560"],
    ] {
        let mut a = vec!["workspace", "--eps", "16", "--quiet"];
        a.extend_from_slice(args);
        let o = gough(&a);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn singularity_at_identity_is_one_layer() {
    // det J = K (z − 60.2)³: at eps 8 the edges end at 300/64 and 560/128, one layer of 64².
    let o = gough(&[
        "singularity",
        "--eps",
        "8",
        "--quiet",
        "--region",
        "-150:150,-150:150,0:560",
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let [inner, outer, boundary, pending] = singularity_counts(&stdout(&o));
    assert_eq!(boundary, 64 * 64);
    assert_eq!(pending, 0);
    assert!(inner > 0 && outer > 0);
    let o = gough(&["singularity", "--eps", "8", "--quiet", "--method", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--method"), "{}", stderr(&o));
}

#[test]
fn robot_check_prints_the_legs() {
    let o = gough(&["robot", "check", TABLE4]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("table4") && out.contains("valid"), "{out}");
    for leg in [
        "92.58, 99.64, 23.1",
        "-78.22, -10.52, -37.1",
        "[454.5, 504.5]",
    ] {
        assert!(out.contains(leg), "{leg:?} missing from\n{out}");
    }
    let rows = out
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| ["1", "2", "3", "4", "5", "6"].contains(&w))
        })
        .count();
    assert_eq!(rows, 6, "{out}");
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit code 2 and a clear message, never a panic.

/// Asserts exit code 2 and that stderr mentions every `needle` (case-insensitive).
fn assert_bad(args: &[&str], needles: &[&str]) {
    let o = gough(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "gough {args:?}: stderr {err}");
    let low = err.to_lowercase();
    assert!(
        low.contains("error"),
        "gough {args:?}: no error message: {err}"
    );
    for n in needles {
        assert!(
            low.contains(&n.to_lowercase()),
            "gough {args:?}: {n:?} not in {err}"
        );
    }
}

fn table4_text() -> String {
    std::fs::read_to_string(TABLE4).expect("robots/table4.toml")
}

struct BadRobot {
    what: &'static str,
    text: String,
    needle: &'static str,
}

fn bad_robots() -> Vec<BadRobot> {
    let t = table4_text();
    let legs: Vec<&str> = t.split("[[legs]]").collect();
    let header = legs[0];
    let leg_blocks: Vec<String> = legs[1..].iter().map(|l| format!("[[legs]]{l}")).collect();
    let five = format!("{header}{}", leg_blocks[..5].concat());
    let seven = format!(
        "{header}{}{}",
        leg_blocks.concat(),
        leg_blocks[0]
            .replace("92.58", "1.5")
            .replace("30.00", "2.5")
    );
    assert!(t.contains("base = [92.58, 99.64, 23.10]"));
    assert!(t.contains("platform = [30.00, 73.00, -37.10]"));
    assert!(t.contains("base = [132.58, 30.36, 23.10]"));
    vec![
        BadRobot {
            what: "malformed TOML",
            text: "name = \"x\"\n[[legs]\nbase = [1, 2".into(),
            needle: "toml",
        },
        BadRobot {
            what: "missing field",
            text: t.replacen("platform = [30.00, 73.00, -37.10]\n", "", 1),
            needle: "platform",
        },
        BadRobot {
            what: "5 legs",
            text: five,
            needle: "found 5",
        },
        BadRobot {
            what: "7 legs",
            text: seven,
            needle: "found 7",
        },
        BadRobot {
            what: "no legs",
            text: "name = \"x\"\nlegs = []\n".into(),
            needle: "found 0",
        },
        BadRobot {
            what: "nan",
            text: t.replacen(
                "base = [92.58, 99.64, 23.10]",
                "base = [nan, 99.64, 23.10]",
                1,
            ),
            needle: "non-finite",
        },
        BadRobot {
            what: "inf",
            text: t.replacen(
                "platform = [30.00, 73.00, -37.10]",
                "platform = [30.00, inf, -37.10]",
                1,
            ),
            needle: "non-finite",
        },
        BadRobot {
            what: "-inf stroke",
            text: t.replacen("stroke = [454.5, 504.5]", "stroke = [454.5, -inf]", 1),
            needle: "non-finite",
        },
        BadRobot {
            what: "rho_min > rho_max",
            text: t.replacen("stroke = [454.5, 504.5]", "stroke = [504.5, 454.5]", 1),
            needle: "stroke",
        },
        BadRobot {
            what: "rho_min = rho_max",
            text: t.replacen("stroke = [454.5, 504.5]", "stroke = [454.5, 454.5]", 1),
            needle: "stroke",
        },
        BadRobot {
            what: "negative stroke",
            text: t.replacen("stroke = [454.5, 504.5]", "stroke = [-10.0, 504.5]", 1),
            needle: "stroke",
        },
        BadRobot {
            what: "coincident base points",
            text: t.replacen(
                "base = [132.58, 30.36, 23.10]",
                "base = [92.58, 99.64, 23.10]",
                1,
            ),
            needle: "share",
        },
        BadRobot {
            what: "coincident platform points",
            text: t.replacen(
                "platform = [78.22, -10.52, -37.10]",
                "platform = [30.00, 73.00, -37.10]",
                1,
            ),
            needle: "share",
        },
        BadRobot {
            what: "unknown field",
            text: t.replacen("stroke = [454.5, 504.5]", "strokes = [454.5, 504.5]", 1),
            needle: "toml",
        },
        BadRobot {
            what: "string instead of number",
            text: t.replacen("stroke = [454.5, 504.5]", "stroke = [\"a\", 504.5]", 1),
            needle: "toml",
        },
        BadRobot {
            what: "two coordinates",
            text: t.replacen("base = [92.58, 99.64, 23.10]", "base = [92.58, 99.64]", 1),
            needle: "toml",
        },
        BadRobot {
            what: "empty file",
            text: String::new(),
            needle: "legs",
        },
    ]
}

#[test]
fn bad_robot_files_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (i, b) in bad_robots().iter().enumerate() {
        let p: PathBuf = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&p, &b.text).unwrap();
        let f = p.to_str().unwrap();
        for args in [
            vec!["robot", "check", f],
            vec!["workspace", "--eps", "8", "--quiet", "--robot", f],
        ] {
            let o = gough(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{}: {args:?}: {err}", b.what);
            assert!(
                err.to_lowercase().contains(b.needle),
                "{}: {:?} not in {err}",
                b.what,
                b.needle
            );
            assert!(stdout(&o).is_empty() || args[0] == "robot", "{}", b.what);
        }
    }
}

#[test]
fn bad_numbers_and_options_exit_2() {
    assert_bad(&["workspace", "--eps", "0"], &["eps"]);
    assert_bad(&["workspace", "--eps=-1"], &["eps"]);
    assert_bad(&["workspace", "--eps", "-1"], &[]);
    assert_bad(&["workspace", "--eps=nan"], &["eps"]);
    assert_bad(&["workspace", "--eps=inf"], &["eps"]);
    assert_bad(&["workspace", "--eps", "abc"], &["eps"]);
    assert_bad(&["workspace", "--eps", "1e-30"], &["too small"]);
    assert_bad(&["singularity", "--eps", "1e-30"], &["too small"]);
    assert_bad(
        &["workspace", "--split-levels", "0"],
        &["--split-levels", "1 to 4"],
    );
    assert_bad(
        &["singularity", "--split-levels", "5"],
        &["--split-levels", "1 to 4"],
    );
    assert_bad(
        &["workspace", "--region", "1:0,0:1,0:1"],
        &["region", "inverted"],
    );
    assert_bad(
        &["workspace", "--region", "0:1,0:1,1:1"],
        &["region", "inverted"],
    );
    assert_bad(&["workspace", "--region", "a:b"], &["region"]);
    assert_bad(&["workspace", "--region", "0:1,0:1"], &["region"]);
    assert_bad(&["workspace", "--region", "0:1,0:1,0:nan"], &["region"]);
    assert_bad(
        &["workspace", "--rotation-matrix", "1,0,0,0,1,0,0,0,2"],
        &["orthonormal"],
    );
    assert_bad(
        &["workspace", "--rotation-matrix", "1,0,0,0,1,0,0,0,-1"],
        &["rotation"],
    );
    assert_bad(
        &["workspace", "--rotation-matrix", "1,0,0"],
        &["rotation-matrix"],
    );
    assert_bad(&["workspace", "--euler", "1,2"], &["euler", "3"]);
    assert_bad(&["workspace", "--euler", "1,2,x"], &["euler"]);
    assert_bad(&["workspace", "--euler", "1,2,nan"], &["euler"]);
    assert_bad(
        &["workspace", "--euler", "1,2,3", "--euler-convention", "xyz"],
        &["xyz"],
    );
    assert_bad(&["workspace", "--euler-convention", "xyz"], &["xyz"]);
    assert_bad(&["workspace", "--quaternion", "0,0,0,0"], &["quaternion"]);
    assert_bad(&["workspace", "--method", "bernstein"], &["method"]);
    assert_bad(&["workspace", "--method", "nope"], &["method"]);
    assert_bad(&["workspace", "--time-limit", "0"], &["time-limit"]);
    assert_bad(&["workspace", "--format", "xml"], &["format"]);
    assert_bad(
        &["workspace", "--robot", "does/not/exist.toml"],
        &["does/not/exist.toml"],
    );
    assert_bad(
        &["robot", "check", "does/not/exist.toml"],
        &["does/not/exist.toml"],
    );
    assert_bad(&["nonsense"], &[]);
}

#[test]
fn unwritable_output_fails_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-dir").join("out.json");
    let as_dir = dir.path().to_path_buf();
    for p in [missing, as_dir] {
        let f = p.to_str().unwrap();
        let o = gough(&["workspace", "--eps", "16", "--quiet", "-o", f]);
        let err = stderr(&o);
        assert!(!o.status.success(), "writing to {f} succeeded");
        assert_ne!(o.status.code(), Some(3));
        assert!(err.contains("error") && err.contains(f), "{err}");
    }
}

#[test]
fn time_limits() {
    // A limit too large for a Duration means no limit at all (it used to panic).
    let o = gough(&[
        "workspace",
        "--eps",
        "16",
        "--quiet",
        "--time-limit",
        "1e30",
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let [.., pending] = summary_counts(&stdout(&o));
    assert_eq!(pending, 0);
    let o = gough(&["workspace", "--eps", "16", "--quiet", "--time-limit", "600"]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    assert_bad(&["workspace", "--time-limit=-1"], &["time-limit"]);
    assert_bad(&["workspace", "--time-limit=nan"], &["time-limit"]);
    assert_bad(&["workspace", "--time-limit=inf"], &["time-limit"]);
}
