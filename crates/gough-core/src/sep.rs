//! Tests, contractors and separators, with intersection combinators.
//!
//! For a set S and a box `[x]`:
//! - a [`Test`] returns Inner when `[x] ⊆ S`, Outer when `[x] ∩ S = ∅`, else Boundary;
//! - a [`Contractor`] for S replaces `[x]` by `C([x]) ⊆ [x]` with `[x] ∩ S ⊆ C([x])`;
//! - a [`Separator`] returns `([x_in], [x_out])` with `[x] \ [x_in] ⊆ S` and
//!   `([x] \ [x_out]) ∩ S = ∅` (IBEX/Codac convention).

use crate::fast::{Fi, Fn2};
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
use crate::fast::{Flag, Fn2x4, Lanes4};
use crate::ibox::{Corners, IntervalBox};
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

    /// [`Separator::separate`] on a box `[x]` inside a box where the constraints flagged in
    /// `known` were proved to hold at every point (bit `i`: constraint `i`, numbered by the
    /// separator; see [`KNOWN_TEST`]): a separation of `[x]` with the same promise, which may
    /// skip those constraints (and so be sharper than `separate`'s). Sets the bits of the
    /// constraints it proves on all of `[x]` (they then hold on every sub-box of `[x]`).
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        let _ = known;
        self.separate(x)
    }

    /// [`Separator::separate_known`] with `x` also given by its corners `xc`, and `x_in`,
    /// `x_out` returned as corners (the paver's form; the default converts).
    fn separate_corners(
        &self,
        x: &IntervalBox,
        xc: &Corners,
        known: &mut u32,
    ) -> (Corners, Corners) {
        let _ = xc;
        let (a, b) = self.separate_known(x, known);
        (Corners::of(&a), Corners::of(&b))
    }
}

/// The bit of [`Separator::separate_known`] that [`SepThenTest`] uses for its test (the
/// separators it wraps use the lower bits).
pub const KNOWN_TEST: u32 = 1 << 31;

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
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        (**self).separate_known(x, known)
    }
    fn separate_corners(
        &self,
        x: &IntervalBox,
        xc: &Corners,
        known: &mut u32,
    ) -> (Corners, Corners) {
        (**self).separate_corners(x, xc, known)
    }
}
impl<S: Separator + ?Sized> Separator for Box<S> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        (**self).separate(x)
    }
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        (**self).separate_known(x, known)
    }
    fn separate_corners(
        &self,
        x: &IntervalBox,
        xc: &Corners,
        known: &mut u32,
    ) -> (Corners, Corners) {
        (**self).separate_corners(x, xc, known)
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
        self.separate_known(x, &mut 0)
    }
    /// `T` Inner on `y` holds on every sub-box of `[x]` that may meet `S₁` (they lie in `y`):
    /// [`KNOWN_TEST`] then skips the test.
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        let mut inner = *known & !KNOWN_TEST;
        let (xin, y) = self.0.separate_known(x, &mut inner);
        *known = (*known & KNOWN_TEST) | (inner & !KNOWN_TEST);
        if y.is_empty() {
            return (xin, y);
        }
        if *known & KNOWN_TEST != 0 {
            return (xin, y);
        }
        match self.1.test(&y) {
            Verdict::Inner => {
                *known |= KNOWN_TEST;
                (xin, y)
            }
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
}

impl Separator for SepShell {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let empty = IntervalBox::empty(x.dim());
        if x.is_empty() {
            return (empty, empty);
        }
        let sh = ShellFi::of(self);
        let e: [Fn2; 3] = self.dims.map(|d| Fn2::of(Fi::from(x.get(d))));
        let Some(f) = SepShells::open_forward(&sh, &e) else {
            return (empty, *x);
        };
        if f.total.meet(sh.outer).is_empty() {
            return (*x, empty);
        }
        match SepShells::backward_all(&sh, &e, &f, true) {
            (_, None) => (*x, empty),
            (xin, Some(xout)) => (
                xin.map_or(empty, |v| with_edges(x, self.dims, v)),
                with_edges(x, self.dims, xout),
            ),
        }
    }
}

/// `x` with the edges `dims` replaced by `v`.
fn with_edges(x: &IntervalBox, dims: [usize; 3], v: [Fn2; 3]) -> IntervalBox {
    let mut b = *x;
    for k in 0..3 {
        b.edges_mut()[dims[k]] = v[k].fi().to();
    }
    b
}

/// Separator of the intersection of shells over the same three coordinates: the result of
/// `SepInter` of the [`SepShell`]s, bit for bit, computed on the three edges without building
/// a box per shell.
#[derive(Clone, Debug)]
pub struct SepShells {
    dims: [usize; 3],
    shells: Vec<ShellFi>,
}

