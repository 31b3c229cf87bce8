//! `gough sweep --plot`: the bracket against one swept angle (a band) or two (a heat map).

use crate::common::bad;
use crate::sweep::Case;
use anyhow::{Context, Result};
use gough_viz::sweep::{band_png, band_svg, heat_png, heat_svg, BandSpec, HeatSpec};
use std::path::Path;

/// A case's angles and bracket (`None`: no value, e.g. no feasible centre).
pub struct Point {
    pub euler: [f64; 3],
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

const NAMES: [&str; 3] = ["phi", "theta", "psi"];

/// True for SVG, false for PNG; other extensions refused.
pub fn kind(p: &Path) -> Result<bool> {
    match p
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("svg") => Ok(true),
        Some("png") => Ok(false),
        _ => Err(bad(format!(
            "--plot {}: the file must end in .png or .svg",
            p.display()
        ))),
    }
}

/// The sorted distinct values of angle `k`.
fn values(e: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = e.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Refuses cases that repeat a point of the plot (e.g. one orientation with several robots).
pub fn check_grid(cases: &[Case], swept: &[usize]) -> Result<()> {
    let mut keys: Vec<Vec<u64>> = cases
        .iter()
        .map(|c| {
            swept
                .iter()
                .map(|&k| (c.euler[k] + 0.0).to_bits())
                .collect()
        })
        .collect();
    keys.sort();
    let n = keys.len();
    keys.dedup();
    if keys.len() < n {
        return Err(bad(
            "--plot: some cases share the swept angles (e.g. one orientation with several \
             robots): one value per point is needed",
        ));
    }
    Ok(())
}

/// `{quantity}` against the swept angles, to `path`.
pub fn draw(path: &Path, pts: &[Point], swept: &[usize], quantity: &str, unit: &str) -> Result<()> {
    let is_svg = kind(path)?;
    let fixed: Vec<String> = (0..3)
        .filter(|k| !swept.contains(k))
        .map(|k| format!("{} = {}", NAMES[k], pts[0].euler[k]))
        .collect();
    let fixed = if fixed.is_empty() {
        String::new()
    } else {
        format!(" ({} deg)", fixed.join(", "))
    };
    let write_svg = |s: String| {
        std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
    };
    match swept {
        [k] => {
            let mut rows: Vec<(f64, f64, f64)> = pts
                .iter()
                .filter_map(|p| p.lo.map(|lo| (p.euler[*k], lo, p.hi.unwrap_or(lo).max(lo))))
                .collect();
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            if rows.is_empty() {
                return Err(bad("--plot: no case has a value to plot"));
            }
            let x: Vec<f64> = rows.iter().map(|r| r.0).collect();
            let lo: Vec<f64> = rows.iter().map(|r| r.1).collect();
            let hi: Vec<f64> = rows.iter().map(|r| r.2).collect();
            let spec = BandSpec {
                title: format!("{quantity}: certified bracket vs {}{fixed}", NAMES[*k]),
                x_label: format!("{} [deg]", NAMES[*k]),
                y_label: format!("{quantity} [{unit}]"),
                x: &x,
                lo: &lo,
                hi: &hi,
                marks: &[],
                width: 900,
                height: 600,
            };
            if is_svg {
                write_svg(band_svg(&spec)?)
            } else {
                Ok(band_png(&spec, path)?)
            }
        }
        [kx, ky] => {
            let xs = values(pts.iter().map(|p| p.euler[*kx] + 0.0));
            let ys = values(pts.iter().map(|p| p.euler[*ky] + 0.0));
            let mut v = vec![None; xs.len() * ys.len()];
            let mut width: f64 = 0.0;
            for p in pts {
                let i = xs.partition_point(|x| *x < p.euler[*kx] + 0.0);
                let j = ys.partition_point(|y| *y < p.euler[*ky] + 0.0);
                v[j * xs.len() + i] = p.lo;
                if let (Some(lo), Some(hi)) = (p.lo, p.hi) {
                    width = width.max(hi - lo);
                }
            }
            let spec = HeatSpec {
                title: format!(
                    "{quantity}: certified lower bound{fixed}, brackets no wider than {} {unit}",
                    gough_viz::display_number(width, 6)
                ),
                x_label: format!("{} [deg]", NAMES[*kx]),
                y_label: format!("{} [deg]", NAMES[*ky]),
                value_label: format!("{quantity} lower bound [{unit}]"),
                xs: &xs,
                ys: &ys,
                values: &v,
                contours: 0,
                marks: &[],
                width: 900,
                height: 650,
            };
            if is_svg {
                write_svg(heat_svg(&spec)?)
            } else {
                Ok(heat_png(&spec, path)?)
            }
        }
        _ => Err(bad("--plot: one or two swept angles are plotted")),
    }
}
