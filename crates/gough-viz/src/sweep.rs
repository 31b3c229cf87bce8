//! Plots of a quantity's certified bracket `[lo, hi]` against swept parameters: a line plot
//! with the bracket as a band for one parameter ([`band_svg`], [`band_png`]), a heat map of
//! the lower bound for two ([`heat_svg`], [`heat_png`]).

use crate::error::VizError;
use crate::font::{self, FAMILY};
use crate::style;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// A bracket against one parameter.
#[derive(Clone, Debug)]
pub struct BandSpec<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Parameter values, increasing.
    pub x: &'a [f64],
    /// Lower bounds (same length).
    pub lo: &'a [f64],
    /// Upper bounds (same length, each ≥ its lower bound).
    pub hi: &'a [f64],
    pub width: u32,
    pub height: u32,
}

/// A value over a grid of two parameters.
#[derive(Clone, Debug)]
pub struct HeatSpec<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Name of the coloured value (colour bar).
    pub value_label: String,
    /// Grid values of the horizontal parameter, increasing.
    pub xs: &'a [f64],
    /// Grid values of the vertical parameter, increasing.
    pub ys: &'a [f64],
    /// `values[j * xs.len() + i]` at `(xs[i], ys[j])`; `None`: no value (grey).
    pub values: &'a [Option<f64>],
    pub width: u32,
    pub height: u32,
}

const MARGIN: u32 = 15;
const X_LABELS: u32 = 45;
const Y_LABELS: u32 = 85;
const CAPTION: u32 = 20;
/// Width of the colour-bar panel (px).
const BAR: u32 = 120;

fn plot<E: std::fmt::Display>(e: E) -> VizError {
    VizError::Plot(e.to_string())
}

fn increasing(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[0] < w[1])
}

fn check_band(s: &BandSpec) -> Result<(), VizError> {
    if s.x.is_empty() || s.lo.len() != s.x.len() || s.hi.len() != s.x.len() {
        return Err(VizError::Input(
            "a band needs as many lower and upper bounds as parameter values (at least one)".into(),
        ));
    }
    if !increasing(s.x) {
        return Err(VizError::Input(
            "the parameter values must be finite and increasing".into(),
        ));
    }
    if !s
        .lo
        .iter()
        .zip(s.hi)
        .all(|(l, h)| l.is_finite() && h.is_finite() && l <= h)
    {
        return Err(VizError::Input(
            "each bracket must be finite with lo <= hi".into(),
        ));
    }
    Ok(())
}

fn check_heat(s: &HeatSpec) -> Result<(), VizError> {
    if s.xs.is_empty() || s.ys.is_empty() || s.values.len() != s.xs.len() * s.ys.len() {
        return Err(VizError::Input(
            "a heat map needs xs.len() × ys.len() values".into(),
        ));
    }
    if !increasing(s.xs) || !increasing(s.ys) {
        return Err(VizError::Input(
            "the grid values must be finite and increasing".into(),
        ));
    }
    if s.values.iter().flatten().any(|v| !v.is_finite()) {
        return Err(VizError::Input("a value is not finite".into()));
    }
    Ok(())
}

/// `[lo, hi]` widened when empty, padded by 5 %.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - d, hi + d)
    };
    let p = 0.05 * (hi - lo);
    (lo - p, hi + p)
}