#[derive(Clone, Copy, Debug)]
struct ShellFi {
    c: [Fn2; 3],
    /// `c` on axis lanes (lane 3 repeats z).
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    c4: Lanes4,
    outer: Fn2,
    inner: Fn2,
}

impl ShellFi {
    fn of(s: &SepShell) -> Self {
        let c = s.center.map(|c| Fn2::of(Fi::from(c)));
        Self {
            c,
            #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
            c4: Lanes4::of([c[0], c[1], c[2], c[2]]),
            outer: Fn2::of(Fi::from(s.outer)),
            inner: Fn2::of(Fi::from(s.inner)),
        }
    }
}

/// Three edges of a box; `None` is the empty box.
type Edges3 = Option<[Fn2; 3]>;

impl SepShells {
    /// The intersection of `shells`; `None` when they do not all use the same coordinates
    /// (or there are none).
    #[must_use]
    pub fn new(shells: &[SepShell]) -> Option<Self> {
        let dims = shells.first()?.dims;
        if shells.iter().any(|s| s.dims != dims) {
            return None;
        }
        let shells = shells.iter().map(ShellFi::of).collect();
        Some(Self { dims, shells })
    }

    /// Backward pass of one shell for `Σ s ∈ t` on the edges `e` (`None`: empty); `o[k]`
    /// encloses the sum of the two other squares, `s[k+1] + s[k+2]`.
    #[inline(always)]
    fn backward(
        sh: &ShellFi,
        e: &[Fn2; 3],
        u: &[Fn2; 3],
        s: &[Fn2; 3],
        o: &[Fn2; 3],
        t: Fn2,
    ) -> Edges3 {
        let mut b = *e;
        for k in 0..3 {
            let sk = t.sub(o[k]).meet(s[k]);
            let uk = sk.sqr_rev(u[k]);
            let v = e[k].meet(uk.add(sh.c[k]));
            if v.is_empty() {
                return None;
            }
            b[k] = v;
        }
        Some(b)
    }

    /// Forward pass of one shell on the edges `e`: `u = e − c`, `s = u²`, `Σ s`.
    #[inline(always)]
    fn forward(sh: &ShellFi, e: &[Fn2; 3]) -> Fwd {
        let u = [e[0].sub(sh.c[0]), e[1].sub(sh.c[1]), e[2].sub(sh.c[2])];
        let s = [u[0].sqr(), u[1].sqr(), u[2].sqr()];
        let total = s[0].add(s[1]).add(s[2]);
        Fwd { u, s, total }
    }

    /// Backward passes of one shell (not proved inner, `Σ s` meeting the outer range):
    /// `(x_in, x_out)`; `x_out = None` ends the intersection. Without `need_in`, `x_in` is
    /// not computed (`None`): the caller's hull already is `e`.
    #[inline(always)]
    fn backward_all(sh: &ShellFi, e: &[Fn2; 3], f: &Fwd, need_in: bool) -> (Edges3, Edges3) {
        let (u, s, total) = (&f.u, &f.s, f.total);
        let o = [s[1].add(s[2]), s[2].add(s[0]), s[0].add(s[1])];
        let o = &o;
        let xout = Self::backward(sh, e, u, s, o, total.meet(sh.outer));
        if !need_in || xout.is_none() {
            return (None, xout);
        }
        let (below, above) = Self::complement(sh, total);
        let mut xin = None;
        if !below.is_empty() {
            xin = hull3(xin, Self::backward(sh, e, u, s, o, below));
        }
        if !above.is_empty() {
            xin = hull3(xin, Self::backward(sh, e, u, s, o, above));
        }
        (xin, xout)
    }
}

impl SepShells {
    /// `Σ s` outside the inner range: its parts below and above.
    #[inline(always)]
    fn complement(sh: &ShellFi, total: Fn2) -> (Fn2, Fn2) {
        let yi = sh.inner;
        let (lo, hi) = if yi.is_empty() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (yi.lo(), yi.hi())
        };
        let below = total.meet(Fn2::of(Fi { lo: 0.0, hi: lo }));
        let above = total.meet(Fn2::of(Fi {
            lo: hi,
            hi: f64::INFINITY,
        }));
        (below, above)
    }
}

/// Forward enclosures of one shell over a box.
#[derive(Clone, Copy)]
struct Fwd {
    u: [Fn2; 3],
    s: [Fn2; 3],
    total: Fn2,
}

/// [`Fwd`] on axis lanes (lane 3 repeats z).
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[derive(Clone, Copy)]
struct Fwd4 {
    u: Fn2x4,
    s: Fn2x4,
    total: Fn2,
}

/// [`Edges3`] on axis lanes (lane 3 repeats z).
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
type Edges4 = Option<Fn2x4>;

#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[target_feature(enable = "avx2")]
#[inline]
fn hull4(a: Edges4, b: Edges4) -> Edges4 {
    match (a, b) {
        (None, b) => b,
        (a, None) => a,
        (Some(a), Some(b)) => Some(a.hull(b)),
    }
}

