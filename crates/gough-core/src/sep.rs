//! Tests, contractors and separators, with intersection combinators.
//!
//! For a set S and a box `[x]`:
//! - a [`Test`] returns Inner when `[x] ⊆ S`, Outer when `[x] ∩ S = ∅`, else Boundary;
//! - a [`Contractor`] for S replaces `[x]` by `C([x]) ⊆ [x]` with `[x] ∩ S ⊆ C([x])`;
//! - a [`Separator`] returns `([x_in], [x_out])` with `[x] \ [x_in] ⊆ S` and
//!   `([x] \ [x_out]) ∩ S = ∅` (IBEX/Codac convention).

use crate::fast::Fi;
use crate::ibox::IntervalBox;
use crate::interval::{add_rev, sqr_rev};
use inari::Interval;

/// Verdict of a [`Test`] on a box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// `[x] ⊆ S`.
    Inner,
    /// `[x] ∩ S = ∅`.
    Outer,
    /// Undecided.
    Boundary,
}

/// An inclusion test for a set S.
pub trait Test: Sync {
    /// Classifies the box; `Inner`/`Outer` must be proved.
    fn test(&self, x: &IntervalBox) -> Verdict;
}

/// An outer contractor for a set S: never removes a point of S.
pub trait Contractor: Sync {
    /// Contracts `x` in place (to the empty box when `x ∩ S = ∅` is proved).
    fn contract(&self, x: &mut IntervalBox);
}

/// A separator for a set S.
pub trait Separator: Sync {
    /// Returns `(x_in, x_out)` with `x \ x_in ⊆ S` and `(x \ x_out) ∩ S = ∅`.
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox);
}

impl<T: Test + ?Sized> Test for &T {
    fn test(&self, x: &IntervalBox) -> Verdict {
        (**self).test(x)
    }
}
impl<T: Test + ?Sized> Test for Box<T> {
    fn test(&self, x: &IntervalBox) -> Verdict {
        (**self).test(x)
    }
}
impl<C: Contractor + ?Sized> Contractor for &C {
    fn contract(&self, x: &mut IntervalBox) {
        (**self).contract(x);
    }
}
impl<C: Contractor + ?Sized> Contractor for Box<C> {
    fn contract(&self, x: &mut IntervalBox) {
        (**self).contract(x);
    }
}
impl<S: Separator + ?Sized> Separator for &S {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        (**self).separate(x)
    }
}
impl<S: Separator + ?Sized> Separator for Box<S> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        (**self).separate(x)
    }
}

/// Test of `S₁ ∩ … ∩ Sₖ`.
pub struct TestInter<T>(pub Vec<T>);

impl<T: Test> Test for TestInter<T> {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let mut all_inner = true;
        for t in &self.0 {
            match t.test(x) {
                Verdict::Outer => return Verdict::Outer,
                Verdict::Boundary => all_inner = false,
                Verdict::Inner => {}
            }
        }
        if all_inner {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

/// Contractor of `S₁ ∩ … ∩ Sₖ` (one pass, in order).
pub struct CtcInter<C>(pub Vec<C>);

impl<C: Contractor> Contractor for CtcInter<C> {
    fn contract(&self, x: &mut IntervalBox) {
        for c in &self.0 {
            if x.is_empty() {
                return;
            }
            c.contract(x);
        }
    }
}

/// Separator of `S₁ ∩ … ∩ Sₖ`: `x_in = ⋃ x_in,i` (hull), `x_out = ⋂ x_out,i`.
pub struct SepInter<S>(pub Vec<S>);

impl<S: Separator> Separator for SepInter<S> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let mut xin = IntervalBox::empty(x.dim());
        let mut xout = *x;
        for s in &self.0 {
            let (i, o) = s.separate(x);
            if o.is_empty() {
                // x ∩ Sᵢ = ∅, so x ∩ S = ∅.
                return (*x, o);
            }
            xin = xin.hull(&i);
            xout = xout.intersection(&o);
        }
        (xin, xout)
    }
}

/// Separator built from a test (the paper's plain classification).
pub struct SepFromTest<T>(pub T);

impl<T: Test> Separator for SepFromTest<T> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        match self.0.test(x) {
            Verdict::Inner => (IntervalBox::empty(x.dim()), *x),
            Verdict::Outer => (*x, IntervalBox::empty(x.dim())),
            Verdict::Boundary => (*x, *x),
        }
    }
}

