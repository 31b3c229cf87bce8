//! Certified predicates: the constant-orientation workspace and the sign of det J.

use crate::cubic::{enclose_paper, DetCubic, DetMethod};
use crate::interference::InterferenceTest;
use crate::joints::JointTest;
use crate::kin::{self, M3};
use crate::orientation::Orientation;
use crate::robot::Robot;
use gough_core::{
    iv, sq_ranges, Contractor, CtcSqDist, Interval, IntervalBox, SepCone, SepFromTest, SepShell,
    SepShells, SepThenTest, Separator, Test, Verdict,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// How the workspace is classified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkspaceMethod {
    /// The paper: interval leg lengths (Eq. 3) compared with the strokes; bisection only.
    Plain,
    /// Forward–backward contractors on the squared leg lengths, as a separator (default).
    Contract,
}

impl WorkspaceMethod {
    /// Parses `plain | contract`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "plain" | "paper" => Some(Self::Plain),
            "contract" => Some(Self::Contract),
            _ => None,
        }
    }
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Plain => "plain",
            Self::Contract => "contract",
        }
    }
}

/// The constant-orientation workspace `W = { p : ρ_min,i ≤ |p − c_i| ≤ ρ_max,i }`, an
/// intersection of six spherical shells with centres `c_i = a_i − Q b_i`, and of the
/// passive-joint limits when the robot has some ([`crate::joints`]) and of the leg interference
/// constraints when legs have diameters ([`crate::interference`]). For a family of
/// robots (see [`crate::robot::Leg::bounds`]) Inner proves a box inside the workspace of every
/// member and Outer outside the workspace of every member.
#[derive(Clone, Debug)]
pub struct Workspace {
    pub robot: Robot,
    pub q: M3<Interval>,
    /// Enclosures of the shell centres `c_i`.
    pub centers: [[Interval; 3]; 6],
    /// Per leg, an interval containing `[ρ_min², ρ_max²]` of every member (for Outer claims).
    pub ranges: [Interval; 6],
    /// Per leg, an interval contained in `[ρ_min², ρ_max²]` of every member (for Inner claims).
    pub inner_ranges: [Interval; 6],
    /// The passive-joint limits (`None`: the robot has none), further constraints of W.
    pub joints: Option<JointTest>,
    /// The leg interference constraints (`None`: no pair of legs is checked).
    pub interference: Option<InterferenceTest>,
}

impl Workspace {
    #[must_use]
    pub fn new(robot: &Robot, orientation: &Orientation) -> Self {
        let u = kin::platform_points(robot, &orientation.q);
        let centers = std::array::from_fn(|i| {
            let a = kin::base::<Interval>(&robot.legs[i]);
            [0, 1, 2].map(|k| a[k] - u[i][k])
        });
        // Outer range from [inf ρ_min, sup ρ_max] (rounded outward), inner range from
        // [sup ρ_min, inf ρ_max] (rounded inward): valid for every member of a family.
        let both: [(Interval, Interval); 6] = std::array::from_fn(|i| {
            let [lo, hi] = robot.legs[i].stroke_iv();
            (
                sq_ranges(lo.inf(), hi.sup()).0,
                sq_ranges(lo.sup(), hi.inf()).1,
            )
        });
        Self {
            robot: robot.clone(),
            q: orientation.q,
            joints: JointTest::new(robot, &orientation.q, &centers),
            interference: InterferenceTest::new(robot, &orientation.q),
            centers,
            ranges: both.map(|r| r.0),
            inner_ranges: both.map(|r| r.1),
        }
    }

    /// Outer contractor of shell `i` (or of its complement).
    #[must_use]
    pub fn shell_ctc(&self, i: usize, complement: bool) -> CtcSqDist {
        let ranges = if complement {
            // Everything not proved inside the shell.
            let r = self.inner_ranges[i];
            if r.is_empty() {
                vec![iv(0.0, f64::INFINITY)]
            } else {
                vec![iv(0.0, r.inf()), iv(r.sup(), f64::INFINITY)]
            }
        } else {
            vec![self.ranges[i]]
        };
        CtcSqDist {
            dims: vec![0, 1, 2],
            center: self.centers[i].to_vec(),
            ranges,
        }
    }

