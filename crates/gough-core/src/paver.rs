//! The paver: Alg. A (Table I of the paper) over a [`Separator`], generic over dimension.
//!
//! Work is taken in chunks of fixed size and each chunk is separated in parallel; results are
//! merged in chunk order, so the output (boxes and their order) does not depend on the thread
//! count. A box budget is checked between chunks and is deterministic too; a time budget is not.

use crate::ibox::IntervalBox;
use crate::interval::point;
use crate::sep::Separator;
use inari::Interval;
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;
use std::collections::VecDeque;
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
}

impl Default for PaveOptions {
    fn default() -> Self {
        Self {
            eps: 1.0,
            order: Order::BreadthFirst,
            max_boxes: None,
            time_budget: None,
            threads: 0,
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
    /// The thread pool could not be built.
    #[error("cannot start {0} worker threads")]
    Threads(usize),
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
    fn add(&mut self, s: Status) {
        match s {
            Status::Inner => self.inner += 1,
            Status::Outer => self.outer += 1,
            Status::Boundary => self.boundary += 1,
            Status::Pending => self.pending += 1,
        }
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

type Pieces = SmallVec<[(IntervalBox, Status); 4]>;

struct Outcome {
    pieces: Pieces,
    children: Option<(IntervalBox, IntervalBox)>,
    /// Volume enclosures of this box's Inner and Boundary pieces (summed in the workers).
    vol_inner: Interval,
    vol_boundary: Interval,
}

fn process<S: Separator + ?Sized>(sep: &S, x: &IntervalBox, eps: f64) -> Outcome {
    let (xin, xout) = sep.separate(x);
    let mut pieces = Pieces::new();
    for p in x.difference(&xin) {
        pieces.push((p, Status::Inner));
    }
    for p in x.difference(&xout) {
        pieces.push((p, Status::Outer));
    }
    let rest = xin.intersection(&xout);
    let mut children = None;
    if !rest.is_empty() {
        if rest.max_width() <= eps || !splittable(&rest) {
            pieces.push((rest, Status::Boundary));
        } else {
            children = Some(rest.bisect());
        }
    }
    let (mut vol_inner, mut vol_boundary) = (point(0.0), point(0.0));
    for (p, s) in &pieces {
        match s {
            Status::Inner => vol_inner = vol_inner + p.volume(),
            Status::Boundary => vol_boundary = vol_boundary + p.volume(),
            _ => {}
        }
    }
    Outcome {
        pieces,
        children,
        vol_inner,
        vol_boundary,
    }
}

/// Whether bisecting `b` along its largest edge makes progress: an edge one ulp wide has no
/// float strictly inside it, so its halves would be a point and a copy of it.
fn splittable(b: &IntervalBox) -> bool {
    let e = b.get(b.largest_edge());
    let m = e.mid();
    e.inf() < m && m < e.sup()
}

/// Paves `x0` with `sep` (Alg. A): separates, bisects undecided boxes wider than `eps` along
/// their largest edge, streams every output box to `sink`.
pub fn pave<S: Separator + ?Sized, K: Sink + ?Sized>(
    x0: &IntervalBox,
    sep: &S,
    opts: &PaveOptions,
    sink: &mut K,
) -> Result<PaveSummary, PaveError> {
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
    let mut builder = rayon::ThreadPoolBuilder::new();
    if opts.threads > 0 {
        builder = builder.num_threads(opts.threads);
    }
    let pool = builder
        .build()
        .map_err(|_| PaveError::Threads(opts.threads))?;
    let start = Instant::now();
    let mut work: VecDeque<(IntervalBox, u32)> = VecDeque::new();
    work.push_back((*x0, 0));
    let mut counts = Counts::default();
    let (mut vi, mut vb, mut vp) = (point(0.0), point(0.0), point(0.0));
    let mut processed = 0u64;
    let mut peak = 1u64;
    let mut chunk: Vec<(IntervalBox, u32)> = Vec::with_capacity(CHUNK);
    let emit = |b: &IntervalBox, s: Status, d: u32, sink: &mut K, counts: &mut Counts| {
        counts.add(s);
        sink.push(b, s, d);
    };
    let mut converged = true;
    while !work.is_empty() {
        let over_boxes = opts
            .max_boxes
            .is_some_and(|m| counts.total() + work.len() as u64 >= m);
        let over_time = opts.time_budget.is_some_and(|t| start.elapsed() >= t);
        if over_boxes || over_time || sink.stop() {
            converged = false;
            for (b, d) in work.drain(..) {
                vp = vp + b.volume();
                emit(&b, Status::Pending, d, sink, &mut counts);
            }
            break;
        }
        chunk.clear();
        let take = work.len().min(CHUNK);
        match opts.order {
            Order::BreadthFirst => chunk.extend(work.drain(..take)),
            Order::DepthFirst => {
                let at = work.len() - take;
                chunk.extend(work.drain(at..));
            }
        }
        let eps = opts.eps;
        let outcomes: Vec<Outcome> = pool.install(|| {
            chunk
                .par_iter()
                .map(|(b, _)| process(sep, b, eps))
                .collect()
        });
        processed += chunk.len() as u64;
        for ((_, d), o) in chunk.iter().zip(outcomes) {
            vi = vi + o.vol_inner;
            vb = vb + o.vol_boundary;
            for (p, s) in &o.pieces {
                emit(p, *s, *d, sink, &mut counts);
            }
            if let Some((a, b)) = o.children {
                work.push_back((a, d + 1));
                work.push_back((b, d + 1));
            }
        }
        peak = peak.max(work.len() as u64);
        sink.progress(&Progress {
            processed,
            waiting: work.len() as u64,
            counts,
        });
    }
    Ok(PaveSummary {
        counts,
        volume_inner: vi,
        volume_boundary: vb,
        volume_pending: vp,
        processed,
        peak_waiting: peak,
        converged,
        elapsed: start.elapsed(),
        threads: pool.current_num_threads(),
    })
}
