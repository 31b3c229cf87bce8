//! The certified global maximum of the MSFS over a family: branch and bound over centre ×
//! design boxes ([`super::bound`] gives each node's upper bound), lower bounds from the
//! certified MSFS of member designs.

use super::bound::{mid, Bounder, Worst};
use super::file::{Design, DesignError, DesignOrientation, ObjectiveKind};
use crate::model::{Model, MsfsReport};
use crate::msfs::MsfsOptions;
use crate::robot::Robot;
use crate::set_predicates::SetMode;
use gough_core::ball::{share_map, Exchange};
use gough_core::IntervalBox;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Nodes split per round (fixed, so that the search does not depend on the thread count).
const BATCH: usize = 32;
/// Nodes between two scheduled member evaluations, at first (then a quarter of the nodes so
/// far, at most `MAX_EVAL_GAP`: a few seconds of nodes per member MSFS).
const FIRST_EVAL: u64 = 32;
const MAX_EVAL_GAP: u64 = 20_000;
/// Best-bound nodes whose polished members are candidates at an evaluation.
const CANDIDATE_NODES: usize = 4;
/// Smallest MSFS tolerance used for a member (mm).
const MIN_MSFS_TOL: f64 = 1e-9;

/// Options of [`optimize`].
#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// Stop when `hi − lo ≤ max(tol · hi, abs_tol)`.
    pub tol: f64,
    pub abs_tol: f64,
    /// Nodes (centre × design boxes) budget.
    pub max_boxes: u64,
    pub time_limit: Option<Duration>,
    pub cancel: Option<Arc<AtomicBool>>,
    /// The processes of a distributed search (e.g. MPI ranks; `None`: this process alone):
    /// each runs the same search, the bounds of each batch of nodes, the candidates and each
    /// member's MSFS are shared out, and the time limit and `cancel` stop every process at the
    /// same node.
    pub exchange: Option<Arc<dyn Exchange>>,
}

impl OptimizeOptions {
    /// Why a search that processed `nodes` since `start` must stop (a budget), if it must.
    pub(super) fn budget_stop(&self, nodes: u64, start: Instant) -> Option<String> {
        let stop = self.local_stop(nodes, start);
        match &self.exchange {
            // Asked of every process at the same node: the same answer on each.
            Some(x) if x.any(stop.is_some()) => {
                Some(stop.unwrap_or_else(|| "stopped at the time limit or on request".into()))
            }
            Some(_) => None,
            None => stop,
        }
    }

    fn local_stop(&self, nodes: u64, start: Instant) -> Option<String> {
        if nodes >= self.max_boxes {
            Some(format!("stopped at the node budget ({})", self.max_boxes))
        } else if self.time_limit.is_some_and(|t| start.elapsed() >= t) {
            Some("stopped at the time limit".into())
        } else if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
        {
            Some("stopped on request".into())
        } else {
            None
        }
    }
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            tol: 1e-3,
            abs_tol: 0.0,
            max_boxes: 2_000_000,
            time_limit: None,
            cancel: None,
            exchange: None,
        }
    }
}

/// A member's certified objective.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Every parameter.
    pub design: Vec<f64>,
    /// Proved: the member admits a ball of radius `lo` (0 when it admits none).
    pub lo: f64,
    /// No ball of the member is larger.
    pub hi: f64,
    pub converged: bool,
}

/// The search's state, for progress reports.
#[derive(Clone, Copy, Debug)]
pub struct OptimizeProgress {
    pub lo: f64,
    pub hi: f64,
    pub nodes: u64,
    pub open: usize,
    pub evaluations: u64,
}

/// The certified result of the optimum member: its MSFS, or its workspace paving.
#[derive(Clone, Debug, serde::Serialize)]
#[serde(untagged)]
pub enum Optimum {
    Msfs(Box<MsfsReport>),
    Volume(Box<crate::model::PavingReport>),
}

