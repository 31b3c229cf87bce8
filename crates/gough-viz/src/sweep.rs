//! Plots of a quantity's certified bracket `[lo, hi]` against swept parameters: a line plot
//! with the bracket as a band for one parameter ([`band_svg`], [`band_png`]), a heat map of
//! the lower bound for two ([`heat_svg`], [`heat_png`]), optionally with contour lines
//! ([`contour_levels`], [`contour_segments`]) and marked points ([`Mark`]).

use crate::error::VizError;
use crate::font::{self, FAMILY};
use crate::style;
use plotters::coord::Shift;
use plotters::element::{ComposedElement, DashedPathElement};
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
    /// Vertical dashed lines at `x` with their labels (`y` is ignored but must be finite);
    /// marks outside the plotted parameter range are not drawn.
    pub marks: &'a [Mark],
    pub width: u32,
    pub height: u32,
}

/// A marked point (e.g. an optimum or a reference design).
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    pub x: f64,
    pub y: f64,
    /// Text next to the mark and in the legend (none if empty).
    pub label: String,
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
    /// About this many contour lines at rounded levels ([`contour_levels`]); 0: none. Each
    /// level is labelled once on its line where the label fits, and drawn across the colour bar.
    pub contours: usize,
    /// Points drawn as white-edged markers (star, cross, circle, diamond, square, triangle in
    /// turn) with their labels, also in the legend; marks outside the cells are not drawn.
    pub marks: &'a [Mark],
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
    check_marks(s.marks)
}

fn check_marks(marks: &[Mark]) -> Result<(), VizError> {
    match marks.iter().find(|m| !(m.x.is_finite() && m.y.is_finite())) {
        Some(m) => Err(VizError::Input(format!(
            "the mark \"{}\" is not at a finite point",
            m.label
        ))),
        None => Ok(()),
    }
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
    check_marks(s.marks)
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
    // Marks: dashed vertical lines, labels stacked up from the bottom of the plot area.
    let area: Px = {
        let (rx, ry) = chart.plotting_area().get_pixel_range();
        [rx.start, ry.start, rx.end, ry.end]
    };
    let text_style = TextStyle::from((FAMILY, LABEL_FONT).into_font()).color(&BLACK);
    let dash = style::REGION.stroke_width(2);
    let mut bottom = area[3] - 4;
    for m in s.marks.iter().filter(|m| x0 <= m.x && m.x <= x1) {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(m.x, y0), (m.x, y1)],
                8,
                5,
                dash,
            )))
            .map_err(plot)?;
        if m.label.is_empty() {
            continue;
        }
        let at = chart.backend_coord(&(m.x, y0));
        let (w, h) = text_size(root, &m.label, &text_style)?;
        let (w, h) = (w + 4, h + 2);
        let mut left = at.0 + 4;
        if left + w > area[2] {
            left = at.0 - 4 - w;
        }
        let left = left.max(area[0]);
        let r = [left, bottom - h, left + w, bottom];
        bottom -= h + 2;
        chart
            .draw_series(std::iter::once(label_box(
                (m.x, y0),
                at,
                r,
                m.label.clone(),
                &text_style,
            )))
            .map_err(plot)?;
    }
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

/// Cap on the number of levels asked of [`contour_levels`].
pub const MAX_CONTOURS: usize = 100;

/// Levels `i · step` strictly inside `(lo, hi)` with `step` = 1, 2 or 5 × 10^k, the one
/// giving the count nearest `n` (the larger step on a tie), and the decimals that write it.
fn nice_levels(lo: f64, hi: f64, n: usize) -> (Vec<f64>, usize) {
    let n = n.min(MAX_CONTOURS);
    if n == 0 || !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return (Vec::new(), 0);
    }
    let raw = (hi - lo) / (n as f64 + 1.0);
    if !(raw.is_finite() && raw > 0.0) {
        return (Vec::new(), 0);
    }
    // Bounded by the f64 exponent range before the cast.
    let e = raw.log10().floor().clamp(-400.0, 400.0) as i32;
    let mut best: Option<(usize, Vec<f64>, usize)> = None;
    for k in (e - 1..=e + 1).rev() {
        for m in [5.0, 2.0, 1.0] {
            let level = |i: f64| {
                if k < 0 {
                    i * m / 10f64.powi(-k)
                } else {
                    i * m * 10f64.powi(k)
                }
            };
            let step = level(1.0);
            if !(step.is_finite() && step > 0.0) || lo.abs().max(hi.abs()) / step > 1e15 {
                continue;
            }
            let mut levels = Vec::new();
            let mut i = (lo / step).floor();
            while level(i) < hi {
                if level(i) > lo {
                    levels.push(level(i));
                }
                i += 1.0;
            }
            let d = levels.len().abs_diff(n);
            if !levels.is_empty() && best.as_ref().is_none_or(|b| d < b.0) {
                best = Some((d, levels, usize::try_from(-k).unwrap_or(0)));
            }
        }
    }
    best.map_or((Vec::new(), 0), |b| (b.1, b.2))
}