/// The x, y, z lanes.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[target_feature(enable = "avx2")]
#[inline]
fn edges3(v: Fn2x4) -> [Fn2; 3] {
    let l = v.lanes();
    [l[0], l[1], l[2]]
}

#[inline]
fn hull3(a: Edges3, b: Edges3) -> Edges3 {
    match (a, b) {
        (None, b) => b,
        (a, None) => a,
        (Some(a), Some(b)) => Some([a[0].hull(b[0]), a[1].hull(b[1]), a[2].hull(b[2])]),
    }
}

/// What [`SepShells`] gives on three edges `e`: the box is outside, inside, or `x_in` (`None`:
/// empty) and `x_out` on those edges.
enum ShellsOut {
    Outside,
    Inside,
    Split(Edges3, [Fn2; 3]),
}

impl SepShells {
    /// Shell `i`'s bit in `known` (none past 30: such shells are never skipped).
    #[inline(always)]
    fn bit(i: usize) -> u32 {
        if i < 31 {
            1u32 << i
        } else {
            0
        }
    }

    /// The forward pass of shell `sh` on `e`, or `None` when it proves the shell holds on all
    /// of `e` (it then contributes `(∅, e)`).
    #[inline(always)]
    fn open_forward(sh: &ShellFi, e: &[Fn2; 3]) -> Option<Fwd> {
        let v = Self::forward(sh, e);
        (!Self::holds(sh, v.total)).then_some(v)
    }

    /// `Σ s ⊆` the inner range: the shell holds on the box.
    #[inline(always)]
    fn holds(sh: &ShellFi, total: Fn2) -> bool {
        !sh.inner.is_empty() && total.subset(sh.inner)
    }

    /// The separation of the box with corners `c` (edges `dims`), skipping the shells in
    /// `known`.
    #[inline(always)]
    fn run(&self, c: &Corners, known: &mut u32) -> ShellsOut {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        if self.shells.len() <= 64 {
            // SAFETY: AVX2 is enabled for the whole build (the cfg above).
            if let Some(out) = unsafe { self.run4(c, known) } {
                return out;
            }
        }
        let e = self.dims.map(|d| {
            Fn2::of(Fi {
                lo: c.lo[d],
                hi: c.hi[d],
            })
        });
        self.run1(e, known)
    }

    /// [`SepShells::run`] one axis at a time, on the edges `e`.
    #[inline(always)]
    fn run1(&self, e: [Fn2; 3], known: &mut u32) -> ShellsOut {
        // Forward passes first: a shell missing the box decides it (`SepInter` returns
        // `([x], ∅)` for whichever shell shows it first, so the order does not matter).
        let mut undecided = false;
        for (i, sh) in self.shells.iter().enumerate() {
            if *known & Self::bit(i) != 0 {
                continue;
            }
            match Self::open_forward(sh, &e) {
                None => *known |= Self::bit(i),
                Some(v) if v.total.meet(sh.outer).is_empty() => return ShellsOut::Outside,
                Some(_) => undecided = true,
            }
        }
        if !undecided {
            return ShellsOut::Inside;
        }
        let mut xin: Edges3 = None;
        // Meets of the x_out edges; an empty edge stays empty.
        let mut xout = e;
        // x_in only grows (by hulls of subsets of e): once it is e, it stays e.
        let mut full = false;
        // The undecided shells again (their forward pass recomputed: cheaper than keeping it;
        // the shells proved inner above have their bits set, but for those past bit 30).
        for (i, sh) in self.shells.iter().enumerate() {
            if *known & Self::bit(i) != 0 {
                continue;
            }
            let Some(f) = Self::open_forward(sh, &e) else {
                continue;
            };
            let (i, o) = Self::backward_all(sh, &e, &f, !full);
            let Some(o) = o else {
                return ShellsOut::Outside;
            };
            if !full {
                xin = hull3(xin, i);
                full = xin == Some(e);
            }
            for k in 0..3 {
                xout[k] = xout[k].meet(o[k]);
            }
        }
        ShellsOut::Split(xin, xout)
    }
}

/// The passes of [`SepShells`] on axis lanes: bit for bit the one-axis passes, or a raised
/// flag (the caller then takes the one-axis passes).
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
impl SepShells {
    #[target_feature(enable = "avx2")]
    #[inline]
    fn forward4(sh: &ShellFi, e: Fn2x4, nan: &mut Flag) -> Fwd4 {
        let u = e.sub(Fn2x4::load(&sh.c4), nan);
        let s = u.sqr(nan);
        Fwd4 {
            u,
            s,
            total: Self::sum3(s),
        }
    }