/// Separator of `S₁ ∩ T`: the separator `sep` of `S₁`, then the test of `T` on the part of
/// `[x]` that may still meet `S₁` (`y` = the outer box of `sep`). `T` Outer on `y` ⇒
/// `[x] ∩ S₁ ∩ T ⊆ y ∩ T = ∅`; `T` Inner on `y` ⇒ `[x] \ x_in ⊆ S₁ ∩ [x] ⊆ y ⊆ T`; undecided ⇒
/// `(hull(x_in, y), y)` (`[x] \ y` misses `S₁`, so `[x] \ hull(x_in, y) = ∅`).
pub struct SepThenTest<S, T>(pub S, pub T);

impl<S: Separator, T: Test> Separator for SepThenTest<S, T> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let (xin, y) = self.0.separate(x);
        if y.is_empty() {
            return (xin, y);
        }
        match self.1.test(&y) {
            Verdict::Inner => (xin, y),
            Verdict::Outer => (*x, IntervalBox::empty(x.dim())),
            Verdict::Boundary => (xin.hull(&y), y),
        }
    }
}

/// Separator from an outer contractor of S (`ctc_out`) and one of its complement (`ctc_in`).
pub struct SepFromCtc<A, B> {
    /// Contractor for the complement of S (its removals are inside S).
    pub ctc_in: A,
    /// Contractor for S (its removals are outside S).
    pub ctc_out: B,
}

impl<A: Contractor, B: Contractor> Separator for SepFromCtc<A, B> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let (mut xin, mut xout) = (*x, *x);
        self.ctc_in.contract(&mut xin);
        self.ctc_out.contract(&mut xout);
        (xin, xout)
    }
}

/// Forward–backward contractor for `Σ_k (x_{d_k} − c_k)² ∈ Y₁ ∪ Y₂`
/// (a ball, a spherical shell, or their complements), over the chosen coordinates `d_k`.
#[derive(Clone, Debug)]
pub struct CtcSqDist {
    /// Coordinates of the box used.
    pub dims: Vec<usize>,
    /// Centre enclosure.
    pub center: Vec<Interval>,
    /// Allowed ranges of the squared distance (their union).
    pub ranges: Vec<Interval>,
}

impl Contractor for CtcSqDist {
    fn contract(&self, x: &mut IntervalBox) {
        if x.is_empty() {
            return;
        }
        let n = self.dims.len();
        let mut u = [Interval::EMPTY; crate::MAX_DIM];
        let mut s = [Interval::EMPTY; crate::MAX_DIM];
        let mut total = crate::point(0.0);
        for k in 0..n {
            u[k] = x.get(self.dims[k]) - self.center[k];
            s[k] = u[k].sqr();
            total += s[k];
        }
        // Forward pass decides most boxes: wholly inside one range, or outside all.
        if self.ranges.iter().any(|y| total.subset(*y)) {
            return;
        }
        let mut acc = IntervalBox::empty(x.dim());
        for &y in &self.ranges {
            let t = total.intersection(y);
            if t.is_empty() {
                continue;
            }
            // Backward pass: s_k ∈ t − Σ_{j≠k} s_j, u_k ∈ sqr⁻¹(s_k), x_k ∈ u_k + c_k.
            let mut b = *x;
            for k in 0..n {
                let mut others = crate::point(0.0);
                for (j, sj) in s.iter().enumerate().take(n) {
                    if j != k {
                        others += *sj;
                    }
                }
                let uk = sqr_rev(add_rev(t, s[k], others), u[k]);
                let e = b.get(self.dims[k]).intersection(uk + self.center[k]);
                b.edges_mut()[self.dims[k]] = e;
                if e.is_empty() {
                    break;
                }
            }
            if !b.is_empty() {
                acc = acc.hull(&b);
            }
        }
        *x = acc;
    }
}

/// Separator for the shell `{ x : Σ_k (x_{d_k} − c_k)² ∈ [r₀², r₁²] }` in three coordinates:
/// one forward pass, then backward passes for the shell (x_out) and its complement (x_in).
#[derive(Clone, Debug)]
pub struct SepShell {
    /// Coordinates of the box used.
    pub dims: [usize; 3],
    /// Centre enclosure.
    pub center: [Interval; 3],
    /// An interval containing `[r₀², r₁²]` (used to prove points outside).
    pub outer: Interval,
    /// An interval contained in `[r₀², r₁²]` (used to prove points inside).
    pub inner: Interval,
}

/// `([r₀², r₁²]` enlarged, `[r₀², r₁²]` shrunk`)` by outward/inward rounding, for `0 ≤ r₀ ≤ r₁`.
#[must_use]
pub fn sq_ranges(r0: f64, r1: f64) -> (Interval, Interval) {
    let (a, b) = (crate::point(r0).sqr(), crate::point(r1).sqr());
    let inner = if a.sup() <= b.inf() {
        crate::iv(a.sup(), b.inf())
    } else {
        Interval::EMPTY
    };
    (crate::iv(a.inf(), b.sup()), inner)
}

