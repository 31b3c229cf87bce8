//! The certified MSFS: the [`BallProblem`] of the robot and [`certified_msfs`].

use super::certify::{c3, has_proved_zero, project, zero_toward, NoZeroTest};
use super::limits::{LimitKind, Limits, BOX_DISTANCE_BUDGET, DISTANCE_BUDGET};
use super::robust::FamilyShells;
use crate::cubic::DetCubic;
use crate::orientation::Orientation;
use crate::predicates::Workspace;
use gough_core::ball::{
    dist_range, free_radius, maximize_resumable, start_boxes, BallProver, BoxGrid, Eval, Exchange,
    Layered, ProofStats, SearchOptions, SearchRun, SearchState, SharedBallProblem, WitnessSet,
    Witnesses,
};
use gough_core::{
    iv, pave, point, Flow, Interval, IntervalBox, Order, PaveOptions, SepFromTest, Sink, Status,
    Test, Verdict,
};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering as AtomicOrdering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use thiserror::Error;

/// The cover paving stops at width `max(bound / COVER_EPS_DIV, COVER_EPS_MIN)` (bound: the
/// robot's largest ball radius).
pub(super) const COVER_EPS_DIV: f64 = 8.0;
pub(super) const COVER_EPS_MIN: f64 = 1e-3;
/// Default budget of boxes over all ball proofs.
pub const DEFAULT_MAX_PROOF_BOXES: u64 = 20_000_000;
/// Box budget of the cover paving.
pub(super) const COVER_MAX_BOXES: u64 = 20_000_000;
/// Grid cells of the cover and of the witnesses are this many cover widths.
pub(super) const CELLS_PER_EPS: f64 = 2.0;
/// Undecided boxes one ball proof may meet.
pub(super) const PROOF_BUDGET: u32 = 200_000;
/// Undecided boxes one ball proof of a family may meet: without the closest-zero exclusion
/// (not valid over a family) a proof near the singular surface ends on its budget.
pub(super) const FAMILY_PROOF_BUDGET: u32 = 5_000;
/// Default budget of boxes over all the ball proofs of a family
/// ([`MsfsOptions::family_max_proof_boxes`]): each box costs one enclosure per parameter.
pub const FAMILY_MAX_PROOF_BOXES: u64 = 100_000;
/// Proof work counted for each centre a family's search examines where the singular set is
/// relevant.
pub(super) const FAMILY_POINT_WORK: u64 = 20;
/// A family's ball proofs try radii at least this times the radius under the proved upper
/// bound (a cover proof cannot approach the singular surface as closely as the closest-zero
/// exclusion does).
pub(super) const FAMILY_MARGIN_REL: f64 = 1e-3;
/// Ball proofs stop at boxes narrower than this times `1 + max_k |c_k|`.
pub(super) const PROOF_REL_WIDTH: f64 = 1e-13;
/// The first radius tried is `tol / TRY_BELOW` under the proved upper bound.
pub(super) const TRY_BELOW: f64 = 4.0;
/// A constraint is reported active within `ACTIVE_SLACK · max(hi − lo, tol) + ACTIVE_ABS`.
pub(super) const ACTIVE_SLACK: f64 = 4.0;
pub(super) const ACTIVE_ABS: f64 = 1e-9;
/// The singularity is reported active also within this times `1 + r`.
pub(super) const SING_ACTIVE_REL: f64 = 1e-6;

/// Errors of the MSFS search.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MsfsError {
    #[error("tol must be a positive finite number of mm, got {0}")]
    Tol(f64),
    #[error("the centre region is empty or not 3-dimensional")]
    Region,
    #[error("the workspace does not meet the region")]
    NoWorkspace,
    #[error("internal paving failed: {0}")]
    Pave(String),
    /// The interrupt flag was set while the singular-set cover was computed (nothing to save).
    #[error("interrupted while the singular-set cover was computed")]
    Interrupted,
}

/// What a certified MSFS search changed in its [`Problem`]: with the search's own state, the
/// state a resumed search starts from (the singular-set cover is recomputed, deterministically).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProblemState {
    /// Witnesses added by the search, in order (after those of the cover).
    #[serde(with = "gough_core::state::boxes")]
    pub witnesses: Vec<IntervalBox>,
    /// Ball proofs attempted, succeeded, and the boxes they took.
    pub proofs: u64,
    pub proved: u64,
    pub proof_boxes: u64,
    /// Cover boxes the proofs started from.
    pub started: u64,
}

/// A certified MSFS search between two centre boxes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MsfsState {
    pub search: SearchState,
    pub problem: ProblemState,
}

/// Result of [`certified_msfs_resumable`].
#[derive(Clone, Debug)]
pub enum MsfsRun {
    Finished(Msfs),
    /// The checkpoint hook asked to stop: the state to resume from.
    Suspended(MsfsState),
}

