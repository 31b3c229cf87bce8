//! Certified predicates over an orientation set: the total and inclusive orientation
//! workspaces (separators on position boxes) and the sign of det J over box × set (a test).
//!
//! The set's angle box is refined lazily into a binary tree of sub-boxes ([`SetTree`]); each
//! node keeps the interval shell centres `c_i = a_i − Q b_i` over its sub-box (from the interval
//! enclosure of Q), `(∂Q/∂θ_k) b_i` over it, and the thin centres at its midpoint and its eight
//! corner angles (actual orientations of the set). With `W(Q)` the workspace at Q, a node N
//! gives, per leg i and position box `[p]`, three kinds of shell separators:
//! - the shell with the interval centre and the shell in mean-value form (thin centre at the
//!   midpoint, squared ranges shifted by the enclosure of `∇_θ ρ_i² · (θ − θ_mid)`, see
//!   `mean_value_shell`): what they prove inside lies in `⋂_{Q ∈ N} shell_i(Q)`, what they
//!   prove outside misses `⋃_{Q ∈ N} shell_i(Q)`;
//! - the shell at the midpoint or at one corner (picked by an f64 heuristic): a separator of
//!   `shell_i(Q₀)` for that one orientation.
//!
//! **Total** `T = ⋂_Q W(Q) = ⋂_i ⋂_Q shell_i(Q)`, leg by leg: for one leg and node N,
//! `T_i(N) = ⋂_{Q ∈ N} shell_i(Q) = T_i(N₁) ∩ T_i(N₂)` and `T_i(N) ⊆ shell_i(Q₀)` for Q₀ in N,
//! so all these are separators of `T_i(N)`, combined by the intersection rule (`x_in` = their
//! hull over a cover or, for separators of the same set, their intersection; `x_out` = the
//! intersection). Inner: `[p] ⊆ W(Q)` for every Q of a cover; Outer: `[p] ∩ W(Q₀) = ∅` for one
//! orientation Q₀ of the set (a midpoint or a corner), or for all Q of a node.
//!
//! **Inclusive** `I = ⋃_Q W(Q) = U(N₁) ∪ U(N₂)` with `U(N) = ⋃_{Q ∈ N} W(Q)`: the six interval
//! (or mean-value) separators intersected are a separator of `U(N)` (inside:
//! `⊆ ⋂_{Q ∈ N} W(Q) ⊆ U(N)`), the six at a midpoint or corner one of `W(Q₀) ⊆ U(N)` (only its
//! inside part is used), and the children combine by the union rule (`x_in` = intersection,
//! `x_out` = hull). Inner: `[p] ⊆ W(Q₀)` for one orientation of the set (a midpoint, a corner,
//! or the orientation an f64 compass search finds best for the box's midpoint); Outer:
//! `[p] ∩ W(Q_k) = ∅` for every sub-box of a cover, or, when the midpoint seems outside by more
//! than the half-diagonal, for every angle box of a branch and bound in which each box is
//! contracted to the angles where all six legs may fit some point of `[p]` (Gauss–Seidel on
//! the mean-value form `ρ_i² ∈ F_i + Σ_k G_ik (θ_k − θ_mid,k)`) until nothing is left.
//!
//! The cover is adaptive, breadth-first: a node is split only while the position box leaves it
//! undecided, its centres' spread is larger than [`REFINE_RATIO`] × the box's largest edge
//! (finer orientation boxes would not help a box that wide), its depth is below [`MAX_DEPTH`]
//! and the box's budget of [`NODE_BUDGET`] splits per leg (total) or per box (inclusive) is not
//! spent. A degenerate set never splits and uses only the interval-centre and midpoint shells
//! (both the constant-orientation shell): it gives exactly the constant-orientation separator.
//!
//! **Families** (tolerances): every enclosure above takes `a_i`, `b_i` and the strokes as the
//! family's intervals (`Workspace::new`, `kin::base` / `kin::platform` over `Interval`,
//! `Leg::stroke_iv`), including the thin-orientation shells at a midpoint or corner (interval
//! centre at a thin Q₀), the mean-value forms and the angle contraction. So every claim holds
//! for every member R at once: total Inner `⊆ ⋂_R T_R`, Outer misses `⋃_R T_R`; inclusive
//! Inner `⊆ ⋂_R I_R`, Outer misses `⋃_R I_R`; det J signs for every member. Only the f64
//! heuristics (witness choices) read the nominal values.

use crate::cubic::{DetCubic, DetMethod, FamilyTerms};
use crate::joints::JointsOverSet;
use crate::orientation_set::{AngleBox, OrientationSet};
use crate::predicates::Workspace;
use crate::robot::Robot;
use gough_core::{sq_ranges, Interval, IntervalBox, SepShell, Separator, Test, Verdict};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// A node is split only while its centres' spread exceeds this fraction of the position box's
/// largest edge.
pub const REFINE_RATIO: f64 = 4.0;
/// Deepest node of the tree (each level halves one angle).
pub const MAX_DEPTH: u32 = 27;
/// Node evaluations per position box (per leg for the total workspace).
pub const NODE_BUDGET: u32 = 4;
/// [`REFINE_RATIO`] and [`NODE_BUDGET`] of tilt-and-torsion sets.
pub const TILT_REFINE_RATIO: f64 = 1.0;
pub const TILT_NODE_BUDGET: u32 = 16;
/// Depth of the cover of the set on which the total mode tests the pose limits.
const LIMIT_COVER_DEPTH: u32 = 6;
/// Depth of the cover on which the joint limits are also tested in mean-value form (second
/// order in the node's width, so a coarse cover).
const JOINT_COVER_DEPTH: u32 = 2;
/// Compass-search steps of the inclusive workspace's witness orientation (a heuristic).
const WITNESS_STEPS: usize = 24;
/// Angle-box contractions per position box of the inclusive workspace's outside proof.
const EXCLUDE_BUDGET: u32 = 64;
/// An angle box is split when a contraction keeps more than this fraction of its size.
const CONTRACT_GAIN: f64 = 0.9;

