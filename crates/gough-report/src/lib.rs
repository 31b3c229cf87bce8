//! Offline single-file HTML report of gough results.
//!
//! [`render_html`] turns a `gough-report/1` JSON value (see [`SCHEMA`]) into
//! one HTML document that needs no network: inline CSS, the data embedded as
//! `<script id="gough-data" type="application/json">`, and an inline WebGL
//! viewer ([`VIEWER_JS`], three.js bundled, built from `report/` in the
//! workspace and checked in, so building this crate needs no npm).
//!
//! The page shows an interactive 3D view (workspace boundary and inner boxes,
//! singular boxes, the maximal singularity-free sphere and its touching
//! points, the robot at a reference pose, axes) with per-layer checkboxes, a
//! summary table and the 2D slices as inline SVG. Every optional part of the
//! data (`singularity`, `msfs`, `slices`, `timings`, box lists, ...) may be
//! absent or `null`.
//!
//! Certified brackets (volume, MSFS radius) are printed rounded outward, so
//! the printed interval always contains the computed one.
//!
//! # Data (`gough-report/1`)
//!
//! ```text
//! schema       "gough-report/1"             (a different value is an error)
//! title        string
//! robot        {name, legs: [{base: [x,y,z], platform: [x,y,z], stroke: [lo,hi]}; 6]}
//! orientation  {label, matrix: [[r11,r12,r13], [r21,..], [r31,..]]}   (rows)
//! region       [x0,x1,y0,y1,z0,z1]                                    (mm)
//! workspace    {eps, method, counts: {inner, outer, boundary, pending},
//!               volume: {inner, inner_plus_boundary}, elapsed_s,
//!               boundary: [box], inner: [box]}
//! singularity  {eps, method, counts, elapsed_s, boundary: [box]} | null
//! msfs         {center: [x,y,z], radius: {lo, hi}, active: [string],
//!               touching_points: [[x,y,z]], method, elapsed_s} | null
//! slices       [{title, svg: "<svg ...>...</svg>"}]
//! timings      {workspace_s, singularity_s, msfs_s}
//! ```
//!
//! A box is `[x0,x1,y0,y1,z0,z1]` in mm. The ball is drawn with radius
//! `radius.lo`; the robot layer shows the legs with the platform at the ball
//! centre (or the centre of the data) in the given orientation.
//!
//! # Page
//!
//! The canvas is `#view`; layer checkboxes are `#toggle-ws-boundary`,
//! `#toggle-ws-inner` (off by default), `#toggle-singular`, `#toggle-msfs`,
//! `#toggle-points`, `#toggle-robot` (off by default) and `#toggle-axes`; the
//! summary table is `#summary` and the slices are in `#slices`. The viewer
//! sets `window.__goughReady = true` after its first frame and exposes
//! `window.__gough = {layers, renderer, scene, camera, controls, render}`
//! (`layers.wsBoundary`, `wsInner`, `singular`, `msfs`, `points`, `robot`,
//! `axes`, each a three.js object with `visible`). A Content-Security-Policy
//! forbids every network load.

use serde_json::{Map, Value};
use std::fmt::Write as _;
use std::path::Path;
use thiserror::Error;

/// The schema identifier this crate renders.
pub const SCHEMA: &str = "gough-report/1";

/// The minified viewer bundle (three.js included) inlined into every report.
pub const VIEWER_JS: &str = include_str!("../assets/viewer.min.js");

/// three.js's licence; its notice is reproduced in every report.
pub const THREE_LICENSE: &str = include_str!("../assets/THREE-LICENSE");

