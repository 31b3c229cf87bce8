//! Sets of orientations: Euler-angle boxes and tilt-and-torsion cones, enclosed rigorously over
//! sub-boxes of their angles.
//!
//! A set is a box of three angles (degrees):
//! - [`OrientationSet::EulerRange`]: `(phi, theta, psi)`, `Q = Rz(psi)·Ry(theta)·Rx(phi)` (the
//!   convention of [`Orientation::from_euler_deg`]);
//! - [`OrientationSet::TiltTorsion`]: `(a, t, s)` = (azimuth ∈ [0°, 360°], tilt ∈ [0, α],
//!   torsion ∈ [T0, T1]), `Q = Rz(a)·Ry(t)·Rz(s − a)`.
//!
//! [`OrientationSet::enclose`] gives an interval matrix containing every rotation of a sub-box
//! (interval sin/cos of the angle ranges, [`gough_core::interval::sin_cos_deg_range`], then
//! interval products); [`OrientationSet::bisect`] splits a sub-box for tighter enclosures.
//!
//! ```
//! use gough_robot::orientation_set::OrientationSet;
//! let s = OrientationSet::parse_euler_range("-5:5,-5:5,0:0").unwrap();
//! let q = s.enclose(&s.angles());
//! // Every entry of every rotation of the set is inside the enclosure, e.g. the identity.
//! assert!((0..3).all(|r| q.q[r][r].contains(1.0)));
//! ```

use crate::kin::M3;
use crate::orientation::Orientation;
use gough_core::interval::sin_cos_deg_range;
use gough_core::{iv, point, Interval};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A box of three angles `[[lo, hi]; 3]` (degrees), in the set's own coordinates.
pub type AngleBox = [[f64; 2]; 3];

/// Errors building an orientation set.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OrientationSetError {
    #[error("expected {expected} comma-separated ranges LO:HI, got {got:?}")]
    Count { expected: usize, got: String },
    #[error("a range must look like LO:HI (degrees), got {0:?}")]
    Syntax(String),
    #[error("{name}: the bounds of an angle range must be finite, got {lo}:{hi}")]
    NonFinite {
        name: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("{name}: the range {lo}:{hi} is inverted (lo > hi)")]
    Inverted {
        name: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("{name}: the range {lo}:{hi} is wider than 360 degrees")]
    TooWide {
        name: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("the maximal tilt must be a finite angle in [0, 180] degrees, got {0}")]
    Tilt(f64),
}

/// Euler ranges (degrees), `Q = Rz(psi)·Ry(theta)·Rx(phi)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EulerRanges {
    pub phi: [f64; 2],
    pub theta: [f64; 2],
    pub psi: [f64; 2],
}

/// Tilt-and-torsion ranges (degrees): tilt ∈ `[0, α]`, torsion ∈ `[T0, T1]`, every azimuth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TiltTorsionRanges {
    /// `[0, α]`.
    pub tilt: [f64; 2],
    pub torsion: [f64; 2],
}

/// A set of platform orientations. Serialised as `{"kind": "euler-range", "ranges": {"phi":
/// [lo, hi], "theta": [..], "psi": [..]}}` or `{"kind": "tilt-torsion", "ranges": {"tilt": [0,
/// α], "torsion": [T0, T1]}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum OrientationSet {
    /// `{ Rz(psi)·Ry(theta)·Rx(phi) : phi, theta, psi in their ranges }`.
    EulerRange { ranges: EulerRanges },
    /// `{ Rz(a)·Ry(t)·Rz(s − a) : a ∈ [0°, 360°), t ∈ [0, α], s ∈ [T0, T1] }`.
    TiltTorsion { ranges: TiltTorsionRanges },
}

fn check_range(name: &'static str, lo: f64, hi: f64) -> Result<[f64; 2], OrientationSetError> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(OrientationSetError::NonFinite { name, lo, hi });
    }
    if lo > hi {
        return Err(OrientationSetError::Inverted { name, lo, hi });
    }
    if hi - lo > 360.0 {
        return Err(OrientationSetError::TooWide { name, lo, hi });
    }
    // `+ 0.0` normalises −0.
    Ok([lo + 0.0, hi + 0.0])
}