/// About `n` (capped at [`MAX_CONTOURS`]) rounded contour levels strictly inside `(lo, hi)`:
/// the multiples of the step 1, 2 or 5 × 10^k whose count is nearest `n`; none if `n == 0`
/// or `lo >= hi`.
#[must_use]
pub fn contour_levels(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    nice_levels(lo, hi, n).0
}

/// The segments of the contour `v = level` by marching squares over the grid of values
/// `values[j * xs.len() + i]` at `(xs[i], ys[j])`, interpolated linearly along cell edges.
/// A corner is above the level if its value is `>= level`; a saddle cell is resolved by its
/// average. Cells with a `None` corner give nothing, nor do mismatched lengths.
#[must_use]
pub fn contour_segments(
    xs: &[f64],
    ys: &[f64],
    values: &[Option<f64>],
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let nx = xs.len();
    let mut out = Vec::new();
    if !level.is_finite() || values.len() != nx * ys.len() || nx < 2 || ys.len() < 2 {
        return out;
    }
    for j in 0..ys.len() - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from (i, j).
            let at = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let Some(v) = at
                .iter()
                .map(|&(a, b)| values[b * nx + a])
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let p = at.map(|(a, b)| (xs[a], ys[b]));
            let above = [0, 1, 2, 3].map(|c| v[c] >= level);
            // Edge e joins corners e and e + 1, interpolated from the lower grid index so that
            // neighbouring cells compute the same point.
            let cross: [Option<(f64, f64)>; 4] = std::array::from_fn(|e| {
                let (a, b) = if e < 2 { (e, e + 1) } else { ((e + 1) % 4, e) };
                (above[a] != above[b]).then(|| {
                    let t = (level - v[a]) / (v[b] - v[a]);
                    (
                        p[a].0 + t * (p[b].0 - p[a].0),
                        p[a].1 + t * (p[b].1 - p[a].1),
                    )
                })
            });
            let hits: Vec<(f64, f64)> = cross.iter().flatten().copied().collect();
            let mut push = |a: (f64, f64), b: (f64, f64)| {
                if a != b {
                    out.push([a, b]);
                }
            };
            match hits.len() {
                2 => push(hits[0], hits[1]),
                4 => {
                    // Saddle: cut off the corners on the other side than the centre.
                    let centre = 0.25 * v.iter().sum::<f64>() >= level;
                    for c in 0..4 {
                        if above[c] != centre {
                            if let (Some(a), Some(b)) = (cross[(c + 3) % 4], cross[c]) {
                                push(a, b);
                            }
                        }
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Points joined by straight lines.
type Polyline = Vec<(f64, f64)>;

/// Segments joined at shared end points into polylines.
fn polylines(segments: &[[(f64, f64); 2]]) -> Vec<Polyline> {
    use std::collections::HashMap;
    let key = |p: (f64, f64)| ((p.0 + 0.0).to_bits(), (p.1 + 0.0).to_bits());
    let mut ends: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
    for (k, s) in segments.iter().enumerate() {
        for &p in s {
            ends.entry(key(p)).or_default().push(k);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut out = Vec::new();
    for k in 0..segments.len() {
        if used[k] {
            continue;
        }
        used[k] = true;
        let mut line = std::collections::VecDeque::from(segments[k].to_vec());
        for forward in [true, false] {
            loop {
                let end = if forward {
                    line[line.len() - 1]
                } else {
                    line[0]
                };
                let next = ends[&key(end)].iter().copied().find(|&n| !used[n]);
                let Some(n) = next else { break };
                used[n] = true;
                let [a, b] = segments[n];
                let other = if key(a) == key(end) { b } else { a };
                if forward {
                    line.push_back(other);
                } else {
                    line.push_front(other);
                }
            }
        }
        out.push(line.into_iter().collect());
    }
    out
}

/// A marker outline in pixels around (0, 0): star, cross, circle, diamond, square, triangle
/// for `k` = 0, 1, 2, ... in turn.
fn marker(k: usize) -> Vec<(i32, i32)> {
    const R: f64 = 7.0;
    let polar = |n: usize, r: &dyn Fn(usize) -> f64, phase: f64| -> Vec<(i32, i32)> {
        (0..n)
            .map(|i| {
                let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
                let r = r(i);
                // Within ±R before the casts.
                ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
            })
            .collect()
    };
    let up = -std::f64::consts::FRAC_PI_2;
    match k % 6 {
        0 => polar(10, &|i| if i % 2 == 0 { R + 1.0 } else { 0.45 * R }, up),
        1 => {
            let (a, r) = (0.3 * R, R);
            let plus = [
                (a, -r),
                (a, -a),
                (r, -a),
                (r, a),
                (a, a),
                (a, r),
                (-a, r),
                (-a, a),
                (-r, a),
                (-r, -a),
                (-a, -a),
                (-a, -r),
            ];
            let c = std::f64::consts::FRAC_1_SQRT_2;
            plus.iter()
                .map(|&(x, y)| (((x - y) * c).round() as i32, ((x + y) * c).round() as i32))
                .collect()
        }
        2 => polar(20, &|_| 0.8 * R, 0.0),
        3 => polar(4, &|_| R, up),
        4 => polar(4, &|_| R, std::f64::consts::FRAC_PI_4),
        _ => polar(3, &|_| R, up),
    }
}

/// A pixel rectangle `[x0, y0, x1, y1]`.
type Px = [i32; 4];

fn overlaps(a: &Px, b: &Px) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

fn inside(a: &Px, area: &Px) -> bool {
    a[0] >= area[0] && a[1] >= area[1] && a[2] <= area[2] && a[3] <= area[3]
}

fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
) -> Result<(i32, i32), VizError> {
    let (w, h) = area.estimate_text_size(text, style).map_err(plot)?;
    Ok((
        i32::try_from(w).unwrap_or(i32::MAX / 4),
        i32::try_from(h).unwrap_or(i32::MAX / 4),
    ))
}

/// Font size of contour and mark labels (px).
const LABEL_FONT: u32 = 13;

/// Legend row of the contour lines.
const CONTOUR_LEGEND: &str = "contour lines";

/// A label element: `text` on a light box filling the pixel rectangle `r`, anchored at `q`
/// (drawn at pixel `at`).
type LabelBox<DB> =
    ComposedElement<(f64, f64), DB, Rectangle<(i32, i32)>, Text<'static, (i32, i32), String>>;

fn label_box<DB: DrawingBackend>(
    q: (f64, f64),
    at: (i32, i32),
    r: Px,
    text: String,
    style: &TextStyle<'static>,
) -> LabelBox<DB> {
    let (x0, y0, x1, y1) = (r[0] - at.0, r[1] - at.1, r[2] - at.0, r[3] - at.1);
    EmptyElement::at(q)
        + Rectangle::new([(x0, y0), (x1, y1)], WHITE.mix(0.75).filled())
        + Text::new(text, (x0 + 2, y0 + 1), style.clone())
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
    let area: Px = {
        let (rx, ry) = chart.plotting_area().get_pixel_range();
        [rx.start, ry.start, rx.end, ry.end]
    };
    let text_style = TextStyle::from((FAMILY, LABEL_FONT).into_font()).color(&BLACK);
    let visible: Vec<(usize, &Mark)> = s
        .marks
        .iter()
        .enumerate()
        .filter(|(_, m)| x0 <= m.x && m.x <= x1 && y0 <= m.y && m.y <= y1)
        .collect();
    let (levels, decimals) = nice_levels(vmin, vmax, s.contours);
    let lines: Vec<(f64, Vec<Polyline>)> = levels
        .iter()
        .map(|&l| (l, polylines(&contour_segments(s.xs, s.ys, s.values, l))))
        .filter(|(_, p)| !p.is_empty())
        .collect();

    // Pixels taken by the legend (an estimate of its layout), the markers and their labels.
    let mut taken: Vec<Px> = Vec::new();
    let mut legend: Vec<&str> = visible
        .iter()
        .map(|(_, m)| m.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    if !lines.is_empty() {
        legend.push(CONTOUR_LEGEND);
    }
    let mut mark_labels: Vec<((f64, f64), Px)> = Vec::new();
    for (_, m) in &visible {
        let (px, py) = chart.backend_coord(&(m.x, m.y));
        taken.push([px - 9, py - 9, px + 10, py + 10]);
    }
    // The legend in the first corner (upper right, upper left, lower right, lower left) clear
    // of the markers.
    let mut corner = 0;
    if !legend.is_empty() {
        let font = TextStyle::from((FAMILY, style::LEGEND_FONT).into_font());
        let mut w = 0;
        for l in &legend {
            w = w.max(text_size(&main, l, &font)?.0);
        }
        let (w, h) = (
            w + 60,
            legend.len() as i32 * (style::LEGEND_FONT as i32 * 5 / 4 + 2) + 30,
        );
        let rect = |c: usize| {
            let x = if c % 2 == 0 { area[2] - w } else { area[0] };
            let y = if c < 2 { area[1] } else { area[3] - h };
            [x, y, x + w, y + h]
        };
        corner = (0..4)
            .find(|&c| !taken.iter().any(|t| overlaps(&rect(c), t)))
            .unwrap_or(0);
        taken.push(rect(corner));
    }
    for (_, m) in &visible {
        if m.label.is_empty() {
            continue;
        }
        let (px, py) = chart.backend_coord(&(m.x, m.y));
        let (w, h) = text_size(&main, &m.label, &text_style)?;
        let (w, h) = (w + 4, h + 2);
        let fit = |r: Px| {
            // Shifted into the plot area.
            let dx = (area[0] - r[0]).max(0) - (r[2] - area[2]).max(0);
            let dy = (area[1] - r[1]).max(0) - (r[3] - area[3]).max(0);
            [r[0] + dx, r[1] + dy, r[2] + dx, r[3] + dy]
        };
        let candidates = [
            [px + 10, py - h / 2, px + 10 + w, py - h / 2 + h],
            [px - 10 - w, py - h / 2, px - 10, py - h / 2 + h],
            [px - w / 2, py + 10, px - w / 2 + w, py + 10 + h],
            [px - w / 2, py - 10 - h, px - w / 2 + w, py - 10],
        ]
        .map(fit);
        let rect = candidates
            .iter()
            .find(|r| !taken.iter().any(|t| overlaps(r, t)))
            .unwrap_or(&candidates[0]);
        taken.push(*rect);
        mark_labels.push(((m.x, m.y), *rect));
    }

    // Contour lines, each level labelled once where its label fits.
    let contour = style::CONTOUR.stroke_width(1);
    for (level, polys) in &lines {
        chart
            .draw_series(polys.iter().map(|p| PathElement::new(p.clone(), contour)))
            .map_err(plot)?;
        let text = style::display_number(*level, decimals);
        let (w, h) = text_size(&main, &text, &text_style)?;
        let (w, h) = (w + 4, h + 2);
        let px_len = |p: &[(f64, f64)]| -> Vec<f64> {
            let px: Vec<(i32, i32)> = p.iter().map(|q| chart.backend_coord(q)).collect();
            px.windows(2)
                .map(|w| f64::from(w[1].0 - w[0].0).hypot(f64::from(w[1].1 - w[0].1)))
                .collect()
        };
        let mut order: Vec<(f64, &Polyline, Vec<f64>)> = polys
            .iter()
            .map(|p| {
                let l = px_len(p);
                (l.iter().sum(), p, l)
            })
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0));
        'place: for (total, p, seg) in &order {
            for f in [0.5, 0.3, 0.7, 0.15, 0.85] {
                // The point at the fraction f of the polyline's length in pixels.
                let mut rest = f * total;
                let mut q = p[0];
                for (k, &l) in seg.iter().enumerate() {
                    if rest <= l || k + 1 == seg.len() {
                        let t = if l > 0.0 {
                            (rest / l).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let (a, b) = (p[k], p[k + 1]);
                        q = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                        break;
                    }
                    rest -= l;
                }
                let (px, py) = chart.backend_coord(&q);
                let r = [px - w / 2, py - h / 2, px - w / 2 + w, py - h / 2 + h];
                if inside(&r, &area) && !taken.iter().any(|t| overlaps(&r, t)) {
                    taken.push(r);
                    chart
                        .draw_series(std::iter::once(label_box(
                            q,
                            (px, py),
                            r,
                            text.clone(),
                            &text_style,
                        )))
                        .map_err(plot)?;
                    break 'place;
                }
            }
        }
    }
    if !lines.is_empty() {
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(plot)?
            .label(CONTOUR_LEGEND)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], contour));
    }

    // Marks on top.
    for &(k, m) in &visible {
        let shape = marker(k);
        let mut ring = shape.clone();
        ring.push(shape[0]);
        let elem = EmptyElement::at((m.x, m.y))
            + PathElement::new(ring, WHITE.stroke_width(4))
            + Polygon::new(shape.clone(), BLACK.filled());
        let series = chart.draw_series(std::iter::once(elem)).map_err(plot)?;
        if !m.label.is_empty() {
            series.label(m.label.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x + 6, y)) + Polygon::new(shape.clone(), BLACK.filled())
            });
        }
    }
    for ((q, rect), (_, m)) in mark_labels
        .iter()
        .zip(visible.iter().filter(|(_, m)| !m.label.is_empty()))
    {
        let at = chart.backend_coord(q);
        chart
            .draw_series(std::iter::once(label_box(
                *q,
                at,
                *rect,
                m.label.clone(),
                &text_style,
            )))
            .map_err(plot)?;
    }
    if !legend.is_empty() {
        let position = match corner {
            0 => SeriesLabelPosition::UpperRight,
            1 => SeriesLabelPosition::UpperLeft,
            2 => SeriesLabelPosition::LowerRight,
            _ => SeriesLabelPosition::LowerLeft,
        };
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FAMILY, style::LEGEND_FONT))
            .draw()
            .map_err(plot)?;
    }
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
    cb.draw_series(
        lines
            .iter()
            .map(|(l, _)| PathElement::new(vec![(0.0, *l), (1.0, *l)], contour)),
    )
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
            marks: &[],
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
            contours: 0,
            marks: &[],
            width: 600,
            height: 400,
        };
        assert!(heat_svg(&h).unwrap().starts_with("<svg"));
        assert_eq!(ramp(0.0), [68, 1, 84]);
        assert_eq!(ramp(1.0), [253, 231, 37]);
    }

    /// `values[j * xs.len() + i] = f(xs[i], ys[j])`.
    fn grid(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Option<f64>> {
        let f = &f;
        ys.iter()
            .flat_map(|&y| xs.iter().map(move |&x| Some(f(x, y))))
            .collect()
    }

    #[test]
    fn levels_are_round_and_strictly_inside() {
        assert_eq!(contour_levels(0.0, 10.0, 5), [2.0, 4.0, 6.0, 8.0]);
        assert_eq!(contour_levels(0.0, 8.0, 3), [2.0, 4.0, 6.0]);
        assert_eq!(
            contour_levels(0.0, 10.0, 9),
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
        );
        assert_eq!(contour_levels(0.13, 0.97, 4), [0.2, 0.4, 0.6, 0.8]);
        assert_eq!(
            contour_levels(512.0, 538.0, 5),
            [515.0, 520.0, 525.0, 530.0, 535.0]
        );
        assert!(contour_levels(0.0, 10.0, 0).is_empty());
        assert!(contour_levels(3.0, 3.0, 5).is_empty());
        assert!(contour_levels(0.0, f64::NAN, 5).is_empty());
        assert!(contour_levels(0.0, 1.0, usize::MAX).len() <= 2 * MAX_CONTOURS);
        assert_eq!(nice_levels(0.13, 0.97, 4).1, 1);
        assert_eq!(nice_levels(0.0, 10.0, 5).1, 0);
    }

    #[test]
    fn contours_of_a_plane_lie_on_the_line() {
        let xs = [0.0, 0.3, 1.1, 2.0, 2.5, 4.0];
        let ys = [-1.0, 0.2, 0.9, 1.7, 3.0];
        let v = grid(&xs, &ys, |x, y| x + y);
        for level in [-0.35, 0.1, 1.0, 2.2, 3.9, 6.4] {
            let seg = contour_segments(&xs, &ys, &v, level);
            assert!(!seg.is_empty(), "level {level}");
            for &(x, y) in seg.iter().flatten() {
                assert!((x + y - level).abs() <= 1e-12, "({x}, {y}) at {level}");
            }
        }
        // Away from the grid points, each line is one polyline across the grid.
        for level in [-0.35, 1.05, 2.2, 3.9, 6.4] {
            let lines = polylines(&contour_segments(&xs, &ys, &v, level));
            assert_eq!(lines.len(), 1, "level {level}");
        }
    }

    #[test]
    fn contours_of_a_paraboloid_are_circles() {
        let h = 0.1;
        let xs: Vec<f64> = (0..=40).map(|i| -2.0 + h * f64::from(i)).collect();
        let v = grid(&xs, &xs, |x, y| x * x + y * y);
        let r: f64 = 1.3;
        let seg = contour_segments(&xs, &xs, &v, r * r);
        assert!(seg.len() > 40);
        // The chord of a convex function lies above it: the crossings are inside the circle,
        // by at most h² / (4 r).
        for &(x, y) in seg.iter().flatten() {
            let d = x.hypot(y);
            assert!(d <= r + 1e-12 && d >= r - h * h / (4.0 * r), "distance {d}");
        }
        let lines = polylines(&seg);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].first(), lines[0].last());
        assert_eq!(lines[0].len(), seg.len() + 1);
    }

    #[test]
    fn saddles_follow_the_cell_average_and_outside_levels_give_nothing() {
        let (xs, ys) = ([0.0, 1.0], [0.0, 1.0]);
        let v = [Some(1.0), Some(0.0), Some(0.0), Some(1.0)];
        // Average 0.5 ≥ 0.5: the centre is above, the low corners (1, 0) and (0, 1) cut off.
        let mut seg = contour_segments(&xs, &ys, &v, 0.5);
        seg.iter_mut()
            .for_each(|s| s.sort_by(|a, b| a.partial_cmp(b).unwrap()));
        seg.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(seg, [[(0.0, 0.5), (0.5, 1.0)], [(0.5, 0.0), (1.0, 0.5)]]);
        // Average 0.5 < 0.6: the high corners (0, 0) and (1, 1) cut off.
        let mut seg = contour_segments(&xs, &ys, &v, 0.6);
        seg.iter_mut()
            .for_each(|s| s.sort_by(|a, b| a.partial_cmp(b).unwrap()));
        seg.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let d = 1e-12;
        assert_eq!(seg.len(), 2);
        assert!((seg[0][0].1 - 0.4).abs() < d && (seg[0][1].0 - 0.4).abs() < d);
        assert!((seg[1][0].0 - 0.6).abs() < d && (seg[1][1].1 - 0.6).abs() < d);
        for level in [-0.5, 1.5, f64::NAN] {
            assert!(contour_segments(&xs, &ys, &v, level).is_empty());
        }
        assert!(contour_segments(&xs, &ys, &v[..3], 0.5).is_empty());
    }

    #[test]
    fn cells_without_a_value_give_no_segment() {
        let xs = [0.0, 1.0, 2.0];
        let mut v = grid(&xs, &xs, |x, y| x + y);
        assert_eq!(contour_segments(&xs, &xs, &v, 1.5).len(), 3);
        assert_eq!(contour_segments(&xs, &xs, &v, 3.5).len(), 1);
        // The centre is a corner of every cell.
        v[4] = None;
        for level in [0.5, 1.5, 2.5, 3.5] {
            assert!(contour_segments(&xs, &xs, &v, level).is_empty());
        }
        // Only the cell (1, 1) has a corner without a value: the line 1.5 stays in the others.
        let mut v = grid(&xs, &xs, |x, y| x + y);
        v[8] = None;
        assert_eq!(contour_segments(&xs, &xs, &v, 1.5).len(), 3);
        assert!(contour_segments(&xs, &xs, &v, 3.5).is_empty());
    }

    fn marks() -> Vec<Mark> {
        vec![
            Mark {
                x: 1.0,
                y: 3.0,
                label: "optimum".into(),
            },
            Mark {
                x: 3.5,
                y: 0.5,
                label: "reference robot".into(),
            },
            Mark {
                x: 10.0,
                y: 10.0,
                label: "far away".into(),
            },
        ]
    }

    fn text_count(svg: &str, text: &str) -> usize {
        svg.matches(&format!(">\n{text}\n</text>")).count()
    }

    #[test]
    fn heat_map_draws_labelled_contours_and_marks() {
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = grid(&xs, &xs, |x, y| x + y);
        let marks = marks();
        let spec = HeatSpec {
            title: "design map".into(),
            x_label: "a".into(),
            y_label: "b".into(),
            value_label: "r [mm]".into(),
            xs: &xs,
            ys: &xs,
            values: &v,
            contours: 0,
            marks: &[],
            width: 700,
            height: 500,
        };
        let plain = heat_svg(&spec).unwrap();
        let spec = HeatSpec {
            contours: 3,
            marks: &marks,
            ..spec
        };
        let svg = heat_svg(&spec).unwrap();
        let stroke = r##"stroke="#1A1A1A""##;
        assert_eq!(plain.matches(stroke).count(), 0);
        // Levels 2, 4, 6: one straight line each in the map, one across the colour bar, one
        // legend key.
        assert_eq!(svg.matches(stroke).count(), 3 + 3 + 1);
        assert!(svg.matches("<polyline").count() >= plain.matches("<polyline").count() + 7);
        for level in ["2", "4", "6"] {
            assert_eq!(
                text_count(&svg, level),
                text_count(&plain, level) + 1,
                "{level}"
            );
        }
        // Next to the marker and in the legend; the mark outside the grid is left out.
        assert_eq!(text_count(&svg, "optimum"), 2);
        assert_eq!(text_count(&svg, "reference robot"), 2);
        assert_eq!(text_count(&svg, "contour lines"), 1);
        assert!(!svg.contains("far away"));

        let dir = std::env::temp_dir().join(format!("gough-viz-heat-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("map.png");
        heat_png(&spec, &path).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn band_draws_marked_parameter_values() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let (lo, hi) = ([1.0, 2.0, 2.5, 2.0, 1.0], [1.5, 2.2, 2.9, 2.1, 1.3]);
        let marks = marks();
        let spec = BandSpec {
            title: "t".into(),
            x_label: "a".into(),
            y_label: "r".into(),
            x: &x,
            lo: &lo,
            hi: &hi,
            marks: &[],
            width: 600,
            height: 400,
        };
        let plain = band_svg(&spec).unwrap();
        let spec = BandSpec {
            marks: &marks,
            ..spec
        };
        let svg = band_svg(&spec).unwrap();
        let dash = r##"stroke="#595959""##;
        assert_eq!(plain.matches(dash).count(), 0);
        assert!(svg.matches(dash).count() >= 2);
        assert_eq!(text_count(&svg, "optimum"), 1);
        assert_eq!(text_count(&svg, "reference robot"), 1);
        assert!(!svg.contains("far away"));
    }

    #[test]
    fn non_finite_marks_are_refused() {
        let xs = [0.0, 1.0];
        let v = grid(&xs, &xs, |x, y| x + y);
        for bad in [
            Mark {
                x: f64::NAN,
                y: 0.0,
                label: "a".into(),
            },
            Mark {
                x: 0.0,
                y: f64::INFINITY,
                label: "b".into(),
            },
        ] {
            let marks = [marks()[0].clone(), bad];
            let h = HeatSpec {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                value_label: String::new(),
                xs: &xs,
                ys: &xs,
                values: &v,
                contours: 2,
                marks: &marks,
                width: 300,
                height: 200,
            };
            assert!(matches!(heat_svg(&h), Err(VizError::Input(_))));
            let b = BandSpec {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                x: &xs,
                lo: &xs,
                hi: &xs,
                marks: &marks,
                width: 300,
                height: 200,
            };
            assert!(matches!(band_svg(&b), Err(VizError::Input(_))));
            assert!(matches!(
                band_png(&b, Path::new("unused.png")),
                Err(VizError::Input(_))
            ));
        }
    }
}
