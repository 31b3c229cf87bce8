//! Platform orientation `Q`, enclosed rigorously.

use crate::kin::M3;
use gough_core::interval::sin_cos_deg;
use gough_core::{point, Interval};
use thiserror::Error;

/// Errors building an orientation.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OrientationError {
    #[error("expected {expected} comma-separated numbers, got {got:?}")]
    Count { expected: usize, got: String },
    #[error("not a number: {0:?}")]
    Number(String),
    #[error("orientation values must be finite")]
    NonFinite,
    #[error("rotation matrix is not orthonormal (max |QᵀQ − I| = {0:.3e} > 1e-9)")]
    NotOrthonormal(f64),
    #[error("rotation matrix has determinant {0}, not +1 (a reflection)")]
    NotRotation(f64),
    #[error("quaternion has zero norm")]
    ZeroQuaternion,
    #[error("unknown Euler convention {0:?} (known: zyx = Rz(psi)·Ry(theta)·Rx(phi))")]
    UnknownConvention(String),
}

/// A rotation matrix enclosed by intervals, with a label saying how it was given.
#[derive(Clone, Debug)]
pub struct Orientation {
    /// Enclosure of `Q` (row-major).
    pub q: M3<Interval>,
    /// How the user gave it, e.g. `euler zyx (10, 5, 0) deg`.
    pub label: String,
}

fn parse_list(s: &str, n: usize) -> Result<Vec<f64>, OrientationError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(OrientationError::Count {
            expected: n,
            got: s.to_string(),
        });
    }
    let v = parts
        .iter()
        .map(|p| {
            p.parse::<f64>()
                .map_err(|_| OrientationError::Number((*p).to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(OrientationError::NonFinite);
    }
    Ok(v)
}

fn mat_mul(a: &M3<Interval>, b: &M3<Interval>) -> M3<Interval> {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c])
    })
}

impl Orientation {
    /// `Q = I`.
    #[must_use]
    pub fn identity() -> Self {
        let q =
            std::array::from_fn(|r| std::array::from_fn(|c| point(if r == c { 1.0 } else { 0.0 })));
        Self {
            q,
            label: "identity".into(),
        }
    }