/// Options of [`certified_msfs`].
#[derive(Clone, Debug)]
pub struct MsfsOptions {
    /// Stop when `r_hi − r_lo ≤ tol` (mm).
    pub tol: f64,
    /// Also require `B(c, r) ⊆ R`.
    pub ball_in_region: bool,
    /// Centre boxes budget.
    pub max_boxes: u64,
    /// Worker threads (0 = all cores) of the singular-set cover and of the search (the result
    /// does not depend on it).
    pub threads: usize,
    /// Wall-time budget (the cover paving and the search share it).
    pub time_limit: Option<Duration>,
    /// Set from elsewhere (e.g. on Ctrl-C) to stop as a budget does.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Budget of boxes over all ball proofs (each proof also has its own): near det J ≡ 0
    /// every proof fails at its budget, and this ends the search with the bracket so far.
    pub max_proof_boxes: u64,
    /// The same budget for a family of robots (the smaller of the two applies): a family's
    /// proofs cannot exclude the closest zeros, so near the singular surface of some member
    /// they are slow; a larger budget lets them finish ([`FAMILY_MAX_PROOF_BOXES`] default).
    pub family_max_proof_boxes: u64,
    /// Memory budget (bytes) of the singular-set cover; past it the cover keeps coarser
    /// (Pending) boxes, which the ball proofs then subdivide: slower, never less certain.
    pub max_memory: Option<u64>,
    /// The processes of a distributed search (e.g. MPI ranks; `None`: this process alone):
    /// each runs the same search and they share out the evaluations (see
    /// [`gough_core::ball::Exchange`]); the time budget and `cancel` then apply to the
    /// search only.
    pub exchange: Option<Arc<dyn Exchange>>,
}

impl Default for MsfsOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            ball_in_region: false,
            max_boxes: 2_000_000,
            threads: 0,
            time_limit: None,
            cancel: None,
            max_proof_boxes: DEFAULT_MAX_PROOF_BOXES,
            family_max_proof_boxes: FAMILY_MAX_PROOF_BOXES,
            max_memory: None,
            exchange: None,
        }
    }
}

