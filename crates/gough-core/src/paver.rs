//! The paver: Alg. A (Table I of the paper) over a [`Separator`], generic over dimension.
//!
//! Work is taken in chunks of fixed size and each chunk is separated in parallel; results are
//! merged in chunk order, so the output (boxes and their order) does not depend on the thread
//! count. A box budget is checked between chunks and is deterministic too; a time budget is not.
//!
//! [`pave_resumable`] also hands its state ([`PaveState`]) to [`Sink::checkpoint`] between
//! chunks and can start from such a state: the run then goes on exactly as it would have
//! (same boxes in the same order, same counts and volume enclosures).

use crate::crew;
use crate::fast::Fi;
use crate::ibox::{Corners, IntervalBox};
use crate::interval::{iv, point, width_of};
use crate::sep::Separator;
use inari::Interval;
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;
use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};
use thiserror::Error;

/// Class of an output box (see the crate docs for the set convention).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// `[b] ⊆ S`.
    Inner,
    /// `int([b]) ∩ S = ∅`.
    Outer,
    /// Undecided at width `≤ eps`.
    Boundary,
    /// Undecided, left when a budget ran out.
    Pending,
}

impl Status {
    /// Lower-case name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Status::Inner => "inner",
            Status::Outer => "outer",
            Status::Boundary => "boundary",
            Status::Pending => "pending",
        }
    }
}

/// Order in which undecided boxes are processed (`"bfs"` / `"dfs"` in files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum Order {
    /// First in, first out (the paper's list).
    #[serde(rename = "bfs")]
    BreadthFirst,
    /// Last in, first out: memory grows with depth, not with the front.
    #[serde(rename = "dfs")]
    DepthFirst,
}

impl Order {
    /// `"bfs"` or `"dfs"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Order::BreadthFirst => "bfs",
            Order::DepthFirst => "dfs",
        }
    }
}

/// Options of [`pave`].
#[derive(Clone, Debug)]
pub struct PaveOptions {
    /// Undecided boxes no wider than this are Boundary.
    pub eps: f64,
    /// Processing order.
    pub order: Order,
    /// Stop once this many boxes have been emitted or are waiting; the rest becomes Pending.
    pub max_boxes: Option<u64>,
    /// Stop after this wall time; the rest becomes Pending (not deterministic).
    pub time_budget: Option<Duration>,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    /// Who separates the boxes of a chunk (`None`: this process's threads, a crew).
    pub runner: Option<Arc<dyn ChunkRunner>>,
    /// Bisections of an undecided rest before its pieces are separated, 1 to
    /// [`MAX_SPLIT_LEVELS`] (0 counts as 1, larger values as the maximum). 1 is Alg. A: the
    /// rest is bisected and each half separated. With `L` levels each piece still wider than
    /// eps is bisected again, up to `L` times, without being separated first.
    pub split_levels: u32,
}

/// Most bisections of one rest before its pieces are separated ([`PaveOptions::split_levels`]).
pub const MAX_SPLIT_LEVELS: u32 = 4;

impl Default for PaveOptions {
    fn default() -> Self {
        Self {
            eps: 1.0,
            order: Order::BreadthFirst,
            max_boxes: None,
            time_budget: None,
            threads: 0,
            runner: None,
            split_levels: 1,
        }
    }
}

/// Worker threads a run with `threads` asks for: `threads`, or all cores (rayon's default,
/// which honours `RAYON_NUM_THREADS`) when it is 0.
#[must_use]
pub fn resolve_threads(threads: usize) -> usize {
    if threads > 0 {
        threads
    } else {
        rayon::current_num_threads()
    }
}

/// Boxes per chunk: the paver takes this many boxes from the work list, separates them in
/// parallel and merges the results in order. Fixed (not derived from the thread count), so the
/// output does not depend on the thread count; large enough to keep the workers busy.
const CHUNK: usize = 2048;

/// Most bisections of one edge that `eps` may ask for: `eps` must be at least `2^-MAX_DEPTH`
/// of the largest edge of the initial box (the eps floor, here `2⁻⁶⁰`); smaller values are
/// refused with [`PaveError::EpsTooSmall`].
const MAX_DEPTH: f64 = 60.0;

/// Errors of [`pave`].
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PaveError {
    /// `eps` is not a positive finite number.
    #[error("eps must be a positive finite number, got {0}")]
    Eps(f64),
    /// The initial box is empty.
    #[error("the initial box is empty")]
    EmptyBox,
    /// eps is smaller than `2^-60` of the largest edge of the box (more than 60 bisections).
    #[error(
        "eps {eps} is too small for a box of width {width}: more than {MAX_DEPTH} bisections per edge"
    )]
    EpsTooSmall { eps: f64, width: f64 },
    /// The worker threads could not be started.
    #[error("cannot start {0} worker threads")]
    Threads(usize),
    /// The state to resume from does not fit the run.
    #[error("the saved paving state does not fit this run: {0}")]
    State(String),
    /// A [`ChunkRunner`] failed (a message between processes was lost or malformed).
    #[error("distributed paving: {0}")]
    Runner(String),
}

/// Counts of output boxes by class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Counts {
    pub inner: u64,
    pub outer: u64,
    pub boundary: u64,
    pub pending: u64,
}

impl Counts {
    /// Total number of boxes.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.inner + self.outer + self.boundary + self.pending
    }
    /// Counts `s` (without a branch on it: the statuses of a paving come in no order).
    fn add(&mut self, s: Status) {
        self.inner += u64::from(s == Status::Inner);
        self.outer += u64::from(s == Status::Outer);
        self.boundary += u64::from(s == Status::Boundary);
        self.pending += u64::from(s == Status::Pending);
    }
}

/// Progress report passed to [`Sink::progress`].
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Boxes separated so far.
    pub processed: u64,
    /// Boxes waiting.
    pub waiting: u64,
    /// Output so far.
    pub counts: Counts,
}

/// Receives the output boxes, in a deterministic order.
pub trait Sink {
    /// One output box with its class and bisection depth.
    fn push(&mut self, b: &IntervalBox, status: Status, depth: u32);
    /// Called between chunks.
    fn progress(&mut self, _p: &Progress) {}
    /// Asked between chunks: `true` stops the run as a budget does (the rest is Pending).
    fn stop(&mut self) -> bool {
        false
    }
    /// Bytes this sink keeps in memory, for memory budgets (0: it keeps nothing).
    fn retained_bytes(&self) -> u64 {
        0
    }
    /// Asked between chunks by [`pave_resumable`] (never by [`pave`]), after
    /// [`Sink::progress`]: `state()` is the paver's state at this point (a copy of the work
    /// list: call it only when a checkpoint is due). [`Flow::Suspend`] ends the run there, with
    /// that state, and without turning the work list into Pending boxes.
    fn checkpoint(&mut self, _state: &dyn Fn() -> PaveState) -> Flow {
        Flow::Continue
    }
}

/// Answer of [`Sink::checkpoint`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// End the run here; [`pave_resumable`] returns [`PaveRun::Suspended`].
    Suspend,
}

/// One box waiting in the work list, with its bisection depth (saved form).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkItem {
    /// Bisection depth.
    #[serde(rename = "d")]
    pub depth: u32,
    /// The box, as `[inf, sup]` pairs.
    #[serde(rename = "b", with = "crate::state::ibox")]
    pub bounds: IntervalBox,
    /// The constraints proved on the box it was cut from ([`Separator::separate_known`]).
    #[serde(rename = "k", default, skip_serializing_if = "is_zero")]
    pub known: u32,
}

fn is_zero(k: &u32) -> bool {
    *k == 0
}

/// The paver's state between two chunks: with it, [`pave_resumable`] continues a run exactly.
/// Volumes are enclosures kept as exact `[inf, sup]` pairs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaveState {
    /// The work list, front first.
    pub work: Vec<WorkItem>,
    /// Output so far.
    pub counts: Counts,
    #[serde(with = "crate::state::interval")]
    pub volume_inner: Interval,
    #[serde(with = "crate::state::interval")]
    pub volume_boundary: Interval,
    /// Boxes separated so far.
    pub processed: u64,
    /// Largest work-list length seen so far.
    pub peak_waiting: u64,
    /// Wall time of the run so far (s), counted against the time budget.
    pub elapsed_s: f64,
}

/// Result of [`pave_resumable`].
#[derive(Clone, Debug)]
pub enum PaveRun {
    /// The paving ended (converged or on a budget).
    Finished(PaveSummary),
    /// [`Sink::checkpoint`] asked to stop: the state to resume from.
    Suspended(PaveState),
}

/// Bytes of one box waiting in the paver's work list (for memory estimates).
pub const WORK_ITEM_BYTES: u64 = std::mem::size_of::<(IntervalBox, u32)>() as u64;

/// Collects boxes in memory.
#[derive(Default, Clone, Debug)]
pub struct Collect {
    pub boxes: Vec<(IntervalBox, Status, u32)>,
}
impl Sink for Collect {
    fn push(&mut self, b: &IntervalBox, status: Status, depth: u32) {
        self.boxes.push((*b, status, depth));
    }
    fn retained_bytes(&self) -> u64 {
        (self.boxes.capacity() * std::mem::size_of::<(IntervalBox, Status, u32)>()) as u64
    }
}