    /// `Σ s` of [`SepShells::forward4`] alone (returned in registers).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn total4(sh: &ShellFi, e: Fn2x4, nan: &mut Flag) -> Fn2 {
        Self::sum3(e.sub(Fn2x4::load(&sh.c4), nan).sqr(nan))
    }

    /// `s₀ + s₁ + s₂`, in that order.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn sum3(s: Fn2x4) -> Fn2 {
        let l = s.lanes();
        l[0].add(l[1]).add(l[2])
    }

    /// [`SepShells::backward`]: `o` holds the sums of the two other squares.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn backward4(sh: &ShellFi, e: Fn2x4, f: &Fwd4, o: Fn2x4, t: Fn2, nan: &mut Flag) -> Edges4 {
        let sk = Fn2x4::splat(t).sub(o, nan).meet(f.s);
        let uk = sk.sqr_rev(f.u, nan);
        // An empty lane makes that edge empty (the one-axis pass gets there through `up`).
        if uk.empty_lanes() != 0 {
            return None;
        }
        let v = e.meet(uk.add(Fn2x4::load(&sh.c4), nan));
        (v.empty_lanes() == 0).then_some(v)
    }

    /// [`SepShells::backward_all`].
    #[target_feature(enable = "avx2")]
    #[inline]
    fn backward_all4(
        sh: &ShellFi,
        e: Fn2x4,
        f: &Fwd4,
        need_in: bool,
        nan: &mut Flag,
    ) -> (Edges4, Edges4) {
        let (a, b) = f.s.rotations();
        let o = a.add(b, nan);
        let xout = Self::backward4(sh, e, f, o, f.total.meet(sh.outer), nan);
        if !need_in || xout.is_none() {
            return (None, xout);
        }
        let (below, above) = Self::complement(sh, f.total);
        let mut xin = None;
        if !below.is_empty() {
            xin = hull4(xin, Self::backward4(sh, e, f, o, below, nan));
        }
        if !above.is_empty() {
            xin = hull4(xin, Self::backward4(sh, e, f, o, above, nan));
        }
        (xin, xout)
    }

    /// [`SepShells::run`] on axis lanes (at most 64 shells), or `None` after a NaN widening
    /// (`known` unchanged).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn run4(&self, c: &Corners, known: &mut u32) -> Option<ShellsOut> {
        // Loaded one bound at a time: `c` has just been written, and a wide load spanning
        // narrower pending stores would wait for them.
        let e4 = Fn2x4::from_corners(&c.lo, &c.hi, self.dims);
        let mut nan = Flag::new();
        let mut k = *known;
        // The shells neither proved inner nor outer.
        let mut open = 0u64;
        for (i, sh) in self.shells.iter().enumerate() {
            if k & Self::bit(i) != 0 {
                continue;
            }
            let total = Self::total4(sh, e4, &mut nan);
            if Self::holds(sh, total) {
                k |= Self::bit(i);
            } else if total.meet(sh.outer).is_empty() {
                if nan.raised() {
                    return None;
                }
                *known = k;
                return Some(ShellsOut::Outside);
            } else {
                open |= 1 << i;
            }
        }
        if nan.raised() {
            return None;
        }
        if open == 0 {
            *known = k;
            return Some(ShellsOut::Inside);
        }
        let mut xin: Edges4 = None;
        let mut xout = e4;
        let mut full = false;
        while open != 0 {
            let sh = &self.shells[open.trailing_zeros() as usize];
            open &= open - 1;
            let f = Self::forward4(sh, e4, &mut nan);
            let (i, o) = Self::backward_all4(sh, e4, &f, !full, &mut nan);
            let Some(o) = o else {
                if nan.raised() {
                    return None;
                }
                *known = k;
                return Some(ShellsOut::Outside);
            };
            if !full {
                xin = hull4(xin, i);
                full = xin.is_some_and(|x| x.same(e4));
            }
            xout = xout.meet(o);
        }
        if nan.raised() {
            return None;
        }
        *known = k;
        Some(ShellsOut::Split(xin.map(|x| edges3(x)), edges3(xout)))
    }
}

impl Separator for SepShells {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        self.separate_known(x, &mut 0)
    }
    /// Bit `i` (`i < 31`): shell `i` holds on the box. A shell proved inner contributes
    /// `(∅, [x])` to the intersection and its enclosures are inclusion-monotone, so skipping it
    /// gives what `separate` gives.
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        let empty = IntervalBox::empty(x.dim());
        if x.is_empty() {
            return (empty, empty);
        }
        match self.run(&Corners::of(x), known) {
            ShellsOut::Outside => (*x, empty),
            ShellsOut::Inside => (empty, *x),
            ShellsOut::Split(xin, xout) => {
                let build = |v| with_edges(x, self.dims, v);
                (xin.map_or(empty, build), build(xout))
            }
        }
    }
    /// [`SepShells::separate_known`] on corners: the same boxes.
    fn separate_corners(
        &self,
        x: &IntervalBox,
        xc: &Corners,
        known: &mut u32,
    ) -> (Corners, Corners) {
        let n = x.dim();
        let mut empty = *xc;
        (empty.lo[0], empty.hi[0]) = (f64::INFINITY, f64::NEG_INFINITY);
        if (0..n).any(|i| !(xc.lo[i] <= xc.hi[i])) {
            return (empty, empty);
        }
        let build = |v: [Fn2; 3]| {
            let mut c = *xc;
            for k in 0..3 {
                (c.lo[self.dims[k]], c.hi[self.dims[k]]) = (v[k].lo(), v[k].hi());
            }
            c
        };
        match self.run(xc, known) {
            ShellsOut::Outside => (*xc, empty),
            ShellsOut::Inside => (empty, *xc),
            ShellsOut::Split(xin, xout) => (xin.map_or(empty, build), build(xout)),
        }
    }
}