/// One sub-box of the set, with what the predicates need of it.
pub struct Node {
    pub angles: AngleBox,
    pub depth: u32,
    /// One rotation (a degenerate set or a point sub-box).
    pub thin: bool,
    /// Interval shell centres over the sub-box.
    pub centers: [[Interval; 3]; 6],
    /// Thin shell centres at the midpoint angles.
    pub mid_centers: [[Interval; 3]; 6],
    /// Per leg, the largest edge of the centre enclosure (mm).
    pub spread: [f64; 6],
    /// Thin shell centres at witness orientations of the sub-box: its eight corners and, for
    /// a tilt-and-torsion set, 16 azimuths at the largest tilt and either torsion bound.
    pub corner_centers: Vec<[[Interval; 3]; 6]>,
    /// Per leg and angle, `(∂Q/∂θ_k) b_i` over the sub-box (mm per degree).
    pub dq_b: [[[Interval; 3]; 3]; 6],
    /// `θ − θ_mid` over the sub-box (degrees, outward).
    pub offsets: [Interval; 3],
    /// det J over the sub-box, built on first use.
    cubic: OnceLock<Box<DetCubic>>,
    /// det J over the sub-box in mean-value form, built on first use.
    mean_value: OnceLock<Box<MeanValueDet>>,
    /// For a family, its det J terms over the sub-box (see [`SetTree::det_range`]).
    family: OnceLock<Option<Box<FamilyTerms>>>,
    children: OnceLock<Option<Box<[Node; 2]>>>,
}

/// det J over a node's sub-box N in second-order Taylor form: with `δ = Θ − θ_mid`,
/// coefficient m of `det` is `c_m(θ_mid) + Σ_k ∂_k c_m(θ_mid) δ_k + ½ Σ_kl H_kl,m δ_k δ_l`,
/// value and gradient at the thin midpoint rotation ([`DetCubic::orientation_derivatives`]),
/// `H_kl,m ∋ ∂²c_m/∂θ_k∂θ_l` over N ([`DetCubic::orientation_hessian`]). By Taylor's theorem
/// with the Lagrange remainder it encloses `c_m(θ)` for every θ of N, so `det` encloses
/// det J(p, Q) for every Q of N; only the remainder carries the dependency of the interval
/// expansion (third-order in N's width, where [`SetTree::cubic`] is first-order). `grad` are
/// its partial derivatives in p. For a family both are of the nominal member
/// ([`SetTree::det_range`] adds the family terms; the MSFS over a set, which reads `det` and
/// `grad`, refuses families).
pub struct MeanValueDet {
    pub det: DetCubic,
    pub grad: [DetCubic; 3],
}

/// The lazily refined tree of sub-boxes of an orientation set (shared by the worker threads;
/// nodes are built once, on first use, so results do not depend on the thread count).
pub struct SetTree {
    pub set: OrientationSet,
    pub robot: Robot,
    /// `robot.nominal()`: the member whose det J the Taylor form in the angles encloses.
    nominal: Robot,
    root: Node,
    nodes: AtomicU64,
}

impl std::fmt::Debug for SetTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetTree")
            .field("set", &self.set)
            .field("nodes", &self.nodes())
            .finish_non_exhaustive()
    }
}

impl SetTree {
    #[must_use]
    pub fn new(robot: &Robot, set: OrientationSet) -> Self {
        let root = Self::make(robot, &set, set.angles(), 0);
        Self {
            set,
            robot: robot.clone(),
            nominal: robot.nominal(),
            root,
            nodes: AtomicU64::new(1),
        }
    }

    fn make(robot: &Robot, set: &OrientationSet, angles: AngleBox, depth: u32) -> Node {
        let ws = Workspace::new(robot, &set.enclose(&angles));
        let m = OrientationSet::mid(&angles);
        let mid = Workspace::new(robot, &set.at(m));
        let mut witnesses: Vec<[f64; 3]> = (0..8)
            .map(|j| std::array::from_fn(|k| angles[k][(j >> k) & 1]))
            .collect();
        if matches!(set, OrientationSet::TiltTorsion { .. }) && angles[0][0] < angles[0][1] {
            let [lo, hi] = angles[0];
            for k in 1..16 {
                let a = (lo + (hi - lo) * f64::from(k) / 16.0).clamp(lo, hi);
                witnesses.push([a, angles[1][1], angles[2][0]]);
                witnesses.push([a, angles[1][1], angles[2][1]]);
            }
        }
        let corner_centers = witnesses
            .iter()
            .map(|a| Workspace::new(robot, &set.at(*a)).centers)
            .collect();
        let d = set.enclose_derivatives(&angles);
        // Interval b_i: for a family, (∂Q/∂θ_k) b_i of every member.
        let dq_b = std::array::from_fn(|i| {
            let b = crate::kin::platform::<Interval>(&robot.legs[i]);
            d.map(|dk| crate::kin::rotate(&dk, b))
        });
        let offsets = std::array::from_fn(|k| {
            gough_core::iv(angles[k][0], angles[k][1]) - gough_core::point(m[k])
        });
        Node {
            thin: set.is_degenerate() || OrientationSet::is_point(&angles),
            corner_centers,
            dq_b,
            offsets,
            angles,
            depth,
            centers: ws.centers,
            mid_centers: mid.centers,
            spread: ws
                .centers
                .map(|c| c.iter().map(|e| e.wid()).fold(0.0, f64::max)),
            cubic: OnceLock::new(),
            mean_value: OnceLock::new(),
            family: OnceLock::new(),
            children: OnceLock::new(),
        }
    }

    #[must_use]
    pub fn root(&self) -> &Node {
        &self.root
    }

    /// Nodes built so far.
    #[must_use]
    pub fn nodes(&self) -> u64 {
        self.nodes.load(Ordering::Relaxed)
    }

