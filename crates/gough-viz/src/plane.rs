//! Generic 2D plots of classified cells (polygons) with named axes and overlay curves, as SVG
//! strings and PNG files (e.g. a certified paving of two angles).
//!
//! Cells are drawn class by class: outside (light grey), inside (bluish green), singular
//! (vermillion), boundary (orange), the Okabe–Ito colours, each filled and outlined in its colour; each class present gets a legend
//! entry. Curves are drawn on top as polylines with their label in the legend. The axes cover
//! the given range, or the hull of the cells and curves, with an equal scale on both axes.

use crate::error::VizError;
use crate::font::{self, FAMILY};
use crate::style;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// The class of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellClass {
    /// Proved inside the set.
    Inside,
    /// Proved outside (e.g. a leg out of its stroke).
    Outside,
    /// Proved singular (e.g. det J of the wrong sign).
    Singular,
    /// Undecided.
    Boundary,
}

impl CellClass {
    /// The legend text.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Inside => "inside",
            Self::Outside => "outside",
            Self::Singular => "singular",
            Self::Boundary => "boundary",
        }
    }

    fn color(self) -> RGBColor {
        match self {
            Self::Inside => style::INNER,
            Self::Outside => style::OUTER,
            Self::Singular => style::SINGULAR,
            Self::Boundary => style::BOUNDARY,
        }
    }
}

/// A filled polygon (at least three vertices, plot coordinates).
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    pub polygon: Vec<[f64; 2]>,
    pub class: CellClass,
}

impl Cell {
    /// The rectangle `[u0, u1] × [v0, v1]`.
    #[must_use]
    pub fn rect(u: [f64; 2], v: [f64; 2], class: CellClass) -> Self {
        Self {
            polygon: vec![[u[0], v[0]], [u[1], v[0]], [u[1], v[1]], [u[0], v[1]]],
            class,
        }
    }
}

/// A polyline drawn over the cells, named in the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub points: Vec<[f64; 2]>,
}

/// What to draw.
#[derive(Clone, Debug)]
pub struct PlaneSpec<'a> {
    /// Title above the plot (none if empty).
    pub title: String,
    /// Horizontal axis name with its unit, e.g. `phi [deg]`.
    pub x_label: String,
    /// Vertical axis name with its unit.
    pub y_label: String,
    pub cells: &'a [Cell],
    pub curves: &'a [Curve],
    /// `[u0, u1, v0, v1]`; `None`: the hull of cells and curves.
    pub range: Option<[f64; 4]>,
    /// Image width in pixels, `200..=16384`.
    pub width: u32,
    /// Image height in pixels, `200..=16384`.
    pub height: u32,
}

impl<'a> PlaneSpec<'a> {
    /// An 800 × 800 plot of `cells` with no curves.
    #[must_use]
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        cells: &'a [Cell],
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            cells,
            curves: &[],
            range: None,
            width: 800,
            height: 800,
        }
    }
}

const MARGIN: u32 = 15;
const X_LABELS: u32 = 45;
const Y_LABELS: u32 = 65;
const CAPTION: u32 = 20;
const CURVE: RGBColor = RGBColor(0, 0, 0);

fn finite(p: &[f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// Checks the spec and returns the plot range.
fn check(spec: &PlaneSpec) -> Result<[f64; 4], VizError> {
    for (name, n) in [("width", spec.width), ("height", spec.height)] {
        if !(200..=16384).contains(&n) {
            return Err(VizError::Input(format!(
                "image {name} {n} is not in 200..=16384"
            )));
        }
    }
    for (k, c) in spec.cells.iter().enumerate() {
        if c.polygon.len() < 3 || !c.polygon.iter().all(finite) {
            return Err(VizError::Input(format!(
                "cell {k}: a polygon needs at least 3 finite vertices"
            )));
        }
    }
    for c in spec.curves {
        if !c.points.iter().all(finite) {
            return Err(VizError::Input(format!(
                "curve {:?} has a non-finite point",
                c.label
            )));
        }
    }
    let mut r = match spec.range {
        Some(r) => {
            if !(r.iter().all(|v| v.is_finite()) && r[0] < r[1] && r[2] < r[3]) {
                return Err(VizError::Input(format!("bad plot range {r:?}")));
            }
            r
        }
        None => {
            let mut h = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            let pts = spec
                .cells
                .iter()
                .flat_map(|c| c.polygon.iter())
                .chain(spec.curves.iter().flat_map(|c| c.points.iter()));
            for p in pts {
                h = [
                    h[0].min(p[0]),
                    h[1].max(p[0]),
                    h[2].min(p[1]),
                    h[3].max(p[1]),
                ];
            }
            if !(h[0] < h[1] && h[2] < h[3]) {
                h = [-1.0, 1.0, -1.0, 1.0];
            }
            let pad = 0.03 * (h[1] - h[0]).max(h[3] - h[2]);
            [h[0] - pad, h[1] + pad, h[2] - pad, h[3] + pad]
        }
    };
    // Equal scale on both axes.
    let pw = f64::from(spec.width.saturating_sub(2 * MARGIN + Y_LABELS).max(1));
    let cap = if spec.title.is_empty() {
        0
    } else {
        CAPTION + 12
    };
    let ph = f64::from(
        spec.height
            .saturating_sub(2 * MARGIN + X_LABELS + cap)
            .max(1),
    );
    let s = ((r[1] - r[0]) / pw).max((r[3] - r[2]) / ph);
    let (du, dv) = (
        0.5 * (s * pw - (r[1] - r[0])),
        0.5 * (s * ph - (r[3] - r[2])),
    );
    r = [r[0] - du, r[1] + du, r[2] - dv, r[3] + dv];
    Ok(r)
}

fn plot<E: std::fmt::Display>(e: E) -> VizError {
    VizError::Plot(e.to_string())
}

fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &PlaneSpec,
    range: [f64; 4],
) -> Result<(), VizError> {
    font::ensure()?;
    root.fill(&WHITE).map_err(plot)?;
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS);
    if !spec.title.is_empty() {
        builder.caption(&spec.title, (FAMILY, CAPTION));
    }
    let mut chart = builder
        .build_cartesian_2d(range[0]..range[1], range[2]..range[3])
        .map_err(plot)?;
    let (du, dv) = (
        style::tick_decimals(range[1] - range[0]),
        style::tick_decimals(range[3] - range[2]),
    );
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(spec.x_label.as_str())
        .y_desc(spec.y_label.as_str())
        .x_label_formatter(&|x| style::display_number(*x, du))
        .y_label_formatter(&|y| style::display_number(*y, dv))
        .label_style((FAMILY, style::TICK_FONT))
        .axis_desc_style((FAMILY, style::AXIS_FONT))
        .draw()
        .map_err(plot)?;
    for class in [
        CellClass::Outside,
        CellClass::Inside,
        CellClass::Singular,
        CellClass::Boundary,
    ] {
        let cells: Vec<&Cell> = spec.cells.iter().filter(|c| c.class == class).collect();
        if cells.is_empty() {
            continue;
        }
        let color = class.color();
        // An outline in the fill colour closes the seams between neighbouring cells.
        chart
            .draw_series(cells.iter().map(|c| {
                let mut v: Vec<(f64, f64)> = c.polygon.iter().map(|p| (p[0], p[1])).collect();
                v.push(v[0]);
                PathElement::new(v, color.stroke_width(1))
            }))
            .map_err(plot)?;
        chart
            .draw_series(cells.iter().map(|c| {
                Polygon::new(
                    c.polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    color.filled(),
                )
            }))
            .map_err(plot)?
            .label(class.label())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
    }
    let style = CURVE.stroke_width(2);
    for c in spec.curves {
        chart
            .draw_series(std::iter::once(PathElement::new(
                c.points.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                style,
            )))
            .map_err(plot)?
            .label(c.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], style));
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