/// Discards boxes (counts and volumes are in the summary).
#[derive(Default, Clone, Copy, Debug)]
pub struct Discard;
impl Sink for Discard {
    fn push(&mut self, _b: &IntervalBox, _s: Status, _d: u32) {}
}

/// Summary of a run.
#[derive(Clone, Debug)]
pub struct PaveSummary {
    pub counts: Counts,
    /// Enclosure of the total volume of Inner boxes.
    pub volume_inner: Interval,
    /// Enclosure of the total volume of Boundary boxes.
    pub volume_boundary: Interval,
    /// Enclosure of the total volume of Pending boxes.
    pub volume_pending: Interval,
    /// Boxes separated.
    pub processed: u64,
    /// Largest work-list length seen.
    pub peak_waiting: u64,
    /// True when no box is Pending.
    pub converged: bool,
    pub elapsed: Duration,
    /// Worker threads that ran.
    pub threads: usize,
}

impl PaveSummary {
    /// Certified bracket of `vol(S ∩ x0)`: `[vol(inner), vol(inner ∪ boundary ∪ pending)]`.
    #[must_use]
    pub fn volume_bracket(&self) -> (f64, f64) {
        // `+ 0.0` turns a −0 lower bound into +0.
        (
            self.volume_inner.inf() + 0.0,
            (self.volume_inner + self.volume_boundary + self.volume_pending).sup() + 0.0,
        )
    }
}

/// Waiting boxes of dimension `n` as words, `2n + 1` per box: the bits of `lo_0, hi_0, …,
/// lo_{n−1}, hi_{n−1}`, then one word of data (the depth and known constraints, see
/// [`work_data`]). The work list, the crew's blocks and the children of the flat outcomes hold
/// boxes so: for 3-D boxes, 56 bytes instead of the 112 of an `IntervalBox` with its data. The
/// bits are kept, so a box reads back bit for bit.
#[derive(Clone, Copy, Debug)]
struct Packing(usize);

impl Packing {
    /// Words per box.
    fn stride(self) -> usize {
        2 * self.0 + 1
    }

    /// The words of `b` (of dimension `self.0`) with `data`: the first [`Packing::stride`].
    #[inline(always)]
    fn words(self, b: &IntervalBox, data: u64) -> [u64; 2 * crate::MAX_DIM + 1] {
        let mut w = [0u64; 2 * crate::MAX_DIM + 1];
        let n = self.0;
        for (i, e) in b.edges().iter().enumerate() {
            (w[2 * i], w[2 * i + 1]) = (e.inf().to_bits(), e.sup().to_bits());
        }
        w[2 * n] = data;
        w
    }

    /// Appends the words of `b` with `data` to `out`.
    #[inline(always)]
    fn put(self, b: &IntervalBox, data: u64, out: &mut Vec<u64>) {
        out.extend_from_slice(&self.words(b, data)[..self.stride()]);
    }

    /// Appends the words of `b` with `data` to the work list `out`.
    fn put_work(self, b: &IntervalBox, data: u64, out: &mut VecDeque<u64>) {
        out.extend(self.words(b, data)[..self.stride()].iter().copied());
    }

    /// Writes the box of the words `w` (one box, written by [`Packing::put`]) into `b`; its
    /// data.
    #[inline(always)]
    fn get(self, w: &[u64], b: &mut IntervalBox) -> u64 {
        b.assign_bits(self.0, w);
        w[2 * self.0]
    }
}

/// The data word of a waiting box.
fn work_data(depth: u32, known: u32) -> u64 {
    u64::from(depth) | (u64::from(known) << 32)
}

/// The depth and known constraints of a waiting box's data word.
fn work_of(data: u64) -> (u32, u32) {
    (data as u32, (data >> 32) as u32)
}

/// Waiting box `i` of the work list `work` (words).
fn item_at(p: Packing, work: &VecDeque<u64>, i: usize) -> (IntervalBox, u32, u32) {
    let mut w = [0u64; 2 * crate::MAX_DIM + 1];
    let s = p.stride();
    for (k, &x) in work.range(i * s..(i + 1) * s).enumerate() {
        w[k] = x;
    }
    let mut b = IntervalBox::empty(p.0);
    let (d, known) = work_of(p.get(&w[..s], &mut b));
    (b, d, known)
}

/// Appends `work[lo..hi]` to `out`, a slice at a time (an element at a time was a fifth of
/// a merge).
fn copy_range<T: Copy>(work: &VecDeque<T>, lo: usize, hi: usize, out: &mut Vec<T>) {
    let (front, back) = work.as_slices();
    let f = front.len();
    out.extend_from_slice(&front[lo.min(f)..hi.min(f)]);
    out.extend_from_slice(&back[lo.max(f) - f..hi.max(f) - f]);
}

type Pieces = SmallVec<[(IntervalBox, Status); 4]>;
type Children = SmallVec<[(IntervalBox, u32); 4]>;

/// What the separation of one box gave: its output pieces, the pieces of its rest when that
/// is bisected (two, or more with split levels), and the volume enclosures of its Inner and Boundary pieces. [`Outcome::encode`]
/// and [`Outcome::decode`] carry it between processes bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pieces: Pieces,
    /// The pieces of the bisected rest, each with its number of bisections (1 or more).
    children: Children,
    /// The constraints proved on the box (`Separator::separate_known`), for its children.
    known: u32,
    /// Volume enclosures of this box's Inner and Boundary pieces (summed in the workers).
    vol_inner: Interval,
    vol_boundary: Interval,
}

#[cfg(test)]
fn process<S: Separator + ?Sized>(
    sep: &S,
    x: &IntervalBox,
    known: u32,
    eps: f64,
    levels: u32,
) -> Outcome {
    let mut o = Outcome::default();
    process_into(sep, x, known, eps, levels, &mut o);
    o
}

/// [`process`] written into `o` (its buffers reused).
fn process_into<S: Separator + ?Sized>(
    sep: &S,
    x: &IntervalBox,
    known: u32,
    eps: f64,
    levels: u32,
    o: &mut Outcome,
) {
    let mut known = known;
    let xc = Corners::of(x);
    let (ic, oc) = sep.separate_corners(x, &xc, &mut known);
    // The same code; with the dimension a constant, its loops unroll for 3-D boxes.
    if x.dim() == 3 {
        pieces_into(x, &xc, &ic, &oc, 3, eps, levels, o);
    } else {
        pieces_into(x, &xc, &ic, &oc, x.dim(), eps, levels, o);
    }
    o.known = known;
}

/// A bisection: the edge, its interval and its midpoint.
type Split = (usize, Interval, f64);

/// Whether the box with corners `l`, `h` (dimension `n`) is bisected: its largest edge (the
/// first on ties) wider than eps, with a float strictly inside.
#[inline(always)]
fn splits(
    n: usize,
    l: &[f64; crate::MAX_DIM],
    h: &[f64; crate::MAX_DIM],
    eps: f64,
) -> Option<Split> {
    let (mut k, mut wk) = (0, width_of(l[0], h[0]));
    for i in 1..n {
        let w = width_of(l[i], h[i]);
        if w > wk {
            (k, wk) = (i, w);
        }
    }
    let e = iv(l[k], h[k]);
    let m = e.mid();
    (wk > eps && e.inf() < m && m < e.sup()).then_some((k, e, m))
}

/// Element `*len` of `v` (pushed when `v` has no more), which the caller then writes whole;
/// `*len` counts it. Slots a previous box left are reused: no box is built to be copied.
#[inline(always)]
fn slot<'v, S: Copy>(
    v: &'v mut SmallVec<[(IntervalBox, S); 4]>,
    len: &mut usize,
    x: &IntervalBox,
    s: S,
) -> &'v mut IntervalBox {
    if *len >= v.len() {
        v.push((*x, s));
    }
    let e = &mut v[*len];
    e.1 = s;
    *len += 1;
    &mut e.0
}

/// Pushes `x` with corners `l`, `h` (after `d` bisections) to `children` (as [`slot`] `*nc`),
/// or, while `left` bisections remain and it is wider than eps, its halves in its place.
#[allow(clippy::too_many_arguments)]
fn push_split(
    children: &mut Children,
    nc: &mut usize,
    x: &IntervalBox,
    n: usize,
    l: &[f64; crate::MAX_DIM],
    h: &[f64; crate::MAX_DIM],
    d: u32,
    left: u32,
    eps: f64,
) {
    match (left > 0).then(|| splits(n, l, h, eps)).flatten() {
        Some(s) => push_halves(children, nc, x, n, l, h, d, s, left - 1, eps),
        None => slot(children, nc, x, d).assign_corners(x, n, l, h),
    }
}

/// Pushes the halves of the box with corners `l`, `h` at split `s` (`IntervalBox::bisect_at`),
/// each in turn as [`push_split`] with `left` bisections.
#[allow(clippy::too_many_arguments)]
fn push_halves(
    children: &mut Children,
    nc: &mut usize,
    x: &IntervalBox,
    n: usize,
    l: &[f64; crate::MAX_DIM],
    h: &[f64; crate::MAX_DIM],
    d: u32,
    (k, e, m): Split,
    left: u32,
    eps: f64,
) {
    let (mut l0, mut h0, mut l1, mut h1) = (*l, *h, *l, *h);
    (l0[k], h0[k]) = (e.inf(), m);
    (l1[k], h1[k]) = (m, e.sup());
    push_split(children, nc, x, n, &l0, &h0, d + 1, left, eps);
    push_split(children, nc, x, n, &l1, &h1, d + 1, left, eps);
}

