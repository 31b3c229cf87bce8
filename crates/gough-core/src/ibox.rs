//! `IntervalBox`: a Cartesian product of 1 to [`MAX_DIM`] closed intervals.

use crate::interval::{iv, point, width};
use inari::Interval;
use smallvec::SmallVec;
use thiserror::Error;

/// Largest supported dimension.
pub const MAX_DIM: usize = 6;

/// Errors building a box.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum BoxError {
    /// Dimension outside `1..=MAX_DIM`.
    #[error("box dimension {0} is not in 1..={MAX_DIM}")]
    Dimension(usize),
    /// An edge with `lo > hi`, or a NaN / infinite bound.
    #[error("edge {index} is not a finite interval lo <= hi: [{lo}, {hi}]")]
    Edge { index: usize, lo: f64, hi: f64 },
}

/// A box by the f64 bounds of its edges, `[lo_i, hi_i]` for `i` below the box's dimension
/// (entries past it are unused); some `!(lo_i <= hi_i)` means the empty box (an empty edge
/// reads `+∞, −∞`, as `Interval::inf` / `sup` give it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corners {
    pub lo: [f64; MAX_DIM],
    pub hi: [f64; MAX_DIM],
}

impl Corners {
    /// The corners of `x`.
    #[must_use]
    #[inline]
    pub fn of(x: &IntervalBox) -> Self {
        let (lo, hi) = x.corners_n(x.dim());
        Self { lo, hi }
    }
}

/// A box `[x_0] × … × [x_{n-1}]`. Empty as soon as one edge is empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalBox {
    n: u8,
    x: [Interval; MAX_DIM],
}