/// A constraint touching the optimal ball (JSON: tagged by `kind`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Active {
    /// Leg `leg` (1-based) at its minimal length.
    RhoMin {
        leg: usize,
        point: [f64; 3],
        /// Over an orientation set: the orientation at which it touches, Euler angles
        /// `[phi, theta, psi]` in degrees (`Q = Rz(psi)·Ry(theta)·Rx(phi)`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// Leg `leg` (1-based) at its maximal length.
    RhoMax {
        leg: usize,
        point: [f64; 3],
        /// Over an orientation set: the orientation at which it touches (as for `RhoMin`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// The singular surface det J = 0 (the point is a proved-zero box centre).
    Singularity {
        point: [f64; 3],
        /// Over an orientation set: the orientation whose det J = 0 touches (as for `RhoMin`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// The base joint limit of leg `leg` (1-based).
    BaseJoint {
        leg: usize,
        point: [f64; 3],
        /// Over an orientation set: the orientation where the limit touches.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// The platform joint limit of leg `leg` (1-based).
    PlatformJoint {
        leg: usize,
        point: [f64; 3],
        /// Over an orientation set: the orientation where the limit touches.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// Legs `legs[0] < legs[1]` (1-based) touch (leg interference).
    Interference {
        legs: [usize; 2],
        point: [f64; 3],
        /// Over an orientation set: the orientation where the legs touch.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
    /// A face of the region (ball-in-region mode); axis 0..3, `upper` face or lower.
    Region {
        axis: usize,
        upper: bool,
        point: [f64; 3],
        /// Always absent (a face does not depend on the orientation).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        orientation: Option<[f64; 3]>,
    },
}

impl Active {
    /// Text such as `leg 3 at rho_max`.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Active::RhoMin { leg, .. } => format!("leg {leg} at rho_min"),
            Active::RhoMax { leg, .. } => format!("leg {leg} at rho_max"),
            Active::Singularity { .. } => "singularity".into(),
            Active::BaseJoint { leg, .. } => format!("leg {leg} base joint"),
            Active::PlatformJoint { leg, .. } => format!("leg {leg} platform joint"),
            Active::Interference { legs, .. } => {
                format!("legs {}-{} interference", legs[0], legs[1])
            }
            Active::Region { axis, upper, .. } => {
                format!(
                    "region {} {}",
                    ["x", "y", "z"][*axis],
                    if *upper { "max" } else { "min" }
                )
            }
        }
    }
    /// The touching point.
    #[must_use]
    pub fn point(&self) -> [f64; 3] {
        match self {
            Active::RhoMin { point, .. }
            | Active::RhoMax { point, .. }
            | Active::Singularity { point, .. }
            | Active::BaseJoint { point, .. }
            | Active::PlatformJoint { point, .. }
            | Active::Interference { point, .. }
            | Active::Region { point, .. } => *point,
        }
    }
    /// The orientation at which it touches (over an orientation set), Euler angles in degrees.
    #[must_use]
    pub fn orientation(&self) -> Option<[f64; 3]> {
        match self {
            Active::RhoMin { orientation, .. }
            | Active::RhoMax { orientation, .. }
            | Active::Singularity { orientation, .. }
            | Active::BaseJoint { orientation, .. }
            | Active::PlatformJoint { orientation, .. }
            | Active::Interference { orientation, .. }
            | Active::Region { orientation, .. } => *orientation,
        }
    }
}

/// A certified MSFS.
#[derive(Clone, Debug)]
pub struct Msfs {
    /// Proved centre `c*` (None when no admissible centre exists in R).
    pub center: Option<[f64; 3]>,
    /// Proved: `B(c*, lo)` is in W and free of det J = 0.
    pub lo: f64,
    /// Proved: no centre in R admits a radius above `hi`.
    pub hi: f64,
    pub converged: bool,
    /// A budget (boxes, time) or the cancel flag ended the search first.
    pub stopped: bool,
    pub active: Vec<Active>,
    /// Centre boxes processed.
    pub boxes: u64,
    /// Whether det J = 0 meets the workspace near R (false: the singular set is provably
    /// irrelevant and the bracket comes from the closed form alone).
    pub singular_relevant: bool,
    /// Boxes of the cover of `Z ∩ W` near R.
    pub singular_cover: usize,
}

/// Test for the cover: Inner when the box misses `Z ∩ W` (W-outer or det J of one sign).
struct ZinW<'a> {
    ws: &'a Workspace,
    cubic: &'a DetCubic,
    /// For a family: det J of its nominal member.
    nominal: Option<&'a DetCubic>,
}
impl Test for ZinW<'_> {
    fn test(&self, x: &IntervalBox) -> Verdict {
        if self.ws.test(x) == Verdict::Outer {
            return Verdict::Inner;
        }
        if let Some(n) = self.nominal {
            // A family: a zero of the nominal member's enclosure decides Boundary at once.
            if n.bernstein_range(x).contains(0.0) {
                return Verdict::Boundary;
            }
        }
        let e = self.cubic.bernstein_range(x);
        if e.inf() > 0.0 || e.sup() < 0.0 {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

/// Keeps the Boundary and Pending boxes.
/// Keeps the boxes that may meet `Z ∩ W`; stops when the flag is set or the memory budget
/// (bytes) is half used.
pub(super) struct CoverSink(
    pub Vec<IntervalBox>,
    pub Option<Arc<AtomicBool>>,
    pub Option<u64>,
);
impl Sink for CoverSink {
    fn push(&mut self, b: &IntervalBox, s: Status, _d: u32) {
        if matches!(s, Status::Boundary | Status::Pending) {
            self.0.push(*b);
        }
    }
    fn stop(&mut self) -> bool {
        let used = (self.0.capacity() * std::mem::size_of::<IntervalBox>()) as u64;
        self.2.is_some_and(|l| used.saturating_mul(2) > l)
            || self
                .1
                .as_ref()
                .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
    }
}

/// A proved upper bound of every admissible radius: the half-stroke bound, and with
/// `ball_in_region` half the region's narrowest edge (both rounded up).
pub(super) fn radius_cap(ws: &Workspace, region: &IntervalBox, ball_in_region: bool) -> f64 {
    let mut cap = ws.robot.max_ball_bound();
    if ball_in_region {
        for e in region.edges() {
            cap = cap.min(((point(e.sup()) - point(e.inf())) / point(2.0)).sup());
        }
    }
    cap
}

/// The faces of the region `R` within `slack` of the ball `B(c, r)` (ball-in-region mode).
pub(super) fn region_actives(region: &IntervalBox, c: [f64; 3], r: f64, slack: f64) -> Vec<Active> {
    let mut out = Vec::new();
    for (k, e) in region.edges().iter().enumerate() {
        let faces = [
            (false, e.inf(), c[k] - e.inf()),
            (true, e.sup(), e.sup() - c[k]),
        ];
        for (upper, face, gap) in faces {
            if (gap - r).abs() <= slack {
                let mut point = c;
                point[k] = face;
                out.push(Active::Region {
                    axis: k,
                    upper,
                    point,
                    orientation: None,
                });
            }
        }
    }
    out
}

/// Touching constraints of the robust ball `B(c, r)` of a family: per leg, the closest
/// centre of the family at `sup ρ_min` and the farthest at `inf ρ_max` (the worst members).
fn family_actives(f: &FamilyShells, c: [f64; 3], r: f64, slack: f64) -> Vec<Active> {
    let mut out = Vec::new();
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    for i in 0..f.len() {
        let b = f.leg_bounds(i, c);
        let (lo, hi) = f.strokes(i);
        let v = [0, 1, 2].map(|k| c[k] - b.closest[k]);
        let d = norm(v);
        if d > 0.0 && (d - lo - r).abs() <= slack {
            out.push(Active::RhoMin {
                leg: i + 1,
                point: [0, 1, 2].map(|k| b.closest[k] + v[k] / d * lo),
                orientation: None,
            });
        }
        let v = [0, 1, 2].map(|k| c[k] - b.farthest[k]);
        let d = norm(v);
        if d > 0.0 && (hi - d - r).abs() <= slack {
            out.push(Active::RhoMax {
                leg: i + 1,
                point: [0, 1, 2].map(|k| b.farthest[k] + v[k] / d * hi),
                orientation: None,
            });
        }
    }
    out
}

/// The parts of the problem for a family of robots.
struct FamilyPart {
    /// The shells over the family.
    shells: FamilyShells,
    /// det J of the nominal member (a member: its proved zeros bound the robust radius).
    nominal: DetCubic,
    orientation: Orientation,
}

/// The certified MSFS problem.
pub struct Problem<'a> {
    ws: &'a Workspace,
    /// det J (over the family for a family: its enclosures hold for every member).
    cubic: DetCubic,
    grad: [DetCubic; 3],
    /// The half-stroke bound (of the worst member for a family).
    bound: f64,
    /// For a family: its shells, and det J of its nominal member.
    family: Option<FamilyPart>,
    region: IntervalBox,
    opts: MsfsOptions,
    relevant: bool,
    /// Cover of `Z ∩ W` near the region.
    cover: BoxGrid,
    witnesses: Witnesses,
    prover: BallProver,
    /// Boxes taken by all ball proofs so far (read by the search's stop hook).
    work: Arc<AtomicU64>,
    /// Boxes the ball proofs started from, so far.
    started: u64,
    /// Witnesses that came with the cover (the search adds the others).
    seeded: usize,
    /// Joint limits and leg interference (`None`: the robot has none).
    limits: Option<Limits>,
}

/// `region` grown by `r` on every side (every ball of radius ≤ r centred in it lies inside),
/// cut to a box containing W (admissible balls lie in W); `None` when that is empty.
pub(super) fn grown(
    ws: &Workspace,
    region: &IntervalBox,
    r: f64,
) -> Result<Option<IntervalBox>, MsfsError> {
    let b: Vec<(f64, f64)> = region
        .edges()
        .iter()
        .map(|e| ((e.inf() - r).next_down(), (e.sup() + r).next_up()))
        .collect();
    let g = IntervalBox::from_bounds(&b).map_err(|_| MsfsError::Region)?;
    Ok(crate::predicates::workspace_bbox(ws)
        .map(|w| w.intersection(&g))
        .filter(|d| !d.is_empty()))
}

impl<'a> Problem<'a> {
    /// Builds the problem; paves `Z ∩ W` near the region once.
    pub fn new(
        ws: &'a Workspace,
        orientation_cubic: DetCubic,
        region: &IntervalBox,
        opts: MsfsOptions,
    ) -> Result<Self, MsfsError> {
        Self::new_interruptible(ws, orientation_cubic, region, opts, None)
    }

    /// [`Problem::new`] whose cover paving ends with [`MsfsError::Interrupted`] when
    /// `interrupt` is set (instead of going on with a coarser cover, as `cancel` does).
    pub fn new_interruptible(
        ws: &'a Workspace,
        orientation_cubic: DetCubic,
        region: &IntervalBox,
        opts: MsfsOptions,
        interrupt: Option<Arc<AtomicBool>>,
    ) -> Result<Self, MsfsError> {
        if !(opts.tol.is_finite() && opts.tol > 0.0) {
            return Err(MsfsError::Tol(opts.tol));
        }
        if region.dim() != 3 || region.is_empty() {
            return Err(MsfsError::Region);
        }
        let bound = ws.robot.max_ball_bound();
        let grad = [0, 1, 2].map(|k| orientation_cubic.derivative(k));
        let family = ws.robot.is_family().then(|| {
            let orientation = Orientation {
                q: ws.q,
                label: String::new(),
            };
            FamilyPart {
                shells: FamilyShells::new(&ws.robot, &ws.q, &ws.centers),
                nominal: DetCubic::new(&ws.robot.nominal(), &orientation),
                orientation,
            }
        });
        let d = grown(ws, region, bound)?;
        let eps = (bound / COVER_EPS_DIV).max(COVER_EPS_MIN);
        let test = ZinW {
            ws,
            cubic: &orientation_cubic,
            nominal: family.as_ref().map(|f| &f.nominal),
        };
        // On a distributed search every process computes the same cover: its time budget and
        // cancel flag, which could end it at different boxes on each, do not apply.
        let alone = opts.exchange.is_none();
        let stop_flag = interrupt
            .clone()
            .or_else(|| opts.cancel.clone())
            .filter(|_| alone);
        let mut sink = CoverSink(Vec::new(), stop_flag, opts.max_memory);
        let popts = PaveOptions {
            eps,
            order: Order::DepthFirst,
            max_boxes: Some(COVER_MAX_BOXES),
            time_budget: opts.time_limit.filter(|_| alone),
            threads: opts.threads,
            runner: None,
            split_levels: 1,
        };
        if let Some(d) = d {
            pave(&d, &SepFromTest(&test), &popts, &mut sink)
                .map_err(|e| MsfsError::Pave(e.to_string()))?;
        }
        if interrupt.is_some_and(|f| f.load(AtomicOrdering::Relaxed)) {
            return Err(MsfsError::Interrupted);
        }
        let mut cover = BoxGrid::new(eps * CELLS_PER_EPS);
        let mut witnesses = Witnesses::near(eps * CELLS_PER_EPS, bound);
        for b in &sink.0 {
            cover.insert(*b);
            // Proved zeros among the cover boxes: corners of opposite certified sign.
            if has_proved_zero(&orientation_cubic, b) {
                witnesses.insert(*b);
            }
        }
        Ok(Self {
            ws,
            cubic: orientation_cubic,
            grad,
            region: *region,
            opts,
            relevant: !sink.0.is_empty(),
            cover,
            prover: BallProver::new(
                if family.is_some() {
                    FAMILY_PROOF_BUDGET
                } else {
                    PROOF_BUDGET
                },
                PROOF_REL_WIDTH,
            ),
            family,
            bound,
            work: Arc::new(AtomicU64::new(0)),
            started: 0,
            seeded: witnesses.len(),
            witnesses,
            limits: Limits::new(ws),
        })
    }

    /// What the search changed so far.
    #[must_use]
    pub fn state(&self) -> ProblemState {
        let s = self.prover.stats;
        ProblemState {
            witnesses: self.witnesses.boxes()[self.seeded..].to_vec(),
            proofs: s.proofs,
            proved: s.proved,
            proof_boxes: s.boxes,
            started: self.started,
        }
    }

    /// Puts back what a search changed (into a problem just built from the same inputs).
    pub fn restore(&mut self, st: &ProblemState) {
        self.witnesses.extend(st.witnesses.iter().copied());
        self.prover.stats = ProofStats {
            proofs: st.proofs,
            proved: st.proved,
            boxes: st.proof_boxes,
        };
        self.started = st.started;
        self.work.store(
            self.prover.stats.boxes + self.started,
            AtomicOrdering::Relaxed,
        );
    }

    /// Interval enclosure of `min(g_W, [dist to ∂R])` over centres `c`.
    fn cheap(&self, c: &IntervalBox) -> Interval {
        if let Some(FamilyPart { shells: f, .. }) = &self.family {
            let point_box = (0..3).all(|k| c.get(k).inf() == c.get(k).sup());
            let mut g = if point_box {
                f.at_point(c3(c))
            } else {
                f.over_box(c)
            };
            if self.opts.ball_in_region {
                for (x, r) in c.edges().iter().zip(self.region.edges()) {
                    g = g.min((*x - point(r.inf())).min(point(r.sup()) - *x));
                }
            }
            return g;
        }
        let mut g = point(f64::MAX);
        for (i, ci) in self.ws.centers.iter().enumerate() {
            let cb = IntervalBox::new(ci).expect("3D");
            let d = dist_range(c, &cb);
            let [lo, hi] = self.ws.robot.legs[i].stroke;
            g = g.min((d - point(lo)).min(point(hi) - d));
        }
        if self.opts.ball_in_region {
            for (x, r) in c.edges().iter().zip(self.region.edges()) {
                g = g.min((*x - point(r.inf())).min(point(r.sup()) - *x));
            }
        }
        g
    }

    /// Active constraints at `c` for radius `r` (within `slack`).
    fn actives(&mut self, c: [f64; 3], r: f64, slack: f64) -> Vec<Active> {
        let mut out = Vec::new();
        if let Some(f) = &self.family {
            out.extend(family_actives(&f.shells, c, r, slack));
        }
        let cm = self.ws.centers_mid();
        for (i, ci) in cm.iter().enumerate() {
            if self.family.is_some() {
                break;
            }
            let v = [0, 1, 2].map(|k| c[k] - ci[k]);
            let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let [lo, hi] = self.ws.robot.legs[i].stroke;
            if (d - lo - r).abs() <= slack {
                out.push(Active::RhoMin {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * lo),
                    orientation: None,
                });
            }
            if (hi - d - r).abs() <= slack {
                out.push(Active::RhoMax {
                    leg: i + 1,
                    point: [0, 1, 2].map(|k| ci[k] + v[k] / d * hi),
                    orientation: None,
                });
            }
        }
        if self.relevant {
            let zeros = self.family.as_ref().map_or(&self.cubic, |f| &f.nominal);
            if let Some(q) = project(zeros, c, 0.0) {
                let d =
                    ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) + (q[2] - c[2]).powi(2)).sqrt();
                if (d - r).abs() <= slack.max(SING_ACTIVE_REL * (1.0 + r)) {
                    out.push(Active::Singularity {
                        point: q,
                        orientation: None,
                    });
                }
            }
        }
        if let Some(l) = &self.limits {
            for (kind, point) in l.actives(c, r, slack) {
                out.push(match kind {
                    LimitKind::BaseJoint(i) => Active::BaseJoint {
                        leg: i + 1,
                        point,
                        orientation: None,
                    },
                    LimitKind::PlatformJoint(i) => Active::PlatformJoint {
                        leg: i + 1,
                        point,
                        orientation: None,
                    },
                    LimitKind::Interference(i, j) => Active::Interference {
                        legs: [i + 1, j + 1],
                        point,
                        orientation: None,
                    },
                });
            }
        }
        if self.opts.ball_in_region {
            out.extend(region_actives(&self.region, c, r, slack));
        }
        out
    }
}

