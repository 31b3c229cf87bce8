use super::*;
use serde_json::json;

fn full() -> Value {
    json!({
        "schema": "gough-report/1",
        "title": "gough report: table4, identity </script><script>alert(1)</script>",
        "robot": {"name": "table4", "legs": (0..6).map(|i| json!({
            "base": [100.0 * f64::from(i), 1.0, 23.1],
            "platform": [30.0, f64::from(i), -37.1],
            "stroke": [454.5, 504.5]
        })).collect::<Vec<_>>()},
        "orientation": {"label": "identity", "matrix": [[1,0,0],[0,1,0],[0,0,1]]},
        "region": [-300, 300, -300, 300, 300, 700],
        "workspace": {"eps": 2.0, "method": "contract",
            "counts": {"inner": 12, "outer": 30, "boundary": 2, "pending": 0},
            "volume": {"inner": 1.234_567_8e7, "inner_plus_boundary": 1.5e7}, "elapsed_s": 1.5,
            "boundary": [[0, 1, 0, 1, 500, 501], [1, 2, 0, 1, 500, 501]],
            "inner": [[0, 1, 0, 1, 501, 502]]},
        "singularity": {"eps": 2.0, "method": "bernstein", "counts": {"boundary": 1}, "elapsed_s": 0.25,
            "boundary": [[0, 1, 0, 1, 510, 511]]},
        "msfs": {"center": [0, 0, 500], "radius": {"lo": 12.345_678_9, "hi": 12.345_678_9},
            "active": ["leg 3 at rho_max", "singularity <!-- x -->"],
            "touching_points": [[12.3, 0, 500]], "method": "certified", "elapsed_s": 0.5},
        "slices": [{"title": "z = 520 mm",
            "svg": "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><rect width=\"5\" height=\"5\"/></svg>"}],
        "timings": {"workspace_s": 1.5, "singularity_s": 0.25, "msfs_s": 0.5}
    })
}

const DATA_OPEN: &str = "<script id=\"gough-data\" type=\"application/json\">";

fn embedded_json(html: &str) -> Value {
    let start = html.find(DATA_OPEN).expect("data script") + DATA_OPEN.len();
    let end = start + html[start..].find("</script>").expect("data script end");
    serde_json::from_str(&html[start..end]).expect("embedded data parses as JSON")
}

#[test]
fn embeds_data_script_that_round_trips() {
    let data = full();
    let html = render_html(&data).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert_eq!(html.matches(DATA_OPEN).count(), 1);
    assert_eq!(embedded_json(&html), data);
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
    // Exactly two closing tags: the data script and the bundle script.
    assert_eq!(
        lower.matches("</script").count(),
        2,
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
    assert!(html.contains("[12.3456, 12.3457] mm"), "radius bracket");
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
    let html = render_html(&json!({"schema": "gough-report/1", "msfs": null})).unwrap();
    assert!(html.contains("<title>gough report</title>"));
    assert!(html.contains("id=\"toggle-msfs\" disabled"));
    assert!(html.contains("id=\"toggle-singular\" disabled"));
    assert!(html.contains("No slices"));
    assert!(html.contains("not computed"));

    let mut d = full();
    d["singularity"] = Value::Null;
    d["msfs"] = Value::Null;
    d.as_object_mut().unwrap().remove("slices");
    d.as_object_mut().unwrap().remove("timings");
    let html = render_html(&d).unwrap();
    assert!(html.contains("id=\"toggle-ws-boundary\" checked>"));
    assert!(html.contains("id=\"toggle-ws-inner\">"));
    assert!(html.contains("id=\"toggle-points\" disabled"));
    assert_eq!(embedded_json(&html), d);
}

#[test]
fn rejects_malformed_data() {
    let e = render_html(&json!([1, 2])).unwrap_err();
    assert!(matches!(e, ReportError::NotAnObject("an array")), "{e}");

    let e = render_html(&json!({"schema": "gough-report/2"})).unwrap_err();
    assert!(e.to_string().contains("gough-report/2"), "{e}");

    let mut d = full();
    d["workspace"]["boundary"][1] = json!([0, 1, 0, 1, 2]);
    let e = render_html(&d).unwrap_err().to_string();
    assert!(
        e.contains("workspace.boundary[1]") && e.contains("6 numbers"),
        "{e}"
    );

    let mut d = full();
    d["singularity"]["boundary"][0] = json!([0, 1, 5, 4, 0, 1]);
    let e = render_html(&d).unwrap_err().to_string();
    assert!(
        e.contains("singularity.boundary[0]") && e.contains("y interval"),
        "{e}"
    );

    let mut d = full();
    d["msfs"]["radius"] = json!({"lo": 2.0, "hi": 1.0});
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
        d["slices"][0]["svg"] = json!(svg);
        let e = render_html(&d).unwrap_err().to_string();
        assert!(e.contains("slices[0].svg"), "{svg}: {e}");
    }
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
    assert_eq!(count(&json!(123_456_789)), "123\u{202f}456\u{202f}789");
    assert_eq!(count(&json!(12)), "12");
}
