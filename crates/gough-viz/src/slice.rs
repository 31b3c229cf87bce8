//! 2D slices of pavings, as SVG strings and PNG files.
//!
//! A slice is the plane `axis = value`. Every box that meets the plane (closed boxes:
//! `lo <= value <= hi`) is drawn as a rectangle in the two other coordinates, in this
//! order: outer (light grey, only with [`SliceSpec::draw_outer`]), inner (bluish green),
//! boundary (orange), pending (reddish purple), then the `Boundary` boxes of the singular
//! paving (vermillion): the Okabe–Ito palette, safe for colour-blind readers. Balls are drawn
//! as their cross-section circles (blue), points within the tolerance of the plane as black
//! dots, the section of [`SliceSpec::region`] as a dashed dark-grey frame. Rectangles are
//! snapped to pixels and are at least one pixel wide, so thin boxes stay visible. The legend
//! names every class drawn.
//!
//! The axes cover [`SliceSpec::extent`] when given. Otherwise they frame the section: the
//! inner, boundary and pending workspace boxes meeting the plane, the ball circles and the
//! dots, with a margin of 5 % of the larger side (at least 3 mm) and a roughly equal scale on
//! both axes; a section with none of these falls back to the hull of all boxes of both
//! pavings. Titles and ticks are rounded and use the minus sign U+2212.

use crate::error::VizError;
use crate::font::{self, FAMILY};
use crate::geom::{bounds3, check_points, Ball};
use crate::style::{
    display_number, tick_decimals, AXIS_FONT, BALL, BOUNDARY, INNER, LEGEND_FONT, OUTER, PENDING,
    REGION, SINGULAR, TICK_FONT,
};
use gough_core::{IntervalBox, Status};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// `x`.
    X,
    /// `y`.
    Y,
    /// `z`.
    Z,
}

