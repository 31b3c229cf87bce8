//! The paper's method: Alg. A paves the workspace and det J = 0, Alg. C (re-centred Alg. B)
//! runs over the boundary boxes.

use super::certify::c3;
use super::problem::{grown, CoverSink, MsfsError};
use crate::predicates::{Singularity, Workspace};
use gough_core::ball::alg_c;
use gough_core::{pave, IntervalBox, Order, PaveOptions, SepFromTest, Sink, Status};

/// Box budget of each Alg. A paving.
const PAPER_MAX_BOXES: u64 = 50_000_000;
/// Most guess boxes of Alg. C.
const ALG_C_MAX_ITER: usize = 50;

/// Keeps Boundary boxes and the largest Inner box with its centre in the region.
struct PaperSink {
    boundary: Vec<IntervalBox>,
    best_inner: Option<(IntervalBox, f64)>,
    region: IntervalBox,
    /// Some Inner box meets the region.
    inner_in_region: bool,
}
impl Sink for PaperSink {
    fn push(&mut self, b: &IntervalBox, s: Status, _d: u32) {
        if s == Status::Inner && b.intersects(&self.region) {
            self.inner_in_region = true;
        }
        match s {
            Status::Boundary | Status::Pending => self.boundary.push(*b),
            Status::Inner if self.region.contains_point(&b.midpoint()) => {
                let v = b.volume().mid();
                if self.best_inner.is_none_or(|(_, bv)| v > bv) {
                    self.best_inner = Some((*b, v));
                }
            }
            _ => {}
        }
    }
}

/// Result of the paper's Alg. A + B + C.
#[derive(Clone, Debug)]
pub struct PaperMsfs {
    pub center: [f64; 3],
    /// `r_f`: lower bound of the interval distance to the boundary boxes.
    pub radius: f64,
    /// Guess boxes (Alg. C iterations).
    pub guesses: Vec<IntervalBox>,
    /// Boundary boxes used (workspace + singularity).
    pub boundary_boxes: usize,
    /// Whether the centre is proved inside W (the paper's distance is meaningless outside).
    pub center_in_workspace: Option<bool>,
}

/// The paper's method: Alg. A (plain tests) paves the workspace and det J = 0 over the region
/// grown by the radius bound, then Alg. C (re-centred Alg. B) runs from `guess` (default: a
/// cube of side twice the radius bound around the largest inner box).
pub fn paper_msfs(
    ws: &Workspace,
    sing: &Singularity,
    region: &IntervalBox,
    eps: f64,
    guess: Option<IntervalBox>,
    threads: usize,
) -> Result<PaperMsfs, MsfsError> {
    let bound = ws.robot.max_ball_bound();
    let d = grown(ws, region, bound)?.ok_or(MsfsError::NoWorkspace)?;
    let popts = PaveOptions {
        eps,
        order: Order::DepthFirst,
        max_boxes: Some(PAPER_MAX_BOXES),
        time_budget: None,
        threads,
        runner: None,
        split_levels: 1,
    };
    let mut wsink = PaperSink {
        boundary: Vec::new(),
        best_inner: None,
        region: *region,
        inner_in_region: false,
    };
    pave(&d, &SepFromTest(ws), &popts, &mut wsink).map_err(|e| MsfsError::Pave(e.to_string()))?;
    let mut ssink = CoverSink(Vec::new(), None, None);
    pave(&d, &SepFromTest(sing), &popts, &mut ssink).map_err(|e| MsfsError::Pave(e.to_string()))?;
    if wsink.boundary.is_empty() && !wsink.inner_in_region {
        // Every box near the region is proved outside W.
        return Err(MsfsError::NoWorkspace);
    }
    let mut boundary = wsink.boundary;
    boundary.extend(ssink.0);
    let guess = match guess {
        Some(g) => g,
        None => {
            let best = wsink.best_inner.map_or_else(|| c3(region), |(b, _)| c3(&b));
            let g: Vec<(f64, f64)> = best.iter().map(|&v| (v - bound, v + bound)).collect();
            IntervalBox::from_bounds(&g).map_err(|_| MsfsError::Region)?
        }
    };
    let r = alg_c(&boundary, &guess, region, eps, ALG_C_MAX_ITER);
    let center = [r.center[0], r.center[1], r.center[2]];
    Ok(PaperMsfs {
        center,
        radius: r.radius,
        guesses: r.guesses,
        boundary_boxes: boundary.len(),
        center_in_workspace: ws.contains_point(center),
    })
}
