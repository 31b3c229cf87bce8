//! Regression tests: degenerate robots and orientations, budgets, hostile input. Each case
//! must end promptly with a true answer (the hang guard only catches runs that never end).

mod support;
use support::{code, gough_guarded, gough_json, read_json, stdout};

/// An architecturally singular robot: base and platform similar planar hexagons.
fn similar_hexagons() -> String {
    repo("robots/similar-hexagons.toml")
        .to_str()
        .unwrap()
        .to_string()
}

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
    let (o, v) = gough_json(&["singularity", "--quiet", "--euler", "0,0,90"]);
    assert_eq!(code(&o), 0);
    let v = v.expect("JSON written");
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
    let robot = similar_hexagons();
    let o = gough_guarded(&["msfs", "--quiet", "--robot", &robot]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("no feasible centre: det J vanishes identically"));
    let o = gough_guarded(&["singularity", "--quiet", "--robot", &robot]);
    assert_eq!(code(&o), 0);
    assert!(
        stdout(&o).contains("may vanish 1 | pending 0"),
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

#[test]
fn a_budget_is_not_a_no() {
    let dir = tempfile::tempdir().unwrap();
    for (budget, centre_expected) in [("50", true), ("1", false)] {
        let f = dir.path().join(format!("b{budget}.json"));
        let o = gough_guarded(&[
            "msfs",
            "--quiet",
            "--max-boxes",
            budget,
            "-o",
            f.to_str().unwrap(),
        ]);
        assert_eq!(
            code(&o),
            3,
            "budget {budget}: exit 3 (finished on a budget)"
        );
        let s = stdout(&o);
        assert!(!s.contains("no feasible centre"), "{s}");
        assert!(s.contains("NOT CONVERGED"), "{s}");
        let v = read_json(&f);
        assert_eq!(v["converged"], false);
        assert_eq!(v["feasible"], centre_expected);
        let (lo, hi) = (
            v["radius"]["lo"].as_f64().unwrap(),
            v["radius"]["hi"].as_f64().unwrap(),
        );
        // The true optimum (independent reference, data/reference/msfs.json case a) lies in
        // the bracket reached so far, and hi never exceeds the half-stroke bound.
        let r = r_star("a");
        assert!(lo <= r && r <= hi && hi <= 25.0, "[{lo}, {hi}] vs {r}");
        if !centre_expected {
            assert_eq!(lo, 0.0);
        }
    }
}

#[test]
fn msfs_time_limit_gives_a_valid_bracket() {
    let (o, v) = gough_json(&[
        "msfs",
        "--quiet",
        "--euler",
        "30,-40,30",
        "--time-limit",
        "0.001",
    ]);
    assert!(matches!(code(&o), 0 | 3));
    let v = v.expect("JSON written");
    let (lo, hi) = (
        v["radius"]["lo"].as_f64().unwrap(),
        v["radius"]["hi"].as_f64().unwrap(),
    );
    let r = r_star("e");
    assert!(lo <= r && r <= hi && hi <= 25.0, "[{lo}, {hi}] vs {r}");
}

#[test]
fn an_optimum_at_the_half_stroke_bound_converges_at_once() {
    let o = gough_guarded(&[
        "msfs",
        "--quiet",
        "--robot",
        repo("robots/generic.toml").to_str().unwrap(),
        "--euler=44.362,4.567,-89.189",
    ]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(stdout(&o).contains("61.700000000] mm"), "{}", stdout(&o));
}

#[test]
fn a_robot_scaled_by_1e_minus_300_ends_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let table4 = std::fs::read_to_string(repo("robots/table4.toml")).unwrap();
    let tiny: String = table4
        .lines()
        .map(|l| match l.split_once(" = [") {
            Some((k, v)) if ["base", "platform", "stroke"].contains(&k) => {
                let nums: Vec<String> = v
                    .trim_end_matches(']')
                    .split(',')
                    .map(|x| format!("{:e}", x.trim().parse::<f64>().unwrap() * 1e-300))
                    .collect();
                format!("{k} = [{}]\n", nums.join(", "))
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let robot = robot_file(&dir, &tiny);
    let o = gough_guarded(&["msfs", "--quiet", "--robot", &robot]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(
        stdout(&o).contains("radius in [0.000000000, 0.000000000]"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn hostile_robot_files_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let table4 = std::fs::read_to_string(repo("robots/table4.toml")).unwrap();
    for (edit, needle) in [
        (
            table4.replacen("504.5]", "504.5, 9999]", 1),
            "exactly 2 numbers",
        ),
        (table4.replacen("92.58, 99.64", "1e35, 99.64", 1), "beyond"),
    ] {
        let robot = robot_file(&dir, &edit);
        for cmd in [
            &["robot", "check", &robot][..],
            &["msfs", "--quiet", "--robot", &robot],
        ] {
            let o = gough_guarded(cmd);
            assert_eq!(code(&o), 2, "{cmd:?}");
            assert!(
                support::stderr(&o).contains(needle),
                "{}",
                support::stderr(&o)
            );
        }
    }
    let big = dir.path().join("big.toml");
    std::fs::write(&big, "x".repeat(3 << 20)).unwrap();
    let o = gough_guarded(&["robot", "check", big.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(
        support::stderr(&o).len() < 300,
        "the message quotes a snippet only"
    );
}

#[test]
fn tiny_quaternions_keep_their_precision() {
    let region = "-150:150,-150:150,400:560";
    let a = stdout(&gough_guarded(&[
        "workspace",
        "--quiet",
        "--eps",
        "8",
        "--region",
        region,
        "--quaternion",
        "1e-300,0,0,0",
    ]));
    let b = stdout(&gough_guarded(&[
        "workspace",
        "--quiet",
        "--eps",
        "8",
        "--region",
        region,
    ]));
    let counts = |s: &str| {
        s.split("method")
            .nth(1)
            .unwrap()
            .split(" | ")
            .take(2)
            .collect::<Vec<_>>()
            .join(" | ")
    };
    assert_eq!(counts(&a), counts(&b), "the identity, whatever its scale");
}

#[test]
fn closed_or_full_stdout_is_not_a_panic() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    // A reader that goes away after 10 bytes.
    let mut child = Command::new(env!("CARGO_BIN_EXE_gough"))
        .args(["workspace", "--quiet", "--eps", "4", "-o", "-"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut buf = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut buf).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_gough"))
            .args(["msfs", "--quiet"])
            .stdout(full)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("cannot write to standard output") && !err.contains("panicked"));
    }
}

#[test]
fn absurd_thread_counts_are_capped() {
    let o = gough_guarded(&["workspace", "--quiet", "--eps", "8", "--threads", "10000"]);
    assert_eq!(code(&o), 0);
    assert!(
        support::stderr(&o).contains("capped"),
        "{}",
        support::stderr(&o)
    );
}

#[test]
fn figures_checks_its_input_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let o = gough_guarded(&[
        "figures",
        "--quiet",
        "--euler",
        "nan,0,0",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2);
    assert!(!out.exists(), "nothing written");
}

/// The reference optimum of a case of `data/reference/msfs.json` (independent script).
fn r_star(id: &str) -> f64 {
    let text = std::fs::read_to_string(repo("data/reference/msfs.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let case = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap();
    case["r_star"].as_f64().unwrap()
}

fn repo(p: &str) -> std::path::PathBuf {
    [env!("CARGO_MANIFEST_DIR"), "..", "..", p].iter().collect()
}

#[test]
fn a_killed_run_leaves_the_old_file() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ws.json");
    std::fs::write(&f, "old").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_gough"))
        .args([
            "workspace",
            "--quiet",
            "--eps",
            "0.2",
            "--order",
            "dfs",
            "-o",
        ])
        .arg(&f)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    child.kill().unwrap(); // SIGKILL: no clean-up runs
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
}

#[test]
fn two_runs_writing_one_file_leave_a_valid_one() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ws.json");
    let spawn = |eps: &str| {
        Command::new(env!("CARGO_BIN_EXE_gough"))
            .args(["workspace", "--quiet", "--threads", "1", "--eps", eps, "-o"])
            .arg(&f)
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn("3"), spawn("4"));
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    let v = read_json(&f);
    assert!([3.0, 4.0].contains(&v["eps"].as_f64().unwrap()));
    let n = v["boxes"].as_array().unwrap().len() as u64;
    let c = &v["counts"];
    assert_eq!(
        n,
        c["inner"].as_u64().unwrap()
            + c["boundary"].as_u64().unwrap()
            + c["pending"].as_u64().unwrap()
    );
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "no temporary file left behind");
}

#[test]
fn the_paper_method_refuses_a_guess_off_the_region_and_respects_the_bound() {
    let o = gough_guarded(&[
        "msfs",
        "--quiet",
        "--method",
        "paper",
        "--eps",
        "8",
        "--guess",
        "1000:1100,1000:1100,1000:1100",
    ]);
    assert_eq!(code(&o), 2);
    assert!(support::stderr(&o).contains("guess box does not meet the region"));
    let (o, v) = gough_json(&[
        "msfs",
        "--quiet",
        "--method",
        "paper",
        "--eps",
        "8",
        "--guess",
        "-200:-100,-200:-100,300:400",
    ]);
    assert_eq!(code(&o), 0);
    let v = v.expect("JSON written");
    assert!(v["paper_radius"].as_f64().unwrap() <= 25.0, "{v}");
}

#[test]
fn output_flags_without_output_are_not_ignored() {
    // --format without --output writes to stdout (as `--output -`).
    let o = support::gough(&["workspace", "--quiet", "--eps", "8", "--format", "csv"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).starts_with("class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi\n"));
    // --include-outer alone has nothing to apply to: a warning.
    let o = gough_guarded(&["workspace", "--quiet", "--eps", "8", "--include-outer"]);
    assert_eq!(code(&o), 0);
    assert!(support::stderr(&o).contains("only applies with --output"));
}

#[test]
fn a_memory_budget_stops_with_pending_boxes_not_an_abort() {
    let (o, v) = gough_json(&[
        "workspace",
        "--quiet",
        "--eps",
        "0.01",
        "--max-boxes",
        "200000000",
        "--max-memory",
        "60",
    ]);
    assert_eq!(code(&o), 3, "{}", support::stderr(&o));
    let v = v.expect("JSON written");
    assert_eq!(v["converged"], false);
    assert!(v["counts"]["pending"].as_u64().unwrap() > 0);
    assert!(v["note"].as_str().unwrap().contains("memory budget"));
    let (lo, hi) = (
        v["volume"]["inner"].as_f64().unwrap(),
        v["volume"]["inner_plus_boundary"].as_f64().unwrap(),
    );
    assert!(0.0 < lo && lo <= hi);
    // Views refuse what does not fit, before building it.
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("r.html");
    let o = gough_guarded(&[
        "report",
        "--quiet",
        "--eps",
        "1",
        "--max-memory",
        "100",
        "-o",
        html.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2);
    assert!(
        support::stderr(&o).contains("memory budget"),
        "{}",
        support::stderr(&o)
    );
    assert!(!html.exists());
}

#[test]
fn an_architecturally_singular_robot_at_an_interval_orientation_ends_on_its_budget() {
    let robot = similar_hexagons();
    let (o, v) = gough_json(&[
        "singularity",
        "--quiet",
        "--robot",
        &robot,
        "--euler",
        "10,5,0",
        "--max-boxes",
        "20000",
    ]);
    assert_eq!(code(&o), 3);
    let v = v.expect("JSON written");
    assert!(
        v["note"]
            .as_str()
            .unwrap()
            .contains("architecturally singular"),
        "{}",
        v["note"]
    );
    assert_eq!(v["counts"]["inner"], 0);
    assert_eq!(v["counts"]["outer"], 0);
}
