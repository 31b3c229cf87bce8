use super::*;
use crate::escape::escape_js_for_script;
use crate::format::{bracket, count, num, seconds};
use serde_json::{json, Value};

fn full() -> ReportData {
    let legs = (0..6)
        .map(|i| Leg {
            base: [100.0 * f64::from(i), 1.0, 23.1],
            platform: [30.0, f64::from(i), -37.1],
            stroke: [454.5, 504.5],
        })
        .collect();
    let paving = |method: &str, counts: Counts, boundary: Vec<Bounds>| Paving {
        eps: 2.0,
        method: method.into(),
        counts,
        volume: Volume {
            inner: 1.234_567_8e7,
            inner_plus_boundary: 1.5e7,
        },
        elapsed_s: 1.5,
        boundary,
        inner: Vec::new(),
    };
    let mut workspace = paving(
        "contract",
        Counts {
            inner: 12,
            outer: 30,
            boundary: 2,
            pending: 0,
        },
        vec![
            [0.0, 1.0, 0.0, 1.0, 500.0, 501.0],
            [1.0, 2.0, 0.0, 1.0, 500.0, 501.0],
        ],
    );
    workspace.inner = vec![[0.0, 1.0, 0.0, 1.0, 501.0, 502.0]];
    let mut singularity = paving(
        "bernstein",
        Counts {
            inner: 0,
            outer: 0,
            boundary: 1,
            pending: 0,
        },
        vec![[0.0, 1.0, 0.0, 1.0, 510.0, 511.0]],
    );
    singularity.elapsed_s = 0.25;
    ReportData {
        title: "gough report: table4, identity </script><script>alert(1)</script>".into(),
        robot: Some(Robot {
            name: "table4".into(),
            legs,
        }),
        orientation: Some(Orientation {
            label: "identity".into(),
            matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            matrix_enclosure: None,
        }),
        region: Some([-300.0, 300.0, -300.0, 300.0, 300.0, 700.0]),
        workspace: Some(workspace),
        singularity: Some(singularity),
        msfs: Some(Msfs {
            method: "certified".into(),
            feasible: true,
            center: Some([0.0, 0.0, 500.0]),
            radius: Some(Radius {
                lo: 12.345_678_9,
                hi: Some(12.345_678_9),
            }),
            active: vec!["leg 3 at rho_max".into(), "singularity <!-- x -->".into()],
            touching_points: vec![[12.3, 0.0, 500.0]],
            converged: Some(true),
            tol: Some(1e-6),
            eps: None,
            note: None,
            elapsed_s: 0.5,
        }),
        slices: vec![Slice {
            title: "z = 520 mm".into(),
            svg: "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><rect width=\"5\" height=\"5\"/></svg>".into(),
        }],
        timings: Some(Timings {
            workspace_s: Some(1.5),
            singularity_s: Some(0.25),
            msfs_s: Some(0.5),
        }),
        ..ReportData::default()
    }
}

const DATA_OPEN: &str = "<script id=\"gough-data\" type=\"application/json\">";

/// The embedded data, read back with the typed reader.
fn embedded(html: &str) -> ReportData {
    let start = html.find(DATA_OPEN).expect("data script") + DATA_OPEN.len();
    let end = start + html[start..].find("</script>").expect("data script end");
    let text = &html[start..end];
    let value: Value = serde_json::from_str(text).expect("embedded data parses as JSON");
    let data = ReportData::from_json_str(text).expect("embedded data is gough-report/1");
    assert_eq!(value, serde_json::to_value(&data).unwrap());
    // The boxes are packed apart from the JSON.
    for p in [&data.workspace, &data.singularity].into_iter().flatten() {
        assert!(p.boundary.is_empty() && p.inner.is_empty());
    }
    crate::read_html(html).expect("embedded data and boxes")
}

/// `data` as JSON, changed by `edit`, read back.
fn from_edited_json(
    data: &ReportData,
    edit: impl FnOnce(&mut Value),
) -> Result<ReportData, ReportError> {
    let mut v = serde_json::to_value(data).unwrap();
    edit(&mut v);
    ReportData::from_json_str(&v.to_string())
}

