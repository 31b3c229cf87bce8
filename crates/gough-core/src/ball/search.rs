//! Certified global branch-and-bound over centres.

use crate::ibox::IntervalBox;
use inari::Interval;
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
    let start = Instant::now();
    let mut best_lo = f64::NEG_INFINITY;
    let mut best_c: Option<Vec<f64>> = None;
    let mut heap = BinaryHeap::new();
    let root = p.enclose(region);
    let root_up = root.sup().min(o.cap);
    if root_up >= 0.0 {
        heap.push(Item {
            up: root_up,
            b: *region,
        });
    }
    let mut boxes = 1u64;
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
    while let Some(top) = heap.pop() {
        if top.up <= best_lo {
            heap.clear();
            break;
        }
        if top.up - best_lo.max(0.0) <= o.tol {
            heap.push(top);
            break;
        }
        if boxes >= o.max_boxes
            || o.time_limit.is_some_and(|t| start.elapsed() >= t)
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
    MaxBall {
        converged: !stopped && best_c.is_some() && hi - lo <= o.tol,
        center: best_c,
        lo,
        hi,
        boxes,
        stopped,
    }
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
}
