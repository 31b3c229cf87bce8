//! Witnesses: boxes proved to hold a point of a set Z, giving rigorous upper bounds of
//! `dist(c, Z)`, and two ways of proving such boxes for a continuous function.

use super::dist::{dist_range, far_sq, screened_min};
use super::grid::BoxGrid;
use crate::ibox::{IntervalBox, MAX_DIM};
use inari::Interval;
use smallvec::SmallVec;

/// Growth factor of the half-length tried by [`zero_on_segment`].
pub const SEGMENT_GROWTH: f64 = 8.0;

#[derive(Clone, Debug)]
enum Store {
    All(Vec<IntervalBox>),
    Near { grid: BoxGrid, reach: f64 },
}

/// Boxes each holding at least one point of Z. A disc or ball centred in `c` that contains a
/// witness box meets Z, so `max_{q ∈ w} |c − q|` bounds `dist(c, Z)` from above.
#[derive(Clone, Debug)]
pub struct Witnesses {
    store: Store,
    scratch: Vec<usize>,
}

impl Witnesses {
    /// Bounds consult every witness.
    #[must_use]
    pub fn all() -> Self {
        Self {
            store: Store::All(Vec::new()),
            scratch: Vec::new(),
        }
    }

    /// Bounds consult only the witnesses within `reach` of the centres, found through a grid of
    /// cell `cell` (a bound is `+∞` when none is there, or the query is too wide).
    #[must_use]
    pub fn near(cell: f64, reach: f64) -> Self {
        Self {
            store: Store::Near {
                grid: BoxGrid::new(cell),
                reach,
            },
            scratch: Vec::new(),
        }
    }

    /// Adds a box proved to hold a point of Z.
    pub fn insert(&mut self, w: IntervalBox) {
        match &mut self.store {
            Store::All(v) => v.push(w),
            Store::Near { grid, .. } => {
                grid.insert(w);
            }
        }
    }

    /// The witnesses, in insertion order.
    #[must_use]
    pub fn boxes(&self) -> &[IntervalBox] {
        match &self.store {
            Store::All(v) => v,
            Store::Near { grid, .. } => grid.items(),
        }
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.boxes().len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.boxes().is_empty()
    }

    /// A proved upper bound of `dist(c, Z)` valid for every `c ∈ centres`: the smallest
    /// `sup dist_range(centres, w)` over the witnesses consulted, screened in f64 first
    /// (`+∞` when none is consulted).
    pub fn upper(&mut self, centres: &IntervalBox) -> f64 {
        let mut scratch = std::mem::take(&mut self.scratch);
        let u = self.upper_with(centres, &mut scratch);
        self.scratch = scratch;
        u
    }

    /// [`Witnesses::upper`] with the caller's scratch space (for a shared, read-only store).
    #[must_use]
    pub fn upper_with(&self, centres: &IntervalBox, scratch: &mut Vec<usize>) -> f64 {
        let key = |w: &IntervalBox| far_sq(centres, w);
        let exact = |w: &IntervalBox| dist_range(centres, w).sup();
        match &self.store {
            Store::All(v) => screened_min(v.iter(), key, exact),
            Store::Near { grid, reach } => {
                if !grid.near(centres, *reach, scratch) {
                    return f64::INFINITY;
                }
                let items = grid.items();
                screened_min(scratch.iter().map(|&i| &items[i]), key, exact)
            }
        }
    }

    /// An empty store consulted as this one is (all witnesses, or those within the same reach
    /// through a grid of the same cell).
    #[must_use]
    pub fn empty_like(&self) -> Self {
        Self {
            store: match &self.store {
                Store::All(_) => Store::All(Vec::new()),
                Store::Near { grid, reach } => Store::Near {
                    grid: BoxGrid::new(grid.cell()),
                    reach: *reach,
                },
            },
            scratch: Vec::new(),
        }
    }
}

/// Witnesses a proof reads and adds to: [`Witnesses`], or [`Layered`] over a shared store.
pub trait WitnessSet {
    /// Adds a box proved to hold a point of Z.
    fn insert(&mut self, w: IntervalBox);
    /// A proved upper bound of `dist(c, Z)` valid for every `c ∈ centres` (`+∞` when none is
    /// known).
    fn upper(&mut self, centres: &IntervalBox) -> f64;
}

impl WitnessSet for Witnesses {
    fn insert(&mut self, w: IntervalBox) {
        Witnesses::insert(self, w);
    }
    fn upper(&mut self, centres: &IntervalBox) -> f64 {
        Witnesses::upper(self, centres)
    }
}

/// A shared, read-only store of witnesses with the boxes one evaluation adds on top (kept
/// apart, to be added to the store later in a fixed order). Its bound is the smaller of the
/// two stores' bounds.
#[derive(Debug)]
pub struct Layered<'a> {
    base: &'a Witnesses,
    added: Witnesses,
    scratch: Vec<usize>,
}