fn render_band<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &BandSpec,
) -> Result<(), VizError> {
    font::ensure()?;
    root.fill(&WHITE).map_err(plot)?;
    let (x0, x1) = if s.x.len() > 1 {
        (s.x[0], s.x[s.x.len() - 1])
    } else {
        padded(s.x[0], s.x[0])
    };
    let lo = s.lo.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = s.hi.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (y0, y1) = padded(lo, hi);
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS);
    if !s.title.is_empty() {
        builder.caption(&s.title, (FAMILY, CAPTION));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(plot)?;
    let (dx, dy) = (style::tick_decimals(x1 - x0), style::tick_decimals(y1 - y0));
    chart
        .configure_mesh()
        .x_desc(s.x_label.as_str())
        .y_desc(s.y_label.as_str())
        .x_label_formatter(&|x| style::display_number(*x, dx))
        .y_label_formatter(&|y| style::display_number(*y, dy))
        .label_style((FAMILY, style::TICK_FONT))
        .axis_desc_style((FAMILY, style::AXIS_FONT))
        .light_line_style(WHITE)
        .draw()
        .map_err(plot)?;
    let band = style::BALL.mix(0.3);
    let mut poly: Vec<(f64, f64)> = s.x.iter().copied().zip(s.hi.iter().copied()).collect();
    poly.extend(s.x.iter().copied().zip(s.lo.iter().copied()).rev());
    chart
        .draw_series(std::iter::once(Polygon::new(poly, band.filled())))
        .map_err(plot)?
        .label("certified bracket [lo, hi]")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], band.filled()));
    let line = style::BALL.stroke_width(2);
    chart
        .draw_series(std::iter::once(PathElement::new(
            s.x.iter()
                .copied()
                .zip(s.lo.iter().copied())
                .collect::<Vec<_>>(),
            line,
        )))
        .map_err(plot)?
        .label("lower bound")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], line));
    chart
        .draw_series(
            s.x.iter()
                .zip(s.lo)
                .map(|(&x, &y)| Circle::new((x, y), 3, style::BALL.filled())),
        )
        .map_err(plot)?;
    let upper = BLACK.stroke_width(1);
    chart
        .draw_series(std::iter::once(PathElement::new(
            s.x.iter()
                .copied()
                .zip(s.hi.iter().copied())
                .collect::<Vec<_>>(),
            upper,
        )))
        .map_err(plot)?
        .label("upper bound")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], upper));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, style::LEGEND_FONT))
        .draw()
        .map_err(plot)?;
    Ok(())
}

/// The viridis colour ramp at `t` in [0, 1] (5 stops, linear in between).
#[must_use]
pub fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let u = t * 4.0;
    let k = (u.floor() as usize).min(3);
    let f = u - k as f64;
    let c: [f64; 3] = std::array::from_fn(|i| STOPS[k][i] + f * (STOPS[k + 1][i] - STOPS[k][i]));
    c.map(|v| v.round().clamp(0.0, 255.0) as u8)
}

/// Cell edges around grid values: midpoints, the ends half a step out (1 each way alone).
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

fn render_heat<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &HeatSpec,
) -> Result<(), VizError> {
    font::ensure()?;
    root.fill(&WHITE).map_err(plot)?;
    let root = if s.title.is_empty() {
        root.clone()
    } else {
        root.titled(&s.title, (FAMILY, CAPTION)).map_err(plot)?
    };
    let w = root.dim_in_pixel().0;
    let (main, bar) = root.split_horizontally(w.saturating_sub(BAR));
    let (ex, ey) = (edges(s.xs), edges(s.ys));
    let (x0, x1, y0, y1) = (ex[0], ex[ex.len() - 1], ey[0], ey[ey.len() - 1]);
    let vmin = s
        .values
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let vmax = s
        .values
        .iter()
        .flatten()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let (vmin, vmax) = if vmin.is_finite() {
        (vmin, vmax)
    } else {
        (0.0, 1.0)
    };
    let scale = |v: f64| {
        if vmax > vmin {
            (v - vmin) / (vmax - vmin)
        } else {
            0.5
        }
    };
    let mut chart = ChartBuilder::on(&main)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot)?;
    let (dx, dy) = (style::tick_decimals(x1 - x0), style::tick_decimals(y1 - y0));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(s.x_label.as_str())
        .y_desc(s.y_label.as_str())
        .x_label_formatter(&|x| style::display_number(*x, dx))
        .y_label_formatter(&|y| style::display_number(*y, dy))
        .label_style((FAMILY, style::TICK_FONT))
        .axis_desc_style((FAMILY, style::AXIS_FONT))
        .draw()
        .map_err(plot)?;
    let nx = s.xs.len();
    chart
        .draw_series(s.values.iter().enumerate().map(|(k, v)| {
            let (i, j) = (k % nx, k / nx);
            let color = match v {
                Some(v) => {
                    let c = ramp(scale(*v));
                    RGBColor(c[0], c[1], c[2])
                }
                None => style::OUTER,
            };
            Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], color.filled())
        }))
        .map_err(plot)?;
    // The colour bar.
    let (b0, b1) = if vmax > vmin {
        (vmin, vmax)
    } else {
        padded(vmin, vmax)
    };
    let mut cb = ChartBuilder::on(&bar)
        .margin(MARGIN)
        .margin_left(5)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(0)
        .right_y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, b0..b1)
        .map_err(plot)?
        .set_secondary_coord(0.0..1.0, b0..b1);
    let db = style::tick_decimals(b1 - b0);
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .disable_y_axis()
        .draw()
        .map_err(plot)?;
    cb.configure_secondary_axes()
        .y_desc(s.value_label.as_str())
        .y_label_formatter(&|y| style::display_number(*y, db))
        .label_style((FAMILY, style::TICK_FONT))
        .axis_desc_style((FAMILY, style::AXIS_FONT))
        .draw()
        .map_err(plot)?;
    const STEPS: usize = 64;
    cb.draw_series((0..STEPS).map(|k| {
        let (t0, t1) = (k as f64 / STEPS as f64, (k + 1) as f64 / STEPS as f64);
        let c = ramp(0.5 * (t0 + t1));
        Rectangle::new(
            [(0.0, b0 + t0 * (b1 - b0)), (1.0, b0 + t1 * (b1 - b0))],
            RGBColor(c[0], c[1], c[2]).filled(),
        )
    }))
    .map_err(plot)?;
    Ok(())
}