/// Separator (and test) for the cone `S = { x : (x − c)·v ≥ k |x − c| }` in three coordinates:
/// the points seen from the apex `c` within the angle `arccos(k / |v|)` of the axis `v` (the
/// apex itself belongs to S). `c`, `v` and `k` are given by enclosures: Inner claims hold for
/// every apex, axis and `k` in them, Outer claims for none.
///
/// With `l = x − c`, `d = l·v`, `m = |l|` (square root of `Σ l_k²`) and `[k] = [k_lo, k_hi]`,
/// one forward pass gives enclosures `[d]`, `[m]` over the box (outward rounding):
/// - Inner when `inf [d] ≥ sup([k]·[m])`, Outer when `sup [d] < inf([k]·[m])` (a point
///   of the box has `d ∈ [d]`, `m ∈ [m]` and `k m ∈ [k]·[m]`);
/// - `x_out` (kept: the points of S for some admissible c, v, k): such a point has
///   `d ≥ k m ≥ k_lo m` (`m ≥ 0`), so `d ≥ inf(k_lo [m])` and `k_lo m ≤ sup [d]`, i.e.
///   `m ≤ sup [d] / k_lo` for `k_lo > 0`, `m ≥ sup [d] / k_lo` for `k_lo < 0`;
/// - `x_in` (kept: the points outside S for some admissible c, v, k): `d < k m ≤ k_hi m`, so
///   `d ≤ sup(k_hi [m])` and `m ≥ inf [d] / k_hi` for `k_hi > 0`, `m ≤ inf [d] / k_hi` for
///   `k_hi < 0`;
///
/// then the backward pass carries the contracted `[d]` to each `l_j` (reverse sum, then
/// reverse product `l_j ∈ (d − Σ_{i≠j} l_i v_i) / v_j` when `0 ∉ [v_j]`) and the contracted
/// `[m]` through `n = m²` (reverse sum, reverse square), and `x_j ∈ l_j + c_j`. Every bound is
/// rounded outward (`Fi`), so every point kept by the exact reasoning is kept by the computed boxes:
/// `[x] \ [x_in] ⊆ S` and `([x] \ [x_out]) ∩ S = ∅`.
#[derive(Clone, Debug)]
pub struct SepCone {
    dims: [usize; 3],
    center: [Fi; 3],
    axis: [Fi; 3],
    /// `0 ∉ [v_j]`: the reverse product through `v_j` is defined.
    axis_nonzero: [bool; 3],
    /// `[v_j]` is a point (the product `l_j v_j` is then two scalar products).
    axis_point: [bool; 3],
    k: Fi,
}

/// Forward enclosures of [`SepCone`] over a box.
struct ConeFwd {
    l: [Fi; 3],
    /// `l_j v_j`.
    t: [Fi; 3],
    /// `l_j²`.
    s: [Fi; 3],
    d: Fi,
    n: Fi,
    m: Fi,
}

impl SepCone {
    /// The cone with apex in `center`, axis in `axis` and `k ∈ k` over coordinates `dims`
    /// (for an angle limit α: `k ⊇ cos α · |v|`). Panics on an empty `k`.
    #[must_use]
    pub fn new(dims: [usize; 3], center: [Interval; 3], axis: [Interval; 3], k: Interval) -> Self {
        assert!(!k.is_empty(), "SepCone: empty k");
        let axis = axis.map(Fi::from);
        Self {
            dims,
            center: center.map(Fi::from),
            axis_nonzero: axis.map(|v| v.lo > 0.0 || v.hi < 0.0),
            axis_point: axis.map(|v| v.lo == v.hi),
            axis,
            k: Fi::from(k),
        }
    }

