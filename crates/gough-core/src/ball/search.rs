//! Certified global branch-and-bound over centres.
//!
//! The search takes [`BATCH`] centre boxes at a time from its heap and evaluates their
//! midpoints and halves together ([`BallProblem::enclose_batch`], on several threads for a
//! [`SharedBallProblem`]); the results are applied in batch order, so the search does not
//! depend on the thread count. [`maximize_resumable`] offers its state ([`SearchState`]) to a
//! checkpoint hook between batches and can start from such a state; the problem's own state
//! (what its evaluations changed) is the caller's to save and restore alongside.

use crate::ibox::IntervalBox;
use crate::paver::{resolve_threads, Flow};
use inari::Interval;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

/// Centre boxes the search takes from its heap at once (fewer when the heap holds fewer, or a
/// stop condition comes first). Fixed, not derived from the thread count: the boxes evaluated,
/// and so the result, are the same for any number of threads. Larger batches keep more
/// workers busy but evaluate boxes a one-at-a-time search would have pruned: on the narrow
/// searches over orientation sets (a few hundred boxes) 4 costs up to 1.6× the boxes of 1,
/// 8 up to 3×; wide searches (10⁴ boxes and more) lose nothing.
pub const BATCH: usize = 4;

/// One evaluation of a batch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eval {
    /// [`BallProblem::enclose`] over a centre box.
    Centres(IntervalBox),
    /// [`BallProblem::enclose_point`] at a degenerate box, with the best proved radius before
    /// the batch.
    Point(IntervalBox, f64),
}

/// The processes of a distributed search (e.g. MPI ranks). Every process runs the same search
/// on the same problem and calls these at the same points, in the same order: the
/// evaluations of a batch are shared out by index ([`enclose_shared`]) and every process
/// applies all of their changes, so each ends with the state and result of one process.
pub trait Exchange: Sync + Send + std::fmt::Debug {
    /// This process, in `0..size()`.
    fn rank(&self) -> usize;
    /// The number of processes.
    fn size(&self) -> usize;
    /// Every process's `mine`, in rank order.
    fn all_gather(&self, mine: Vec<u8>) -> Vec<Vec<u8>>;
    /// Whether some process's `flag` is set.
    fn any(&self, flag: bool) -> bool;
}

/// Worker threads of a search: a rayon pool, or none (the calling thread evaluates); and the
/// processes of a distributed search, if any.
#[derive(Debug)]
pub struct Workers<'a> {
    pool: Option<rayon::ThreadPool>,
    exchange: Option<&'a dyn Exchange>,
}

impl<'a> Workers<'a> {
    /// `threads` workers (0: all cores). With one, or when the pool cannot be started, the
    /// calling thread evaluates (the results are the same).
    #[must_use]
    pub fn new(threads: usize) -> Self {
        let n = resolve_threads(threads);
        let pool = if n <= 1 {
            None
        } else {
            rayon::ThreadPoolBuilder::new().num_threads(n).build().ok()
        };
        Self {
            pool,
            exchange: None,
        }
    }

    /// The same workers on each process of `exchange`.
    #[must_use]
    pub fn distributed(mut self, exchange: Option<&'a dyn Exchange>) -> Self {
        self.exchange = exchange.filter(|x| x.size() > 1);
        self
    }

    /// `f` of each item, in order (on the workers when there is a pool).
    pub fn map<T: Sync, R: Send>(&self, items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
        match &self.pool {
            Some(pool) => pool.install(|| items.par_iter().map(&f).collect()),
            None => items.iter().map(f).collect(),
        }
    }

    /// Whether some process's `flag` is set (`flag` itself on one process).
    #[must_use]
    pub fn any(&self, flag: bool) -> bool {
        match self.exchange {
            Some(x) => x.any(flag),
            None => flag,
        }
    }
}

