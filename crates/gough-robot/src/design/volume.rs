//! The workspace-volume objective at one orientation or over an orientation set (the total
//! orientation workspace): branch and bound over design boxes.
//!
//! For a box D of designs, the robot whose values range over the hulls of the enclosed joints
//! and strokes is a family containing every member of D; its paving's outer boxes are outside
//! every member's workspace, so `vol(Inner ∪ Boundary ∪ Pending)` of that paving bounds every
//! member's volume from above. A member's volume is at least its own paving's `vol(Inner)`.
//! Over a set S the pavings are of the total orientation workspace: the hull family's outer
//! boxes miss `⋃_R ⋂_{Q ∈ S} W_R(Q)`, so the bound holds for every member's total workspace.
//! The bracket cannot be narrower than the pavings' boundary layers at `eps`.

use super::file::{Design, DesignError, DesignOrientation};
use super::optimize::{
    Evaluation, OptimizeOptions, OptimizeProgress, OptimizeReport, Optimum, Ranked,
};
use crate::model::{Model, PavingOptions, PavingReport, PavingTarget};
use crate::predicates::WorkspaceMethod;
use crate::robot::{Leg, LegBounds, Robot};
use crate::set_predicates::SetMode;
use gough_core::ball::share_map;
use gough_core::{Discard, Interval, IntervalBox};
use rayon::prelude::*;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Design boxes split per round.
const BATCH: usize = 2;
/// Relative width (to its range) below which a design coordinate is not split.
const MIN_REL_WIDTH: f64 = 1e-6;

fn paving(
    robot: Robot,
    design: &Design,
    region: &IntervalBox,
) -> Result<PavingReport, DesignError> {
    let model = match &design.objective.orientation {
        DesignOrientation::Point(o) => Model::new(robot, o.clone(), Some(*region))?,
        DesignOrientation::Set(s) => {
            Model::with_orientation_set(robot, *s, SetMode::Total, Some(*region))?
        }
    };
    let opts = PavingOptions {
        eps: design.objective.eps,
        threads: 1,
        ..PavingOptions::new(PavingTarget::Workspace(WorkspaceMethod::Contract))
    };
    Ok(model.pave(&opts, &mut Discard)?)
}

/// Upper bound of the volume over the design box `d`: the paving of the hull family.
fn upper(design: &Design, region: &IntervalBox, d: &[Interval]) -> Result<f64, DesignError> {
    let g = design.geometry(d, &[]);
    let hull = |v: &[Interval]| -> Vec<[f64; 2]> { v.iter().map(|x| [x.inf(), x.sup()]).collect() };
    let legs: Vec<Leg> = (0..6)
        .map(|i| {
            let (a, b, s) = (hull(&g.a[i]), hull(&g.b[i]), hull(&g.rho[i]));
            let mut l = Leg::exact(
                [0, 1, 2].map(|k| 0.5 * (a[k][0] + a[k][1])),
                [0, 1, 2].map(|k| 0.5 * (b[k][0] + b[k][1])),
                [0.5 * (s[0][0] + s[0][1]), 0.5 * (s[1][0] + s[1][1])],
            );
            l.bounds = Some(LegBounds {
                base: [a[0], a[1], a[2]],
                platform: [b[0], b[1], b[2]],
                stroke: [s[0], s[1]],
            });
            l
        })
        .collect();
    match Robot::from_legs(design.name.clone(), legs, true) {
        Ok(r) => Ok(paving(r, design, region)?.volume.inner_plus_boundary),
        // The hull family is not a valid robot file (e.g. two legs' joint boxes meet): the
        // region's volume is a bound.
        Err(_) => Ok(region.volume().sup()),
    }
}

/// A member's certified volume bracket and its paving.
pub(super) fn member(
    design: &Design,
    region: &IntervalBox,
    d: &[f64],
) -> Result<(Evaluation, PavingReport), DesignError> {
    let rep = paving(design.robot_at(d)?, design, region)?;
    Ok((
        Evaluation {
            design: d.to_vec(),
            lo: rep.volume.inner,
            hi: rep.volume.inner_plus_boundary,
            converged: rep.converged,
        },
        rep,
    ))
}

/// A design box; `final_`: its bound is within 1.5 × the bracket width of its midpoint
/// member's lower bound, so splitting it cannot narrow the bracket at this eps.
struct Cell {
    d: Vec<Interval>,
    final_: bool,
}
type Node = Ranked<Cell>;

/// A design box's evaluation (none when no member meets the constraints): its bound, whether
/// it is final, and its midpoint member's certified volume (what crosses between processes).
#[derive(serde::Serialize, serde::Deserialize)]
struct Made {
    ub: f64,
    final_: bool,
    ev: Option<(Evaluation, PavingReport)>,
}

