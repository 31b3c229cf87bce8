//! Shared geometry: balls, meshes, class codes and input checks.

use crate::error::VizError;
use gough_core::{IntervalBox, Status};

/// A ball (e.g. the maximal singularity-free sphere), in mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Centre `(x, y, z)`.
    pub center: [f64; 3],
    /// Radius, `>= 0`.
    pub radius: f64,
}

/// A polygon mesh: vertices and faces given as vertex indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 3]>,
    /// Faces, each a list of indices into `vertices`.
    pub faces: Vec<Vec<u32>>,
}

impl Ball {
    /// Checks that the centre and radius are finite and the radius is `>= 0`.
    pub fn check(&self) -> Result<(), VizError> {
        if self.center.iter().all(|c| c.is_finite())
            && self.radius.is_finite()
            && self.radius >= 0.0
        {
            Ok(())
        } else {
            Err(VizError::Input(format!("bad ball {self:?}")))
        }
    }

    /// UV sphere with `stacks >= 2` latitude bands and `slices >= 3` longitude sectors.
    ///
    /// Triangles are oriented counter-clockwise seen from outside; the mesh has
    /// `(stacks - 1) * slices + 2` vertices and `2 * (stacks - 1) * slices` triangles.
    pub fn mesh(&self, stacks: u32, slices: u32) -> Result<PolyMesh, VizError> {
        self.check()?;
        if stacks < 2 || slices < 3 || stacks > 4096 || slices > 4096 {
            return Err(VizError::Input(format!(
                "sphere needs 2..=4096 stacks and 3..=4096 slices, got {stacks} and {slices}"
            )));
        }
        let [cx, cy, cz] = self.center;
        let r = self.radius;
        let mut vertices = Vec::with_capacity(((stacks - 1) * slices + 2) as usize);
        vertices.push([cx, cy, cz + r]);
        for i in 1..stacks {
            let theta = std::f64::consts::PI * f64::from(i) / f64::from(stacks);
            for j in 0..slices {
                let phi = std::f64::consts::TAU * f64::from(j) / f64::from(slices);
                vertices.push([
                    cx + r * theta.sin() * phi.cos(),
                    cy + r * theta.sin() * phi.sin(),
                    cz + r * theta.cos(),
                ]);
            }
        }
        let south = vertices.len() as u32;
        vertices.push([cx, cy, cz - r]);
        let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
        let mut faces = Vec::with_capacity((2 * (stacks - 1) * slices) as usize);
        for j in 0..slices {
            faces.push(vec![0, ring(1, j), ring(1, j + 1)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                let (a, b) = (ring(i, j), ring(i, j + 1));
                let (c, d) = (ring(i + 1, j), ring(i + 1, j + 1));
                faces.push(vec![a, c, d]);
                faces.push(vec![a, d, b]);
            }
        }
        for j in 0..slices {
            faces.push(vec![south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
        }
        Ok(PolyMesh { vertices, faces })
    }
}

/// Integer code of a class in exported files: 0 inner, 1 outer, 2 boundary, 3 pending.
#[must_use]
pub fn class_code(s: Status) -> u8 {
    match s {
        Status::Inner => 0,
        Status::Outer => 1,
        Status::Boundary => 2,
        Status::Pending => 3,
    }
}

/// Inverse of [`class_code`].
#[must_use]
pub fn class_from_code(c: i64) -> Option<Status> {
    match c {
        0 => Some(Status::Inner),
        1 => Some(Status::Outer),
        2 => Some(Status::Boundary),
        3 => Some(Status::Pending),
        _ => None,
    }
}

/// Bounds `[(lo, hi); 3]` of a non-empty 3D box, or an input error naming entry `index`.
pub(crate) fn bounds3(b: &IntervalBox, index: usize) -> Result<[(f64, f64); 3], VizError> {
    if b.dim() != 3 {
        return Err(VizError::Input(format!(
            "box {index} has dimension {}, expected 3",
            b.dim()
        )));
    }
    let mut out = [(0.0, 0.0); 3];
    for (i, o) in out.iter_mut().enumerate() {
        let e = b.get(i);
        if e.is_empty() || !e.inf().is_finite() || !e.sup().is_finite() {
            return Err(VizError::Input(format!(
                "box {index} is empty or unbounded: {b}"
            )));
        }
        *o = (e.inf(), e.sup());
    }
    Ok(out)
}

/// Bounds, class and depth of one box.
pub(crate) type Entry = ([(f64, f64); 3], Status, u32);

/// Bounds, class and depth of the boxes whose class is in `classes`, in input order.
pub(crate) fn select(
    boxes: &[(IntervalBox, Status, u32)],
    classes: &[Status],
) -> Result<Vec<Entry>, VizError> {
    let mut out = Vec::new();
    for (k, (b, s, d)) in boxes.iter().enumerate() {
        if classes.contains(s) {
            if *d > i32::MAX as u32 {
                return Err(VizError::Input(format!(
                    "box {k} has depth {d} > {}",
                    i32::MAX
                )));
            }
            out.push((bounds3(b, k)?, *s, *d));
        }
    }
    Ok(out)
}

/// Checks that every coordinate of every point is finite.
pub(crate) fn check_points(points: &[[f64; 3]]) -> Result<(), VizError> {
    match points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(i) => Err(VizError::Input(format!(
            "point {i} is not finite: {:?}",
            points[i]
        ))),
        None => Ok(()),
    }
}

/// Calls a progress callback at the start, every `STEP` items and once at the end.
pub(crate) struct Ticker<'a> {
    f: Option<&'a mut dyn FnMut(u64, u64)>,
    total: u64,
    next: u64,
}

impl<'a> Ticker<'a> {
    const STEP: u64 = 4096;

