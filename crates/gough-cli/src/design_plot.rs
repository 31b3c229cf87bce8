//! `gough design map --plot`: a heat map (two parameters) or a band plot (one).

use crate::common::bad;
use anyhow::{Context, Result};
use gough_robot::design::{Design, MapReport};
use gough_viz::sweep::{band_png, band_svg, heat_png, heat_svg, BandSpec, HeatSpec, Mark};
use std::path::Path;

/// The unit of a parameter, for axis labels.
fn unit(name: &str) -> &'static str {
    if name.ends_with("angle") {
        "deg"
    } else {
        "mm"
    }
}

/// The grid optimum and the nominal design (labelled `nominal`) as marks.
fn marks(design: &Design, r: &MapReport, nominal: &str) -> Vec<Mark> {
    let mut m = Vec::new();
    let y = |v: &[f64]| v.get(1).copied().unwrap_or(0.0);
    if let Some(b) = r.best.map(|i| &r.points[i]) {
        let lo = b.bracket.map_or(0.0, |x| x[0]);
        m.push(Mark {
            x: b.values[0],
            y: if r.vary.len() == 1 { lo } else { y(&b.values) },
            label: format!(
                "grid optimum ({} {})",
                gough_viz::display_number(lo, 3),
                design.objective.kind.unit()
            ),
        });
    }
    let nom: Vec<f64> = r
        .vary
        .iter()
        .filter_map(|n| design.params.iter().find(|p| &p.name == n))
        .map(|p| p.nominal)
        .collect();
    if nom.len() == r.vary.len() {
        m.push(Mark {
            x: nom[0],
            y: y(&nom),
            label: nominal.to_string(),
        });
    }
    m
}

/// Draws the map to `path` (`.svg`, else PNG), marking the grid optimum and the nominal
/// design (labelled `nominal`).
pub fn draw(design: &Design, r: &MapReport, path: &Path, nominal: &str) -> Result<()> {
    let marks = marks(design, r, nominal);
    let is_svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let write_svg = |s: String| {
        std::fs::write(path, s).with_context(|| format!("cannot write plot {}", path.display()))
    };
    let title = format!(
        "{}: certified {} over {}",
        design.name,
        design.objective.kind.name(),
        design.objective.orientation.label()
    );
    match r.vary.as_slice() {
        [p] => {
            let rows: Vec<(f64, [f64; 2])> = r
                .points
                .iter()
                .filter_map(|q| q.bracket.map(|b| (q.values[0], b)))
                .collect();
            if rows.is_empty() {
                return Err(bad("--plot: no grid point meets the design constraints"));
            }
            let x: Vec<f64> = rows.iter().map(|r| r.0).collect();
            let lo: Vec<f64> = rows.iter().map(|r| r.1[0]).collect();
            let hi: Vec<f64> = rows.iter().map(|r| r.1[1]).collect();
            let spec = BandSpec {
                title,
                x_label: format!("{p} [{}]", unit(p)),
                y_label: format!("objective [{}]", design.objective.kind.unit()),
                x: &x,
                lo: &lo,
                hi: &hi,
                marks: &marks,
                width: 900,
                height: 600,
            };
            if is_svg {
                write_svg(band_svg(&spec)?)
            } else {
                Ok(band_png(&spec, path)?)
            }
        }
        [px, py] => {
            let v: Vec<Option<f64>> = r.points.iter().map(|q| q.bracket.map(|b| b[0])).collect();
            let spec = HeatSpec {
                title,
                x_label: format!("{px} [{}]", unit(px)),
                y_label: format!("{py} [{}]", unit(py)),
                value_label: format!("objective lower bound [{}]", design.objective.kind.unit()),
                xs: &r.axes[0],
                ys: &r.axes[1],
                values: &v,
                contours: 8,
                marks: &marks,
                width: 900,
                height: 650,
            };
            if is_svg {
                write_svg(heat_svg(&spec)?)
            } else {
                Ok(heat_png(&spec, path)?)
            }
        }
        _ => Err(bad("--plot: one or two varied parameters are plotted")),
    }
}