fn svg(
    w: u32,
    h: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), VizError>,
) -> Result<String, VizError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(plot)?;
    }
    Ok(out)
}

fn png(
    w: u32,
    h: u32,
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), VizError>,
) -> Result<(), VizError> {
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(plot)?;
    }
    let file = File::create(path).map_err(|e| VizError::write(path, e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let png_err = |e: png::EncodingError| match e {
        png::EncodingError::IoError(e) => VizError::write(path, e),
        e => VizError::Plot(e.to_string()),
    };
    let mut writer = enc.write_header().map_err(png_err)?;
    writer.write_image_data(&buf).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

/// The band plot as an SVG document.
pub fn band_svg(s: &BandSpec) -> Result<String, VizError> {
    check_band(s)?;
    svg(s.width, s.height, |r| render_band(r, s))
}

/// The band plot as an RGB PNG file.
pub fn band_png(s: &BandSpec, path: &Path) -> Result<(), VizError> {
    check_band(s)?;
    png(s.width, s.height, path, |r| render_band(r, s))
}

/// The heat map as an SVG document.
pub fn heat_svg(s: &HeatSpec) -> Result<String, VizError> {
    check_heat(s)?;
    svg(s.width, s.height, |r| render_heat(r, s))
}

/// The heat map as an RGB PNG file.
pub fn heat_png(s: &HeatSpec, path: &Path) -> Result<(), VizError> {
    check_heat(s)?;
    png(s.width, s.height, path, |r| render_heat(r, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_and_heat_render() {
        let x = [0.0, 5.0, 10.0];
        let (lo, hi) = ([1.0, 2.0, 1.5], [1.2, 2.5, 1.5]);
        let b = BandSpec {
            title: "t".into(),
            x_label: "phi".into(),
            y_label: "r".into(),
            x: &x,
            lo: &lo,
            hi: &hi,
            width: 600,
            height: 400,
        };
        assert!(band_svg(&b).unwrap().starts_with("<svg"));
        let bad = BandSpec { hi: &lo[..2], ..b };
        assert!(band_svg(&bad).is_err());
        let v = [Some(1.0), None, Some(3.0), Some(2.0), Some(0.0), Some(1.0)];
        let h = HeatSpec {
            title: "t".into(),
            x_label: "phi".into(),
            y_label: "theta".into(),
            value_label: "r".into(),
            xs: &x,
            ys: &[0.0, 1.0],
            values: &v,
            width: 600,
            height: 400,
        };
        assert!(heat_svg(&h).unwrap().starts_with("<svg"));
        assert_eq!(ramp(0.0), [68, 1, 84]);
        assert_eq!(ramp(1.0), [253, 231, 37]);
    }
}
