//! A small hand-built report, showing the typed API.
//!
//! ```text
//! cargo run --release -p gough-report --example sample_report -- out.html
//! ```
//!
//! The numbers are made up: a few boxes around a ball, no computation. Real
//! reports come from `gough report`.

use gough_report::{write_html, Bounds, Counts, Msfs, Paving, Radius, ReportData, Timings, Volume};

/// A ring of `n` cubes of side `s` at distance `r` from the z axis, at height `z`.
fn ring(n: usize, r: f64, z: f64, s: f64) -> Vec<Bounds> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let (x, y) = (r * a.cos(), r * a.sin());
            [x, x + s, y, y + s, z, z + s]
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "sample-report.html".into());
    let boundary: Vec<Bounds> = (0..8)
        .flat_map(|k| {
            ring(
                48,
                120.0 - 10.0 * f64::from(k),
                480.0 + 10.0 * f64::from(k),
                8.0,
            )
        })
        .collect();
    let workspace = Paving {
        eps: 8.0,
        method: "contract".into(),
        counts: Counts {
            inner: 0,
            outer: 0,
            boundary: boundary.len() as u64,
            pending: 0,
        },
        volume: Volume {
            inner: 0.0,
            inner_plus_boundary: boundary.len() as f64 * 512.0,
        },
        elapsed_s: 0.0,
        boundary,
        inner: Vec::new(),
    };
    let data = ReportData {
        title: "sample report (made-up data)".into(),
        region: Some([-150.0, 150.0, -150.0, 150.0, 450.0, 600.0]),
        workspace: Some(workspace),
        msfs: Some(Msfs {
            method: "certified".into(),
            feasible: true,
            center: Some([0.0, 0.0, 520.0]),
            radius: Some(Radius {
                lo: 30.0,
                hi: Some(30.5),
            }),
            active: vec!["made up".into()],
            touching_points: vec![[30.0, 0.0, 520.0]],
            converged: Some(true),
            tol: Some(0.5),
            eps: None,
            note: None,
            elapsed_s: 0.0,
        }),
        timings: Some(Timings::default()),
        ..ReportData::default()
    };
    write_html(&out, &data)?;
    println!("wrote {out}");
    Ok(())
}