impl IntervalBox {
    /// Box from finite bounds `(lo, hi)` per edge.
    pub fn from_bounds(b: &[(f64, f64)]) -> Result<Self, BoxError> {
        if b.is_empty() || b.len() > MAX_DIM {
            return Err(BoxError::Dimension(b.len()));
        }
        let mut x = [Interval::EMPTY; MAX_DIM];
        for (i, &(lo, hi)) in b.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(BoxError::Edge { index: i, lo, hi });
            }
            x[i] = iv(lo, hi);
        }
        Ok(Self {
            n: b.len() as u8,
            x,
        })
    }

    /// Box from intervals (empty edges allowed: the box is then empty).
    pub fn new(edges: &[Interval]) -> Result<Self, BoxError> {
        if edges.is_empty() || edges.len() > MAX_DIM {
            return Err(BoxError::Dimension(edges.len()));
        }
        let mut x = [Interval::EMPTY; MAX_DIM];
        x[..edges.len()].copy_from_slice(edges);
        Ok(Self {
            n: edges.len() as u8,
            x,
        })
    }

    /// The empty box of dimension `n`.
    #[must_use]
    pub fn empty(n: usize) -> Self {
        assert!((1..=MAX_DIM).contains(&n));
        Self {
            n: n as u8,
            x: [Interval::EMPTY; MAX_DIM],
        }
    }

    /// Dimension.
    #[must_use]
    pub fn dim(&self) -> usize {
        usize::from(self.n)
    }

    /// The edges.
    #[must_use]
    pub fn edges(&self) -> &[Interval] {
        &self.x[..self.dim()]
    }

    /// Mutable edges.
    pub fn edges_mut(&mut self) -> &mut [Interval] {
        let n = self.dim();
        &mut self.x[..n]
    }

    /// Edge `i`.
    #[must_use]
    pub fn get(&self, i: usize) -> Interval {
        self.edges()[i]
    }

    /// Lower and upper corners.
    #[must_use]
    pub fn bounds(&self) -> SmallVec<[(f64, f64); MAX_DIM]> {
        self.edges().iter().map(|e| (e.inf(), e.sup())).collect()
    }

    /// Lower and upper corners of the first `n ≤ dim` edges as arrays (entries past `n` are 0;
    /// an empty edge gives `+∞, −∞`).
    #[inline(always)]
    pub(crate) fn corners_n(&self, n: usize) -> ([f64; MAX_DIM], [f64; MAX_DIM]) {
        let (mut l, mut h) = ([0.0; MAX_DIM], [0.0; MAX_DIM]);
        for i in 0..n {
            (l[i], h[i]) = (self.x[i].inf(), self.x[i].sup());
        }
        (l, h)
    }

    /// Sets `self` to `x` with edges `0..n` set to `[l_i, h_i]` but edge `k` to `[a, b]`
    /// (`k ≥ n`: no such edge), writing every field in place: a box built edge by edge and then
    /// copied would stall the copy's wide loads on the narrow stores just made.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assign_corners_edge(
        &mut self,
        x: &IntervalBox,
        n: usize,
        l: &[f64; MAX_DIM],
        h: &[f64; MAX_DIM],
        k: usize,
        a: f64,
        b: f64,
    ) {
        self.n = x.n;
        for i in 0..MAX_DIM {
            self.x[i] = if i >= n {
                x.x[i]
            } else if i == k {
                iv(a, b)
            } else {
                iv(l[i], h[i])
            };
        }
    }

    /// [`Self::assign_corners_edge`] without the edge `k`.
    #[inline(always)]
    pub(crate) fn assign_corners(
        &mut self,
        x: &IntervalBox,
        n: usize,
        l: &[f64; MAX_DIM],
        h: &[f64; MAX_DIM],
    ) {
        self.assign_corners_edge(x, n, l, h, n, 0.0, 0.0);
    }

    /// Sets `self` to the box of dimension `n` (`1..=MAX_DIM`) with edges `e(0), …, e(n−1)`,
    /// every field in place (see [`Self::assign_corners_edge`]); on an error `self` is left
    /// partly written.
    pub(crate) fn assign_edges<E>(
        &mut self,
        n: usize,
        mut e: impl FnMut(usize) -> Result<Interval, E>,
    ) -> Result<(), E> {
        self.n = n as u8;
        for i in 0..MAX_DIM {
            self.x[i] = if i < n { e(i)? } else { Interval::EMPTY };
        }
        Ok(())
    }

    /// Sets `self` to the box of dimension `n` (`1..=MAX_DIM`) whose edge `i` has the bounds
    /// of bits `w[2i]`, `w[2i + 1]`, in place; the bits must be those of a non-empty
    /// interval's `inf` and `sup` (panics otherwise).
    #[inline(always)]
    pub(crate) fn assign_bits(&mut self, n: usize, w: &[u64]) {
        self.n = n as u8;
        for i in 0..MAX_DIM {
            self.x[i] = if i < n {
                iv(f64::from_bits(w[2 * i]), f64::from_bits(w[2 * i + 1]))
            } else {
                Interval::EMPTY
            };
        }
    }

    /// True when some edge is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.edges().iter().any(|e| e.is_empty())
    }

    /// Largest edge width (rounded up); 0 for an empty box.
    #[must_use]
    pub fn max_width(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        self.edges().iter().map(|&e| width(e)).fold(0.0, f64::max)
    }

    /// Index of the largest edge (the first one on ties).
    #[must_use]
    pub fn largest_edge(&self) -> usize {
        let mut best = 0;
        for i in 1..self.dim() {
            if width(self.x[i]) > width(self.x[best]) {
                best = i;
            }
        }
        best
    }

    /// Midpoint (f64, for heuristics and plotting).
    #[must_use]
    pub fn midpoint(&self) -> SmallVec<[f64; MAX_DIM]> {
        self.edges().iter().map(|e| e.mid()).collect()
    }

    /// Splits edge `i` at its midpoint; the halves share the cut plane.
    #[must_use]
    pub fn bisect_at(&self, i: usize) -> (Self, Self) {
        let e = self.x[i];
        let m = e.mid();
        let (mut a, mut b) = (*self, *self);
        a.x[i] = iv(e.inf(), m);
        b.x[i] = iv(m, e.sup());
        (a, b)
    }

    /// Splits the largest edge at its midpoint (the paper's rule).
    #[must_use]
    pub fn bisect(&self) -> (Self, Self) {
        self.bisect_at(self.largest_edge())
    }

    /// Enclosure of the volume (product of exact edge widths, rounded outward).
    #[must_use]
    pub fn volume(&self) -> Interval {
        if self.is_empty() {
            return point(0.0);
        }
        self.edges()
            .iter()
            .fold(point(1.0), |v, e| v * (point(e.sup()) - point(e.inf())))
    }

    /// Does the box contain the point?
    #[must_use]
    pub fn contains_point(&self, p: &[f64]) -> bool {
        p.len() == self.dim() && self.edges().iter().zip(p).all(|(e, &v)| e.contains(v))
    }

    /// `self ⊆ other`.
    #[must_use]
    pub fn subset(&self, other: &Self) -> bool {
        self.dim() == other.dim()
            && self
                .edges()
                .iter()
                .zip(other.edges())
                .all(|(a, b)| a.subset(*b))
    }

    /// Do the two (closed) boxes meet?
    #[must_use]
    pub fn intersects(&self, other: &Self) -> bool {
        !self.intersection(other).is_empty()
    }

    /// `self ∩ other`.
    #[must_use]
    pub fn intersection(&self, other: &Self) -> Self {
        let mut r = *self;
        for (a, b) in r.edges_mut().iter_mut().zip(other.edges()) {
            *a = a.intersection(*b);
        }
        r
    }

    /// Smallest box containing both.
    #[must_use]
    pub fn hull(&self, other: &Self) -> Self {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        let mut r = *self;
        for (a, b) in r.edges_mut().iter_mut().zip(other.edges()) {
            *a = a.convex_hull(*b);
        }
        r
    }

    /// Closed pieces covering `self \ other` (at most `2·dim`); their interiors avoid `other`.
    #[must_use]
    pub fn difference(&self, other: &Self) -> SmallVec<[Self; 4]> {
        let mut out = SmallVec::new();
        self.difference_each(other, |p| out.push(p));
        out
    }

    /// [`IntervalBox::difference`], handing each piece to `f` in the same order.
    pub fn difference_each(&self, other: &Self, mut f: impl FnMut(Self)) {
        let o = self.intersection(other);
        if o.is_empty() {
            if !self.is_empty() {
                f(*self);
            }
            return;
        }
        let mut rest = *self;
        for i in 0..self.dim() {
            let (a, b) = (rest.x[i], o.x[i]);
            if a.inf() < b.inf() {
                let mut p = rest;
                p.x[i] = iv(a.inf(), b.inf());
                f(p);
            }
            if b.sup() < a.sup() {
                let mut p = rest;
                p.x[i] = iv(b.sup(), a.sup());
                f(p);
            }
            rest.x[i] = b;
        }
    }
}