/// Why a report could not be rendered or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The top-level value is not a JSON object.
    #[error("report data must be a JSON object, found {0}")]
    NotAnObject(&'static str),
    /// `schema` names another format.
    #[error("report data has schema {found:?}, this renderer understands \"{SCHEMA}\"")]
    Schema { found: String },
    /// A field has the wrong shape (`path` is like `workspace.boundary[12]`).
    #[error("report data field `{path}`: {problem}")]
    Invalid { path: String, problem: String },
    /// Serialising the data failed.
    #[error("cannot serialise report data: {0}")]
    Json(#[from] serde_json::Error),
    /// Writing the HTML file failed.
    #[error("cannot write report to {path}: {source}{hint}")]
    Io {
        path: String,
        hint: String,
        #[source]
        source: std::io::Error,
    },
}

fn invalid(path: impl Into<String>, problem: impl Into<String>) -> ReportError {
    ReportError::Invalid {
        path: path.into(),
        problem: problem.into(),
    }
}

/// Renders the report as one self-contained HTML document.
///
/// # Errors
/// [`ReportError`] when `data` is not a `gough-report/1` object or one of its
/// fields has the wrong shape (boxes must be `[x0,x1,y0,y1,z0,z1]` with
/// `x0 <= x1` etc., points `[x,y,z]`, slices `{title, svg}` with an `<svg>`
/// document that references nothing external).
pub fn render_html(data: &Value) -> Result<String, ReportError> {
    let root = match data {
        Value::Object(m) => m,
        other => return Err(ReportError::NotAnObject(kind(other))),
    };
    validate(root)?;
    let doc = Doc::new(root);

    let json = escape_json_for_script(&serde_json::to_string(data)?);
    let js = escape_js_for_script(VIEWER_JS);

    let title = doc.title();
    let mut h = String::with_capacity(json.len() + js.len() + 32 * 1024);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:; \
         base-uri 'none'; form-action 'none'\">\n",
    );
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(
        h,
        "<meta name=\"generator\" content=\"gough-report {}\">",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(h, "<title>{}</title>", esc(&title));
    h.push_str("<style>\n");
    h.push_str(CSS);
    h.push_str("</style>\n</head>\n<body>\n");

    // Header.
    h.push_str("<header>\n");
    let _ = writeln!(h, "<h1>{}</h1>", esc(&title));
    let _ = writeln!(h, "<p class=\"sub\">{}</p>", esc(&doc.subtitle()));
    h.push_str("</header>\n<main>\n");

    // 3D view and layer toggles.
    h.push_str("<section id=\"viewer\" aria-label=\"3D view\">\n");
    h.push_str(
        "<div id=\"view-wrap\"><canvas id=\"view\" aria-label=\"3D view of the results\"></canvas>",
    );
    h.push_str(
        "<div id=\"view-msg\" hidden></div>\
         <noscript><div class=\"noscript\">The 3D view needs JavaScript; the summary and slices below are complete.</div></noscript></div>\n",
    );
    h.push_str("<aside id=\"panel\">\n<fieldset id=\"layers\"><legend>Layers</legend>\n");
    for t in doc.toggles() {
        let _ = writeln!(
            h,
            "<label{cls}><input type=\"checkbox\" id=\"{id}\"{checked}{disabled}> <span class=\"swatch {sw}\"></span>{label} <span class=\"n\">{note}</span></label>",
            cls = if t.available { "" } else { " class=\"off\"" },
            id = t.id,
            checked = if t.checked && t.available { " checked" } else { "" },
            disabled = if t.available { "" } else { " disabled" },
            sw = t.swatch,
            label = esc(t.label),
            note = esc(&t.note),
        );
    }
    h.push_str("</fieldset>\n<fieldset id=\"views\"><legend>View</legend>\n");
    for (v, label) in [
        ("iso", "Reset"),
        ("top", "Top"),
        ("front", "Front"),
        ("side", "Side"),
    ] {
        let _ = write!(
            h,
            "<button type=\"button\" data-view=\"{v}\">{label}</button>"
        );
    }
    h.push_str(
        "\n</fieldset>\n<p class=\"hint\">Drag to rotate, right-drag or shift-drag to pan, wheel to zoom. \
         Boundary boxes are coloured by height.</p>\n</aside>\n</section>\n",
    );

    // Summary.
    h.push_str(
        "<section id=\"summary-section\">\n<h2>Summary</h2>\n<table id=\"summary\">\n<tbody>\n",
    );
    for row in doc.summary_rows() {
        let _ = writeln!(
            h,
            "<tr><th scope=\"row\">{}</th><td>{}</td></tr>",
            esc(&row.0),
            row.1
        );
    }
    h.push_str("</tbody>\n</table>\n</section>\n");

    // Slices.
    h.push_str("<section id=\"slices\">\n<h2>Slices</h2>\n");
    let slices = doc.slices();
    if slices.is_empty() {
        h.push_str("<p class=\"none\">No slices in this report.</p>\n");
    } else {
        h.push_str("<div class=\"slice-grid\">\n");
        for (title, svg) in slices {
            let _ = writeln!(
                h,
                "<figure class=\"slice\"><div class=\"svg\">{svg}</div><figcaption>{}</figcaption></figure>",
                esc(&title)
            );
        }
        h.push_str("</div>\n");
    }
    h.push_str("</section>\n</main>\n");

    // Footer with the three.js notice (MIT: the notice travels with the code).
    h.push_str("<footer>\n");
    let _ = writeln!(
        h,
        "<p>Schema <code>{}</code>. Generated by gough-report {}. The 3D view works offline.</p>",
        esc(doc.schema()),
        env!("CARGO_PKG_VERSION")
    );
    h.push_str("<details><summary>three.js licence (MIT)</summary><pre>");
    h.push_str(&esc(THREE_LICENSE));
    h.push_str("</pre></details>\n</footer>\n");

    h.push_str("<script id=\"gough-data\" type=\"application/json\">");
    h.push_str(&json);
    h.push_str("</script>\n<script>");
    h.push_str(&js);
    h.push_str("</script>\n</body>\n</html>\n");
    Ok(h)
}

/// Renders the report and writes it to `path`.
///
/// # Errors
/// As [`render_html`], and [`ReportError::Io`] (naming the path, and the
/// missing directory if that is the cause) when the file cannot be written.
pub fn write_html(path: impl AsRef<Path>, data: &Value) -> Result<(), ReportError> {
    let path = path.as_ref();
    let html = render_html(data)?;
    std::fs::write(path, html).map_err(|source| {
        let hint = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() && !p.is_dir() => {
                format!(" (directory {} does not exist)", p.display())
            }
            _ if path.is_dir() => " (the path is a directory)".to_string(),
            _ => String::new(),
        };
        ReportError::Io {
            path: path.display().to_string(),
            hint,
            source,
        }
    })
}

