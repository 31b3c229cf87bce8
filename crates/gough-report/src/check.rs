//! Reading JSON input and the checks that the types cannot express.

use crate::error::{invalid, ReportError};
use crate::schema::{Bounds, Msfs, Paving, ReportData, SCHEMA};
use std::io::Read;

impl ReportData {
    /// Parses `gough-report/1` JSON and [checks](Self::check) it.
    ///
    /// # Errors
    /// [`ReportError::NotAnObject`] when the JSON is not an object,
    /// [`ReportError::Parse`] naming the path of the offending value (e.g.
    /// `workspace.boundary[1]`) when the JSON does not fit the types (unknown
    /// keys included), [`ReportError::Schema`] when `schema` names another
    /// format, and the errors of [`Self::check`].
    pub fn from_json_str(json: &str) -> Result<Self, ReportError> {
        // Serde would also read a struct from an array of its fields.
        if let Some(kind) = not_an_object(json) {
            return Err(ReportError::NotAnObject(kind));
        }
        let mut de = serde_json::Deserializer::from_str(json);
        let data: ReportData = match serde_path_to_error::deserialize(&mut de) {
            Ok(d) => d,
            Err(e) => {
                // Data of another format fails on its own keys first: say so.
                if let Some(found) = other_schema(json) {
                    return Err(ReportError::Schema { found });
                }
                let path = e.path().to_string();
                return Err(ReportError::Parse {
                    path: if path == "." { String::new() } else { path },
                    source: e.into_inner(),
                });
            }
        };
        de.end().map_err(|source| ReportError::Parse {
            path: String::new(),
            source,
        })?;
        data.check()?;
        Ok(data)
    }

    /// As [`Self::from_json_str`], reading the JSON from `reader`.
    ///
    /// # Errors
    /// [`ReportError::Read`] when reading fails, else as
    /// [`Self::from_json_str`].
    pub fn from_reader(mut reader: impl Read) -> Result<Self, ReportError> {
        let mut json = String::new();
        reader
            .read_to_string(&mut json)
            .map_err(ReportError::Read)?;
        Self::from_json_str(&json)
    }

    /// Checks what the types cannot: the schema string, finite numbers,
    /// non-empty intervals (`x0 <= x1` in boxes, `lo <= hi` in brackets),
    /// six legs, and slices that are clean `<svg>` documents.
    ///
    /// # Errors
    /// [`ReportError::Schema`], or [`ReportError::Invalid`] with the path of
    /// the first offending value, e.g. `workspace.boundary[3][1]`.
    pub fn check(&self) -> Result<(), ReportError> {
        if self.schema != SCHEMA {
            return Err(ReportError::Schema {
                found: self.schema.clone(),
            });
        }
        if let Some(robot) = &self.robot {
            if robot.legs.len() != 6 {
                return Err(invalid(
                    "robot.legs",
                    format!("expected 6 legs, found {}", robot.legs.len()),
                ));
            }
            for (i, leg) in robot.legs.iter().enumerate() {
                numbers(&leg.base, || format!("robot.legs[{i}].base"))?;
                numbers(&leg.platform, || format!("robot.legs[{i}].platform"))?;
                intervals(&leg.stroke, || format!("robot.legs[{i}].stroke"))?;
            }
        }
        if let Some(o) = &self.orientation {
            for (i, row) in o.matrix.iter().enumerate() {
                numbers(row, || format!("orientation.matrix[{i}]"))?;
            }
            for (i, row) in o.matrix_enclosure.iter().flatten().enumerate() {
                for (j, e) in row.iter().enumerate() {
                    intervals(e, || format!("orientation.matrix_enclosure[{i}][{j}]"))?;
                }
            }
        }
        if let Some(set) = &self.orientation_set {
            for (name, r) in &set.ranges {
                intervals(r, || format!("orientation_set.ranges.{name}"))?;
            }
            if let Some(m) = &set.mode {
                if m != "total" && m != "inclusive" {
                    return Err(invalid(
                        "orientation_set.mode",
                        format!("expected \"total\" or \"inclusive\", found {m:?}"),
                    ));
                }
            }
        }
        if let Some(r) = &self.region {
            intervals(r, || "region".into())?;
        }
        if let Some(p) = &self.workspace {
            paving(p, "workspace")?;
        }
        if let Some(p) = &self.singularity {
            paving(p, "singularity")?;
        }
        if let Some(m) = &self.msfs {
            msfs(m)?;
        }
        for (i, s) in self.slices.iter().enumerate() {
            clean_svg(&s.svg).map_err(|e| invalid(format!("slices[{i}].svg"), e))?;
        }
        if let Some(t) = &self.timings {
            optional_numbers(
                "timings",
                [
                    ("workspace_s", t.workspace_s),
                    ("singularity_s", t.singularity_s),
                    ("msfs_s", t.msfs_s),
                ],
            )?;
        }
        Ok(())
    }
}