/// The result of [`optimize`].
#[derive(Clone, Debug)]
pub struct OptimizeReport {
    /// The certified objective of `design`.
    pub lo: f64,
    /// No member of the family has a larger objective.
    pub hi: f64,
    pub converged: bool,
    /// Why the search stopped early (a budget), when it did.
    pub stop: Option<String>,
    /// The best member found (every parameter).
    pub design: Vec<f64>,
    pub robot: Robot,
    /// The certified result of `robot` (its lower bound is `lo`).
    pub optimum: Optimum,
    /// The nominal member's objective (when it meets the design constraints).
    pub nominal: Option<Evaluation>,
    /// Every member evaluated, in order.
    pub evaluated: Vec<Evaluation>,
    pub region: IntervalBox,
    pub nodes: u64,
    pub open: usize,
    pub elapsed_s: f64,
}

/// The certified MSFS of the member `d`.
pub fn evaluate(
    design: &Design,
    region: &IntervalBox,
    d: &[f64],
    tol: f64,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<(Evaluation, MsfsReport), DesignError> {
    evaluate_with(design, region, d, tol, cancel, None)
}

/// [`evaluate`] on the processes of `exchange` (see [`MsfsOptions::exchange`]).
pub fn evaluate_with(
    design: &Design,
    region: &IntervalBox,
    d: &[f64],
    tol: f64,
    cancel: Option<Arc<AtomicBool>>,
    exchange: Option<Arc<dyn Exchange>>,
) -> Result<(Evaluation, MsfsReport), DesignError> {
    evaluate_on(design, region, d, tol, cancel, exchange, 1)
}

/// [`evaluate_with`] on `threads` workers (the result does not depend on it).
fn evaluate_on(
    design: &Design,
    region: &IntervalBox,
    d: &[f64],
    tol: f64,
    cancel: Option<Arc<AtomicBool>>,
    exchange: Option<Arc<dyn Exchange>>,
    threads: usize,
) -> Result<(Evaluation, MsfsReport), DesignError> {
    let robot = design.robot_at(d)?;
    let model = match &design.objective.orientation {
        DesignOrientation::Point(o) => Model::new(robot, o.clone(), Some(*region))?,
        DesignOrientation::Set(s) => {
            Model::with_orientation_set(robot, *s, SetMode::Total, Some(*region))?
        }
    };
    let rep = model.msfs(&MsfsOptions {
        tol,
        ball_in_region: design.objective.ball_in_region,
        threads,
        cancel,
        exchange,
        ..MsfsOptions::default()
    })?;
    let (lo, hi) = match rep.radius() {
        Some(r) => (r.lo.max(0.0), r.hi.unwrap_or(f64::INFINITY)),
        None => (0.0, upper_of(&rep).max(0.0)),
    };
    let ev = Evaluation {
        design: d.to_vec(),
        lo,
        hi,
        converged: rep.converged(),
    };
    Ok((ev, rep))
}

fn upper_of(rep: &MsfsReport) -> f64 {
    match &rep.result {
        crate::model::MsfsResult::Certified(c) => c.radius_upper_bound.unwrap_or(0.0),
        crate::model::MsfsResult::Paper(_) => f64::INFINITY,
    }
}

/// A heap entry: the largest bound first, then the older entry (smaller id).
pub(super) struct Ranked<T> {
    pub ub: f64,
    pub id: u64,
    pub item: T,
}
impl<T> PartialEq for Ranked<T> {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl<T> Eq for Ranked<T> {}
impl<T> PartialOrd for Ranked<T> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for Ranked<T> {
    fn cmp(&self, o: &Self) -> Ordering {
        self.ub.total_cmp(&o.ub).then(o.id.cmp(&self.id))
    }
}

/// A node: centre × design bounds, split coordinate, worst angles.
struct Cell {
    x: Vec<[f64; 2]>,
    split: usize,
    worst: Worst,
}
type Node = Ranked<Cell>;

/// A child: its bounds, bound, split coordinate and worst angles.
type Child = (Vec<[f64; 2]>, f64, usize, Worst);

/// The certified global maximum of the design's MSFS objective over its family.
pub fn optimize(
    design: &Design,
    opts: &OptimizeOptions,
    progress: &mut dyn FnMut(&OptimizeProgress),
) -> Result<OptimizeReport, DesignError> {
    if !(opts.tol.is_finite() && opts.tol >= 0.0 && opts.abs_tol.is_finite() && opts.abs_tol >= 0.0)
        || (opts.tol == 0.0 && opts.abs_tol == 0.0)
    {
        return Err(DesignError::Objective(format!(
            "the tolerances must be finite and >= 0, not both 0 (tol {}, abs_tol {})",
            opts.tol, opts.abs_tol
        )));
    }
    if design.objective.kind == ObjectiveKind::TotalWorkspaceVolume {
        return super::volume::optimize_volume(design, opts, progress);
    }
    let start = Instant::now();
    let region = design.region()?;
    let rb = region.bounds();
    let rarr = [[rb[0].0, rb[0].1], [rb[1].0, rb[1].1], [rb[2].0, rb[2].1]];
    let bounder = Bounder::new(design, rarr);
    let tol_eff = |hi: f64| opts.abs_tol.max(opts.tol * hi.abs());
    let mut evaluated: Vec<Evaluation> = Vec::new();
    let mut best: Option<(Evaluation, MsfsReport)> = None;
    let eval = |d: &[f64],
                hi: f64,
                evaluated: &mut Vec<Evaluation>,
                best: &mut Option<(Evaluation, MsfsReport)>| {
        let tol = (tol_eff(hi) / 4.0).max(MIN_MSFS_TOL);
        // Members are certified one at a time, each on every worker of the search.
        let (ev, rep) = evaluate_on(
            design,
            &region,
            d,
            tol,
            opts.cancel.clone(),
            opts.exchange.clone(),
            rayon::current_num_threads(),
        )?;
        evaluated.push(ev.clone());
        match best {
            Some((b, _)) if ev.lo <= b.lo => {
                // The same member again: keep the better lower and the better upper bound.
                if b.design == ev.design {
                    b.hi = b.hi.min(ev.hi);
                }
            }
            _ => *best = Some((ev, rep)),
        }
        Ok::<(), DesignError>(())
    };
    let meets = |d: &[f64]| design.meets(d);

    if bounder.free.is_empty() {
        // One member: its certified MSFS is the answer.
        let d = design.nominal();
        if !meets(&d) {
            return Err(DesignError::Unsupported(
                "the only member of the family does not meet the design constraints".into(),
            ));
        }
        let tol = if opts.abs_tol > 0.0 {
            opts.abs_tol
        } else {
            MsfsOptions::default().tol
        };
        let (ev, msfs) = evaluate_with(
            design,
            &region,
            &d,
            tol,
            opts.cancel.clone(),
            opts.exchange.clone(),
        )?;
        let (mut lo, mut hi) = (ev.lo, ev.hi);
        let converged = msfs.converged() && hi - lo <= tol_eff(hi).max(tol);
        if lo > hi {
            (lo, hi) = (hi, lo);
        }
        let robot = design.robot_at(&d)?;
        progress(&OptimizeProgress {
            lo,
            hi,
            nodes: 0,
            open: 0,
            evaluations: 1,
        });
        return Ok(OptimizeReport {
            lo,
            hi,
            converged,
            stop: (!converged).then(|| "the member's MSFS stopped on a budget".into()),
            design: d,
            robot,
            optimum: Optimum::Msfs(Box::new(msfs)),
            nominal: Some(ev.clone()),
            evaluated: vec![ev],
            region,
            nodes: 0,
            open: 0,
            elapsed_s: start.elapsed().as_secs_f64(),
        });
    }
    let exchange = opts.exchange.as_deref();
    let root_x = bounder.root();
    let root = bounder.bound(&root_x, &[[0.0; 3]; 12], true);
    let nominal_d = design.nominal();
    let mut nominal = None;
    if meets(&nominal_d) {
        eval(&nominal_d, root.ub.max(0.0), &mut evaluated, &mut best)?;
        nominal = evaluated.last().cloned();
    }
    let mut heap = BinaryHeap::new();
    let mut next_id = 1u64;
    let lo_of = |b: &Option<(Evaluation, MsfsReport)>| b.as_ref().map_or(0.0, |(e, _)| e.lo);
    if root.ub > lo_of(&best) {
        heap.push(Node {
            id: 0,
            ub: root.ub,
            item: Cell {
                x: root_x,
                split: root.split,
                worst: root.worst,
            },
        });
    }
    let mut nodes = 1u64;
    let mut next_eval = FIRST_EVAL;
    let mut stop = None;
    loop {
        let lo = lo_of(&best);
        let hi = heap.peek().map_or(lo, |n: &Node| n.ub.max(lo)).max(0.0);
        let evaluations = evaluated.len() as u64;
        progress(&OptimizeProgress {
            lo,
            hi,
            nodes,
            open: heap.len(),
            evaluations,
        });
        if hi - lo <= tol_eff(hi) || heap.is_empty() {
            break;
        }
        if let Some(s) = opts.budget_stop(nodes, start) {
            stop = Some(s);
            break;
        }
        if nodes >= next_eval {
            next_eval = nodes + (nodes / 4).clamp(FIRST_EVAL, MAX_EVAL_GAP);
            // The incumbent certified to a tolerance set by an earlier, larger `hi`: certify
            // it again to the current one when its own bracket holds the search back.
            if let Some((b, _)) = &best {
                if b.converged
                    && b.hi + tol_eff(hi) >= hi
                    && b.hi - b.lo > 0.5 * tol_eff(hi)
                    && b.hi - b.lo > 2.0 * MIN_MSFS_TOL
                {
                    let d = b.design.clone();
                    eval(&d, hi, &mut evaluated, &mut best)?;
                    continue;
                }
            }
            // Candidates: the best-bound nodes polished, and the incumbent improved.
            let mut tops = Vec::with_capacity(CANDIDATE_NODES);
            while tops.len() < CANDIDATE_NODES {
                match heap.pop() {
                    Some(n) => tops.push(n),
                    None => break,
                }
            }
            let mut cands: Vec<(Vec<f64>, f64)> = share_map(exchange, &tops, |n| {
                bounder.polish(&n.item.x, &n.item.worst)
            });
            if let (Some((b, rep)), Some(top)) = (&best, tops.first()) {
                if let Some(c) = rep.center() {
                    cands.push(bounder.improve(&b.design, c, &top.item.worst));
                }
            }
            heap.extend(tops);
            let pick = cands
                .into_iter()
                .filter(|(d, _)| !evaluated.iter().any(|e| &e.design == d))
                .fold(None::<(Vec<f64>, f64)>, |acc, c| match acc {
                    Some(a) if a.1 >= c.1 => Some(a),
                    _ => Some(c),
                });
            if let Some((d, est)) = pick {
                if est > lo + 0.1 * tol_eff(hi) && meets(&d) {
                    eval(&d, hi, &mut evaluated, &mut best)?;
                    continue;
                }
            }
        }
        let mut batch = Vec::with_capacity(BATCH);
        while batch.len() < BATCH {
            match heap.pop() {
                Some(n) if n.ub > lo => batch.push(n),
                Some(_) => heap.clear(),
                None => break,
            }
        }
        let bounder = &bounder;
        let children: Vec<Child> = share_map(exchange, &batch, |n| {
            let (k, x0) = (n.item.split, &n.item.x);
            let c = mid(x0[k]);
            let halves = if c > x0[k][0] && c < x0[k][1] {
                vec![[x0[k][0], c], [c, x0[k][1]]]
            } else {
                Vec::new()
            };
            halves
                .into_iter()
                .map(|h| {
                    let mut x = x0.clone();
                    x[k] = h;
                    let b = bounder.bound(&x, &n.item.worst, false);
                    (x, b.ub, b.split, b.worst)
                })
                .collect::<Vec<Child>>()
        })
        .into_iter()
        .flatten()
        .collect();
        nodes += children.len() as u64;
        let lo = lo_of(&best);
        for (x, ub, split, worst) in children {
            if ub > lo {
                heap.push(Node {
                    id: next_id,
                    ub,
                    item: Cell { x, split, worst },
                });
                next_id += 1;
            }
        }
    }
    let lo = lo_of(&best);
    let hi = heap.peek().map_or(lo, |n| n.ub.max(lo)).max(0.0);
    let converged = stop.is_none() && hi - lo <= tol_eff(hi);
    let (ev, msfs) = match best {
        Some(b) => b,
        None => {
            return Err(DesignError::Unsupported(
                "no member of the family meets the design constraints at a point tried; \
                 loosen [constraints]"
                    .into(),
            ))
        }
    };
    let robot = design.robot_at(&ev.design)?;
    Ok(OptimizeReport {
        lo,
        hi,
        converged,
        stop,
        design: ev.design,
        robot,
        optimum: Optimum::Msfs(Box::new(msfs)),
        nominal,
        evaluated,
        region,
        nodes,
        open: heap.len(),
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