    /// Separator of W for the given method.
    #[must_use]
    pub fn separator(&self, method: WorkspaceMethod) -> Box<dyn Separator + '_> {
        match method {
            WorkspaceMethod::Plain => Box::new(SepFromTest(self)),
            WorkspaceMethod::Contract => {
                let shells: Vec<SepShell> = (0..6)
                    .map(|i| SepShell {
                        dims: [0, 1, 2],
                        center: self.centers[i],
                        outer: self.ranges[i],
                        inner: self.inner_ranges[i],
                    })
                    .collect();
                let shells = SepShells::new(&shells).expect("six shells over x, y, z");
                let base: Box<dyn Separator + '_> = match &self.joints {
                    None => Box::new(shells),
                    Some(j) => Box::new(WithJoints {
                        shells,
                        cones: j.separators(),
                    }),
                };
                match &self.interference {
                    // Tested on the part the other constraints leave (cheaper, same promise).
                    Some(t) => Box::new(SepThenTest(base, t)),
                    None => base,
                }
            }
        }
    }

    /// Is the point in W, decided with interval arithmetic (`None`: too close to call)?
    #[must_use]
    pub fn contains_point(&self, p: [f64; 3]) -> Option<bool> {
        let b = IntervalBox::from_bounds(&p.map(|v| (v, v))).ok()?;
        match self.test(&b) {
            Verdict::Inner => Some(true),
            Verdict::Outer => Some(false),
            Verdict::Boundary => None,
        }
    }

    /// f64 squared distances to the shell centres (heuristics).
    #[must_use]
    pub fn centers_mid(&self) -> [[f64; 3]; 6] {
        self.centers.map(|c| c.map(|v| v.mid()))
    }
}

impl Test for Workspace {
    /// Paper's module 𝔐 on Eq. (3): all `ρ_i²` inside their ranges → Inner; one outside → Outer.
    fn test(&self, x: &IntervalBox) -> Verdict {
        let p = [x.get(0), x.get(1), x.get(2)];
        let rho2 = kin::leg_lengths_sq(&self.robot, &self.q, p);
        let mut inner = true;
        for ((r, range), inr) in rho2.iter().zip(&self.ranges).zip(&self.inner_ranges) {
            if r.disjoint(*range) {
                return Verdict::Outer;
            }
            if !r.subset(*inr) {
                inner = false;
            }
        }
        for t in [
            self.joints.as_ref().map(|j| j as &dyn Test),
            self.interference.as_ref().map(|t| t as &dyn Test),
        ]
        .into_iter()
        .flatten()
        {
            match t.test(x) {
                Verdict::Outer => return Verdict::Outer,
                Verdict::Boundary => inner = false,
                Verdict::Inner => {}
            }
        }
        if inner {
            Verdict::Inner
        } else {
            Verdict::Boundary
        }
    }
}

/// The contract separator of a robot with joint limits: `SepInter(shells + cones)`, without
/// dynamic dispatch (the shells first: an Outer shell ends the separation).
struct WithJoints<'a> {
    shells: SepShells,
    cones: &'a [SepCone],
}

impl Separator for WithJoints<'_> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        self.separate_known(x, &mut 0)
    }
    /// Bits 0–5: the shells; bit 6 + j (j < 24): cone j.
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        let (i1, o1) = self.shells.separate_known(x, known);
        if o1.is_empty() {
            return (i1, o1);
        }
        // A cone proving Inner contributes (∅, [x]): nothing to join or meet.
        let (mut xin, mut xout) = (i1, o1);
        for (j, c) in self.cones.iter().enumerate() {
            let bit = if j < 24 { 1u32 << (6 + j) } else { 0 };
            if *known & bit != 0 {
                continue;
            }
            match c.separate_undecided(x) {
                Err(Verdict::Inner) => *known |= bit,
                Err(_) => return (*x, IntervalBox::empty(x.dim())),
                Ok((i, o)) => {
                    if o.is_empty() {
                        return (*x, o);
                    }
                    xin = xin.hull(&i);
                    xout = xout.intersection(&o);
                }
            }
        }
        (xin, xout)
    }
}