    /// The two halves of a node (built on first use), `None` for a leaf.
    pub fn children<'a>(&self, n: &'a Node) -> Option<&'a [Node; 2]> {
        n.children
            .get_or_init(|| {
                if n.depth >= MAX_DEPTH {
                    return None;
                }
                let (l, h) = self.set.bisect(&n.angles)?;
                self.nodes.fetch_add(2, Ordering::Relaxed);
                Some(Box::new([
                    Self::make(&self.robot, &self.set, l, n.depth + 1),
                    Self::make(&self.robot, &self.set, h, n.depth + 1),
                ]))
            })
            .as_deref()
    }

    /// det J over the node's sub-box.
    pub fn cubic<'a>(&self, n: &'a Node) -> &'a DetCubic {
        n.cubic
            .get_or_init(|| Box::new(DetCubic::new(&self.robot, &self.set.enclose(&n.angles))))
    }

    /// An enclosure of det J on `x × n`: the Taylor form of [`SetTree::mean_value_det`]
    /// intersected with the interval expansion of [`SetTree::cubic`] (tight where the node's
    /// rotations are, e.g. at small tilts over any azimuth range).
    ///
    /// For a family, det J = P⁰(Q) + Σ_k δ_k ∂_k det J(Q) + R(Q) at every Q (see
    /// [`DetCubic::new`]): the nominal member's P⁰ from its Taylor form in the angles, each
    /// `∂_k det J` in mean-value form in the angles and R at the node's interval Q
    /// ([`DetCubic::family_over_orientations`]); the sum encloses det J of every member at
    /// every Q of the node.
    pub fn det_range(&self, x: &IntervalBox, n: &Node) -> Interval {
        let a = self.mean_value_det(n).det.bernstein_range(x);
        let a = match self.family_terms(n) {
            // The family's interval cubic over the node is far wider: not intersected.
            Some(f) => return f.add_bernstein(a, x),
            None if self.robot.is_family() => return self.cubic(n).add_family_bernstein(a, x),
            None => a,
        };
        if a.inf() > 0.0 || a.sup() < 0.0 {
            return a;
        }
        let b = self.cubic(n).bernstein_range(x);
        let e = a.intersection(b);
        if e.is_empty() {
            a
        } else {
            e
        }
    }

    /// For a family, the terms of det J beyond the nominal member's over the node's sub-box
    /// ([`DetCubic::family_over_orientations`]); `None` for one robot.
    pub fn family_terms<'a>(&self, n: &'a Node) -> Option<&'a FamilyTerms> {
        n.family
            .get_or_init(|| {
                if !self.robot.is_family() {
                    return None;
                }
                let mid = OrientationSet::mid(&n.angles);
                let at_mid = DetCubic::new(&self.robot, &self.set.at(mid));
                let node = if n.thin { &at_mid } else { self.cubic(n) };
                let q = self.set.enclose_q(&n.angles);
                let dq = self.set.enclose_derivatives(&n.angles);
                DetCubic::family_over_orientations(&self.robot, &at_mid, node, &q, &dq, n.offsets)
                    .map(Box::new)
            })
            .as_deref()
    }

    /// det J over the node's sub-box in mean-value form (see [`MeanValueDet`]).
    pub fn mean_value_det<'a>(&self, n: &'a Node) -> &'a MeanValueDet {
        n.mean_value.get_or_init(|| {
            let mid = OrientationSet::mid(&n.angles);
            let thin_q = self.set.at(mid);
            // The nominal member (the robot itself when it is not a family).
            let robot = &self.nominal;
            let value = DetCubic::new(robot, &thin_q);
            let det = if n.thin {
                value
            } else {
                let point_box = mid.map(|v| [v, v]);
                let dq_mid = self.set.enclose_derivatives(&point_box);
                let g = DetCubic::orientation_derivatives(robot, &thin_q.q, &dq_mid);
                let q = self.set.enclose_q(&n.angles);
                let dq = self.set.enclose_derivatives(&n.angles);
                let d2q = self.set.enclose_second_derivatives(&n.angles);
                let h = DetCubic::orientation_hessian(robot, &q, &dq, &d2q);
                let off = n.offsets;
                let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
                let weights: [Interval; 6] = pairs.map(|(k, l)| {
                    if k == l {
                        off[k].sqr() * gough_core::point(0.5)
                    } else {
                        off[k] * off[l]
                    }
                });
                let mut c = [gough_core::point(0.0); 64];
                for (m, cm) in c.iter_mut().enumerate() {
                    let (i, j, k) = (m / 16, (m / 4) % 4, m % 4);
                    if i + j + k > 3 {
                        continue;
                    }
                    let mut v = value.coeff(i, j, k);
                    for (gk, o) in g.iter().zip(&off) {
                        v += gk.coeff(i, j, k) * *o;
                    }
                    for (hp, w) in h.iter().zip(&weights) {
                        v += hp.coeff(i, j, k) * *w;
                    }
                    *cm = v;
                }
                DetCubic::from_coefficients(c)
            };
            let grad = [0, 1, 2].map(|k| det.derivative(k));
            Box::new(MeanValueDet { det, grad })
        })
    }

    /// The cover of the set by the nodes at `depth` (fewer where a node cannot split).
    pub fn cover(&self, depth: u32) -> Vec<&Node> {
        let mut out = Vec::new();
        let mut stack = vec![&self.root];
        while let Some(n) = stack.pop() {
            match (n.depth < depth).then(|| self.children(n)).flatten() {
                Some([a, b]) => {
                    stack.push(b);
                    stack.push(a);
                }
                None => out.push(n),
            }
        }
        out
    }
}

/// Which workspace over the set.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum SetMode {
    /// Positions in W(Q) for every Q of the set (Merlet's total orientation workspace).
    Total,
    /// Positions in W(Q) for some Q of the set (the inclusive orientation workspace).
    Inclusive,
}

impl SetMode {
    /// Parses `total | inclusive`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "total" => Some(Self::Total),
            "inclusive" => Some(Self::Inclusive),
            _ => None,
        }
    }
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Total => "total",
            Self::Inclusive => "inclusive",
        }
    }
}

/// The separator of the total or inclusive orientation workspace on position boxes.
pub struct SetWorkspaceSep<'a> {
    pub tree: &'a SetTree,
    pub mode: SetMode,
    /// Total mode with pose limits: their covers and orientations.
    limits: Option<LimitCovers>,
    /// Per leg, `(outer, inner)` squared stroke ranges (outward / inward rounded).
    ranges: [(Interval, Interval); 6],
    ratio: f64,
    budget: u32,
}