    /// A row-major matrix taken as exact; must be orthonormal within 1e-9 with det +1.
    pub fn from_matrix(m: [f64; 9]) -> Result<Self, OrientationError> {
        if m.iter().any(|x| !x.is_finite()) {
            return Err(OrientationError::NonFinite);
        }
        let mut dev: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                let d: f64 = (0..3).map(|k| m[3 * k + i] * m[3 * k + j]).sum();
                dev = dev.max((d - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        if dev > 1e-9 {
            return Err(OrientationError::NotOrthonormal(dev));
        }
        let det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
            + m[2] * (m[3] * m[7] - m[4] * m[6]);
        if det < 0.0 {
            return Err(OrientationError::NotRotation(det));
        }
        let q = std::array::from_fn(|r| std::array::from_fn(|c| point(m[3 * r + c])));
        Ok(Self {
            q,
            label: format!("matrix {m:?}"),
        })
    }

    /// Parses `r11,r12,…,r33`.
    pub fn parse_matrix(s: &str) -> Result<Self, OrientationError> {
        let v = parse_list(s, 9)?;
        Self::from_matrix(v.try_into().expect("nine values"))
    }

    /// Unit quaternion `w + xi + yj + zk` (normalised here, in interval arithmetic).
    pub fn from_quaternion(w: f64, x: f64, y: f64, z: f64) -> Result<Self, OrientationError> {
        if ![w, x, y, z].iter().all(|v| v.is_finite()) {
            return Err(OrientationError::NonFinite);
        }
        let label = format!("quaternion ({w}, {x}, {y}, {z})");
        // Scaled by a power of two near 1/max|q_i| first (the rotation does not change), so
        // that the squares neither underflow nor overflow; in intervals, hence rigorous.
        let m = [w, x, y, z].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let k = if m > 0.0 {
            -(m.log2().floor() as i32)
        } else {
            0
        };
        let (f1, f2) = (2f64.powi(k / 2), 2f64.powi(k - k / 2));
        let [w, x, y, z] = [w, x, y, z].map(|v| point(v) * point(f1) * point(f2));
        let n2 = w.sqr() + x.sqr() + y.sqr() + z.sqr();
        if n2.sup() == 0.0 {
            return Err(OrientationError::ZeroQuaternion);
        }
        let two = point(2.0);
        let raw = [
            [
                w.sqr() + x.sqr() - y.sqr() - z.sqr(),
                two * (x * y - w * z),
                two * (x * z + w * y),
            ],
            [
                two * (x * y + w * z),
                w.sqr() - x.sqr() + y.sqr() - z.sqr(),
                two * (y * z - w * x),
            ],
            [
                two * (x * z - w * y),
                two * (y * z + w * x),
                w.sqr() - x.sqr() - y.sqr() + z.sqr(),
            ],
        ];
        let q = raw.map(|row| row.map(|e| (e / n2).intersection(gough_core::iv(-1.0, 1.0))));
        Ok(Self { q, label })
    }

    /// Parses `w,x,y,z`.
    pub fn parse_quaternion(s: &str) -> Result<Self, OrientationError> {
        let v = parse_list(s, 4)?;
        Self::from_quaternion(v[0], v[1], v[2], v[3])
    }

    /// Euler angles in degrees, `Q = Rz(psi)·Ry(theta)·Rx(phi)` (convention `zyx`).
    pub fn from_euler_deg(phi: f64, theta: f64, psi: f64) -> Result<Self, OrientationError> {
        if ![phi, theta, psi].iter().all(|v| v.is_finite()) {
            return Err(OrientationError::NonFinite);
        }
        let (o, l) = (point(0.0), point(1.0));
        let (sa, ca) = sin_cos_deg(phi);
        let (sb, cb) = sin_cos_deg(theta);
        let (sc, cc) = sin_cos_deg(psi);
        let rx = [[l, o, o], [o, ca, -sa], [o, sa, ca]];
        let ry = [[cb, o, sb], [o, l, o], [-sb, o, cb]];
        let rz = [[cc, -sc, o], [sc, cc, o], [o, o, l]];
        // The entries of a rotation lie in [−1, 1]: cut the rounding excess of the products.
        let q = mat_mul(&rz, &mat_mul(&ry, &rx))
            .map(|row| row.map(|e| e.intersection(gough_core::iv(-1.0, 1.0))));
        Ok(Self {
            q,
            label: format!("euler zyx (phi={phi}, theta={theta}, psi={psi}) deg"),
        })
    }

    /// Parses `phi,theta,psi` for a named convention (only `zyx` so far).
    pub fn parse_euler(s: &str, convention: &str) -> Result<Self, OrientationError> {
        if convention != "zyx" {
            return Err(OrientationError::UnknownConvention(convention.to_string()));
        }
        let v = parse_list(s, 3)?;
        Self::from_euler_deg(v[0], v[1], v[2])
    }

    /// Midpoint matrix (for heuristics and display).
    #[must_use]
    pub fn mid(&self) -> M3<f64> {
        self.q.map(|r| r.map(|e| e.mid()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_matches_f64_formula() {
        let o = Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap();
        let (a, b) = (10f64.to_radians(), 5f64.to_radians());
        // Rz(0)·Ry(b)·Rx(a)
        let expect = [
            [b.cos(), b.sin() * a.sin(), b.sin() * a.cos()],
            [0.0, a.cos(), -a.sin()],
            [-b.sin(), b.cos() * a.sin(), b.cos() * a.cos()],
        ];
        for r in 0..3 {
            for c in 0..3 {
                let e = o.q[r][c];
                assert!(e.wid() < 1e-14);
                assert!((e.mid() - expect[r][c]).abs() < 1e-14, "{r}{c}");
            }
        }
    }

    #[test]
    fn quaternion_and_euler_agree() {
        // 30° about z.
        let h = 15f64.to_radians();
        let qq = Orientation::from_quaternion(h.cos(), 0.0, 0.0, h.sin()).unwrap();
        let qe = Orientation::from_euler_deg(0.0, 0.0, 30.0).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                assert!((qq.q[r][c].mid() - qe.q[r][c].mid()).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn euler_entries_stay_in_the_unit_interval() {
        // Found by the fuzz suite: the products once gave [-0.9999999999999984, 1.0000000000000002].
        let o =
            Orientation::from_euler_deg(1.7605924112130165e-268, 1000.0, -2.8958561896586197e-43)
                .unwrap();
        for e in o.q.iter().flatten() {
            assert!(-1.0 <= e.inf() && e.sup() <= 1.0, "{e:?}");
        }
    }

    #[test]
    fn bad_orientations() {
        assert!(matches!(
            Orientation::parse_matrix("1,0,0,0,1,0,0,0,2"),
            Err(OrientationError::NotOrthonormal(_))
        ));
        assert!(matches!(
            Orientation::parse_matrix("1,0,0,0,1,0,0,0,-1"),
            Err(OrientationError::NotRotation(_))
        ));
        assert!(matches!(
            Orientation::parse_matrix("1,0,0"),
            Err(OrientationError::Count { .. })
        ));
        assert!(matches!(
            Orientation::parse_quaternion("0,0,0,0"),
            Err(OrientationError::ZeroQuaternion)
        ));
        assert!(matches!(
            Orientation::parse_euler("1,2,x", "zyx"),
            Err(OrientationError::Number(_))
        ));
        assert!(matches!(
            Orientation::parse_euler("1,2,nan", "zyx"),
            Err(OrientationError::NonFinite)
        ));
        assert!(matches!(
            Orientation::parse_euler("1,2,3", "xyz"),
            Err(OrientationError::UnknownConvention(_))
        ));
        assert!(Orientation::parse_matrix("0,-1,0,1,0,0,0,0,1").is_ok());
    }
}
