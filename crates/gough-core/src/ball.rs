//! Largest balls: the paper's greedy Alg. B/C over boundary boxes, and a certified global
//! branch-and-bound over centres.

use crate::ibox::IntervalBox;
use crate::interval::{iv, point};
use inari::Interval;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Enclosure of `{ |p − q| : p ∈ a, q ∈ b }` (rounded outward).
#[must_use]
pub fn dist_range(a: &IntervalBox, b: &IntervalBox) -> Interval {
    let mut lo = point(0.0);
    let mut hi = point(0.0);
    for (x, y) in a.edges().iter().zip(b.edges()) {
        let d = *x - *y;
        let m = d.mig();
        let g = d.mag();
        lo = lo + point(m).sqr();
        hi = hi + point(g).sqr();
    }
    iv(lo.sqrt().inf(), hi.sqrt().sup())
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
    /// `hi − lo ≤ tol` was reached.
    pub converged: bool,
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
    let mut best_lo = f64::NEG_INFINITY;
    let mut best_c: Option<Vec<f64>> = None;
    let mut heap = BinaryHeap::new();
    let root = p.enclose(region);
    if root.sup() >= 0.0 {
        heap.push(Item {
            up: root.sup(),
            b: *region,
        });
    }
    let mut boxes = 1u64;
    let try_point = |p: &mut P, c: &[f64], best_lo: &mut f64, best_c: &mut Option<Vec<f64>>| {
        let pb = IntervalBox::from_bounds(&c.iter().map(|&v| (v, v)).collect::<Vec<_>>())
            .expect("finite centre");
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
        if top.up - best_lo.max(0.0) <= tol && best_c.is_some() {
            heap.push(top);
            break;
        }
        if boxes >= max_boxes {
            heap.push(top);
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
    MaxBall {
        converged: best_c.is_some() && hi - lo <= tol,
        center: best_c,
        lo,
        hi: if lo == f64::NEG_INFINITY && heap.is_empty() {
            f64::NEG_INFINITY
        } else {
            hi
        },
        boxes,
    }
}

/// Result of the paper's Alg. B / Alg. C.
#[derive(Clone, Debug)]
pub struct GreedyBall {
    /// `C_f`: midpoint of the last box.
    pub center: Vec<f64>,
    /// `r_f = inf D`: interval distance from the last box to the boundary boxes.
    pub radius: f64,
    /// Guess boxes used (Alg. C iterations).
    pub guesses: Vec<IntervalBox>,
}

fn lower_dist(b: &IntervalBox, boundary: &[IntervalBox]) -> f64 {
    // f64 screening, then the rigorous lower bound on the few nearest boxes.
    let gap = |q: &IntervalBox| -> f64 {
        b.edges()
            .iter()
            .zip(q.edges())
            .map(|(x, y)| {
                let d = (y.inf() - x.sup()).max(x.inf() - y.sup()).max(0.0);
                d * d
            })
            .sum()
    };
    let best = boundary.iter().map(gap).fold(f64::INFINITY, f64::min);
    let cut = best * (1.0 + 1e-9) + 1e-300;
    boundary
        .iter()
        .filter(|q| gap(q) <= cut)
        .map(|q| dist_range(b, q).inf())
        .fold(f64::INFINITY, f64::min)
}

/// Alg. B (Table II): bisect the guess box, keep the half whose interval distance to the
/// boundary boxes has the larger lower bound, until the box is narrower than `eps`.
#[must_use]
pub fn alg_b(boundary: &[IntervalBox], guess: &IntervalBox, eps: f64) -> (Vec<f64>, f64) {
    let mut bc = *guess;
    let mut d = lower_dist(&bc, boundary);
    while bc.max_width() > eps {
        let (b1, b2) = bc.bisect();
        let (d1, d2) = (lower_dist(&b1, boundary), lower_dist(&b2, boundary));
        // On a tie (typically both 0 while the halves still touch the boundary) the paper's
        // rule would always take the second half; compare the midpoints' distances instead.
        let mid_dist = |b: &IntervalBox| {
            let m: Vec<(f64, f64)> = b.midpoint().iter().map(|&v| (v, v)).collect();
            lower_dist(&IntervalBox::from_bounds(&m).expect("finite"), boundary)
        };
        let first = if d1 != d2 {
            d1 > d2
        } else {
            mid_dist(&b1) > mid_dist(&b2)
        };
        (bc, d) = if first { (b1, d1) } else { (b2, d2) };
    }
    (bc.midpoint().to_vec(), d)
}

/// Alg. C (Table III): re-run Alg. B on a guess box of the same size centred at the last
/// centre while that centre lies within `eps` of the guess box's edges (at most `max_iter`).
/// Guess boxes are clipped to `within` (the centre region).
#[must_use]
pub fn alg_c(
    boundary: &[IntervalBox],
    guess: &IntervalBox,
    within: &IntervalBox,
    eps: f64,
    max_iter: usize,
) -> GreedyBall {
    let clip = |g: IntervalBox| {
        let c = g.intersection(within);
        if c.is_empty() {
            g
        } else {
            c
        }
    };
    let mut g = clip(*guess);
    let mut guesses = vec![g];
    let (mut c, mut r) = alg_b(boundary, &g, eps);
    for _ in 0..max_iter {
        let near_edge = g
            .edges()
            .iter()
            .zip(&c)
            .any(|(e, &v)| v - e.inf() <= eps || e.sup() - v <= eps);
        if !near_edge {
            break;
        }
        let half: Vec<f64> = g.edges().iter().map(|e| e.wid() / 2.0).collect();
        let b: Vec<(f64, f64)> = c.iter().zip(&half).map(|(&v, &h)| (v - h, v + h)).collect();
        let next = clip(IntervalBox::from_bounds(&b).expect("finite guess box"));
        // Stop on a repeated guess box (a cycle, e.g. an optimum on a face of `within`).
        if guesses.contains(&next) {
            break;
        }
        g = next;
        guesses.push(g);
        let (c2, r2) = alg_b(boundary, &g, eps);
        c = c2;
        r = r2;
    }
    GreedyBall {
        center: c,
        radius: r,
        guesses,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn alg_b_centres_between_walls() {
        // Walls at x = 0 and x = 10 (thin boxes): the best centre is x = 5.
        let walls = [
            IntervalBox::from_bounds(&[(-0.1, 0.0), (-10.0, 10.0)]).unwrap(),
            IntervalBox::from_bounds(&[(10.0, 10.1), (-10.0, 10.0)]).unwrap(),
        ];
        let g = IntervalBox::from_bounds(&[(1.0, 9.0), (-1.0, 1.0)]).unwrap();
        let (c, r) = alg_b(&walls, &g, 1e-3);
        assert!(
            (c[0] - 5.0).abs() < 1e-2 && (r - 5.0).abs() < 1e-2,
            "{c:?} {r}"
        );
    }
}