// ---------------------------------------------------------------------------
// Escaping.

/// Escapes text for HTML element content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// Makes serialised JSON safe inside `<script type="application/json">`:
/// `</` becomes `<\/` (so no `</script` closes the element) and `<!--`
/// becomes `\u003c!--` (so the parser never enters the escaped state). Both
/// only occur inside JSON strings, where the replacements mean the same.
fn escape_json_for_script(json: &str) -> String {
    json.replace("<!--", "\\u003c!--").replace("</", "<\\/")
}

/// Replaces every `</script` (any case) in JavaScript source by `<\/script`,
/// which means the same inside string, template and regex literals, the only
/// places it can occur in valid code.
fn escape_js_for_script(js: &str) -> String {
    let needle = b"</script";
    let bytes = js.as_bytes();
    let mut out = String::with_capacity(js.len());
    let mut last = 0;
    let mut i = 0;
    while i + needle.len() <= bytes.len() {
        if bytes[i] == b'<' && bytes[i..i + needle.len()].eq_ignore_ascii_case(needle) {
            out.push_str(&js[last..i]);
            out.push_str("<\\/");
            last = i + 2;
            i += needle.len();
        } else {
            i += 1;
        }
    }
    out.push_str(&js[last..]);
    out
}

// ---------------------------------------------------------------------------
// Validation.

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// `Some(v)` unless the key is absent or `null`.
fn opt<'a>(m: &'a Map<String, Value>, key: &str) -> Option<&'a Value> {
    m.get(key).filter(|v| !v.is_null())
}

fn check_numbers(v: &Value, n: usize, path: &str) -> Result<Vec<f64>, ReportError> {
    let a = v.as_array().ok_or_else(|| {
        invalid(
            path,
            format!("expected an array of {n} numbers, found {}", kind(v)),
        )
    })?;
    if a.len() != n {
        return Err(invalid(
            path,
            format!("expected {n} numbers, found {}", a.len()),
        ));
    }
    a.iter()
        .map(|x| {
            x.as_f64()
                .filter(|f| f.is_finite())
                .ok_or_else(|| invalid(path, format!("expected finite numbers, found {}", kind(x))))
        })
        .collect()
}

fn check_box(v: &Value, path: &str) -> Result<(), ReportError> {
    let b = check_numbers(v, 6, path)?;
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        if b[2 * k] > b[2 * k + 1] {
            return Err(invalid(
                path,
                format!("{axis} interval [{}, {}] is empty", b[2 * k], b[2 * k + 1]),
            ));
        }
    }
    Ok(())
}

