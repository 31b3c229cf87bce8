//! Pavings and the certified MSFS across MPI ranks
//! (`cargo test --release -p gough-cli --features mpi --test mpi`): with 2 and 3 ranks the
//! output files are those of the single-process run, byte for byte except the timing field; a
//! rank that dies leaves no output file and a non-zero exit.
//! Needs `mpirun` (Open MPI or MPICH) on the PATH.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GOUGH: &str = env!("CARGO_BIN_EXE_gough");

/// Open MPI's mpirun needs flags to run as root and to start more ranks than cores.
fn open_mpi() -> bool {
    Command::new("mpirun")
        .arg("--version")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("Open MPI"))
        .expect("mpirun is on the PATH")
}

/// `mpirun -n ranks gough args...` (`ranks` 0: gough without mpirun), with `env` set.
fn run(ranks: usize, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = if ranks == 0 {
        Command::new(GOUGH)
    } else {
        let mut c = Command::new("mpirun");
        if open_mpi() {
            c.args([
                "--allow-run-as-root",
                "--oversubscribe",
                "--bind-to",
                "none",
            ]);
        }
        c.args(["-n", &ranks.to_string(), GOUGH]);
        c
    };
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.stdin(std::process::Stdio::null());
    c.output().expect("runs")
}

/// The file with the value of `"elapsed_s"` (the one timing field) blanked.
fn without_timing(p: &Path) -> Vec<u8> {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let key = "\"elapsed_s\":";
    let at = text.rfind(key).expect("a summary with elapsed_s") + key.len();
    let end = at + text[at..].find([',', '}']).expect("the value ends");
    format!("{}0{}", &text[..at], &text[end..]).into_bytes()
}

/// Runs `args` (with `-o FILE`) without MPI and with 2 and 3 ranks: same exit code, same file
/// but for the timing field, one summary line (rank 0's).
fn same_output(args: &[&str], code: i32) {
    same_output_on(&[0, 2, 3], args, code);
}

/// [`same_output`] for these numbers of ranks (the first one is the reference).
fn same_output_on(rank_counts: &[usize], args: &[&str], code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let file = |n: usize| -> PathBuf { dir.path().join(format!("out{n}.json")) };
    let mut outputs = Vec::new();
    for &ranks in rank_counts {
        let f = file(ranks);
        let mut a: Vec<&str> = args.to_vec();
        let fs = f.to_str().unwrap().to_string();
        a.extend(["--quiet", "--threads", "2", "-o", &fs]);
        let o = run(ranks, &a, &[]);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{ranks} ranks: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        assert_eq!(out.lines().count(), 1, "{ranks} ranks: {out}");
        outputs.push((out, without_timing(&f)));
    }
    let (line0, file0) = &outputs[0];
    assert!(file0.len() > 1000);
    for (ranks, (line, f)) in rank_counts[1..].iter().zip(&outputs[1..]) {
        assert!(f == file0, "{ranks} ranks: the output file differs");
        // The summary line too, but for its time.
        let cut = |s: &str| {
            s.trim_end()
                .split(" | ")
                .filter(|p| {
                    p.strip_suffix(" s")
                        .is_none_or(|t| t.parse::<f64>().is_err())
                })
                .collect::<Vec<_>>()
                .join(" | ")
        };
        assert_eq!(cut(line), cut(line0), "{ranks} ranks");
    }
}

const REGION: &str = "--region=-150:150,-150:150,400:560";

#[test]
fn workspace_bfs_is_the_single_process_paving() {
    // One rank under mpirun is the plain run too.
    same_output_on(&[0, 1, 2, 3], &["workspace", REGION, "--eps", "4"], 0);
}

#[test]
fn workspace_dfs_with_a_box_budget_is_the_single_process_paving() {
    same_output(
        &[
            "workspace",
            REGION,
            "--eps",
            "2",
            "--order",
            "dfs",
            "--max-boxes",
            "30000",
            "--include-outer",
        ],
        3,
    );
}

