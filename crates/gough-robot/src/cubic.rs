//! det J at a fixed orientation as a cubic polynomial in the position, with certified range
//! enclosures over boxes.
//!
//! Row i of J is `[l_i, u_i × l_i]` with `l_i = p + u_i − a_i`, `u_i = Q b_i`: every entry is
//! affine in `p`. Splitting each row into its `p`-linear and constant parts, any term of the
//! determinant that takes the linear part from four or more rows vanishes, because the vectors
//! `[p, u_i × p]` lie in a 3-dimensional space. So det J has total degree ≤ 3 for every `Q`
//! (orthonormal or not), and products of degree > 3 can be dropped while expanding: the
//! interval coefficients kept enclose the exact ones.

use crate::kin::{self, Scalar, M3};
use crate::orientation::Orientation;
use crate::robot::Robot;
use gough_core::interval::{div_f64, mul_f64};
use gough_core::{point, Interval, IntervalBox};

/// Range-enclosure method for det J over a box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DetMethod {
    /// The paper: the 6×6 determinant of the interval Jacobian, evaluated directly.
    Paper,
    /// Natural interval evaluation of the expanded cubic.
    Natural,
    /// Taylor (centred) form of the cubic at the box midpoint.
    Centered,
    /// Bernstein expansion of the cubic over the box (default; tightest).
    Bernstein,
}

impl DetMethod {
    /// Parses `paper | natural | centered | bernstein`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "paper" => Some(Self::Paper),
            "natural" => Some(Self::Natural),
            "centered" | "centred" => Some(Self::Centered),
            "bernstein" => Some(Self::Bernstein),
            _ => None,
        }
    }
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Natural => "natural",
            Self::Centered => "centered",
            Self::Bernstein => "bernstein",
        }
    }
}

type Poly = [Interval; 64];

#[inline]
const fn ix(i: usize, j: usize, k: usize) -> usize {
    i * 16 + j * 4 + k
}

const ZERO: Interval = gough_core::interval::ZERO;

fn zero_poly() -> Poly {
    [ZERO; 64]
}

/// Taylor shift `s` then scaling `w` of a univariate cubic: coefficients of `a(s + w t)`.
#[inline]
fn shift_scale(a: [Interval; 4], s: f64, w: f64) -> [Interval; 4] {
    let b3 = a[3];
    let b2 = a[2] + mul_f64(mul_f64(a[3], 3.0), s);
    let b1 = a[1] + mul_f64(mul_f64(a[2], 2.0) + mul_f64(mul_f64(a[3], 3.0), s), s);
    let b0 = a[0] + mul_f64(a[1] + mul_f64(a[2] + mul_f64(a[3], s), s), s);
    [
        b0,
        mul_f64(b1, w),
        mul_f64(mul_f64(b2, w), w),
        mul_f64(mul_f64(mul_f64(b3, w), w), w),
    ]
}

/// Power → Bernstein coefficients for degree 3 on [0, 1].
#[inline]
fn to_bernstein(b: [Interval; 4]) -> [Interval; 4] {
    let b1 = div_f64(b[1], 3.0);
    let b2 = div_f64(b[2], 3.0);
    [
        b[0],
        b[0] + b1,
        b[0] + mul_f64(b1, 2.0) + b2,
        b[0] + b[1] + b[2] + b[3],
    ]
}

/// Applies `f` to every fibre of the tensor along `axis`.
fn along(p: &mut Poly, axis: usize, f: impl Fn([Interval; 4]) -> [Interval; 4]) {
    let stride = [16, 4, 1][axis];
    let others: [usize; 2] = match axis {
        0 => [4, 1],
        1 => [16, 1],
        _ => [16, 4],
    };
    for u in 0..4 {
        for v in 0..4 {
            let base = u * others[0] + v * others[1];
            let fib = [0, 1, 2, 3].map(|t| p[base + t * stride]);
            if fib.iter().all(|c| *c == ZERO) {
                continue;
            }
            let out = f(fib);
            for t in 0..4 {
                p[base + t * stride] = out[t];
            }
        }
    }
}

/// f64 counterparts for the fast Bernstein bound (see [`DetCubic::bernstein_range`]), on
/// pairs: lane 0 the midpoint polynomial, lane 1 the error polynomial A runs on (the same
/// operations in each lane, so the compiler keeps a pair in one SIMD register).
type P2 = [f64; 2];

#[inline(always)]
fn add2(a: P2, b: P2) -> P2 {
    [a[0] + b[0], a[1] + b[1]]
}

#[inline(always)]
fn mul2(a: P2, b: P2) -> P2 {
    [a[0] * b[0], a[1] * b[1]]
}

#[inline(always)]
fn scale2(a: P2, c: f64) -> P2 {
    [a[0] * c, a[1] * c]
}

/// `p(s + w t)` in powers of `t` for `p = a₀ + a₁ x + a₂ x² + a₃ x³`.
#[inline(always)]
fn shift_scale_f64(a: [P2; 4], s: P2, w: f64) -> [P2; 4] {
    let a3x3 = scale2(a[3], 3.0);
    let b2 = add2(a[2], mul2(a3x3, s));
    let b1 = add2(a[1], mul2(s, add2(scale2(a[2], 2.0), mul2(a3x3, s))));
    let b0 = add2(
        a[0],
        mul2(s, add2(a[1], mul2(s, add2(a[2], mul2(s, a[3]))))),
    );
    [
        b0,
        scale2(b1, w),
        scale2(scale2(b2, w), w),
        scale2(scale2(scale2(a[3], w), w), w),
    ]
}