/// Sign test of det J: Inner when `det J > 0` on the box, Outer when `det J < 0`.
/// Boundary boxes therefore cover the singular set `det J = 0`.
#[derive(Clone, Debug)]
pub struct Singularity {
    pub robot: Robot,
    pub q: M3<Interval>,
    pub cubic: DetCubic,
    pub method: DetMethod,
}

impl Singularity {
    #[must_use]
    pub fn new(robot: &Robot, orientation: &Orientation, method: DetMethod) -> Self {
        Self {
            robot: robot.clone(),
            q: orientation.q,
            cubic: DetCubic::new(robot, orientation),
            method,
        }
    }

    /// Enclosure of det J over the box with the chosen method.
    #[must_use]
    pub fn enclose(&self, x: &IntervalBox) -> Interval {
        match self.method {
            DetMethod::Paper => enclose_paper(&self.robot, &self.q, x),
            DetMethod::Natural => self.cubic.enclose_natural(x),
            DetMethod::Centered => self.cubic.enclose_centered(x),
            DetMethod::Bernstein => self.cubic.enclose_bernstein(x),
        }
    }
}

impl Test for Singularity {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let e = self.enclose(x);
        if e.inf() > 0.0 {
            Verdict::Inner
        } else if e.sup() < 0.0 {
            Verdict::Outer
        } else {
            Verdict::Boundary
        }
    }
}

/// Errors about regions.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum RegionError {
    #[error("region must look like x0:x1,y0:y1,z0:z1, got {0:?}")]
    Syntax(String),
    #[error("region edge {axis} is inverted or empty: {lo} : {hi}")]
    Inverted { axis: char, lo: f64, hi: f64 },
    #[error("region values must be finite")]
    NonFinite,
    #[error("the upper workspace component is empty for this robot and orientation")]
    EmptyWorkspace,
    /// No default region at all: the upper component is empty and the whole workspace is
    /// proved empty (the shells have no common point).
    #[error(
        "the upper workspace component is empty for this robot and orientation, and so is the \
         whole workspace (the leg strokes cannot all be met)"
    )]
    EmptyWholeWorkspace,
}

/// Which box a default region is: see [`default_region_any`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum RegionDefault {
    /// A box proved to contain the upper workspace component `W ∩ { z ≥ max_i c_i,z }`
    /// ([`default_region`]).
    #[serde(rename = "upper component")]
    UpperComponent,
    /// A box proved to contain the whole workspace W, every component
    /// ([`whole_workspace_region`]): the default when the upper component is empty.
    #[serde(rename = "whole workspace")]
    WholeWorkspace,
}

impl RegionDefault {
    /// `upper component` or `whole workspace`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::UpperComponent => "upper component",
            Self::WholeWorkspace => "whole workspace",
        }
    }
}

/// Parses `x0:x1,y0:y1,z0:z1` (mm).
pub fn parse_region(s: &str) -> Result<IntervalBox, RegionError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(RegionError::Syntax(s.into()));
    }
    let mut b = Vec::new();
    for (k, p) in parts.iter().enumerate() {
        let (lo, hi) = p
            .split_once(':')
            .ok_or_else(|| RegionError::Syntax(s.into()))?;
        let lo: f64 = lo
            .trim()
            .parse()
            .map_err(|_| RegionError::Syntax(s.into()))?;
        let hi: f64 = hi
            .trim()
            .parse()
            .map_err(|_| RegionError::Syntax(s.into()))?;
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(RegionError::NonFinite);
        }
        if !(hi - lo).is_finite() {
            return Err(RegionError::NonFinite);
        }
        if !(lo < hi) {
            return Err(RegionError::Inverted {
                axis: ['x', 'y', 'z'][k],
                lo,
                hi,
            });
        }
        b.push((lo, hi));
    }
    // `+ 0.0` normalises −0 so that files never show "-0".
    let b: Vec<(f64, f64)> = b.into_iter().map(|(l, h)| (l + 0.0, h + 0.0)).collect();
    IntervalBox::from_bounds(&b).map_err(|_| RegionError::Syntax(s.into()))
}

