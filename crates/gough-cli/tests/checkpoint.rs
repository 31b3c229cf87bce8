//! `--checkpoint` / `--resume`: a run killed (SIGKILL) at any moment, or stopped by SIGINT, and
//! resumed gives the uninterrupted run's output; checkpoints of other runs are refused. No
//! timing assertions: the kill points are found by watching the checkpoint's `sequence`, and
//! every wait has the hang guard of the regression tests.

mod support;
use support::{code, gough_guarded, spawn_gough, stderr, wait_guarded, HANG_GUARD};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

fn spawn(args: &[String]) -> Child {
    spawn_gough(args)
}

fn finish(child: Child, args: &[String]) -> Output {
    wait_guarded(child, args)
}

fn run(args: &[String]) -> Output {
    gough_guarded(args)
}

/// The `sequence` of the checkpoint at `p` (0 when there is none yet). It is among the first
/// keys, so only the head of the file is read.
fn sequence(p: &Path) -> u64 {
    let Ok(text) = std::fs::read(p) else {
        return 0;
    };
    let head = String::from_utf8_lossy(&text[..text.len().min(256)]).into_owned();
    head.split("\"sequence\":")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0)
}

/// Starts `args` and SIGKILLs it once the checkpoint's sequence has reached `at` (or when it
/// ended by itself first, which the callers' comparisons cover too). Returns whether it was
/// killed while running.
fn kill_at(args: &[String], ck: &Path, at: u64) -> bool {
    let mut child = spawn(args);
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            let out = finish(child, args);
            assert!(code(&out) == 0, "{}", stderr(&out));
            return false;
        }
        if sequence(ck) >= at {
            child.kill().expect("SIGKILL");
            let _ = child.wait();
            return true;
        }
        assert!(start.elapsed() < HANG_GUARD, "no checkpoint {at} written");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The text of an output file with the value of `"elapsed_s"` blanked.
fn without_elapsed(p: &Path) -> String {
    let text = std::fs::read_to_string(p).expect("output file written");
    let key = "\"elapsed_s\":";
    let Some(i) = text.rfind(key).map(|i| i + key.len()) else {
        return text; // CSV
    };
    let rest = &text[i..];
    let j = rest.find([',', '}', '\n']).expect("end of the value");
    format!("{}{}", &text[..i], &rest[j..])
}

fn args(base: &[&str], extra: &[&str]) -> Vec<String> {
    base.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn path(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// Number of files in `dir` whose name starts with `.` (temporary outputs).
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .collect()
}

/// Runs `base` uninterrupted, then with checkpoints: killed after the first checkpoint,
/// resumed and killed after two more, resumed to the end; killed at once (before any
/// checkpoint) and resumed; stopped by SIGINT and resumed. Every output equals the
/// uninterrupted one but for `elapsed_s`.
fn check_kill_points(base: &[&str], has_output: bool) {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name);
    let with_out = |name: &str| -> Vec<String> {
        let mut v = args(base, &[]);
        if has_output {
            v.push("-o".into());
            v.push(path(&out(name)));
        }
        v
    };
    let reference = run(&with_out("reference.json"));
    assert!(code(&reference) == 0, "{}", stderr(&reference));
    let same = |name: &str, o: &Output| {
        if has_output {
            assert_eq!(
                without_elapsed(&out("reference.json")),
                without_elapsed(&out(name)),
                "{name} differs from the uninterrupted run's output"
            );
        }
        // The summary line, but for the time at its end.
        let cut = |s: String| s.rsplit_once(" | ").map(|(a, _)| a.to_string()).unwrap();
        assert_eq!(
            cut(support::stdout(&reference)),
            cut(support::stdout(o)),
            "{name}: summary"
        );
    };

    // Killed after the first checkpoint, then after two more, then resumed to the end.
    let ck = out("a.ck");
    let mut a = with_out("a.json");
    a.extend(args(
        &["--checkpoint", &path(&ck), "--checkpoint-every", "0.05"],
        &[],
    ));
    let mut a_resume = a.clone();
    a_resume.extend(args(&["--resume", &path(&ck)], &[]));
    assert!(kill_at(&a, &ck, 1), "killed after one checkpoint");
    let first = sequence(&ck);
    assert!(first >= 1);
    assert!(kill_at(&a_resume, &ck, first + 2), "killed after two more");
    let o = run(&a_resume);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    same("a.json", &o);
    assert!(
        !ck.exists(),
        "the checkpoint is removed when the run finishes"
    );

    // Killed at once, before any checkpoint: the resume starts over.
    let ck = out("b.ck");
    let mut b = with_out("b.json");
    b.extend(args(
        &[
            "--checkpoint",
            &path(&ck),
            "--checkpoint-every",
            "0.05",
            "--resume",
            &path(&ck),
        ],
        &[],
    ));
    let mut child = spawn(&b);
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let o = run(&b);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    if !ck.exists() {
        // (It normally does not exist: the process was killed as it started.)
    }
    same("b.json", &o);

    // SIGINT after a checkpoint: the state is saved, exit code 3, the resume command shown.
    let ck = out("c.ck");
    let mut c = with_out("c.json");
    c.extend(args(
        &["--checkpoint", &path(&ck), "--checkpoint-every", "0.05"],
        &[],
    ));
    let child = spawn(&c);
    let start = Instant::now();
    while sequence(&ck) < 1 {
        assert!(start.elapsed() < HANG_GUARD, "no checkpoint written");
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let o = finish(child, &c);
    if code(&o) == 3 {
        let err = stderr(&o);
        assert!(err.contains("interrupted"), "{err}");
        assert!(err.contains(&format!("--resume {}", path(&ck))), "{err}");
        assert!(ck.exists());
        if has_output {
            assert!(!out("c.json").exists(), "no output before the run ends");
        }
        let mut c_resume = c.clone();
        c_resume.extend(args(&["--resume", &path(&ck)], &[]));
        let o = run(&c_resume);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        same("c.json", &o);
    } else {
        // It had finished before the signal came.
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        same("c.json", &o);
    }
    assert!(!ck.exists());
    // Only the temporary output of the run killed at once may be left.
    assert!(
        temporaries(dir.path()).len() <= 1,
        "{:?}",
        temporaries(dir.path())
    );
}

#[test]
fn workspace_paving_resumes_exactly() {
    // eps 1.5, not 2: a resumed run must last for two more checkpoints after rewriting the
    // output so far (at eps 2 it ended about 20 ms after its second, a race on a loaded machine).
    check_kill_points(
        &["workspace", "--quiet", "--threads", "1", "--eps", "1.5"],
        true,
    );
}

#[test]
fn singularity_paving_resumes_exactly_dfs_csv_without_output() {
    let base = [
        "singularity",
        "--quiet",
        "--threads",
        "1",
        "--euler",
        "30,-40,30",
        "--eps",
        "4",
        "--order",
        "dfs",
        "--format",
        "csv",
        "--include-outer",
    ];
    check_kill_points(&base, true);
    check_kill_points(&base[..8], false);
}

#[test]
fn msfs_resumes_exactly() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/generic.toml");
    check_kill_points(
        &[
            "msfs",
            "--quiet",
            "--threads",
            "1",
            "--robot",
            robot,
            "--tol",
            "1e-9",
        ],
        true,
    );
}

