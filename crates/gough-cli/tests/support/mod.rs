//! Helpers shared by the CLI tests: run the built binary, read its output.
#![allow(dead_code)]

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Runs `gough args` in `dir`; fails the test if it panicked.
pub fn gough_in(args: &[&str], dir: &Path) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_gough"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("the gough binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "gough {args:?} panicked:\n{err}"
    );
    out
}

/// Runs `gough args` in the temporary directory.
pub fn gough(args: &[&str]) -> Output {
    gough_in(args, &std::env::temp_dir())
}

pub fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code (not killed by a signal)")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

pub fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).expect("output file written");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("output is not valid JSON: {e}"))
}

/// Hang guard of the regression tests: generous, it only catches runs that never end.
pub const HANG_GUARD: std::time::Duration = std::time::Duration::from_secs(120);

/// Runs `gough args` in the temporary directory; fails the test when it has not ended within
/// [`HANG_GUARD`] (a hang, not a slow run) or when it panicked.
pub fn gough_guarded<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> Output {
    wait_guarded(spawn_gough(args), args)
}

/// Starts `gough args` in the temporary directory, output piped.
pub fn spawn_gough<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_gough"))
        .args(args)
        .current_dir(std::env::temp_dir())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the gough binary runs")
}

/// Waits for `child` (started with `args`) within [`HANG_GUARD`]; fails the test on a hang or
/// a panic.
pub fn wait_guarded<S: std::fmt::Debug>(mut child: std::process::Child, args: &[S]) -> Output {
    let start = std::time::Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > HANG_GUARD {
            let _ = child.kill();
            panic!("gough {args:?} did not end within {HANG_GUARD:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "gough {args:?} panicked:\n{err}"
    );
    out
}

/// Runs `gough args -o FILE` under the hang guard with FILE in a fresh temporary directory;
/// returns the run and the JSON it wrote (`None` when it wrote none).
pub fn gough_json(args: &[&str]) -> (Output, Option<Value>) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let f = dir.path().join("out.json");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["-o", f.to_str().expect("UTF-8 path")]);
    let o = gough_guarded(&all);
    let v = f.exists().then(|| read_json(&f));
    (o, v)
}