/// Per-axis bounds of the intersection of the six outer stroke balls (contains all of W).
fn outer_ball_bounds(ws: &Workspace) -> [(f64, f64); 3] {
    let mut b = [(f64::NEG_INFINITY, f64::INFINITY); 3];
    for (i, c) in ws.centers.iter().enumerate() {
        let rmax = ws.robot.legs[i].stroke_iv()[1];
        for k in 0..3 {
            b[k].0 = b[k].0.max((c[k] - rmax).inf());
            b[k].1 = b[k].1.min((c[k] + rmax).sup());
        }
    }
    b
}

/// A box containing the whole workspace W (both components), or `None` when W is provably empty.
#[must_use]
pub fn workspace_bbox(ws: &Workspace) -> Option<IntervalBox> {
    let b = outer_ball_bounds(ws);
    if b.iter().any(|(lo, hi)| !(lo <= hi)) {
        return None;
    }
    IntervalBox::from_bounds(&b).ok()
}

/// A box that provably contains the upper workspace component `W ∩ { z ≥ max_i c_i,z }` (every
/// leg pointing upwards): the bounding box of the six outer balls, cut at `max_i c_i,z`,
/// contracted by the shell contractors and rounded outward to 1 µm.
pub fn default_region(ws: &Workspace) -> Result<IntervalBox, RegionError> {
    let mut b = outer_ball_bounds(ws);
    let zmin = ws
        .centers
        .iter()
        .map(|c| c[2].inf())
        .fold(f64::NEG_INFINITY, f64::max);
    b[2].0 = b[2].0.max(zmin);
    contract_and_round(ws, &b).ok_or(RegionError::EmptyWorkspace)
}

/// A box that provably contains the whole workspace W (every component, whatever the legs'
/// directions): the bounding box of the six outer balls ([`workspace_bbox`]), contracted by the
/// shell contractors and rounded outward to 1 µm, as [`default_region`] does.
pub fn whole_workspace_region(ws: &Workspace) -> Result<IntervalBox, RegionError> {
    contract_and_round(ws, &outer_ball_bounds(ws)).ok_or(RegionError::EmptyWholeWorkspace)
}

/// The default region and which one it is: [`default_region`] (the upper component) when that
/// is non-empty, else [`whole_workspace_region`] (general geometries, e.g. platforms whose
/// legs point downwards in the workspace).
pub fn default_region_any(ws: &Workspace) -> Result<(IntervalBox, RegionDefault), RegionError> {
    match default_region(ws) {
        Ok(r) => Ok((r, RegionDefault::UpperComponent)),
        Err(RegionError::EmptyWorkspace) => {
            whole_workspace_region(ws).map(|r| (r, RegionDefault::WholeWorkspace))
        }
        Err(e) => Err(e),
    }
}

/// The box `b` contracted by the six shell contractors (8 rounds) and rounded outward to
/// 1 µm; `None` when it is (proved) empty.
fn contract_and_round(ws: &Workspace, b: &[(f64, f64); 3]) -> Option<IntervalBox> {
    if b.iter().any(|(lo, hi)| !(lo < hi)) {
        return None;
    }
    let mut x = IntervalBox::from_bounds(b).ok()?;
    for _ in 0..8 {
        for i in 0..6 {
            ws.shell_ctc(i, false).contract(&mut x);
        }
        if x.is_empty() {
            return None;
        }
    }
    let r: Vec<(f64, f64)> = x
        .edges()
        .iter()
        .map(|e| {
            (
                ((e.inf() * 1000.0).floor() - 1.0) / 1000.0,
                ((e.sup() * 1000.0).ceil() + 1.0) / 1000.0,
            )
        })
        .collect();
    IntervalBox::from_bounds(&r).ok()
}
