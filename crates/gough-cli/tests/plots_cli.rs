//! What users look at in `gough plot`: axes framed on the section, `--extent`, file names that
//! keep the decimals a run needs, rounded titles with the minus sign U+2212, the region frame.

mod support;
use support::{code, gough, stderr};

/// The numbers of the tick labels (text elements that are numbers, minus sign U+2212 read as
/// `-`) and whether any number was written with an ASCII hyphen.
fn ticks(svg: &str) -> (Vec<f64>, bool) {
    let (u, v, hyphen) = axis_ticks(svg);
    (u.into_iter().chain(v).collect(), hyphen)
}

/// The ticks of the horizontal axis, of the vertical axis (right-aligned labels), and whether
/// any number was written with an ASCII hyphen.
fn axis_ticks(svg: &str) -> (Vec<f64>, Vec<f64>, bool) {
    let (mut u, mut v) = (Vec::new(), Vec::new());
    let mut hyphen = false;
    let parts: Vec<&str> = svg.split(">\n").collect();
    for w in parts.windows(2) {
        let (prev, t) = (w[0], w[1]);
        let Some(text) = t
            .split("\n</text")
            .next()
            .filter(|_| t.contains("\n</text"))
        else {
            continue;
        };
        hyphen |= text.starts_with('-') && text[1..].parse::<f64>().is_ok();
        if let Ok(x) = text.replace('\u{2212}', "-").parse::<f64>() {
            if prev.contains("text-anchor=\"end\"") {
                v.push(x);
            } else {
                u.push(x);
            }
        }
    }
    (u, v, hyphen)
}

fn span(t: &[f64]) -> (f64, f64) {
    t.iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)))
}

fn plot(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "plot",
        "--eps",
        "6",
        "--quiet",
        "--no-msfs",
        "--format",
        "svg",
        "--out-dir",
        d,
    ];
    args.extend_from_slice(extra);
    gough(&args)
}

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The tilted section z = 430 is a sliver of the default region: the axes frame it.
#[test]
fn axes_frame_the_section_and_extent_overrides_them() {
    let dir = tempfile::tempdir().unwrap();
    let o = plot(dir.path(), &["--euler", "30,-40,30", "--plane", "z=430"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("slice-z430.svg")).unwrap();
    let (tu, tv, hyphen) = axis_ticks(&svg);
    assert!(!hyphen, "ticks use the minus sign");
    assert!(tu.len() > 3 && tv.len() > 3, "{tu:?} {tv:?}");
    // The section lies in x ≈ 245:275, y ≈ -110:-25 mm; the old axes spanned ±450 mm.
    let ((u0, u1), (v0, v1)) = (span(&tu), span(&tv));
    assert!(
        u0 > 150.0 && u1 < 350.0 && u1 - u0 < 150.0,
        "x ticks {tu:?}"
    );
    assert!(v0 > -200.0 && v1 < 0.0 && v1 - v0 < 150.0, "y ticks {tv:?}");
    assert!(svg.contains("theta=\u{2212}40"), "the title's minus sign");

    let o = plot(
        dir.path(),
        &[
            "--euler",
            "30,-40,30",
            "--plane",
            "z=430",
            "--extent",
            "-400:400,-300:300",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("slice-z430.svg")).unwrap();
    let (t, _) = ticks(&svg);
    assert!(
        t.contains(&-400.0) && t.contains(&400.0) && t.contains(&-300.0),
        "{t:?}"
    );

    for bad in ["1:0,0:1", "0:1", "0:1,0:1,0:1", "a:1,0:1", "0:inf,0:1"] {
        let o = plot(dir.path(), &["--plane", "z=520", "--extent", bad]);
        assert_eq!(code(&o), 2, "--extent {bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--extent"), "{}", stderr(&o));
    }
}

#[test]
fn file_names_keep_the_decimals_and_never_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let o = plot(
        dir.path(),
        &[
            "--plane",
            "z=520.2",
            "--plane",
            "z=520.7",
            "--plane",
            "z=520.704",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        names(dir.path()),
        ["slice-z520.2.svg", "slice-z520.7.svg", "slice-z520.704.svg"]
    );
    // Titles keep the same decimals, so they differ too.
    let t = std::fs::read_to_string(dir.path().join("slice-z520.7.svg")).unwrap();
    assert!(t.contains("z = 520.7 mm"), "two decimals, trimmed");
    let t = std::fs::read_to_string(dir.path().join("slice-z520.704.svg")).unwrap();
    assert!(t.contains("z = 520.704 mm"));

    // The same plane twice is refused before anything is written.
    let empty = tempfile::tempdir().unwrap();
    let o = plot(empty.path(), &["--plane", "z=520", "--plane", "z=520.0"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("same file name"), "{}", stderr(&o));
    assert!(names(empty.path()).is_empty());
    // The report embeds its slices (no file per plane): the same plane twice is kept.
    let html = empty.path().join("r.html");
    let o = gough(&[
        "report",
        "--eps",
        "8",
        "--quiet",
        "--no-msfs",
        "--no-singularity",
        "--plane",
        "z=520",
        "--plane",
        "z=520.0",
        "-o",
        html.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn titles_are_rounded() {
    let dir = tempfile::tempdir().unwrap();
    let o = plot(
        dir.path(),
        &[
            "--plane",
            "z=534.8515363551563",
            "--plane",
            "x=-0.0000011175870895385742",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(names(dir.path()), ["slice-x0.svg", "slice-z534.85.svg"]);
    let z = std::fs::read_to_string(dir.path().join("slice-z534.85.svg")).unwrap();
    assert!(
        z.contains("z = 534.85 mm") && !z.contains("534.851"),
        "z title"
    );
    let x = std::fs::read_to_string(dir.path().join("slice-x0.svg")).unwrap();
    assert!(x.contains("x = 0 mm") && !x.contains("0000011"), "x title");
}

/// A user --region that clips the workspace is drawn as a dashed frame; the default region
/// (proved to hold the workspace) is not.
#[test]
fn a_region_clip_is_a_dashed_frame() {
    let dir = tempfile::tempdir().unwrap();
    let o = plot(
        dir.path(),
        &["--region", "-100:100,-100:100,500:540", "--plane", "z=520"],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("slice-z520.svg")).unwrap();
    assert!(svg.contains("region (edge of the paving)"));
    assert!(svg.matches("stroke=\"#595959\"").count() > 20);
    let (t, _) = ticks(&svg);
    assert!(
        t.iter().all(|v| v.abs() <= 130.0),
        "framed on the clipped section: {t:?}"
    );
    let o = plot(dir.path(), &["--plane", "z=520"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("slice-z520.svg")).unwrap();
    assert!(!svg.contains("region (edge of the paving)") && !svg.contains("#595959"));
}

/// The orientation figure's title is rounded and uses the minus sign too.
#[test]
fn orientation_plot_titles_are_rounded() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("o.svg");
    let o = gough(&[
        "orientation",
        "--at=-1.23456789,0,520",
        "--tol",
        "1e-3",
        "--quiet",
        "--plot",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = std::fs::read_to_string(&f).unwrap();
    assert!(
        s.contains("orientation workspace at (\u{2212}1.235, 0, 520) mm, psi = 0 deg"),
        "title"
    );
    let (_, hyphen) = ticks(&s);
    assert!(!hyphen, "ticks use the minus sign");
}
