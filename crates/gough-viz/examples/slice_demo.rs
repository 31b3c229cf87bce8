//! Writes a sample slice (SVG and PNG) and 3D exports of a small synthetic paving.
//!
//! Usage: `cargo run --release -p gough-viz --example slice_demo -- OUT_DIR`

use gough_core::{IntervalBox, Status};
use gough_viz::{ply, slice_png, slice_svg, vtk, Axis, Ball, Plane, SliceSpec};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&out)?;
    // Boxes of a 40³ grid over [-200, 200]³ mm, classed against the ball of radius 150 mm.
    let (n, h) = (40, 10.0);
    let mut boxes = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let lo = [i, j, k].map(|v| -200.0 + h * f64::from(v));
                let b = IntervalBox::from_bounds(&[
                    (lo[0], lo[0] + h),
                    (lo[1], lo[1] + h),
                    (lo[2], lo[2] + h),
                ])?;
                let near = lo
                    .iter()
                    .map(|c| {
                        (c.abs().min((c + h).abs()) * (c * (c + h) > 0.0) as u8 as f64).powi(2)
                    })
                    .sum::<f64>();
                let far = lo
                    .iter()
                    .map(|c| c.abs().max((c + h).abs()).powi(2))
                    .sum::<f64>();
                let s = if far <= 150.0f64.powi(2) {
                    Status::Inner
                } else if near > 150.0f64.powi(2) {
                    Status::Outer
                } else {
                    Status::Boundary
                };
                boxes.push((b, s, 15));
            }
        }
    }
    let balls = [Ball {
        center: [30.0, -20.0, 0.0],
        radius: 60.0,
    }];
    let points = [[90.0, -20.0, 2.0]];
    let mut spec = SliceSpec::new(
        "Sample slice z = 5 mm",
        Plane {
            axis: Axis::Z,
            value: 5.0,
        },
        &boxes,
    );
    spec.balls = &balls;
    spec.points = &points;
    spec.draw_outer = true;
    std::fs::write(out.join("slice.svg"), slice_svg(&spec)?)?;
    slice_png(&spec, &out.join("slice.png"))?;
    vtk::write_vtk(
        &out.join("paving.vtk"),
        &boxes,
        &[Status::Inner, Status::Boundary],
        None,
    )?;
    ply::write_ply_boxes(&out.join("boundary.ply"), &boxes, &[Status::Boundary], None)?;
    vtk::write_vtk_ball(&out.join("ball.vtk"), &balls[0], 24, 48)?;
    Ok(())
}