#[test]
fn singularity_is_the_single_process_paving() {
    // The default region: det J > 0 and boxes where it may vanish.
    same_output(&["singularity", "--eps", "8"], 0);
}

#[test]
fn workspace_over_an_orientation_set_is_the_single_process_paving() {
    same_output(
        &[
            "workspace",
            "--euler-range=-2:2,-2:2,0:0",
            "--region=-60:60,-60:60,440:520",
            "--eps",
            "6",
        ],
        0,
    );
}

/// `GOUGH_MPI_TRACE`: one line per slice, every separated box in one slice, the workers'
/// slices with their bytes.
#[test]
fn the_trace_counts_every_box() {
    let dir = tempfile::tempdir().unwrap();
    let (f, trace) = (dir.path().join("out.json"), dir.path().join("trace.csv"));
    let o = run(
        3,
        &[
            "workspace",
            REGION,
            "--eps",
            "4",
            "--quiet",
            "-o",
            f.to_str().unwrap(),
        ],
        &[("GOUGH_MPI_TRACE", trace.to_str().unwrap())],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let paving: serde_json::Value = serde_json::from_slice(&std::fs::read(&f).unwrap()).unwrap();
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "chunk,slice,rank,boxes,seconds,bytes_sent,bytes_received,compute_seconds,t_sent,\
             encode_seconds,decode_seconds,merge_seconds"
        )
    );
    let (mut boxes, mut remote) = (0u64, 0);
    // Each chunk's merge time, the same on all its lines.
    let mut merges: std::collections::BTreeMap<u64, String> = Default::default();
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        assert_eq!(v.len(), 12, "{l}");
        let merge = merges
            .entry(v[0].parse().unwrap())
            .or_insert_with(|| v[11].to_string());
        assert_eq!(*merge, v[11], "{l}");
        boxes += v[3].parse::<u64>().unwrap();
        let (round_trip, compute) = (v[4].parse::<f64>().unwrap(), v[7].parse::<f64>().unwrap());
        assert!(
            v[7..].iter().all(|t| t.parse::<f64>().unwrap() >= 0.0),
            "{l}"
        );
        if v[2] != "0" {
            remote += 1;
            assert!(v[5].parse::<u64>().unwrap() > 0 && v[6].parse::<u64>().unwrap() > 0);
            // The worker's separation is part of the round trip.
            assert!(compute <= round_trip, "{l}");
        }
    }
    assert_eq!(boxes, paving["processed"].as_u64().unwrap());
    assert!(remote > 0);
    // Every chunk was merged, in the order of the chunks.
    assert_eq!(
        merges.keys().copied().collect::<Vec<_>>(),
        (0..merges.len() as u64).collect::<Vec<_>>()
    );
    assert!(merges.len() > 2, "{} chunks", merges.len());
}

/// A worker rank that dies in the middle of a run: the job fails, no output file appears.
/// `args` on 2 ranks, rank 1 set to die after 3 slices or exchanges: the job fails, no output
/// file appears, and nothing that reads as a result (`summary`) is printed.
fn a_dead_rank_leaves_no_file(args: &[&str], summary: &str) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("out.json");
    let mut a = args.to_vec();
    a.extend(["--quiet", "-o", f.to_str().unwrap()]);
    let o = run(2, &a, &[("GOUGH_MPI_TEST_DIE_AFTER", "3")]);
    assert!(!o.status.success(), "{:?}", o.status);
    assert!(!f.exists());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains(summary), "{out}");
}

#[test]
fn a_dead_rank_leaves_no_output_file() {
    a_dead_rank_leaves_no_file(&["workspace", REGION, "--eps", "2"], "volume in");
}

#[test]
fn msfs_is_the_single_process_search() {
    // At one orientation (the singular-set cover, then the search), over a set, and for a
    // family of robots over a tilt set.
    same_output(&["msfs"], 0);
    same_output(&["msfs", "--euler-range=-2:2,-2:2,-2:2"], 0);
    same_output_on(
        &[0, 2],
        &[
            "msfs",
            "--robot",
            "../../robots/table4-tolerances.toml",
            "--tilt-max",
            "2",
        ],
        0,
    );
}

