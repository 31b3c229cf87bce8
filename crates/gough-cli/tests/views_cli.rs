//! `gough export`, `plot`, `report`: files are read back and checked against the paving.

use gough_core::Status;

mod support;
use support::gough;

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = gough(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json on stdout")
}

#[test]
fn export_reads_back_to_the_paving() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let ws = json_of(&["workspace", "--eps", "6", "--quiet", "--output", "-"]);
    let boundary = ws["counts"]["boundary"].as_u64().unwrap();
    let inner = ws["counts"]["inner"].as_u64().unwrap();
    for fmt in ["vtu", "vtk", "vtk-legacy", "ply"] {
        let out = gough(&[
            "export",
            "--eps",
            "6",
            "--inner",
            "--no-msfs",
            "--no-clip",
            "--quiet",
            "--format",
            fmt,
            "--out-dir",
            d,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let ext = if fmt == "vtk-legacy" { "vtk" } else { fmt };
        let path = dir.path().join(format!("workspace.{ext}"));
        if fmt == "ply" {
            // Faces end in the class colour; the singular cover in the singular colour.
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text
                .lines()
                .any(|l| l.starts_with("4 ") && l.ends_with(" 0 158 115")));
            let sing = std::fs::read_to_string(dir.path().join("singularity.ply")).unwrap();
            let faces: Vec<&str> = sing.lines().filter(|l| l.starts_with("4 ")).collect();
            assert!(!faces.is_empty());
            assert!(
                faces.iter().all(|l| l.ends_with(" 213 94 0")),
                "{:?}",
                faces[0]
            );
        }
        let boxes = if fmt == "vtu" {
            let (boxes, fields) = gough_viz::vtu::read_vtu(&path).unwrap();
            let field = |k: &str| fields.iter().find(|f| f.0 == k).map(|f| f.1.clone());
            use gough_viz::vtu::Field;
            assert_eq!(field("robot"), Some(Field::Text("table4".into())));
            assert_eq!(field("orientation"), Some(Field::Text("identity".into())));
            assert_eq!(field("eps"), Some(Field::Number(6.0)));
            assert!(matches!(field("method"), Some(Field::Text(_))));
            let pvd = gough_viz::vtu::read_pvd(&dir.path().join("gough.pvd")).unwrap();
            let files: Vec<&str> = pvd.iter().map(|e| e.file.as_str()).collect();
            assert_eq!(files, ["workspace.vtu", "singularity.vtu"]);
            boxes
        } else if ext == "vtk" {
            gough_viz::vtk::read_vtk(&path).unwrap()
        } else {
            gough_viz::ply::read_ply_boxes(&path).unwrap()
        };
        let n_b = boxes
            .iter()
            .filter(|(_, s, _)| *s == Status::Boundary)
            .count() as u64;
        let n_i = boxes.iter().filter(|(_, s, _)| *s == Status::Inner).count() as u64;
        assert_eq!((n_b, n_i), (boundary, inner), "{fmt}");
        // Volumes of the read-back boxes match the certified bracket of the paving.
        let v_in: f64 = boxes
            .iter()
            .filter(|(_, s, _)| *s == Status::Inner)
            .map(|(b, _, _)| b.volume().mid())
            .sum();
        let v_all: f64 = boxes.iter().map(|(b, _, _)| b.volume().mid()).sum();
        let (e_in, e_all) = (
            ws["volume"]["inner"].as_f64().unwrap(),
            ws["volume"]["inner_plus_boundary"].as_f64().unwrap(),
        );
        assert!(
            (v_in - e_in).abs() <= 1e-9 * e_in,
            "{fmt}: {v_in} vs {e_in}"
        );
        assert!(
            (v_all - e_all).abs() <= 1e-9 * e_all,
            "{fmt}: {v_all} vs {e_all}"
        );
    }
}

