//! A minimal interval type for hot loops: f64 bounds in round-to-nearest, each result widened
//! by one ulp on both sides. Round-to-nearest is within half an ulp of the exact value, so the
//! widened result encloses it (IEEE 754 `+ − × / √` are correctly rounded).

use crate::Interval;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fi {
    pub lo: f64,
    pub hi: f64,
}

/// `δ(x) = |x|·2⁻⁵² + 2⁻¹⁰⁷⁴` is at least one ulp of `x` (for `x` in `[2ᵉ, 2ᵉ⁺¹)` an ulp is
/// `2ᵉ⁻⁵²`, the subnormal ulp `2⁻¹⁰⁷⁴`; both roundings of δ are monotone), so the rounded
/// `x + δ(x)` is at least the next float above `x` and the rounded `x − δ(x)` at most the
/// next float below. `∞ − ∞` (x = ±∞) and NaN take the exact `next_up` / `next_down`.
const TINY: f64 = f64::from_bits(1);
#[inline(always)]
fn dn(x: f64) -> f64 {
    let r = x - (x.abs() * f64::EPSILON + TINY);
    if r.is_nan() {
        x.next_down()
    } else {
        r
    }
}
#[inline(always)]
fn up(x: f64) -> f64 {
    let r = x + (x.abs() * f64::EPSILON + TINY);
    if r.is_nan() {
        x.next_up()
    } else {
        r
    }
}

