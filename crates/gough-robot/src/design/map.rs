//! The objective on a grid of one or two design parameters, the others at their nominal
//! values.

use super::file::{Design, DesignError, ObjectiveKind};
use super::optimize::evaluate;
use gough_core::ball::{share_map, Exchange};
use gough_core::IntervalBox;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Options of [`map`].
#[derive(Clone, Debug)]
pub struct MapOptions {
    /// Names of the varied parameters (one or two).
    pub vary: Vec<String>,
    /// Grid values per varied parameter (≥ 1; 1 means the midpoint of its range).
    pub steps: Vec<usize>,
    /// MSFS tolerance per grid point (mm; the volume objective uses the design's `eps`).
    pub tol: f64,
    pub cancel: Option<Arc<AtomicBool>>,
    /// The processes of a distributed map (e.g. MPI ranks; `None`: this process alone): the
    /// grid points are shared out and every process gets every point.
    pub exchange: Option<Arc<dyn Exchange>>,
}

/// One grid point.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapPoint {
    /// The varied parameters' values.
    pub values: Vec<f64>,
    /// The certified objective bracket; `None` when the design constraints fail there.
    pub bracket: Option<[f64; 2]>,
    pub converged: bool,
}

/// The result of [`map`].
#[derive(Clone, Debug)]
pub struct MapReport {
    pub vary: Vec<String>,
    /// Grid values per varied parameter.
    pub axes: Vec<Vec<f64>>,
    /// Row-major with the first parameter fastest: point `j · n₀ + i` at `(axes[0][i],
    /// axes[1][j])`.
    pub points: Vec<MapPoint>,
    /// Every parameter's value away from the varied ones (the nominal values).
    pub others: Vec<(String, f64)>,
    /// The grid point with the largest lower bound.
    pub best: Option<usize>,
    pub region: IntervalBox,
    pub elapsed_s: f64,
}

fn axis(range: [f64; 2], n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![0.5 * (range[0] + range[1])];
    }
    (0..n)
        .map(|i| {
            if i == n - 1 {
                range[1]
            } else {
                range[0] + (range[1] - range[0]) * (i as f64) / ((n - 1) as f64)
            }
        })
        .collect()
}

/// The certified objective on the grid; `progress(done, total)` after each point.
pub fn map(
    design: &Design,
    opts: &MapOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MapReport, DesignError> {
    let start = Instant::now();
    let bad = |s: String| DesignError::Objective(s);
    if opts.vary.is_empty() || opts.vary.len() > 2 {
        return Err(bad("vary one or two parameters".into()));
    }
    if opts.steps.len() != opts.vary.len() || opts.steps.iter().any(|&n| n == 0 || n > 1000) {
        return Err(bad(
            "give one number of steps (1 to 1000) per varied parameter".into(),
        ));
    }
    if !(opts.tol.is_finite() && opts.tol > 0.0) {
        return Err(bad(format!(
            "the tolerance must be > 0 mm, got {}",
            opts.tol
        )));
    }
    let mut idx = Vec::new();
    for name in &opts.vary {
        let k = design
            .params
            .iter()
            .position(|p| &p.name == name)
            .ok_or_else(|| DesignError::UnknownParameter {
                name: name.clone(),
                family: design.family.name(),
                known: design
                    .params
                    .iter()
                    .filter(|p| p.is_free())
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        if !design.params[k].is_free() {
            return Err(DesignError::Parameter {
                name: name.clone(),
                reason: "it is fixed in the design file; give it a range [lo, hi] to vary it"
                    .into(),
            });
        }
        if idx.contains(&k) {
            return Err(bad(format!("{name} is varied twice")));
        }
        idx.push(k);
    }
    let region = design.region()?;
    let axes: Vec<Vec<f64>> = idx
        .iter()
        .zip(&opts.steps)
        .map(|(&k, &n)| axis(design.params[k].range, n))
        .collect();
    let total: usize = opts.steps.iter().product();
    let nominal = design.nominal();
    let done = AtomicUsize::new(0);
    let point = |p: usize| -> Result<MapPoint, DesignError> {
        let mut d = nominal.clone();
        let mut values = Vec::with_capacity(idx.len());
        let mut rest = p;
        for (a, &k) in axes.iter().zip(&idx) {
            let v = a[rest % a.len()];
            rest /= a.len();
            d[k] = v;
            values.push(v);
        }
        let out = if design.meets(&d) {
            let ev = if design.objective.kind == ObjectiveKind::TotalWorkspaceVolume {
                super::volume::member(design, &region, &d)?.0
            } else {
                evaluate(design, &region, &d, opts.tol, opts.cancel.clone())?.0
            };
            MapPoint {
                values,
                bracket: Some([ev.lo, ev.hi]),
                converged: ev.converged,
            }
        } else {
            MapPoint {
                values,
                bracket: None,
                converged: true,
            }
        };
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        Ok(out)
    };
    let grid: Vec<usize> = (0..total).collect();
    let points: Vec<MapPoint> = match opts.exchange.as_deref() {
        None => grid
            .par_iter()
            .map(|&p| point(p))
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<_, _>>()?,
        // Errors as their messages: each process's results go to the others.
        Some(x) => share_map(Some(x), &grid, |&p| point(p).map_err(|e| e.to_string()))
            .into_iter()
            .collect::<Result<_, _>>()
            .map_err(DesignError::Objective)?,
    };
    let best = (0..points.len())
        .filter(|&i| points[i].bracket.is_some())
        .max_by(|&a, &b| {
            let lo = |i: usize| points[i].bracket.map_or(f64::NEG_INFINITY, |b| b[0]);
            lo(a).total_cmp(&lo(b)).then(b.cmp(&a))
        });
    let others = design
        .params
        .iter()
        .enumerate()
        .filter(|(k, _)| !idx.contains(k))
        .map(|(k, p)| (p.name.clone(), nominal[k]))
        .collect();
    Ok(MapReport {
        vary: opts.vary.clone(),
        axes,
        points,
        others,
        best,
        region,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