impl<'a> SetWorkspaceSep<'a> {
    #[must_use]
    pub fn new(tree: &'a SetTree, mode: SetMode) -> Self {
        // As `Workspace::new`: outer from [inf ρ_min, sup ρ_max] (outward), inner from
        // [sup ρ_min, inf ρ_max] (inward), valid for every member of a family.
        let ranges = std::array::from_fn(|i| {
            let [lo, hi] = tree.robot.legs[i].stroke_iv();
            (
                sq_ranges(lo.inf(), hi.sup()).0,
                sq_ranges(lo.sup(), hi.inf()).1,
            )
        });
        // `Workspace::new` builds the joint cones and interference tests from the family's
        // interval centres and joints, so the limit verdicts hold for every member too.
        let limits = (mode == SetMode::Total && tree.robot.has_limits()).then(|| {
            let nodes = tree
                .cover(LIMIT_COVER_DEPTH)
                .into_iter()
                .map(|n| Workspace::new(&tree.robot, &tree.set.enclose(&n.angles)))
                .collect();
            let joints: Vec<JointsOverSet> = tree
                .cover(JOINT_COVER_DEPTH)
                .into_iter()
                .filter_map(|n| {
                    let q = tree.set.enclose_q(&n.angles);
                    let mid = tree.set.at(OrientationSet::mid(&n.angles));
                    JointsOverSet::new(
                        &tree.robot,
                        &mid.q,
                        &q,
                        &tree.set.enclose_derivatives(&n.angles),
                        &n.mid_centers,
                        &n.centers,
                        n.offsets,
                    )
                })
                .collect();
            let b = tree.set.angles();
            let mut at = vec![OrientationSet::mid(&b)];
            for c in 0..8 {
                at.push([0, 1, 2].map(|k| b[k][(c >> k) & 1]));
            }
            let points = at
                .into_iter()
                .map(|a| Workspace::new(&tree.robot, &tree.set.at(a)))
                .collect();
            LimitCovers {
                nodes,
                joints,
                points,
            }
        });
        Self {
            tree,
            mode,
            limits,
            ranges,
            // Tilt-and-torsion sets span every azimuth: their covers need finer nodes.
            ratio: match tree.set {
                OrientationSet::TiltTorsion { .. } => TILT_REFINE_RATIO,
                OrientationSet::EulerRange { .. } => REFINE_RATIO,
            },
            budget: match tree.set {
                OrientationSet::TiltTorsion { .. } => TILT_NODE_BUDGET,
                OrientationSet::EulerRange { .. } => NODE_BUDGET,
            },
        }
    }

    /// The shell of leg i over `x × n` in mean-value form, a separator on x.
    ///
    /// `ρ_i²(p, θ) = |p − c_i(θ_mid)|² + ∇_θ ρ_i²(p, ξ)·(θ − θ_mid)` for some ξ of the sub-box
    /// (mean-value theorem), and `∂ρ_i²/∂θ_k = 2 l_i · (∂Q/∂θ_k) b_i ∈ G_k` over `x × n`
    /// (`l_i = p − c_i ∈ x − C_i`). With `R = Σ_k G_k (Θ_k − θ_mid,k)`, for every p ∈ x and θ of
    /// the sub-box `ρ_i² − |p − c_i(θ_mid)|² ∈ R`, so the shell about the *thin* centre
    /// `c_i(θ_mid)` with the squared ranges shifted by −R (outward for the outer range, inward
    /// for the inner one) proves "inside for every θ" and "outside for every θ" — and, with a
    /// thin centre, contracts as sharply as at one orientation.
    fn mean_value_shell(&self, x: &IntervalBox, i: usize, n: &Node) -> SepShell {
        let mut l = [gough_core::point(0.0); 3];
        for (k, lk) in l.iter_mut().enumerate() {
            *lk = x.get(k) - n.centers[i][k];
        }
        let mut r = gough_core::point(0.0);
        for k in 0..3 {
            let d = n.dq_b[i][k];
            let g = gough_core::point(2.0) * (l[0] * d[0] + l[1] * d[1] + l[2] * d[2]);
            r += g * n.offsets[k];
        }
        let (outer, inner) = self.ranges[i];
        let p = gough_core::point;
        let outer = if r.is_empty() || r.is_entire() {
            gough_core::iv(0.0, f64::INFINITY)
        } else {
            let lo = (p(outer.inf()) - p(r.sup())).inf();
            let hi = (p(outer.sup()) - p(r.inf())).sup();
            gough_core::iv(lo, hi)
        };
        let inner = if inner.is_empty() || r.is_empty() || !r.is_common_interval() {
            Interval::EMPTY
        } else {
            let lo = (p(inner.inf()) - p(r.inf())).sup();
            let hi = (p(inner.sup()) - p(r.sup())).inf();
            if lo <= hi {
                gough_core::iv(lo, hi)
            } else {
                Interval::EMPTY
            }
        };
        SepShell {
            dims: [0, 1, 2],
            center: n.mid_centers[i],
            outer,
            inner,
        }
    }

    /// f64 heuristic: the corner of n whose leg-i shell the box's midpoint violates most (or
    /// fits least), a candidate witness orientation for an Outer claim.
    fn worst_corner(&self, x: &IntervalBox, i: usize, n: &Node) -> usize {
        let m = x.midpoint();
        let [lo, hi] = self.tree.robot.legs[i].stroke;
        let viol = |c: &[Interval; 3]| {
            let d = ((m[0] - c[0].mid()).powi(2)
                + (m[1] - c[1].mid()).powi(2)
                + (m[2] - c[2].mid()).powi(2))
            .sqrt();
            (d - hi).max(lo - d)
        };
        (0..n.corner_centers.len())
            .max_by(|&a, &b| {
                viol(&n.corner_centers[a][i]).total_cmp(&viol(&n.corner_centers[b][i]))
            })
            .unwrap_or(0)
    }