#[test]
fn embeds_data_script_that_round_trips() {
    let data = full();
    let html = render_html(&data).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert_eq!(html.matches(DATA_OPEN).count(), 1);
    assert_eq!(embedded(&html), data);
    for id in [
        "id=\"view\"",
        "id=\"summary\"",
        "id=\"slices\"",
        "id=\"toggle-ws-boundary\"",
        "id=\"toggle-ws-inner\"",
        "id=\"toggle-singular\"",
        "id=\"toggle-msfs\"",
        "id=\"toggle-points\"",
    ] {
        assert!(html.contains(id), "missing {id}");
    }
    // The viewer bundle is inlined after the data.
    let data_at = html.find(DATA_OPEN).unwrap();
    let bundle_at = html.find("<script>").expect("bundle script");
    assert!(bundle_at > data_at);
    assert!(html.contains("__goughReady"));
}

#[test]
fn escapes_script_end_tags_and_comment_openers() {
    let html = render_html(&full()).unwrap();
    let lower = html.to_ascii_lowercase();
    // Exactly three closing tags: the data, the packed boxes and the bundle script.
    assert_eq!(
        lower.matches("</script").count(),
        3,
        "a </script leaked into the page"
    );
    assert!(
        html.contains("<\\/script>"),
        "</ in JSON must be written <\\/"
    );
    // Inside the scripts nothing may open an HTML comment.
    let scripts = &html[html.find(DATA_OPEN).unwrap()..];
    assert!(!scripts.contains("<!--"));
    // The title is escaped as text in <title>, <h1>.
    assert!(html.contains("<title>gough report: table4, identity &lt;/script&gt;"));
    let page = &html[..html.find(DATA_OPEN).unwrap()];
    assert!(!page.contains("<script>alert(1)"));
}

#[test]
fn escape_js_handles_any_case() {
    assert_eq!(
        escape_js_for_script("a\"</SCRIPT>\"b</ScRiPt"),
        "a\"<\\/SCRIPT>\"b<\\/ScRiPt"
    );
    assert_eq!(escape_js_for_script("x</scrip"), "x</scrip");
    assert_eq!(escape_js_for_script(""), "");
    assert!(!VIEWER_JS.to_ascii_lowercase().contains("</script"));
    assert!(!VIEWER_JS.contains("<!--"));
}

#[test]
fn nothing_is_fetched_from_a_network() {
    let html = render_html(&full()).unwrap();
    let lower = html.to_ascii_lowercase();
    for bad in [
        "src=\"http",
        "src='http",
        "href=\"http",
        "href='http",
        "src=\"//",
        "href=\"//",
        "<link",
        "@import",
        "url(http",
        "url(//",
        "<iframe",
        "<img",
        "<object",
        "<embed",
    ] {
        assert!(!lower.contains(bad), "page contains {bad:?}");
    }
    // The only absolute URLs are XML namespace names, which are never fetched.
    for scheme in ["http://", "https://"] {
        for (i, _) in lower.match_indices(scheme) {
            assert!(
                lower[i..].starts_with("http://www.w3.org/"),
                "unexpected URL near {:?}",
                &html[i..(i + 60).min(html.len())]
            );
        }
    }
    assert!(html.contains("Content-Security-Policy"));
}

#[test]
fn summary_shows_brackets_rounded_outward() {
    let html = render_html(&full()).unwrap();
    // The radius to 9 decimals (as `gough msfs`), volumes to 6 significant digits.
    assert!(
        html.contains("[12.3456789, 12.3456789] mm"),
        "radius bracket"
    );
    assert!(
        html.contains("[1.23456 × 10⁷, 1.5 × 10⁷] mm³"),
        "volume bracket"
    );
    assert!(html.contains("leg 3 at rho_max"));
    assert!(html.contains("(0, 0, 500) mm"));
    assert!(html.contains("inner 12, boundary 2, outer 30, pending 0"));
    assert!(html.contains("total 2.25 s"));
    // The slice is inline SVG without its XML declaration.
    assert!(html.contains("<div class=\"svg\"><svg xmlns="));
    assert!(!html[..html.find(DATA_OPEN).unwrap()].contains("<?xml"));
    // three.js notice travels with the bundle.
    assert!(html.contains("Copyright © 2010-"));
}