/// What one evaluation of a [`Problem`] reads and adds to (the problem itself is shared).
struct Job<'w> {
    witnesses: Layered<'w>,
    prover: BallProver,
    started: u64,
    scratch: Vec<usize>,
}

/// What one evaluation of a [`Problem`] changed: witnesses found, proofs and their boxes.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct ProblemDelta {
    #[serde(with = "gough_core::state::boxes")]
    witnesses: Vec<IntervalBox>,
    stats: ProofStats,
    started: u64,
}

impl Problem<'_> {
    /// A fresh evaluation against the problem as it is.
    fn job(&self) -> Job<'_> {
        Job {
            witnesses: Layered::new(&self.witnesses),
            prover: BallProver::new(self.prover.budget, self.prover.rel_width),
            started: 0,
            scratch: Vec::new(),
        }
    }
}

impl Job<'_> {
    fn into_delta(self) -> ProblemDelta {
        ProblemDelta {
            stats: self.prover.stats,
            started: self.started,
            witnesses: self.witnesses.into_added(),
        }
    }
}

impl SharedBallProblem for Problem<'_> {
    type Delta = ProblemDelta;

    fn enclose_shared(&self, eval: &Eval) -> (Interval, ProblemDelta) {
        let mut job = self.job();
        let e = match eval {
            Eval::Centres(c) => self.enclose_in(c, &mut job),
            Eval::Point(cb, best) => self.enclose_point_in(cb, *best, &mut job),
        };
        (e, job.into_delta())
    }

    fn apply(&mut self, d: ProblemDelta) {
        self.witnesses.extend(d.witnesses);
        let s = &mut self.prover.stats;
        s.proofs += d.stats.proofs;
        s.proved += d.stats.proved;
        s.boxes += d.stats.boxes;
        self.started += d.started;
        self.work.store(
            self.prover.stats.boxes + self.started,
            AtomicOrdering::Relaxed,
        );
    }
}