/// The pieces, bisected rest and volumes of `process` from the corners `xc` of `x` and the
/// separator's `x_in`, `x_out` (corners `ic`, `oc`), in dimension `n`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pieces_into(
    x: &IntervalBox,
    xc: &Corners,
    ic: &Corners,
    oc: &Corners,
    n: usize,
    eps: f64,
    levels: u32,
    o: &mut Outcome,
) {
    let (xl, xh) = (&xc.lo, &xc.hi);
    // The pieces and children written (in the slots of the previous box first).
    let (mut np, mut nc) = (0, 0);
    // [x] \ [x_in] (Inner), then [x] \ [x_out] (Outer), as `IntervalBox::difference_each`.
    let (il, ih) = meet_corners(n, xl, xh, ic);
    let (inner, vol_inner) = difference_pieces(
        x,
        n,
        xl,
        xh,
        &il,
        &ih,
        Status::Inner,
        &mut o.pieces,
        &mut np,
    );
    let (ol, oh) = meet_corners(n, xl, xh, oc);
    let (outer, _) = difference_pieces(
        x,
        n,
        xl,
        xh,
        &ol,
        &oh,
        Status::Outer,
        &mut o.pieces,
        &mut np,
    );
    let mut vol_boundary = Fi::ZERO;
    if inner && outer && (0..n).all(|i| il[i].max(ol[i]) <= ih[i].min(oh[i])) {
        // The rest [x_in] ∩ [x_out].
        let (mut rl, mut rh) = (il, ih);
        for i in 0..n {
            rl[i] = rl[i].max(ol[i]);
            rh[i] = rh[i].min(oh[i]);
        }
        // Undecided at width ≤ eps, or one ulp wide (no float strictly inside: the halves
        // would be a point and a copy of the box).
        let left = levels.clamp(1, MAX_SPLIT_LEVELS) - 1;
        if let Some(s) = splits(n, &rl, &rh, eps) {
            push_halves(&mut o.children, &mut nc, x, n, &rl, &rh, 0, s, left, eps);
        } else {
            vol_boundary = Fi::volume((0..n).map(|i| (rl[i], rh[i])));
            slot(&mut o.pieces, &mut np, x, Status::Boundary).assign_corners(x, n, &rl, &rh);
        }
    }
    o.pieces.truncate(np);
    o.children.truncate(nc);
    o.vol_inner = vol_inner.to();
    o.vol_boundary = vol_boundary.to();
}

/// The corners of `[x] ∩ [b]` (`x` given by its corners `xl`, `xh`); an empty meet has some
/// `!(lo <= hi)` (an empty edge of `b` reads `+∞, −∞`).
#[inline(always)]
fn meet_corners(
    n: usize,
    xl: &[f64; crate::MAX_DIM],
    xh: &[f64; crate::MAX_DIM],
    b: &Corners,
) -> ([f64; crate::MAX_DIM], [f64; crate::MAX_DIM]) {
    let (mut l, mut h) = (*xl, *xh);
    for i in 0..n {
        l[i] = l[i].max(b.lo[i]);
        h[i] = h[i].min(b.hi[i]);
    }
    (l, h)
}

/// Pushes the pieces of `[x] \ [o]` with `status` (`o` = `[x] ∩ [b]` by its corners `ol`,
/// `oh`), in the order of `IntervalBox::difference_each`, and encloses their total volume
/// (Inner pieces only; 0 for the others); `false` when the meet is empty (the piece is then
/// `[x]` itself).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn difference_pieces(
    x: &IntervalBox,
    n: usize,
    xl: &[f64; crate::MAX_DIM],
    xh: &[f64; crate::MAX_DIM],
    ol: &[f64; crate::MAX_DIM],
    oh: &[f64; crate::MAX_DIM],
    status: Status,
    pieces: &mut Pieces,
    np: &mut usize,
) -> (bool, Fi) {
    let with_vol = status == Status::Inner;
    if (0..n).any(|i| !(ol[i] <= oh[i])) {
        *slot(pieces, np, x, status) = *x;
        let vol = if with_vol {
            Fi::volume((0..n).map(|i| (xl[i], xh[i])))
        } else {
            Fi::ZERO
        };
        return (false, vol);
    }
    let (mut rl, mut rh) = (*xl, *xh);
    let mut vol = Fi::ZERO;
    let mut piece =
        |k: usize, a: f64, b: f64, rl: &[f64; crate::MAX_DIM], rh: &[f64; crate::MAX_DIM]| {
            slot(pieces, np, x, status).assign_corners_edge(x, n, rl, rh, k, a, b);
            if with_vol {
                vol = vol.add_nonneg(Fi::volume((0..n).map(|i| {
                    if i == k {
                        (a, b)
                    } else {
                        (rl[i], rh[i])
                    }
                })));
            }
        };
    for i in 0..n {
        if rl[i] < ol[i] {
            piece(i, rl[i], ol[i], &rl, &rh);
        }
        if oh[i] < rh[i] {
            piece(i, oh[i], rh[i], &rl, &rh);
        }
        (rl[i], rh[i]) = (ol[i], oh[i]);
    }
    (true, vol)
}

/// One box of a chunk, with the constraints known to hold on it (proved on its parent, see
/// `Separator::separate_known`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChunkItem {
    pub bounds: IntervalBox,
    pub known: u32,
}

/// A closure separating one box into an [`Outcome`] (its buffers reused), with the run's
/// separator and eps: pure, so any process that holds the same separator writes the same
/// outcome for the same item.
pub type SepFn<'a> = dyn Fn(&ChunkItem, &mut Outcome) + Sync + 'a;

/// Separates the boxes of one chunk: the hook through which a paving runs across processes
/// ([`PaveOptions::runner`]). The paver's loop (work list, budgets, merge in chunk order, sink,
/// checkpoints) stays in one process, the lead; a runner only decides where the boxes of a
/// chunk are separated. Since `f` is pure and the merge is unchanged, every runner that
/// writes `f`'s outcomes in chunk order gives the paving of the process's own threads, bit for bit.
pub trait ChunkRunner: Send + Sync + std::fmt::Debug {
    /// `f` applied to every item of `boxes`, written into `out` (one outcome per box, in the
    /// order of `boxes`; their buffers may be reused).
    fn separate(
        &self,
        boxes: &[ChunkItem],
        f: &SepFn<'_>,
        out: &mut [Outcome],
    ) -> Result<(), PaveError>;
    /// [`ChunkRunner::separate`], calling `idle` whenever this process has nothing better to do
    /// while the boxes are away, until it returns `false` (it has nothing left): the lead
    /// merges the chunk before through it. The default separates, then calls `idle` until done.
    fn separate_while(
        &self,
        boxes: &[ChunkItem],
        f: &SepFn<'_>,
        out: &mut [Outcome],
        idle: &mut dyn FnMut() -> bool,
    ) -> Result<(), PaveError> {
        self.separate(boxes, f, out)?;
        while idle() {}
        Ok(())
    }
    /// Whether this process is a worker: it serves the lead's chunks (with [`ChunkRunner::serve`])
    /// instead of running the paver's loop.
    fn serves(&self) -> bool {
        false
    }
    /// On a worker: separates with `f` the boxes the lead sends until the lead ends the run, and
    /// returns the lead's result (the one it gave to [`ChunkRunner::finish`]).
    fn serve(&self, _f: &SepFn<'_>) -> Result<PaveRun, PaveError> {
        Err(PaveError::Runner("this runner has no worker role".into()))
    }
    /// On the lead: the run ended with `result` (for the workers' [`ChunkRunner::serve`]).
    fn finish(&self, _result: &PaveRun) -> Result<(), PaveError> {
        Ok(())
    }
    /// On the lead: the oldest chunk this runner separated and that was not merged yet has
    /// been merged, in `seconds` (for traces; chunks are merged in the order separated).
    fn merged(&self, _seconds: f64) {}
}

/// The default [`ChunkRunner`]: the boxes of a chunk separated on the current rayon pool (what
/// the paver does without a runner).
#[derive(Clone, Copy, Debug, Default)]
pub struct PoolRunner;

impl ChunkRunner for PoolRunner {
    fn separate(
        &self,
        boxes: &[ChunkItem],
        f: &SepFn<'_>,
        out: &mut [Outcome],
    ) -> Result<(), PaveError> {
        boxes
            .par_iter()
            .zip(out.par_iter_mut())
            .for_each(|(t, o)| f(t, o));
        Ok(())
    }
}

/// A message between processes that does not decode (truncated, or not a paver message).
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("malformed paver message: {0}")]
pub struct DecodeError(&'static str);

impl From<DecodeError> for PaveError {
    fn from(e: DecodeError) -> Self {
        PaveError::Runner(e.to_string())
    }
}

/// Reads a flat message word by word.
struct Words<'a>(&'a [u64]);

