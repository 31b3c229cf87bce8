//! Exact test of `det J ≡ 0` at an exactly known orientation.
//!
//! Every `f64` is a dyadic rational, so when each entry of Q is a single `f64` (a point
//! interval) the Jacobian at a position with `f64` coordinates has exact dyadic entries. Scaled
//! by a power of two they become integers, and the determinant is computed exactly with
//! fraction-free (Bareiss) elimination. det J is a polynomial of degree ≤ 3 in each coordinate
//! (see [`crate::cubic`]), so it is identically zero iff it vanishes on the 4 × 4 × 4 grid
//! `{0, 1, 2, 3}³` (the tensor grid is unisolvent for that space).

use crate::orientation::Orientation;
use crate::robot::Robot;
use num_bigint::BigInt;
use num_traits::{One, Zero};

/// Grid values per axis: one more than the degree per coordinate.
const GRID: [f64; 4] = [0.0, 1.0, 2.0, 3.0];

/// `x = m · 2^e` with `m` an integer (0 for `x = 0`).
fn decode(x: f64) -> (BigInt, i32) {
    if x == 0.0 {
        return (BigInt::zero(), 0);
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp - 1075)
    };
    (BigInt::from(sign) * BigInt::from(m), e)
}

/// `x / 2^e0` as an integer; `e0` is at most the exponent of every input.
fn scaled(x: f64, e0: i32) -> BigInt {
    let (m, e) = decode(x);
    m << (e - e0) as usize
}

/// Exact determinant of a square integer matrix (Bareiss).
fn det(mut a: Vec<Vec<BigInt>>) -> BigInt {
    let n = a.len();
    let mut sign = 1;
    let mut prev = BigInt::one();
    for k in 0..n {
        let Some(p) = (k..n).find(|&r| !a[r][k].is_zero()) else {
            return BigInt::zero();
        };
        if p != k {
            a.swap(p, k);
            sign = -sign;
        }
        for i in k + 1..n {
            for j in k + 1..n {
                let v = &a[i][j] * &a[k][k] - &a[i][k] * &a[k][j];
                a[i][j] = v / &prev;
            }
        }
        prev = a[k][k].clone();
    }
    a[n - 1][n - 1].clone() * sign
}

/// `Some(true)`: det J ≡ 0 at this orientation (proved); `Some(false)`: det J ≢ 0 (proved);
/// `None`: Q is not known exactly (some entry is a proper interval), or the robot is a family
/// (its values are intervals), so no exact test.
#[must_use]
pub fn det_identically_zero(robot: &Robot, orientation: &Orientation) -> Option<bool> {
    if robot.is_family() {
        return None;
    }
    let q: Vec<f64> = orientation
        .q
        .iter()
        .flatten()
        .map(|e| (e.inf() == e.sup()).then_some(e.inf() + 0.0))
        .collect::<Option<_>>()?;
    let inputs = robot
        .legs
        .iter()
        .flat_map(|l| l.base.iter().chain(&l.platform))
        .chain(&q)
        .chain(&GRID);
    let e0 = inputs
        .filter(|x| **x != 0.0)
        .map(|x| decode(*x).1)
        .fold(0, i32::min);
    // Integers at scale 2^e0 (e0 ≤ 0, so `s = 2^-e0` is an integer).
    let s = BigInt::one() << (-e0) as usize;
    let qi: Vec<BigInt> = q.iter().map(|v| scaled(*v, e0)).collect();
    let legs: Vec<([BigInt; 3], [BigInt; 3])> = robot
        .legs
        .iter()
        .map(|l| {
            let b = l.platform.map(|v| scaled(v, e0));
            // u = Q b at scale 2^(2 e0).
            let u = std::array::from_fn(|r| {
                &qi[3 * r] * &b[0] + &qi[3 * r + 1] * &b[1] + &qi[3 * r + 2] * &b[2]
            });
            (l.base.map(|v| scaled(v, e0)), u)
        })
        .collect();
    for x in GRID {
        for y in GRID {
            for z in GRID {
                let p = [x, y, z].map(|v| scaled(v, e0));
                let rows = legs
                    .iter()
                    .map(|(a, u)| {
                        // l = p + u − a at scale 2^(2 e0); u × l at scale 2^(4 e0).
                        let l: [BigInt; 3] =
                            std::array::from_fn(|k| &p[k] * &s + &u[k] - &a[k] * &s);
                        let c = [
                            &u[1] * &l[2] - &u[2] * &l[1],
                            &u[2] * &l[0] - &u[0] * &l[2],
                            &u[0] * &l[1] - &u[1] * &l[0],
                        ];
                        l.into_iter().chain(c).collect()
                    })
                    .collect();
                if !det(rows).is_zero() {
                    return Some(false);
                }
            }
        }
    }
    Some(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bareiss_matches_small_determinants() {
        let m = |v: &[i64]| -> Vec<Vec<BigInt>> {
            v.chunks(3)
                .map(|r| r.iter().map(|x| BigInt::from(*x)).collect())
                .collect()
        };
        assert_eq!(det(m(&[2, 0, 0, 0, 3, 0, 0, 0, 4])), BigInt::from(24));
        assert_eq!(det(m(&[0, 1, 0, 1, 0, 0, 0, 0, 1])), BigInt::from(-1));
        assert_eq!(det(m(&[1, 2, 3, 4, 5, 6, 7, 8, 9])), BigInt::zero());
        assert_eq!(det(m(&[2, -1, 0, -1, 2, -1, 0, -1, 2])), BigInt::from(4));
    }

    #[test]
    fn decode_is_exact() {
        for x in [1.0, -0.1, 92.58, 1e-300, 5e-324, 1e300] {
            let (m, e) = decode(x);
            let back = m.to_string().parse::<f64>().unwrap()
                * 2f64.powi(e.max(-1000))
                * 2f64.powi((e - e.max(-1000)).min(0));
            assert_eq!(back, x, "{x}");
        }
    }

    #[test]
    fn fichter_torsion_is_singular_everywhere_identity_is_not() {
        let r = Robot::table4();
        let fichter = Orientation::from_euler_deg(0.0, 0.0, 90.0).unwrap();
        assert_eq!(det_identically_zero(&r, &fichter), Some(true));
        assert_eq!(
            det_identically_zero(&r, &Orientation::identity()),
            Some(false)
        );
        let tilted = Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap();
        assert_eq!(det_identically_zero(&r, &tilted), None);
    }
}