#[test]
fn export_writes_the_msfs_ball_and_points() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = gough(&[
        "export",
        "--eps",
        "8",
        "--no-singularity",
        "--quiet",
        "--out-dir",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (ball, _) = gough_viz::vtu::read_vtp(&dir.path().join("msfs-ball.vtp")).unwrap();
    assert!(ball.faces.iter().all(|f| f.len() == 3));
    let m = json_of(&["msfs", "--quiet", "--output", "-"]);
    let c: Vec<f64> = m["center"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let r = m["radius"]["lo"].as_f64().unwrap();
    assert!(!ball.vertices.is_empty());
    for v in &ball.vertices {
        let d = ((v[0] - c[0]).powi(2) + (v[1] - c[1]).powi(2) + (v[2] - c[2]).powi(2)).sqrt();
        assert!(
            (d - r).abs() < 1e-6 * (1.0 + r),
            "vertex at distance {d}, radius {r}"
        );
    }
    let (pts, _) = gough_viz::vtu::read_vtp(&dir.path().join("msfs-points.vtp")).unwrap();
    assert!(pts.faces.iter().all(|f| f.len() == 1));
    let pvd = gough_viz::vtu::read_pvd(&dir.path().join("gough.pvd")).unwrap();
    let files: Vec<&str> = pvd.iter().map(|e| e.file.as_str()).collect();
    assert_eq!(files, ["workspace.vtu", "msfs-ball.vtp", "msfs-points.vtp"]);
    assert_eq!(
        pts.vertices.len(),
        m["touching_points"].as_array().unwrap().len()
    );
}

#[test]
fn plot_and_report_write_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = gough(&[
        "plot",
        "--eps",
        "8",
        "--quiet",
        "--plane",
        "z=520",
        "--out-dir",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.path().join("slice-z520.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("table4") && svg.contains("z = 520"));
    let png = std::fs::read(dir.path().join("slice-z520.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let html = dir.path().join("r.html");
    let out = gough(&[
        "report",
        "--eps",
        "8",
        "--quiet",
        "-o",
        html.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(text.contains("id=\"gough-data\"") && text.contains("gough-report/1"));
    assert!(!text.contains("src=\"http") && !text.contains("href=\"http"));
    // Bad input: unwritable output, unknown plane axis.
    let out = gough(&[
        "report",
        "--eps",
        "8",
        "--quiet",
        "--no-msfs",
        "--no-singularity",
        "-o",
        "/nonexistent-dir/r.html",
    ]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("cannot write"));
    let out = gough(&["plot", "--plane", "w=3"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn figures_regenerates_every_image() {
    let dir = tempfile::tempdir().unwrap();
    let out = gough(&[
        "figures",
        "--quiet",
        "--eps",
        "4",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for want in [
        "fig3-workspace-identity-z520.png",
        "fig4-singularity-identity-x0.png",
        "fig4-singularity-tilted-z-centre.png",
        "fig5-msfs-identity-x-centre.png",
        "fig6-msfs-identity-section-b.png",
        "fig6-msfs-tilted-section-b.png",
        "fig-set-total-inclusive-z520.png",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    for n in &names {
        let bytes = std::fs::read(dir.path().join(n)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{n}");
    }
}

#[test]
fn export_clips_the_singular_cover_to_the_workspace() {
    let dir = tempfile::tempdir().unwrap();
    let run = |sub: &str, clip: bool| {
        let d = dir.path().join(sub);
        let mut args = vec![
            "export",
            "--euler",
            "30,-40,30",
            "--eps",
            "16",
            "--inner",
            "--no-msfs",
            "--quiet",
            "--out-dir",
            d.to_str().unwrap(),
        ];
        if !clip {
            args.push("--no-clip");
        }
        let out = gough(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let read = |f: &str| gough_viz::vtu::read_vtu(&d.join(f)).unwrap().0;
        (
            String::from_utf8(out.stdout).unwrap(),
            read("workspace.vtu"),
            read("singularity.vtu"),
        )
    };
    let (text, ws, clipped) = run("clip", true);
    let (all_text, _, all) = run("all", false);
    assert!(!all_text.contains("clipped"), "{all_text}");
    // The workspace's bounding box and the margin: 10 % of its diagonal, at least 10 mm.
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for (x, _, _) in &ws {
        for (k, e) in b.iter_mut().enumerate() {
            e.0 = e.0.min(x.get(k).inf());
            e.1 = e.1.max(x.get(k).sup());
        }
    }
    let diag = b.iter().map(|e| (e.1 - e.0).powi(2)).sum::<f64>().sqrt();
    let margin = (0.1 * diag).max(10.0);
    let meets = |x: &gough_core::IntervalBox| {
        (0..3).all(|k| x.get(k).sup() >= b[k].0 - margin && x.get(k).inf() <= b[k].1 + margin)
    };
    let removed = all.len() - clipped.len();
    assert!(
        removed > 0 && !clipped.is_empty(),
        "{removed} of {}",
        all.len()
    );
    assert!(
        text.contains(&format!(
            "singular cover clipped: {removed} of {} boxes",
            all.len()
        )),
        "{text}"
    );
    assert!(clipped.iter().all(|(x, _, _)| meets(x)));
    // The same boxes (in any order: the pavings run on threads).
    let key = |v: &[(gough_core::IntervalBox, Status, u32)]| {
        let mut k: Vec<Vec<f64>> = v
            .iter()
            .map(|(x, _, _)| {
                (0..3)
                    .flat_map(|i| [x.get(i).inf(), x.get(i).sup()])
                    .collect()
            })
            .collect();
        k.sort_by(|a, b| a.partial_cmp(b).unwrap());
        k
    };
    let kept: Vec<_> = all.iter().filter(|(x, _, _)| meets(x)).cloned().collect();
    assert_eq!(key(&kept), key(&clipped));
}

#[test]
fn report_embeds_every_box_exactly_and_stays_small() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("r.html");
    let out = gough(&[
        "report",
        "--eps",
        "4",
        "--quiet",
        "-o",
        html.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Was about 13 MB with the boxes as JSON numbers.
    let size = std::fs::metadata(&html).unwrap().len();
    assert!(size < 5_000_000, "report of {size} bytes");
    let text = std::fs::read_to_string(&html).unwrap();
    let data = gough_report::read_html(&text).unwrap();
    let ws = json_of(&["workspace", "--eps", "4", "--quiet", "--output", "-"]);
    let boxes = |class: &str| -> Vec<[u64; 6]> {
        let mut v: Vec<[u64; 6]> = ws["boxes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|b| b["class"] == class)
            .map(|b| std::array::from_fn(|k| b["box"][k].as_f64().unwrap().to_bits()))
            .collect();
        v.sort_unstable();
        v
    };
    let bits = |v: &[[f64; 6]]| -> Vec<[u64; 6]> {
        let mut v: Vec<[u64; 6]> = v.iter().map(|b| b.map(f64::to_bits)).collect();
        v.sort_unstable();
        v
    };
    // At identity the singular cover lies outside the clip box: said on stdout and on the page.
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("singular cover clipped: "), "{said}");
    assert!(data
        .notes
        .iter()
        .any(|n| n.starts_with("singular cover clipped: ")));
    assert!(data.singularity.as_ref().unwrap().boundary.is_empty());
    let w = data.workspace.unwrap();
    assert_eq!(bits(&w.boundary), boxes("boundary"));
    assert_eq!(bits(&w.inner), boxes("inner"));
    assert!(!w.boundary.is_empty() && !w.inner.is_empty());
}
