//! Static 3D pictures of box sets and balls (PNG), like the paper's Figs. 3(b), 4(b) and 5:
//! an orthographic view from an azimuth and an elevation, boxes drawn with the painter's
//! algorithm (far to near, the three faces turned to the viewer, shaded by orientation);
//! balls on top, translucent.

use crate::error::VizError;
use crate::font::{self, FAMILY};
use crate::geom::Ball;
use gough_core::IntervalBox;
use plotters::prelude::*;
use std::path::Path;

/// What a 3D picture shows.
pub struct View3dSpec<'a> {
    pub title: String,
    /// Box sets with their colours `[r, g, b]`, drawn together (depth-sorted).
    pub layers: Vec<(&'a [IntervalBox], [u8; 3])>,
    pub balls: &'a [Ball],
    pub ball_rgb: [u8; 3],
    pub width: u32,
    pub height: u32,
    /// Degrees: the viewer's direction about the z axis, and above the xy plane.
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

/// Screen axes and viewer direction of an orthographic view.
struct Camera {
    right: [f64; 3],
    up: [f64; 3],
    toward: [f64; 3],
}

impl Camera {
    fn new(az: f64, el: f64) -> Self {
        let (a, e) = (az.to_radians(), el.to_radians());
        Self {
            right: [-a.sin(), a.cos(), 0.0],
            up: [-e.sin() * a.cos(), -e.sin() * a.sin(), e.cos()],
            toward: [e.cos() * a.cos(), e.cos() * a.sin(), e.sin()],
        }
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn screen(&self, p: [f64; 3]) -> (f64, f64) {
        (Self::dot(p, self.right), Self::dot(p, self.up))
    }
    fn depth(&self, p: [f64; 3]) -> f64 {
        Self::dot(p, self.toward)
    }
}

enum Item {
    Face([(f64, f64); 4], RGBColor),
    Disc((f64, f64), f64, RGBColor),
}

fn corners(b: &IntervalBox) -> ([f64; 3], [f64; 3]) {
    (
        [0, 1, 2].map(|k| b.get(k).inf()),
        [0, 1, 2].map(|k| b.get(k).sup()),
    )
}

fn shade(c: [u8; 3], f: f64) -> RGBColor {
    let s = |v: u8| (f64::from(v) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(s(c[0]), s(c[1]), s(c[2]))
}

/// Renders the picture as an RGB PNG.
pub fn view3d_png(spec: &View3dSpec, path: &Path) -> Result<(), VizError> {
    font::ensure()?;
    let cam = Camera::new(spec.azimuth_deg, spec.elevation_deg);
    // Items with their depth, far first.
    let mut items: Vec<(f64, Item)> = Vec::new();
    for (boxes, rgb) in &spec.layers {
        for b in *boxes {
            if b.dim() != 3 || b.is_empty() {
                return Err(VizError::Input(
                    "3D pictures take non-empty 3D boxes".into(),
                ));
            }
            let (lo, hi) = corners(b);
            let mid = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
            // The three faces turned to the viewer: top lighter than the sides.
            for (k, light) in [(2usize, 1.0), (0, 0.8), (1, 0.65)] {
                let t = cam.toward[k];
                if t == 0.0 {
                    continue;
                }
                let v = if t > 0.0 { hi[k] } else { lo[k] };
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let quad = [
                    (lo[i], lo[j]),
                    (hi[i], lo[j]),
                    (hi[i], hi[j]),
                    (lo[i], hi[j]),
                ]
                .map(|(a, bb)| {
                    let mut p = [0.0; 3];
                    p[k] = v;
                    p[i] = a;
                    p[j] = bb;
                    cam.screen(p)
                });
                items.push((cam.depth(mid), Item::Face(quad, shade(*rgb, light))));
            }
        }
    }
    // Balls last, translucent: the MSFS lies inside the workspace, behind its boundary boxes.
    for ball in spec.balls {
        items.push((
            f64::INFINITY,
            Item::Disc(
                cam.screen(ball.center),
                ball.radius,
                shade(spec.ball_rgb, 1.0),
            ),
        ));
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Fit the picture: equal scales, a margin, room for the title.
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (_, it) in &items {
        match it {
            Item::Face(q, _) => {
                for &(u, v) in q {
                    (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
                }
            }
            Item::Disc((u, v), r, _) => {
                (u0, u1, v0, v1) = (u0.min(u - r), u1.max(u + r), v0.min(v - r), v1.max(v + r));
            }
        }
    }
    if !(u0.is_finite() && v0.is_finite()) {
        (u0, u1, v0, v1) = (-1.0, 1.0, -1.0, 1.0);
    }
    let (w, h) = (spec.width, spec.height);
    let (top, margin) = (48.0, 24.0);
    let sx = (f64::from(w) - 2.0 * margin) / (u1 - u0).max(1e-9);
    let sy = (f64::from(h) - top - margin) / (v1 - v0).max(1e-9);
    let s = sx.min(sy);
    let cu = 0.5 * (u0 + u1);
    let cv = 0.5 * (v0 + v1);
    let px = |(u, v): (f64, f64)| -> (i32, i32) {
        (
            (f64::from(w) / 2.0 + (u - cu) * s).round() as i32,
            (top + (f64::from(h) - top - margin) / 2.0 - (v - cv) * s).round() as i32,
        )
    };
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| VizError::Plot(e.to_string());
        root.fill(&WHITE).map_err(e)?;
        for (_, it) in &items {
            match it {
                Item::Face(q, c) => {
                    let pts: Vec<(i32, i32)> = q.iter().map(|&p| px(p)).collect();
                    root.draw(&Polygon::new(pts.clone(), c.filled()))
                        .map_err(e)?;
                    let mut closed = pts;
                    closed.push(closed[0]);
                    root.draw(&PathElement::new(closed, shade([c.0, c.1, c.2], 0.7)))
                        .map_err(e)?;
                }
                Item::Disc(p, r, c) => {
                    let rp = (r * s).round().max(1.0) as i32;
                    root.draw(&Circle::new(px(*p), rp, c.mix(0.55).filled()))
                        .map_err(e)?;
                    root.draw(&Circle::new(px(*p), rp, c.stroke_width(2)))
                        .map_err(e)?;
                }
            }
        }
        root.draw(&Text::new(
            spec.title.clone(),
            (12, 12),
            (FAMILY, 20).into_font().color(&BLACK),
        ))
        .map_err(e)?;
        root.present().map_err(|e| VizError::Plot(e.to_string()))?;
    }
    crate::slice::write_png(path, w, h, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_and_a_ball_are_drawn_in_their_colours() {
        let b = IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0), (0.0, 1.0)]).unwrap();
        let balls = [Ball {
            center: [3.0, 0.5, 0.5],
            radius: 0.5,
        }];
        let dir = std::env::temp_dir().join(format!("gough-view3d-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("v.png");
        let boxes = [b];
        let spec = View3dSpec {
            title: "test".into(),
            layers: vec![(&boxes[..], [0, 158, 115])],
            balls: &balls,
            ball_rgb: [0, 114, 178],
            width: 300,
            height: 200,
            azimuth_deg: -60.0,
            elevation_deg: 25.0,
        };
        view3d_png(&spec, &path).unwrap();
        let dec = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let mut r = dec.read_info().unwrap();
        let mut img = vec![0; r.output_buffer_size()];
        r.next_frame(&mut img).unwrap();
        let px: Vec<[u8; 3]> = img.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        // The top face's colour and some of the ball's appear.
        assert!(px.contains(&[0, 158, 115]), "no box colour");
        assert!(
            px.iter().filter(|p| p[2] > 150 && p[0] < 150).count() > 50,
            "no ball"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