impl Words<'_> {
    fn word(&mut self) -> Result<u64, DecodeError> {
        let (&w, rest) = self.0.split_first().ok_or(DecodeError("truncated"))?;
        self.0 = rest;
        Ok(w)
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        self.word().map(f64::from_bits)
    }
    fn len(&mut self) -> Result<usize, DecodeError> {
        let n = usize::try_from(self.word()?).map_err(|_| DecodeError("bad length"))?;
        // Every item takes at least one word: a longer count is not a message.
        if n > self.0.len() {
            return Err(DecodeError("bad length"));
        }
        Ok(n)
    }
    fn interval(&mut self) -> Result<Interval, DecodeError> {
        let (lo, hi) = (self.word()?, self.word()?);
        interval_of(lo, hi)
    }
    fn ibox(&mut self) -> Result<IntervalBox, DecodeError> {
        let mut b = IntervalBox::empty(1);
        self.ibox_into(&mut b)?;
        Ok(b)
    }
    /// [`Words::ibox`] written into `b`.
    fn ibox_into(&mut self, b: &mut IntervalBox) -> Result<(), DecodeError> {
        let (&n, rest) = self.0.split_first().ok_or(DecodeError("truncated"))?;
        let n = usize::try_from(n).map_err(|_| DecodeError("bad box"))?;
        if !(1..=crate::MAX_DIM).contains(&n) || rest.len() < 2 * n {
            return Err(DecodeError("bad box"));
        }
        let (words, rest) = rest.split_at(2 * n);
        b.assign_edges(n, |i| interval_of(words[2 * i], words[2 * i + 1]))?;
        self.0 = rest;
        Ok(())
    }
    fn done(&self) -> Result<(), DecodeError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(DecodeError("trailing words"))
        }
    }
}

fn put_interval(x: Interval, out: &mut Vec<u64>) {
    out.push(x.inf().to_bits());
    out.push(x.sup().to_bits());
}

/// The interval of the bits of its bounds (`inf > sup` is how the empty interval reads).
#[inline]
fn interval_of(lo: u64, hi: u64) -> Result<Interval, DecodeError> {
    let (lo, hi) = (f64::from_bits(lo), f64::from_bits(hi));
    if lo > hi {
        return Ok(Interval::EMPTY);
    }
    Interval::try_from((lo, hi)).map_err(|_| DecodeError("bad interval"))
}

fn put_box(b: &IntervalBox, out: &mut Vec<u64>) {
    let n = b.dim();
    let mut w = [0u64; 1 + 2 * crate::MAX_DIM];
    w[0] = n as u64;
    for (i, e) in b.edges().iter().enumerate() {
        w[1 + 2 * i] = e.inf().to_bits();
        w[2 + 2 * i] = e.sup().to_bits();
    }
    out.extend_from_slice(&w[..1 + 2 * n]);
}

fn status_code(s: Status) -> u64 {
    match s {
        Status::Inner => 0,
        Status::Outer => 1,
        Status::Boundary => 2,
        Status::Pending => 3,
    }
}

fn status_of(w: u64) -> Result<Status, DecodeError> {
    Ok(match w {
        0 => Status::Inner,
        1 => Status::Outer,
        2 => Status::Boundary,
        3 => Status::Pending,
        _ => return Err(DecodeError("bad status")),
    })
}

impl Default for Outcome {
    fn default() -> Self {
        Self {
            pieces: Pieces::new(),
            children: Children::new(),
            known: 0,
            vol_inner: point(0.0),
            vol_boundary: point(0.0),
        }
    }
}

impl Outcome {
    /// Appends this outcome to `out` as 64-bit words (f64 bounds as their bits).
    pub fn encode(&self, out: &mut Vec<u64>) {
        let boxes = self.pieces.len() + self.children.len();
        let dim = self.pieces.first().map_or(0, |p| p.0.dim());
        let dim = self.children.first().map_or(dim, |c| c.0.dim());
        out.reserve(7 + boxes * (2 + 2 * dim));
        out.push(self.pieces.len() as u64);
        for (p, s) in &self.pieces {
            out.push(status_code(*s));
            put_box(p, out);
        }
        out.push(u64::from(self.known));
        out.push(self.children.len() as u64);
        for (b, d) in &self.children {
            out.push(u64::from(*d));
            put_box(b, out);
        }
        put_interval(self.vol_inner, out);
        put_interval(self.vol_boundary, out);
    }

    /// Reads one outcome into `self` (its buffers reused).
    fn read_into(&mut self, w: &mut Words<'_>) -> Result<(), DecodeError> {
        // Written in the slots of the previous outcome (see `slot`).
        let blank = IntervalBox::empty(1);
        let (n, mut np) = (w.len()?, 0);
        for _ in 0..n {
            let s = status_of(w.word()?)?;
            w.ibox_into(slot(&mut self.pieces, &mut np, &blank, s))?;
        }
        self.pieces.truncate(np);
        self.known = u32::try_from(w.word()?).map_err(|_| DecodeError("bad known"))?;
        let nc = w.word()?;
        if nc > 1 << MAX_SPLIT_LEVELS {
            return Err(DecodeError("bad children count"));
        }
        let mut nk = 0;
        for _ in 0..nc {
            let d = u32::try_from(w.word()?).map_err(|_| DecodeError("bad depth"))?;
            w.ibox_into(slot(&mut self.children, &mut nk, &blank, d))?;
        }
        self.children.truncate(nk);
        self.vol_inner = w.interval()?;
        self.vol_boundary = w.interval()?;
        Ok(())
    }

    /// One outcome written by [`Outcome::encode`], and the number of words it took.
    pub fn decode(buf: &[u64]) -> Result<(Self, usize), DecodeError> {
        let mut w = Words(buf);
        let mut o = Self::default();
        o.read_into(&mut w)?;
        Ok((o, buf.len() - w.0.len()))
    }
}

/// `outcomes` as one message: their count, then each [`Outcome::encode`]d.
#[must_use]
pub fn encode_outcomes(outcomes: &[Outcome]) -> Vec<u64> {
    let mut out = vec![outcomes.len() as u64];
    for o in outcomes {
        o.encode(&mut out);
    }
    out
}

/// The outcomes of a message of [`encode_outcomes`].
pub fn decode_outcomes(buf: &[u64]) -> Result<Vec<Outcome>, DecodeError> {
    let n = usize::try_from(buf.first().copied().unwrap_or(0)).unwrap_or(0);
    let mut v = vec![Outcome::default(); n.min(buf.len())];
    let k = decode_outcomes_into(buf, &mut v)?;
    v.truncate(k);
    Ok(v)
}

/// The outcomes of a message of [`encode_outcomes`] written into the first of `out` (their
/// buffers reused); returns how many. More outcomes than `out` holds is an error.
pub fn decode_outcomes_into(buf: &[u64], out: &mut [Outcome]) -> Result<usize, DecodeError> {
    let mut w = Words(buf);
    let n = w.len()?;
    if n > out.len() {
        return Err(DecodeError("more outcomes than boxes"));
    }
    for o in &mut out[..n] {
        o.read_into(&mut w)?;
    }
    w.done()?;
    Ok(n)
}

/// `items` as one message: their count, then each item (known constraints, dimension, then
/// `[inf, sup]` bits).
#[must_use]
pub fn encode_items(items: &[ChunkItem]) -> Vec<u64> {
    let mut out = Vec::new();
    encode_items_into(items, &mut out);
    out
}

/// [`encode_items`] appended to `out`.
pub fn encode_items_into(items: &[ChunkItem], out: &mut Vec<u64>) {
    let words: usize = items.iter().map(|t| 2 + 2 * t.bounds.dim()).sum();
    out.reserve(1 + words);
    out.push(items.len() as u64);
    for t in items {
        out.push(u64::from(t.known));
        put_box(&t.bounds, out);
    }
}

/// The items of a message of [`encode_items`].
pub fn decode_items(buf: &[u64]) -> Result<Vec<ChunkItem>, DecodeError> {
    let mut w = Words(buf);
    let n = w.len()?;
    let v = (0..n)
        .map(|_| {
            let known = u32::try_from(w.word()?).map_err(|_| DecodeError("bad known"))?;
            Ok(ChunkItem {
                known,
                bounds: w.ibox()?,
            })
        })
        .collect::<Result<_, DecodeError>>()?;
    w.done()?;
    Ok(v)
}

fn put_counts(c: &Counts, out: &mut Vec<u64>) {
    out.extend([c.inner, c.outer, c.boundary, c.pending]);
}

fn read_counts(w: &mut Words<'_>) -> Result<Counts, DecodeError> {
    Ok(Counts {
        inner: w.word()?,
        outer: w.word()?,
        boundary: w.word()?,
        pending: w.word()?,
    })
}

impl PaveRun {
    /// This result as one message (what the lead sends its workers at the end of a run).
    #[must_use]
    pub fn encode(&self) -> Vec<u64> {
        let mut out = Vec::new();
        match self {
            PaveRun::Finished(s) => {
                out.push(0);
                put_counts(&s.counts, &mut out);
                for v in [s.volume_inner, s.volume_boundary, s.volume_pending] {
                    put_interval(v, &mut out);
                }
                out.extend([s.processed, s.peak_waiting, u64::from(s.converged)]);
                out.push(s.elapsed.as_secs_f64().to_bits());
                out.push(s.threads as u64);
            }
            PaveRun::Suspended(st) => {
                out.push(1);
                out.push(st.work.len() as u64);
                for w in &st.work {
                    out.push(u64::from(w.depth));
                    out.push(u64::from(w.known));
                    put_box(&w.bounds, &mut out);
                }
                put_counts(&st.counts, &mut out);
                put_interval(st.volume_inner, &mut out);
                put_interval(st.volume_boundary, &mut out);
                out.extend([st.processed, st.peak_waiting, st.elapsed_s.to_bits()]);
            }
        }
        out
    }