    pub(crate) fn new(f: Option<&'a mut dyn FnMut(u64, u64)>, total: u64) -> Self {
        let mut t = Self {
            f,
            total,
            next: Self::STEP,
        };
        t.report(0);
        t
    }

    /// Reports `done` items once per step (never `total`: that is left to [`Self::finish`]).
    pub(crate) fn tick(&mut self, done: u64) {
        if done >= self.next && done < self.total {
            self.next = done + Self::STEP;
            self.report(done);
        }
    }

    /// Reports completion.
    pub(crate) fn finish(&mut self) {
        self.report(self.total);
    }

    fn report(&mut self, done: u64) {
        if let Some(f) = self.f.as_mut() {
            f(done, self.total);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_counts_and_orientation() {
        let b = Ball {
            center: [1.0, -2.0, 3.0],
            radius: 2.5,
        };
        let m = b.mesh(8, 12).unwrap();
        assert_eq!(m.vertices.len(), 7 * 12 + 2);
        assert_eq!(m.faces.len(), 2 * 7 * 12);
        for v in &m.vertices {
            let d = ((v[0] - 1.0).powi(2) + (v[1] + 2.0).powi(2) + (v[2] - 3.0).powi(2)).sqrt();
            assert!((d - 2.5).abs() < 1e-12);
        }
        for f in &m.faces {
            let [p, q, r] = [0, 1, 2].map(|k| m.vertices[f[k] as usize]);
            let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let w = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            let c = [0, 1, 2].map(|k| (p[k] + q[k] + r[k]) / 3.0 - b.center[k]);
            assert!(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] > 0.0);
        }
        assert!(b.mesh(1, 12).is_err());
        assert!(Ball {
            radius: f64::NAN,
            ..b
        }
        .mesh(4, 4)
        .is_err());
    }

    #[test]
    fn codes_round_trip() {
        for s in [
            Status::Inner,
            Status::Outer,
            Status::Boundary,
            Status::Pending,
        ] {
            assert_eq!(class_from_code(i64::from(class_code(s))), Some(s));
        }
        assert_eq!(class_from_code(4), None);
    }
}