impl Fi {
    pub const EMPTY: Fi = Fi {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };
    pub const ZERO: Fi = Fi { lo: 0.0, hi: 0.0 };
    pub const ENTIRE: Fi = Fi {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    #[inline(always)]
    pub fn from(i: Interval) -> Fi {
        if i.is_empty() {
            Fi::EMPTY
        } else {
            Fi {
                lo: i.inf(),
                hi: i.sup(),
            }
        }
    }
    #[inline(always)]
    pub fn to(self) -> Interval {
        if self.is_empty() {
            Interval::EMPTY
        } else {
            Interval::try_from((self.lo, self.hi)).unwrap_or(Interval::EMPTY)
        }
    }
    #[inline(always)]
    pub fn is_empty(self) -> bool {
        !(self.lo <= self.hi)
    }
    #[inline(always)]
    pub fn add(self, o: Fi) -> Fi {
        Fi {
            lo: dn(self.lo + o.lo),
            hi: up(self.hi + o.hi),
        }
    }
    /// [`Fi::add`] of two intervals of non-negative numbers (the lower bound stays ≥ 0).
    #[inline(always)]
    pub fn add_nonneg(self, o: Fi) -> Fi {
        let s = self.add(o);
        Fi {
            lo: s.lo.max(0.0),
            hi: s.hi,
        }
    }
    #[inline(always)]
    pub fn sub(self, o: Fi) -> Fi {
        Fi {
            lo: dn(self.lo - o.hi),
            hi: up(self.hi - o.lo),
        }
    }
    /// `{u · w : u ∈ self, w ∈ o}` for finite bounds (a NaN product, from `0 · ∞`, gives the
    /// whole line).
    #[inline(always)]
    pub fn mul(self, o: Fi) -> Fi {
        if self.is_empty() || o.is_empty() {
            return Fi::EMPTY;
        }
        let (a, b, c, d) = (
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        );
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Fi::ENTIRE;
        }
        Fi {
            lo: dn(a.min(b).min(c.min(d))),
            hi: up(a.max(b).max(c.max(d))),
        }
    }
    /// `{u · c : u ∈ self}` for a finite scalar `c`.
    #[inline(always)]
    pub fn scale(self, c: f64) -> Fi {
        if self.is_empty() {
            return Fi::EMPTY;
        }
        if c == 0.0 {
            return Fi { lo: 0.0, hi: 0.0 };
        }
        let (a, b) = (self.lo * c, self.hi * c);
        let (lo, hi) = if c > 0.0 { (a, b) } else { (b, a) };
        Fi {
            lo: dn(lo),
            hi: up(hi),
        }
    }
    /// `{u / w : u ∈ self, w ∈ o}` for `0 ∉ o` (else the whole line).
    #[inline(always)]
    pub fn div(self, o: Fi) -> Fi {
        if self.is_empty() || o.is_empty() {
            return Fi::EMPTY;
        }
        if !(o.lo > 0.0 || o.hi < 0.0) {
            return Fi::ENTIRE;
        }
        let (a, b, c, d) = (
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        );
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Fi::ENTIRE;
        }
        Fi {
            lo: dn(a.min(b).min(c.min(d))),
            hi: up(a.max(b).max(c.max(d))),
        }
    }
    /// `{√u : u ∈ self, u ≥ 0}`.
    #[inline(always)]
    pub fn sqrt(self) -> Fi {
        if self.is_empty() || self.hi < 0.0 {
            return Fi::EMPTY;
        }
        Fi {
            lo: dn(self.lo.max(0.0).sqrt()).max(0.0),
            hi: up(self.hi.sqrt()),
        }
    }
    /// Enclosure of the volume `Π (hi_k − lo_k)` of a box given by finite bounds
    /// `lo_k ≤ hi_k`: each width and each product widened (`dn` / `up`); widths and products
    /// are non-negative, so lower bounds below 0 are 0.
    #[inline(always)]
    pub fn volume(edges: impl Iterator<Item = (f64, f64)>) -> Fi {
        let mut v = Fi { lo: 1.0, hi: 1.0 };
        for (lo, hi) in edges {
            let w = hi - lo;
            v = Fi {
                lo: dn(v.lo * dn(w).max(0.0)).max(0.0),
                hi: up(v.hi * up(w)),
            };
        }
        v
    }
    /// `{u² : u ∈ self}`.
    #[inline(always)]
    pub fn sqr(self) -> Fi {
        if self.lo >= 0.0 {
            Fi {
                lo: dn(self.lo * self.lo).max(0.0),
                hi: up(self.hi * self.hi),
            }
        } else if self.hi <= 0.0 {
            Fi {
                lo: dn(self.hi * self.hi).max(0.0),
                hi: up(self.lo * self.lo),
            }
        } else {
            let m = self.lo.abs().max(self.hi);
            Fi {
                lo: 0.0,
                hi: up(m * m),
            }
        }
    }
    #[inline(always)]
    pub fn meet(self, o: Fi) -> Fi {
        Fi {
            lo: self.lo.max(o.lo),
            hi: self.hi.min(o.hi),
        }
    }
    #[inline(always)]
    pub fn join(self, o: Fi) -> Fi {
        if self.is_empty() {
            o
        } else if o.is_empty() {
            self
        } else {
            Fi {
                lo: self.lo.min(o.lo),
                hi: self.hi.max(o.hi),
            }
        }
    }
    /// Hull of `{u ∈ x : u² ∈ self}`.
    #[inline(always)]
    pub fn sqr_rev(self, x: Fi) -> Fi {
        let s = self.meet(Fi {
            lo: 0.0,
            hi: f64::INFINITY,
        });
        if s.is_empty() || x.is_empty() {
            return Fi::EMPTY;
        }
        let r = Fi {
            lo: dn(s.lo.sqrt()).max(0.0),
            hi: up(s.hi.sqrt()),
        };
        let pos = x.meet(r);
        let neg = x.meet(Fi {
            lo: -r.hi,
            hi: -r.lo,
        });
        pos.join(neg)
    }
}

/// `a < b ? a : b`: one `minsd`/`minpd` (NaN gives the second operand; bounds here are
/// numbers).
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}
/// `a > b ? a : b`: one `maxsd`/`maxpd`.
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// [`Fi`] stored as `[−lo, hi]`: both bounds are then rounded the same way (up), so each
/// operation is one pair of lane-wise f64 operations and one widening `up` of both lanes (the
/// compiler keeps the pair in one SIMD register). `up(−x) = −dn(x)` exactly (negation is exact
/// and round-to-nearest is symmetric), so every result is bit for bit the [`Fi`] result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fn2 {
    n: [f64; 2],
}

