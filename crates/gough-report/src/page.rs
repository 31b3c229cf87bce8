//! Assembly of the HTML page.

use crate::check::clean_svg;
use crate::error::{invalid, ReportError};
use crate::escape::{esc, escape_js_for_script, escape_json_for_script};
use crate::format::{
    bracket, bracket_mm, count, fmt_decimals9, fmt_sig, num, point, seconds, Round,
};
use crate::schema::{Counts, Msfs, Paving, ReportData, Timings};
use std::fmt::Write as _;
use std::path::Path;

/// The minified viewer bundle (three.js included) inlined into every report.
pub const VIEWER_JS: &str = include_str!("../assets/viewer.min.js");

/// three.js's licence; its notice is reproduced in every report.
pub const THREE_LICENSE: &str = include_str!("../assets/THREE-LICENSE");

/// The page's style sheet.
const CSS: &str = include_str!("../assets/report.css");

/// Renders the report as one self-contained HTML document.
///
/// # Errors
/// The errors of [`ReportData::check`] (schema, finite numbers, non-empty
/// boxes, six legs, clean SVG slices), and [`ReportError::Json`] if the data
/// cannot be serialised.
pub fn render_html(data: &ReportData) -> Result<String, ReportError> {
    data.check()?;
    // The boxes travel once, packed (exact, see `pack`); the JSON keeps the rest.
    let mut light = data.clone();
    let packed = crate::pack::base64(&crate::pack::take_and_pack(&mut light));
    let json = escape_json_for_script(&serde_json::to_string(&light)?);
    let js = escape_js_for_script(VIEWER_JS);

    let title = &data.title;
    let mut h = String::with_capacity(json.len() + packed.len() + js.len() + 32 * 1024);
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
    let _ = writeln!(h, "<title>{}</title>", esc(title));
    h.push_str("<style>\n");
    h.push_str(CSS);
    h.push_str("</style>\n</head>\n<body>\n");

    // Header.
    h.push_str("<header>\n");
    let _ = writeln!(h, "<h1>{}</h1>", esc(title));
    let _ = writeln!(h, "<p class=\"sub\">{}</p>", esc(&subtitle(data)));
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
    for t in toggles(data) {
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
    h.push_str("</fieldset>\n");
    if let Some((lo, hi)) = height_range(data) {
        let _ = writeln!(
            h,
            "<div id=\"colourbar\" title=\"Workspace boundary boxes are coloured by the height of their centre\">\
             <span class=\"cb-label\">boundary boxes by height z</span>\
             <div class=\"cb-ramp\"></div>\
             <span class=\"cb-lo\">{} mm</span><span class=\"cb-hi\">{} mm</span></div>",
            esc(&format_mm(lo)),
            esc(&format_mm(hi))
        );
    }
    h.push_str("<fieldset id=\"views\"><legend>View</legend>\n");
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
        "\n</fieldset>\n<fieldset id=\"data\"><legend>Data</legend>\n\
         <button type=\"button\" id=\"download-json\" title=\"The report's data with every box at full precision\">Download JSON</button>",
    );
    h.push_str(
        "\n</fieldset>\n<p class=\"hint\">Drag to rotate, right-drag or shift-drag to pan, wheel to zoom. \
         Boundary boxes are coloured by height.</p>\n</aside>\n</section>\n",
    );

    // Summary.
    h.push_str(
        "<section id=\"summary-section\">\n<h2>Summary</h2>\n<table id=\"summary\">\n<tbody>\n",
    );
    for (header, cell) in summary_rows(data) {
        let _ = writeln!(
            h,
            "<tr><th scope=\"row\">{}</th><td>{cell}</td></tr>",
            esc(header)
        );
    }
    h.push_str("</tbody>\n</table>\n</section>\n");

    // Slices.
    h.push_str("<section id=\"slices\">\n<h2>Slices</h2>\n");
    if data.slices.is_empty() {
        h.push_str("<p class=\"none\">No slices in this report.</p>\n");
    } else {
        h.push_str("<div class=\"slice-grid\">\n");
        for (i, s) in data.slices.iter().enumerate() {
            // Checked above: the document is clean.
            let svg = clean_svg(&s.svg).map_err(|e| invalid(format!("slices[{i}].svg"), e))?;
            let caption = if s.title.is_empty() {
                format!("slice {}", i + 1)
            } else {
                s.title.clone()
            };
            let _ = writeln!(
                h,
                "<figure class=\"slice\"><div class=\"svg\">{svg}</div><figcaption>{}</figcaption></figure>",
                esc(&caption)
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
        esc(&data.schema),
        env!("CARGO_PKG_VERSION")
    );
    h.push_str("<details><summary>three.js licence (MIT)</summary><pre>");
    h.push_str(&esc(THREE_LICENSE));
    h.push_str("</pre></details>\n</footer>\n");

    h.push_str("<script id=\"gough-data\" type=\"application/json\">");
    h.push_str(&json);
    let _ = write!(
        h,
        "</script>\n<script id=\"{}\" type=\"application/octet-stream\">{packed}",
        crate::pack::BOXES_ID
    );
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
pub fn write_html(path: impl AsRef<Path>, data: &ReportData) -> Result<(), ReportError> {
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

struct Toggle {
    id: &'static str,
    label: &'static str,
    swatch: &'static str,
    note: String,
    checked: bool,
    available: bool,
}

fn subtitle(d: &ReportData) -> String {
    let mut parts = Vec::new();
    if let Some(r) = &d.robot {
        parts.push(format!("robot {}", r.name));
    }
    match (&d.orientation_set, &d.orientation) {
        (Some(set), _) => parts.push(match &set.mode {
            Some(m) => format!("{m} workspace over {}", set.label),
            None => format!("orientation set {}", set.label),
        }),
        (None, Some(o)) => parts.push(format!("orientation {}", o.label)),
        (None, None) => {}
    }
    if let Some(w) = &d.workspace {
        parts.push(format!("workspace ε = {} mm", num(w.eps)));
    }
    if parts.is_empty() {
        parts.push("certified interval analysis of a Gough–Stewart robot".into());
    }
    parts.join(" · ")
}

/// The MSFS has a ball to draw: a centre and a positive radius.
fn has_ball(m: Option<&Msfs>) -> bool {
    m.is_some_and(|m| m.center.is_some() && m.radius.is_some_and(|r| r.lo > 0.0))
}

fn toggles(d: &ReportData) -> Vec<Toggle> {
    let nb = d.workspace.as_ref().map_or(0, |w| w.boundary.len());
    let ni = d.workspace.as_ref().map_or(0, |w| w.inner.len());
    let ns = d.singularity.as_ref().map_or(0, |s| s.boundary.len());
    let np = d.msfs.as_ref().map_or(0, |m| m.touching_points.len());
    let ball = has_ball(d.msfs.as_ref());
    let has_robot = d.robot.as_ref().is_some_and(|r| !r.legs.is_empty());
    let boxes = |n: usize| {
        if n == 0 {
            "none".to_string()
        } else {
            format!("{} boxes", count(n as u64))
        }
    };
    let not_computed = |computed: bool, note: String| {
        if computed {
            note
        } else {
            "not computed".into()
        }
    };
    vec![
        Toggle {
            id: "toggle-ws-boundary",
            label: "Workspace boundary, undecided at ε",
            swatch: "sw-boundary",
            note: boxes(nb),
            checked: true,
            available: nb > 0,
        },
        Toggle {
            id: "toggle-ws-inner",
            label: "Workspace inner, proved inside",
            swatch: "sw-inner",
            note: boxes(ni),
            checked: false,
            available: ni > 0,
        },
        Toggle {
            id: "toggle-singular",
            label: "Singular boxes: det J may vanish",
            swatch: "sw-singular",
            note: not_computed(d.singularity.is_some(), boxes(ns)),
            checked: true,
            available: ns > 0,
        },
        Toggle {
            id: "toggle-msfs",
            label: "MSFS ball at its proved radius",
            swatch: "sw-ball",
            note: not_computed(ball, String::new()),
            checked: true,
            available: ball,
        },
        Toggle {
            id: "toggle-points",
            label: "Points where the ball touches a constraint",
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
            label: if ball {
                "Robot, posed at the ball's centre"
            } else {
                "Robot, posed at the centre of the data"
            },
            swatch: "sw-robot",
            note: String::new(),
            checked: false,
            available: has_robot,
        },
        Toggle {
            id: "toggle-axes",
            label: "Axes in mm",
            swatch: "sw-axes",
            note: String::new(),
            checked: true,
            available: true,
        },
    ]
}

const NOT_COMPUTED: &str = "<span class=\"none\">not computed</span>";

/// Rows of (header text, cell HTML).
fn summary_rows(d: &ReportData) -> Vec<(&'static str, String)> {
    let mut rows: Vec<(&'static str, String)> = Vec::new();

    if let Some(robot) = &d.robot {
        let mut cell = esc(&robot.name);
        let _ = write!(
            cell,
            " <details><summary>{} legs</summary><table class=\"legs\"><thead><tr><th>leg</th><th>base a<sub>i</sub> (mm)</th><th>platform b<sub>i</sub> (mm)</th><th>stroke [ρ<sub>min</sub>, ρ<sub>max</sub>] (mm)</th></tr></thead><tbody>",
            robot.legs.len()
        );
        for (i, leg) in robot.legs.iter().enumerate() {
            let _ = write!(
                cell,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>[{}, {}]</td></tr>",
                i + 1,
                point(&leg.base),
                point(&leg.platform),
                num(leg.stroke[0]),
                num(leg.stroke[1])
            );
        }
        cell.push_str("</tbody></table></details>");
        rows.push(("Robot", cell));
    }

    if let Some(set) = &d.orientation_set {
        let mut cell = esc(&set.label);
        match set.mode.as_deref() {
            Some("total") => cell.push_str(
                " <span class=\"n\">total workspace: the positions reachable with every \
                 orientation of the set (⋂<sub>Q</sub> W(Q))</span>",
            ),
            Some("inclusive") => cell.push_str(
                " <span class=\"n\">inclusive workspace: the positions reachable with some \
                 orientation of the set (⋃<sub>Q</sub> W(Q))</span>",
            ),
            _ => {}
        }
        rows.push(("Orientation set", cell));
    }

    if let Some(o) = &d.orientation {
        let mut cell = esc(&o.label);
        cell.push_str(" <span class=\"matrix\">");
        for row in &o.matrix {
            cell.push_str(&esc(&point(row).replace(['(', ')'], "")));
            cell.push_str("<br>");
        }
        cell.push_str("</span>");
        rows.push((
            if d.orientation_set.is_some() {
                "Orientation (midpoint of the set's enclosure)"
            } else {
                "Orientation"
            },
            cell,
        ));
    }

    if let Some(b) = &d.region {
        rows.push((
            "Region",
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

    match &d.workspace {
        Some(ws) => {
            rows.push(("Workspace paving", esc(&method_line(ws))));
            rows.push(("Workspace boxes", counts_line(&ws.counts)));
            let (lo, hi) = (ws.volume.inner, ws.volume.inner_plus_boundary);
            let mut cell = format!("{} mm³", bracket(lo, hi));
            if hi > 0.0 {
                let _ = write!(
                    cell,
                    " <span class=\"n\">(inner = {} % of inner + boundary)</span>",
                    fmt_sig(100.0 * lo / hi, 3, Round::Down)
                );
            }
            rows.push(("Certified volume", cell));
        }
        None => rows.push(("Workspace", NOT_COMPUTED.into())),
    }

    match &d.singularity {
        Some(sg) => {
            rows.push(("Singularity cover", esc(&method_line(sg))));
            rows.push(("Singularity boxes", counts_line(&sg.counts)));
        }
        None => rows.push(("Singularity", NOT_COMPUTED.into())),
    }

    match &d.msfs {
        Some(m) => msfs_rows(m, &mut rows),
        None => rows.push(("MSFS", NOT_COMPUTED.into())),
    }

    if let Some(t) = &d.timings {
        if let Some(cell) = timings_line(t) {
            rows.push(("Timings", esc(&cell)));
        }
    }
    for n in &d.notes {
        rows.push(("Note", esc(n)));
    }
    rows
}

fn msfs_rows(m: &Msfs, rows: &mut Vec<(&'static str, String)>) {
    match &m.center {
        Some(c) => rows.push(("MSFS centre", format!("{} mm", esc(&point(c))))),
        None if !m.feasible => rows.push((
            "MSFS centre",
            "<span class=\"none\">none: no point of the region is proved inside the workspace</span>"
                .into(),
        )),
        None => {}
    }
    if let Some(r) = &m.radius {
        let cell = match r.hi {
            Some(hi) => format!("{} mm", bracket_mm(r.lo, hi)),
            None => format!("≥ {} mm", fmt_decimals9(r.lo, Round::Down)),
        };
        rows.push(("MSFS radius", cell));
    }
    if !m.active.is_empty() {
        let items: Vec<String> = m.active.iter().map(|a| esc(a)).collect();
        rows.push(("Active constraints", items.join("; ")));
    }
    let mut line = vec![format!("method {}", m.method)];
    if let Some(t) = m.tol {
        line.push(format!("tol = {} mm", num(t)));
    }
    if let Some(e) = m.eps {
        line.push(format!("ε = {} mm", num(e)));
    }
    let np = m.touching_points.len();
    if np > 0 {
        line.push(format!(
            "{np} touching point{}",
            if np == 1 { "" } else { "s" }
        ));
    }
    if m.converged == Some(false) {
        line.push("not converged (budget reached)".into());
    }
    line.push(seconds(m.elapsed_s));
    rows.push(("MSFS", esc(&line.join(", "))));
    if let Some(n) = &m.note {
        rows.push(("MSFS note", esc(n)));
    }
}

fn timings_line(t: &Timings) -> Option<String> {
    let mut parts = Vec::new();
    let mut total = 0.0;
    for (v, label) in [
        (t.workspace_s, "workspace"),
        (t.singularity_s, "singularity"),
        (t.msfs_s, "MSFS"),
    ] {
        if let Some(v) = v {
            parts.push(format!("{label} {}", seconds(v)));
            total += v;
        }
    }
    if parts.len() > 1 {
        parts.push(format!("total {}", seconds(total)));
    }
    (!parts.is_empty()).then(|| parts.join(", "))
}

fn method_line(p: &Paving) -> String {
    format!(
        "method {}, ε = {} mm, {}",
        p.method,
        num(p.eps),
        seconds(p.elapsed_s)
    )
}

fn counts_line(c: &Counts) -> String {
    format!(
        "inner {}, boundary {}, outer {}, pending {}",
        count(c.inner),
        count(c.boundary),
        count(c.outer),
        count(c.pending)
    )
}

/// The z range the 3D view's height colours span (as the viewer frames it: the workspace
/// boxes, else the singular ones, with the ball and the touching points); `None` without
/// workspace boundary boxes.
fn height_range(data: &ReportData) -> Option<(f64, f64)> {
    let ws = data.workspace.as_ref()?;
    if ws.boundary.is_empty() {
        return None;
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for b in ws.boundary.iter().chain(&ws.inner) {
        lo = lo.min(b[4]);
        hi = hi.max(b[5]);
    }
    if let Some(m) = &data.msfs {
        if let (Some(c), Some(r)) = (m.center, m.radius.as_ref().map(|r| r.lo)) {
            if r > 0.0 {
                lo = lo.min(c[2] - r);
                hi = hi.max(c[2] + r);
            }
        }
        for p in &m.touching_points {
            lo = lo.min(p[2]);
            hi = hi.max(p[2]);
        }
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// A height in mm, to 0.1 mm with a proper minus sign.
fn format_mm(v: f64) -> String {
    let r = (v * 10.0).round() / 10.0;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r:.1}").replace('-', "\u{2212}")
}
