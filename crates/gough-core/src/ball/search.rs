//! Certified global branch-and-bound over centres.
//!
//! [`maximize_resumable`] offers its state ([`SearchState`]) to a checkpoint hook between
//! centre boxes and can start from such a state; the problem's own state (what its `enclose`
//! calls changed) is the caller's to save and restore alongside.

use crate::ibox::IntervalBox;
use crate::paver::Flow;
use inari::Interval;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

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
    /// Asked between boxes: `true` stops the search as a budget does.
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl SearchOptions<'_> {
    /// `tol` and `max_boxes`, no other limit.
    #[must_use]
    pub fn new(tol: f64, max_boxes: u64) -> Self {
        Self {
            tol,
            max_boxes,
            time_limit: None,
            cap: f64::INFINITY,
            stop: None,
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

/// The search's state between two centre boxes: with it (and the problem in the state it had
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

/// [`maximize_with`] that calls `checkpoint(problem, state)` before each centre box (`state()`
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
    let mut stopped = false;
    let try_point = |p: &mut P, c: &[f64], best_lo: &mut f64, best_c: &mut Option<Vec<f64>>| {
        let Ok(pb) = IntervalBox::from_bounds(&c.iter().map(|&v| (v, v)).collect::<Vec<_>>())
        else {
            return;
        };
        let e = p.enclose_point(&pb, *best_lo);
        if e.inf() > *best_lo && e.inf() >= 0.0 {
            *best_lo = e.inf();
            *best_c = Some(c.to_vec());
        }
    };
    loop {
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
        let Some(top) = heap.pop() else { break };
        if top.up <= best_lo {
            heap.clear();
            break;
        }
        if top.up - best_lo.max(0.0) <= o.tol {
            heap.push(top);
            break;
        }
        if boxes >= o.max_boxes
            || o.time_limit.is_some_and(|t| elapsed(&start) >= t)
            || o.stop.is_some_and(|f| f())
        {
            heap.push(top);
            stopped = true;
            break;
        }
        let mid = top.b.midpoint();
        try_point(p, &mid, &mut best_lo, &mut best_c);
        let (a, b) = top.b.bisect();
        for child in [a, b] {
            boxes += 1;
            let e = p.enclose(&child);
            let up = e.sup().min(top.up);
            if up > best_lo && up >= 0.0 {
                heap.push(Item { up, b: child });
            }
        }
    }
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

    #[test]
    fn maximize_disc() {
        let r = IntervalBox::from_bounds(&[(-0.7, 1.3), (-2.0, 0.9)]).unwrap();
        let m = maximize(&mut Disc, &r, 1e-9, 1_000_000);
        assert!(m.converged);
        assert!(m.lo <= 1.0 && 1.0 <= m.hi && m.hi - m.lo <= 1e-9, "{m:?}");
    }

    /// A search suspended every few boxes and resumed from its state (through JSON) gives the
    /// uninterrupted search's result exactly.
    #[test]
    fn resumed_search_is_the_same_search() {
        let r = IntervalBox::from_bounds(&[(-0.7, 1.3), (-2.0, 0.9)]).unwrap();
        let o = SearchOptions {
            cap: 0.75,
            ..SearchOptions::new(1e-12, 200_000)
        };
        let whole = maximize_with(&mut Disc, &r, &o);
        let mut resume = None;
        let mut suspensions = 0;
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
        assert!(suspensions > 3, "{suspensions}");
        assert_eq!(format!("{whole:?}"), format!("{pieces:?}"));
    }
}