impl Problem<'_> {
    /// [`BallProblem::enclose`] of one evaluation.
    fn enclose_in(&self, c: &IntervalBox, job: &mut Job) -> Interval {
        let mut g = self.cheap(c);
        if g.sup() < 0.0 {
            return g;
        }
        if let Some(l) = &self.limits {
            if l.test(c) == Verdict::Outer {
                // Every centre of the box violates a limit: no admissible ball.
                return point(-1.0);
            }
            // Refined to the box's size: the bound tightens as the centre boxes shrink.
            let gap = (0.5 * c.max_width()).max(self.opts.tol / (2.0 * TRY_BELOW));
            g = l.distances(c, g, gap, BOX_DISTANCE_BUDGET);
        } else if !self.relevant {
            return g;
        }
        let up = job.witnesses.upper(c);
        g.min(iv(0.0, up.max(0.0)))
    }

    /// [`BallProblem::enclose_point`] of one evaluation.
    fn enclose_point_in(&self, cb: &IntervalBox, best: f64, job: &mut Job) -> Interval {
        let g = self.cheap(cb);
        if self.limits.is_some() && g.sup() >= 0.0 {
            return self.enclose_point_limits(cb, best, g, job);
        }
        if !self.relevant || g.sup() < 0.0 {
            return self.enclose_in(cb, job);
        }
        self.enclose_point_singular(cb, best, g, job)
    }
}

