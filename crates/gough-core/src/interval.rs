//! Small additions to `inari`: constructors, reverse (backward) operations, certified sin/cos.

use inari::{const_interval, Interval};

/// The interval `[0, 0]`.
pub const ZERO: Interval = const_interval!(0.0, 0.0);

/// `[lo, hi]`; panics only on a programming error (`lo > hi` or NaN).
#[must_use]
#[inline]
pub fn iv(lo: f64, hi: f64) -> Interval {
    Interval::try_from((lo, hi)).expect("iv: lo <= hi and both not NaN")
}

/// The degenerate interval `[x, x]`.
#[must_use]
pub fn point(x: f64) -> Interval {
    iv(x, x)
}

/// `x.wid()` bit for bit (the width rounded up; NaN for the empty set) without switching the
/// rounding mode, which costs more than the rest of a box's bisection: see [`width_of`].
#[must_use]
#[inline]
pub fn width(x: Interval) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    width_of(x.inf(), x.sup())
}

/// `iv(lo, hi).wid()` for `lo ≤ hi` (not NaN): the round-to-nearest `s = hi − lo`, and its
/// next float up when TwoSum shows `s` below the exact difference (TwoSum is exact for finite
/// `s`; an `s` at or above the exact value is its rounding up, since `s` is the nearest float).
#[must_use]
#[inline]
pub fn width_of(lo: f64, hi: f64) -> f64 {
    let (a, b) = (hi, -lo);
    let s = a + b;
    if !s.is_finite() {
        return s;
    }
    let a1 = s - b;
    let err = (a - a1) + (b - (s - a1));
    if err > 0.0 {
        s.next_up()
    } else if s == 0.0 {
        0.0
    } else {
        s
    }
}

/// `a · c` for a finite f64 `c`, rounded outward by one ulp on each side (cheaper than the
/// general interval product; round-to-nearest is within half an ulp of the exact product).
#[inline]
#[must_use]
pub fn mul_f64(a: Interval, c: f64) -> Interval {
    if a.is_empty() {
        return a;
    }
    let (x, y) = (a.inf() * c, a.sup() * c);
    let (lo, hi) = if c >= 0.0 { (x, y) } else { (y, x) };
    if lo.is_nan() || hi.is_nan() {
        return a * point(c);
    }
    Interval::try_from((lo.next_down(), hi.next_up())).unwrap_or_else(|_| a * point(c))
}

/// `a / c` for a finite non-zero f64 `c`, rounded outward by one ulp on each side.
#[inline]
#[must_use]
pub fn div_f64(a: Interval, c: f64) -> Interval {
    if a.is_empty() {
        return a;
    }
    let (x, y) = (a.inf() / c, a.sup() / c);
    let (lo, hi) = if c > 0.0 { (x, y) } else { (y, x) };
    if lo.is_nan() || hi.is_nan() {
        return a / point(c);
    }
    Interval::try_from((lo.next_down(), hi.next_up())).unwrap_or_else(|_| a / point(c))
}

/// Reverse of `u ↦ u²`: the hull of `{u ∈ x : u² ∈ s}`.
#[must_use]
pub fn sqr_rev(s: Interval, x: Interval) -> Interval {
    let s = s.intersection(const_interval!(0.0, f64::INFINITY));
    if s.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    let r = s.sqrt();
    let pos = x.intersection(r);
    let neg = x.intersection(-r);
    pos.convex_hull(neg)
}

/// Reverse of `(a, b) ↦ a + b` for `a`: `a ∩ (c − b)`.
#[must_use]
pub fn add_rev(c: Interval, a: Interval, b: Interval) -> Interval {
    a.intersection(c - b)
}

/// Certified enclosures of `(sin θ, cos θ)` for an angle given in degrees.
///
/// The angle is reduced exactly to `[-180, 180]`, converted with an enclosure of π, and the
/// Taylor series (after an exact octant reduction) is summed with a rigorous remainder bound.
#[must_use]
pub fn sin_cos_deg(deg: f64) -> (Interval, Interval) {
    assert!(deg.is_finite(), "sin_cos_deg: finite angle");
    // `%` on f64 is exact; the shifts by 360 are exact (Sterbenz).
    let mut r = deg % 360.0;
    if r > 180.0 {
        r -= 360.0;
    } else if r < -180.0 {
        r += 360.0;
    }
    // Octant reduction r = 90k + t, t ∈ [-45, 45]; each subtraction is exact (Sterbenz).
    let k = (r / 90.0).round();
    let t = r - 90.0 * k;
    let (st, ct) = sin_cos_small_deg(t);
    match k as i64 {
        0 => (st, ct),
        1 => (ct, -st),
        -1 => (-ct, st),
        _ => (-st, -ct),
    }
}