    /// f64 heuristic: the corner of n at which the box's midpoint has the most slack over the
    /// six legs, a candidate witness orientation for an Inner claim (inclusive).
    fn best_corner(&self, x: &IntervalBox, n: &Node) -> usize {
        let m = x.midpoint();
        let slack = |cs: &[[Interval; 3]; 6]| {
            (0..6)
                .map(|i| {
                    let [lo, hi] = self.tree.robot.legs[i].stroke;
                    let c = cs[i];
                    let d = ((m[0] - c[0].mid()).powi(2)
                        + (m[1] - c[1].mid()).powi(2)
                        + (m[2] - c[2].mid()).powi(2))
                    .sqrt();
                    (hi - d).min(d - lo)
                })
                .fold(f64::INFINITY, f64::min)
        };
        (0..n.corner_centers.len())
            .max_by(|&a, &b| slack(&n.corner_centers[a]).total_cmp(&slack(&n.corner_centers[b])))
            .unwrap_or(0)
    }

    fn shell(&self, i: usize, center: [Interval; 3]) -> SepShell {
        SepShell {
            dims: [0, 1, 2],
            center,
            outer: self.ranges[i].0,
            inner: self.ranges[i].1,
        }
    }

    /// Refines the cover of the set breadth-first for the box x: `visit(n, part of the
    /// parent)` says what node n leaves of the box. `None` when a node decided the whole box;
    /// else the parts left by the nodes of the final cover (decided nodes leave none).
    fn cover_parts(
        &self,
        mut visit: impl FnMut(&'a Node, &IntervalBox) -> Step,
        x: &IntervalBox,
    ) -> Option<Vec<IntervalBox>> {
        let mut budget = self.budget;
        let mut cover: VecDeque<(&'a Node, IntervalBox)> = VecDeque::new();
        let mut done: Vec<IntervalBox> = Vec::new();
        let mut push = |st: Step, n: &'a Node, cover: &mut VecDeque<(&'a Node, IntervalBox)>| {
            match st {
                Step::Decisive => return true,
                Step::Decided => {}
                Step::Refine(b) => cover.push_back((n, b)),
                Step::Keep(b) => done.push(b),
            }
            false
        };
        let root = &self.tree.root;
        if push(visit(root, x), root, &mut cover) {
            return None;
        }
        while budget > 0 {
            let Some((n, e)) = cover.pop_front() else {
                break;
            };
            let Some([a, b]) = self.tree.children(n) else {
                push(Step::Keep(e), n, &mut cover);
                continue;
            };
            budget -= 1;
            if push(visit(a, &e), a, &mut cover) || push(visit(b, &e), b, &mut cover) {
                return None;
            }
        }
        done.extend(cover.into_iter().map(|(_, e)| e));
        Some(done)
    }

    /// A separator of `T_i = ⋂_{Q ∈ set} shell_i(Q)`, refining the cover breadth-first.
    ///
    /// Each node n of the current cover carries `E_n` with `x \ E_n ⊆ T_i(n)`: its own x_in
    /// intersected with its parent's `E` (`T_i(parent) ⊆ T_i(n)`). The result's x_in is the hull
    /// of the `E_n` over the cover (intersection rule), its x_out the intersection of every
    /// x_out met (each node's and each midpoint's: `T_i ⊆ T_i(n) ⊆ shell_i(Q_mid)`).
    fn leg_total(&self, x: &IntervalBox, i: usize) -> Sep {
        let empty = IntervalBox::empty(x.dim());
        let mut x_out = *x;
        let xout = &mut x_out;
        let visit = |n: &'a Node, parent: &IntervalBox| -> Step {
            let (a, o) = self.shell(i, n.centers[i]).separate(x);
            *xout = xout.intersection(&o);
            if xout.is_empty() {
                return Step::Decisive;
            }
            let e = a.intersection(parent);
            if e.is_empty() {
                return Step::Decided;
            }
            let (_, mo) = self.shell(i, n.mid_centers[i]).separate(x);
            *xout = xout.intersection(&mo);
            if xout.is_empty() {
                return Step::Decisive;
            }
            if !n.thin {
                // T_i ⊆ shell_i(Q_corner) too.
                let j = self.worst_corner(x, i, n);
                let (_, co) = self.shell(i, n.corner_centers[j][i]).separate(x);
                *xout = xout.intersection(&co);
                if xout.is_empty() {
                    return Step::Decisive;
                }
            }
            let e = if !n.thin {
                let (a, o) = self.mean_value_shell(x, i, n).separate(x);
                *xout = xout.intersection(&o);
                if xout.is_empty() {
                    return Step::Decisive;
                }
                let e = e.intersection(&a);
                if e.is_empty() {
                    return Step::Decided;
                }
                e
            } else {
                e
            };
            let spread = n.spread[i];
            if n.depth < MAX_DEPTH && spread > self.ratio * x.max_width() {
                Step::Refine(e)
            } else {
                Step::Keep(e)
            }
        };
        match self.cover_parts(visit, x) {
            None => (*x, empty),
            Some(parts) => (parts.iter().fold(empty, |h, e| h.hull(e)), x_out),
        }
    }

    /// The six shells at one set of centres, intersected (early exit when one proves outside).
    fn all_legs(&self, x: &IntervalBox, centers: &[[Interval; 3]; 6]) -> Sep {
        let mut xin = IntervalBox::empty(x.dim());
        let mut xout = *x;
        for (i, c) in centers.iter().enumerate() {
            let (a, o) = self.shell(i, *c).separate(x);
            if o.is_empty() {
                return (*x, o);
            }
            xin = xin.hull(&a);
            xout = xout.intersection(&o);
        }
        (xin, xout)
    }

    /// f64 heuristic: the stroke slack of each leg at position `m` and angles `a`.
    fn slacks_at(&self, m: &[f64], a: [f64; 3]) -> [f64; 6] {
        let q = self.tree.set.matrix_f64(a);
        self.tree.robot.legs.each_ref().map(|leg| {
            let l: [f64; 3] = std::array::from_fn(|r| {
                m[r] + q[r][0] * leg.platform[0]
                    + q[r][1] * leg.platform[1]
                    + q[r][2] * leg.platform[2]
                    - leg.base[r]
            });
            let d = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            (leg.stroke[1] - d).min(d - leg.stroke[0])
        })
    }