/// A maximal-ball problem: `r(c)` is the largest admissible radius at centre `c`
/// (negative when `c` itself is not admissible).
pub trait BallProblem {
    /// An enclosure of `{ r(c) : c ∈ centres }`: the upper end bounds every `r(c)` from above
    /// and the lower end bounds every `r(c)` from below (both proved).
    fn enclose(&mut self, centres: &IntervalBox) -> Interval;

    /// Enclosure at a single centre (a degenerate box). `best` is the best proved radius so
    /// far: an implementation may skip expensive proofs that cannot beat it.
    fn enclose_point(&mut self, centre: &IntervalBox, best: f64) -> Interval {
        let _ = best;
        self.enclose(centre)
    }

    /// The enclosures of a batch, in order. Provided: one after the other on the calling
    /// thread (each sees what the earlier ones changed). An implementation may use `workers`
    /// (e.g. through [`enclose_shared`]) as long as its results do not depend on them.
    fn enclose_batch(&mut self, evals: &[Eval], workers: &Workers) -> Vec<Interval> {
        let _ = workers;
        evals
            .iter()
            .map(|e| match e {
                Eval::Centres(b) => self.enclose(b),
                Eval::Point(b, best) => self.enclose_point(b, *best),
            })
            .collect()
    }
}

/// A ball problem whose evaluations read the problem as it was before the batch and return
/// what they change in it, applied afterwards in batch order ([`enclose_shared`]): the
/// evaluations of a batch can then run on any number of threads with the same results.
pub trait SharedBallProblem: Sync {
    /// What one evaluation changes in the problem (e.g. witnesses found, proof counters); it
    /// is sent between the processes of a distributed search, so its serialised form must
    /// read back exactly (see [`crate::state`]).
    type Delta: Send + Serialize + DeserializeOwned;

    /// The enclosure of `eval` (as [`BallProblem::enclose`] or
    /// [`BallProblem::enclose_point`]) against the problem as it is, and its changes.
    fn enclose_shared(&self, eval: &Eval) -> (Interval, Self::Delta);

    /// Applies the changes of one evaluation.
    fn apply(&mut self, delta: Self::Delta);
}

/// Every shared problem is a ball problem: one evaluation is applied at once, a batch runs on
/// the workers ([`enclose_shared`]).
impl<P: SharedBallProblem> BallProblem for P {
    fn enclose(&mut self, c: &IntervalBox) -> Interval {
        let (e, d) = self.enclose_shared(&Eval::Centres(*c));
        self.apply(d);
        e
    }
    fn enclose_point(&mut self, c: &IntervalBox, best: f64) -> Interval {
        let (e, d) = self.enclose_shared(&Eval::Point(*c, best));
        self.apply(d);
        e
    }
    fn enclose_batch(&mut self, evals: &[Eval], workers: &Workers) -> Vec<Interval> {
        enclose_shared(self, evals, workers)
    }
}

/// Evaluates `evals` on `workers` against `p` as it is, then applies their changes in order;
/// the enclosures, in order. On a distributed search each process evaluates the evaluations
/// of index `rank (mod size)` and every process applies all of them, read back from their
/// serialised form.
pub fn enclose_shared<P: SharedBallProblem + ?Sized>(
    p: &mut P,
    evals: &[Eval],
    workers: &Workers,
) -> Vec<Interval> {
    let shared: &P = p;
    let out = match workers.exchange {
        None => workers.map(evals, |e| shared.enclose_shared(e)),
        Some(x) => distributed(shared, evals, workers, x),
    };
    out.into_iter()
        .map(|(e, d)| {
            p.apply(d);
            e
        })
        .collect()
}

/// One evaluation's result as sent: the enclosure's ends (`[+∞, −∞]` when empty) and the delta.
type Sent<D> = ([f64; 2], D);

