//! Zeros of det J: f64 closest-point search (a heuristic choosing where to look), proved zeros,
//! and the per-box test of the proof that a ball holds no zero.

use crate::cubic::DetCubic;
use gough_core::ball::{corner_sign_change, zero_on_segment, BoxVerdict, FreeTest};
use gough_core::{point, IntervalBox};

/// Newton-type steps of one start of [`project`].
const NEWTON_STEPS: usize = 80;
/// [`project`] stops when a tangential step is below this times `1 + reach`.
const STEP_TOL: f64 = 1e-12;
/// Starts of [`project`]: the centre and the centre moved by `reach` along each axis.
const STARTS: [[f64; 3]; 7] = [
    [0.0; 3],
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];
/// Half-lengths tried by [`certify_zero`] run from `SEGMENT_FROM` to `SEGMENT_TO`, times
/// `1 + max_k |q_k|`.
const SEGMENT_FROM: f64 = 1e-12;
const SEGMENT_TO: f64 = 1e-2;

/// The midpoint of a 3D box.
pub(super) fn c3(b: &IntervalBox) -> [f64; 3] {
    let m = b.midpoint();
    [m[0], m[1], m[2]]
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Does det J take certified opposite signs at two corners of `b` (so `b` holds a zero)?
pub(super) fn has_proved_zero(cubic: &DetCubic, b: &IntervalBox) -> bool {
    corner_sign_change(b, |p| cubic.eval_point([p[0], p[1], p[2]]))
}

/// f64 closest-point search on det J = 0 from `c` (heuristic), multi-start.
pub(super) fn project(cubic: &DetCubic, c: [f64; 3], reach: f64) -> Option<[f64; 3]> {
    let mut best: Option<([f64; 3], f64)> = None;
    for d in STARTS {
        let mut q = [0, 1, 2].map(|k| c[k] + reach * d[k]);
        let mut ok = false;
        for _ in 0..NEWTON_STEPS {
            let f = cubic.eval_f64(q);
            let g = cubic.grad_f64(q);
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if g2.is_nan() || g2 <= 0.0 || !f.is_finite() {
                break;
            }
            for k in 0..3 {
                q[k] -= f / g2 * g[k];
            }
            let g = cubic.grad_f64(q);
            let gn = norm(g);
            if gn.is_nan() || gn <= 0.0 {
                break;
            }
            let n = g.map(|v| v / gn);
            let v = [0, 1, 2].map(|k| c[k] - q[k]);
            let vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
            let step = [0, 1, 2].map(|k| v[k] - vn * n[k]);
            let sl = norm(step);
            for k in 0..3 {
                q[k] += step[k];
            }
            ok = true;
            if sl < STEP_TOL * (1.0 + reach) {
                // Final projection back onto Z.
                let f = cubic.eval_f64(q);
                let g = cubic.grad_f64(q);
                let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                if g2 > 0.0 {
                    for k in 0..3 {
                        q[k] -= f / g2 * g[k];
                    }
                }
                break;
            }
        }
        if ok && q.iter().all(|v| v.is_finite()) {
            let dd = ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2)).sqrt();
            if best.is_none_or(|(_, b)| dd < b) {
                best = Some((q, dd));
            }
        }
    }
    best.map(|(q, _)| q)
}

/// A tiny box around `q` proved to contain a zero of det J (a sign change along ∇det J).
fn certify_zero(cubic: &DetCubic, q: [f64; 3]) -> Option<IntervalBox> {
    let g = cubic.grad_f64(q);
    let gn = norm(g);
    let n = if gn > 0.0 {
        g.map(|v| v / gn)
    } else {
        [0.0, 0.0, 1.0]
    };
    let scale = 1.0 + q.iter().map(|v| v.abs()).fold(0.0, f64::max);
    zero_on_segment(&q, &n, SEGMENT_FROM * scale, SEGMENT_TO * scale, |p| {
        cubic.eval_point([p[0], p[1], p[2]])
    })
}

/// A proved zero near the closest point of det J = 0 found by [`project`] from `c`.
pub(super) fn zero_toward(cubic: &DetCubic, c: [f64; 3], reach: f64) -> Option<IntervalBox> {
    project(cubic, c, reach).and_then(|q| certify_zero(cubic, q))
}

/// The per-box test of "det J has no zero in `B(c, t)`": a box is excluded when det J has a
/// certified sign on it, or when `(q − c) × ∇det J(q) ≠ 0` on it (it holds no zero closest to
/// `c`); it holds a zero when det J has opposite certified signs at two corners.
///
/// For a family, `cubic` encloses det J of every member, `zeros` is det J of one member (its
/// zeros disprove the ball) and `grad` is `None`: a box is excluded only when det J has a
/// certified sign on it for every member.
pub(super) struct NoZeroTest<'a> {
    pub cubic: &'a DetCubic,
    pub zeros: &'a DetCubic,
    pub grad: Option<&'a [DetCubic; 3]>,
    pub c: [f64; 3],
}

impl FreeTest for NoZeroTest<'_> {
    fn test(&mut self, b: &IntervalBox, inside: bool) -> BoxVerdict {
        // A family: where the member's enclosure has a zero, the family's has one too (faster).
        let skip = self.grad.is_none() && self.zeros.bernstein_range(b).contains(0.0);
        let e = if skip {
            point(0.0)
        } else {
            self.cubic.bernstein_range(b)
        };
        if e.inf() > 0.0 || e.sup() < 0.0 {
            return BoxVerdict::Excluded;
        }
        let Some(grad) = self.grad else {
            return if inside && has_proved_zero(self.zeros, b) {
                BoxVerdict::Zero
            } else {
                BoxVerdict::Undecided
            };
        };
        let g = [0, 1, 2].map(|k| grad[k].bernstein_range(b));
        let v = [0, 1, 2].map(|k| b.get(k) - point(self.c[k]));
        let cross = [
            v[1] * g[2] - v[2] * g[1],
            v[2] * g[0] - v[0] * g[2],
            v[0] * g[1] - v[1] * g[0],
        ];
        if cross.iter().any(|x| !x.contains(0.0)) {
            return BoxVerdict::Excluded;
        }
        if inside && has_proved_zero(self.zeros, b) {
            BoxVerdict::Zero
        } else {
            BoxVerdict::Undecided
        }
    }

    fn zero_near(&mut self, b: &IntervalBox) -> Option<IntervalBox> {
        zero_toward(self.zeros, c3(b), 0.0)
    }
}