/// Certified enclosures of `{(sin θ, cos θ) : θ ∈ [lo, hi]}` for an angle range in degrees.
///
/// The hull of the enclosures at both ends, widened to ±1 where an extremum lies inside: the
/// extrema of sin and cos are at the multiples of 90°, and whether `90k ∈ [lo, hi]` is decided
/// exactly (`90k` is an exact f64 for `|k| < 2⁵²/90`). A range wider than 360°, or with a bound
/// beyond 10¹⁵ degrees, gives `[−1, 1]` for both.
#[must_use]
pub fn sin_cos_deg_range(lo: f64, hi: f64) -> (Interval, Interval) {
    assert!(
        lo.is_finite() && hi.is_finite() && lo <= hi,
        "sin_cos_deg_range: finite lo <= hi"
    );
    let unit = iv(-1.0, 1.0);
    if hi - lo >= 360.0 || lo.abs() > 1e15 || hi.abs() > 1e15 {
        return (unit, unit);
    }
    let (s0, c0) = sin_cos_deg(lo);
    if lo == hi {
        return (s0, c0);
    }
    let (s1, c1) = sin_cos_deg(hi);
    let (mut s, mut c) = (s0.convex_hull(s1), c0.convex_hull(c1));
    // The smallest k with 90k >= lo, corrected after the rounded division.
    let mut k = (lo / 90.0).ceil();
    while 90.0 * k < lo {
        k += 1.0;
    }
    while 90.0 * (k - 1.0) >= lo {
        k -= 1.0;
    }
    while 90.0 * k <= hi {
        match (k as i64).rem_euclid(4) {
            0 => c = c.convex_hull(point(1.0)),
            1 => s = s.convex_hull(point(1.0)),
            2 => c = c.convex_hull(point(-1.0)),
            _ => s = s.convex_hull(point(-1.0)),
        }
        k += 1.0;
    }
    (s.intersection(unit), c.intersection(unit))
}

/// Terms of the Taylor series of sin and cos summed by [`sin_cos_deg`] (after the octant
/// reduction, `|x| ≤ π/4`). The first omitted term, bounded by `(π/4)²⁴/24! < 1e-26`, is added
/// as the remainder: far below one ulp of the result, so the enclosures stay about an ulp wide.
const TAYLOR_TERMS: u32 = 12;