    /// f64 heuristic: angles of the set that maximise `score` (and its value), by a compass
    /// search from the best of the set's midpoint and corners.
    fn compass(&self, score: impl Fn([f64; 3]) -> f64) -> ([f64; 3], f64) {
        let b = self.tree.set.angles();
        let mut best = OrientationSet::mid(&b);
        let mut f = score(best);
        for j in 0..8 {
            let a = std::array::from_fn(|k| b[k][(j >> k) & 1]);
            let v = score(a);
            if v > f {
                (best, f) = (a, v);
            }
        }
        let mut step: [f64; 3] = std::array::from_fn(|k| 0.25 * (b[k][1] - b[k][0]));
        for _ in 0..WITNESS_STEPS {
            let mut moved = false;
            for k in 0..3 {
                for dir in [-1.0, 1.0] {
                    let mut a = best;
                    a[k] = (a[k] + dir * step[k]).clamp(b[k][0], b[k][1]);
                    let v = score(a);
                    if v > f {
                        (best, f, moved) = (a, v, true);
                    }
                }
            }
            if !moved {
                step = step.map(|s| 0.5 * s);
            }
        }
        (best, f)
    }

    /// f64 heuristic: angles at which position `m` has the most stroke slack over the six
    /// legs, and that slack.
    fn best_angles(&self, m: &[f64]) -> ([f64; 3], f64) {
        self.compass(|a| {
            self.slacks_at(m, a)
                .into_iter()
                .fold(f64::INFINITY, f64::min)
        })
    }

    /// The mean-value enclosure in the angles of `ρ_i²` over `x × b`, from the angle box's
    /// [`AngleForms`]: `(F, G, natural)` with `ρ_i²(p, θ) ∈ F + Σ_k G_k δ_k` for p ∈ x, θ ∈ b,
    /// δ = θ − θ_mid (F: `|p − c_i(θ_mid)|²` over x; G_k: `2 l_i · (∂Q/∂θ_k) b_i` over x × b),
    /// and the natural enclosure of `ρ_i²` over x × b.
    fn leg_forms(
        &self,
        x: &IntervalBox,
        a: &AngleForms,
        i: usize,
    ) -> (Interval, [Interval; 3], Interval) {
        use gough_core::point as p;
        // The family's enclosures of a_i and b_i: the forms hold for every member.
        let leg = &self.tree.robot.legs[i];
        let bi = crate::kin::platform::<Interval>(leg);
        let ai = crate::kin::base::<Interval>(leg);
        let (qb, qmb) = (crate::kin::rotate(&a.q, bi), crate::kin::rotate(&a.qm, bi));
        let mut f = p(0.0);
        let mut nat = p(0.0);
        let mut lvec = [p(0.0); 3];
        for r in 0..3 {
            f += (x.get(r) - (ai[r] - qmb[r])).sqr();
            lvec[r] = x.get(r) - (ai[r] - qb[r]);
            nat += lvec[r].sqr();
        }
        let g: [Interval; 3] = std::array::from_fn(|k| {
            let dqb = crate::kin::rotate(&a.d[k], bi);
            p(2.0) * (lvec[0] * dqb[0] + lvec[1] * dqb[1] + lvec[2] * dqb[2])
        });
        (f, g, nat)
    }

    /// Gauss–Seidel on `F + Σ_k G_k δ_k ∈ target` over δ; `false` when no δ is left.
    fn contract_delta(
        f: Interval,
        g: &[Interval; 3],
        delta: &mut [Interval; 3],
        target: Interval,
    ) -> bool {
        for k in 0..3 {
            let mut rest = f;
            for j in (0..3).filter(|&j| j != k) {
                rest += g[j] * delta[j];
            }
            if (rest + g[k] * delta[k]).intersection(target).is_empty() {
                return false;
            }
            if g[k].contains(0.0) || !g[k].is_common_interval() {
                continue;
            }
            delta[k] = delta[k].intersection((target - rest) / g[k]);
            if delta[k].is_empty() {
                return false;
            }
        }
        true
    }

    /// The angle box `b` cut to `θ_mid + δ` (outward); `None` when empty.
    fn cut(b: &AngleBox, delta: &[Interval; 3]) -> Option<AngleBox> {
        let m = OrientationSet::mid(b);
        let mut out = *b;
        for k in 0..3 {
            let t = gough_core::point(m[k]) + delta[k];
            let (lo, hi) = (b[k][0].max(t.inf()), b[k][1].min(t.sup()));
            if lo > hi {
                return None;
            }
            out[k] = [lo, hi];
        }
        Some(out)
    }

    /// Contracts the angle box `b` to the angles at which the six leg constraints can all
    /// hold for some position of `x` (the mean-value form of each `ρ_i²` in the angles,
    /// Gauss–Seidel on `F_i + Σ_k G_ik δ_k ∈ [ρmin², ρmax²]`). `false`: no angle of `b` is
    /// left, i.e. `x ∩ W(Q) = ∅` for every Q of `b`.
    fn contract_angles(&self, x: &IntervalBox, b: &mut AngleBox) -> bool {
        // One enclosure of Q, Q(θ_mid) and ∂Q/∂θ over b serves the six legs (valid over every
        // sub-box of b, so δ can shrink leg after leg).
        let a = AngleForms::new(&self.tree.set, b);
        let mut delta = a.delta;
        for i in 0..6 {
            let outer = self.ranges[i].0;
            let (f, g, nat) = self.leg_forms(x, &a, i);
            if nat.intersection(outer).is_empty() || !Self::contract_delta(f, &g, &mut delta, outer)
            {
                return false;
            }
        }
        match Self::cut(b, &delta) {
            Some(c) => {
                *b = c;
                true
            }
            None => false,
        }
    }