impl Problem<'_> {
    /// The singular-set part of [`BallProblem::enclose_point`] (`g`: the stroke enclosure).
    fn enclose_point_singular(
        &self,
        cb: &IntervalBox,
        best: f64,
        g: Interval,
        job: &mut Job,
    ) -> Interval {
        if self.family.is_some() {
            // Counted as proof work: a family's search ends on that budget (see
            // FAMILY_MAX_PROOF_BOXES) when the singular surface is active.
            job.started += FAMILY_POINT_WORK;
        }
        if g.inf() <= best.max(0.0) {
            return self.unproved(cb, g, job);
        }
        let c = c3(cb);
        // Of a member: the nominal robot for a family.
        let zeros = self.family.as_ref().map_or(&self.cubic, |f| &f.nominal);
        // Tighten the upper bound with a proved zero near the closest point.
        job.witnesses.extend(zero_toward(zeros, c, g.inf()));
        let mut margin = self.opts.tol / TRY_BELOW;
        if let Some(f) = &self.family {
            // The member whose det J at c is pushed towards 0 (a tolerance corner).
            if let Some(m) = self.cubic.corner_member(&self.ws.robot, c) {
                let mc = DetCubic::new(&m, &f.orientation);
                let (d0, d1) = (f.nominal.eval_point(c), mc.eval_point(c));
                if (d0.inf() > 0.0 && d1.sup() < 0.0) || (d0.sup() < 0.0 && d1.inf() > 0.0) {
                    // Two members of opposite certified signs at c: det J is continuous on
                    // the (connected) box of parameters, so some member is singular at c. (Kept
                    // only away from the other witnesses, to keep them few.)
                    if job.witnesses.upper(cb) > FAMILY_MARGIN_REL * self.bound {
                        job.witnesses.insert(*cb);
                    }
                    return self.unproved(cb, g, job);
                }
                job.witnesses.extend(zero_toward(&mc, c, g.inf()));
            }
            if self.cubic.bernstein_range(cb).contains(0.0) {
                // Not every member has a certified sign at c: no ball is provable.
                return self.unproved(cb, g, job);
            }
            margin = margin.max(FAMILY_MARGIN_REL * g.inf());
        }
        let up = job.witnesses.upper(cb);
        let mut test = NoZeroTest {
            cubic: &self.cubic,
            zeros,
            // The closest-zero exclusion is of one robot: a family's proof is a cover proof.
            grad: self.family.is_none().then_some(&self.grad),
            c,
        };
        let (cover, prover, scratch) = (&self.cover, &mut job.prover, &mut job.scratch);
        let mut started = 0u64;
        let proved = free_radius(
            &mut job.witnesses,
            cb,
            g.inf().min(up - margin),
            best.max(0.0),
            margin,
            |t| {
                let start = start_boxes(cover, &c, t, scratch);
                // Every cover box looked at, kept or not.
                started += scratch.len().max(start.len()) as u64;
                prover.prove(&c, t, start, &mut test)
            },
        );
        // The proofs' work: the cover boxes they looked at (the boxes they took are in the
        // prover's counters).
        job.started += started;
        match proved {
            Some(t) => g.min(iv(t, up.max(t))),
            None => self.unproved(cb, g, job),
        }
    }
}

