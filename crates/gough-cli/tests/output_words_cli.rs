//! The words of the text and JSON outputs: `gough singularity` in its own terms, `--format`
//! without `--output`, help texts of one command only, rounded numbers in `gough robot check`.

mod support;
use support::{code, gough, stderr, stdout};

#[test]
fn singularity_speaks_of_det_j() {
    let o = gough(&["singularity", "--eps", "20", "--quiet"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let line = stdout(&o);
    assert!(line.starts_with("singularity robot table4 |"), "{line}");
    assert_eq!(line.matches("singularity").count(), 1, "{line}");
    for w in [
        "det J > 0 ",
        "| det J < 0 ",
        "| may vanish ",
        "| pending 0",
        "volume of {det J > 0} in [",
    ] {
        assert!(line.contains(w), "{w:?} in {line}");
    }
    assert!(!line.contains("inner") && !line.contains("outer"), "{line}");

    let o = gough(&["singularity", "--eps", "20", "--quiet", "-o", "-"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (c, n) = (&v["counts"], &v["counts_named"]);
    for (old, new) in [
        ("inner", "det_j_positive"),
        ("outer", "det_j_negative"),
        ("boundary", "may_vanish"),
        ("pending", "pending"),
    ] {
        assert!(c[old].is_u64(), "counts.{old} is kept");
        assert_eq!(c[old], n[new], "{old} / {new}");
    }
    assert!(n["det_j_positive"].as_u64().unwrap() > 0);
    let vol = &v["volume_named"]["det_j_positive"];
    assert_eq!(vol[0], v["volume"]["inner"]);
    assert_eq!(vol[1], v["volume"]["inner_plus_boundary"]);

    // The workspace keeps its words, and names itself once.
    let o = gough(&["workspace", "--eps", "20", "--quiet"]);
    let line = stdout(&o);
    assert!(line.starts_with("workspace robot table4 |"), "{line}");
    assert!(
        line.contains(" inner ") && !line.contains("[workspace]"),
        "{line}"
    );
    let o = gough(&["workspace", "--eps", "20", "--quiet", "-o", "-"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("counts_named").is_none() && v["counts"]["inner"].is_u64());
}

#[test]
fn format_without_output_writes_to_stdout() {
    let o = gough(&["workspace", "--eps", "20", "--quiet", "--format", "csv"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi")
    );
    assert!(lines.count() > 10);
    // The summary goes to stderr, as with `--output -`.
    assert!(
        stderr(&o).contains("workspace robot table4"),
        "{}",
        stderr(&o)
    );
    let o = gough(&["singularity", "--eps", "20", "--quiet", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["boxes"].as_array().is_some_and(|b| !b.is_empty()));
    // Standard output cannot be resumed: with --checkpoint that is refused, not ignored.
    let dir = tempfile::tempdir().unwrap();
    let ck = dir.path().join("a.ck");
    let o = gough(&[
        "workspace",
        "--eps",
        "20",
        "--quiet",
        "--format",
        "csv",
        "--checkpoint",
        ck.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--format without --output"),
        "{}",
        stderr(&o)
    );
    // No --format: the summary alone on stdout, as before.
    let o = gough(&["workspace", "--eps", "20", "--quiet"]);
    assert_eq!(stdout(&o).lines().count(), 1);
}

#[test]
fn help_texts_describe_their_own_command() {
    let help = |c: &str| stdout(&gough(&[c, "--help"]));
    let w = help("workspace");
    assert!(w.contains("contract") && !w.contains("bernstein"), "{w}");
    let s = help("singularity");
    assert!(s.contains("bernstein") && !s.contains("contract |"), "{s}");
    assert!(!s.contains("--mode <MODE>"), "--mode is a workspace option");
    for c in ["plot", "export"] {
        let h = help(c);
        assert!(!h.contains("report"), "{c} --help: {h}");
    }
    assert!(help("report").contains("default 4"));
}

#[test]
fn robot_check_rounds() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/generic.toml");
    let o = gough(&["robot", "check", robot]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("= 61.7 mm"), "{out}");
    assert!(!out.contains("00000"), "raw floats: {out}");
}
