//! Shared helpers: a hand-made paving and unique temporary directories.

#![allow(dead_code)]

use gough_core::{IntervalBox, Status};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};

/// A 4 × 4 × 4 grid of 10 mm cubes over `[0, 40]³`, classed by the distance of the cube
/// centre to `(20, 20, 20)`: inner below 12, boundary below 18, outer beyond; the cube at
/// the origin corner is pending. Depth is `6 + (i + j + k) % 3`.
pub fn paving() -> Vec<(IntervalBox, Status, u32)> {
    let mut out = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                let lo = [i, j, k].map(|n| 10.0 * f64::from(n));
                let b = IntervalBox::from_bounds(&[
                    (lo[0], lo[0] + 10.0),
                    (lo[1], lo[1] + 10.0),
                    (lo[2], lo[2] + 10.0),
                ])
                .unwrap();
                let d = lo
                    .iter()
                    .map(|c| (c + 5.0 - 20.0).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let s = if i + j + k == 0 {
                    Status::Pending
                } else if d < 12.0 {
                    Status::Inner
                } else if d < 18.0 {
                    Status::Boundary
                } else {
                    Status::Outer
                };
                out.push((b, s, 6 + (i + j + k) % 3));
            }
        }
    }
    out
}

/// Number of boxes of class `s`.
pub fn count(p: &[(IntervalBox, Status, u32)], s: Status) -> usize {
    p.iter().filter(|e| e.1 == s).count()
}

/// Sum of box volumes (midpoints of the enclosures).
pub fn volume(p: &[(IntervalBox, Status, u32)]) -> f64 {
    p.iter().map(|e| e.0.volume().mid()).sum()
}

/// A fresh, empty directory under the system temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    static N: AtomicU32 = AtomicU32::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!(
        "gough-viz-{tag}-{}-{nanos}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path under a directory that does not exist.
pub fn unwritable(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join(format!("gough-viz-missing-{}", std::process::id()))
        .join("no")
        .join("such")
        .join(name)
}