#[test]
fn msfs_with_a_box_budget_is_the_single_process_search() {
    same_output(&["msfs", "--euler", "25,35,0", "--max-boxes", "300"], 3);
}

/// `v` without its timing and file-name fields, at any depth.
fn strip(v: serde_json::Value) -> serde_json::Value {
    match v {
        serde_json::Value::Object(m) => m
            .into_iter()
            .filter(|(k, _)| k != "elapsed_s" && k != "robot_file")
            .map(|(k, v)| (k, strip(v)))
            .collect(),
        serde_json::Value::Array(a) => a.into_iter().map(strip).collect(),
        v => v,
    }
}

/// `design ARGS` without MPI and on 2 ranks: the same exit code, JSON (but for its times and
/// file names) and, for `optimize`, robot file.
fn same_design(args: &[&str], ranks: usize) {
    same_design_code(args, ranks, 0);
}

/// [`same_design`] with the exit code `code`.
fn same_design_code(args: &[&str], ranks: usize, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for n in [0, ranks] {
        let f = dir.path().join(format!("out{n}.json"));
        let mut a: Vec<&str> = vec!["design"];
        a.extend(args);
        let fs = f.to_str().unwrap().to_string();
        a.extend(["--quiet", "-o", &fs]);
        let o = run(n, &a, &[]);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{n} ranks: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let robot = std::fs::read_to_string(f.with_extension("robot.toml")).ok();
        outs.push((strip(json), robot));
    }
    assert!(outs[0] == outs[1], "{ranks} ranks: the output differs");
}

#[test]
fn design_optimize_and_map_are_the_single_process_runs() {
    same_design(
        &[
            "optimize",
            "../../designs/semi-regular-2.toml",
            "--tol",
            "1e-2",
        ],
        2,
    );
    same_design(
        &[
            "map",
            "../../designs/semi-regular-2.toml",
            "--vary",
            "base_radius,platform_radius",
            "--steps",
            "3,2",
            "--tol",
            "1e-3",
        ],
        3,
    );
}

#[test]
fn design_volume_optimum_is_the_single_process_run() {
    // The volume objective's design boxes are shared out between the ranks.
    let dir = tempfile::tempdir().unwrap();
    let text = include_str!("../../../designs/semi-regular-2.toml")
        .replace("\"msfs\"", "\"total-workspace-volume\"")
        .replace("{ tilt_max = 10 }", "{ euler = [10, 5, 0] }\neps = 4")
        .replace(
            "[[-250, 250], [-250, 250], [300, 700]]",
            "[[-150, 150], [-150, 150], [400, 560]]",
        );
    let f = dir.path().join("volume.toml");
    std::fs::write(&f, text).unwrap();
    let fs = f.to_str().unwrap();
    same_design_code(&["optimize", fs, "--max-boxes", "12"], 2, 3);
}

/// A rank that dies in the middle of an MSFS search.
#[test]
fn a_dead_rank_leaves_no_msfs_file() {
    a_dead_rank_leaves_no_file(&["msfs", "--euler-range=-2:2,-2:2,-2:2"], "radius in");
}

/// Commands other than the pavings and the certified MSFS refuse more than one rank (exit 2),
/// and say so once.
#[test]
fn other_commands_refuse_several_ranks() {
    let o = run(
        2,
        &["design", "check", "../../designs/semi-regular.toml"],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("run across MPI ranks").count(), 1, "{err}");
    // The paper's MSFS and checkpoints need one rank.
    let o = run(2, &["msfs", "--quiet", "--method", "paper"], &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("need one rank").count(), 1, "{err}");
    // With one rank they run as without mpirun.
    let o = run(1, &["robot", "check", "../../robots/table4.toml"], &[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