    /// Proves `x ∩ I = ∅`: a branch and bound over the set's angles in which every sub-box is
    /// emptied by [`Self::contract_angles`] within `budget` contractions.
    fn excluded(&self, x: &IntervalBox, budget: u32) -> bool {
        let set = &self.tree.set;
        let mut left = budget;
        let mut stack = vec![set.angles()];
        while let Some(mut b) = stack.pop() {
            loop {
                if left == 0 {
                    return false;
                }
                left -= 1;
                let before: f64 = b.iter().map(|r| r[1] - r[0]).sum();
                if !self.contract_angles(x, &mut b) {
                    break;
                }
                let after: f64 = b.iter().map(|r| r[1] - r[0]).sum();
                if after > CONTRACT_GAIN * before {
                    match set.bisect(&b) {
                        Some((l, h)) => {
                            stack.push(h);
                            stack.push(l);
                        }
                        None => return false,
                    }
                    break;
                }
            }
        }
        true
    }

    /// A separator of `I = ⋃_{Q ∈ set} W(Q)`, refining the cover breadth-first.
    ///
    /// Each node n of the current cover carries `G_n` with `x \ G_n` outside `U(n)`: its own
    /// x_out intersected with its parent's `G` (`U(n) ⊆ U(parent)`). The result's x_out is the
    /// hull of the `G_n` over the cover (union rule), its x_in the intersection of every x_in
    /// met (each node's and each midpoint's: `W(Q_mid) ⊆ U(n) ⊆ I`).
    fn inclusive(&self, x: &IntervalBox) -> Sep {
        let empty = IntervalBox::empty(x.dim());
        let mut x_in = *x;
        let mut slack = 0.0;
        // With pose limits the inside proofs from the strokes alone do not hold: only the one
        // at Q* is kept, when every limit holds on the whole box at Q* (then
        // x \ x_in ⊆ W(Q*) ∩ L(Q*) ⊆ I). The outside proofs stand (I with limits ⊆ I).
        let limits = self.tree.robot.has_limits();
        if !self.tree.root.thin || limits {
            // W(Q*) ⊆ I at the orientation Q* of the set that suits the box's midpoint best.
            let (a, s) = if self.tree.root.thin {
                (OrientationSet::mid(&self.tree.set.angles()), 0.0)
            } else {
                self.best_angles(&x.midpoint())
            };
            slack = s;
            let ws = Workspace::new(&self.tree.robot, &self.tree.set.at(a));
            x_in = self.all_legs(x, &ws.centers).0;
            if limits && limits_verdict(&ws, x) != Verdict::Inner {
                x_in = *x;
            }
            if x_in.is_empty() {
                return (empty, *x);
            }
        }
        let xin = &mut x_in;
        let visit = |n: &'a Node, parent: &IntervalBox| -> Step {
            let (a, o) = self.all_legs(x, &n.centers);
            if !limits {
                *xin = xin.intersection(&a);
            }
            if xin.is_empty() {
                return Step::Decisive;
            }
            let g = o.intersection(parent);
            if g.is_empty() {
                return Step::Decided;
            }
            let (mi, _) = self.all_legs(x, &n.mid_centers);
            if !limits {
                *xin = xin.intersection(&mi);
            }
            if xin.is_empty() {
                return Step::Decisive;
            }
            if !n.thin {
                // W(Q_corner) ⊆ I too.
                let j = self.best_corner(x, n);
                let (ci, _) = self.all_legs(x, &n.corner_centers[j]);
                if !limits {
                    *xin = xin.intersection(&ci);
                }
                if xin.is_empty() {
                    return Step::Decisive;
                }
            }
            let spread = n.spread.iter().copied().fold(0.0, f64::max);
            let g = if !n.thin {
                let seps: Vec<SepShell> = (0..6).map(|i| self.mean_value_shell(x, i, n)).collect();
                let (a, o) = gough_core::SepInter(seps).separate(x);
                if !limits {
                    *xin = xin.intersection(&a);
                }
                if xin.is_empty() {
                    return Step::Decisive;
                }
                let g = g.intersection(&o);
                if g.is_empty() {
                    return Step::Decided;
                }
                g
            } else {
                g
            };
            if n.depth < MAX_DEPTH && spread > self.ratio * x.max_width() {
                Step::Refine(g)
            } else {
                Step::Keep(g)
            }
        };
        match self.cover_parts(visit, x) {
            None => (empty, *x),
            // The midpoint seems outside every W(Q): try to prove the whole box outside.
            // (slack is 1-Lipschitz in the position: below minus the half-diagonal, the
            // whole box seems outside.)
            Some(_) if slack < -half_diagonal(x) && self.excluded(x, EXCLUDE_BUDGET) => (*x, empty),
            Some(parts) => (x_in, parts.iter().fold(empty, |h, g| h.hull(g))),
        }
    }
}

type Sep = (IntervalBox, IntervalBox);

/// What the mean-value forms in the angles need of an angle box b: enclosures of Q over b,
/// of Q at b's midpoint and of `∂Q/∂θ_k` over b, and `δ = b − θ_mid`.
struct AngleForms {
    q: crate::kin::M3<Interval>,
    qm: crate::kin::M3<Interval>,
    d: [crate::kin::M3<Interval>; 3],
    delta: [Interval; 3],
}

impl AngleForms {
    fn new(set: &OrientationSet, b: &AngleBox) -> Self {
        let m = OrientationSet::mid(b);
        Self {
            q: set.enclose_q(b),
            qm: set.at_q(m),
            d: set.enclose_derivatives(b),
            delta: std::array::from_fn(|k| {
                gough_core::iv(b[k][0], b[k][1]) - gough_core::point(m[k])
            }),
        }
    }
}

/// Half the diagonal of a box (f64, for heuristics).
fn half_diagonal(x: &IntervalBox) -> f64 {
    0.5 * x
        .edges()
        .iter()
        .map(|e| e.wid() * e.wid())
        .sum::<f64>()
        .sqrt()
}

/// What one node says about a position box.
enum Step {
    /// The whole box is decided (total: outside; inclusive: inside).
    Decisive,
    /// Decided for this node (nothing left of the box for it).
    Decided,
    /// Undecided, worth splitting: the part left.
    Refine(IntervalBox),
    /// Undecided, not to be split: the part left.
    Keep(IntervalBox),
}