/// Power to Bernstein coefficients of a cubic on [0, 1].
#[inline(always)]
fn to_bernstein_f64(b: [P2; 4]) -> [P2; 4] {
    let b1 = [b[1][0] / 3.0, b[1][1] / 3.0];
    let b2 = [b[2][0] / 3.0, b[2][1] / 3.0];
    [
        b[0],
        add2(b[0], b1),
        add2(add2(b[0], scale2(b1, 2.0)), b2),
        add2(add2(add2(b[0], b[1]), b[2]), b[3]),
    ]
}

fn bernstein_f64(c: &[P2; 64], lo: [P2; 3], w: [f64; 3]) -> [P2; 64] {
    let mut p = *c;
    for axis in 0..3 {
        let stride = [16, 4, 1][axis];
        let others: [usize; 2] = [[4, 1], [16, 1], [16, 4]][axis];
        for u in 0..4 {
            for v in 0..4 {
                let base = u * others[0] + v * others[1];
                let fib = [0, 1, 2, 3].map(|t| p[base + t * stride]);
                if fib == [[0.0; 2]; 4] {
                    continue;
                }
                let out = to_bernstein_f64(shift_scale_f64(fib, lo[axis], w[axis]));
                for t in 0..4 {
                    p[base + t * stride] = out[t];
                }
            }
        }
    }
    p
}

/// Longest chain of roundings in [`bernstein_f64`] is 27 (9 per axis); 40 leaves slack.
const GAMMA: f64 = 40.0 * f64::EPSILON / 2.0 / (1.0 - 40.0 * f64::EPSILON / 2.0);

/// `rows` with row i replaced by `r`.
fn with_row<T: Copy>(rows: &[[[T; 4]; 6]; 6], i: usize, r: [[T; 4]; 6]) -> [[[T; 4]; 6]; 6] {
    let mut m = *rows;
    m[i] = r;
    m
}

/// Row `[l_i, u_i × l_i]` of J as six affine polynomials `c0 + cx x + cy y + cz z`, with
/// `l_i = p + w`, `w = u_i − a_i`.
fn row<T: Ring>(ui: [T; 3], a: [T; 3]) -> [[T; 4]; 6] {
    let (o, l) = (T::from_interval(ZERO), T::from_interval(point(1.0)));
    let w = [ui[0] - a[0], ui[1] - a[1], ui[2] - a[2]];
    [
        [w[0], l, o, o],
        [w[1], o, l, o],
        [w[2], o, o, l],
        [ui[1] * w[2] - ui[2] * w[1], o, -ui[2], ui[1]],
        [ui[2] * w[0] - ui[0] * w[2], ui[2], o, -ui[0]],
        [ui[0] * w[1] - ui[1] * w[0], -ui[1], ui[0], o],
    ]
}

/// det J as a cubic in (x, y, z) with interval coefficients, for one robot and orientation.
#[derive(Clone, Debug)]
pub struct DetCubic {
    c: Poly,
    /// Pairs `(mid, γ |mid| + rad)`, the second rounded up: A of it bounds
    /// γ A(|mid|) + A(rad) (A is linear).
    pairs: [[f64; 2]; 64],
    /// For a family of robots: the first-order terms and the remainder (the coefficients
    /// above are then those of the nominal robot).
    family: Option<Box<Family>>,
}

/// The family terms Σ_k δ_k ∂_k det J + R over a set of orientations (see
/// [`DetCubic::family_over_orientations`]).
#[derive(Clone, Debug)]
pub struct FamilyTerms {
    terms: Vec<(Interval, DetCubic)>,
    rest: DetCubic,
}

impl FamilyTerms {
    /// `acc` plus the Bernstein ranges over `b` of the terms: with `acc` enclosing the nominal
    /// member's det J on `b` over the orientations, an enclosure of every member's.
    #[must_use]
    pub fn add_bernstein(&self, mut acc: Interval, b: &IntervalBox) -> Interval {
        for (d, p) in &self.terms {
            acc += *d * p.bernstein_range(b);
        }
        acc + self.rest.bernstein_range(b)
    }
}

/// The terms of det J over a family beyond the nominal cubic.
#[derive(Clone, Debug)]
struct Family {
    /// `(θ_k − θ⁰_k` over the family, `∂det J/∂θ_k` at the nominal robot).
    terms: Vec<(Interval, DetCubic)>,
    /// Which parameter each term is of: `(leg, base, coordinate)` (`base` false: platform).
    params: Vec<(usize, bool, usize)>,
    /// Encloses the second-order remainder for every member.
    rest: DetCubic,
}