/// [`enclose_shared`]'s evaluations on the processes of `x`.
fn distributed<P: SharedBallProblem + ?Sized>(
    p: &P,
    evals: &[Eval],
    workers: &Workers,
    x: &dyn Exchange,
) -> Vec<(Interval, P::Delta)> {
    let mine: Vec<&Eval> = evals.iter().skip(x.rank()).step_by(x.size()).collect();
    let done: Vec<Sent<P::Delta>> = workers.map(&mine, |e| {
        let (v, d) = p.enclose_shared(e);
        let ends = if v.is_empty() {
            [f64::INFINITY, f64::NEG_INFINITY]
        } else {
            [v.inf(), v.sup()]
        };
        (ends, d)
    });
    gather(x, done, evals.len())
        .into_iter()
        .map(|([lo, hi], d)| {
            let v = if lo > hi {
                Interval::EMPTY
            } else {
                crate::interval::iv(lo, hi)
            };
            (v, d)
        })
        .collect()
}

/// `f` of each item, in order: on one process on the global thread pool; on the processes of
/// `x`, each computes the items of index `rank (mod size)` and every process gets all results
/// (read back from their serialised form, so every process holds the same values).
pub fn share_map<T: Sync, R: Send + Serialize + DeserializeOwned>(
    x: Option<&dyn Exchange>,
    items: &[T],
    f: impl Fn(&T) -> R + Sync + Send,
) -> Vec<R> {
    match x.filter(|x| x.size() > 1) {
        None => items.par_iter().map(f).collect(),
        Some(x) => {
            let mine: Vec<&T> = items.iter().skip(x.rank()).step_by(x.size()).collect();
            let done: Vec<R> = mine.par_iter().map(|t| f(t)).collect();
            gather(x, done, items.len())
        }
    }
}

/// Every process's results of its share (`mine`: of the items of index `rank (mod size)`),
/// in item order.
fn gather<R: Serialize + DeserializeOwned>(x: &dyn Exchange, mine: Vec<R>, n: usize) -> Vec<R> {
    let bytes = serde_json::to_vec(&mine).expect("a result serialises");
    let mut all: Vec<std::vec::IntoIter<R>> = x
        .all_gather(bytes)
        .iter()
        .map(|b| {
            serde_json::from_slice::<Vec<R>>(b)
                .expect("a process sent results this one cannot read")
                .into_iter()
        })
        .collect();
    let size = all.len();
    (0..n)
        .map(|i| {
            all[i % size]
                .next()
                .expect("each process sent one result per item of its share")
        })
        .collect()
}

/// Result of [`maximize`].
#[derive(Clone, Debug)]
pub struct MaxBall {
    /// Proved: `r(center) ≥ lo`. `None` when no admissible centre was proved.
    pub center: Option<Vec<f64>>,
    /// Proved lower bound of the optimum (`-inf` when no centre was proved).
    pub lo: f64,
    /// Proved upper bound of the optimum over the region.
    pub hi: f64,
    /// Centre boxes processed.
    pub boxes: u64,
    /// A centre was proved and `hi − lo ≤ tol` was reached.
    pub converged: bool,
    /// A budget (boxes, time) or the stop hook ended the search first.
    pub stopped: bool,
}

/// Options of [`maximize_with`].
#[derive(Clone, Copy)]
pub struct SearchOptions<'a> {
    /// Stop when `hi − max(lo, 0) ≤ tol`.
    pub tol: f64,
    /// Centre boxes budget.
    pub max_boxes: u64,
    /// Wall-time budget.
    pub time_limit: Option<Duration>,
    /// Known upper bound of `r` everywhere (the bracket's `hi` never exceeds it).
    pub cap: f64,
    /// Asked between batches: `true` stops the search as a budget does.
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Worker threads of the evaluations (0: all cores; the result does not depend on it).
    pub threads: usize,
    /// The processes of a distributed search (`None`: this process alone). The time budget
    /// and the stop hook end the search when they do on some process.
    pub exchange: Option<&'a dyn Exchange>,
}

impl SearchOptions<'_> {
    /// `tol` and `max_boxes`, no other limit, one thread.
    #[must_use]
    pub fn new(tol: f64, max_boxes: u64) -> Self {
        Self {
            tol,
            max_boxes,
            time_limit: None,
            cap: f64::INFINITY,
            stop: None,
            threads: 1,
            exchange: None,
        }
    }
}