    /// The result of a message of [`PaveRun::encode`].
    pub fn decode(buf: &[u64]) -> Result<Self, DecodeError> {
        let mut w = Words(buf);
        let r = match w.word()? {
            0 => PaveRun::Finished(PaveSummary {
                counts: read_counts(&mut w)?,
                volume_inner: w.interval()?,
                volume_boundary: w.interval()?,
                volume_pending: w.interval()?,
                processed: w.word()?,
                peak_waiting: w.word()?,
                converged: w.word()? != 0,
                elapsed: Duration::try_from_secs_f64(w.f64()?).unwrap_or(Duration::ZERO),
                threads: usize::try_from(w.word()?).map_err(|_| DecodeError("bad threads"))?,
            }),
            1 => {
                let n = w.len()?;
                let mut work = Vec::with_capacity(n);
                for _ in 0..n {
                    let depth = u32::try_from(w.word()?).map_err(|_| DecodeError("bad depth"))?;
                    let known = u32::try_from(w.word()?).map_err(|_| DecodeError("bad known"))?;
                    work.push(WorkItem {
                        depth,
                        bounds: w.ibox()?,
                        known,
                    });
                }
                PaveRun::Suspended(PaveState {
                    work,
                    counts: read_counts(&mut w)?,
                    volume_inner: w.interval()?,
                    volume_boundary: w.interval()?,
                    processed: w.word()?,
                    peak_waiting: w.word()?,
                    elapsed_s: w.f64()?,
                })
            }
            _ => return Err(DecodeError("bad result tag")),
        };
        w.done()?;
        Ok(r)
    }
}

/// Paves `x0` with `sep` (Alg. A): separates, bisects undecided boxes wider than `eps` along
/// their largest edge, streams every output box to `sink`.
pub fn pave<S: Separator + ?Sized, K: Sink + ?Sized>(
    x0: &IntervalBox,
    sep: &S,
    opts: &PaveOptions,
    sink: &mut K,
) -> Result<PaveSummary, PaveError> {
    match run(x0, None, sep, opts, sink, false)? {
        PaveRun::Finished(s) => Ok(s),
        PaveRun::Suspended(_) => unreachable!("pave never asks for checkpoints"),
    }
}

/// [`pave`] that offers its state to [`Sink::checkpoint`] between chunks and may start from
/// a saved state (`resume`, taken from a run of the same `x0`, `sep` and options): the output
/// is then the rest of the uninterrupted run's output, box for box.
pub fn pave_resumable<S: Separator + ?Sized, K: Sink + ?Sized>(
    x0: &IntervalBox,
    resume: Option<PaveState>,
    sep: &S,
    opts: &PaveOptions,
    sink: &mut K,
) -> Result<PaveRun, PaveError> {
    run(x0, resume, sep, opts, sink, true)
}

/// The checks of `x0` and `opts` (the same on the lead and on the workers).
fn check(x0: &IntervalBox, opts: &PaveOptions) -> Result<(), PaveError> {
    if !(opts.eps.is_finite() && opts.eps > 0.0) {
        return Err(PaveError::Eps(opts.eps));
    }
    if x0.is_empty() {
        return Err(PaveError::EmptyBox);
    }
    let width = x0.max_width();
    if (width / opts.eps).log2() > MAX_DEPTH {
        return Err(PaveError::EpsTooSmall {
            eps: opts.eps,
            width,
        });
    }
    Ok(())
}

/// The rayon pool a [`ChunkRunner`] separates on (`opts.threads` threads, 0: all cores).
fn runner_pool(opts: &PaveOptions) -> Result<rayon::ThreadPool, PaveError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if opts.threads > 0 {
        builder = builder.num_threads(opts.threads);
    }
    builder
        .build()
        .map_err(|_| PaveError::Threads(opts.threads))
}

/// The paver's loop on the lead (or the only process); on a worker of a [`ChunkRunner`], the
/// runner's serve loop, which returns the lead's result.
fn run<S: Separator + ?Sized, K: Sink + ?Sized>(
    x0: &IntervalBox,
    resume: Option<PaveState>,
    sep: &S,
    opts: &PaveOptions,
    sink: &mut K,
    checkpoints: bool,
) -> Result<PaveRun, PaveError> {
    check(x0, opts)?;
    let (eps, levels) = (opts.eps, opts.split_levels);
    match opts.runner.as_deref() {
        Some(r) if r.serves() => {
            let f = |t: &ChunkItem, o: &mut Outcome| {
                process_into(sep, &t.bounds, t.known, eps, levels, o);
            };
            runner_pool(opts)?.install(|| r.serve(&f))
        }
        runner => {
            let result = lead(x0, resume, sep, opts, sink, checkpoints)?;
            if let Some(r) = runner {
                r.finish(&result)?;
            }
            Ok(result)
        }
    }
}

/// The chunk `posted` (words; taken) with its outcomes from a [`ChunkRunner`], written into
/// the outcome buffers of `spare` (resized to the chunk), with `idle` as in
/// [`ChunkRunner::separate_while`]; `None` when nothing was posted. `items` is a buffer.
fn separate_posted(
    r: &dyn ChunkRunner,
    f: &SepFn<'_>,
    p: Packing,
    posted: &mut Option<Vec<u64>>,
    spare: &mut Separated,
    items: &mut Vec<ChunkItem>,
    idle: &mut dyn FnMut() -> bool,
) -> Result<Option<Separated>, PaveError> {
    let Some(chunk) = posted.take() else {
        return Ok(None);
    };
    items.clear();
    items.extend(chunk.chunks_exact(p.stride()).map(|w| {
        let mut bounds = IntervalBox::empty(p.0);
        let (_, known) = work_of(p.get(w, &mut bounds));
        ChunkItem { bounds, known }
    }));
    let mut out = std::mem::take(&mut spare.1);
    out.resize_with(items.len(), Outcome::default);
    r.separate_while(items, f, &mut out, idle)?;
    Ok(Some((chunk, out)))
}

/// A chunk (words) and its outcomes.
type Separated = (Vec<u64>, Vec<Outcome>);

/// The outcomes of a run of boxes in box order, flattened for the merge: each box's volume
/// enclosures, the pieces with their class and the depth of their box, and the children as
/// waiting boxes (words, see [`Packing`]; the pieces stay boxes, read once by the merge).
#[derive(Debug, Default)]
struct Flat {
    vols: Vec<(Interval, Interval)>,
    pieces: Vec<(IntervalBox, Status, u32)>,
    children: Vec<u64>,
}

impl Flat {
    /// The outcomes of the waiting boxes `items` (words, in order), in place of the previous ones.
    fn separate<S: Separator + ?Sized>(
        &mut self,
        sep: &S,
        p: Packing,
        items: &[u64],
        eps: f64,
        levels: u32,
    ) {
        self.vols.clear();
        self.pieces.clear();
        self.children.clear();
        let mut o = Outcome::default();
        let mut x = IntervalBox::empty(p.0);
        for w in items.chunks_exact(p.stride()) {
            let (d, known) = work_of(p.get(w, &mut x));
            process_into(sep, &x, known, eps, levels, &mut o);
            self.vols.push((o.vol_inner, o.vol_boundary));
            self.pieces.extend(o.pieces.iter().map(|&(b, s)| (b, s, d)));
            for (b, k) in &o.children {
                p.put(b, work_data(d + k, o.known), &mut self.children);
            }
        }
    }
}

/// What [`Stage::read`] gives: a crew block's outcomes, or a runner's chunk (words) and
/// outcomes.
enum Part<'a> {
    Flat(&'a Flat),
    Outcomes(&'a [u64], &'a [Outcome]),
}

/// Where the chunks of the lead are separated, in the order they are posted, each chunk
/// posted before it is waited for and read once waited for.
enum Stage<'c> {
    /// A crew of threads, with the lead taking the blocks left when it waits; `ahead`: chunks
    /// may be out while the lead merges the one before.
    Crew {
        lead: crew::Lead<'c, u64, Flat>,
        ahead: bool,
    },
    /// A [`ChunkRunner`], called on this thread. Breadth first (`ahead`), a chunk posted is
    /// separated while this thread merges the one before, in the runner's idle calls
    /// ([`ChunkRunner::separate_while`]): one busy thread on this process.
    Runner {
        r: &'c dyn ChunkRunner,
        f: &'c SepFn<'c>,
        p: Packing,
        ahead: bool,
        /// The chunk posted and not separated yet.
        posted: Option<Vec<u64>>,
        /// The chunk separated during the last read.
        next: Option<Separated>,
        ready: Separated,
        /// Buffers for the next chunk, its items and its outcomes.
        spare: Separated,
        items: Vec<ChunkItem>,
    },
}