    #[inline]
    fn forward(&self, x: &IntervalBox) -> ConeFwd {
        let l: [Fi; 3] = std::array::from_fn(|j| Fi::from(x.get(self.dims[j])).sub(self.center[j]));
        let t: [Fi; 3] = std::array::from_fn(|j| {
            if self.axis_point[j] {
                l[j].scale(self.axis[j].lo)
            } else {
                l[j].mul(self.axis[j])
            }
        });
        let s: [Fi; 3] = std::array::from_fn(|j| l[j].sqr());
        let d = t[0].add(t[1]).add(t[2]);
        let n = s[0].add(s[1]).add(s[2]);
        ConeFwd {
            l,
            t,
            s,
            d,
            n,
            m: n.sqrt(),
        }
    }

    #[inline]
    fn verdict(&self, f: &ConeFwd) -> Verdict {
        let km = self.k.mul(f.m);
        if f.d.lo >= km.hi {
            Verdict::Inner
        } else if f.d.hi < km.lo {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }

    /// The box contracted to `d ∈ dc`, `m ∈ mc` (both already met with the forward ones).
    fn backward(&self, x: &IntervalBox, f: &ConeFwd, dc: Fi, mc: Fi) -> IntervalBox {
        let empty = IntervalBox::empty(x.dim());
        if dc.is_empty() || mc.is_empty() {
            return empty;
        }
        let mut l = f.l;
        if dc != f.d {
            for j in 0..3 {
                if self.axis_nonzero[j] {
                    let tj = dc.sub(f.t[(j + 1) % 3].add(f.t[(j + 2) % 3])).meet(f.t[j]);
                    l[j] = l[j].meet(tj.div(self.axis[j]));
                    if l[j].is_empty() {
                        return empty;
                    }
                }
            }
        }
        if mc != f.m {
            let nc = mc.sqr().meet(f.n);
            for j in 0..3 {
                let sj = nc.sub(f.s[(j + 1) % 3].add(f.s[(j + 2) % 3])).meet(f.s[j]);
                l[j] = sj.sqr_rev(l[j]);
                if l[j].is_empty() {
                    return empty;
                }
            }
        }
        let mut b = *x;
        for j in 0..3 {
            let e = Fi::from(b.get(self.dims[j])).meet(l[j].add(self.center[j]));
            if e.is_empty() {
                return empty;
            }
            b.edges_mut()[self.dims[j]] = e.to();
        }
        b
    }
}

/// Lower bound of `{k m : m ∈ [m]}` for a scalar `k`.
#[inline]
fn scaled_lo(k: f64, m: Fi) -> f64 {
    if k >= 0.0 {
        (k * m.lo).next_down()
    } else {
        (k * m.hi).next_down()
    }
}

/// Upper bound of `{k m : m ∈ [m]}` for a scalar `k`.
#[inline]
fn scaled_hi(k: f64, m: Fi) -> f64 {
    if k >= 0.0 {
        (k * m.hi).next_up()
    } else {
        (k * m.lo).next_up()
    }
}

impl Test for SepCone {
    fn test(&self, x: &IntervalBox) -> Verdict {
        if x.is_empty() {
            return Verdict::Outer;
        }
        self.verdict(&self.forward(x))
    }
}

impl SepCone {
    /// The separation of an undecided box, or the verdict of a decided one (`Err(Inner)`:
    /// `(∅, [x])`, `Err(Outer)`: `([x], ∅)`), without building boxes for the decided ones.
    pub fn separate_undecided(
        &self,
        x: &IntervalBox,
    ) -> Result<(IntervalBox, IntervalBox), Verdict> {
        if x.is_empty() {
            return Err(Verdict::Outer);
        }
        let f = self.forward(x);
        match self.verdict(&f) {
            Verdict::Boundary => {}
            v => return Err(v),
        }
        let (klo, khi) = (self.k.lo, self.k.hi);
        let all = Fi::ENTIRE;
        // x_out: d ≥ k_lo m.
        let d_out = f.d.meet(Fi {
            lo: scaled_lo(klo, f.m),
            hi: f64::INFINITY,
        });
        let m_out = f.m.meet(if klo > 0.0 {
            Fi {
                lo: 0.0,
                hi: (f.d.hi / klo).next_up(),
            }
        } else if klo < 0.0 {
            Fi {
                lo: (f.d.hi / klo).next_down(),
                hi: f64::INFINITY,
            }
        } else {
            all
        });
        // x_in: d ≤ k_hi m.
        let d_in = f.d.meet(Fi {
            lo: f64::NEG_INFINITY,
            hi: scaled_hi(khi, f.m),
        });
        let m_in = f.m.meet(if khi > 0.0 {
            Fi {
                lo: (f.d.lo / khi).next_down(),
                hi: f64::INFINITY,
            }
        } else if khi < 0.0 {
            Fi {
                lo: 0.0,
                hi: (f.d.lo / khi).next_up(),
            }
        } else {
            all
        });
        Ok((
            self.backward(x, &f, d_in, m_in),
            self.backward(x, &f, d_out, m_out),
        ))
    }
}

impl Separator for SepCone {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        let empty = IntervalBox::empty(x.dim());
        match self.separate_undecided(x) {
            Ok(s) => s,
            Err(Verdict::Inner) => (empty, *x),
            Err(_) if x.is_empty() => (empty, empty),
            Err(_) => (*x, empty),
        }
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