impl DetCubic {
    /// Expands det J rigorously (interval arithmetic, degree > 3 terms dropped as exact zeros).
    /// For a family of robots (parameters θ in a box, nominal θ⁰), by multilinearity in the
    /// rows: det J(θ) = P⁰ + Σ_k (θ_k − θ⁰_k) ∂_k det J(θ⁰) + R, with P⁰ and the 36 partial
    /// derivatives as thin cubics and R enclosed by the telescoping second-order terms (see
    /// [`DetCubic::new`]'s source); the enclosures then bound det J for every member.
    #[must_use]
    pub fn new(robot: &Robot, orientation: &Orientation) -> Self {
        let q = &orientation.q;
        let u = kin::platform_points(robot, q);
        let a: [[Interval; 3]; 6] = std::array::from_fn(|i| kin::base::<Interval>(&robot.legs[i]));
        let rows = std::array::from_fn(|i| row(u[i], a[i]));
        if !robot.is_family() {
            return Self::from_coeffs(expand(&rows));
        }
        let u0: [[Interval; 3]; 6] =
            std::array::from_fn(|i| kin::rotate(q, robot.legs[i].platform.map(point)));
        let a0: [[Interval; 3]; 6] = std::array::from_fn(|i| robot.legs[i].base.map(point));
        let rows0: [[[Interval; 4]; 6]; 6] = std::array::from_fn(|i| row(u0[i], a0[i]));
        let mut terms = Vec::new();
        let mut params = Vec::new();
        let mut delta = Vec::new();
        let mut rest = zero_poly();
        let add = |acc: &mut Poly, p: Poly| {
            for (s, v) in acc.iter_mut().zip(p.iter()) {
                *s += *v;
            }
        };
        let with_row = |rows: &[[[Interval; 4]; 6]; 6], i: usize, r: [[Interval; 4]; 6]| {
            let mut m = *rows;
            m[i] = r;
            m
        };
        for i in 0..6 {
            let leg = &robot.legs[i];
            let bounds = leg.bounds();
            let db: [Interval; 3] = std::array::from_fn(|k| {
                gough_core::iv(bounds.platform[k][0], bounds.platform[k][1])
                    - point(leg.platform[k])
            });
            let da: [Interval; 3] = std::array::from_fn(|k| {
                gough_core::iv(bounds.base[k][0], bounds.base[k][1]) - point(leg.base[k])
            });
            // First order: ∂row/∂b_k = [g, g × p − g × a⁰] with g = Q e_k, ∂row/∂a_k =
            // [−e_k, −u⁰ × e_k]; det J is linear in row i, so ∂det/∂θ is one determinant.
            for k in 0..3 {
                if db[k] != ZERO {
                    let g = [q[0][k], q[1][k], q[2][k]];
                    let ga = kin::cross(g, a0[i]);
                    let r = [
                        [g[0], ZERO, ZERO, ZERO],
                        [g[1], ZERO, ZERO, ZERO],
                        [g[2], ZERO, ZERO, ZERO],
                        [-ga[0], ZERO, -g[2], g[1]],
                        [-ga[1], g[2], ZERO, -g[0]],
                        [-ga[2], -g[1], g[0], ZERO],
                    ];
                    terms.push((db[k], Self::from_coeffs(expand(&with_row(&rows0, i, r)))));
                    params.push((i, false, k));
                }
                if da[k] != ZERO {
                    let mut e = [ZERO; 3];
                    e[k] = point(-1.0);
                    let ue = kin::cross(u0[i], e);
                    let r = [
                        [e[0], ZERO, ZERO, ZERO],
                        [e[1], ZERO, ZERO, ZERO],
                        [e[2], ZERO, ZERO, ZERO],
                        [ue[0], ZERO, ZERO, ZERO],
                        [ue[1], ZERO, ZERO, ZERO],
                        [ue[2], ZERO, ZERO, ZERO],
                    ];
                    terms.push((da[k], Self::from_coeffs(expand(&with_row(&rows0, i, r)))));
                    params.push((i, true, k));
                }
            }
            // Second order, bilinear part of row i: −(Q db) × da.
            let du = kin::rotate(q, db);
            let n = kin::cross(du, da);
            let r = [
                [ZERO; 4],
                [ZERO; 4],
                [ZERO; 4],
                [-n[0], ZERO, ZERO, ZERO],
                [-n[1], ZERO, ZERO, ZERO],
                [-n[2], ZERO, ZERO, ZERO],
            ];
            add(&mut rest, expand(&with_row(&rows0, i, r)));
            // The whole difference row r_i − r⁰_i: [du − da, du × p + du × w + u⁰ × (du − da)].
            let w: [Interval; 3] = std::array::from_fn(|k| u[i][k] - a[i][k]);
            let dw: [Interval; 3] = std::array::from_fn(|k| du[k] - da[k]);
            let (m, m0) = (kin::cross(du, w), kin::cross(u0[i], dw));
            delta.push([
                [dw[0], ZERO, ZERO, ZERO],
                [dw[1], ZERO, ZERO, ZERO],
                [dw[2], ZERO, ZERO, ZERO],
                [m[0] + m0[0], ZERO, -du[2], du[1]],
                [m[1] + m0[1], du[2], ZERO, -du[0]],
                [m[2] + m0[2], -du[1], du[0], ZERO],
            ]);
        }
        // Second order, pairs j < i: det(r_1, …, r_{j−1}, Δr_j, r⁰…, Δr_i, r⁰…).
        for i in 0..6 {
            for j in 0..i {
                let m: [[[Interval; 4]; 6]; 6] = std::array::from_fn(|t| {
                    if t < j {
                        rows[t]
                    } else if t == j {
                        delta[j]
                    } else if t == i {
                        delta[i]
                    } else {
                        rows0[t]
                    }
                });
                add(&mut rest, expand(&m));
            }
        }
        let mut c = Self::from_coeffs(expand(&rows0));
        c.family = Some(Box::new(Family {
            terms,
            params,
            rest: Self::from_coeffs(rest),
        }));
        c
    }