fn parse_range(name: &'static str, s: &str) -> Result<[f64; 2], OrientationSetError> {
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| OrientationSetError::Syntax(s.to_string()))?;
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| OrientationSetError::Syntax(s.to_string()))
    };
    check_range(name, num(lo)?, num(hi)?)
}

fn mat_mul(a: &M3<Interval>, b: &M3<Interval>) -> M3<Interval> {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c])
    })
}

fn fmt_range(r: [f64; 2]) -> String {
    format!("{}:{}", r[0], r[1])
}

/// `∂Q/∂(a, t, s)` (per degree) over a sub-box of the cone, written so that the azimuth
/// derivative stays O(t): with `Q = T(a, t)·Rz(s)`, `T = Rz(a)·Ry(t)·Rz(−a) = I − v·K(a) +
/// sin t·S(a)`, `v = 1 − cos t`, `K = [[c², cs, 0], [cs, s², 0], [0, 0, 1]]`,
/// `S = [[0, 0, c], [0, 0, s], [−c, −s, 0]]` (c, s of a):
/// `∂_a Q = (−v·K' + sin t·S')·Rz(s)`, `∂_t Q = (−sin t·K + cos t·S)·Rz(s)`,
/// `∂_s Q = T·Rz'(s)`, with `K' = [[−sin 2a, cos 2a, 0], [cos 2a, sin 2a, 0], [0, 0, 0]]`,
/// `S' = [[0, 0, −s], [0, 0, c], [s, −c, 0]]`.
pub fn tilt_torsion_derivatives(b: &AngleBox) -> [M3<Interval>; 3] {
    let o = point(0.0);
    let (sa, ca) = sin_cos_deg_range(b[0][0], b[0][1]);
    let (s2a, c2a) = sin_cos_deg_range(2.0 * b[0][0], 2.0 * b[0][1]);
    let (st, ct) = sin_cos_deg_range(b[1][0], b[1][1]);
    let (sh, _) = sin_cos_deg_range(0.5 * b[1][0], 0.5 * b[1][1]);
    let v = point(2.0) * sh.sqr();
    let (ss, cs) = sin_cos_deg_range(b[2][0], b[2][1]);
    let casa = s2a * point(0.5);
    let k = [[ca.sqr(), casa, o], [casa, sa.sqr(), o], [o, o, point(1.0)]];
    let sm = [[o, o, ca], [o, o, sa], [-ca, -sa, o]];
    let kd = [[-s2a, c2a, o], [c2a, s2a, o], [o, o, o]];
    let sd = [[o, o, -sa], [o, o, ca], [sa, -ca, o]];
    let rz = [[cs, -ss, o], [ss, cs, o], [o, o, point(1.0)]];
    let rzd = [[-ss, -cs, o], [cs, -ss, o], [o, o, o]];
    let comb = |x: Interval, m: &M3<Interval>, y: Interval, n: &M3<Interval>| -> M3<Interval> {
        std::array::from_fn(|r| std::array::from_fn(|c| x * m[r][c] + y * n[r][c]))
    };
    let t: M3<Interval> = std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let id = if r == c { point(1.0) } else { o };
            id - v * k[r][c] + st * sm[r][c]
        })
    });
    let rad = Interval::PI / point(180.0);
    let scale = |m: M3<Interval>| m.map(|r| r.map(|e| e * rad));
    [
        scale(mat_mul(&comb(-v, &kd, st, &sd), &rz)),
        scale(mat_mul(&comb(-st, &k, ct, &sm), &rz)),
        scale(mat_mul(&t, &rzd)),
    ]
}

impl OrientationSet {
    /// An Euler box; each range `[lo, hi]` with `lo ≤ hi`, finite, at most 360° wide.
    pub fn euler_range(
        phi: [f64; 2],
        theta: [f64; 2],
        psi: [f64; 2],
    ) -> Result<Self, OrientationSetError> {
        Ok(Self::EulerRange {
            ranges: EulerRanges {
                phi: check_range("phi", phi[0], phi[1])?,
                theta: check_range("theta", theta[0], theta[1])?,
                psi: check_range("psi", psi[0], psi[1])?,
            },
        })
    }