impl Stage<'_> {
    /// Chunks that may be out besides the one the lead waits for.
    fn depth(&self) -> usize {
        match self {
            Stage::Crew { ahead, .. } => {
                if *ahead {
                    crew::DEPTH
                } else {
                    0
                }
            }
            Stage::Runner { ahead, .. } => usize::from(*ahead),
        }
    }

    /// Chunks out.
    fn out(&self) -> usize {
        match self {
            Stage::Crew { lead, .. } => lead.out(),
            Stage::Runner { posted, next, .. } => {
                usize::from(posted.is_some()) + usize::from(next.is_some())
            }
        }
    }

    /// Posts the chunk of waiting boxes `lo..hi` of `work` (words, `s` per box).
    fn post(
        &mut self,
        work: &VecDeque<u64>,
        s: usize,
        lo: usize,
        hi: usize,
    ) -> Result<(), PaveError> {
        match self {
            Stage::Crew { lead, .. } => {
                lead.post(hi - lo, &mut |a, b, v| {
                    copy_range(work, (lo + a) * s, (lo + b) * s, v);
                });
                Ok(())
            }
            Stage::Runner { posted, spare, .. } => {
                let mut c = std::mem::take(&mut spare.0);
                c.clear();
                copy_range(work, lo * s, hi * s, &mut c);
                *posted = Some(c);
                Ok(())
            }
        }
    }

    /// Waits for the oldest chunk out (the crew's lead separating with `f` the blocks no crew
    /// thread took); its outcomes become the ones [`Stage::read`] gives.
    fn wait(&mut self, f: &crew::Map<'_, u64, Flat>) -> Result<(), PaveError> {
        match self {
            Stage::Crew { lead, .. } => lead
                .wait(f)
                .map_err(|crew::Failed| PaveError::Runner("a worker thread panicked".into())),
            Stage::Runner {
                r,
                f,
                p,
                posted,
                next,
                ready,
                spare,
                items,
                ..
            } => {
                let new = match next.take() {
                    Some(n) => n,
                    None => separate_posted(*r, f, *p, posted, spare, items, &mut || false)?
                        .expect("a chunk is out"),
                };
                *spare = std::mem::replace(ready, new);
                Ok(())
            }
        }
    }

    /// `g` over the outcomes of the chunk last waited for, in order, in parts; with a runner,
    /// a chunk posted is separated meanwhile.
    fn read(&mut self, g: &mut dyn FnMut(Part<'_>)) -> Result<(), PaveError> {
        match self {
            Stage::Crew { lead, .. } => {
                lead.read(&mut |_, flat| g(Part::Flat(flat)));
                Ok(())
            }
            Stage::Runner {
                r,
                f,
                p,
                posted,
                next,
                ready,
                spare,
                items,
                ..
            } => {
                let (chunk, outs) = (&ready.0, &ready.1);
                let s = p.stride();
                let mut at = 0;
                // Merges the next block of the chunk; false once the chunk is merged.
                let mut step = || {
                    if at == outs.len() {
                        return false;
                    }
                    let end = (at + crew::BLOCK).min(outs.len());
                    g(Part::Outcomes(&chunk[at * s..end * s], &outs[at..end]));
                    at = end;
                    true
                };
                *next = separate_posted(*r, f, *p, posted, spare, items, &mut step)?;
                while step() {}
                Ok(())
            }
        }
    }
}