    /// For a family (`robot` the family this cubic was built from): the member whose det J at
    /// `p` the first-order terms push towards 0, i.e. towards `−sign(det J⁰(p))` (each base
    /// and platform coordinate at an end of its bounds, the strokes nominal); `None` for one
    /// robot. A heuristic: its det J zeros are proved with its own cubic.
    #[must_use]
    pub fn corner_member(&self, robot: &Robot, p: [f64; 3]) -> Option<Robot> {
        let fam = self.family.as_ref()?;
        let down = self.eval_f64(p) > 0.0;
        let mut m = robot.nominal();
        for ((_, t), &(i, base, k)) in fam.terms.iter().zip(&fam.params) {
            let b = robot.legs[i].bounds();
            let [lo, hi] = if base { b.base[k] } else { b.platform[k] };
            // Raising the parameter changes det J by about ∂det J/∂θ.
            let up = (t.eval_f64(p) > 0.0) != down;
            let v = if up { hi } else { lo };
            if base {
                m.legs[i].base[k] = v;
            } else {
                m.legs[i].platform[k] = v;
            }
        }
        Some(m)
    }

    fn from_coeffs(c: Poly) -> Self {
        let mid = c.map(|v| v.mid());
        // Radius rounded up: the larger distance from mid to a bound, with intervals.
        let rad: [f64; 64] = std::array::from_fn(|i| {
            let m = point(mid[i]);
            (point(c[i].sup()) - m)
                .sup()
                .max((m - point(c[i].inf())).sup())
        });
        // Two roundings of non-negative terms: within 2u below the exact sum; 4u covers them,
        // and the smallest subnormal an underflow of γ |mid| (0 stays 0: its fibres are
        // skipped).
        let pairs = std::array::from_fn(|i| {
            if mid[i] == 0.0 && rad[i] == 0.0 {
                [0.0, 0.0]
            } else {
                let e = (GAMMA * mid[i].abs() + rad[i]) * (1.0 + 4.0 * f64::EPSILON);
                [mid[i], e + f64::from_bits(1)]
            }
        });
        Self {
            c,
            pairs,
            family: None,
        }
    }

    /// The cubic with these coefficients: `c[16 i + 4 j + k]` encloses the coefficient of
    /// `x^i y^j z^k` (`i + j + k ≤ 3`, the others 0).
    #[must_use]
    pub fn from_coefficients(c: [Interval; 64]) -> Self {
        Self::from_coeffs(c)
    }

    /// The family terms of det J over a set of orientations N (angles θ, midpoint θ_mid,
    /// `off = N − θ_mid`), in mean-value form in the angles: `at_mid` is [`DetCubic::new`] of the
    /// family at the thin midpoint rotation, `node` at the enclosure `q` of Q over N, `dq` the
    /// enclosures of `∂Q/∂θ_l` over N. For every Q(θ) of N,
    /// det J = P⁰(Q) + Σ_k δ_k ∂_k det J(Q) + R(Q); each `∂_k det J(Q(θ))` lies in
    /// `∂_k(θ_mid) + Σ_l off_l ∂²_{θ_l, k}` over N (mean-value theorem per coefficient, the
    /// derivative by forward differentiation of the row-replaced determinant), and R(Q) in
    /// `node`'s remainder. `None` for one robot.
    #[must_use]
    pub fn family_over_orientations(
        robot: &Robot,
        at_mid: &DetCubic,
        node: &DetCubic,
        q: &M3<Interval>,
        dq: &[M3<Interval>; 3],
        off: [Interval; 3],
    ) -> Option<FamilyTerms> {
        let (mid, over) = (at_mid.family.as_ref()?, node.family.as_ref()?);
        let dual = |v: Interval, d: [Interval; 3]| Dual { v, d };
        let cross = |u: [Dual; 3], v: [Dual; 3]| {
            [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ]
        };
        let z = Dual::cst(ZERO);
        // Nominal rows as functions of the angles: u⁰_i = Q b⁰_i, a⁰_i constant.
        let b0: [[Interval; 3]; 6] = std::array::from_fn(|i| robot.legs[i].platform.map(point));
        let a0: [[Dual; 3]; 6] =
            std::array::from_fn(|i| robot.legs[i].base.map(|v| Dual::cst(point(v))));
        let u0: [[Dual; 3]; 6] = std::array::from_fn(|i| {
            let v = kin::rotate(q, b0[i]);
            let d = dq.map(|m| kin::rotate(&m, b0[i]));
            std::array::from_fn(|r| dual(v[r], [d[0][r], d[1][r], d[2][r]]))
        });
        let rows0: [[[Dual; 4]; 6]; 6] = std::array::from_fn(|i| row(u0[i], a0[i]));
        let mut derivs = Vec::new();
        for (i, leg) in robot.legs.iter().enumerate() {
            let bounds = leg.bounds();
            for k in 0..3 {
                // The same parameters, in the same order, as `DetCubic::new`.
                let [blo, bhi] = bounds.platform[k];
                if gough_core::iv(blo, bhi) - point(leg.platform[k]) != ZERO {
                    let g: [Dual; 3] = std::array::from_fn(|r| {
                        dual(q[r][k], [dq[0][r][k], dq[1][r][k], dq[2][r][k]])
                    });
                    let ga = cross(g, a0[i]);
                    let r = [
                        [g[0], z, z, z],
                        [g[1], z, z, z],
                        [g[2], z, z, z],
                        [-ga[0], z, -g[2], g[1]],
                        [-ga[1], g[2], z, -g[0]],
                        [-ga[2], -g[1], g[0], z],
                    ];
                    derivs.push(expand(&with_row(&rows0, i, r)));
                }
                let [alo, ahi] = bounds.base[k];
                if gough_core::iv(alo, ahi) - point(leg.base[k]) != ZERO {
                    let mut e = [z; 3];
                    e[k] = Dual::cst(point(-1.0));
                    let ue = cross(u0[i], e);
                    let r = [
                        [e[0], z, z, z],
                        [e[1], z, z, z],
                        [e[2], z, z, z],
                        [ue[0], z, z, z],
                        [ue[1], z, z, z],
                        [ue[2], z, z, z],
                    ];
                    derivs.push(expand(&with_row(&rows0, i, r)));
                }
            }
        }
        if derivs.len() != mid.terms.len() {
            return None;
        }
        let terms = mid
            .terms
            .iter()
            .zip(&derivs)
            .map(|((delta, at), d)| {
                let c: Poly = std::array::from_fn(|m| {
                    let mut v = at.c[m];
                    for (l, o) in off.iter().enumerate() {
                        if d[m].d[l] != ZERO {
                            v += d[m].d[l] * *o;
                        }
                    }
                    v
                });
                (*delta, Self::from_coeffs(c))
            })
            .collect();
        Some(FamilyTerms {
            terms,
            rest: over.rest.clone(),
        })
    }