fn check_boxes(section: &Map<String, Value>, key: &str, prefix: &str) -> Result<(), ReportError> {
    if let Some(v) = opt(section, key) {
        let path = format!("{prefix}.{key}");
        let a = v.as_array().ok_or_else(|| {
            invalid(
                &path,
                format!("expected an array of boxes, found {}", kind(v)),
            )
        })?;
        for (i, b) in a.iter().enumerate() {
            check_box(b, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

fn check_object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, ReportError> {
    v.as_object().ok_or_else(|| {
        invalid(
            path,
            format!("expected an object or null, found {}", kind(v)),
        )
    })
}

fn validate(root: &Map<String, Value>) -> Result<(), ReportError> {
    if let Some(s) = opt(root, "schema") {
        match s.as_str() {
            Some(SCHEMA) => {}
            Some(other) => {
                return Err(ReportError::Schema {
                    found: other.to_string(),
                })
            }
            None => {
                return Err(invalid(
                    "schema",
                    format!("expected a string, found {}", kind(s)),
                ))
            }
        }
    }
    if let Some(r) = opt(root, "region") {
        check_box(r, "region")?;
    }
    if let Some(robot) = opt(root, "robot") {
        let robot = check_object(robot, "robot")?;
        if let Some(legs) = opt(robot, "legs") {
            let legs = legs
                .as_array()
                .ok_or_else(|| invalid("robot.legs", "expected an array of legs"))?;
            for (i, leg) in legs.iter().enumerate() {
                let p = format!("robot.legs[{i}]");
                let leg = check_object(leg, &p)?;
                for (key, n) in [("base", 3), ("platform", 3), ("stroke", 2)] {
                    if let Some(v) = opt(leg, key) {
                        check_numbers(v, n, &format!("{p}.{key}"))?;
                    }
                }
            }
        }
    }
    if let Some(o) = opt(root, "orientation") {
        let o = check_object(o, "orientation")?;
        if let Some(m) = opt(o, "matrix") {
            let rows = m
                .as_array()
                .filter(|r| r.len() == 3)
                .ok_or_else(|| invalid("orientation.matrix", "expected 3 rows of 3 numbers"))?;
            for (i, r) in rows.iter().enumerate() {
                check_numbers(r, 3, &format!("orientation.matrix[{i}]"))?;
            }
        }
    }
    if let Some(ws) = opt(root, "workspace") {
        let ws = check_object(ws, "workspace")?;
        check_boxes(ws, "boundary", "workspace")?;
        check_boxes(ws, "inner", "workspace")?;
    }
    if let Some(s) = opt(root, "singularity") {
        let s = check_object(s, "singularity")?;
        check_boxes(s, "boundary", "singularity")?;
    }
    if let Some(m) = opt(root, "msfs") {
        let m = check_object(m, "msfs")?;
        if let Some(c) = opt(m, "center") {
            check_numbers(c, 3, "msfs.center")?;
        }
        if let Some(r) = opt(m, "radius") {
            let r = check_object(r, "msfs.radius")?;
            let lo = opt(r, "lo").and_then(Value::as_f64);
            let hi = opt(r, "hi").and_then(Value::as_f64);
            if let (Some(lo), Some(hi)) = (lo, hi) {
                if lo > hi {
                    return Err(invalid("msfs.radius", format!("lo {lo} > hi {hi}")));
                }
            }
        }
        if let Some(p) = opt(m, "touching_points") {
            let a = p
                .as_array()
                .ok_or_else(|| invalid("msfs.touching_points", "expected an array of points"))?;
            for (i, q) in a.iter().enumerate() {
                check_numbers(q, 3, &format!("msfs.touching_points[{i}]"))?;
            }
        }
    }
    if let Some(sl) = opt(root, "slices") {
        let a = sl
            .as_array()
            .ok_or_else(|| invalid("slices", format!("expected an array, found {}", kind(sl))))?;
        for (i, s) in a.iter().enumerate() {
            let p = format!("slices[{i}]");
            let s = check_object(s, &p)?;
            let svg = opt(s, "svg")
                .and_then(Value::as_str)
                .ok_or_else(|| invalid(format!("{p}.svg"), "expected an SVG document string"))?;
            clean_svg(svg).map_err(|e| invalid(format!("{p}.svg"), e))?;
        }
    }
    Ok(())
}

/// Strips an XML declaration, comments and a doctype before `<svg`, and checks
/// the document is one `<svg>` element that loads nothing and runs nothing.
fn clean_svg(svg: &str) -> Result<&str, String> {
    let mut s = svg.trim();
    loop {
        if s.starts_with("<?") {
            s = s[s.find("?>").ok_or("unterminated <? ... ?> declaration")? + 2..].trim_start();
        } else if s.starts_with("<!--") {
            s = s[s.find("-->").ok_or("unterminated comment")? + 3..].trim_start();
        } else if s.len() >= 9 && s[..9].eq_ignore_ascii_case("<!doctype") {
            s = s[s.find('>').ok_or("unterminated doctype")? + 1..].trim_start();
        } else {
            break;
        }
    }
    if !s.starts_with("<svg") || !s.ends_with("</svg>") {
        return Err("expected an <svg ...>...</svg> document".into());
    }
    let lower = s.to_ascii_lowercase();
    let compact: String = lower.chars().filter(|c| !c.is_whitespace()).collect();
    for bad in ["<script", "<foreignobject", "@import", "<!entity"] {
        if compact.contains(bad) {
            return Err(format!("SVG must not contain `{bad}`"));
        }
    }
    for bad in [
        "href=\"http",
        "href='http",
        "href=\"//",
        "href='//",
        "src=\"http",
        "src='http",
        "url(http",
        "url('http",
        "url(\"http",
        "url(//",
    ] {
        if compact.contains(bad) {
            return Err("SVG must not reference external resources (the report is offline)".into());
        }
    }
    Ok(s)
}

// ---------------------------------------------------------------------------
// Number formatting.

#[derive(Clone, Copy, PartialEq, Eq)]
enum Round {
    Nearest,
    Down,
    Up,
}

/// `v` with at most `sig` significant digits, rounded as asked; plain
/// decimals for moderate magnitudes, `a.bc × 10ⁿ` otherwise.
fn fmt_sig(v: f64, sig: usize, round: Round) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "NaN".into()
        } else if v > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let sig = sig.clamp(1, 17);
    // Nearest rounding through the exact formatter, then one step outward if
    // that moved the value the wrong way.
    let s = format!("{:.*e}", sig - 1, v);
    let (mant, exp) = s.split_once('e').expect("exponent form");
    let mut exp: i32 = exp.parse().expect("exponent");
    let neg = mant.starts_with('-');
    let digits: String = mant.chars().filter(char::is_ascii_digit).collect();
    let mut m: i64 = digits.parse().expect("mantissa digits");
    let back: f64 = s.parse().expect("round trip");
    let step_away = match round {
        Round::Nearest => 0,
        Round::Down if back > v => -1,
        Round::Up if back < v => 1,
        _ => 0,
    };
    if step_away != 0 {
        // Work on |v|: "down" for a negative value is "away from zero".
        m += if neg { -step_away } else { step_away };
    }
    let mut scale = exp - (sig as i32 - 1);
    if m != 0 && m.to_string().len() < sig {
        // Stepped below a power of ten (e.g. 100000 -> 99999): keep `sig` digits.
        m = m * 10 + 9;
        scale -= 1;
    }
    // Value is ±m × 10^scale. Drop trailing zeros.
    while m != 0 && m % 10 == 0 {
        m /= 10;
        scale += 1;
    }
    if m == 0 {
        return "0".into();
    }
    let mdig = m.to_string();
    exp = scale + mdig.len() as i32 - 1;
    let sign = if neg { "−" } else { "" };
    if (-4..6).contains(&exp) {
        let s = if scale >= 0 {
            format!("{mdig}{}", "0".repeat(scale as usize))
        } else {
            let point = mdig.len() as i32 + scale;
            if point > 0 {
                format!("{}.{}", &mdig[..point as usize], &mdig[point as usize..])
            } else {
                format!("0.{}{mdig}", "0".repeat((-point) as usize))
            }
        };
        format!("{sign}{s}")
    } else {
        let mant = if mdig.len() > 1 {
            format!("{}.{}", &mdig[..1], &mdig[1..])
        } else {
            mdig
        };
        format!("{sign}{mant} × 10{}", superscript(exp))
    }
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

fn num(v: f64) -> String {
    fmt_sig(v, 6, Round::Nearest)
}

/// `[lo, hi]` rounded outward to 6 significant digits.
fn bracket(lo: f64, hi: f64) -> String {
    format!(
        "[{}, {}]",
        fmt_sig(lo, 6, Round::Down),
        fmt_sig(hi, 6, Round::Up)
    )
}

fn count(v: &Value) -> String {
    match v.as_u64() {
        Some(n) => {
            let s = n.to_string();
            let mut o = String::new();
            for (i, c) in s.chars().enumerate() {
                if i > 0 && (s.len() - i) % 3 == 0 {
                    o.push('\u{202f}');
                }
                o.push(c);
            }
            o
        }
        None => v.as_f64().map_or_else(|| "?".into(), num),
    }
}

fn seconds(v: f64) -> String {
    format!("{} s", fmt_sig(v, 3, Round::Nearest))
}

// ---------------------------------------------------------------------------
// Page content.

struct Toggle {
    id: &'static str,
    label: &'static str,
    swatch: &'static str,
    note: String,
    checked: bool,
    available: bool,
}

struct Doc<'a> {
    root: &'a Map<String, Value>,
}

fn obj<'a>(m: &'a Map<String, Value>, key: &str) -> Option<&'a Map<String, Value>> {
    opt(m, key).and_then(Value::as_object)
}

