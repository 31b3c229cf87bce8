//! Kinematics written once, generic over the scalar (`f64` for sampling, `Interval` for proofs).

use crate::robot::{Leg, Robot};
use gough_core::{point, Interval};
use std::ops::{Add, Mul, Neg, Sub};

/// A number type for the kinematic formulas.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
{
    /// The constant `x` (exact).
    fn cst(x: f64) -> Self;
    /// A robot parameter with nominal value `nominal` and bounds `[lo, hi]`: the nominal value
    /// for `f64` (heuristics), the enclosure `[lo, hi]` for `Interval` (proofs over a family).
    fn param(nominal: f64, bounds: [f64; 2]) -> Self;
}

impl Scalar for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn param(nominal: f64, _: [f64; 2]) -> Self {
        nominal
    }
}

impl Scalar for Interval {
    fn cst(x: f64) -> Self {
        point(x)
    }
    fn param(_: f64, [lo, hi]: [f64; 2]) -> Self {
        gough_core::iv(lo, hi)
    }
}

/// 3-vector.
pub type V3<S> = [S; 3];
/// 3×3 matrix, row-major.
pub type M3<S> = [[S; 3]; 3];

/// `Q v`.
pub fn rotate<S: Scalar>(q: &M3<S>, v: V3<S>) -> V3<S> {
    [0, 1, 2].map(|r| q[r][0] * v[0] + q[r][1] * v[1] + q[r][2] * v[2])
}

/// `u × v`.
pub fn cross<S: Scalar>(u: V3<S>, v: V3<S>) -> V3<S> {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// `|v|²` written as a sum of products.
pub fn norm2<S: Scalar>(v: V3<S>) -> S {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

/// `a_i` of a leg (nominal for `f64`, the family's enclosure for `Interval`).
pub fn base<S: Scalar>(leg: &Leg) -> V3<S> {
    let b = leg.bounds();
    [0, 1, 2].map(|k| S::param(leg.base[k], b.base[k]))
}

/// `b_i` of a leg (nominal for `f64`, the family's enclosure for `Interval`).
pub fn platform<S: Scalar>(leg: &Leg) -> V3<S> {
    let b = leg.bounds();
    [0, 1, 2].map(|k| S::param(leg.platform[k], b.platform[k]))
}

/// Platform points in the fixed frame relative to the platform origin: `u_i = Q b_i`.
pub fn platform_points<S: Scalar>(robot: &Robot, q: &M3<S>) -> [V3<S>; 6] {
    std::array::from_fn(|i| rotate(q, platform(&robot.legs[i])))
}

/// Leg vectors (Eq. 2): `l_i = p + Q b_i − a_i`.
pub fn leg_vectors<S: Scalar>(robot: &Robot, q: &M3<S>, p: V3<S>) -> [V3<S>; 6] {
    let u = platform_points(robot, q);
    std::array::from_fn(|i| {
        let a = base::<S>(&robot.legs[i]);
        [0, 1, 2].map(|k| p[k] + u[i][k] - a[k])
    })
}

/// Squared leg lengths `ρ_i²` (Eq. 3).
pub fn leg_lengths_sq<S: Scalar>(robot: &Robot, q: &M3<S>, p: V3<S>) -> [S; 6] {
    leg_vectors(robot, q, p).map(norm2)
}

/// Unnormalised Jacobian (Eq. 5 with `e_ρi` replaced by `l_i`): row i = `[l_i, (Q b_i) × l_i]`.
pub fn jacobian<S: Scalar>(robot: &Robot, q: &M3<S>, p: V3<S>) -> [[S; 6]; 6] {
    let u = platform_points(robot, q);
    let l = leg_vectors(robot, q, p);
    std::array::from_fn(|i| {
        let m = cross(u[i], l[i]);
        [l[i][0], l[i][1], l[i][2], m[0], m[1], m[2]]
    })
}

/// Determinant of a 6×6 matrix by exact expansion over column subsets (no division).
pub fn det6<S: Scalar>(m: &[[S; 6]; 6]) -> S {
    let mut d = [S::cst(0.0); 64];
    d[0] = S::cst(1.0);
    for (r, row) in m.iter().enumerate() {
        for mask in 0usize..64 {
            if mask.count_ones() as usize != r {
                continue;
            }
            let cur = d[mask];
            for (j, &mj) in row.iter().enumerate() {
                if mask & (1 << j) != 0 {
                    continue;
                }
                let above = (mask >> (j + 1)).count_ones();
                let t = cur * mj;
                let idx = mask | (1 << j);
                d[idx] = if above % 2 == 0 {
                    d[idx] + t
                } else {
                    d[idx] - t
                };
            }
        }
    }
    d[63]
}

/// f64 determinant by LU with partial pivoting (an independent check of [`det6`]).
#[must_use]
pub fn det6_lu(m: &[[f64; 6]; 6]) -> f64 {
    let mut a = *m;
    let mut det = 1.0;
    for c in 0..6 {
        let p = (c..6)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        if a[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            a.swap(p, c);
            det = -det;
        }
        det *= a[c][c];
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
        }
    }
    det
}