    /// Enclosures of `∂/∂θ_k` of the coefficients of det J over a set of orientations, given
    /// enclosures `q` of Q and `dq[k]` of `∂Q/∂θ_k` over it: the expansion of [`DetCubic::new`]
    /// in forward-mode differentiation (value and three partial derivatives per entry). For
    /// every θ of the set, every coefficient m and, for a family, every member (the joints are
    /// the family's enclosures), `∂c_m/∂θ_k(θ)` lies in coefficient m of the k-th cubic
    /// returned.
    #[must_use]
    pub fn orientation_derivatives(
        robot: &Robot,
        q: &M3<Interval>,
        dq: &[M3<Interval>; 3],
    ) -> [Self; 3] {
        let u = kin::platform_points(robot, q);
        let du: [[[Interval; 3]; 3]; 6] = std::array::from_fn(|i| {
            let b = kin::platform::<Interval>(&robot.legs[i]);
            dq.map(|d| kin::rotate(&d, b))
        });
        let rows: [[[Dual; 4]; 6]; 6] = std::array::from_fn(|i| {
            let a = kin::base::<Interval>(&robot.legs[i]);
            let ui: [Dual; 3] = std::array::from_fn(|r| Dual {
                v: u[i][r],
                d: [du[i][0][r], du[i][1][r], du[i][2][r]],
            });
            row(ui, a.map(Dual::cst))
        });
        let full = expand(&rows);
        [0, 1, 2].map(|k| Self::from_coeffs(full.map(|e| e.d[k])))
    }

    /// Enclosures of the second partial derivatives `∂²/∂θ_k∂θ_l` of the coefficients of
    /// det J over a set of orientations, given enclosures over it of Q, `∂Q/∂θ_k` and
    /// `∂²Q/∂θ_k∂θ_l` (pairs in the order (0,0), (0,1), (0,2), (1,1), (1,2), (2,2)), by
    /// second-order forward differentiation of the expansion of [`DetCubic::new`] (for every
    /// member of a family, as [`DetCubic::orientation_derivatives`]).
    #[must_use]
    pub fn orientation_hessian(
        robot: &Robot,
        q: &M3<Interval>,
        dq: &[M3<Interval>; 3],
        d2q: &[M3<Interval>; 6],
    ) -> [Self; 6] {
        let u = kin::platform_points(robot, q);
        let rows: [[[HDual; 4]; 6]; 6] = std::array::from_fn(|i| {
            let b = kin::platform::<Interval>(&robot.legs[i]);
            let du = dq.map(|d| kin::rotate(&d, b));
            let d2u = d2q.map(|d| kin::rotate(&d, b));
            let a = kin::base::<Interval>(&robot.legs[i]);
            let ui: [HDual; 3] = std::array::from_fn(|r| HDual {
                v: u[i][r],
                d: [du[0][r], du[1][r], du[2][r]],
                h: std::array::from_fn(|m| d2u[m][r]),
            });
            row(ui, a.map(HDual::cst))
        });
        let full = expand(&rows);
        std::array::from_fn(|m| Self::from_coeffs(full.map(|e| e.h[m])))
    }