fn f(m: &Map<String, Value>, key: &str) -> Option<f64> {
    opt(m, key).and_then(Value::as_f64)
}

fn s<'a>(m: &'a Map<String, Value>, key: &str) -> Option<&'a str> {
    opt(m, key).and_then(Value::as_str)
}

fn vec_of(v: &Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(Value::as_f64).collect()
}

fn point(v: &Value) -> String {
    vec_of(v).map_or_else(
        || "?".into(),
        |p| {
            format!(
                "({})",
                p.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")
            )
        },
    )
}

fn len_of(m: Option<&Map<String, Value>>, key: &str) -> usize {
    m.and_then(|m| opt(m, key))
        .and_then(Value::as_array)
        .map_or(0, Vec::len)
}

impl<'a> Doc<'a> {
    fn new(root: &'a Map<String, Value>) -> Self {
        Doc { root }
    }

    fn schema(&self) -> &str {
        s(self.root, "schema").unwrap_or(SCHEMA)
    }

    fn title(&self) -> String {
        s(self.root, "title").map_or_else(|| "gough report".to_string(), str::to_string)
    }

    fn subtitle(&self) -> String {
        let mut parts = Vec::new();
        if let Some(n) = obj(self.root, "robot").and_then(|r| s(r, "name")) {
            parts.push(format!("robot {n}"));
        }
        if let Some(l) = obj(self.root, "orientation").and_then(|o| s(o, "label")) {
            parts.push(format!("orientation {l}"));
        }
        if let Some(w) = obj(self.root, "workspace") {
            if let Some(e) = f(w, "eps") {
                parts.push(format!("workspace ε = {} mm", num(e)));
            }
        }
        if parts.is_empty() {
            parts.push("certified interval analysis of a Gough–Stewart robot".into());
        }
        parts.join(" · ")
    }