#[test]
fn optional_parts_may_be_missing() {
    let minimal =
        ReportData::from_json_str(r#"{"schema": "gough-report/1", "msfs": null}"#).unwrap();
    assert_eq!(minimal, ReportData::default());
    let html = render_html(&minimal).unwrap();
    assert!(html.contains("<title>gough report</title>"));
    assert!(html.contains("id=\"toggle-msfs\" disabled"));
    assert!(html.contains("id=\"toggle-singular\" disabled"));
    assert!(html.contains("No slices"));
    assert!(html.contains("not computed"));

    let d = from_edited_json(&full(), |v| {
        v["singularity"] = Value::Null;
        v["msfs"] = Value::Null;
        v.as_object_mut().unwrap().remove("slices");
        v.as_object_mut().unwrap().remove("timings");
    })
    .unwrap();
    assert!(d.singularity.is_none() && d.msfs.is_none() && d.slices.is_empty());
    let html = render_html(&d).unwrap();
    assert!(html.contains("id=\"toggle-ws-boundary\" checked>"));
    assert!(html.contains("id=\"toggle-ws-inner\">"));
    assert!(html.contains("id=\"toggle-points\" disabled"));
    assert_eq!(embedded(&html), d);
}

#[test]
fn rejects_malformed_data() {
    let e = ReportData::from_json_str("[1, 2]").unwrap_err();
    assert!(matches!(e, ReportError::NotAnObject("an array")), "{e}");

    let e = ReportData::from_json_str(r#"{"schema": "gough-report/2"}"#).unwrap_err();
    assert!(e.to_string().contains("gough-report/2"), "{e}");
    // Data of another format is named as such even when its keys are unknown here.
    let e = ReportData::from_json_str(r#"{"schema": "gough-report/2", "extra": 1}"#).unwrap_err();
    assert!(
        matches!(&e, ReportError::Schema { found } if found == "gough-report/2"),
        "{e}"
    );
    let mut d = full();
    d.schema = "gough-report/2".into();
    assert!(matches!(
        render_html(&d).unwrap_err(),
        ReportError::Schema { .. }
    ));

    let e = from_edited_json(&full(), |v| {
        v["workspace"]["boundary"][1] = json!([0, 1, 0, 1, 2]);
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("workspace.boundary[1]") && e.contains("length 6"),
        "{e}"
    );

    let mut d = full();
    d.singularity.as_mut().unwrap().boundary[0] = [0.0, 1.0, 5.0, 4.0, 0.0, 1.0];
    let e = render_html(&d).unwrap_err().to_string();
    assert!(
        e.contains("singularity.boundary[0]") && e.contains("y interval"),
        "{e}"
    );

    let mut d = full();
    d.msfs.as_mut().unwrap().radius = Some(Radius {
        lo: 2.0,
        hi: Some(1.0),
    });
    assert!(render_html(&d)
        .unwrap_err()
        .to_string()
        .contains("msfs.radius"));

    for svg in [
        "<svg><script>alert(1)</script></svg>",
        "<svg><image href=\"https://example.invalid/a.png\"/></svg>",
        "<svg><style>@import 'x.css';</style></svg>",
        "not svg",
    ] {
        let mut d = full();
        d.slices[0].svg = svg.into();
        let e = render_html(&d).unwrap_err().to_string();
        assert!(e.contains("slices[0].svg"), "{svg}: {e}");
    }
}

#[test]
fn typed_checks_name_the_value() {
    let mut d = full();
    d.workspace.as_mut().unwrap().boundary[1][3] = f64::NAN;
    let e = render_html(&d).unwrap_err().to_string();
    assert!(
        e.contains("`workspace.boundary[1][3]`") && e.contains("finite"),
        "{e}"
    );

    let mut d = full();
    d.robot.as_mut().unwrap().legs.pop();
    let e = d.check().unwrap_err().to_string();
    assert!(e.contains("`robot.legs`") && e.contains("6 legs"), "{e}");

    let mut d = full();
    d.msfs.as_mut().unwrap().touching_points[0][2] = f64::INFINITY;
    let e = d.check().unwrap_err().to_string();
    assert!(e.contains("`msfs.touching_points[0][2]`"), "{e}");

    let mut d = full();
    d.workspace.as_mut().unwrap().volume.inner = 2e7;
    let e = d.check().unwrap_err().to_string();
    assert!(e.contains("`workspace.volume`"), "{e}");
}

#[test]
fn json_errors_name_the_path() {
    let e =
        from_edited_json(&full(), |v| v["workspace"]["counts"]["extra"] = json!(1)).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ReportError::Parse { .. }), "{msg}");
    assert!(
        msg.contains("`workspace.counts.extra`") && msg.contains("unknown field `extra`"),
        "{msg}"
    );

    let e = from_edited_json(&full(), |v| v["msfs"]["radius"]["lo"] = json!("12"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`msfs.radius.lo`") && e.contains("invalid type"),
        "{e}"
    );

    let e = from_edited_json(&full(), |v| v["robot"]["legs"][2]["stroke"] = json!([1]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`robot.legs[2].stroke`"), "{e}");

    let e = ReportData::from_json_str(r#"{"schema": "gough-report/1"} x"#).unwrap_err();
    assert!(matches!(e, ReportError::Parse { .. }), "{e}");

    let e = ReportData::from_reader(&b"{\"title\": 3}"[..])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`title`"), "{e}");
}

/// The data `gough report` wrote before the types: the `msfs` section is a
/// whole `gough msfs` document, the orientation carries its enclosure.
#[test]
fn reads_the_data_the_cli_wrote() {
    let mut v = serde_json::to_value(full()).unwrap();
    v["orientation"]["matrix_enclosure"] = json!([
        [[1, 1], [0, 0], [0, 0]],
        [[0, 0], [1, 1], [0, 0]],
        [[0, 0], [0, 0], [1, 1]]
    ]);
    v["singularity"] = Value::Null;
    v["timings"] = json!({"workspace_s": 1.5, "singularity_s": null, "msfs_s": 0.04});
    v["msfs"] = json!({
        "method": "certified", "feasible": true, "center": [0.0, -0.0015, 534.85],
        "radius": {"lo": 24.999_852, "hi": 24.999_854}, "radius_upper_bound": 24.999_854,
        "tol": 1e-6, "converged": true, "active": ["leg 1 at rho_min"],
        "touching_points": [[1.0, 2.0, 3.0]], "singular_relevant": false,
        "singular_cover_boxes": 0, "centre_boxes": 917, "schema_version": 1,
        "command": "msfs", "robot": v["robot"].clone(), "orientation": v["orientation"].clone(),
        "region": [[-300, 300], [-300, 300], [300, 700]], "region_is_default": true,
        "region_default": "upper component",
        "ball_in_region": false, "elapsed_s": 0.04
    });
    let d = ReportData::from_json_str(&v.to_string()).unwrap();
    let m = d.msfs.as_ref().unwrap();
    assert_eq!(m.radius.unwrap().hi, Some(24.999_854));
    assert_eq!(m.active, ["leg 1 at rho_min"]);
    assert!(d.orientation.as_ref().unwrap().matrix_enclosure.is_some());
    assert!(render_html(&d)
        .unwrap()
        .contains("[24.999852, 24.999854] mm"));

    v["msfs"] = json!({
        "method": "paper", "feasible": true, "center": [0, 0, 530], "radius": {"lo": 20.5, "hi": null},
        "paper_radius": 20.5, "eps": 2.0, "center_in_workspace": true,
        "guess_boxes": [[[-1, 1], [-1, 1], [529, 531]]], "boundary_boxes": 1234,
        "note": "greedy (Alg. B/C)", "schema_version": 1, "command": "msfs", "elapsed_s": 1.25
    });
    let d = ReportData::from_json_str(&v.to_string()).unwrap();
    let html = render_html(&d).unwrap();
    assert!(html.contains("≥ 20.5 mm") && html.contains("greedy (Alg. B/C)"));

    v["msfs"] = json!({"method": "paper", "feasible": false, "center": null, "radius": null,
        "eps": 2.0, "elapsed_s": 0.1});
    let html = render_html(&ReportData::from_json_str(&v.to_string()).unwrap()).unwrap();
    assert!(html.contains("no point of the region is proved inside the workspace"));
    assert!(html.contains("id=\"toggle-msfs\" disabled"));

    v["msfs"]["centre_of_mass"] = json!(1);
    let e = ReportData::from_json_str(&v.to_string())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`msfs.centre_of_mass`") && e.contains("unknown field"),
        "{e}"
    );
}

#[test]
fn write_html_reports_unwritable_paths() {
    let dir = std::env::temp_dir().join(format!("gough-report-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ok = dir.join("r.html");
    write_html(&ok, &full()).unwrap();
    let back = std::fs::read_to_string(&ok).unwrap();
    assert_eq!(back, render_html(&full()).unwrap());

    let missing = dir.join("no-such-dir").join("r.html");
    let e = write_html(&missing, &full()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ReportError::Io { .. }));
    assert!(
        msg.contains("cannot write report to") && msg.contains("r.html"),
        "{msg}"
    );
    assert!(msg.contains("does not exist"), "{msg}");

    let e = write_html(&dir, &full()).unwrap_err().to_string();
    assert!(e.contains("is a directory"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn number_formatting() {
    assert_eq!(num(520.0), "520");
    assert_eq!(num(2.0), "2");
    assert_eq!(num(-37.1), "−37.1");
    assert_eq!(num(0.000_123_456_78), "0.000123457");
    assert_eq!(num(1.5e7), "1.5 × 10⁷");
    assert_eq!(num(1_900_770.0), "1.90077 × 10⁶");
    assert_eq!(num(999_999.0), "999999");
    assert_eq!(num(2.5e-6), "2.5 × 10⁻⁶");
    assert_eq!(num(0.0), "0");
    assert_eq!(bracket(1.234_567_8, 1.234_567_8), "[1.23456, 1.23457]");
    assert_eq!(bracket(-1.234_567_8, -1.234_567_8), "[−1.23457, −1.23456]");
    assert_eq!(bracket(9.999_999_9, 9.999_999_9), "[9.99999, 10]");
    assert_eq!(bracket(3.0, 4.0), "[3, 4]");
    assert_eq!(seconds(0.012_345), "0.0123 s");
    assert_eq!(count(123_456_789), "123\u{202f}456\u{202f}789");
    assert_eq!(count(12), "12");
    assert_eq!(count(1_234), "1\u{202f}234");
    assert_eq!(count(0), "0");
}

#[test]
fn names_the_orientation_set_and_its_mode_and_shows_the_notes() {
    let mut data = full();
    data.orientation_set = Some(crate::OrientationSet {
        kind: "euler-range".into(),
        label: "euler-range zyx (phi=-5:5, theta=-5:5, psi=-5:5) deg".into(),
        ranges: [
            ("phi", [-5.0, 5.0]),
            ("theta", [-5.0, 5.0]),
            ("psi", [-5.0, 5.0]),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        mode: Some("inclusive".into()),
    });
    data.notes = vec!["no MSFS ball <here>".into()];
    let html = render_html(&data).unwrap();
    assert_eq!(embedded(&html), data);
    assert!(html.contains("<th scope=\"row\">Orientation set</th>"));
    assert!(html.contains("inclusive workspace over euler-range zyx (phi=-5:5"));
    assert!(html.contains("some orientation of the set"));
    assert!(html.contains("<th scope=\"row\">Note</th><td>no MSFS ball &lt;here&gt;</td>"));
    // Without a set, neither row.
    let plain = render_html(&full()).unwrap();
    assert!(!plain.contains("Orientation set") && !plain.contains(">Note<"));
    // A mode other than total / inclusive, an empty range: refused with their paths.
    let e = from_edited_json(&data, |v| v["orientation_set"]["mode"] = "some".into()).unwrap_err();
    assert!(e.to_string().contains("orientation_set.mode"), "{e}");
    let e = from_edited_json(&data, |v| {
        v["orientation_set"]["ranges"]["psi"] = serde_json::json!([5.0, -5.0]);
    })
    .unwrap_err();
    assert!(e.to_string().contains("orientation_set.ranges.psi"), "{e}");
    // Unknown keys are refused there too; absent sections read as none.
    assert!(from_edited_json(&data, |v| v["orientation_set"]["x"] = 1.into()).is_err());
    let read = from_edited_json(&data, |v| {
        let o = v.as_object_mut().unwrap();
        o.remove("orientation_set");
        o.remove("notes");
    })
    .unwrap();
    assert!(read.orientation_set.is_none() && read.notes.is_empty());
}

#[test]
fn radius_keeps_its_certified_digits_and_legend_rows_read_as_sentences() {
    use crate::format::bracket_mm;
    assert_eq!(
        bracket_mm(24.999_852_616_3, 24.999_853_600_2),
        "[24.999852616, 24.999853601]"
    );
    assert_eq!(bracket_mm(0.5, 0.5), "[0.5, 0.5]");
    assert_eq!(bracket_mm(0.0, 1e-12), "[0, 1 × 10⁻¹²]");
    let mut d = full();
    d.msfs.as_mut().unwrap().radius = Some(Radius {
        lo: 24.999_852_616_3,
        hi: Some(24.999_853_600_2),
    });
    let html = render_html(&d).unwrap();
    assert!(html.contains("[24.999852616, 24.999853601] mm"), "radius");
    // Swatches in the slices' Okabe–Ito colours.
    for sw in [
        "sw-inner{background:#009e73}",
        "sw-singular{background:#d55e00}",
        "sw-ball{background:#0072b2;",
    ] {
        assert!(html.contains(sw), "{sw}");
    }
    for row in [
        "Workspace boundary, undecided at ε <span class=\"n\">",
        "Singular boxes: det J may vanish <span class=\"n\">",
        "MSFS ball at its proved radius <span class=\"n\">",
        "Robot, posed at the ball&#39;s centre <span class=\"n\">",
    ] {
        assert!(html.contains(row), "{row}");
    }
}

#[test]
fn colour_bar_spans_the_framed_heights() {
    let mut data = full();
    let html = render_html(&data).unwrap();
    // Boxes span z ∈ [500, 502]; the ball and touching points may widen it.
    let (mut lo, mut hi) = (500.0f64, 502.0f64);
    if let Some(m) = &data.msfs {
        if let (Some(c), Some(r)) = (m.center, m.radius.as_ref().map(|r| r.lo)) {
            lo = lo.min(c[2] - r);
            hi = hi.max(c[2] + r);
        }
        for p in &m.touching_points {
            lo = lo.min(p[2]);
            hi = hi.max(p[2]);
        }
    }
    let fmt = |v: f64| format!("{:.1} mm", (v * 10.0).round() / 10.0).replace('-', "\u{2212}");
    assert!(html.contains("id=\"colourbar\""), "no colour bar");
    assert!(
        html.contains(&format!("<span class=\"cb-lo\">{}</span>", fmt(lo))),
        "{}",
        fmt(lo)
    );
    assert!(
        html.contains(&format!("<span class=\"cb-hi\">{}</span>", fmt(hi))),
        "{}",
        fmt(hi)
    );
    // No boundary boxes: no bar.
    if let Some(w) = data.workspace.as_mut() {
        w.boundary.clear();
    }
    assert!(!render_html(&data).unwrap().contains("id=\"colourbar\""));
}