    /// The partial derivative along `axis` (a quadratic, same representation; of the nominal
    /// robot for a family).
    #[must_use]
    pub fn derivative(&self, axis: usize) -> Self {
        let mut d = zero_poly();
        for i in 0..4 {
            for j in 0..4 - i {
                for k in 0..4 - i - j {
                    let e = [i, j, k][axis];
                    if e == 0 {
                        continue;
                    }
                    let to = match axis {
                        0 => ix(i - 1, j, k),
                        1 => ix(i, j - 1, k),
                        _ => ix(i, j, k - 1),
                    };
                    d[to] = mul_f64(self.c[ix(i, j, k)], e as f64);
                }
            }
        }
        Self::from_coeffs(d)
    }

    /// Coefficient of `x^i y^j z^k` (`i + j + k ≤ 3`; of the nominal robot for a family).
    #[must_use]
    pub fn coeff(&self, i: usize, j: usize, k: usize) -> Interval {
        self.c[ix(i, j, k)]
    }

    /// Evaluation at a point with a generic scalar (midpoint coefficients for `f64`; the
    /// nominal robot for a family).
    pub fn eval<S: Scalar>(&self, p: [S; 3], coef: impl Fn(Interval) -> S) -> S {
        let mut acc = S::cst(0.0);
        for i in (0..4).rev() {
            let mut ai = S::cst(0.0);
            for j in (0..4 - i).rev() {
                let mut aj = S::cst(0.0);
                for k in (0..4 - i - j).rev() {
                    aj = aj * p[2] + coef(self.c[ix(i, j, k)]);
                }
                ai = ai * p[1] + aj;
            }
            acc = acc * p[0] + ai;
        }
        acc
    }

    /// Rigorous enclosure of det J at a point.
    #[must_use]
    pub fn eval_point(&self, p: [f64; 3]) -> Interval {
        self.eval(p.map(point), |c| c)
    }

    /// f64 estimate at a point (heuristics only).
    #[must_use]
    pub fn eval_f64(&self, p: [f64; 3]) -> f64 {
        self.eval(p, |c| c.mid())
    }

    /// f64 gradient estimate (heuristics only).
    #[must_use]
    pub fn grad_f64(&self, p: [f64; 3]) -> [f64; 3] {
        let mut g = [0.0; 3];
        for i in 0..4 {
            for j in 0..4 - i {
                for k in 0..4 - i - j {
                    let c = self.c[ix(i, j, k)].mid();
                    let pw = |v: f64, e: usize| if e == 0 { 1.0 } else { v.powi(e as i32) };
                    if i > 0 {
                        g[0] += c * i as f64 * pw(p[0], i - 1) * pw(p[1], j) * pw(p[2], k);
                    }
                    if j > 0 {
                        g[1] += c * j as f64 * pw(p[0], i) * pw(p[1], j - 1) * pw(p[2], k);
                    }
                    if k > 0 {
                        g[2] += c * k as f64 * pw(p[0], i) * pw(p[1], j) * pw(p[2], k - 1);
                    }
                }
            }
        }
        g
    }

    /// Natural interval evaluation of the expanded cubic over a box.
    #[must_use]
    pub fn enclose_natural(&self, b: &IntervalBox) -> Interval {
        self.over_family(b, Self::natural_poly)
    }

    /// Adds the family terms to `f` of the nominal cubic (`f` itself for one robot).
    fn over_family(
        &self,
        b: &IntervalBox,
        f: impl Fn(&Self, &IntervalBox) -> Interval,
    ) -> Interval {
        self.add_family(f(self, b), b, f)
    }

    /// `nominal` plus the Bernstein ranges over `b` of the family terms Σ_k δ_k ∂_k + R
    /// (`nominal` itself for one robot). With `nominal` an enclosure of the nominal member's
    /// det J on `b` at every orientation this cubic encloses (e.g. a Taylor form in the
    /// angles), the result encloses det J of every member there, as
    /// [`DetCubic::bernstein_range`] does with the nominal cubic's own range.
    #[must_use]
    pub fn add_family_bernstein(&self, nominal: Interval, b: &IntervalBox) -> Interval {
        self.add_family(nominal, b, Self::bernstein_range_poly)
    }

    fn add_family(
        &self,
        mut acc: Interval,
        b: &IntervalBox,
        f: impl Fn(&Self, &IntervalBox) -> Interval,
    ) -> Interval {
        if let Some(fam) = &self.family {
            for (d, p) in &fam.terms {
                acc += *d * f(p, b);
            }
            acc += f(&fam.rest, b);
        }
        acc
    }

    fn natural_poly(&self, b: &IntervalBox) -> Interval {
        let (x, y, z) = (b.get(0), b.get(1), b.get(2));
        let pw = |v: Interval, e: usize| match e {
            0 => point(1.0),
            1 => v,
            2 => v.sqr(),
            _ => v.sqr() * v,
        };
        let mut acc = ZERO;
        for i in 0..4 {
            for j in 0..4 - i {
                for k in 0..4 - i - j {
                    let c = self.c[ix(i, j, k)];
                    if c != ZERO {
                        acc += c * pw(x, i) * pw(y, j) * pw(z, k);
                    }
                }
            }
        }
        acc
    }

    /// Centred (Taylor) form at the box midpoint.
    #[must_use]
    pub fn enclose_centered(&self, b: &IntervalBox) -> Interval {
        self.over_family(b, Self::centered_poly)
    }