/// What the JSON is, when it is clearly not an object.
fn not_an_object(json: &str) -> Option<&'static str> {
    Some(match json.trim_start().chars().next()? {
        '[' => "an array",
        '"' => "a string",
        't' | 'f' => "a boolean",
        'n' => "null",
        '-' | '0'..='9' => "a number",
        _ => return None,
    })
}

/// The `schema` of JSON input when it is a string other than [`SCHEMA`].
fn other_schema(json: &str) -> Option<String> {
    let v: serde_json::Value = serde_json::from_str(json).ok()?;
    let s = v.get("schema")?.as_str()?;
    (s != SCHEMA).then(|| s.to_string())
}

/// A finite number.
fn number(x: f64, path: impl Fn() -> String) -> Result<(), ReportError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            path(),
            format!("expected a finite number, found {x}"),
        ))
    }
}

/// Every number finite; element `k` is called `path()[k]`.
fn numbers(v: &[f64], path: impl Fn() -> String) -> Result<(), ReportError> {
    for (k, x) in v.iter().enumerate() {
        number(*x, || format!("{}[{k}]", path()))?;
    }
    Ok(())
}

/// Each value given finite; the one of `key` is called `section.key`.
fn optional_numbers<const N: usize>(
    section: &str,
    values: [(&str, Option<f64>); N],
) -> Result<(), ReportError> {
    for (key, v) in values {
        if let Some(v) = v {
            number(v, || format!("{section}.{key}"))?;
        }
    }
    Ok(())
}

/// Finite numbers in `[lo, hi]` pairs with `lo <= hi` (a box is three pairs).
fn intervals(v: &[f64], path: impl Fn() -> String) -> Result<(), ReportError> {
    numbers(v, &path)?;
    for (k, pair) in v.chunks(2).enumerate() {
        if pair[0] > pair[1] {
            let what = if v.len() == 6 {
                format!("{} interval", ["x", "y", "z"][k])
            } else {
                "interval".to_string()
            };
            return Err(invalid(
                path(),
                format!("{what} [{}, {}] is empty", pair[0], pair[1]),
            ));
        }
    }
    Ok(())
}

fn boxes(list: &[Bounds], path: &str) -> Result<(), ReportError> {
    for (i, b) in list.iter().enumerate() {
        intervals(b, || format!("{path}[{i}]"))?;
    }
    Ok(())
}

fn paving(p: &Paving, name: &str) -> Result<(), ReportError> {
    let v = &p.volume;
    optional_numbers(
        name,
        [
            ("eps", Some(p.eps)),
            ("elapsed_s", Some(p.elapsed_s)),
            ("volume.inner", Some(v.inner)),
            ("volume.inner_plus_boundary", Some(v.inner_plus_boundary)),
        ],
    )?;
    if v.inner > v.inner_plus_boundary {
        return Err(invalid(
            format!("{name}.volume"),
            format!(
                "inner {} > inner_plus_boundary {}",
                v.inner, v.inner_plus_boundary
            ),
        ));
    }
    boxes(&p.boundary, &format!("{name}.boundary"))?;
    boxes(&p.inner, &format!("{name}.inner"))
}

fn msfs(m: &Msfs) -> Result<(), ReportError> {
    if let Some(c) = &m.center {
        numbers(c, || "msfs.center".into())?;
    }
    if let Some(r) = &m.radius {
        number(r.lo, || "msfs.radius.lo".into())?;
        if let Some(hi) = r.hi {
            number(hi, || "msfs.radius.hi".into())?;
            if r.lo > hi {
                return Err(invalid("msfs.radius", format!("lo {} > hi {hi}", r.lo)));
            }
        }
    }
    for (i, p) in m.touching_points.iter().enumerate() {
        numbers(p, || format!("msfs.touching_points[{i}]"))?;
    }
    optional_numbers(
        "msfs",
        [
            ("tol", m.tol),
            ("eps", m.eps),
            ("elapsed_s", Some(m.elapsed_s)),
        ],
    )
}

/// Strips an XML declaration, comments and a doctype before `<svg`, and checks
/// the document is one `<svg>` element that loads nothing and runs nothing.
pub(crate) fn clean_svg(svg: &str) -> Result<&str, String> {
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