impl Problem<'_> {
    /// [`BallProblem::enclose_point`] with pose limits: their distances join the strokes'
    /// closed form, then the singular-set proof (when relevant).
    fn enclose_point_limits(
        &self,
        cb: &IntervalBox,
        best: f64,
        g: Interval,
        job: &mut Job,
    ) -> Interval {
        let limits = self.limits.as_ref().expect("limits");
        if limits.test(cb) == Verdict::Outer {
            return point(-1.0);
        }
        let g = limits.distances(cb, g, self.opts.tol / (2.0 * TRY_BELOW), DISTANCE_BUDGET);
        if g.sup() < 0.0 {
            return g;
        }
        if !self.relevant {
            let up = job.witnesses.upper(cb);
            return g.min(iv(g.inf().min(up), up.max(g.inf())));
        }
        let e = self.enclose_point_singular(cb, best, g, job);
        if e.inf() < 0.0 {
            return self.unproved_limits(cb, e, job);
        }
        e
    }

    /// As [`Problem::unproved`], with radius 0 claimed only when `c` also meets every limit.
    fn unproved_limits(&self, cb: &IntervalBox, e: Interval, job: &mut Job) -> Interval {
        let up = job.witnesses.upper(cb).max(0.0);
        let ok = self
            .limits
            .as_ref()
            .is_none_or(|l| l.test(cb) == Verdict::Inner);
        let det = self.cubic.eval_point(c3(cb));
        let floor = if ok && (!self.relevant || det.inf() > 0.0 || det.sup() < 0.0) {
            0.0
        } else {
            -1.0
        };
        e.min(iv(floor, up.max(floor)))
    }

    /// Enclosure at a centre whose ball was not proved free: only radius 0 can be claimed,
    /// and only when det J(c) has a certified sign; otherwise the lower end is −1 (no claim).
    fn unproved(&self, cb: &IntervalBox, g: Interval, job: &mut Job) -> Interval {
        let up = job.witnesses.upper(cb).max(0.0);
        let d = if self.family.is_some() {
            // Over every member.
            self.cubic.bernstein_range(cb)
        } else {
            self.cubic.eval_point(c3(cb))
        };
        let floor = if d.inf() > 0.0 || d.sup() < 0.0 {
            0.0
        } else {
            -1.0
        };
        g.min(iv(floor, up))
    }
}