    fn toggles(&self) -> Vec<Toggle> {
        let ws = obj(self.root, "workspace");
        let sing = obj(self.root, "singularity");
        let msfs = obj(self.root, "msfs");
        let nb = len_of(ws, "boundary");
        let ni = len_of(ws, "inner");
        let ns = len_of(sing, "boundary");
        let np = len_of(msfs, "touching_points");
        let has_ball = msfs
            .and_then(|m| obj(m, "radius"))
            .and_then(|r| f(r, "lo"))
            .is_some_and(|r| r > 0.0)
            && msfs.and_then(|m| opt(m, "center")).is_some();
        let has_robot = obj(self.root, "robot")
            .and_then(|r| opt(r, "legs"))
            .and_then(Value::as_array)
            .is_some_and(|l| !l.is_empty());
        let boxes = |n: usize| {
            if n == 0 {
                "none".to_string()
            } else {
                format!("{} boxes", count(&Value::from(n)))
            }
        };
        vec![
            Toggle {
                id: "toggle-ws-boundary",
                label: "Workspace boundary",
                swatch: "sw-boundary",
                note: boxes(nb),
                checked: true,
                available: nb > 0,
            },
            Toggle {
                id: "toggle-ws-inner",
                label: "Workspace inner",
                swatch: "sw-inner",
                note: boxes(ni),
                checked: false,
                available: ni > 0,
            },
            Toggle {
                id: "toggle-singular",
                label: "Singular boxes",
                swatch: "sw-singular",
                note: if sing.is_none() {
                    "not computed".into()
                } else {
                    boxes(ns)
                },
                checked: true,
                available: ns > 0,
            },
            Toggle {
                id: "toggle-msfs",
                label: "MSFS ball",
                swatch: "sw-ball",
                note: if has_ball {
                    "radius lo".into()
                } else {
                    "not computed".into()
                },
                checked: true,
                available: has_ball,
            },
            Toggle {
                id: "toggle-points",
                label: "Touching points",
                swatch: "sw-points",
                note: if np == 0 {
                    "none".into()
                } else {
                    np.to_string()
                },
                checked: true,
                available: np > 0,
            },
            Toggle {
                id: "toggle-robot",
                label: "Robot",
                swatch: "sw-robot",
                note: if has_ball {
                    "at ball centre".into()
                } else {
                    "at data centre".into()
                },
                checked: false,
                available: has_robot,
            },
            Toggle {
                id: "toggle-axes",
                label: "Axes (mm)",
                swatch: "sw-axes",
                note: String::new(),
                checked: true,
                available: true,
            },
        ]
    }

