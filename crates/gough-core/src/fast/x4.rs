//! [`Fn2`] four at a time in 256-bit registers (AVX2).
//!
//! Every operation is [`Fn2`]'s, lane by lane, with the same f64 operations in the same order
//! (`min`/`max` are `minpd`/`maxpd`, the `fmin`/`fmax` of [`Fn2`]), so each lane's result is
//! [`Fn2`]'s bit for bit, but for one case: a widening that gives NaN (from `∞ − ∞`) takes no
//! fallback here and only raises the caller's flag; the caller then redoes the work with
//! [`Fn2`].

use super::{Fn2, TINY};
use std::arch::x86_64::*;

/// Four intervals: lane `j` of `n0`, `n1` is interval `j`'s `−lo`, `hi`.
#[derive(Clone, Copy)]
pub(crate) struct Fn2x4 {
    n0: __m256d,
    n1: __m256d,
}

/// `x` with its sign flipped (exact).
#[target_feature(enable = "avx2")]
#[inline]
fn neg(x: __m256d) -> __m256d {
    _mm256_xor_pd(x, _mm256_set1_pd(-0.0))
}

/// [`super::up2`]'s widening `r + (|r|·2⁻⁵² + 2⁻¹⁰⁷⁴)` on four lanes; a NaN lane raises `nan`.
#[target_feature(enable = "avx2")]
#[inline]
fn up4(r: __m256d, nan: &mut Flag) -> __m256d {
    let a = _mm256_andnot_pd(_mm256_set1_pd(-0.0), r);
    let d = _mm256_add_pd(
        _mm256_mul_pd(a, _mm256_set1_pd(f64::EPSILON)),
        _mm256_set1_pd(TINY),
    );
    let w = _mm256_add_pd(r, d);
    nan.0 = _mm256_or_pd(nan.0, _mm256_cmp_pd::<_CMP_UNORD_Q>(w, w));
    w
}

/// Raised by a NaN widening.
#[derive(Clone, Copy)]
pub(crate) struct Flag(__m256d);

impl Flag {
    /// Not raised.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn new() -> Self {
        Self(_mm256_setzero_pd())
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn raised(self) -> bool {
        _mm256_movemask_pd(self.0) != 0
    }
}

/// A pair `[n0, n1]` as an [`Fn2`].
#[target_feature(enable = "avx2")]
#[inline]
fn fn2(p: __m128d) -> Fn2 {
    Fn2 {
        n: [_mm_cvtsd_f64(p), _mm_cvtsd_f64(_mm_unpackhi_pd(p, p))],
    }
}

/// Four [`Fn2`] in memory, for [`Fn2x4::load`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lanes4 {
    n0: [f64; 4],
    n1: [f64; 4],
}

impl Lanes4 {
    pub fn of(a: [Fn2; 4]) -> Self {
        Self {
            n0: a.map(|x| x.n[0]),
            n1: a.map(|x| x.n[1]),
        }
    }
}