impl std::fmt::Display for IntervalBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self
            .edges()
            .iter()
            .map(|e| {
                if e.is_empty() {
                    "∅".into()
                } else {
                    format!("[{}, {}]", e.inf(), e.sup())
                }
            })
            .collect();
        write!(f, "{}", parts.join(" × "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn b3(v: [(f64, f64); 3]) -> IntervalBox {
        IntervalBox::from_bounds(&v).unwrap()
    }

    #[test]
    fn basics() {
        let b = b3([(0.0, 2.0), (0.0, 4.0), (1.0, 2.0)]);
        assert_eq!(b.largest_edge(), 1);
        assert_eq!(b.max_width(), 4.0);
        assert!(b.volume().contains(8.0));
        let (l, r) = b.bisect();
        assert_eq!(l.get(1), iv(0.0, 2.0));
        assert_eq!(r.get(1), iv(2.0, 4.0));
        assert!(b.contains_point(&[1.0, 3.0, 1.5]));
        assert!(!b.contains_point(&[1.0, 3.0, 2.5]));
        assert!(IntervalBox::from_bounds(&[(1.0, 0.0)]).is_err());
        assert!(IntervalBox::from_bounds(&[(f64::NAN, 0.0)]).is_err());
        assert!(IntervalBox::from_bounds(&[]).is_err());
        assert!(IntervalBox::from_bounds(&[(0.0, 1.0); 7]).is_err());
    }

    proptest! {
        #[test]
        fn difference_covers_and_avoids(
            a in prop::array::uniform3((-5.0f64..0.0, 0.0f64..5.0)),
            c in prop::array::uniform3((-6.0f64..6.0, 0.0f64..4.0)),
            p in prop::array::uniform3(-6.0f64..6.0),
        ) {
            let a = b3(a);
            let o = b3([(c[0].0, c[0].0 + c[0].1), (c[1].0, c[1].0 + c[1].1), (c[2].0, c[2].0 + c[2].1)]);
            let pieces = a.difference(&o);
            let vol: f64 = pieces.iter().map(|q| q.volume().mid()).sum::<f64>()
                + a.intersection(&o).volume().mid();
            prop_assert!((vol - a.volume().mid()).abs() < 1e-9 * (1.0 + vol));
            let in_pieces = pieces.iter().any(|q| q.contains_point(&p));
            if a.contains_point(&p) && !o.contains_point(&p) {
                prop_assert!(in_pieces);
            }
        }
    }
}