        /// The cone separator never removes a point on the wrong side: sampled points that
        /// satisfy the cone (in f64, with a margin) for a sampled apex and axis stay in
        /// `x_out`, those that violate it stay in `x_in`; both are sub-boxes, and a decided box
        /// has every sample on its side.
        #[test]
        fn cone_separator_keeps_points(
            c in prop::array::uniform3(-5.0f64..5.0),
            cw in prop::array::uniform3(0.0f64..0.2),
            v in prop::array::uniform3(-1.0f64..1.0),
            vw in prop::array::uniform3(0.0f64..0.05),
            angle in 1.0f64..179.0,
            lo in prop::array::uniform3(-8.0f64..8.0),
            w in prop::array::uniform3(0.0f64..6.0),
            seed in 0u64..1 << 32,
            coordinate_axis in 0usize..12,
        ) {
            // Half the cases: an exact coordinate axis ±e_j, where d = ±l_j.
            let (v, vw) = if coordinate_axis < 6 {
                let mut e = [0.0; 3];
                e[coordinate_axis % 3] = if coordinate_axis < 3 { 1.0 } else { -1.0 };
                (e, [0.0; 3])
            } else {
                (v, vw)
            };
            let civ: [Interval; 3] = std::array::from_fn(|k| iv(c[k], c[k] + cw[k]));
            let viv: [Interval; 3] = std::array::from_fn(|k| iv(v[k], v[k] + vw[k]));
            let vmax: f64 = (0..3).map(|k| v[k].abs().max((v[k] + vw[k]).abs()).powi(2)).sum::<f64>().sqrt();
            let vmin = (0..3).map(|k| if v[k] > 0.0 { v[k] } else if v[k] + vw[k] < 0.0 { -(v[k] + vw[k]) } else { 0.0 }.powi(2)).sum::<f64>().sqrt();
            let (_, cos) = crate::interval::sin_cos_deg(angle);
            // k ⊇ cos α · |v| for every v of the axis box.
            let k = cos * iv(vmin, vmax).intersection(iv(0.0, f64::INFINITY));
            let sep = SepCone::new([0, 1, 2], civ, viv, k);
            let bnd: Vec<(f64, f64)> = (0..3).map(|j| (lo[j], lo[j] + w[j])).collect();
            let b = IntervalBox::from_bounds(&bnd).unwrap();
            let (xin, xout) = sep.separate(&b);
            prop_assert!(xin.is_empty() || xin.subset(&b));
            prop_assert!(xout.is_empty() || xout.subset(&b));
            let verdict = sep.test(&b);
            let mut state = seed | 1;
            let mut unit = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            for _ in 0..64 {
                let p: Vec<f64> = (0..3).map(|j| lo[j] + unit() * w[j]).collect();
                let cc: Vec<f64> = (0..3).map(|j| c[j] + unit() * cw[j]).collect();
                let vv: Vec<f64> = (0..3).map(|j| v[j] + unit() * vw[j]).collect();
                let l: Vec<f64> = (0..3).map(|j| p[j] - cc[j]).collect();
                let d: f64 = (0..3).map(|j| l[j] * vv[j]).sum();
                let nl = l.iter().map(|x| x * x).sum::<f64>().sqrt();
                let nv = vv.iter().map(|x| x * x).sum::<f64>().sqrt();
                let g = d - angle.to_radians().cos() * nv * nl;
                let margin = 1e-9 * (1.0 + nl * nv);
                if g > margin {
                    prop_assert!(xout.contains_point(&p), "x_out {} lost {:?} (g = {})", xout, p, g);
                    prop_assert!(verdict != Verdict::Outer);
                }
                if g < -margin {
                    prop_assert!(xin.contains_point(&p), "x_in {} lost {:?} (g = {})", xin, p, g);
                    prop_assert!(verdict != Verdict::Inner);
                }
            }
        }
    }