struct Item {
    up: f64,
    b: IntervalBox,
}
impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.up == o.up
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        self.up.total_cmp(&o.up)
    }
}

/// A centre box waiting in the search's heap, with its proved upper bound (saved form).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapItem {
    /// Upper bound of `r` over the box.
    pub up: f64,
    /// The box, as `[inf, sup]` pairs.
    #[serde(rename = "b", with = "crate::state::ibox")]
    pub bounds: IntervalBox,
}

/// The search's state between two batches of centre boxes: with it (and the problem in the state it had
/// then), [`maximize_resumable`] continues a search exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchState {
    /// The heap's items in the heap's own order (ties of `up` are popped in an order that
    /// depends on it).
    pub heap: Vec<HeapItem>,
    /// Best proved radius (`None`: no centre proved yet, `-inf`).
    pub best_lo: Option<f64>,
    /// Its centre.
    pub best_center: Option<Vec<f64>>,
    /// Centre boxes processed so far.
    pub boxes: u64,
    /// Wall time of the search so far (s), counted against the time budget.
    pub elapsed_s: f64,
}

/// Result of [`maximize_resumable`].
#[derive(Clone, Debug)]
pub enum SearchRun {
    /// The search ended (converged, proved, or on a budget).
    Finished(MaxBall),
    /// The checkpoint hook asked to stop: the state to resume from.
    Suspended(SearchState),
}

/// Best-first branch-and-bound for `max_{c ∈ region} r(c)`, stopping when the proved bracket
/// `[lo, hi]` is narrower than `tol` or after `max_boxes` boxes.
pub fn maximize<P: BallProblem + ?Sized>(
    p: &mut P,
    region: &IntervalBox,
    tol: f64,
    max_boxes: u64,
) -> MaxBall {
    maximize_with(p, region, &SearchOptions::new(tol, max_boxes))
}

/// [`maximize`] with budgets, a stop hook and a known cap of `r`. When it stops early the
/// bracket is still proved: `hi` bounds every centre left, `lo` is the best proved radius.
pub fn maximize_with<P: BallProblem + ?Sized>(
    p: &mut P,
    region: &IntervalBox,
    o: &SearchOptions,
) -> MaxBall {
    match maximize_resumable(p, region, o, None, &mut |_, _| Flow::Continue) {
        SearchRun::Finished(m) => m,
        SearchRun::Suspended(_) => unreachable!("the hook never suspends"),
    }
}