/// Renders the plot as an SVG document.
pub fn plane_svg(spec: &PlaneSpec) -> Result<String, VizError> {
    let range = check(spec)?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (spec.width, spec.height)).into_drawing_area();
        render(&root, spec, range)?;
        root.present().map_err(plot)?;
    }
    Ok(out)
}

/// Renders the plot as an RGB PNG file of `width × height` pixels.
pub fn plane_png(spec: &PlaneSpec, path: &Path) -> Result<(), VizError> {
    let range = check(spec)?;
    let (w, h) = (spec.width, spec.height);
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        render(&root, spec, range)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn cells() -> Vec<Cell> {
        vec![
            Cell::rect([-1.0, 0.0], [-1.0, 0.0], CellClass::Inside),
            Cell::rect([0.0, 1.0], [-1.0, 0.0], CellClass::Outside),
            Cell::rect([0.0, 1.0], [0.0, 1.0], CellClass::Singular),
            Cell {
                polygon: vec![[-1.0, 0.0], [0.0, 0.0], [-0.5, 1.0]],
                class: CellClass::Boundary,
            },
        ]
    }

    #[test]
    fn svg_has_every_class_the_curve_and_the_axis_names() {
        let c = cells();
        let curves = [Curve {
            label: "alpha = 0.5".into(),
            points: vec![
                [-0.5, -0.5],
                [0.5, -0.5],
                [0.5, 0.5],
                [-0.5, 0.5],
                [-0.5, -0.5],
            ],
        }];
        let mut spec = PlaneSpec::new("t", "phi [deg]", "theta [deg]", &c);
        spec.curves = &curves;
        let svg = plane_svg(&spec).unwrap();
        for label in [
            "inside",
            "outside",
            "singular",
            "boundary",
            "alpha = 0.5",
            "phi [deg]",
        ] {
            assert!(svg.contains(label), "{label}");
        }
        // Each class: its cell and its legend key.
        for fill in ["#009E73", "#D3D3D3", "#D55E00", "#E69F00"] {
            assert!(
                svg.matches(&format!("fill=\"{fill}\"")).count() >= 2,
                "{fill}"
            );
        }
        // A class that is absent is not in the legend.
        let one = [c[0].clone()];
        let svg = plane_svg(&PlaneSpec::new("", "x", "y", &one)).unwrap();
        assert!(svg.contains("inside") && !svg.contains("singular"));
    }

    #[test]
    fn png_decodes_and_bad_input_is_refused() {
        let c = cells();
        let dir = std::env::temp_dir().join(format!("gough-viz-plane-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let mut spec = PlaneSpec::new("t", "x", "y", &c);
        spec.width = 300;
        spec.height = 250;
        plane_png(&spec, &path).unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let reader = dec.read_info().unwrap();
        assert_eq!((reader.info().width, reader.info().height), (300, 250));
        std::fs::remove_dir_all(&dir).unwrap();
        let bad = [Cell {
            polygon: vec![[0.0, 0.0], [f64::NAN, 1.0], [1.0, 1.0]],
            class: CellClass::Inside,
        }];
        assert!(matches!(
            plane_svg(&PlaneSpec::new("", "x", "y", &bad)),
            Err(VizError::Input(_))
        ));
        spec.range = Some([1.0, 0.0, 0.0, 1.0]);
        assert!(matches!(plane_svg(&spec), Err(VizError::Input(_))));
    }
}