    /// Parses `PHI0:PHI1,THETA0:THETA1,PSI0:PSI1` (degrees).
    pub fn parse_euler_range(s: &str) -> Result<Self, OrientationSetError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(OrientationSetError::Count {
                expected: 3,
                got: s.to_string(),
            });
        }
        Self::euler_range(
            parse_range("phi", parts[0])?,
            parse_range("theta", parts[1])?,
            parse_range("psi", parts[2])?,
        )
    }

    /// The tilt-and-torsion set with tilt ≤ `alpha` (degrees, in [0, 180]).
    pub fn tilt_torsion(alpha: f64, torsion: [f64; 2]) -> Result<Self, OrientationSetError> {
        if !(alpha.is_finite() && (0.0..=180.0).contains(&alpha)) {
            return Err(OrientationSetError::Tilt(alpha));
        }
        Ok(Self::TiltTorsion {
            ranges: TiltTorsionRanges {
                tilt: [0.0, alpha + 0.0],
                torsion: check_range("torsion", torsion[0], torsion[1])?,
            },
        })
    }

    /// Parses a torsion range `T0:T1` (degrees).
    pub fn parse_torsion(s: &str) -> Result<[f64; 2], OrientationSetError> {
        parse_range("torsion", s.trim())
    }

    /// `"euler-range"` or `"tilt-torsion"`.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::EulerRange { .. } => "euler-range",
            Self::TiltTorsion { .. } => "tilt-torsion",
        }
    }

    /// The whole set as a box of its angles: `(phi, theta, psi)` or `(azimuth, tilt, torsion)`.
    #[must_use]
    pub fn angles(&self) -> AngleBox {
        match self {
            Self::EulerRange { ranges: r } => [r.phi, r.theta, r.psi],
            Self::TiltTorsion { ranges: r } => [[0.0, 360.0], r.tilt, r.torsion],
        }
    }

    /// The set holds one rotation only (every range degenerate; for tilt-torsion, tilt 0 and
    /// one torsion: the azimuth then does not matter).
    #[must_use]
    pub fn is_degenerate(&self) -> bool {
        match self {
            Self::EulerRange { .. } => self.angles().iter().all(|r| r[0] == r[1]),
            Self::TiltTorsion { ranges: r } => r.tilt[1] == 0.0 && r.torsion[0] == r.torsion[1],
        }
    }

    /// E.g. `euler-range zyx (phi=-5:5, theta=-5:5, psi=0:0) deg`.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Self::EulerRange { ranges: r } => format!(
                "euler-range zyx (phi={}, theta={}, psi={}) deg",
                fmt_range(r.phi),
                fmt_range(r.theta),
                fmt_range(r.psi)
            ),
            Self::TiltTorsion { ranges: r } => format!(
                "tilt-torsion (tilt=0:{}, torsion={}) deg",
                r.tilt[1],
                fmt_range(r.torsion)
            ),
        }
    }

    /// An interval matrix containing every rotation of the set whose angles lie in `b`.
    #[must_use]
    pub fn enclose(&self, b: &AngleBox) -> Orientation {
        Orientation {
            q: self.enclose_q(b),
            label: self.label(),
        }
    }

    /// [`OrientationSet::enclose`]'s matrix alone (no label: for inner loops).
    #[must_use]
    pub fn enclose_q(&self, b: &AngleBox) -> M3<Interval> {
        let (o, l) = (point(0.0), point(1.0));
        let q = match self {
            Self::EulerRange { .. } => {
                let (sa, ca) = sin_cos_deg_range(b[0][0], b[0][1]);
                let (sb, cb) = sin_cos_deg_range(b[1][0], b[1][1]);
                let (sc, cc) = sin_cos_deg_range(b[2][0], b[2][1]);
                let rx = [[l, o, o], [o, ca, -sa], [o, sa, ca]];
                let ry = [[cb, o, sb], [o, l, o], [-sb, o, cb]];
                let rz = [[cc, -sc, o], [sc, cc, o], [o, o, l]];
                // The same products as `Orientation::from_euler_deg`: a degenerate box gives
                // exactly its enclosure.
                mat_mul(&rz, &mat_mul(&ry, &rx))
            }
            Self::TiltTorsion { .. } => {
                // Rz(a)·Ry(t)·Rz(s − a) = [Rz(a)·Ry(t)·Rz(−a)]·Rz(s); the bracket is the rotation
                // by t about (−sin a, cos a, 0): I − v·[[ca², ca·sa, 0], [ca·sa, sa², 0], [0, 0, 1]]
                // + st·(antisymmetric part), with v = 1 − cos t = 2 sin²(t/2). Written so, the
                // enclosure stays tight for small tilts whatever the azimuth range.
                let (sa, ca) = sin_cos_deg_range(b[0][0], b[0][1]);
                let (s2a, _) = sin_cos_deg_range(2.0 * b[0][0], 2.0 * b[0][1]);
                let casa = s2a * point(0.5);
                let (st, _) = sin_cos_deg_range(b[1][0], b[1][1]);
                let (sh, _) = sin_cos_deg_range(0.5 * b[1][0], 0.5 * b[1][1]);
                let v = point(2.0) * sh.sqr();
                let (ss, cs) = sin_cos_deg_range(b[2][0], b[2][1]);
                let tilt = [
                    [l - ca.sqr() * v, -(casa * v), ca * st],
                    [-(casa * v), l - sa.sqr() * v, sa * st],
                    [-(ca * st), -(sa * st), l - v],
                ];
                let rz = [[cs, -ss, o], [ss, cs, o], [o, o, l]];
                mat_mul(&tilt, &rz)
            }
        };
        // The entries of a rotation lie in [−1, 1]: cut the rounding excess of the products.
        q.map(|row| row.map(|e| e.intersection(iv(-1.0, 1.0))))
    }

    /// [`OrientationSet::at`]'s matrix alone (no label: for inner loops).
    #[must_use]
    pub fn at_q(&self, a: [f64; 3]) -> M3<Interval> {
        self.enclose_q(&a.map(|v| [v, v]))
    }

    /// Enclosures of the partial derivatives `∂Q/∂θ_k` (per degree) over the sub-box `b`, for
    /// the three angles of the set (the mean-value form of the leg lengths uses them).
    #[must_use]
    pub fn enclose_derivatives(&self, b: &AngleBox) -> [M3<Interval>; 3] {
        let (o, l) = (point(0.0), point(1.0));
        let rad = Interval::PI / point(180.0);
        let rot = |axis: usize, s: Interval, c: Interval| -> M3<Interval> {
            match axis {
                0 => [[l, o, o], [o, c, -s], [o, s, c]],
                1 => [[c, o, s], [o, l, o], [-s, o, c]],
                _ => [[c, -s, o], [s, c, o], [o, o, l]],
            }
        };
        // d/dx of the rotation by x about `axis`, in radians.
        let drot = |axis: usize, s: Interval, c: Interval| -> M3<Interval> {
            match axis {
                0 => [[o, o, o], [o, -s, -c], [o, c, -s]],
                1 => [[-s, o, c], [o, o, o], [-c, o, -s]],
                _ => [[-s, -c, o], [c, -s, o], [o, o, o]],
            }
        };
        let scale = |m: M3<Interval>| m.map(|r| r.map(|e| e * rad));
        match self {
            Self::EulerRange { .. } => {
                let (sa, ca) = sin_cos_deg_range(b[0][0], b[0][1]);
                let (sb, cb) = sin_cos_deg_range(b[1][0], b[1][1]);
                let (sc, cc) = sin_cos_deg_range(b[2][0], b[2][1]);
                let (rx, ry, rz) = (rot(0, sa, ca), rot(1, sb, cb), rot(2, sc, cc));
                let (dx, dy, dz) = (drot(0, sa, ca), drot(1, sb, cb), drot(2, sc, cc));
                [
                    scale(mat_mul(&rz, &mat_mul(&ry, &dx))),
                    scale(mat_mul(&rz, &mat_mul(&dy, &rx))),
                    scale(mat_mul(&dz, &mat_mul(&ry, &rx))),
                ]
            }
            Self::TiltTorsion { .. } => {
                // Q = Rz(a)·Ry(t)·Rz(s − a).
                let (sa, ca) = sin_cos_deg_range(b[0][0], b[0][1]);
                let (st, ct) = sin_cos_deg_range(b[1][0], b[1][1]);
                let (lo, hi) = (
                    (point(b[2][0]) - point(b[0][1])).inf(),
                    (point(b[2][1]) - point(b[0][0])).sup(),
                );
                let (sd, cd) = sin_cos_deg_range(lo, hi);
                let (za, ry, zd) = (rot(2, sa, ca), rot(1, st, ct), rot(2, sd, cd));
                let (dza, dry, dzd) = (drot(2, sa, ca), drot(1, st, ct), drot(2, sd, cd));
                let da1 = mat_mul(&dza, &mat_mul(&ry, &zd));
                let da2 = mat_mul(&za, &mat_mul(&ry, &dzd));
                let da: M3<Interval> =
                    std::array::from_fn(|r| std::array::from_fn(|c| da1[r][c] - da2[r][c]));
                let plain = [
                    scale(da),
                    scale(mat_mul(&za, &mat_mul(&dry, &zd))),
                    scale(mat_mul(&za, &mat_mul(&ry, &dzd))),
                ];
                // Two enclosures of the same derivatives: keep their intersection.
                let tight = tilt_torsion_derivatives(b);
                std::array::from_fn(|k| {
                    std::array::from_fn(|r| {
                        std::array::from_fn(|c| {
                            let e = plain[k][r][c].intersection(tight[k][r][c]);
                            if e.is_empty() {
                                tight[k][r][c]
                            } else {
                                e
                            }
                        })
                    })
                })
            }
        }
    }

    /// Enclosures of the second partial derivatives `∂²Q/∂θ_k∂θ_l` (per degree²) over the
    /// sub-box `b`, pairs in the order (0,0), (0,1), (0,2), (1,1), (1,2), (2,2). Q is written
    /// as a product of three axis rotations whose angles are linear in the set's angles
    /// (Euler: Rz(psi)·Ry(theta)·Rx(phi); tilt-and-torsion: Rz(a)·Ry(t)·Rz(s − a)).
    #[must_use]
    pub fn enclose_second_derivatives(&self, b: &AngleBox) -> [M3<Interval>; 6] {
        let (o, l) = (point(0.0), point(1.0));
        let rad = Interval::PI / point(180.0);
        let rad2 = rad * rad;
        // (axis, coefficients of the factor's angle in the set's angles).
        let factors: [(usize, [f64; 3]); 3] = match self {
            Self::EulerRange { .. } => [
                (2, [0.0, 0.0, 1.0]),
                (1, [0.0, 1.0, 0.0]),
                (0, [1.0, 0.0, 0.0]),
            ],
            Self::TiltTorsion { .. } => [
                (2, [1.0, 0.0, 0.0]),
                (1, [0.0, 1.0, 0.0]),
                (2, [-1.0, 0.0, 1.0]),
            ],
        };
        // Each factor's rotation and its first and second derivatives (radians).
        let mats: [[M3<Interval>; 3]; 3] = factors.map(|(axis, coef)| {
            let mut lo = point(0.0);
            let mut hi = point(0.0);
            for k in 0..3 {
                if coef[k] > 0.0 {
                    lo += point(coef[k]) * point(b[k][0]);
                    hi += point(coef[k]) * point(b[k][1]);
                } else if coef[k] < 0.0 {
                    lo += point(coef[k]) * point(b[k][1]);
                    hi += point(coef[k]) * point(b[k][0]);
                }
            }
            let (s, c) = sin_cos_deg_range(lo.inf(), hi.sup());
            match axis {
                0 => [
                    [[l, o, o], [o, c, -s], [o, s, c]],
                    [[o, o, o], [o, -s, -c], [o, c, -s]],
                    [[o, o, o], [o, -c, s], [o, -s, -c]],
                ],
                1 => [
                    [[c, o, s], [o, l, o], [-s, o, c]],
                    [[-s, o, c], [o, o, o], [-c, o, -s]],
                    [[-c, o, -s], [o, o, o], [s, o, -c]],
                ],
                _ => [
                    [[c, -s, o], [s, c, o], [o, o, l]],
                    [[-s, -c, o], [c, -s, o], [o, o, o]],
                    [[-c, s, o], [-s, -c, o], [o, o, o]],
                ],
            }
        });
        let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        pairs.map(|(k, q)| {
            let mut acc: M3<Interval> = [[o; 3]; 3];
            for m in 0..3 {
                for n in 0..3 {
                    let w = factors[m].1[k] * factors[n].1[q];
                    if w == 0.0 {
                        continue;
                    }
                    let pick = |f: usize| -> usize { usize::from(f == m) + usize::from(f == n) };
                    let prod = mat_mul(
                        &mats[0][pick(0)],
                        &mat_mul(&mats[1][pick(1)], &mats[2][pick(2)]),
                    );
                    for r in 0..3 {
                        for c in 0..3 {
                            acc[r][c] += point(w) * prod[r][c];
                        }
                    }
                }
            }
            acc.map(|row| row.map(|e| e * rad2))
        })
    }

    /// The thin enclosure of the rotation at angles `a` (a point of the set when `a` is in it).
    #[must_use]
    pub fn at(&self, a: [f64; 3]) -> Orientation {
        let mut o = self.enclose(&a.map(|v| [v, v]));
        o.label = match self {
            Self::EulerRange { .. } => {
                format!("euler zyx (phi={}, theta={}, psi={}) deg", a[0], a[1], a[2])
            }
            Self::TiltTorsion { .. } => format!(
                "tilt-torsion (azimuth={}, tilt={}, torsion={}) deg",
                a[0], a[1], a[2]
            ),
        };
        o
    }

    /// The f64 rotation at angles `a` (for heuristics and independent checks).
    #[must_use]
    pub fn matrix_f64(&self, a: [f64; 3]) -> M3<f64> {
        let r = |d: f64| d.to_radians();
        let mul = |x: &M3<f64>, y: &M3<f64>| -> M3<f64> {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| x[i][k] * y[k][j]).sum())
            })
        };
        let rx = |t: f64| {
            [
                [1.0, 0.0, 0.0],
                [0.0, t.cos(), -t.sin()],
                [0.0, t.sin(), t.cos()],
            ]
        };
        let ry = |t: f64| {
            [
                [t.cos(), 0.0, t.sin()],
                [0.0, 1.0, 0.0],
                [-t.sin(), 0.0, t.cos()],
            ]
        };
        let rz = |t: f64| {
            [
                [t.cos(), -t.sin(), 0.0],
                [t.sin(), t.cos(), 0.0],
                [0.0, 0.0, 1.0],
            ]
        };
        match self {
            Self::EulerRange { .. } => mul(&rz(r(a[2])), &mul(&ry(r(a[1])), &rx(r(a[0])))),
            Self::TiltTorsion { .. } => mul(&rz(r(a[0])), &mul(&ry(r(a[1])), &rz(r(a[2] - a[0])))),
        }
    }

    /// The midpoint of a sub-box's angles (inside the sub-box).
    #[must_use]
    pub fn mid(b: &AngleBox) -> [f64; 3] {
        b.map(|[lo, hi]| (lo + 0.5 * (hi - lo)).clamp(lo, hi))
    }

    /// The sub-box is one point.
    #[must_use]
    pub fn is_point(b: &AngleBox) -> bool {
        b.iter().all(|r| r[0] == r[1])
    }

    /// Splits a sub-box in two along the angle that moves the platform most (heuristic: the
    /// azimuth counts in proportion to the sine of the largest tilt, so a set at tilt 0 is
    /// never split along it). `None` for a point, or when no angle can be split.
    #[must_use]
    pub fn bisect(&self, b: &AngleBox) -> Option<(AngleBox, AngleBox)> {
        let w: [f64; 3] = std::array::from_fn(|k| b[k][1] - b[k][0]);
        let weight = match self {
            Self::EulerRange { .. } => [1.0, 1.0, 1.0],
            Self::TiltTorsion { .. } => {
                let t = b[1][1].min(90.0).to_radians();
                [t.sin(), 1.0, 1.0]
            }
        };
        let k = (0..3)
            .filter(|&k| w[k] > 0.0 && weight[k] > 0.0)
            .max_by(|&i, &j| (w[i] * weight[i]).total_cmp(&(w[j] * weight[j])))?;
        let m = b[k][0] + 0.5 * w[k];
        if !(b[k][0] < m && m < b[k][1]) {
            return None;
        }
        let (mut l, mut h) = (*b, *b);
        l[k][1] = m;
        h[k][0] = m;
        Some((l, h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn inside(o: &Orientation, m: &M3<f64>, slack: f64) -> bool {
        (0..3).all(|r| {
            (0..3).all(|c| o.q[r][c].inf() - slack <= m[r][c] && m[r][c] <= o.q[r][c].sup() + slack)
        })
    }

    #[test]
    fn degenerate_euler_box_is_the_euler_orientation() {
        let s = OrientationSet::parse_euler_range("10:10,5:5,-30:-30").unwrap();
        assert!(s.is_degenerate());
        let e = Orientation::from_euler_deg(10.0, 5.0, -30.0).unwrap();
        let q = s.enclose(&s.angles());
        for r in 0..3 {
            for c in 0..3 {
                assert_eq!(q.q[r][c], e.q[r][c]);
            }
        }
    }

    #[test]
    fn tilt_zero_is_the_torsion_rotation() {
        let s = OrientationSet::tilt_torsion(0.0, [20.0, 20.0]).unwrap();
        assert!(s.is_degenerate());
        let q = s.enclose(&s.angles());
        let e = Orientation::from_euler_deg(0.0, 0.0, 20.0).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                assert!(q.q[r][c].wid() < 1e-14, "{r}{c} {:?}", q.q[r][c]);
                assert!(q.q[r][c].subset(e.q[r][c]) || e.q[r][c].subset(q.q[r][c]));
            }
        }
        // The whole azimuth range is never split at tilt 0.
        let t = OrientationSet::tilt_torsion(0.0, [0.0, 10.0]).unwrap();
        let (a, _) = t.bisect(&t.angles()).unwrap();
        assert_eq!(a[0], [0.0, 360.0]);
    }

    #[test]
    fn refused_sets() {
        use OrientationSetError as E;
        let p = OrientationSet::parse_euler_range;
        assert!(matches!(
            p("5:-5,0:0,0:0"),
            Err(E::Inverted { name: "phi", .. })
        ));
        assert!(matches!(
            p("0:0,0:nan,0:0"),
            Err(E::NonFinite { name: "theta", .. })
        ));
        assert!(matches!(
            p("0:0,0:0,-inf:0"),
            Err(E::NonFinite { name: "psi", .. })
        ));
        assert!(matches!(
            p("0:0,0:0,-180:181"),
            Err(E::TooWide { name: "psi", .. })
        ));
        assert!(matches!(p("0:0,0:0"), Err(E::Count { .. })));
        assert!(matches!(p("0,0:0,0:0"), Err(E::Syntax(_))));
        assert!(matches!(p("a:1,0:0,0:0"), Err(E::Syntax(_))));
        assert!(p("-180:180,0:0,3:3").is_ok());
        assert!(matches!(
            OrientationSet::tilt_torsion(-1.0, [0.0, 0.0]),
            Err(E::Tilt(_))
        ));
        assert!(matches!(
            OrientationSet::tilt_torsion(f64::NAN, [0.0, 0.0]),
            Err(E::Tilt(_))
        ));
        assert!(matches!(
            OrientationSet::tilt_torsion(181.0, [0.0, 0.0]),
            Err(E::Tilt(_))
        ));
        assert!(matches!(
            OrientationSet::tilt_torsion(5.0, [10.0, 0.0]),
            Err(E::Inverted {
                name: "torsion",
                ..
            })
        ));
        let msg = p("5:-5,0:0,0:0").unwrap_err().to_string();
        assert!(msg.contains("phi") && msg.contains("inverted"), "{msg}");
    }

    #[test]
    fn json_shape() {
        let s = OrientationSet::parse_euler_range("-5:5,-5:5,0:0").unwrap();
        let j = serde_json::to_value(s).unwrap();
        assert_eq!(j["kind"], "euler-range");
        assert_eq!(j["ranges"]["phi"], serde_json::json!([-5.0, 5.0]));
        let t = OrientationSet::tilt_torsion(5.0, [20.0, 30.0]).unwrap();
        let j = serde_json::to_value(t).unwrap();
        assert_eq!(j["kind"], "tilt-torsion");
        assert_eq!(j["ranges"]["tilt"], serde_json::json!([0.0, 5.0]));
        assert_eq!(j["ranges"]["torsion"], serde_json::json!([20.0, 30.0]));
        let back: OrientationSet = serde_json::from_value(j).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn derivatives_enclose_finite_differences() {
        let sets = [
            OrientationSet::parse_euler_range("-5:7,3:9,-20:10").unwrap(),
            OrientationSet::tilt_torsion(12.0, [-5.0, 15.0]).unwrap(),
        ];
        for s in sets {
            let mut b = s.angles();
            if let OrientationSet::TiltTorsion { .. } = s {
                b[0] = [30.0, 50.0];
            }
            let d = s.enclose_derivatives(&b);
            for t in [0.1, 0.5, 0.9] {
                let a: [f64; 3] = std::array::from_fn(|k| b[k][0] + t * (b[k][1] - b[k][0]));
                for (k, dk) in d.iter().enumerate() {
                    let h = 1e-5;
                    let (mut ap, mut am) = (a, a);
                    ap[k] += h;
                    am[k] -= h;
                    let (qp, qm) = (s.matrix_f64(ap), s.matrix_f64(am));
                    for r in 0..3 {
                        for c in 0..3 {
                            let fd = (qp[r][c] - qm[r][c]) / (2.0 * h);
                            let e = dk[r][c];
                            assert!(
                                e.inf() - 1e-9 <= fd && fd <= e.sup() + 1e-9,
                                "{s:?} {k} {r}{c}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn second_derivatives_enclose_finite_differences() {
        let sets = [
            OrientationSet::parse_euler_range("-5:7,3:9,-20:10").unwrap(),
            OrientationSet::tilt_torsion(12.0, [-5.0, 15.0]).unwrap(),
        ];
        let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        for s in sets {
            let mut b = s.angles();
            if let OrientationSet::TiltTorsion { .. } = s {
                b[0] = [30.0, 50.0];
            }
            let d2 = s.enclose_second_derivatives(&b);
            for t in [0.1, 0.5, 0.9] {
                let a: [f64; 3] = std::array::from_fn(|k| b[k][0] + t * (b[k][1] - b[k][0]));
                for (m, &(k, l)) in pairs.iter().enumerate() {
                    let h = 1e-3;
                    let at = |dk: f64, dl: f64| {
                        let mut x = a;
                        x[k] += dk;
                        x[l] += dl;
                        s.matrix_f64(x)
                    };
                    let (pp, pm, mp, mm) = (at(h, h), at(h, -h), at(-h, h), at(-h, -h));
                    for r in 0..3 {
                        for c in 0..3 {
                            let fd = (pp[r][c] - pm[r][c] - mp[r][c] + mm[r][c]) / (4.0 * h * h);
                            let e = d2[m][r][c];
                            assert!(
                                e.inf() - 1e-7 <= fd && fd <= e.sup() + 1e-7,
                                "{s:?} ({k},{l}) {r}{c}: {fd} not in {e:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    fn sample(b: &AngleBox, t: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| (b[k][0] + t[k] * (b[k][1] - b[k][0])).clamp(b[k][0], b[k][1]))
    }

    proptest! {
        /// Sampled rotations of a sub-box lie in its enclosure (1e-14: the rounding of the f64
        /// reference, three matrix products of libm sines and cosines).
        #[test]
        fn enclosures_contain_sampled_rotations(
            lo in prop::array::uniform3(-200.0f64..200.0),
            w in prop::array::uniform3(prop_oneof![Just(0.0), 0.0f64..2.0, 0.0f64..90.0]),
            t in prop::collection::vec(prop::array::uniform3(0.0f64..=1.0), 8),
            alpha in 0.0f64..60.0, t0 in -100.0f64..100.0, tw in 0.0f64..40.0,
        ) {
            let e = OrientationSet::euler_range(
                [lo[0], lo[0] + w[0]], [lo[1], lo[1] + w[1]], [lo[2], lo[2] + w[2]]).unwrap();
            let tt = OrientationSet::tilt_torsion(alpha, [t0, t0 + tw]).unwrap();
            for s in [e, tt] {
                let root = s.angles();
                let mut boxes = vec![root];
                // A few levels of sub-boxes too.
                let mut b = root;
                for _ in 0..4 {
                    if let Some((l, _)) = s.bisect(&b) { boxes.push(l); b = l; }
                }
                for b in &boxes {
                    let q = s.enclose(b);
                    for ti in &t {
                        let a = sample(b, *ti);
                        prop_assert!(inside(&q, &s.matrix_f64(a), 1e-14), "{s:?} {b:?} {a:?}");
                        // The thin enclosure at a point also holds the f64 rotation.
                        prop_assert!(inside(&s.at(a), &s.matrix_f64(a), 1e-14));
                    }
                }
            }
        }
    }
}