    /// Rows of (header text, cell HTML).
    fn summary_rows(&self) -> Vec<(String, String)> {
        let r = self.root;
        let mut rows: Vec<(String, String)> = Vec::new();

        if let Some(robot) = obj(r, "robot") {
            let name = s(robot, "name").unwrap_or("(unnamed)");
            let legs = opt(robot, "legs").and_then(Value::as_array);
            let mut cell = esc(name);
            if let Some(legs) = legs {
                let _ = write!(
                    cell,
                    " <details><summary>{} legs</summary><table class=\"legs\"><thead><tr><th>leg</th><th>base a<sub>i</sub> (mm)</th><th>platform b<sub>i</sub> (mm)</th><th>stroke [ρ<sub>min</sub>, ρ<sub>max</sub>] (mm)</th></tr></thead><tbody>",
                    legs.len()
                );
                for (i, leg) in legs.iter().enumerate() {
                    let get = |k: &str| leg.get(k).filter(|v| !v.is_null());
                    let stroke = get("stroke")
                        .and_then(vec_of)
                        .filter(|v| v.len() == 2)
                        .map_or_else(|| "?".into(), |v| format!("[{}, {}]", num(v[0]), num(v[1])));
                    let _ = write!(
                        cell,
                        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                        i + 1,
                        get("base").map_or_else(|| "?".into(), point),
                        get("platform").map_or_else(|| "?".into(), point),
                        stroke
                    );
                }
                cell.push_str("</tbody></table></details>");
            }
            rows.push(("Robot".into(), cell));
        }

        if let Some(o) = obj(r, "orientation") {
            let mut cell = esc(s(o, "label").unwrap_or("(unlabelled)"));
            if let Some(m) = opt(o, "matrix").and_then(Value::as_array) {
                cell.push_str(" <span class=\"matrix\">");
                for row in m {
                    cell.push_str(&esc(&point(row).replace(['(', ')'], "")));
                    cell.push_str("<br>");
                }
                cell.push_str("</span>");
            }
            rows.push(("Orientation".into(), cell));
        }

        if let Some(b) = opt(r, "region").and_then(vec_of).filter(|b| b.len() == 6) {
            rows.push((
                "Region".into(),
                format!(
                    "x ∈ [{}, {}], y ∈ [{}, {}], z ∈ [{}, {}] mm",
                    num(b[0]),
                    num(b[1]),
                    num(b[2]),
                    num(b[3]),
                    num(b[4]),
                    num(b[5])
                ),
            ));
        }

        match obj(r, "workspace") {
            Some(ws) => {
                rows.push(("Workspace paving".into(), esc(&method_line(ws))));
                if let Some(c) = obj(ws, "counts") {
                    rows.push(("Workspace boxes".into(), counts_line(c)));
                }
                if let Some(v) = obj(ws, "volume") {
                    let lo = f(v, "inner");
                    let hi = f(v, "inner_plus_boundary");
                    let cell = match (lo, hi) {
                        (Some(lo), Some(hi)) => {
                            let mut c = format!("{} mm³", bracket(lo, hi));
                            if hi > 0.0 {
                                let _ = write!(
                                    c,
                                    " <span class=\"n\">(inner = {} % of inner + boundary)</span>",
                                    fmt_sig(100.0 * lo / hi, 3, Round::Down)
                                );
                            }
                            c
                        }
                        (Some(lo), None) => format!("≥ {} mm³", fmt_sig(lo, 6, Round::Down)),
                        (None, Some(hi)) => format!("≤ {} mm³", fmt_sig(hi, 6, Round::Up)),
                        (None, None) => "?".into(),
                    };
                    rows.push(("Certified volume".into(), cell));
                }
            }
            None => rows.push((
                "Workspace".into(),
                "<span class=\"none\">not computed</span>".into(),
            )),
        }

        match obj(r, "singularity") {
            Some(sg) => {
                rows.push(("Singularity cover".into(), esc(&method_line(sg))));
                if let Some(c) = obj(sg, "counts") {
                    rows.push(("Singularity boxes".into(), counts_line(c)));
                }
            }
            None => rows.push((
                "Singularity".into(),
                "<span class=\"none\">not computed</span>".into(),
            )),
        }

        match obj(r, "msfs") {
            Some(m) => {
                if let Some(c) = opt(m, "center") {
                    rows.push(("MSFS centre".into(), format!("{} mm", esc(&point(c)))));
                }
                if let Some(rad) = obj(m, "radius") {
                    let cell = match (f(rad, "lo"), f(rad, "hi")) {
                        (Some(lo), Some(hi)) => format!("{} mm", bracket(lo, hi)),
                        (Some(lo), None) => format!("≥ {} mm", fmt_sig(lo, 6, Round::Down)),
                        (None, Some(hi)) => format!("≤ {} mm", fmt_sig(hi, 6, Round::Up)),
                        (None, None) => "?".into(),
                    };
                    rows.push(("MSFS radius".into(), cell));
                }
                if let Some(a) = opt(m, "active").and_then(Value::as_array) {
                    let items: Vec<String> = a
                        .iter()
                        .map(|x| {
                            esc(x
                                .as_str()
                                .map_or_else(|| x.to_string(), str::to_string)
                                .as_str())
                        })
                        .collect();
                    let cell = if items.is_empty() {
                        "none".into()
                    } else {
                        items.join("; ")
                    };
                    rows.push(("Active constraints".into(), cell));
                }
                let mut line = Vec::new();
                if let Some(me) = s(m, "method") {
                    line.push(format!("method {me}"));
                }
                let np = len_of(Some(m), "touching_points");
                if np > 0 {
                    line.push(format!(
                        "{np} touching point{}",
                        if np == 1 { "" } else { "s" }
                    ));
                }
                if let Some(t) = f(m, "elapsed_s") {
                    line.push(seconds(t));
                }
                if !line.is_empty() {
                    rows.push(("MSFS".into(), esc(&line.join(", "))));
                }
            }
            None => rows.push((
                "MSFS".into(),
                "<span class=\"none\">not computed</span>".into(),
            )),
        }

        if let Some(t) = obj(r, "timings") {
            let mut parts = Vec::new();
            let mut total = 0.0;
            for (k, label) in [
                ("workspace_s", "workspace"),
                ("singularity_s", "singularity"),
                ("msfs_s", "MSFS"),
            ] {
                if let Some(v) = f(t, k) {
                    parts.push(format!("{label} {}", seconds(v)));
                    total += v;
                }
            }
            for (k, v) in t {
                if !["workspace_s", "singularity_s", "msfs_s"].contains(&k.as_str()) {
                    if let Some(v) = v.as_f64() {
                        parts.push(format!("{} {}", k.trim_end_matches("_s"), seconds(v)));
                        total += v;
                    }
                }
            }
            if parts.len() > 1 {
                parts.push(format!("total {}", seconds(total)));
            }
            if !parts.is_empty() {
                rows.push(("Timings".into(), esc(&parts.join(", "))));
            }
        }
        rows
    }

    fn slices(&self) -> Vec<(String, &'a str)> {
        let Some(a) = opt(self.root, "slices").and_then(Value::as_array) else {
            return Vec::new();
        };
        a.iter()
            .enumerate()
            .filter_map(|(i, sl)| {
                let m = sl.as_object()?;
                let svg = clean_svg(s(m, "svg")?).ok()?;
                let title =
                    s(m, "title").map_or_else(|| format!("slice {}", i + 1), str::to_string);
                Some((title, svg))
            })
            .collect()
    }
}