    fn centered_poly(&self, b: &IntervalBox) -> Interval {
        let mut p = self.c;
        let mut rad = [0.0; 3];
        for axis in 0..3 {
            let e = b.get(axis);
            let m = point(e.mid());
            rad[axis] = (point(e.sup()) - m).sup().max((m - point(e.inf())).sup());
            along(&mut p, axis, |a| shift_scale(a, m.inf(), 1.0));
        }
        let pow_sym = |r: f64, e: usize| -> Interval {
            let re = (0..e).fold(point(1.0), |acc, _| acc * point(r)).sup();
            match e {
                0 => point(1.0),
                e if e % 2 == 0 => gough_core::iv(0.0, re),
                _ => gough_core::iv(-re, re),
            }
        };
        let mut acc = p[0];
        for i in 0..4 {
            for j in 0..4 - i {
                for k in 0..4 - i - j {
                    if i + j + k == 0 {
                        continue;
                    }
                    let c = p[ix(i, j, k)];
                    acc += c * (pow_sym(rad[0], i) * pow_sym(rad[1], j) * pow_sym(rad[2], k));
                }
            }
        }
        acc
    }

    /// Bernstein coefficients of det J over a box `⊇ b` (each edge `[lo, lo + w]` with
    /// `w ≥ hi − lo` the width rounded up); their hull encloses the range over `b`.
    #[must_use]
    pub fn bernstein(&self, b: &IntervalBox) -> [Interval; 64] {
        let mut p = self.c;
        for axis in 0..3 {
            let e = b.get(axis);
            let w = (point(e.sup()) - point(e.inf())).sup();
            along(&mut p, axis, |a| to_bernstein(shift_scale(a, e.inf(), w)));
        }
        p
    }

    /// Range enclosure from the Bernstein coefficients over the box, computed in f64 with a
    /// rigorous a-priori error bound: the algorithm only adds, multiplies and divides by 3, so
    /// each computed coefficient is within `γ₄₀ · A(|mid|)` of the exact one for the midpoint
    /// coefficients, and the coefficient radii move it by at most `A(rad)`, where `A(·)` runs the
    /// same algorithm on absolute values (Higham, *Accuracy and Stability*, §3.1). Falls back to
    /// interval arithmetic on overflow.
    #[must_use]
    pub fn bernstein_range(&self, b: &IntervalBox) -> Interval {
        self.over_family(b, Self::bernstein_range_poly)
    }

    fn bernstein_range_poly(&self, b: &IntervalBox) -> Interval {
        let mut lo = [0.0; 3];
        let mut w = [0.0; 3];
        let mut alo = [0.0; 3];
        for k in 0..3 {
            let e = b.get(k);
            lo[k] = e.inf();
            alo[k] = lo[k].abs();
            w[k] = (point(e.sup()) - point(e.inf())).sup();
        }
        // Lane 0: the midpoint's coefficients; lane 1: A(γ |mid| + rad) = γ A(|mid|) + A(rad)
        // in exact arithmetic, whose f64 run (27 roundings of non-negative terms) is within
        // 28u of the exact one.
        let lanes = [0, 1, 2].map(|k| [lo[k], alo[k]]);
        let va = bernstein_f64(&self.pairs, lanes, w);
        let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
        // NaN (0·∞ after an overflow) or ∞ in some bound makes this sum non-finite.
        let mut check = 0.0;
        for [v, a] in va {
            // Round the error bound up generously: a (1 + 4γ) + tiny, times 1 + 4u.
            let err = (a * (1.0 + 4.0 * GAMMA) + 1e-300) * (1.0 + 1e-15);
            let (l, h) = (v - err, v + err);
            check += l + h;
            mn = mn.min(l);
            mx = mx.max(h);
        }
        // No f64 bound: use intervals.
        if !check.is_finite() {
            return self.bernstein_interval_poly(b);
        }
        // One step out after the least and the largest (next_down, next_up are monotone).
        let (mn, mx) = (mn.next_down(), mx.next_up());
        gough_core::iv(mn, mx)
    }

    /// Same enclosure as [`Self::bernstein_range`], fully in interval arithmetic (slower).
    #[must_use]
    pub fn enclose_bernstein_interval(&self, b: &IntervalBox) -> Interval {
        self.over_family(b, Self::bernstein_interval_poly)
    }

    fn bernstein_interval_poly(&self, b: &IntervalBox) -> Interval {
        let c = self.bernstein(b);
        let lo = c.iter().map(|v| v.inf()).fold(f64::INFINITY, f64::min);
        let hi = c.iter().map(|v| v.sup()).fold(f64::NEG_INFINITY, f64::max);
        gough_core::iv(lo, hi)
    }

    /// Hull of the Bernstein coefficients (fast rigorous f64 evaluation).
    #[must_use]
    pub fn enclose_bernstein(&self, b: &IntervalBox) -> Interval {
        self.bernstein_range(b)
    }
}

/// A value with its three partial derivatives (forward-mode differentiation over intervals).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dual {
    v: Interval,
    d: [Interval; 3],
}

impl Dual {
    fn cst(v: Interval) -> Self {
        Self { v, d: [ZERO; 3] }
    }
    fn is_zero(&self) -> bool {
        self.v == ZERO && self.d.iter().all(|e| *e == ZERO)
    }
}