/// The certified maximum of the workspace volume over the family.
pub(super) fn optimize_volume(
    design: &Design,
    opts: &OptimizeOptions,
    progress: &mut dyn FnMut(&OptimizeProgress),
) -> Result<OptimizeReport, DesignError> {
    let start = Instant::now();
    let region = design.region()?;
    let free = design.free();
    let tol_eff = |hi: f64| opts.abs_tol.max(opts.tol * hi.abs());
    let mid_of = |d: &[Interval]| -> Vec<f64> { d.iter().map(|x| x.mid()).collect() };
    let mut evaluated = Vec::new();
    let mut best: Option<(Evaluation, PavingReport)> = None;
    fn take(
        ev: Evaluation,
        rep: PavingReport,
        evaluated: &mut Vec<Evaluation>,
        best: &mut Option<(Evaluation, PavingReport)>,
    ) {
        evaluated.push(ev.clone());
        if best.as_ref().is_none_or(|(b, _)| ev.lo > b.lo) {
            *best = Some((ev, rep));
        }
    }
    let nominal_d = design.nominal();
    let mut nominal = None;
    if design.meets(&nominal_d) {
        let (ev, rep) = member(design, &region, &nominal_d)?;
        nominal = Some(ev.clone());
        take(ev, rep, &mut evaluated, &mut best);
    }
    let root = design.range_box();
    let make = |d: &[Interval]| -> Result<Option<Made>, DesignError> {
        let held = design.constraints_hold(&design.geometry(d, &[]));
        if held == Some(false) {
            return Ok(None);
        }
        let ub = upper(design, &region, d)?;
        let m = mid_of(d);
        let ev = if design.meets(&m) {
            Some(member(design, &region, &m)?)
        } else {
            None
        };
        let narrow = free.iter().all(|&k| {
            let r = design.params[k].range;
            d[k].wid() <= MIN_REL_WIDTH * (r[1] - r[0])
        });
        let final_ = narrow
            || ev
                .as_ref()
                .is_some_and(|(e, _)| held == Some(true) && ub - e.lo <= 1.5 * (e.hi - e.lo));
        Ok(Some(Made { ub, final_, ev }))
    };
    let node = |d: Vec<Interval>, m: &Made, id: u64| Node {
        id,
        ub: m.ub,
        item: Cell {
            d,
            final_: m.final_,
        },
    };
    let mut heap = BinaryHeap::new();
    let mut next_id = 1u64;
    if let Some(m) = make(&root)? {
        heap.push(node(root, &m, 0));
        if let Some((e, r)) = m.ev {
            take(e, r, &mut evaluated, &mut best);
        }
    }
    let mut nodes = 1u64;
    let mut stop = None;
    let lo_of = |b: &Option<(Evaluation, PavingReport)>| b.as_ref().map_or(0.0, |(e, _)| e.lo);
    loop {
        let lo = lo_of(&best);
        let hi = heap.peek().map_or(lo, |n: &Node| n.ub.max(lo));
        progress(&OptimizeProgress {
            lo,
            hi,
            nodes,
            open: heap.len(),
            evaluations: evaluated.len() as u64,
        });
        if hi - lo <= tol_eff(hi) || heap.is_empty() {
            break;
        }
        if heap.peek().is_some_and(|n| n.item.final_) {
            stop = Some(format!(
                "the bracket is limited by the pavings' boundary layers at eps {} mm (a \
                 smaller objective.eps narrows it)",
                design.objective.eps
            ));
            break;
        }
        if let Some(s) = opts.budget_stop(nodes, start) {
            stop = Some(s);
            break;
        }
        let mut batch = Vec::new();
        while batch.len() < BATCH {
            match heap.pop() {
                Some(n) if n.ub > lo && !n.item.final_ => batch.push(n),
                Some(n) => {
                    heap.push(n);
                    break;
                }
                None => break,
            }
        }
        let halves: Vec<Vec<Interval>> = batch
            .iter()
            .flat_map(|n| {
                let k = free
                    .iter()
                    .copied()
                    .max_by(|&a, &b| {
                        let rel = |k: usize| {
                            let r = design.params[k].range;
                            n.item.d[k].wid() / (r[1] - r[0])
                        };
                        rel(a).total_cmp(&rel(b))
                    })
                    .expect("a free parameter");
                let c = n.item.d[k].mid();
                let mut l = n.item.d.clone();
                let mut r = n.item.d.clone();
                l[k] = gough_core::iv(n.item.d[k].inf(), c);
                r[k] = gough_core::iv(c, n.item.d[k].sup());
                [l, r]
            })
            .collect();
        let made: Vec<Option<Made>> = match opts.exchange.as_deref() {
            None => halves
                .par_iter()
                .map(|d| make(d))
                .collect::<Result<Vec<_>, _>>()?,
            // Shared out: each process evaluates its share of the boxes (errors as their
            // messages).
            Some(x) => share_map(Some(x), &halves, |d| make(d).map_err(|e| e.to_string()))
                .into_iter()
                .collect::<Result<Vec<_>, _>>()
                .map_err(DesignError::Objective)?,
        };
        nodes += made.len() as u64;
        for (d, m) in halves.into_iter().zip(made) {
            let Some(m) = m else { continue };
            let n = node(d, &m, next_id);
            next_id += 1;
            if let Some((e, r)) = m.ev {
                take(e, r, &mut evaluated, &mut best);
            }
            if n.ub > lo_of(&best) {
                heap.push(n);
            }
        }
    }
    let lo = lo_of(&best);
    let hi = heap.peek().map_or(lo, |n| n.ub.max(lo));
    let converged = stop.is_none() && hi - lo <= tol_eff(hi);
    let (ev, rep) = best.ok_or_else(|| {
        DesignError::Unsupported(
            "no member of the family meets the design constraints at a point tried; loosen \
             [constraints]"
                .into(),
        )
    })?;
    Ok(OptimizeReport {
        lo,
        hi,
        converged,
        stop,
        robot: design.robot_at(&ev.design)?,
        design: ev.design,
        optimum: Optimum::Volume(Box::new(rep)),
        nominal,
        evaluated,
        region,
        nodes,
        open: heap.len(),
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