    #[test]
    fn cone_separator_contracts_to_the_cone() {
        // The 45° cone around e_z from the origin, over a box straddling its surface.
        let (_, cos) = crate::interval::sin_cos_deg(45.0);
        let sep = SepCone::new(
            [0, 1, 2],
            [point(0.0); 3],
            [point(0.0), point(0.0), point(1.0)],
            cos,
        );
        let b = IntervalBox::from_bounds(&[(-10.0, 10.0), (-1.0, 1.0), (1.0, 2.0)]).unwrap();
        let (xin, xout) = sep.separate(&b);
        // Inside the cone |l| ≤ z / cos 45° ≤ 2√2, so x² ≤ 8 − y² − z² ≤ 7: |x| ≤ √7 (plus
        // rounding), from x ∈ [−10, 10].
        let x = xout.get(0);
        assert!(
            x.sup() < 7f64.sqrt() + 1e-9 && x.inf() > -7f64.sqrt() - 1e-9,
            "{xout}"
        );
        assert!(x.sup() >= 7f64.sqrt() && x.inf() <= -7f64.sqrt(), "{xout}");
        // Outside the cone |(x, y)| ≥ z ≥ 1, so x_in keeps |x| ≥ 0: no contraction in x, but
        // the whole box is not inside.
        assert_eq!(xin, b);
        assert_eq!(sep.test(&b), Verdict::Boundary);
        let inside = IntervalBox::from_bounds(&[(-0.1, 0.1), (-0.1, 0.1), (1.0, 1.2)]).unwrap();
        assert_eq!(sep.test(&inside), Verdict::Inner);
        assert!(sep.separate(&inside).0.is_empty());
        let below = IntervalBox::from_bounds(&[(-0.1, 0.1), (-0.1, 0.1), (-2.0, -1.0)]).unwrap();
        assert_eq!(sep.test(&below), Verdict::Outer);
        assert!(sep.separate(&below).1.is_empty());
    }

    proptest! {
        /// The fused shells separate exactly as `SepInter` of the shells (every bit).
        #[test]
        fn fused_shells_match_the_intersection(
            // Up to 66 shells: the four-lane passes take at most 64 (and skip no shell past 30).
            cs in prop_oneof![
                prop::collection::vec((prop::array::uniform3(-5.0f64..5.0), 0.0f64..3.0, 0.0f64..3.0, 0.0f64..0.01), 1..7),
                prop::collection::vec((prop::array::uniform3(-5.0f64..5.0), 0.0f64..9.0, 0.0f64..9.0, 0.0f64..0.01), 30..67),
            ],
            lo in prop::array::uniform3(-8.0f64..8.0), w in prop::array::uniform3(0.0f64..6.0),
            extra in prop::option::of(-1.0f64..1.0),
            // An edge whose squares overflow (the four-lane passes then meet `∞ − ∞`).
            far in prop::option::of((0usize..3, any::<bool>())),
        ) {
            let shells: Vec<SepShell> = cs.iter().map(|&(c, r0, dr, wc)| {
                SepShell::new([0, 1, 2], c.map(|v| iv(v, v + wc)), r0, r0 + dr)
            }).collect();
            let fused = SepShells::new(&shells).unwrap();
            let mut b: Vec<(f64, f64)> = (0..3).map(|k| (lo[k], lo[k] + w[k])).collect();
            if let Some(v) = extra {
                b.push((v, v + 1.0));
            }
            if let Some((k, up)) = far {
                b[k] = if up { (1e200, 2e200) } else { (-2e200, b[k].1) };
            }
            let x = IntervalBox::from_bounds(&b).unwrap();
            // The constraints proved on a box around x change nothing on x.
            let mut known = 0;
            let big: Vec<(f64, f64)> = b.iter().map(|&(l, h)| (l - 0.5, h + 0.5)).collect();
            let _ = fused.separate_known(&IntervalBox::from_bounds(&big).unwrap(), &mut known);
            let (a, o) = SepInter(shells).separate(&x);
            let known_before = known;
            let (fa, fo) = fused.separate_known(&x, &mut known);
            for (p, q) in [(a, fa), (o, fo)] {
                prop_assert_eq!(p.is_empty(), q.is_empty());
                if !p.is_empty() {
                    for k in 0..x.dim() {
                        prop_assert_eq!(p.get(k).inf().to_bits(), q.get(k).inf().to_bits());
                        prop_assert_eq!(p.get(k).sup().to_bits(), q.get(k).sup().to_bits());
                    }
                }
            }
            // The corner form gives the same boxes (zeros of either sign) and proves the same.
            let mut known_c = known_before;
            let (ca, co) = fused.separate_corners(&x, &Corners::of(&x), &mut known_c);
            prop_assert_eq!(known_c, known);
            for (p, c) in [(fa, ca), (fo, co)] {
                let n = x.dim();
                let empty = (0..n).any(|k| !(c.lo[k] <= c.hi[k]));
                prop_assert_eq!(p.is_empty(), empty);
                if !empty {
                    for k in 0..n {
                        prop_assert!(p.get(k).inf() == c.lo[k] && p.get(k).sup() == c.hi[k]);
                    }
                }
            }
        }
    }

    #[test]
    fn fused_shells_need_one_set_of_coordinates() {
        let a = SepShell::new([0, 1, 2], [point(0.0); 3], 1.0, 2.0);
        let b = SepShell::new([1, 2, 3], [point(0.0); 3], 1.0, 2.0);
        assert!(SepShells::new(&[a.clone(), b]).is_none());
        assert!(SepShells::new(&[]).is_none());
        assert!(SepShells::new(&[a]).is_some());
    }
}