/// `up` of both lanes, branch-free but for NaN lanes (from `∞ − ∞`: `r = −∞`, or a NaN `r`).
#[inline(always)]
fn up2(r: [f64; 2]) -> [f64; 2] {
    let w = [
        r[0] + (r[0].abs() * f64::EPSILON + TINY),
        r[1] + (r[1].abs() * f64::EPSILON + TINY),
    ];
    if w[0].is_nan() || w[1].is_nan() {
        [up(r[0]), up(r[1])]
    } else {
        w
    }
}

impl Fn2 {
    #[inline(always)]
    pub fn of(x: Fi) -> Self {
        Self { n: [-x.lo, x.hi] }
    }
    #[inline(always)]
    pub fn fi(self) -> Fi {
        Fi {
            lo: -self.n[0],
            hi: self.n[1],
        }
    }
    #[inline(always)]
    pub fn lo(self) -> f64 {
        -self.n[0]
    }
    #[inline(always)]
    pub fn hi(self) -> f64 {
        self.n[1]
    }
    #[inline(always)]
    pub fn is_empty(self) -> bool {
        !(-self.n[0] <= self.n[1])
    }
    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self {
            n: up2([self.n[0] + o.n[0], self.n[1] + o.n[1]]),
        }
    }
    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self {
            n: up2([self.n[0] + o.n[1], self.n[1] + o.n[0]]),
        }
    }
    #[inline(always)]
    pub fn meet(self, o: Self) -> Self {
        Self {
            n: [fmin(self.n[0], o.n[0]), fmin(self.n[1], o.n[1])],
        }
    }
    /// Hull of two intervals (an empty one is ignored).
    #[inline(always)]
    pub fn join(self, o: Self) -> Self {
        if self.is_empty() {
            o
        } else if o.is_empty() {
            self
        } else {
            Self {
                n: [fmax(self.n[0], o.n[0]), fmax(self.n[1], o.n[1])],
            }
        }
    }
    #[inline(always)]
    pub fn subset(self, o: Self) -> bool {
        self.n[0] <= o.n[0] && self.n[1] <= o.n[1]
    }
    /// Hull of two non-empty intervals.
    #[inline(always)]
    pub fn hull(self, o: Self) -> Self {
        Self {
            n: [fmax(self.n[0], o.n[0]), fmax(self.n[1], o.n[1])],
        }
    }
    /// `{u² : u ∈ self}` for a non-empty `self`: `[a², b²]` with `a` the least and `b` the
    /// largest `|u|` (`a = 0` when `0 ∈ self`), lower bound kept ≥ 0, as [`Fi::sqr`].
    #[inline(always)]
    pub fn sqr(self) -> Self {
        let b = fmax(self.n[0], self.n[1]);
        let a = fmax(-fmin(self.n[0], self.n[1]), 0.0);
        let r = up2([-(a * a), b * b]);
        Self {
            n: [fmin(r[0], 0.0), r[1]],
        }
    }
    /// Hull of `{u ∈ x : u² ∈ self}`, as [`Fi::sqr_rev`].
    #[inline(always)]
    pub fn sqr_rev(self, x: Self) -> Self {
        let s = [fmin(self.n[0], 0.0), self.n[1]];
        if !(-s[0] <= s[1]) || x.is_empty() {
            return Self::of(Fi::EMPTY);
        }
        let q = up2([-(-s[0]).sqrt(), s[1].sqrt()]);
        let r = [fmin(q[0], 0.0), q[1]];
        let pos = Self {
            n: [fmin(x.n[0], r[0]), fmin(x.n[1], r[1])],
        };
        let neg = Self {
            n: [fmin(x.n[0], r[1]), fmin(x.n[1], r[0])],
        };
        pos.join(neg)
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod x4;
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
pub(crate) use x4::{Flag, Fn2x4, Lanes4};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interval::{iv, point, sqr_rev};
    use proptest::prelude::*;

    /// Bit patterns of every kind: zeros, subnormals, powers of two, the largest floats.
    fn any_f64() -> impl Strategy<Value = f64> {
        prop_oneof![
            any::<u64>().prop_map(f64::from_bits),
            (-1074i32..1024).prop_map(|e| 2f64.powi(e)),
            (-1074i32..1024).prop_map(|e| -(2f64.powi(e))),
            Just(0.0),
            Just(-0.0),
            Just(f64::MAX),
            Just(f64::MIN),
            Just(f64::MIN_POSITIVE),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
        ]
    }

    proptest! {
        /// The widening moves at least to the next float.
        #[test]
        fn widening_reaches_the_next_float(x in any_f64()) {
            if x.is_nan() {
                prop_assert!(up(x).is_nan() && dn(x).is_nan());
            } else {
                prop_assert!(up(x) >= x.next_up(), "up({x:e}) = {:e}", up(x));
                prop_assert!(dn(x) <= x.next_down(), "dn({x:e}) = {:e}", dn(x));
                prop_assert!(up(x) >= x && dn(x) <= x);
            }
        }

        /// Every fast operation encloses the exact inari result.
        #[test]
        fn fast_ops_enclose_inari(a in -1e3f64..1e3, wa in 0.0f64..1e3, b in -1e3f64..1e3, wb in 0.0f64..1e3) {
            let (x, y) = (iv(a, a + wa), iv(b, b + wb));
            let (fx, fy) = (Fi::from(x), Fi::from(y));
            prop_assert!((x + y).subset(fx.add(fy).to()));
            prop_assert!((x - y).subset(fx.sub(fy).to()));
            prop_assert!(x.sqr().subset(fx.sqr().to()));
            prop_assert!((x * y).subset(fx.mul(fy).to()));
            prop_assert!((x * point(b)).subset(fx.scale(b).to()));
            prop_assert!((x * point(0.0)).subset(fx.scale(0.0).to()));
            prop_assert!(x.abs().sqrt().subset(Fi::from(x.abs()).sqrt().to()));
            if !y.contains(0.0) {
                prop_assert!((x / y).subset(fx.div(fy).to()));
            }
            prop_assert!(sqr_rev(y.abs(), x).subset(Fi::from(y.abs()).sqr_rev(fx).to()));
        }

        /// The paired form gives the `Fi` results bit for bit.
        #[test]
        fn paired_ops_are_the_fi_ops(a in any_f64(), wa in any_f64(), b in any_f64(), wb in any_f64()) {
            let mk = |p: f64, q: f64| if p.is_nan() || q.is_nan() { Fi::ZERO } else { Fi { lo: p.min(q), hi: p.max(q) } };
            let (x, y) = (mk(a, wa), mk(b, wb));
            let (px, py) = (Fn2::of(x), Fn2::of(y));
            let same = |p: Fn2, f: Fi| {
                let q = p.fi();
                (q.lo.to_bits() == f.lo.to_bits() || (q.lo == 0.0 && f.lo == 0.0) || (q.lo.is_nan() && f.lo.is_nan()))
                    && (q.hi.to_bits() == f.hi.to_bits() || (q.hi == 0.0 && f.hi == 0.0) || (q.hi.is_nan() && f.hi.is_nan()))
            };
            prop_assert!(same(px.add(py), x.add(y)), "add {x:?} {y:?}");
            prop_assert!(same(px.sub(py), x.sub(y)), "sub {x:?} {y:?}");
            prop_assert!(same(px.meet(py), x.meet(y)));
            prop_assert!(same(px.join(py), x.join(y)));
            prop_assert_eq!(px.subset(py), y.lo <= x.lo && x.hi <= y.hi);
            prop_assert_eq!(px.is_empty(), x.is_empty());
            prop_assert!(same(px.sqr(), x.sqr()), "sqr {x:?}: {:?} vs {:?}", px.sqr().fi(), x.sqr());
            prop_assert!(same(py.sqr_rev(px), y.sqr_rev(x)), "sqr_rev {y:?} {x:?}: {:?} vs {:?}", py.sqr_rev(px).fi(), y.sqr_rev(x));
        }
    }
}
