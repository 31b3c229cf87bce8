//! `gough plot`, `export` and `report` over an orientation set (`--euler-range`, `--tilt-max`)
//! with `--mode total|inclusive`: the files show the set's workspace and name the set.

use gough_core::Status;
use serde_json::Value;

mod support;
use support::{code, gough, stderr, stdout};

const REGION: &str = "--region=-150:150,-150:150,400:560";
const SET: &str = "--euler-range=-5:5,-5:5,-5:5";
const LABEL: &str = "euler-range zyx (phi=-5:5, theta=-5:5, psi=-5:5) deg";
/// [`LABEL`] in plot titles: negative numbers with the minus sign U+2212.
const TITLE_LABEL: &str =
    "euler-range zyx (phi=\u{2212}5:5, theta=\u{2212}5:5, psi=\u{2212}5:5) deg";

/// Runs `gough args`; fails the test unless it exits 0.
fn ok(args: &[&str]) -> std::process::Output {
    let o = gough(args);
    assert_eq!(code(&o), 0, "gough {args:?}: {}", stderr(&o));
    o
}

/// `gough workspace` over the set in `mode` (JSON on stdout, outer boxes included).
fn workspace(mode: &str) -> Value {
    let o = ok(&[
        "workspace",
        SET,
        REGION,
        "--eps",
        "8",
        "--mode",
        mode,
        "--quiet",
        "--include-outer",
        "--output",
        "-",
    ]);
    serde_json::from_slice(&o.stdout).expect("json on stdout")
}

