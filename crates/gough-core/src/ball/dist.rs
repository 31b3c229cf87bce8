//! Distances between boxes: the rigorous enclosure and an f64 screening.

use crate::ibox::IntervalBox;
use crate::interval::{iv, point};
use inari::Interval;

/// Relative margin of the f64 screening: items whose key is within it of the smallest key are
/// evaluated rigorously.
const SCREEN_REL: f64 = 1e-9;
/// Absolute margin of the f64 screening (a smallest key of 0 still admits its ties).
const SCREEN_ABS: f64 = 1e-300;

/// Enclosure of `{ |p − q| : p ∈ a, q ∈ b }` (rounded outward).
#[must_use]
pub fn dist_range(a: &IntervalBox, b: &IntervalBox) -> Interval {
    let mut lo = point(0.0);
    let mut hi = point(0.0);
    for (x, y) in a.edges().iter().zip(b.edges()) {
        let d = *x - *y;
        // A difference of finite bounds may overflow to ±∞: its square is then unbounded.
        let sq = |v: f64| {
            if v.is_finite() {
                point(v).sqr()
            } else {
                iv(f64::MAX, f64::INFINITY)
            }
        };
        lo += sq(d.mig());
        hi += sq(d.mag());
    }
    // An overflowing lower end is only known to be at least `f64::MAX`.
    iv(lo.sqrt().inf().min(f64::MAX), hi.sqrt().sup())
}

/// f64 estimate of `min { |p − q|² : p ∈ a, q ∈ b }` (screening only).
pub(crate) fn near_sq(a: &IntervalBox, b: &IntervalBox) -> f64 {
    a.edges()
        .iter()
        .zip(b.edges())
        .map(|(x, y)| {
            let d = (y.inf() - x.sup()).max(x.inf() - y.sup()).max(0.0);
            d * d
        })
        .sum()
}

/// f64 estimate of `max { |p − q|² : p ∈ a, q ∈ b }` (screening only).
pub(crate) fn far_sq(a: &IntervalBox, b: &IntervalBox) -> f64 {
    a.edges()
        .iter()
        .zip(b.edges())
        .map(|(x, y)| {
            let d = (y.sup() - x.inf()).max(x.sup() - y.inf());
            d * d
        })
        .sum()
}

/// `min exact(q)` over the items `q` whose f64 `key(q)` is within the screening margins of the
/// smallest key (the rest are taken to be farther; `+∞` for no items).
pub(crate) fn screened_min<'a, I>(
    items: I,
    key: impl Fn(&IntervalBox) -> f64,
    exact: impl Fn(&IntervalBox) -> f64,
) -> f64
where
    I: Iterator<Item = &'a IntervalBox> + Clone,
{
    let best = items.clone().map(&key).fold(f64::INFINITY, f64::min);
    let cut = best * (1.0 + SCREEN_REL) + SCREEN_ABS;
    items
        .filter(|q| key(q) <= cut)
        .map(exact)
        .fold(f64::INFINITY, f64::min)
}