impl<'a> Layered<'a> {
    /// Nothing added yet over `base`.
    #[must_use]
    pub fn new(base: &'a Witnesses) -> Self {
        Self {
            base,
            added: base.empty_like(),
            scratch: Vec::new(),
        }
    }

    /// The boxes added, in order.
    #[must_use]
    pub fn into_added(self) -> Vec<IntervalBox> {
        self.added.boxes().to_vec()
    }
}

impl WitnessSet for Layered<'_> {
    fn insert(&mut self, w: IntervalBox) {
        self.added.insert(w);
    }
    fn upper(&mut self, centres: &IntervalBox) -> f64 {
        let u = self.base.upper_with(centres, &mut self.scratch);
        if self.added.is_empty() {
            u
        } else {
            u.min(self.added.upper(centres))
        }
    }
}

impl Extend<IntervalBox> for Layered<'_> {
    fn extend<I: IntoIterator<Item = IntervalBox>>(&mut self, iter: I) {
        for w in iter {
            self.added.insert(w);
        }
    }
}

impl Extend<IntervalBox> for Witnesses {
    fn extend<I: IntoIterator<Item = IntervalBox>>(&mut self, iter: I) {
        for w in iter {
            self.insert(w);
        }
    }
}

/// A box proved to hold a zero of a continuous `f`: the bounding box of the first segment
/// `[q − δn, q + δn]` (δ = `from`, `from`·[`SEGMENT_GROWTH`], … while δ < `to`) whose ends have
/// opposite certified signs of `f`.
pub fn zero_on_segment(
    q: &[f64],
    n: &[f64],
    from: f64,
    to: f64,
    mut f: impl FnMut(&[f64]) -> Interval,
) -> Option<IntervalBox> {
    let mut delta = from;
    while delta < to {
        let a: SmallVec<[f64; MAX_DIM]> = q.iter().zip(n).map(|(q, n)| q - delta * n).collect();
        let b: SmallVec<[f64; MAX_DIM]> = q.iter().zip(n).map(|(q, n)| q + delta * n).collect();
        let (fa, fb) = (f(&a), f(&b));
        if (fa.sup() < 0.0 && fb.inf() > 0.0) || (fa.inf() > 0.0 && fb.sup() < 0.0) {
            let bx: SmallVec<[(f64, f64); MAX_DIM]> = a
                .iter()
                .zip(&b)
                .map(|(a, b)| (a.min(*b), a.max(*b)))
                .collect();
            return IntervalBox::from_bounds(&bx).ok();
        }
        delta *= SEGMENT_GROWTH;
    }
    None
}

/// Whether `f` has opposite certified signs at two corners of `b` (then, `f` being continuous,
/// `b` holds a zero of `f`).
pub fn corner_sign_change(b: &IntervalBox, mut f: impl FnMut(&[f64]) -> Interval) -> bool {
    let e = b.edges();
    let (mut pos, mut neg) = (false, false);
    let mut p = [0.0; MAX_DIM];
    for m in 0..1u32 << e.len() {
        for (k, x) in e.iter().enumerate() {
            p[k] = if m & (1 << k) == 0 { x.inf() } else { x.sup() };
        }
        let v = f(&p[..e.len()]);
        pos |= v.inf() > 0.0;
        neg |= v.sup() < 0.0;
        if pos && neg {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(c: [f64; 2], h: f64) -> IntervalBox {
        IntervalBox::from_bounds(&[(c[0] - h, c[0] + h), (c[1] - h, c[1] + h)]).unwrap()
    }

    /// A layer bounds as the store holding both sets of witnesses, leaves the shared store
    /// alone and hands its own boxes back in order.
    #[test]
    fn a_layer_bounds_as_the_union() {
        for mut base in [Witnesses::all(), Witnesses::near(0.5, 10.0)] {
            base.insert(cube([3.0, 0.0], 0.1));
            let c = cube([0.0, 0.0], 0.0);
            let (a, b) = (cube([0.0, 2.0], 0.1), cube([1.0, 0.0], 0.1));
            let mut union = base.clone();
            union.extend([a, b]);
            let mut layer = Layered::new(&base);
            assert_eq!(
                WitnessSet::upper(&mut layer, &c),
                base.upper_with(&c, &mut Vec::new())
            );
            layer.extend([a, b]);
            assert_eq!(WitnessSet::upper(&mut layer, &c), union.upper(&c));
            assert!(WitnessSet::upper(&mut layer, &c) < 1.2);
            assert_eq!(layer.into_added(), vec![a, b]);
            assert_eq!(base.len(), 1);
            assert_eq!(base.empty_like().len(), 0);
        }
    }
}