impl Fn2x4 {
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn load(l: &Lanes4) -> Self {
        let (a, b) = (&l.n0, &l.n1);
        Self {
            n0: _mm256_set_pd(a[3], a[2], a[1], a[0]),
            n1: _mm256_set_pd(b[3], b[2], b[1], b[0]),
        }
    }
    /// Lanes `[l_{d_k}, h_{d_k}]` for `k = 0, 1, 2, 2`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn from_corners(l: &[f64], h: &[f64], d: [usize; 3]) -> Self {
        Self {
            n0: neg(_mm256_set_pd(l[d[2]], l[d[2]], l[d[1]], l[d[0]])),
            n1: _mm256_set_pd(h[d[2]], h[d[2]], h[d[1]], h[d[0]]),
        }
    }
    /// `x` in every lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn splat(x: Fn2) -> Self {
        Self {
            n0: _mm256_set1_pd(x.n[0]),
            n1: _mm256_set1_pd(x.n[1]),
        }
    }
    /// The four lanes.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn lanes(self) -> [Fn2; 4] {
        // [n0₀, n1₀, n0₂, n1₂] and [n0₁, n1₁, n0₃, n1₃].
        let (a, b) = (
            _mm256_unpacklo_pd(self.n0, self.n1),
            _mm256_unpackhi_pd(self.n0, self.n1),
        );
        [
            fn2(_mm256_castpd256_pd128(a)),
            fn2(_mm256_castpd256_pd128(b)),
            fn2(_mm256_extractf128_pd::<1>(a)),
            fn2(_mm256_extractf128_pd::<1>(b)),
        ]
    }
    /// Lanes `1, 2, 0, 0` of `self` and lanes `2, 0, 1, 1`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn rotations(self) -> (Self, Self) {
        const A: i32 = 0b00_00_10_01;
        const B: i32 = 0b01_01_00_10;
        (
            Self {
                n0: _mm256_permute4x64_pd::<A>(self.n0),
                n1: _mm256_permute4x64_pd::<A>(self.n1),
            },
            Self {
                n0: _mm256_permute4x64_pd::<B>(self.n0),
                n1: _mm256_permute4x64_pd::<B>(self.n1),
            },
        )
    }
    /// The empty lanes (`!(lo ≤ hi)`), lane `j` as bit `j`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn empty_lanes(self) -> i32 {
        _mm256_movemask_pd(Self::empty_mask(self.n0, self.n1))
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    fn empty_mask(n0: __m256d, n1: __m256d) -> __m256d {
        _mm256_cmp_pd::<_CMP_NLE_UQ>(neg(n0), n1)
    }
    /// Every lane equal (`==` on both bounds).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn same(self, o: Self) -> bool {
        let e = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(self.n0, o.n0),
            _mm256_cmp_pd::<_CMP_EQ_OQ>(self.n1, o.n1),
        );
        _mm256_movemask_pd(e) == 0xF
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn add(self, o: Self, nan: &mut Flag) -> Self {
        Self {
            n0: up4(_mm256_add_pd(self.n0, o.n0), nan),
            n1: up4(_mm256_add_pd(self.n1, o.n1), nan),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn sub(self, o: Self, nan: &mut Flag) -> Self {
        Self {
            n0: up4(_mm256_add_pd(self.n0, o.n1), nan),
            n1: up4(_mm256_add_pd(self.n1, o.n0), nan),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn meet(self, o: Self) -> Self {
        Self {
            n0: _mm256_min_pd(self.n0, o.n0),
            n1: _mm256_min_pd(self.n1, o.n1),
        }
    }
    /// [`Fn2::hull`] lane by lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn hull(self, o: Self) -> Self {
        Self {
            n0: _mm256_max_pd(self.n0, o.n0),
            n1: _mm256_max_pd(self.n1, o.n1),
        }
    }
    /// [`Fn2::sqr`] lane by lane (non-empty lanes).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn sqr(self, nan: &mut Flag) -> Self {
        let zero = _mm256_setzero_pd();
        let b = _mm256_max_pd(self.n0, self.n1);
        let a = _mm256_max_pd(neg(_mm256_min_pd(self.n0, self.n1)), zero);
        let r0 = up4(neg(_mm256_mul_pd(a, a)), nan);
        Self {
            n0: _mm256_min_pd(r0, zero),
            n1: up4(_mm256_mul_pd(b, b), nan),
        }
    }
    /// [`Fn2::sqr_rev`] lane by lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn sqr_rev(self, x: Self, nan: &mut Flag) -> Self {
        let zero = _mm256_setzero_pd();
        let s0 = _mm256_min_pd(self.n0, zero);
        let dead = _mm256_or_pd(Self::empty_mask(s0, self.n1), Self::empty_mask(x.n0, x.n1));
        let q0 = up4(neg(_mm256_sqrt_pd(neg(s0))), nan);
        // The dead lanes (`s1 < 0` among them) are replaced below; `max` keeps their roots
        // numbers, and changes nothing else (`√±0` widens to the same bound).
        let q1 = up4(_mm256_sqrt_pd(_mm256_max_pd(self.n1, zero)), nan);
        let r0 = _mm256_min_pd(q0, zero);
        let (p0, p1) = (_mm256_min_pd(x.n0, r0), _mm256_min_pd(x.n1, q1));
        let (m0, m1) = (_mm256_min_pd(x.n0, q1), _mm256_min_pd(x.n1, r0));
        let (pe, me) = (Self::empty_mask(p0, p1), Self::empty_mask(m0, m1));
        let pick = |p: __m256d, m: __m256d| {
            let j = _mm256_blendv_pd(_mm256_max_pd(p, m), p, me);
            let j = _mm256_blendv_pd(j, m, pe);
            _mm256_blendv_pd(j, _mm256_set1_pd(f64::NEG_INFINITY), dead)
        };
        Self {
            n0: pick(p0, m0),
            n1: pick(p1, m1),
        }
    }
}