#[allow(clippy::too_many_lines)]
fn lead<S: Separator + ?Sized, K: Sink + ?Sized>(
    x0: &IntervalBox,
    resume: Option<PaveState>,
    sep: &S,
    opts: &PaveOptions,
    sink: &mut K,
    checkpoints: bool,
) -> Result<PaveRun, PaveError> {
    let start = Instant::now();
    // The waiting boxes, as words (`s` per box).
    let p = Packing(x0.dim());
    let s = p.stride();
    let mut work: VecDeque<u64> = VecDeque::new();
    let mut counts = Counts::default();
    // Volume sums in `Fi` (non-negative terms; no change of the rounding mode per box).
    let (mut vi, mut vb, mut vp) = (Fi::ZERO, Fi::ZERO, point(0.0));
    let mut processed = 0u64;
    let mut peak = 1u64;
    let mut before = Duration::ZERO;
    match resume {
        None => p.put_work(x0, work_data(0, 0), &mut work),
        Some(st) => {
            for w in &st.work {
                if w.bounds.dim() != p.0 {
                    return Err(PaveError::State(format!(
                        "a waiting box of dimension {}, the region's is {}",
                        w.bounds.dim(),
                        p.0
                    )));
                }
                p.put_work(&w.bounds, work_data(w.depth, w.known), &mut work);
            }
            counts = st.counts;
            (vi, vb) = (Fi::from(st.volume_inner), Fi::from(st.volume_boundary));
            processed = st.processed;
            peak = st.peak_waiting;
            before = Duration::try_from_secs_f64(st.elapsed_s).unwrap_or(Duration::ZERO);
            // The sinks see the progress they saw just before the state was taken.
            sink.progress(&Progress {
                processed,
                waiting: (work.len() / s) as u64,
                counts,
            });
        }
    }
    let elapsed = |start: &Instant| before.saturating_add(start.elapsed());
    let runner = opts.runner.as_deref();
    let threads = resolve_threads(opts.threads);
    let (eps, levels) = (opts.eps, opts.split_levels);
    let bfs = opts.order == Order::BreadthFirst;
    let f = |items: &[u64], flat: &mut Flat| flat.separate(sep, p, items, eps, levels);
    let fr = |t: &ChunkItem, o: &mut Outcome| {
        process_into(sep, &t.bounds, t.known, eps, levels, o);
    };
    // Breadth first, the chunks at the front of the work list are those of the next iterations
    // whatever the merges give (they only append), so whole chunks go ahead: to the crew, which
    // separates them while this thread merges the one before (and then helps), or to the
    // runner, which separates the next one while this thread merges. Those boxes stay in the
    // work list until their turn, so budgets, stops and checkpoints see what they see without
    // it; outcomes not yet merged when the run stops are dropped. With one thread and no runner
    // this thread separates every box itself.
    let crew = crew::Crew::<u64, Flat>::new(CHUNK);
    std::thread::scope(|scope| {
        let mut stage = match runner {
            Some(r) => Stage::Runner {
                r,
                f: &fr,
                p,
                ahead: bfs,
                posted: None,
                next: None,
                ready: Separated::default(),
                spare: Separated::default(),
                items: Vec::new(),
            },
            None => {
                let lead = crew::Lead::new(&crew);
                for _ in 1..threads {
                    let (crew, f) = (&crew, &f);
                    std::thread::Builder::new()
                        .spawn_scoped(scope, move || crew.serve(f))
                        .map_err(|_| PaveError::Threads(threads))?;
                }
                Stage::Crew {
                    lead,
                    ahead: bfs && threads > 1,
                }
            }
        };
        let result = (|| {
            let send_ahead = |work: &VecDeque<u64>, stage: &mut Stage| -> Result<(), PaveError> {
                while stage.out() < stage.depth() && work.len() / s >= (stage.out() + 1) * CHUNK {
                    let lo = stage.out() * CHUNK;
                    stage.post(work, s, lo, lo + CHUNK)?;
                }
                Ok(())
            };
            let emit = |b: &IntervalBox, s: Status, d: u32, sink: &mut K, counts: &mut Counts| {
                counts.add(s);
                sink.push(b, s, d);
            };
            let mut converged = true;
            while !work.is_empty() {
                let over_boxes = opts
                    .max_boxes
                    .is_some_and(|m| counts.total() + (work.len() / s) as u64 >= m);
                let over_time = opts.time_budget.is_some_and(|t| elapsed(&start) >= t);
                if over_boxes || over_time || sink.stop() {
                    converged = false;
                    for i in 0..work.len() / s {
                        let (b, d, _) = item_at(p, &work, i);
                        vp += b.volume();
                        emit(&b, Status::Pending, d, sink, &mut counts);
                    }
                    work.clear();
                    break;
                }
                if stage.out() > 0 {
                    // The front chunk went ahead: its outcomes come back in order.
                    stage.wait(&f)?;
                    work.drain(..CHUNK * s);
                } else {
                    let n = work.len() / s;
                    let take = n.min(CHUNK);
                    let at = if bfs { 0 } else { n - take };
                    stage.post(&work, s, at, at + take)?;
                    work.drain(at * s..(at + take) * s);
                    stage.wait(&f)?;
                }
                send_ahead(&work, &mut stage)?;
                let mut merge_s = 0.0;
                // The same volume sums, pieces (to the sink) and children (to the work list),
                // each in box order, from either form.
                stage.read(&mut |part| {
                    // Timed for a runner's trace only.
                    let t = runner.map(|_| Instant::now());
                    match part {
                        Part::Flat(flat) => {
                            processed += flat.vols.len() as u64;
                            for &(i, v) in &flat.vols {
                                vi = vi.add_nonneg(Fi::from(i));
                                vb = vb.add_nonneg(Fi::from(v));
                            }
                            for (pc, st, d) in &flat.pieces {
                                emit(pc, *st, *d, sink, &mut counts);
                            }
                            work.extend(flat.children.iter().copied());
                        }
                        Part::Outcomes(chunk, outcomes) => {
                            processed += outcomes.len() as u64;
                            for (w, o) in chunk.chunks_exact(s).zip(outcomes) {
                                let (d, _) = work_of(w[s - 1]);
                                vi = vi.add_nonneg(Fi::from(o.vol_inner));
                                vb = vb.add_nonneg(Fi::from(o.vol_boundary));
                                for (pc, st) in &o.pieces {
                                    emit(pc, *st, d, sink, &mut counts);
                                }
                                for (c, k) in &o.children {
                                    p.put_work(c, work_data(d + k, o.known), &mut work);
                                }
                            }
                        }
                    }
                    merge_s += t.map_or(0.0, |t| t.elapsed().as_secs_f64());
                })?;
                if let Some(r) = runner {
                    r.merged(merge_s);
                }
                send_ahead(&work, &mut stage)?;
                peak = peak.max((work.len() / s) as u64);
                sink.progress(&Progress {
                    processed,
                    waiting: (work.len() / s) as u64,
                    counts,
                });
                if checkpoints && !work.is_empty() {
                    let state = || PaveState {
                        work: (0..work.len() / s)
                            .map(|i| {
                                let (bounds, depth, known) = item_at(p, &work, i);
                                WorkItem {
                                    depth,
                                    bounds,
                                    known,
                                }
                            })
                            .collect(),
                        counts,
                        volume_inner: vi.to(),
                        volume_boundary: vb.to(),
                        processed,
                        peak_waiting: peak,
                        elapsed_s: elapsed(&start).as_secs_f64(),
                    };
                    if sink.checkpoint(&state) == Flow::Suspend {
                        return Ok(Err(PaveRun::Suspended(state())));
                    }
                }
            }
            Ok(Ok(converged))
        })();
        // Chunks still out are not separated any more: the crew threads end when the crew's
        // lead is dropped.
        drop(stage);
        result
    })
    .map(|r| match r {
        Ok(converged) => PaveRun::Finished(PaveSummary {
            counts,
            volume_inner: vi.to(),
            volume_boundary: vb.to(),
            volume_pending: vp,
            processed,
            peak_waiting: peak,
            converged,
            elapsed: elapsed(&start),
            threads,
        }),
        Err(suspended) => suspended,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sep::{SepFromTest, Separator, Test, Verdict};
    use std::sync::atomic::Ordering;

    /// The annulus 0.4 ≤ |x| ≤ 1.3 (a Test: boxes are Inner, Outer or undecided).
    struct Annulus;
    impl Test for Annulus {
        fn test(&self, x: &IntervalBox) -> Verdict {
            let e = x.edges();
            let d = e[0].sqr() + e[1].sqr();
            if d.inf() >= 0.16 && d.sup() <= 1.69 {
                Verdict::Inner
            } else if d.sup() < 0.16 || d.inf() > 1.69 {
                Verdict::Outer
            } else {
                Verdict::Boundary
            }
        }
    }

    /// Suspends at every `every`-th checkpoint offer.
    struct Every {
        out: Collect,
        every: u32,
        calls: u32,
    }
    impl Sink for Every {
        fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
            self.out.push(b, s, d);
        }
        fn checkpoint(&mut self, state: &dyn Fn() -> PaveState) -> Flow {
            self.calls += 1;
            if self.calls % self.every == 0 {
                // The state survives JSON exactly.
                let st = state();
                let text = serde_json::to_string(&st).unwrap();
                assert_eq!(serde_json::from_str::<PaveState>(&text).unwrap(), st);
                Flow::Suspend
            } else {
                Flow::Continue
            }
        }
    }

    /// The annulus, with separations that depend on the known bits: a box cut from one with
    /// `x₀ > 0` is called Outer (a resumed run that lost the bits would pave differently).
    struct Marked;
    impl Separator for Marked {
        fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
            self.separate_known(x, &mut 0)
        }
        fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
            if *known & 1 != 0 {
                return (*x, IntervalBox::empty(x.dim()));
            }
            if x.get(0).inf() > 0.0 {
                *known |= 1;
            }
            SepFromTest(Annulus).separate(x)
        }
    }

    /// One thread (no lookahead) and two threads (the next chunk separated during the merge)
    /// give the same paving, with and without a box budget.
    #[test]
    fn lookahead_gives_the_same_paving() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        for max_boxes in [None, Some(20_000), Some(45_000)] {
            let run = |threads| {
                let opts = PaveOptions {
                    eps: 2e-3,
                    max_boxes,
                    threads,
                    ..PaveOptions::default()
                };
                let mut out = Collect::default();
                let s = pave(&x0, &Marked, &opts, &mut out).unwrap();
                (out.boxes, s.counts, s.processed, s.volume_bracket())
            };
            let one = run(1);
            assert!(one.2 > 5 * CHUNK as u64, "{} boxes separated", one.2);
            assert_eq!(one, run(2));
        }
    }

    /// A paving suspended and resumed many times (bfs and dfs, with a box budget, with known
    /// bits) gives the uninterrupted paving's boxes, counts and volumes.
    #[test]
    fn resumed_paving_is_the_same_paving() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        let plain = SepFromTest(Annulus);
        for (order, max_boxes, sep) in [
            (Order::BreadthFirst, None, &plain as &dyn Separator),
            (Order::DepthFirst, None, &plain),
            (Order::BreadthFirst, Some(30_000), &plain),
            (Order::BreadthFirst, None, &Marked),
            (Order::DepthFirst, Some(30_000), &Marked),
        ] {
            let opts = PaveOptions {
                eps: 2e-3,
                order,
                max_boxes,
                threads: 2,
                ..PaveOptions::default()
            };
            let mut whole = Collect::default();
            let ws = pave(&x0, sep, &opts, &mut whole).unwrap();
            let mut sink = Every {
                out: Collect::default(),
                every: 3,
                calls: 0,
            };
            let (mut resume, mut suspensions) = (None, 0);
            let s = loop {
                match pave_resumable(&x0, resume.take(), sep, &opts, &mut sink).unwrap() {
                    PaveRun::Finished(s) => break s,
                    PaveRun::Suspended(st) => {
                        resume = Some(st);
                        suspensions += 1;
                    }
                }
            };
            assert!(suspensions > 5, "{suspensions}");
            assert_eq!(whole.boxes, sink.out.boxes);
            assert_eq!(
                (ws.counts, ws.processed, ws.peak_waiting, ws.converged),
                (s.counts, s.processed, s.peak_waiting, s.converged)
            );
            for (a, b) in [
                (ws.volume_inner, s.volume_inner),
                (ws.volume_boundary, s.volume_boundary),
                (ws.volume_pending, s.volume_pending),
            ] {
                assert_eq!((a.inf(), a.sup()), (b.inf(), b.sup()));
            }
        }
    }

    /// A saved state whose waiting boxes are not of the region's dimension is refused.
    #[test]
    fn a_state_of_another_dimension_is_refused() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        let st = PaveState {
            work: vec![WorkItem {
                depth: 1,
                bounds: IntervalBox::from_bounds(&[(0.0, 1.0); 3]).unwrap(),
                known: 0,
            }],
            counts: Counts::default(),
            volume_inner: point(0.0),
            volume_boundary: point(0.0),
            processed: 1,
            peak_waiting: 1,
            elapsed_s: 0.0,
        };
        let r = pave_resumable(
            &x0,
            Some(st),
            &SepFromTest(Annulus),
            &PaveOptions::default(),
            &mut Collect::default(),
        );
        assert!(matches!(r, Err(PaveError::State(_))), "{r:?}");
    }

    /// S = {x ≥ 0.3}: a separator that cuts boxes into an Inner and an Outer piece.
    struct HalfPlane;
    impl Separator for HalfPlane {
        fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
            let (mut xin, mut xout) = (*x, *x);
            let below = Interval::try_from((f64::NEG_INFINITY, 0.3)).unwrap();
            let above = Interval::try_from((0.3, f64::INFINITY)).unwrap();
            xin.edges_mut()[0] = x.get(0).intersection(below);
            xout.edges_mut()[0] = x.get(0).intersection(above);
            (xin, xout)
        }
    }

    /// Bits of every interval an encoding carries: equal words mean equal outcomes.
    fn words(o: &Outcome) -> Vec<u64> {
        let mut v = Vec::new();
        o.encode(&mut v);
        v
    }

    /// Outcomes of the annulus (Inner, Outer and Boundary pieces, bisected boxes) survive
    /// encode/decode bit for bit, alone and as a message; bad messages are errors.
    #[test]
    fn outcome_round_trip() {
        let sep = SepFromTest(Annulus);
        let mut boxes = vec![
            IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap(),
            IntervalBox::from_bounds(&[(0.0, 0.1), (0.0, 0.1)]).unwrap(),
            IntervalBox::from_bounds(&[(0.5, 0.6), (0.5, 0.6)]).unwrap(),
            IntervalBox::from_bounds(&[(-0.0, 1e-300), (0.39, 0.41)]).unwrap(),
        ];
        boxes.push(boxes[0].bisect().0);
        let mut outcomes: Vec<Outcome> =
            boxes.iter().map(|b| process(&sep, b, 0, 0.05, 1)).collect();
        outcomes.extend(boxes.iter().map(|b| process(&HalfPlane, b, 0, 0.05, 3)));
        assert!(outcomes.iter().any(|o| !o.children.is_empty()));
        assert!(outcomes.iter().any(|o| o.pieces.len() > 1));
        for o in &outcomes {
            let w = words(o);
            let (back, used) = Outcome::decode(&w).unwrap();
            assert_eq!(used, w.len());
            assert_eq!(&back, o);
            assert_eq!(words(&back), w);
        }
        let msg = encode_outcomes(&outcomes);
        let back = decode_outcomes(&msg).unwrap();
        assert_eq!(back, outcomes);
        // Into outcomes that held others (more and fewer pieces and children).
        let mut reused: Vec<Outcome> = outcomes.iter().rev().cloned().collect();
        assert_eq!(
            decode_outcomes_into(&msg, &mut reused).unwrap(),
            outcomes.len()
        );
        assert_eq!(reused, outcomes);
        assert_eq!(encode_outcomes(&back), msg);
        let items: Vec<ChunkItem> = boxes
            .iter()
            .enumerate()
            .map(|(i, &bounds)| ChunkItem {
                bounds,
                known: i as u32 * 5,
            })
            .collect();
        assert_eq!(decode_items(&encode_items(&items)).unwrap(), items);
        assert!(decode_outcomes(&msg[..msg.len() - 1]).is_err());
        let mut long = msg.clone();
        long.push(0);
        assert!(decode_outcomes(&long).is_err());
        assert!(decode_items(&[u64::MAX]).is_err());
        // The empty interval reads back as empty.
        let mut w = Vec::new();
        put_interval(Interval::EMPTY, &mut w);
        assert!(Words(&w).interval().unwrap().is_empty());
    }

    /// A finished and a suspended run survive encode/decode.
    #[test]
    fn run_round_trip() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        let opts = PaveOptions {
            eps: 0.05,
            max_boxes: Some(500),
            threads: 1,
            ..PaveOptions::default()
        };
        let s = pave(&x0, &Marked, &opts, &mut Discard).unwrap();
        let PaveRun::Finished(b) = PaveRun::decode(&PaveRun::Finished(s.clone()).encode()).unwrap()
        else {
            panic!("not finished")
        };
        assert_eq!(
            (
                s.counts,
                s.processed,
                s.peak_waiting,
                s.converged,
                s.threads
            ),
            (
                b.counts,
                b.processed,
                b.peak_waiting,
                b.converged,
                b.threads
            )
        );
        for (x, y) in [
            (s.volume_inner, b.volume_inner),
            (s.volume_boundary, b.volume_boundary),
            (s.volume_pending, b.volume_pending),
        ] {
            assert_eq!(
                (x.inf().to_bits(), x.sup().to_bits()),
                (y.inf().to_bits(), y.sup().to_bits())
            );
        }
        let mut sink = Every {
            out: Collect::default(),
            every: 6,
            calls: 0,
        };
        let PaveRun::Suspended(st) = pave_resumable(&x0, None, &Marked, &opts, &mut sink).unwrap()
        else {
            panic!("not suspended")
        };
        let PaveRun::Suspended(back) =
            PaveRun::decode(&PaveRun::Suspended(st.clone()).encode()).unwrap()
        else {
            panic!("not suspended")
        };
        assert!(st.work.iter().any(|w| w.known != 0));
        assert_eq!(back, st);
        assert!(PaveRun::decode(&[7]).is_err());
    }

    /// Separates a chunk in slices of 7 boxes, the last slice first, each through
    /// encode/decode (what a distributed runner does, in the worst order).
    #[derive(Debug)]
    struct Sliced;
    impl ChunkRunner for Sliced {
        fn separate(
            &self,
            boxes: &[ChunkItem],
            f: &SepFn<'_>,
            out: &mut [Outcome],
        ) -> Result<(), PaveError> {
            for (sl, o) in boxes.chunks(7).zip(out.chunks_mut(7)).rev() {
                let sent = decode_items(&encode_items(sl))?;
                let mut outs = vec![Outcome::default(); sent.len()];
                PoolRunner.separate(&sent, f, &mut outs)?;
                // Into buffers that hold other outcomes (the lead reuses them).
                let n = decode_outcomes_into(&encode_outcomes(&outs), o)?;
                assert_eq!(n, o.len());
            }
            Ok(())
        }
    }

    /// A runner that fails on its third chunk.
    #[derive(Debug)]
    struct FailsAtThird(std::sync::atomic::AtomicUsize);
    impl ChunkRunner for FailsAtThird {
        fn separate(
            &self,
            boxes: &[ChunkItem],
            f: &SepFn<'_>,
            out: &mut [Outcome],
        ) -> Result<(), PaveError> {
            if self.0.fetch_add(1, Ordering::SeqCst) == 2 {
                return Err(PaveError::Runner("lost a rank".into()));
            }
            PoolRunner.separate(boxes, f, out)
        }
    }

    /// `copy_range` copies the range of a work list whose storage wraps around.
    #[test]
    fn copy_range_is_the_range() {
        let mut work: VecDeque<u64> = (0..5).collect();
        for i in 5..9 {
            work.push_front(i);
        }
        let _ = work.pop_back();
        for lo in 0..=work.len() {
            for hi in lo..=work.len() {
                let mut out = vec![99];
                copy_range(&work, lo, hi, &mut out);
                let want: Vec<u64> = std::iter::once(99)
                    .chain(work.range(lo..hi).copied())
                    .collect();
                assert_eq!(out, want);
            }
        }
    }

    /// Packed boxes read back bit for bit (signed zeros, infinities, points), with their data,
    /// also from a work list whose storage wraps around.
    #[test]
    fn packed_boxes_read_back_bit_for_bit() {
        let bits = |b: &IntervalBox| -> Vec<(u64, u64)> {
            b.edges()
                .iter()
                .map(|e| (e.inf().to_bits(), e.sup().to_bits()))
                .collect()
        };
        let boxes = [
            IntervalBox::from_bounds(&[(-0.0, 0.0), (1.0, 1.0), (-3.5, 1e300)]).unwrap(),
            IntervalBox::new(&[
                Interval::ENTIRE,
                iv(f64::NEG_INFINITY, -1.0),
                iv(0.0, f64::INFINITY),
            ])
            .unwrap(),
            IntervalBox::new(&[iv(5e-324, f64::MIN_POSITIVE), iv(2.0, 3.0), point(-0.0)]).unwrap(),
        ];
        let p = Packing(3);
        let mut work: VecDeque<u64> = VecDeque::new();
        work.extend([7u64; 5]);
        for (i, b) in boxes.iter().enumerate() {
            p.put_work(b, work_data(i as u32 + 40, 0xdead_beef), &mut work);
        }
        work.drain(..5);
        for (i, b) in boxes.iter().enumerate() {
            let (c, d, known) = item_at(p, &work, i);
            assert_eq!(bits(&c), bits(b));
            assert_eq!((d, known), (i as u32 + 40, 0xdead_beef));
        }
    }

    /// A runner's error ends the paving with that error, also when it comes from a chunk
    /// separated ahead of the merge (bfs) and on one thread.
    #[test]
    fn a_runner_error_ends_the_paving() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        for (order, threads) in [
            (Order::BreadthFirst, 2),
            (Order::BreadthFirst, 1),
            (Order::DepthFirst, 2),
        ] {
            let opts = PaveOptions {
                eps: 2e-3,
                order,
                threads,
                runner: Some(Arc::new(FailsAtThird(Default::default()))),
                ..PaveOptions::default()
            };
            let mut out = Collect::default();
            match pave(&x0, &SepFromTest(Annulus), &opts, &mut out) {
                Err(PaveError::Runner(m)) => assert_eq!(m, "lost a rank"),
                other => panic!("{order:?}, {threads} threads: {other:?}"),
            }
        }
    }

    /// With a runner (the pool's, or one that slices and encodes), bfs, dfs and a box budget
    /// give the paving of the plain paver, box for box and bit for bit.
    #[test]
    fn runners_give_the_same_paving() {
        let x0 = IntervalBox::from_bounds(&[(-2.0, 2.0), (-1.5, 2.5)]).unwrap();
        let plain = SepFromTest(Annulus);
        for (order, max_boxes, sep) in [
            (Order::BreadthFirst, None, &plain as &dyn Separator),
            (Order::DepthFirst, None, &plain),
            (Order::DepthFirst, Some(6_000), &plain),
            (Order::BreadthFirst, Some(6_000), &plain),
            (Order::BreadthFirst, None, &Marked),
        ] {
            let opts = PaveOptions {
                eps: 4e-3,
                order,
                max_boxes,
                threads: 2,
                ..PaveOptions::default()
            };
            // The reference: one thread, no runner, so nothing separated ahead.
            let mut whole = Collect::default();
            let one = PaveOptions {
                threads: 1,
                ..opts.clone()
            };
            let a = pave(&x0, sep, &one, &mut whole).unwrap();
            assert_eq!(
                a.converged,
                max_boxes.is_none(),
                "{order:?}, {max_boxes:?}: {} boxes",
                a.counts.total()
            );
            for runner in [
                Arc::new(PoolRunner) as Arc<dyn ChunkRunner>,
                Arc::new(Sliced),
            ] {
                let o = PaveOptions {
                    runner: Some(runner),
                    ..opts.clone()
                };
                let mut out = Collect::default();
                let b = pave(&x0, sep, &o, &mut out).unwrap();
                assert_eq!(whole.boxes, out.boxes);
                assert_eq!(
                    (a.counts, a.processed, a.converged),
                    (b.counts, b.processed, b.converged)
                );
                assert_eq!(
                    PaveRun::Finished(PaveSummary {
                        elapsed: Duration::ZERO,
                        threads: b.threads,
                        ..a.clone()
                    })
                    .encode(),
                    PaveRun::Finished(PaveSummary {
                        elapsed: Duration::ZERO,
                        ..b
                    })
                    .encode()
                );
            }
        }
    }
}