/// Taylor enclosure for |t| ≤ 45 degrees.
fn sin_cos_small_deg(t: f64) -> (Interval, Interval) {
    if t == 0.0 {
        return (point(0.0), point(1.0));
    }
    let x = point(t) * Interval::PI / point(180.0);
    let x2 = x.sqr();
    // sin: t_0 = x, t_{k+1} = -t_k x² / ((2k+2)(2k+3)); cos: t_0 = 1, t_{k+1} = -t_k x² / ((2k+1)(2k+2)).
    let mut s = x;
    let mut c = point(1.0);
    let mut ts = x;
    let mut tc = point(1.0);
    for k in 0..TAYLOR_TERMS {
        let kk = f64::from(k);
        ts = -(ts * x2) / point((2.0 * kk + 2.0) * (2.0 * kk + 3.0));
        tc = -(tc * x2) / point((2.0 * kk + 1.0) * (2.0 * kk + 2.0));
        if k + 1 < TAYLOR_TERMS {
            s += ts;
            c += tc;
        }
    }
    // |x| < 1: the terms decrease, so each alternating remainder is bounded by its first term.
    let rs = ts.abs().sup();
    let rc = tc.abs().sup();
    let unit = iv(-1.0, 1.0);
    (
        (s + iv(-rs, rs)).intersection(unit),
        (c + iv(-rc, rc)).intersection(unit),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn sqr_rev_cases() {
        assert_eq!(sqr_rev(iv(4.0, 9.0), iv(-10.0, 10.0)), iv(-3.0, 3.0));
        assert_eq!(sqr_rev(iv(4.0, 9.0), iv(0.0, 10.0)), iv(2.0, 3.0));
        assert!(sqr_rev(iv(-2.0, -1.0), iv(0.0, 10.0)).is_empty());
        assert!(sqr_rev(iv(4.0, 9.0), iv(-1.0, 1.0)).is_empty());
    }

    #[test]
    fn sin_cos_range_extrema() {
        let (s, c) = sin_cos_deg_range(-5.0, 5.0);
        assert_eq!(c.sup(), 1.0);
        assert!(c.inf() > 0.996 && c.inf() < 0.9962);
        assert!(s.inf() < -0.087 && s.sup() > 0.087 && s.sup() < 0.0872);
        let (s, c) = sin_cos_deg_range(80.0, 100.0);
        assert_eq!(s.sup(), 1.0);
        assert!(c.inf() < -0.17 && c.sup() > 0.17);
        let (s, _) = sin_cos_deg_range(-450.0, -450.0);
        assert!(s.contains(-1.0) && s.wid() < 1e-15);
        // 270° is an exact multiple: the range reaching it touches −1.
        let (s, c) = sin_cos_deg_range(200.0, 270.0);
        assert_eq!(s.inf(), -1.0);
        assert!(c.contains(0.0) && c.sup() < 1e-15);
        let (s, c) = sin_cos_deg_range(0.0, 360.0);
        assert_eq!((s, c), (iv(-1.0, 1.0), iv(-1.0, 1.0)));
        // Just below 90: no widening to 1.
        let (s, _) = sin_cos_deg_range(10.0, 89.0);
        assert!(s.sup() < 0.99985);
    }

    #[test]
    fn sin_cos_known_angles() {
        let (s, c) = sin_cos_deg(90.0);
        assert!(s.contains(1.0) && c.contains(0.0) && s.wid() < 1e-15 && c.wid() < 1e-15);
        let (s, c) = sin_cos_deg(-30.0);
        assert!(s.contains(-0.5) && c.contains(3f64.sqrt() / 2.0));
        let (s, c) = sin_cos_deg(720.0);
        assert!(s == point(0.0) && c == point(1.0));
    }

    proptest! {
        /// `width` is inari's `wid`, bit for bit.
        #[test]
        fn width_is_inari_wid(a in any::<f64>(), b in any::<f64>(), small in -1e-300f64..1e-300, scale in -1030i32..1024) {
            let mk = |p: f64, q: f64| Interval::try_from((p.min(q), p.max(q))).ok();
            let cases = [mk(a, b), mk(a, a + small), mk(small, small * 2f64.powi(scale.min(300))),
                mk(a * 2f64.powi(-scale), b), Some(Interval::ENTIRE), Some(Interval::EMPTY)];
            for x in cases.into_iter().flatten() {
                let (w, v) = (width(x), x.wid());
                prop_assert!(w.to_bits() == v.to_bits() || (w.is_nan() && v.is_nan()), "{x:?}: {w:e} vs {v:e}");
                if !x.is_empty() {
                    prop_assert_eq!(width_of(x.inf(), x.sup()).to_bits(), v.to_bits());
                }
            }
        }
    }

    proptest! {
        #[test]
        fn scalar_products_enclose(lo in -1e6f64..1e6, w in 0.0f64..1e6, c in -1e3f64..1e3) {
            let a = iv(lo, lo + w);
            let m = mul_f64(a, c);
            prop_assert!((a * point(c)).subset(m));
            if c != 0.0 {
                prop_assert!((a / point(c)).subset(div_f64(a, c)));
            }
        }

        #[test]
        fn sin_cos_contain_f64(deg in -1000.0f64..1000.0) {
            let (s, c) = sin_cos_deg(deg);
            // Reduce first so the f64 reference itself is accurate.
            let x = (deg % 360.0).to_radians();
            // libm is accurate to about 1 ulp: allow that slack around the f64 value.
            prop_assert!(s.inf() <= x.sin() + 1e-15 && x.sin() - 1e-15 <= s.sup());
            prop_assert!(c.inf() <= x.cos() + 1e-15 && x.cos() - 1e-15 <= c.sup());
            prop_assert!(s.wid() < 1e-14 && c.wid() < 1e-14);
        }

        #[test]
        fn sin_cos_range_contain_sampled_angles(
            lo in -800.0f64..800.0, w in prop_oneof![0.0f64..1.0, 0.0f64..100.0, 0.0f64..400.0],
            t in prop::collection::vec(0.0f64..=1.0, 16),
        ) {
            let hi = lo + w;
            let (s, c) = sin_cos_deg_range(lo, hi);
            for (j, f) in t.iter().chain([0.0, 1.0].iter()).enumerate() {
                let a = (lo + f * w).clamp(lo, hi);
                let x = (a % 360.0).to_radians();
                // 1e-15: the f64 sample's own error (libm, and the conversion to radians).
                prop_assert!(s.inf() <= x.sin() + 1e-15 && x.sin() - 1e-15 <= s.sup(), "{j} sin {a} {s:?}");
                prop_assert!(c.inf() <= x.cos() + 1e-15 && x.cos() - 1e-15 <= c.sup(), "{j} cos {a} {c:?}");
            }
            // The point enclosure is also inside (same code path at the ends).
            prop_assert!(sin_cos_deg(lo).0.subset(s) && sin_cos_deg(hi).1.subset(c));
        }

        #[test]
        fn sqr_rev_keeps_solutions(u in -50.0f64..50.0, a in -60.0f64..0.0, b in 0.0f64..60.0) {
            let s = point(u).sqr();
            let x = iv(a.min(u), b.max(u));
            let r = sqr_rev(s, x);
            prop_assert!(r.contains(u));
        }
    }
}