/// The pose limits of the total mode: the workspace predicates over a fine cover of the set
/// (interval Q) and at orientations of the set (its midpoint and corners, thin Q), and the
/// joint limits over a coarse cover in mean-value form.
struct LimitCovers {
    nodes: Vec<Workspace>,
    joints: Vec<JointsOverSet>,
    points: Vec<Workspace>,
}

/// The pose-limit tests (joints, interference) of one workspace predicate on a box.
fn limits_verdict(ws: &Workspace, y: &IntervalBox) -> Verdict {
    let mut inner = true;
    for t in [
        ws.joints.as_ref().map(|j| j as &dyn Test),
        ws.interference.as_ref().map(|t| t as &dyn Test),
    ]
    .into_iter()
    .flatten()
    {
        match t.test(y) {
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

impl Separator for SetWorkspaceSep<'_> {
    fn separate(&self, x: &IntervalBox) -> (IntervalBox, IntervalBox) {
        self.separate_known(x, &mut 0)
    }
    /// Total mode: bit i (i < 6) is leg i's stroke constraint for every orientation of the
    /// set, bit 6 the pose limits for every orientation; skipped, each contributes `(∅, [x])`.
    fn separate_known(&self, x: &IntervalBox, known: &mut u32) -> (IntervalBox, IntervalBox) {
        match self.mode {
            SetMode::Total => {
                // T = ⋂_i T_i: the intersection rule over the legs, as for one orientation.
                let mut xin = IntervalBox::empty(x.dim());
                let mut xout = *x;
                for i in 0..6 {
                    if *known & (1 << i) != 0 {
                        continue;
                    }
                    let (a, o) = self.leg_total(x, i);
                    if o.is_empty() {
                        return (*x, o);
                    }
                    if a.is_empty() {
                        *known |= 1 << i;
                    }
                    xin = xin.hull(&a);
                    xout = xout.intersection(&o);
                }
                let Some(LimitCovers {
                    nodes,
                    joints,
                    points,
                }) = &self.limits
                else {
                    return (xin, xout);
                };
                // The limits L(Q) on the part y the strokes leave (as `SepThenTest`): T ⊆
                // L(Q) for each Q of the set, so L(Q) Outer on y at the midpoint or a corner
                // proves x outside T; L(Q) Inner on y for every Q of the set (each node's
                // interval Q) keeps the strokes' x_in.
                let y = xout;
                if y.is_empty() || *known & LIMITS_KNOWN != 0 {
                    return (xin, y);
                }
                if points
                    .iter()
                    .any(|w| limits_verdict(w, &y) == Verdict::Outer)
                {
                    return (*x, IntervalBox::empty(x.dim()));
                }
                // T ⊆ L(Q) at each of those orientations (the intersection rule): y minus a
                // joint cone's x_out there violates the limit at Q, so it misses T, and lies in
                // that cone's x_in, which joins x_in.
                let mut y = y;
                for w in points {
                    for c in w.joints.iter().flat_map(|j| j.separators()) {
                        let (ci, co) = c.separate(&y);
                        xin = xin.hull(&ci);
                        y = y.intersection(&co);
                        if y.is_empty() {
                            return (*x, y);
                        }
                    }
                }
                let joints_inner = || {
                    nodes.iter().all(|w| {
                        w.joints
                            .as_ref()
                            .is_none_or(|j| j.test(&y) == Verdict::Inner)
                    }) || (!joints.is_empty() && joints.iter().all(|m| m.inner(&y)))
                };
                let interference_inner = || {
                    nodes.iter().all(|w| {
                        w.interference
                            .as_ref()
                            .is_none_or(|t| t.test(&y) == Verdict::Inner)
                    })
                };
                if interference_inner() && joints_inner() {
                    // Every sub-box of x that may meet T lies in y.
                    *known |= LIMITS_KNOWN;
                    (xin, y)
                } else {
                    (xin.hull(&y), y)
                }
            }
            SetMode::Inclusive => self.inclusive(x),
        }
    }
}

/// The bit of [`SetWorkspaceSep`]'s pose limits in `Separator::separate_known`.
const LIMITS_KNOWN: u32 = 1 << 6;

/// The sign of det J over box × set: Inner when det J > 0 on all of it, Outer when det J < 0.
pub struct SetSingularity<'a> {
    pub tree: &'a SetTree,
    /// `Bernstein`, `Centered` or `Natural` (the 6×6 interval determinant is not offered).
    pub method: DetMethod,
}

/// Node evaluations per position box of [`SetSingularity`].
pub const SING_NODE_BUDGET: u32 = 32;
/// Deepest node [`SetSingularity`] uses (each node holds a det J cubic).
pub const SING_MAX_DEPTH: u32 = 12;

impl SetSingularity<'_> {
    /// The sign of det J on `x × n`: `Some(true)` positive, `Some(false)` negative.
    fn sign(&self, x: &IntervalBox, n: &Node, budget: &mut u32) -> Option<bool> {
        let c = self.tree.cubic(n);
        let e = match self.method {
            DetMethod::Natural => c.enclose_natural(x),
            DetMethod::Centered => c.enclose_centered(x),
            // Over Euler boxes, also the second-order Taylor form in the angles.
            _ if matches!(self.tree.set, OrientationSet::EulerRange { .. }) => {
                self.tree.det_range(x, n)
            }
            _ => c.enclose_bernstein(x),
        };
        if e.inf() > 0.0 {
            return Some(true);
        }
        if e.sup() < 0.0 {
            return Some(false);
        }
        if *budget == 0 || n.depth >= SING_MAX_DEPTH {
            return None;
        }
        let [a, b] = self.tree.children(n)?;
        *budget -= 1;
        let sa = self.sign(x, a, budget)?;
        let sb = self.sign(x, b, budget)?;
        (sa == sb).then_some(sa)
    }
}

impl Test for SetSingularity<'_> {
    fn test(&self, x: &IntervalBox) -> Verdict {
        let mut budget = SING_NODE_BUDGET;
        match self.sign(x, &self.tree.root, &mut budget) {
            Some(true) => Verdict::Inner,
            Some(false) => Verdict::Outer,
            None => Verdict::Boundary,
        }
    }
}