fn boxes_of(v: &Value, class: &str) -> Vec<[f64; 6]> {
    v["boxes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["class"] == class)
        .map(|b| {
            let a: Vec<f64> = b["box"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            std::array::from_fn(|k| a[k])
        })
        .collect()
}

fn mid(b: &[f64; 6]) -> [f64; 3] {
    std::array::from_fn(|k| 0.5 * (b[2 * k] + b[2 * k + 1]))
}

/// `p` lies in the interior of `b`.
fn strictly_in(p: &[f64; 3], b: &[f64; 6]) -> bool {
    (0..3).all(|k| b[2 * k] < p[k] && p[k] < b[2 * k + 1])
}

/// The SVG of `gough plot ARGS --plane z=520` (singularity on a small budget).
fn plot_svg(extra: &[&str]) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "plot",
        REGION,
        "--eps",
        "8",
        "--quiet",
        "--plane",
        "z=520",
        "--format",
        "svg",
        "--sing-max-boxes",
        "2000",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = ok(&args);
    let svg = std::fs::read_to_string(dir.path().join("slice-z520.svg")).unwrap();
    (svg, stderr(&o))
}

#[test]
fn plot_over_a_set_names_the_set_and_draws_the_sets_ball() {
    let (svg, err) = plot_svg(&[SET]);
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    assert!(
        svg.contains(&format!("total orientation workspace over {TITLE_LABEL}")),
        "the title names the set and the mode"
    );
    assert!(
        svg.contains("inner (total workspace)"),
        "the legend names the mode"
    );
    // The MSFS over the set (converged: no note) is drawn.
    assert!(!err.contains("MSFS"), "{err}");
    assert!(svg.contains("MSFS"), "the ball is in the legend");
    // The singularity paving stopped on its budget: said once too.
    assert_eq!(err.matches("--sing-max-boxes").count(), 1, "{err}");
    // One slice to a named file.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("p.svg");
    ok(&[
        "plot",
        SET,
        REGION,
        "--eps",
        "8",
        "--quiet",
        "--no-singularity",
        "--plane",
        "z=520",
        "--output",
        f.to_str().unwrap(),
    ]);
    let one = std::fs::read_to_string(&f).unwrap();
    assert!(one.contains(&format!("total orientation workspace over {TITLE_LABEL}")));
    for bad in [
        vec!["--output", "p.txt", "--plane", "z=520"],
        vec!["--output", "p.svg"],
    ] {
        let mut args = vec!["plot", SET, "--quiet"];
        args.extend(bad);
        let o = gough(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
    }
    // A tilt-and-torsion set.
    let (svg, _) = plot_svg(&["--tilt-max", "3", "--torsion", "0:10", "--no-msfs"]);
    assert!(
        svg.contains("total orientation workspace over tilt-torsion (tilt=0:3, torsion=0:10) deg")
    );
}

#[test]
fn inclusive_plot_differs_and_its_paving_contains_the_total_one() {
    let (total, _) = plot_svg(&[SET, "--no-msfs", "--no-singularity"]);
    let (inclusive, _) = plot_svg(&[SET, "--no-msfs", "--no-singularity", "--mode", "inclusive"]);
    assert!(inclusive.contains(&format!(
        "inclusive orientation workspace over {TITLE_LABEL}"
    )));
    assert!(inclusive.contains("inner (inclusive workspace)"));
    assert_ne!(total, inclusive);
    let (explicit, _) = plot_svg(&[SET, "--no-msfs", "--no-singularity", "--mode", "total"]);
    assert_eq!(total, explicit, "--mode total is the default");

    // T ⊆ I: no point proved in T is proved outside I.
    let t = workspace("total");
    let i = workspace("inclusive");
    let t_inner = boxes_of(&t, "inner");
    let i_outer = boxes_of(&i, "outer");
    assert!(!t_inner.is_empty() && !i_outer.is_empty());
    for b in &t_inner {
        let m = mid(b);
        assert!(
            !i_outer.iter().any(|o| strictly_in(&m, o)),
            "total-inner box {b:?} has its midpoint in an inclusive-outer box"
        );
    }
    let vol = |v: &Value, k: &str| v["volume"][k].as_f64().unwrap();
    assert!(vol(&t, "inner") <= vol(&i, "inner_plus_boundary"));
    assert!(
        vol(&i, "inner") > vol(&t, "inner"),
        "I is much larger than T here"
    );
}

#[test]
fn export_over_a_set_writes_the_sets_paving() {
    for mode in ["total", "inclusive"] {
        let dir = tempfile::tempdir().unwrap();
        let o = ok(&[
            "export",
            SET,
            REGION,
            "--mode",
            mode,
            "--eps",
            "8",
            "--inner",
            "--no-msfs",
            "--no-singularity",
            "--quiet",
            "--out-dir",
            dir.path().to_str().unwrap(),
        ]);
        assert!(stdout(&o).contains(&format!("{mode} orientation workspace over {LABEL}")));
        let boxes = gough_viz::vtu::read_vtu(&dir.path().join("workspace.vtu"))
            .unwrap()
            .0;
        let ws = workspace(mode);
        let n = |s: Status| boxes.iter().filter(|(_, c, _)| *c == s).count();
        assert_eq!(
            n(Status::Inner) as u64,
            ws["counts"]["inner"].as_u64().unwrap(),
            "{mode}"
        );
        assert_eq!(
            n(Status::Boundary) as u64,
            ws["counts"]["boundary"].as_u64().unwrap(),
            "{mode}"
        );
        // The same boxes as the paving (as sets of bounds).
        let mut got: Vec<[f64; 6]> = boxes
            .iter()
            .filter(|(_, c, _)| *c == Status::Inner)
            .map(|(b, _, _)| {
                let e = b.edges();
                std::array::from_fn(|k| {
                    if k % 2 == 0 {
                        e[k / 2].inf()
                    } else {
                        e[k / 2].sup()
                    }
                })
            })
            .collect();
        let mut want = boxes_of(&ws, "inner");
        let key = |a: &[f64; 6], b: &[f64; 6]| a.partial_cmp(b).unwrap();
        got.sort_by(key);
        want.sort_by(key);
        assert_eq!(got, want, "{mode}");
    }
}

const DATA_OPEN: &str = "<script id=\"gough-data\" type=\"application/json\">";

#[test]
fn report_over_a_set_names_it_and_notes_the_missing_ball() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("r.html");
    ok(&[
        "report",
        SET,
        REGION,
        "--eps",
        "8",
        "--sing-max-boxes",
        "2000",
        "--quiet",
        "-o",
        html.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(text.contains(LABEL));
    assert!(text.contains("Orientation set"));
    assert!(text.contains(DATA_OPEN));
    let data = gough_report::read_html(&text).unwrap();
    let set = data.orientation_set.expect("orientation_set");
    assert_eq!(set.kind, "euler-range");
    assert_eq!(set.label, LABEL);
    assert_eq!(set.mode.as_deref(), Some("total"));
    assert_eq!(set.ranges["theta"], [-5.0, 5.0]);
    assert!(data.title.contains("total orientation workspace over"));
    // The ball over the set: below the identity's 25 mm half-stroke bound, no note about it.
    let ball = data.msfs.expect("the MSFS over the set");
    let r = ball.radius.expect("radius");
    assert!(0.0 < r.lo && r.lo < 25.0, "{r:?}");
    assert!(
        data.notes.iter().all(|n| !n.contains("MSFS")),
        "{:?}",
        data.notes
    );
    // The workspace section is the set's total workspace.
    let ws = workspace("total");
    let w = data.workspace.unwrap();
    assert_eq!(w.counts.inner, ws["counts"]["inner"].as_u64().unwrap());
    assert_eq!(
        w.counts.boundary,
        ws["counts"]["boundary"].as_u64().unwrap()
    );
}

#[test]
fn mode_without_a_set_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let html = dir.path().join("r.html");
    for args in [
        vec!["plot", "--mode", "inclusive", "--out-dir", d],
        vec!["export", "--mode", "total", "--out-dir", d],
        vec!["report", "--mode", "total", "-o", html.to_str().unwrap()],
    ] {
        let o = gough(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--mode applies to an orientation set"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "nothing written");
    let o = gough(&["plot", SET, "--sing-max-boxes", "0", "--out-dir", d]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
}
