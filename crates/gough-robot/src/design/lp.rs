//! f64 linear programming for heuristics (multipliers of a bound; never a verdict).

/// The optimum of `max_{lo ≤ δ ≤ hi} min_j (a_j + g_j·δ)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MaxMin {
    /// An optimal δ.
    pub step: Vec<f64>,
    /// The optimal value.
    pub value: f64,
    /// Multipliers `λ ≥ 0` (one per piece, `Σ λ = 1`): the dual optimum of
    /// `min_λ Σ λ_j a_j + Σ_k max(lo_k Σ_j λ_j g_jk, hi_k Σ_j λ_j g_jk)`.
    pub multipliers: Vec<f64>,
}

/// [`MaxMin`] by the simplex method (Bland's rule); `None` for empty or non-finite data, an
/// empty box, or at the iteration cap.
pub fn maxmin(a: &[f64], g: &[Vec<f64>], lo: &[f64], hi: &[f64]) -> Option<MaxMin> {
    let (p, n) = (a.len(), lo.len());
    if p == 0 || g.len() != p || hi.len() != n || g.iter().any(|gj| gj.len() != n) {
        return None;
    }
    let width: Vec<f64> = (0..n).map(|k| hi[k] - lo[k]).collect();
    if width.iter().any(|w| !w.is_finite() || *w < 0.0) {
        return None;
    }
    // Variables y = δ − lo ∈ [0, hi − lo] and τ = t − t0 ≥ 0 with t0 = min_j (a_j + g_j·lo),
    // so that the origin is feasible: rows τ − g_j·y ≤ a_j + g_j·lo − t0 and y_k ≤ hi_k − lo_k.
    let shifted: Vec<f64> = (0..p)
        .map(|j| a[j] + (0..n).map(|k| g[j][k] * lo[k]).sum::<f64>())
        .collect();
    let t0 = shifted.iter().copied().fold(f64::INFINITY, f64::min);
    if !t0.is_finite() {
        return None;
    }
    let rows = p + n;
    let cols = n + 1 + rows; // y, τ, slacks
    let w = cols + 1; // right-hand side last
    let mut t = vec![0.0; (rows + 1) * w];
    for j in 0..p {
        let row = &mut t[j * w..(j + 1) * w];
        for k in 0..n {
            row[k] = -g[j][k];
        }
        row[n] = 1.0;
        row[n + 1 + j] = 1.0;
        row[cols] = (shifted[j] - t0).max(0.0);
    }
    for k in 0..n {
        let row = &mut t[(p + k) * w..(p + k + 1) * w];
        row[k] = 1.0;
        row[n + 1 + p + k] = 1.0;
        row[cols] = width[k];
    }
    // Objective row: reduced costs of maximising τ (entries −c).
    t[rows * w + n] = -1.0;
    let mut basis: Vec<usize> = (0..rows).map(|i| n + 1 + i).collect();
    let scale = a.iter().chain(&width).map(|v| v.abs()).fold(1.0, f64::max);
    let eps = 1e-12 * scale;
    for _ in 0..(50 * (rows + cols)) {
        // Bland's rule: the first column with a negative reduced cost enters.
        let Some(e) = (0..cols).find(|&c| t[rows * w + c] < -1e-12) else {
            let mut y = vec![0.0; n + 1];
            for (i, &b) in basis.iter().enumerate() {
                if b <= n {
                    y[b] = t[i * w + cols];
                }
            }
            return Some(MaxMin {
                step: (0..n).map(|k| lo[k] + y[k].clamp(0.0, width[k])).collect(),
                value: t0 + y[n],
                multipliers: (0..p).map(|j| t[rows * w + n + 1 + j].max(0.0)).collect(),
            });
        };
        let mut leave: Option<(usize, f64)> = None;
        for i in 0..rows {
            let aie = t[i * w + e];
            if aie > eps {
                let ratio = t[i * w + cols] / aie;
                if leave.is_none_or(|(l, best)| {
                    ratio < best - 1e-15 * best.abs()
                        || (ratio <= best + 1e-15 * best.abs() && basis[i] < basis[l])
                }) {
                    leave = Some((i, ratio));
                }
            }
        }
        let (l, _) = leave?; // unbounded: cannot happen with finite boxes
        let piv = t[l * w + e];
        for c in 0..w {
            t[l * w + c] /= piv;
        }
        for i in 0..=rows {
            if i != l {
                let f = t[i * w + e];
                if f != 0.0 {
                    for c in 0..w {
                        t[i * w + c] -= f * t[l * w + c];
                    }
                }
            }
        }
        basis[l] = e;
        if t.iter().any(|v| !v.is_finite()) {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::maxmin;

    /// Value of the dual at λ (normalised).
    fn dual(a: &[f64], g: &[Vec<f64>], r: &[f64], l: &[f64]) -> f64 {
        let s: f64 = l.iter().sum();
        let lin: f64 = (0..a.len()).map(|j| l[j] * a[j]).sum();
        let abs: f64 = (0..r.len())
            .map(|k| r[k] * (0..a.len()).map(|j| l[j] * g[j][k]).sum::<f64>().abs())
            .sum();
        (lin + abs) / s
    }

    /// `max_δ min_j` by a fine grid (two dimensions).
    fn primal_grid(a: &[f64], g: &[Vec<f64>], r: &[f64]) -> f64 {
        let n = 400;
        let mut best = f64::NEG_INFINITY;
        for u in 0..=n {
            for v in 0..=n {
                let d = [
                    r[0] * (2.0 * u as f64 / n as f64 - 1.0),
                    r[1] * (2.0 * v as f64 / n as f64 - 1.0),
                ];
                let m = (0..a.len())
                    .map(|j| a[j] + g[j][0] * d[0] + g[j][1] * d[1])
                    .fold(f64::INFINITY, f64::min);
                best = best.max(m);
            }
        }
        best
    }

    #[test]
    fn the_multipliers_close_the_duality_gap() {
        // A deterministic spread of small problems; the dual value at λ equals the primal
        // optimum (weak duality makes it ≥; the grid is within its spacing of the optimum).
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..60 {
            let p = 3 + (rnd().abs() * 5.0) as usize;
            let a: Vec<f64> = (0..p).map(|_| 5.0 * rnd()).collect();
            let g: Vec<Vec<f64>> = (0..p).map(|_| vec![2.0 * rnd(), 2.0 * rnd()]).collect();
            let r = vec![1.0 + rnd().abs(), 0.5 + rnd().abs()];
            let lo: Vec<f64> = r.iter().map(|v| -v).collect();
            let sol = maxmin(&a, &g, &lo, &r).expect("solved");
            let l = &sol.multipliers;
            assert!(l.iter().all(|v| *v >= 0.0) && l.iter().sum::<f64>() > 0.0);
            let du = dual(&a, &g, &r, l);
            let pr = primal_grid(&a, &g, &r);
            let spacing = 2.0 * 4.0 * (r[0] + r[1]) / 400.0;
            assert!(du >= pr - 1e-9, "dual {du} below primal {pr}");
            assert!(du <= pr + spacing, "dual {du} not optimal (primal {pr})");
            // The step is feasible and attains the value, which the dual closes.
            let at = (0..p)
                .map(|j| a[j] + g[j][0] * sol.step[0] + g[j][1] * sol.step[1])
                .fold(f64::INFINITY, f64::min);
            assert!(sol.step.iter().zip(&r).all(|(d, r)| d.abs() <= r + 1e-12));
            assert!((at - sol.value).abs() <= 1e-9 && (du - sol.value).abs() <= 1e-9);
        }
    }

    #[test]
    fn a_flat_maximum_gets_cancelling_multipliers() {
        // max over |δ| ≤ 1 of min(1 + δ, 1 − δ) = 1 at δ = 0: λ = (½, ½).
        let sol = maxmin(&[1.0, 1.0], &[vec![1.0], vec![-1.0]], &[-1.0], &[1.0]).unwrap();
        let l = &sol.multipliers;
        assert!(sol.step[0].abs() < 1e-12 && (sol.value - 1.0).abs() < 1e-12);
        assert!(
            (l[0] - 0.5).abs() < 1e-12 && (l[1] - 0.5).abs() < 1e-12,
            "{l:?}"
        );
    }
}