/// [`maximize_with`] that calls `checkpoint(problem, state)` before each batch (`state()`
/// copies the heap: call it only when a checkpoint is due) and may start from a saved state
/// (`resume`, from a search of the same problem, region and options, with the problem restored
/// to the state it had then). [`Flow::Suspend`] ends the search there with that state.
pub fn maximize_resumable<P: BallProblem + ?Sized>(
    p: &mut P,
    region: &IntervalBox,
    o: &SearchOptions,
    resume: Option<SearchState>,
    checkpoint: &mut dyn FnMut(&P, &dyn Fn() -> SearchState) -> Flow,
) -> SearchRun {
    let start = Instant::now();
    let mut best_lo = f64::NEG_INFINITY;
    let mut best_c: Option<Vec<f64>> = None;
    let mut heap = BinaryHeap::new();
    let mut boxes = 1u64;
    let mut before = Duration::ZERO;
    match resume {
        None => {
            let root = p.enclose(region);
            let root_up = root.sup().min(o.cap);
            if root_up >= 0.0 {
                heap.push(Item {
                    up: root_up,
                    b: *region,
                });
            }
        }
        Some(st) => {
            // `from` on a vector in heap order keeps that order (it only sifts items that
            // break the heap property), so ties are popped as they would have been.
            heap = BinaryHeap::from(
                st.heap
                    .iter()
                    .map(|h| Item {
                        up: h.up,
                        b: h.bounds,
                    })
                    .collect::<Vec<_>>(),
            );
            best_lo = st.best_lo.unwrap_or(f64::NEG_INFINITY);
            best_c = st.best_center;
            boxes = st.boxes;
            before = Duration::try_from_secs_f64(st.elapsed_s).unwrap_or(Duration::ZERO);
        }
    }
    let elapsed = |start: &Instant| before.saturating_add(start.elapsed());
    let workers = Workers::new(o.threads).distributed(o.exchange);
    let mut batch: Vec<Item> = Vec::with_capacity(BATCH);
    let mut evals: Vec<Eval> = Vec::with_capacity(3 * BATCH);
    // `true` when a budget or the stop hook ended the search.
    let stopped = loop {
        let state = || SearchState {
            heap: heap
                .as_slice()
                .iter()
                .map(|i| HeapItem {
                    up: i.up,
                    bounds: i.b,
                })
                .collect(),
            best_lo: (best_lo > f64::NEG_INFINITY).then_some(best_lo),
            best_center: best_c.clone(),
            boxes,
            elapsed_s: elapsed(&start).as_secs_f64(),
        };
        if !heap.is_empty() && checkpoint(p, &state) == Flow::Suspend {
            return SearchRun::Suspended(state());
        }
        // The batch: the best boxes, until one of them meets a stop condition (the
        // conditions of the first box end the search).
        batch.clear();
        let mut over_budget = false;
        while batch.len() < BATCH {
            let Some(top) = heap.pop() else { break };
            if top.up <= best_lo {
                // No box left can beat the best radius.
                heap.clear();
                break;
            }
            if top.up - best_lo.max(0.0) <= o.tol {
                heap.push(top);
                break;
            }
            if boxes >= o.max_boxes
                || (batch.is_empty()
                    && workers.any(
                        o.time_limit.is_some_and(|t| elapsed(&start) >= t)
                            || o.stop.is_some_and(|f| f()),
                    ))
            {
                heap.push(top);
                over_budget = true;
                break;
            }
            boxes += 2;
            batch.push(top);
        }
        if batch.is_empty() {
            break over_budget;
        }
        // Per box: its midpoint (when representable), then its two halves.
        evals.clear();
        let mut halves = Vec::with_capacity(batch.len());
        for it in &batch {
            let mid = it.b.midpoint();
            let pb = IntervalBox::from_bounds(&mid.iter().map(|&v| (v, v)).collect::<Vec<_>>());
            let has_mid = pb.is_ok();
            if let Ok(pb) = pb {
                evals.push(Eval::Point(pb, best_lo));
            }
            let (a, b) = it.b.bisect();
            evals.push(Eval::Centres(a));
            evals.push(Eval::Centres(b));
            halves.push((has_mid.then(|| mid.to_vec()), a, b));
        }
        let results = p.enclose_batch(&evals, &workers);
        let mut r = results.into_iter();
        for (it, (mid, a, b)) in batch.iter().zip(halves) {
            if let Some(mid) = mid {
                let e = r.next().expect("one result per evaluation");
                if e.inf() > best_lo && e.inf() >= 0.0 {
                    best_lo = e.inf();
                    best_c = Some(mid);
                }
            }
            for child in [a, b] {
                let e = r.next().expect("one result per evaluation");
                let up = e.sup().min(it.up);
                if up > best_lo && up >= 0.0 {
                    heap.push(Item { up, b: child });
                }
            }
        }
    };
    let hi = heap.peek().map_or(best_lo, |t| t.up.max(best_lo));
    let lo = best_lo;
    let hi = if lo == f64::NEG_INFINITY && heap.is_empty() {
        f64::NEG_INFINITY
    } else {
        hi
    };
    SearchRun::Finished(MaxBall {
        converged: !stopped && best_c.is_some() && hi - lo <= o.tol,
        center: best_c,
        lo,
        hi,
        boxes,
        stopped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::dist_range;
    use crate::interval::point;

    /// r(c) = 1 − |c| on the unit disc: optimum 1 at the origin.
    struct Disc;
    impl BallProblem for Disc {
        fn enclose(&mut self, c: &IntervalBox) -> Interval {
            let o = IntervalBox::from_bounds(&[(0.0, 0.0), (0.0, 0.0)]).unwrap();
            point(1.0) - dist_range(c, &o)
        }
    }

    /// `Disc` evaluated on the workers, counting its evaluations through its deltas.
    struct SharedDisc {
        evals: u64,
    }
    impl SharedBallProblem for SharedDisc {
        type Delta = u64;
        fn enclose_shared(&self, e: &Eval) -> (Interval, u64) {
            let (Eval::Centres(b) | Eval::Point(b, _)) = e;
            (Disc.enclose(b), 1)
        }
        fn apply(&mut self, d: u64) {
            self.evals += d;
        }
    }

    /// The same boxes are evaluated and the same bracket found on 1, 2 or 3 threads, and as
    /// by the provided (sequential) batch of the plain problem.
    #[test]
    fn the_search_does_not_depend_on_the_thread_count() {
        let r = IntervalBox::from_bounds(&[(-0.7, 1.3), (-2.0, 0.9)]).unwrap();
        let runs: Vec<(String, u64)> = [1, 2, 3]
            .into_iter()
            .map(|threads| {
                let o = SearchOptions {
                    threads,
                    ..SearchOptions::new(1e-12, 200_000)
                };
                let mut p = SharedDisc { evals: 0 };
                let m = maximize_with(&mut p, &r, &o);
                (format!("{m:?}"), p.evals)
            })
            .collect();
        assert!(runs[0].1 > 100, "{runs:?}");
        assert!(runs.iter().all(|x| *x == runs[0]), "{runs:?}");
        let plain = maximize_with(&mut Disc, &r, &SearchOptions::new(1e-12, 200_000));
        assert_eq!(format!("{plain:?}"), runs[0].0);
    }

    #[test]
    fn maximize_disc() {
        let r = IntervalBox::from_bounds(&[(-0.7, 1.3), (-2.0, 0.9)]).unwrap();
        let m = maximize(&mut Disc, &r, 1e-9, 1_000_000);
        assert!(m.converged);
        assert!(m.lo <= 1.0 && 1.0 <= m.hi && m.hi - m.lo <= 1e-9, "{m:?}");
    }

    /// A search suspended every few batches and resumed from its state (through JSON) gives
    /// the uninterrupted search's result exactly (with a cap below the optimum, many boxes tie).
    #[test]
    fn resumed_search_is_the_same_search() {
        let r = IntervalBox::from_bounds(&[(-0.7, 1.3), (-2.0, 0.9)]).unwrap();
        let mut suspensions = 0;
        for cap in [0.75, f64::INFINITY] {
            let o = SearchOptions {
                cap,
                threads: 2,
                ..SearchOptions::new(1e-12, 200_000)
            };
            let whole = maximize_with(&mut Disc, &r, &o);
            let mut resume = None;
            let pieces = loop {
                let mut calls = 0;
                let run = maximize_resumable(&mut Disc, &r, &o, resume.take(), &mut |_, _| {
                    calls += 1;
                    if calls > 2 {
                        Flow::Suspend
                    } else {
                        Flow::Continue
                    }
                });
                match run {
                    SearchRun::Finished(m) => break m,
                    SearchRun::Suspended(st) => {
                        let text = serde_json::to_string(&st).unwrap();
                        let back: SearchState = serde_json::from_str(&text).unwrap();
                        assert_eq!(back, st);
                        resume = Some(back);
                        suspensions += 1;
                    }
                }
            };
            assert_eq!(format!("{whole:?}"), format!("{pieces:?}"));
        }
        assert!(suspensions > 3, "{suspensions}");
    }
}