impl SepShell {
    /// The shell `r₀ ≤ |x − c| ≤ r₁` over coordinates `dims`.
    #[must_use]
    pub fn new(dims: [usize; 3], center: [Interval; 3], r0: f64, r1: f64) -> Self {
        let (outer, inner) = sq_ranges(r0, r1);
        Self {
            dims,
            center,
            outer,
            inner,
        }
    }

    fn backward(&self, x: &IntervalBox, u: &[Fi; 3], s: &[Fi; 3], t: Fi) -> IntervalBox {
        let mut b = *x;
        for k in 0..3 {
            let others = s[(k + 1) % 3].add(s[(k + 2) % 3]);
            let sk = t.sub(others).meet(s[k]);
            let uk = sk.sqr_rev(u[k]);
            let ck = Fi::from(self.center[k]);
            let e = Fi::from(b.get(self.dims[k])).meet(uk.add(ck));
            b.edges_mut()[self.dims[k]] = e.to();
            if e.is_empty() {
                return IntervalBox::empty(x.dim());
            }
        }
        b
    }
}

impl Separator for SepShell {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let empty = IntervalBox::empty(x.dim());
        if x.is_empty() {
            return (empty, empty);
        }
        let mut u = [Fi::EMPTY; 3];
        let mut s = [Fi::EMPTY; 3];
        for k in 0..3 {
            u[k] = Fi::from(x.get(self.dims[k])).sub(Fi::from(self.center[k]));
            s[k] = u[k].sqr();
        }
        let total = s[0].add(s[1]).add(s[2]);
        let (y, yi) = (Fi::from(self.outer), Fi::from(self.inner));
        if !yi.is_empty() && total.subset(yi) {
            return (empty, *x);
        }
        let t_out = total.meet(y);
        if t_out.is_empty() {
            return (*x, empty);
        }
        let xout = self.backward(x, &u, &s, t_out);
        // Complement of the inner range: everything not proved inside.
        let (lo, hi) = if yi.is_empty() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (yi.lo, yi.hi)
        };
        let below = total.meet(Fi { lo: 0.0, hi: lo });
        let above = total.meet(Fi {
            lo: hi,
            hi: f64::INFINITY,
        });
        let mut xin = empty;
        if !below.is_empty() {
            xin = xin.hull(&self.backward(x, &u, &s, below));
        }
        if !above.is_empty() {
            xin = xin.hull(&self.backward(x, &u, &s, above));
        }
        (xin, xout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interval::{iv, point};
    use proptest::prelude::*;

    fn shell(c: [f64; 3], r0: f64, r1: f64) -> CtcSqDist {
        CtcSqDist {
            dims: vec![0, 1, 2],
            center: c.iter().map(|&v| point(v)).collect(),
            ranges: vec![point(r0).sqr().convex_hull(point(r1).sqr())],
        }
    }

    #[test]
    fn ball_contracts_to_its_bounding_box() {
        let c = shell([1.0, 2.0, 3.0], 0.0, 1.0);
        let mut b = IntervalBox::from_bounds(&[(-10.0, 10.0); 3]).unwrap();
        c.contract(&mut b);
        assert_eq!(b.get(0), iv(0.0, 2.0));
        assert_eq!(b.get(2), iv(2.0, 4.0));
    }

    proptest! {
        /// A contractor never removes a point of its set.
        #[test]
        fn shell_contractor_keeps_points(
            c in prop::array::uniform3(-5.0f64..5.0),
            r0 in 0.0f64..3.0, dr in 0.0f64..3.0,
            lo in prop::array::uniform3(-8.0f64..8.0), w in prop::array::uniform3(0.0f64..6.0),
            t in prop::array::uniform3(0.0f64..1.0),
        ) {
            let ctc = shell(c, r0, r0 + dr);
            let bnd: Vec<(f64, f64)> = (0..3).map(|k| (lo[k], lo[k] + w[k])).collect();
            let b = IntervalBox::from_bounds(&bnd).unwrap();
            let p: Vec<f64> = (0..3).map(|k| lo[k] + t[k] * w[k]).collect();
            let d2: f64 = (0..3).map(|k| (p[k] - c[k]).powi(2)).sum();
            let mut x = b;
            ctc.contract(&mut x);
            // Points strictly inside the shell (with margin for the f64 distance) must stay.
            if d2 > (r0 * r0) * (1.0 + 1e-12) + 1e-12 && d2 < ((r0 + dr).powi(2)) * (1.0 - 1e-12) - 1e-12 {
                prop_assert!(x.contains_point(&p), "{} lost {:?}", x, p);
            }
            prop_assert!(x.is_empty() || x.subset(&b));
        }
    }
}