impl std::ops::Add for Dual {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: [0, 1, 2].map(|k| self.d[k] + o.d[k]),
        }
    }
}

impl std::ops::Sub for Dual {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: [0, 1, 2].map(|k| self.d[k] - o.d[k]),
        }
    }
}

impl std::ops::Neg for Dual {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: self.d.map(|e| -e),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl std::ops::Mul for Dual {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: [0, 1, 2].map(|k| self.v * o.d[k] + self.d[k] * o.v),
        }
    }
}

/// Numbers the expansion of det J can run over.
trait Ring:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Neg<Output = Self>
{
    fn from_interval(v: Interval) -> Self;
    fn is_zero(&self) -> bool;
}

impl Ring for Interval {
    fn from_interval(v: Interval) -> Self {
        v
    }
    fn is_zero(&self) -> bool {
        *self == ZERO
    }
}

impl Ring for Dual {
    fn from_interval(v: Interval) -> Self {
        Dual::cst(v)
    }
    fn is_zero(&self) -> bool {
        Dual::is_zero(self)
    }
}

impl Ring for HDual {
    fn from_interval(v: Interval) -> Self {
        HDual::cst(v)
    }
    fn is_zero(&self) -> bool {
        self.v == ZERO && self.d.iter().chain(&self.h).all(|e| *e == ZERO)
    }
}

/// `p · (a0 + ax x + ay y + az z)` over [`Ring`] coefficients, dropping terms of total degree > 3.
fn mul_affine_ring<T: Ring>(p: &[T; 64], a: &[T; 4]) -> [T; 64] {
    let mut r = [T::from_interval(ZERO); 64];
    for i in 0..4 {
        for j in 0..4 - i {
            for k in 0..4 - i - j {
                let c = p[ix(i, j, k)];
                if c.is_zero() {
                    continue;
                }
                r[ix(i, j, k)] = r[ix(i, j, k)] + c * a[0];
                if i + j + k < 3 {
                    r[ix(i + 1, j, k)] = r[ix(i + 1, j, k)] + c * a[1];
                    r[ix(i, j + 1, k)] = r[ix(i, j + 1, k)] + c * a[2];
                    r[ix(i, j, k + 1)] = r[ix(i, j, k + 1)] + c * a[3];
                }
            }
        }
    }
    r
}

/// The expansion of [`DetCubic::new`] over column subsets, over [`Ring`] entries.
fn expand<T: Ring>(rows: &[[[T; 4]; 6]; 6]) -> [T; 64] {
    let zero = [T::from_interval(ZERO); 64];
    let mut d: Vec<Option<[T; 64]>> = vec![None; 64];
    let mut unit = zero;
    unit[0] = T::from_interval(point(1.0));
    d[0] = Some(unit);
    for (r, row) in rows.iter().enumerate() {
        for mask in 0usize..64 {
            if mask.count_ones() as usize != r {
                continue;
            }
            let Some(cur) = d[mask] else { continue };
            for (j, a) in row.iter().enumerate() {
                if mask & (1 << j) != 0 {
                    continue;
                }
                let t = mul_affine_ring(&cur, a);
                let neg = (mask >> (j + 1)).count_ones() % 2 == 1;
                let slot = d[mask | (1 << j)].get_or_insert(zero);
                for (s, v) in slot.iter_mut().zip(t.iter()) {
                    *s = if neg { *s - *v } else { *s + *v };
                }
            }
        }
    }
    d[63].expect("full mask reached")
}

/// A value with its first and second partial derivatives in three variables (second pairs
/// in the order (0,0), (0,1), (0,2), (1,1), (1,2), (2,2)).
#[derive(Clone, Copy, Debug, PartialEq)]
struct HDual {
    v: Interval,
    d: [Interval; 3],
    h: [Interval; 6],
}

/// The variable pairs of [`HDual::h`].
const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

impl HDual {
    fn cst(v: Interval) -> Self {
        Self {
            v,
            d: [ZERO; 3],
            h: [ZERO; 6],
        }
    }
}

impl std::ops::Add for HDual {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: std::array::from_fn(|k| self.d[k] + o.d[k]),
            h: std::array::from_fn(|m| self.h[m] + o.h[m]),
        }
    }
}

impl std::ops::Sub for HDual {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: std::array::from_fn(|k| self.d[k] - o.d[k]),
            h: std::array::from_fn(|m| self.h[m] - o.h[m]),
        }
    }
}

impl std::ops::Neg for HDual {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: self.d.map(|e| -e),
            h: self.h.map(|e| -e),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl std::ops::Mul for HDual {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: std::array::from_fn(|k| self.v * o.d[k] + self.d[k] * o.v),
            h: std::array::from_fn(|m| {
                let (k, l) = PAIRS[m];
                self.v * o.h[m] + self.h[m] * o.v + self.d[k] * o.d[l] + self.d[l] * o.d[k]
            }),
        }
    }
}

/// The paper's plain evaluation: det of the interval Jacobian over the box.
#[must_use]
pub fn enclose_paper(robot: &Robot, q: &M3<Interval>, b: &IntervalBox) -> Interval {
    let j = kin::jacobian(robot, q, [b.get(0), b.get(1), b.get(2)]);
    kin::det6(&j)
}