impl Axis {
    /// Index of the coordinate (0, 1, 2).
    #[must_use]
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Lower-case name (`"x"`, `"y"`, `"z"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }

    /// The two other axes, in increasing order: horizontal then vertical axis of a slice.
    #[must_use]
    pub fn others(self) -> (Axis, Axis) {
        match self {
            Axis::X => (Axis::Y, Axis::Z),
            Axis::Y => (Axis::X, Axis::Z),
            Axis::Z => (Axis::X, Axis::Y),
        }
    }
}

/// The plane `axis = value` (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Normal axis.
    pub axis: Axis,
    /// Coordinate of the plane along `axis`.
    pub value: f64,
}

/// What to draw in one slice.
#[derive(Clone, Debug)]
pub struct SliceSpec<'a> {
    /// Title above the plot (none if empty).
    pub title: String,
    /// The slicing plane.
    pub plane: Plane,
    /// Workspace paving: `(box, class, depth)`.
    pub workspace: &'a [(IntervalBox, Status, u32)],
    /// Singularity paving; only its `Boundary` boxes are drawn.
    pub singular: &'a [(IntervalBox, Status, u32)],
    /// Balls (e.g. the MSFS), drawn as cross-section circles.
    pub balls: &'a [Ball],
    /// Points (e.g. touching points), drawn when near the plane.
    pub points: &'a [[f64; 3]],
    /// Largest distance to the plane of a drawn point; `None`: 1 % of the larger plot side.
    pub point_tol: Option<f64>,
    /// Also draw outer boxes.
    pub draw_outer: bool,
    /// Image width in pixels, `200..=16384`.
    pub width: u32,
    /// Image height in pixels, `200..=16384`.
    pub height: u32,
    /// Legend labels of the layers.
    pub labels: Labels,
    /// Axes range `[u0, u1, v0, v1]` (horizontal then vertical axis of the slice, see
    /// [`Axis::others`]), drawn as given; `None`: framed on the section.
    pub extent: Option<[f64; 4]>,
    /// A region `[x, y, z]` (lo, hi) that clips the paving, drawn as a dashed frame where the
    /// plane crosses it; `None`: no frame.
    pub region: Option<[(f64, f64); 3]>,
}

/// Legend labels of the layers of a slice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Labels {
    pub outer: String,
    pub inner: String,
    pub boundary: String,
    pub pending: String,
    pub singular: String,
    pub ball: String,
    pub points: String,
    pub region: String,
}

impl Default for Labels {
    /// Each class named with what it means, e.g. `inner: in the workspace`.
    fn default() -> Self {
        Self {
            outer: "outer: out of the workspace".into(),
            inner: "inner: in the workspace".into(),
            boundary: "boundary: undecided at eps".into(),
            pending: "pending: undecided, budget spent".into(),
            singular: "singular: det J may vanish".into(),
            ball: "MSFS ball (section)".into(),
            points: "touching points".into(),
            region: "region (edge of the paving)".into(),
        }
    }
}

impl<'a> SliceSpec<'a> {
    /// A 900 × 800 slice of `workspace` with nothing else drawn and no outer boxes.
    #[must_use]
    pub fn new(
        title: impl Into<String>,
        plane: Plane,
        workspace: &'a [(IntervalBox, Status, u32)],
    ) -> Self {
        Self {
            title: title.into(),
            plane,
            workspace,
            singular: &[],
            balls: &[],
            points: &[],
            point_tol: None,
            draw_outer: false,
            width: 900,
            height: 800,
            labels: Labels::default(),
            extent: None,
            region: None,
        }
    }
}

/// Renders the slice as an SVG document.
pub fn slice_svg(spec: &SliceSpec) -> Result<String, VizError> {
    let scene = Scene::build(spec)?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (spec.width, spec.height)).into_drawing_area();
        render(&root, &scene, &spec.title)?;
        root.present().map_err(plot)?;
    }
    Ok(out)
}

/// Renders the slice as an RGB PNG file of `width × height` pixels.
pub fn slice_png(spec: &SliceSpec, path: &Path) -> Result<(), VizError> {
    let scene = Scene::build(spec)?;
    let (w, h) = (spec.width, spec.height);
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        render(&root, &scene, &spec.title)?;
        root.present().map_err(plot)?;
    }
    write_png(path, w, h, &buf)
}

/// Renders slices side by side, one panel each (every panel `width × height` of the first
/// spec), with the same axes range in every panel (the hull of all of them), as an RGB PNG.
pub fn slices_png_row(specs: &[SliceSpec], path: &Path) -> Result<(), VizError> {
    let first = specs
        .first()
        .ok_or_else(|| VizError::Input("no slice to draw".into()))?;
    let n = u32::try_from(specs.len())
        .ok()
        .filter(|&n| n <= 16)
        .ok_or_else(|| VizError::Input("at most 16 panels".into()))?;
    let (pw, h) = (first.width, first.height);
    let mut scenes = specs
        .iter()
        .map(|s| {
            Scene::build(&SliceSpec {
                width: pw,
                height: h,
                ..s.clone()
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut hull = Hull([
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ]);
    for s in &scenes {
        if !s.hull.is_empty() {
            hull.add(s.hull.0);
        }
    }
    let titled = specs.iter().any(|s| !s.title.is_empty());
    let range = match first.extent {
        Some(e) => e,
        None => fit_range(&hull, pw, h, titled),
    };
    for s in &mut scenes {
        s.range = range;
        s.region_edges = region_edges(s.region, range);
    }
    let w = pw * n;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let panels = root.split_evenly((1, n as usize));
        for ((area, scene), spec) in panels.iter().zip(&scenes).zip(specs) {
            render(area, scene, &spec.title)?;
        }
        root.present().map_err(plot)?;
    }
    write_png(path, w, h, &buf)
}

pub(crate) fn write_png(path: &Path, w: u32, h: u32, buf: &[u8]) -> Result<(), VizError> {
    let file = File::create(path).map_err(|e| VizError::write(path, e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let png_err = |e: png::EncodingError| match e {
        png::EncodingError::IoError(e) => VizError::write(path, e),
        e => VizError::Plot(e.to_string()),
    };
    let mut writer = enc.write_header().map_err(png_err)?;
    writer.write_image_data(buf).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

const MARGIN: u32 = 15;
const X_LABELS: u32 = 45;
const Y_LABELS: u32 = 75;
const CAPTION: u32 = 22;

/// Boxes of one colour, as `[u_lo, u_hi, v_lo, v_hi]`.
struct Layer {
    label: String,
    color: RGBColor,
    rects: Vec<[f64; 4]>,
    in_legend: bool,
}

/// Everything to draw, in plot coordinates.
struct Scene {
    u: Axis,
    v: Axis,
    range: [f64; 4],
    /// What frames the axes by default (`[u_lo, u_hi, v_lo, v_hi]`): the section, or when it
    /// is empty the hull of all boxes.
    hull: Hull,
    /// Section of the region `[u0, u1, v0, v1]`, if the plane crosses it.
    region: Option<[f64; 4]>,
    /// Its edges within `range`, as segments.
    region_edges: Vec<[(f64, f64); 2]>,
    labels: Labels,
    layers: Vec<Layer>,
    circles: Vec<Vec<(f64, f64)>>,
    dots: Vec<(f64, f64)>,
    has_balls: bool,
    has_points: bool,
}

/// Running hull `[u_lo, u_hi, v_lo, v_hi]`.
struct Hull([f64; 4]);

impl Hull {
    fn add(&mut self, r: [f64; 4]) {
        self.0[0] = self.0[0].min(r[0]);
        self.0[1] = self.0[1].max(r[1]);
        self.0[2] = self.0[2].min(r[2]);
        self.0[3] = self.0[3].max(r[3]);
    }

    fn is_empty(&self) -> bool {
        !(self.0[0] <= self.0[1] && self.0[2] <= self.0[3])
    }

    fn empty() -> Self {
        Hull([
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ])
    }
}

impl Scene {
    fn build(spec: &SliceSpec) -> Result<Self, VizError> {
        for (name, n) in [("width", spec.width), ("height", spec.height)] {
            if !(200..=16384).contains(&n) {
                return Err(VizError::Input(format!(
                    "image {name} {n} is not in 200..=16384"
                )));
            }
        }
        let value = spec.plane.value;
        if !value.is_finite() {
            return Err(VizError::Input(format!(
                "plane value {value} is not finite"
            )));
        }
        if let Some(t) = spec.point_tol {
            if !(t.is_finite() && t >= 0.0) {
                return Err(VizError::Input(format!(
                    "point tolerance {t} is not finite and >= 0"
                )));
            }
        }
        spec.balls.iter().try_for_each(Ball::check)?;
        check_points(spec.points)?;

        let a = spec.plane.axis.index();
        let (u, v) = spec.plane.axis.others();
        let (iu, iv) = (u.index(), v.index());
        if let Some(e) = spec.extent {
            if !(e.iter().all(|x| x.is_finite()) && e[0] < e[1] && e[2] < e[3]) {
                return Err(VizError::Input(format!(
                    "extent {e:?} is not finite with u0 < u1 and v0 < v1"
                )));
            }
        }
        if let Some(r) = spec.region {
            if !r
                .iter()
                .all(|&(lo, hi)| lo.is_finite() && hi.is_finite() && lo <= hi)
            {
                return Err(VizError::Input(format!(
                    "region {r:?} is not finite with lo <= hi"
                )));
            }
        }
        // `hull`: all boxes (the fallback frame, and the scale of the point tolerance);
        // `section`: what the plane meets.
        let mut hull = Hull::empty();
        let mut section = Hull::empty();

        let lb = &spec.labels;
        let mut layers = vec![
            layer(&lb.outer, OUTER, spec.draw_outer),
            layer(&lb.inner, INNER, true),
            layer(&lb.boundary, BOUNDARY, true),
            layer(&lb.pending, PENDING, false),
            layer(&lb.singular, SINGULAR, false),
        ];
        for (k, (b, s, _)) in spec.workspace.iter().enumerate() {
            let bd = bounds3(b, k)?;
            let l = match s {
                Status::Outer if !spec.draw_outer => continue,
                Status::Outer => 0,
                Status::Inner => 1,
                Status::Boundary => 2,
                Status::Pending => {
                    layers[3].in_legend = true;
                    3
                }
            };
            let r = [bd[iu].0, bd[iu].1, bd[iv].0, bd[iv].1];
            hull.add(r);
            if bd[a].0 <= value && value <= bd[a].1 {
                layers[l].rects.push(r);
                if l > 0 {
                    section.add(r);
                }
            }
        }
        for (k, (b, s, _)) in spec.singular.iter().enumerate() {
            let bd = bounds3(b, k)?;
            if *s != Status::Boundary {
                continue;
            }
            layers[4].in_legend = true;
            let r = [bd[iu].0, bd[iu].1, bd[iv].0, bd[iv].1];
            hull.add(r);
            if bd[a].0 <= value && value <= bd[a].1 {
                layers[4].rects.push(r);
            }
        }

        let mut circles = Vec::new();
        for ball in spec.balls {
            let d = value - ball.center[a];
            if d.abs() > ball.radius {
                continue;
            }
            let rho = (ball.radius * ball.radius - d * d).max(0.0).sqrt();
            let (cu, cv) = (ball.center[iu], ball.center[iv]);
            hull.add([cu - rho, cu + rho, cv - rho, cv + rho]);
            section.add([cu - rho, cu + rho, cv - rho, cv + rho]);
            circles.push(
                (0..=180)
                    .map(|k| {
                        let t = std::f64::consts::TAU * f64::from(k) / 180.0;
                        (cu + rho * t.cos(), cv + rho * t.sin())
                    })
                    .collect(),
            );
        }

        let tol = spec.point_tol.unwrap_or_else(|| {
            if hull.is_empty() {
                0.0
            } else {
                0.01 * (hull.0[1] - hull.0[0]).max(hull.0[3] - hull.0[2])
            }
        });
        let dots: Vec<(f64, f64)> = spec
            .points
            .iter()
            .filter(|p| (p[a] - value).abs() <= tol)
            .map(|p| (p[iu], p[iv]))
            .collect();
        for &(pu, pv) in &dots {
            hull.add([pu, pu, pv, pv]);
            section.add([pu, pu, pv, pv]);
        }
        let frame = if section.is_empty() { hull } else { section };
        let range = match spec.extent {
            Some(e) => e,
            None => fit_range(&frame, spec.width, spec.height, !spec.title.is_empty()),
        };
        let region = spec.region.and_then(|r| {
            (r[a].0 <= value && value <= r[a].1).then_some([r[iu].0, r[iu].1, r[iv].0, r[iv].1])
        });

        Ok(Self {
            u,
            v,
            range,
            hull: frame,
            region,
            region_edges: region_edges(region, range),
            labels: spec.labels.clone(),
            layers,
            circles,
            dots,
            has_balls: !spec.balls.is_empty(),
            has_points: !spec.points.is_empty(),
        })
    }
}

fn layer(label: &str, color: RGBColor, in_legend: bool) -> Layer {
    Layer {
        label: label.to_string(),
        color,
        rects: Vec::new(),
        in_legend,
    }
}

/// The edges of the region's section `r` within `range`, clipped to it.
fn region_edges(r: Option<[f64; 4]>, range: [f64; 4]) -> Vec<[(f64, f64); 2]> {
    let Some([u0, u1, v0, v1]) = r else {
        return Vec::new();
    };
    let [ru0, ru1, rv0, rv1] = range;
    let mut out = Vec::new();
    // Horizontal edges v = const over [u0, u1], vertical edges u = const over [v0, v1].
    for v in [v0, v1] {
        let (a, b) = (u0.max(ru0), u1.min(ru1));
        if (rv0..=rv1).contains(&v) && a < b {
            out.push([(a, v), (b, v)]);
        }
    }
    for u in [u0, u1] {
        let (a, b) = (v0.max(rv0), v1.min(rv1));
        if (ru0..=ru1).contains(&u) && a < b {
            out.push([(u, a), (u, b)]);
        }
    }
    out
}

/// Pads the hull by 5 % of its larger side (at least 3 mm) and widens one side so both axes
/// get about the same scale.
fn fit_range(hull: &Hull, width: u32, height: u32, title: bool) -> [f64; 4] {
    let [mut u0, mut u1, mut v0, mut v1] = if hull.is_empty() {
        [-1.0, 1.0, -1.0, 1.0]
    } else {
        hull.0
    };
    let mut span = (u1 - u0).max(v1 - v0);
    if span <= 0.0 {
        span = 1.0f64.max(1e-6 * (u0.abs() + v0.abs()));
    }
    let pad = (0.05 * span).max(3.0);
    (u0, u1, v0, v1) = (u0 - pad, u1 + pad, v0 - pad, v1 + pad);
    let pw = f64::from(width.saturating_sub(2 * MARGIN + Y_LABELS).max(1));
    let caption = if title { CAPTION + 12 } else { 0 };
    let ph = f64::from(
        height
            .saturating_sub(2 * MARGIN + X_LABELS + caption)
            .max(1),
    );
    let scale = ((u1 - u0) / pw).max((v1 - v0) / ph);
    let (du, dv) = (
        0.5 * (scale * pw - (u1 - u0)),
        0.5 * (scale * ph - (v1 - v0)),
    );
    [u0 - du, u1 + du, v0 - dv, v1 + dv]
}

fn plot<E: std::fmt::Display>(e: E) -> VizError {
    VizError::Plot(e.to_string())
}

fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    title: &str,
) -> Result<(), VizError> {
    font::ensure()?;
    root.fill(&WHITE).map_err(plot)?;
    let [u0, u1, v0, v1] = scene.range;
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS);
    if !title.is_empty() {
        // A long title gets a smaller font, down to 11 px, to fit the width.
        let room = root.dim_in_pixel().0.saturating_sub(2 * MARGIN);
        let mut size = CAPTION;
        while size > 11
            && root
                .estimate_text_size(title, &(FAMILY, size).into_text_style(root))
                .is_ok_and(|(w, _)| w > room)
        {
            size -= 1;
        }
        builder.caption(title, (FAMILY, size));
    }
    let mut chart = builder.build_cartesian_2d(u0..u1, v0..v1).map_err(plot)?;
    let (du, dv) = (tick_decimals(u1 - u0), tick_decimals(v1 - v0));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("{} [mm]", scene.u.name()))
        .y_desc(format!("{} [mm]", scene.v.name()))
        .x_label_formatter(&|x| display_number(*x, du))
        .y_label_formatter(&|y| display_number(*y, dv))
        .label_style((FAMILY, TICK_FONT))
        .axis_desc_style((FAMILY, AXIS_FONT))
        .draw()
        .map_err(plot)?;

    // Backend coordinates are absolute; `root.draw` takes them relative to the area (a panel).
    let (bx, by) = root.get_base_pixel();
    for l in &scene.layers {
        let style = l.color.filled();
        for r in &l.rects {
            // Clipped to the axes (which may frame less than the whole section).
            let r = [r[0].max(u0), r[1].min(u1), r[2].max(v0), r[3].min(v1)];
            if !(r[0] <= r[1] && r[2] <= r[3]) {
                continue;
            }
            let (x0, y0) = chart.backend_coord(&(r[0], r[3]));
            let (x1, y1) = chart.backend_coord(&(r[1], r[2]));
            let (x0, y0, x1, y1) = (x0 - bx, y0 - by, x1 - bx, y1 - by);
            let (x1, y1) = (x1.max(x0 + 1), y1.max(y0 + 1));
            root.draw(&Rectangle::new([(x0, y0), (x1, y1)], style))
                .map_err(plot)?;
        }
        if l.in_legend {
            let c = l.color;
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(plot)?
                .label(l.label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()));
        }
    }

    if !scene.region_edges.is_empty() {
        let style = REGION.stroke_width(2);
        chart
            .draw_series(
                scene
                    .region_edges
                    .iter()
                    .map(|e| DashedPathElement::new(e.to_vec(), 8, 5, style)),
            )
            .map_err(plot)?
            .label(scene.labels.region.as_str())
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 14, y)], 5, 3, style));
    }

    let ball_style = BALL.stroke_width(2);
    let series = chart
        .draw_series(
            scene
                .circles
                .iter()
                .map(|c| PathElement::new(c.clone(), ball_style)),
        )
        .map_err(plot)?;
    if scene.has_balls {
        series
            .label(scene.labels.ball.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], ball_style));
    }
    let series = chart
        .draw_series(
            scene
                .dots
                .iter()
                .map(|&p| Circle::new(p, 3, BLACK.filled())),
        )
        .map_err(plot)?;
    if scene.has_points {
        series
            .label(scene.labels.points.as_str())
            .legend(|(x, y)| Circle::new((x + 6, y), 3, BLACK.filled()));
    }

    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, LEGEND_FONT))
        .draw()
        .map_err(plot)?;
    Ok(())
}
