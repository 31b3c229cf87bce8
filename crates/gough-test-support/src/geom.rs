//! Plain f64 geometry for the independent checks of the tests (written once here, not taken
//! from the crates under test).

/// `a − b`.
#[must_use]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a · b`.
#[must_use]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `q v`.
#[must_use]
pub fn mul(q: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2])
}

/// `Rz(psi)·Ry(theta)·Rx(phi)` for the angles `[phi, theta, psi]` in degrees, written out.
#[must_use]
pub fn euler_zyx(e: [f64; 3]) -> [[f64; 3]; 3] {
    let [a, b, c] = e.map(f64::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    [
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ]
}

/// Distance between the segments `[p1, q1]` and `[p2, q2]`: the least exact point-to-segment
/// distance over `n + 1` equispaced points of the first (at most `|q1 − p1| / (2n)` above the
/// true distance).
#[must_use]
pub fn segment_distance_grid(
    p1: [f64; 3],
    q1: [f64; 3],
    p2: [f64; 3],
    q2: [f64; 3],
    n: u32,
) -> f64 {
    let d = sub(q2, p2);
    let pt = |x: [f64; 3]| {
        let t = (dot(sub(x, p2), d) / dot(d, d)).clamp(0.0, 1.0);
        let y = [p2[0] + t * d[0], p2[1] + t * d[1], p2[2] + t * d[2]];
        dot(sub(x, y), sub(x, y)).sqrt()
    };
    (0..=n)
        .map(|i| {
            let s = f64::from(i) / f64::from(n);
            pt([0, 1, 2].map(|k| p1[k] + s * (q1[k] - p1[k])))
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_and_segments() {
        let q = euler_zyx([0.0, 0.0, 90.0]);
        let v = mul(q, [1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15);
        // Crossing segments 2 apart in z.
        let d = segment_distance_grid(
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 2.0],
            [0.0, 1.0, 2.0],
            1000,
        );
        assert!((d - 2.0).abs() < 1e-9, "{d}");
    }
}