/// Certified MSFS over the centre region `region` (see the module docs).
pub fn certified_msfs(
    ws: &Workspace,
    cubic: DetCubic,
    region: &IntervalBox,
    opts: &MsfsOptions,
) -> Result<Msfs, MsfsError> {
    match certified_msfs_resumable(ws, cubic, region, opts, None, None, &mut |_| Flow::Continue)? {
        MsfsRun::Finished(m) => Ok(m),
        MsfsRun::Suspended(_) => unreachable!("the hook never suspends"),
    }
}

/// [`certified_msfs`] that calls `checkpoint(state)` before each batch of centre boxes (`state()` copies
/// the search's state: call it only when a checkpoint is due), and may continue a search from
/// a state saved by a run with the same inputs (`resume`): the result is then the
/// uninterrupted run's. `interrupt` set during the singular-set cover ends the run with
/// [`MsfsError::Interrupted`] (the cover is not part of any state); during the search it is
/// the hook's to look at.
pub fn certified_msfs_resumable(
    ws: &Workspace,
    cubic: DetCubic,
    region: &IntervalBox,
    opts: &MsfsOptions,
    resume: Option<MsfsState>,
    interrupt: Option<Arc<AtomicBool>>,
    checkpoint: &mut dyn FnMut(&dyn Fn() -> MsfsState) -> Flow,
) -> Result<MsfsRun, MsfsError> {
    let start = Instant::now();
    let mut p = Problem::new_interruptible(ws, cubic, region, opts.clone(), interrupt)?;
    let search_resume = resume.map(|st| {
        p.restore(&st.problem);
        st.search
    });
    let cancel = opts.cancel.clone();
    let max_work = if p.family.is_some() {
        opts.max_proof_boxes.min(opts.family_max_proof_boxes)
    } else {
        opts.max_proof_boxes
    };
    let work = Arc::clone(&p.work);
    let stop = move || {
        cancel
            .as_ref()
            .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
            || work.load(AtomicOrdering::Relaxed) > max_work
    };
    let run = maximize_resumable(
        &mut p,
        region,
        &SearchOptions {
            tol: opts.tol,
            max_boxes: opts.max_boxes,
            time_limit: opts.time_limit.map(|t| t.saturating_sub(start.elapsed())),
            cap: radius_cap(ws, region, opts.ball_in_region),
            stop: Some(&stop),
            threads: opts.threads,
            exchange: opts.exchange.as_deref(),
        },
        search_resume,
        &mut |p: &Problem, search: &dyn Fn() -> SearchState| {
            checkpoint(&|| MsfsState {
                search: search(),
                problem: p.state(),
            })
        },
    );
    let m = match run {
        SearchRun::Finished(m) => m,
        SearchRun::Suspended(search) => {
            return Ok(MsfsRun::Suspended(MsfsState {
                search,
                problem: p.state(),
            }))
        }
    };
    let center = m.center.as_ref().map(|c| [c[0], c[1], c[2]]);
    let active = match center {
        Some(c) => p.actives(
            c,
            m.lo,
            // Unconverged, the gap says nothing of which constraints touch at `lo`.
            (if m.converged { m.hi - m.lo } else { 0.0 }).max(opts.tol) * ACTIVE_SLACK + ACTIVE_ABS,
        ),
        None => Vec::new(),
    };
    Ok(MsfsRun::Finished(Msfs {
        center,
        lo: m.lo,
        hi: m.hi,
        converged: m.converged,
        stopped: m.stopped,
        active,
        boxes: m.boxes,
        singular_relevant: p.relevant,
        singular_cover: p.cover.len(),
    }))
}