/// Runs `args`: refused with exit code 2 and a message containing `why`.
fn refused<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S], why: &str) {
    let r = gough_guarded(args);
    assert_eq!(code(&r), 2, "{args:?}");
    assert!(stderr(&r).contains(why), "{args:?}: {}", stderr(&r));
}

#[test]
fn checkpoints_of_other_runs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ck = dir.path().join("w.ck");
    let o = dir.path().join("w.json");
    let base = [
        "workspace",
        "--quiet",
        "--threads",
        "1",
        "--eps",
        "2",
        "-o",
        o.to_str().unwrap(),
        "--checkpoint",
        ck.to_str().unwrap(),
        "--checkpoint-every",
        "0.05",
    ];
    assert!(kill_at(&args(&base, &[]), &ck, 1));
    let saved = std::fs::read(&ck).unwrap();

    let resume = args(&base, &["--resume", ck.to_str().unwrap()]);

    // Another eps: refused, naming the option.
    let mut other = resume.clone();
    other[5] = "1".into();
    refused(&other, "--eps differs");
    refused(&other, "2.0 there, 1.0 here");

    // Another command.
    let mut other = resume.clone();
    other[0] = "singularity".into();
    refused(&other, "`gough workspace`");

    // A truncated checkpoint, a file that is no checkpoint, another version.
    std::fs::write(&ck, &saved[..saved.len() / 2]).unwrap();
    refused(&resume, "corrupt or truncated");
    std::fs::write(&ck, "{\"schema\": \"something else\"}").unwrap();
    refused(&resume, "not a gough checkpoint");
    let newer = String::from_utf8_lossy(&saved).replacen("\"version\":1", "\"version\":99", 1);
    std::fs::write(&ck, newer).unwrap();
    refused(&resume, "version 99");

    // The paper's method, standard output, a zero period.
    refused(
        &[
            "msfs",
            "--quiet",
            "--method",
            "paper",
            "--checkpoint",
            "x.ck",
        ],
        "certified method only",
    );
    refused(
        &["workspace", "--quiet", "-o", "-", "--checkpoint", "x.ck"],
        "not `-`",
    );
    refused(
        &[
            "workspace",
            "--quiet",
            "--checkpoint",
            "x.ck",
            "--checkpoint-every",
            "0",
        ],
        "--checkpoint-every",
    );
}
