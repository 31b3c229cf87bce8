//! The paper's greedy Alg. B / Alg. C over boundary boxes (generic over dimension).

use super::dist::{dist_range, near_sq, screened_min};
use crate::ibox::IntervalBox;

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

/// Lower bound of the distance from `b` to the nearest boundary box.
fn lower_dist(b: &IntervalBox, boundary: &[IntervalBox]) -> f64 {
    screened_min(
        boundary.iter(),
        |q| near_sq(b, q),
        |q| dist_range(b, q).inf(),
    )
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