fn method_line(m: &Map<String, Value>) -> String {
    let mut parts = Vec::new();
    if let Some(me) = s(m, "method") {
        parts.push(format!("method {me}"));
    }
    if let Some(e) = f(m, "eps") {
        parts.push(format!("ε = {} mm", num(e)));
    }
    if let Some(t) = f(m, "elapsed_s") {
        parts.push(seconds(t));
    }
    if parts.is_empty() {
        "(no details)".into()
    } else {
        parts.join(", ")
    }
}

fn counts_line(c: &Map<String, Value>) -> String {
    let order = ["inner", "boundary", "outer", "pending"];
    let mut parts: Vec<String> = order
        .iter()
        .filter_map(|k| opt(c, k).map(|v| format!("{} {}", esc(k), count(v))))
        .collect();
    for (k, v) in c {
        if !order.contains(&k.as_str()) && !v.is_null() {
            parts.push(format!("{} {}", esc(k), count(v)));
        }
    }
    parts.join(", ")
}

const CSS: &str = r#":root{color-scheme:light;--fg:#1d2330;--muted:#5b6472;--line:#d9dde3;--bg:#ffffff;--panel:#f5f6f8;--accent:#2f6fd6}
*{box-sizing:border-box}
html,body{margin:0;padding:0;background:var(--bg);color:var(--fg);font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif}
header{padding:14px 24px 6px;border-bottom:1px solid var(--line)}
h1{font-size:1.35rem;margin:0 0 2px}
h2{font-size:1.1rem;margin:22px 0 8px}
.sub{margin:0 0 6px;color:var(--muted)}
main{padding:12px 24px 8px;max-width:1500px}
#viewer{display:flex;gap:14px;align-items:stretch;flex-wrap:wrap}
#view-wrap{position:relative;flex:1 1 640px;min-width:320px;height:min(72vh,760px);min-height:360px;border:1px solid var(--line);border-radius:6px;overflow:hidden;background:var(--panel)}
#view{display:block;width:100%;height:100%;touch-action:none;cursor:grab}
#view:active{cursor:grabbing}
#view-msg,.noscript{position:absolute;inset:0;display:flex;align-items:center;justify-content:center;padding:24px;text-align:center;color:var(--muted);background:var(--panel)}
#view-msg[hidden]{display:none}
#panel{flex:0 0 300px;display:flex;flex-direction:column;gap:10px}
fieldset{border:1px solid var(--line);border-radius:6px;margin:0;padding:8px 12px 10px}
legend{font-weight:600;padding:0 4px}
#layers label{display:flex;align-items:center;gap:6px;padding:3px 0;cursor:pointer}
#layers label.off{color:#9aa1ab;cursor:default}
#layers .n{margin-left:auto;padding-left:8px;white-space:nowrap;color:var(--muted);font-size:.85em;font-variant-numeric:tabular-nums}
.swatch{display:inline-block;width:14px;height:14px;border-radius:3px;border:1px solid rgba(0,0,0,.25);flex:none}
.sw-boundary{background:linear-gradient(135deg,#440154,#3b528b,#21918c,#5ec962,#fde725);opacity:.75}
.sw-inner{background:#3f9b5a}.sw-singular{background:#d62828}.sw-ball{background:#2f6fd6;opacity:.6;border-radius:50%}
.sw-points{background:#f2a900;border-radius:50%}.sw-robot{background:#6b7280}.sw-axes{background:linear-gradient(90deg,#e53935 33%,#43a047 33% 66%,#1e63d6 66%)}
#views button{font:inherit;margin:2px 4px 2px 0;padding:3px 10px;border:1px solid var(--line);border-radius:4px;background:#fff;cursor:pointer}
#views button:hover{border-color:var(--accent)}
.hint{color:var(--muted);font-size:.85em;margin:0}
table{border-collapse:collapse}
#summary{width:100%;max-width:1100px}
#summary th,#summary td{text-align:left;vertical-align:top;padding:5px 10px;border-bottom:1px solid var(--line)}
#summary th{width:190px;font-weight:600;white-space:nowrap}
#summary td{font-variant-numeric:tabular-nums}
table.legs{margin-top:6px;font-size:.9em}
table.legs th,table.legs td{padding:2px 10px 2px 0;border:none;width:auto}
.matrix{display:inline-block;vertical-align:top;margin-left:10px;font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,monospace;font-size:.85em;color:var(--muted)}
.none{color:var(--muted)}
details summary{cursor:pointer;color:var(--accent)}
.slice-grid{display:flex;flex-wrap:wrap;gap:16px}
.slice{margin:0;border:1px solid var(--line);border-radius:6px;padding:8px;background:#fff;max-width:100%}
.slice .svg svg{display:block;max-width:100%;height:auto}
.slice figcaption{text-align:center;color:var(--muted);margin-top:4px}
footer{padding:10px 24px 24px;color:var(--muted);font-size:.85em;border-top:1px solid var(--line);margin-top:24px}
footer pre{white-space:pre-wrap;font-size:.9em}
code{font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,monospace}
"#;

#[cfg(test)]
mod tests;
