//! `gough plot`, `gough export`, `gough report` and `gough figures`.

use crate::common::{atomically, bad, ModeArg, ModelArgs};
use crate::paving::{check_eps, pave_collect, Kind};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use gough_core::Status;
use gough_robot::{
    Model, ModelError, MsfsReport, MsfsResult, OrientationSet, PavedBox, Paving, SetMode,
};
use gough_viz::{slice_png, slice_svg, Axis, Ball, Plane, SliceSpec};
use std::path::{Path, PathBuf};

/// Parses `z=520` (also `x=…`, `y=…`).
pub fn parse_plane(s: &str) -> Result<Plane> {
    let (a, v) = s
        .split_once('=')
        .ok_or_else(|| bad(format!("plane must look like z=520, got {s:?}")))?;
    let axis = match a.trim() {
        "x" => Axis::X,
        "y" => Axis::Y,
        "z" => Axis::Z,
        o => return Err(bad(format!("plane axis must be x, y or z, got {o:?}"))),
    };
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| bad(format!("plane value is not a number: {v:?}")))?;
    if !value.is_finite() {
        return Err(bad("plane value must be finite"));
    }
    Ok(Plane { axis, value })
}

/// Parses `--extent x0:x1,y0:y1` (plot coordinates: the slice's horizontal then vertical axis).
pub fn parse_extent(s: &str) -> Result<[f64; 4]> {
    let err = || {
        bad(format!(
            "--extent must look like -100:100,-50:50 (u0:u1,v0:v1 in mm, u0 < u1, v0 < v1), got {s:?}"
        ))
    };
    let mut out = [0.0; 4];
    let mut parts = s.split(',');
    for k in 0..2 {
        let (a, b) = parts
            .next()
            .and_then(|p| p.split_once(':'))
            .ok_or_else(err)?;
        let (a, b): (f64, f64) = (
            a.trim().parse().map_err(|_| err())?,
            b.trim().parse().map_err(|_| err())?,
        );
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(err());
        }
        (out[2 * k], out[2 * k + 1]) = (a, b);
    }
    if parts.next().is_some() {
        return Err(err());
    }
    Ok(out)
}

/// Decimals of plane values in titles and file names (more when two planes need them).
const PLANE_DECIMALS: usize = 2;

/// The file-name stem of each plane (`z520`, `z520.2`, `x-12.5`) and the decimals it keeps:
/// [`PLANE_DECIMALS`], or as many more as tell it apart from the other planes of the run. Two
/// planes that still share a name (the same plane twice) are an error.
pub fn plane_names(planes: &[Plane]) -> Result<Vec<(String, usize)>> {
    let out = plane_stems(planes);
    for (i, (n, _)) in out.iter().enumerate() {
        if let Some(j) = out[..i].iter().position(|(m, _)| m == n) {
            return Err(bad(format!(
                "planes {} and {} give the same file name slice-{n}: give each plane once",
                plane_text(&planes[j], 17),
                plane_text(&planes[i], 17)
            )));
        }
    }
    Ok(out)
}

/// As [`plane_names`], without the check (the report embeds its slices, no file per plane).
fn plane_stems(planes: &[Plane]) -> Vec<(String, usize)> {
    let name = |p: &Plane, d: usize| format!("{}{}", p.axis.name(), gough_viz::decimal(p.value, d));
    let mut out: Vec<(String, usize)> = Vec::with_capacity(planes.len());
    for (i, p) in planes.iter().enumerate() {
        let mut d = PLANE_DECIMALS;
        while d < 17
            && planes
                .iter()
                .enumerate()
                .any(|(j, q)| j != i && q.value != p.value && name(q, d) == name(p, d))
        {
            d += 1;
        }
        out.push((name(p, d), d));
    }
    out
}

/// `z=520.2` (ASCII, as on the command line).
fn plane_text(p: &Plane, decimals: usize) -> String {
    format!(
        "{}={}",
        p.axis.name(),
        gough_viz::decimal(p.value, decimals)
    )
}

/// `theta=-40` as `theta=−40`: a `-` that starts a number (after `=`, `:`, `,`, `(`, a space
/// or at the start, before a digit) becomes the minus sign U+2212.
pub fn minus_signs(s: &str) -> String {
    let chars: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len() + 8);
    for (k, &c) in chars.iter().enumerate() {
        let starts = k == 0 || matches!(chars[k - 1], '=' | ':' | ',' | '(' | '[' | ' ');
        let digit = chars
            .get(k + 1)
            .is_some_and(|d| d.is_ascii_digit() || *d == '.');
        out.push(if c == '-' && starts && digit {
            '\u{2212}'
        } else {
            c
        });
    }
    out
}

/// MSFS ball (radius: the proved lower end) and touching points.
pub fn msfs_ball(r: &MsfsReport) -> Option<(Ball, Vec<[f64; 3]>)> {
    let center = r.center()?;
    let radius = r.radius()?.lo;
    Some((Ball { center, radius }, r.touching_points().to_vec()))
}

#[derive(Args, Clone, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Stop width of the workspace paving (mm); default 2.
    #[arg(long, allow_hyphen_values = true)]
    pub eps: Option<f64>,
    /// Stop width of the singularity paving (mm); default: same as --eps.
    #[arg(long)]
    pub sing_eps: Option<f64>,
    /// Skip the singularity paving.
    #[arg(long)]
    pub no_singularity: bool,
    /// Skip the MSFS.
    #[arg(long)]
    pub no_msfs: bool,
    /// MSFS tolerance (mm).
    #[arg(long, default_value_t = 1e-6, allow_hyphen_values = true)]
    pub tol: f64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Memory budget in MB of the pavings; default: half of the physical memory or of the
    /// address-space limit. A paving that does not fit is refused.
    #[arg(long, value_name = "MB")]
    pub max_memory: Option<f64>,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
    /// Over --euler-range / --tilt-max: the total (every orientation of the set, default) or
    /// the inclusive (some orientation) workspace.
    #[arg(long, value_enum)]
    pub mode: Option<ModeArg>,
    /// Box budget of the singularity paving (then the undecided boxes are Pending and not
    /// drawn); default: 10000000, over an orientation set 262144 (the sign of det J over a
    /// set is decided on small sets only).
    #[arg(long, value_name = "N")]
    pub sing_max_boxes: Option<u64>,
}

/// `gough report --eps` help.
pub const REPORT_EPS_HELP: &str =
    "Stop width of the workspace paving (mm); default 4 (to keep the file light)";

/// Default box budget of the singularity paving of the views over an orientation set.
pub const SET_SING_MAX_BOXES: u64 = 1 << 18;

/// Everything a picture needs.
pub struct Scene {
    pub model: Model,
    pub ws: Paving,
    pub sing: Option<Paving>,
    pub msfs: Option<MsfsReport>,
    /// What the views could not show as asked (e.g. an MSFS that ended on a budget), said once
    /// on stderr and kept for the report.
    pub notes: Vec<String>,
    /// Axes of every slice (`--extent`); `None`: framed on each section.
    pub extent: Option<[f64; 4]>,
}

/// The paper's MSFS is refused for passive-joint limits and leg interference, and for a family
/// of robots (tolerances).
fn msfs_unavailable(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(c.downcast_ref::<ModelError>(),
                 Some(ModelError::Option(m)) if m == gough_robot::model::FAMILY_UNSUPPORTED
                     || m == gough_robot::model::JOINTS_UNSUPPORTED)
    })
}

/// E.g. `total orientation workspace over euler-range zyx (phi=-5:5, ...) deg`, for a model over
/// an orientation set.
#[must_use]
pub fn set_label(model: &Model) -> Option<String> {
    model
        .orientation_set()
        .map(|(set, mode)| format!("{} orientation workspace over {}", mode.name(), set.label()))
}

impl ViewArgs {
    pub fn compute(&self) -> Result<Scene> {
        self.compute_with(2.0)
    }

    /// As [`Self::compute`], with the command's default eps.
    pub fn compute_with(&self, default_eps: f64) -> Result<Scene> {
        let eps = self.eps.unwrap_or(default_eps);
        check_eps("--eps", eps)?;
        if let Some(v) = self.sing_eps {
            check_eps("--sing-eps", v)?;
        }
        if self.sing_max_boxes == Some(0) {
            return Err(bad("--sing-max-boxes must be at least 1"));
        }
        let model = crate::common::load_paving_model(&self.model, self.mode, true)?;
        let threads = crate::common::threads(self.threads);
        let budget = crate::common::max_memory(self.max_memory)?;
        let mut notes = Vec::new();
        if model.robot().is_family() {
            notes.push(
                "the robot is a family (tolerances): inner and outer boxes hold for every \
                 member, the MSFS ball is the robust one (of every member); the legs listed are \
                 the nominal values"
                    .to_string(),
            );
        }
        let ws = pave_collect(
            &model,
            Kind::Workspace,
            eps,
            threads,
            budget,
            self.quiet,
            None,
        )?;
        let sing = if self.no_singularity {
            None
        } else {
            let max_boxes = self
                .sing_max_boxes
                .or_else(|| model.orientation_set().map(|_| SET_SING_MAX_BOXES));
            let p = pave_collect(
                &model,
                Kind::Singularity,
                self.sing_eps.unwrap_or(eps),
                threads,
                budget,
                self.quiet,
                max_boxes,
            )?;
            if !p.report.converged {
                notes.push(format!(
                    "the singularity paving stopped on its budget of {} boxes (--sing-max-boxes): \
                     {} boxes where the sign of det J is undecided are not drawn; the singular \
                     boxes shown are those that reached eps",
                    max_boxes.unwrap_or(gough_robot::model::DEFAULT_MAX_BOXES),
                    p.report.counts.pending
                ));
            }
            Some(p)
        };
        let msfs = if self.no_msfs {
            None
        } else {
            match crate::msfs::certified(&model, self.tol, threads, self.quiet) {
                Ok(r) => {
                    if !r.converged() {
                        notes.push(format!(
                            "the MSFS search ended on a budget before reaching tol {} mm: the ball drawn has its proved radius",
                            self.tol
                        ));
                    }
                    Some(r)
                }
                Err(e) if msfs_unavailable(&e) => {
                    notes.push(format!("no MSFS ball: {e}"));
                    None
                }
                Err(e) => return Err(e),
            }
        };
        for n in &notes {
            eprintln!("note: {n}");
        }
        Ok(Scene {
            model,
            ws,
            sing,
            msfs,
            notes,
            extent: None,
        })
    }
}

/// The singular cover is clipped to the workspace's bounding box grown by this fraction of its
/// diagonal, ...
pub const CLIP_MARGIN_FRACTION: f64 = 0.1;
/// ... and at least this many mm.
pub const CLIP_MARGIN_MIN_MM: f64 = 10.0;

/// `--no-clip` help.
const NO_CLIP_HELP: &str = "Keep the whole singular cover; by default the singular boxes \
    that do not meet the workspace's bounding box grown by 10 % of its diagonal (at least 10 mm) \
    are left out";

/// What [`Scene::clip_singular`] left out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clipped {
    /// Singular boxes left out.
    pub removed: usize,
    /// Singular boxes before.
    pub total: usize,
    /// The margin (mm).
    pub margin: f64,
}

impl Clipped {
    /// E.g. `singular cover clipped: 12 of 4096 boxes outside the workspace's bounding box
    /// + 40.2 mm left out (--no-clip keeps them)`.
    pub fn text(&self) -> String {
        format!(
            "singular cover clipped: {} of {} boxes outside the workspace's bounding box + {} mm \
             left out (--no-clip keeps them)",
            self.removed,
            self.total,
            gough_viz::display_number(self.margin, 1)
        )
    }
}

impl Scene {
    /// Bounding box of the workspace cover (inner, boundary and pending boxes); `None` if it is
    /// empty.
    pub fn workspace_bounds(&self) -> Option<[(f64, f64); 3]> {
        let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
        let mut any = false;
        for (x, s, _) in &self.ws.boxes {
            if *s == Status::Outer {
                continue;
            }
            any = true;
            for (k, e) in b.iter_mut().enumerate() {
                e.0 = e.0.min(x.get(k).inf());
                e.1 = e.1.max(x.get(k).sup());
            }
        }
        (any && b.iter().all(|e| e.0.is_finite() && e.1.is_finite())).then_some(b)
    }

    /// Leaves out the singular boxes that do not meet the workspace's bounding box grown by
    /// [`CLIP_MARGIN_FRACTION`] of its diagonal (at least [`CLIP_MARGIN_MIN_MM`]). `None`:
    /// nothing to clip (no singular paving, or an empty workspace). The paving's counts and
    /// volumes stay those of the whole paving.
    pub fn clip_singular(&mut self) -> Option<Clipped> {
        let b = self.workspace_bounds()?;
        let sing = self.sing.as_mut()?;
        let diag = b.iter().map(|e| (e.1 - e.0).powi(2)).sum::<f64>().sqrt();
        let margin = (CLIP_MARGIN_FRACTION * diag).max(CLIP_MARGIN_MIN_MM);
        // The drawn boxes: det J may vanish (boundary) or undecided (pending).
        let drawn = |s: &Status| matches!(s, Status::Boundary | Status::Pending);
        let total = sing.boxes.iter().filter(|e| drawn(&e.1)).count();
        sing.boxes.retain(|(x, s, _)| {
            !drawn(s)
                || (0..3)
                    .all(|k| x.get(k).sup() >= b[k].0 - margin && x.get(k).inf() <= b[k].1 + margin)
        });
        let kept = sing.boxes.iter().filter(|e| drawn(&e.1)).count();
        Some(Clipped {
            removed: total - kept,
            total,
            margin,
        })
    }

    /// Default planes: through the MSFS centre and at ±r/2, else three z levels of the paving.
    pub fn default_planes(&self) -> Vec<Plane> {
        if let Some((b, _)) = self.msfs.as_ref().and_then(msfs_ball) {
            let z = b.center[2];
            return [z - b.radius / 2.0, z, z + b.radius / 2.0]
                .map(|value| Plane {
                    axis: Axis::Z,
                    value,
                })
                .to_vec();
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (b, _, _) in &self.ws.boxes {
            lo = lo.min(b.get(2).inf());
            hi = hi.max(b.get(2).sup());
        }
        if !lo.is_finite() {
            let r = self.model.region().get(2);
            (lo, hi) = (r.inf(), r.sup());
        }
        [0.25, 0.5, 0.75]
            .map(|t| Plane {
                axis: Axis::Z,
                value: lo + t * (hi - lo),
            })
            .to_vec()
    }

    /// E.g. `table4 | identity | z = 534.85 mm`: the plane rounded to 2 decimals, minus sign U+2212.
    pub fn title(&self, plane: &Plane) -> String {
        self.title_with(plane, PLANE_DECIMALS)
    }

    /// As [`Self::title`], with the plane value rounded to `decimals`.
    pub fn title_with(&self, plane: &Plane, decimals: usize) -> String {
        format!(
            "{} | {} | {} = {} mm",
            self.model.robot().name,
            minus_signs(&self.orientation_text()),
            plane.axis.name(),
            gough_viz::display_number(plane.value, decimals)
        )
    }

    /// The orientation's label, or for a set e.g. `total orientation workspace over
    /// euler-range zyx (phi=-5:5, ...) deg`.
    pub fn orientation_text(&self) -> String {
        set_label(&self.model).unwrap_or_else(|| self.model.orientation().label.clone())
    }

    pub fn spec<'a>(
        &'a self,
        plane: Plane,
        balls: &'a [Ball],
        points: &'a [[f64; 3]],
    ) -> SliceSpec<'a> {
        let mut s = SliceSpec::new(self.title(&plane), plane, &self.ws.boxes);
        if let Some(p) = &self.sing {
            s.singular = &p.boxes;
        }
        if let Some((_, mode)) = self.model.orientation_set() {
            s.labels.inner = format!("inner ({} workspace)", mode.name());
            s.labels.boundary = format!("boundary ({})", mode.name());
            s.labels.singular = "singular (over the set)".into();
        }
        s.balls = balls;
        s.points = points;
        s.extent = self.extent;
        if !self.model.region_is_default() {
            let r = self.model.region();
            s.region = Some(std::array::from_fn(|k| (r.get(k).inf(), r.get(k).sup())));
        }
        s
    }

    /// SVG and/or PNG of one slice.
    pub fn slice(&self, plane: Plane, svg: Option<&Path>, png: Option<&Path>) -> Result<String> {
        self.slice_titled(plane, None, svg, png)
    }

    /// As [`Self::slice`], with `title` instead of [`Self::title`] when given.
    pub fn slice_titled(
        &self,
        plane: Plane,
        title: Option<String>,
        svg: Option<&Path>,
        png: Option<&Path>,
    ) -> Result<String> {
        let (balls, points) = match self.msfs.as_ref().and_then(msfs_ball) {
            Some((b, p)) => (vec![b], p),
            None => (vec![], vec![]),
        };
        let mut spec = self.spec(plane, &balls, &points);
        if let Some(t) = title {
            spec.title = t;
        }
        let text = slice_svg(&spec)?;
        if let Some(p) = svg {
            atomically(p, |tmp| {
                std::fs::write(tmp, &text).with_context(|| format!("cannot write {}", p.display()))
            })?;
        }
        if let Some(p) = png {
            atomically(p, |tmp| Ok(slice_png(&spec, tmp)?))?;
        }
        Ok(text)
    }

    /// The report section of a paving, with its boundary (and, if asked, inner) boxes.
    fn paving_section(p: &Paving, with_inner: bool) -> gough_report::Paving {
        let r = &p.report;
        let boxes = |class: Status| -> Vec<gough_report::Bounds> {
            p.of_class(class)
                .map(|b| PavedBox::new(b, class, 0).bounds)
                .collect()
        };
        gough_report::Paving {
            eps: r.eps,
            method: r.method.clone(),
            counts: gough_report::Counts {
                inner: r.counts.inner,
                outer: r.counts.outer,
                boundary: r.counts.boundary,
                pending: r.counts.pending,
            },
            volume: gough_report::Volume {
                inner: r.volume.inner,
                inner_plus_boundary: r.volume.inner_plus_boundary,
            },
            elapsed_s: r.elapsed_s,
            boundary: boxes(Status::Boundary),
            inner: if with_inner {
                boxes(Status::Inner)
            } else {
                Vec::new()
            },
        }
    }

    /// The data of the HTML report (schema `gough-report/1`).
    pub fn report_data(&self, planes: &[Plane]) -> Result<gough_report::ReportData> {
        let mut slices = Vec::new();
        for (p, (_, d)) in planes.iter().zip(plane_stems(planes)) {
            let title = self.title_with(p, d);
            slices.push(gough_report::Slice {
                svg: self.slice_titled(*p, Some(title.clone()), None, None)?,
                title,
            });
        }
        let r = &self.ws.report;
        let msfs = self.msfs.as_ref().map(msfs_section);
        Ok(gough_report::ReportData {
            title: format!(
                "gough report: {}, {}",
                r.robot.name,
                self.orientation_text()
            ),
            orientation_set: self
                .model
                .orientation_set()
                .map(|(set, mode)| report_set(set, mode)),
            notes: self.notes.clone(),
            robot: Some(gough_report::Robot {
                name: r.robot.name.clone(),
                legs: r
                    .robot
                    .legs
                    .iter()
                    .map(|l| gough_report::Leg {
                        base: l.base,
                        platform: l.platform,
                        stroke: l.stroke,
                    })
                    .collect(),
            }),
            orientation: Some(gough_report::Orientation {
                label: r.orientation.label.clone(),
                matrix: r.orientation.matrix,
                matrix_enclosure: Some(r.orientation.matrix_enclosure),
            }),
            region: Some(std::array::from_fn(|k| r.region[k / 2][k % 2])),
            workspace: Some(Self::paving_section(&self.ws, true)),
            singularity: self.sing.as_ref().map(|p| Self::paving_section(p, false)),
            timings: Some(gough_report::Timings {
                workspace_s: Some(r.elapsed_s),
                singularity_s: self.sing.as_ref().map(|p| p.report.elapsed_s),
                msfs_s: msfs.as_ref().map(|m| m.elapsed_s),
            }),
            msfs,
            slices,
            ..gough_report::ReportData::default()
        })
    }
}

/// The report's orientation set.
fn report_set(set: &OrientationSet, mode: SetMode) -> gough_report::OrientationSet {
    let ranges: Vec<(&str, [f64; 2])> = match set {
        OrientationSet::EulerRange { ranges: r } => {
            vec![("phi", r.phi), ("theta", r.theta), ("psi", r.psi)]
        }
        OrientationSet::TiltTorsion { ranges: r } => {
            vec![("tilt", r.tilt), ("torsion", r.torsion)]
        }
    };
    gough_report::OrientationSet {
        kind: set.kind().into(),
        label: set.label(),
        ranges: ranges
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        mode: Some(mode.name().into()),
    }
}

/// The report's MSFS section.
fn msfs_section(r: &MsfsReport) -> gough_report::Msfs {
    let (method, feasible, active, converged, tol, eps, note) = match &r.result {
        MsfsResult::Certified(c) => (
            "certified",
            c.feasible,
            c.active.clone(),
            Some(c.converged),
            Some(c.tol),
            None,
            c.reason.clone(),
        ),
        MsfsResult::Paper(p) => (
            "paper",
            p.feasible,
            Vec::new(),
            None,
            None,
            Some(p.eps),
            Some(p.reason.clone().unwrap_or_else(|| p.note.clone())),
        ),
    };
    gough_report::Msfs {
        method: method.into(),
        feasible,
        center: r.center(),
        radius: r
            .radius()
            .map(|x| gough_report::Radius { lo: x.lo, hi: x.hi }),
        active,
        touching_points: r.touching_points().to_vec(),
        converged,
        tol,
        eps,
        note,
        elapsed_s: r.elapsed_s,
    }
}

#[derive(Args, Clone, Debug)]
pub struct PlotArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Slice planes such as z=520 or x=0 (repeat the option); default: through the MSFS.
    #[arg(long = "plane", value_name = "AXIS=VALUE", allow_hyphen_values = true)]
    pub planes: Vec<String>,
    /// Axes of the slices, u0:u1,v0:v1 in mm (the slice's horizontal then vertical axis: y, z
    /// for x=…; x, z for y=…; x, y for z=…); default: the section's workspace boxes, MSFS circle
    /// and touching points, with a 5 % margin.
    #[arg(long, value_name = "U0:U1,V0:V1", allow_hyphen_values = true)]
    pub extent: Option<String>,
    /// Output directory (files `slice-<plane>.svg` / `.png`, e.g. `slice-z520.svg`,
    /// `slice-z520.25.png`; the value keeps 2 decimals, more when two planes need them).
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
    /// Image formats to write.
    #[arg(long, value_enum, default_value_t = ImageFormat::Both)]
    pub format: ImageFormat,
    /// Write the one slice (one --plane) to FILE instead, SVG or PNG by its extension
    /// (.svg / .png); --out-dir and --format do not apply.
    #[arg(long, short, value_name = "FILE", conflicts_with_all = ["out_dir", "format"])]
    pub output: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ImageFormat {
    Svg,
    Png,
    Both,
}

/// Parses the planes and the extent (before the long computation), computes the scene,
/// defaults the planes.
fn scene_and_planes(
    view: &ViewArgs,
    planes: &[String],
    extent: Option<&str>,
    default_eps: f64,
) -> Result<(Scene, Vec<Plane>)> {
    let planes: Vec<Plane> = planes
        .iter()
        .map(|s| parse_plane(s))
        .collect::<Result<_>>()?;
    let extent = extent.map(parse_extent).transpose()?;
    let mut scene = view.compute_with(default_eps)?;
    scene.extent = extent;
    let planes = if planes.is_empty() {
        scene.default_planes()
    } else {
        planes
    };
    Ok((scene, planes))
}

fn ensure_dir(d: &Path) -> Result<()> {
    std::fs::create_dir_all(d).with_context(|| format!("cannot create directory {}", d.display()))
}

pub fn plot(a: PlotArgs) -> Result<u8> {
    if let Some(out) = &a.output {
        // Checked before the long computation.
        let svg = match out.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("svg") => true,
            Some(e) if e.eq_ignore_ascii_case("png") => false,
            _ => {
                return Err(bad(format!(
                    "--output {}: the file name must end in .svg or .png",
                    out.display()
                )))
            }
        };
        if a.planes.len() != 1 {
            return Err(bad("--output writes one slice: give exactly one --plane"));
        }
        let (scene, planes) = scene_and_planes(&a.view, &a.planes, a.extent.as_deref(), 2.0)?;
        let (s, p) = if svg {
            (Some(out.as_path()), None)
        } else {
            (None, Some(out.as_path()))
        };
        scene.slice(planes[0], s, p)?;
        outln!("wrote {}", out.display())?;
        return Ok(crate::exit::OK);
    }
    // Same plane twice: refused before the long computation.
    let given: Vec<Plane> = a
        .planes
        .iter()
        .map(|s| parse_plane(s))
        .collect::<Result<_>>()?;
    plane_names(&given)?;
    let (scene, planes) = scene_and_planes(&a.view, &a.planes, a.extent.as_deref(), 2.0)?;
    let names = plane_names(&planes)?;
    ensure_dir(&a.out_dir)?;
    for (p, (name, decimals)) in planes.iter().zip(names) {
        // Not `with_extension`: it would cut `slice-z520.2` at its decimal point.
        let file = |ext: &str| a.out_dir.join(format!("slice-{name}.{ext}"));
        let svg = (a.format != ImageFormat::Png).then(|| file("svg"));
        let png = (a.format != ImageFormat::Svg).then(|| file("png"));
        let title = scene.title_with(p, decimals);
        scene.slice_titled(*p, Some(title), svg.as_deref(), png.as_deref())?;
        for f in svg.iter().chain(png.iter()) {
            outln!("wrote {}", f.display())?;
        }
    }
    Ok(crate::exit::OK)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MeshFormat {
    /// VTK XML: `.vtu` box sets, `.vtp` ball and points, a `.pvd` collection of them.
    Vtu,
    /// VTK legacy ASCII `.vtk` files (also `--format vtk`).
    #[value(name = "vtk-legacy", alias = "vtk")]
    VtkLegacy,
    /// ASCII PLY.
    Ply,
}

#[derive(Args, Clone, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// File format: vtu (VTK XML, default: box sets as `.vtu` with cell data `class`, `depth`
    /// and field data robot, orientation, eps, method; the ball and touching points as `.vtp`;
    /// `gough.pvd` opens them all in ParaView), vtk-legacy (ASCII `.vtk`, also `vtk`) or ply
    /// (face properties `class`, `depth` and the plots' colour `red`, `green`, `blue`: MeshLab
    /// and ParaView show it).
    #[arg(long, value_enum, default_value_t = MeshFormat::Vtu)]
    pub format: MeshFormat,
    /// Also write the workspace's inner boxes (default: boundary cover only).
    #[arg(long)]
    pub inner: bool,
    #[arg(long, help = NO_CLIP_HELP)]
    pub no_clip: bool,
    /// Output directory.
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
}

/// Field data of a `.vtu` / `.vtp` file of the scene.
fn scene_fields(scene: &Scene, p: Option<&Paving>) -> gough_viz::vtu::Fields {
    use gough_viz::vtu::Field;
    let mut f = vec![
        (
            "robot".to_string(),
            Field::Text(scene.model.robot().name.clone()),
        ),
        (
            "orientation".to_string(),
            Field::Text(scene.orientation_text()),
        ),
    ];
    if let Some(p) = p {
        f.push(("eps".into(), Field::Number(p.report.eps)));
        f.push(("method".into(), Field::Text(p.report.method.clone())));
        f.push((
            "class_codes".into(),
            Field::Text("0 inner, 1 outer, 2 boundary, 3 pending".into()),
        ));
    }
    f
}

pub fn export(a: ExportArgs) -> Result<u8> {
    let mut scene = a.view.compute()?;
    ensure_dir(&a.out_dir)?;
    if let Some(l) = set_label(&scene.model) {
        outln!("workspace: the {l}")?;
    }
    if !a.no_clip {
        if let Some(c) = scene.clip_singular() {
            outln!("{}", c.text())?;
        }
    }
    let ext = match a.format {
        MeshFormat::Vtu => "vtu",
        MeshFormat::VtkLegacy => "vtk",
        MeshFormat::Ply => "ply",
    };
    let ws_classes: &[Status] = if a.inner {
        &[Status::Inner, Status::Boundary, Status::Pending]
    } else {
        &[Status::Boundary, Status::Pending]
    };
    let bar = crate::common::progress_bar(a.view.quiet, "export");
    // PLY faces take the plots' colours; the singular cover is drawn in the singular colour.
    let singular_rgb = |s: Status| match s {
        Status::Boundary => gough_viz::SINGULAR_RGB,
        s => gough_viz::class_rgb(s),
    };
    // The `.pvd` collection: (name, file).
    let mut parts: Vec<gough_viz::vtu::PvdEntry> = Vec::new();
    let mut write_boxes = |name: &str, p: &Paving, classes: &[Status]| -> Result<()> {
        let file = format!("{name}.{ext}");
        let path = a.out_dir.join(&file);
        let mut cb = |d: u64, t: u64| bar.set_message(format!("{name}: {d}/{t} boxes"));
        let n = atomically(&path, |tmp| {
            Ok(match a.format {
                MeshFormat::Vtu => gough_viz::vtu::write_vtu(
                    tmp,
                    &p.boxes,
                    classes,
                    &scene_fields(&scene, Some(p)),
                    Some(&mut cb),
                )?,
                MeshFormat::VtkLegacy => {
                    gough_viz::vtk::write_vtk(tmp, &p.boxes, classes, Some(&mut cb))?
                }
                MeshFormat::Ply if name == "singularity" => {
                    gough_viz::ply::write_ply_boxes_colored(
                        tmp,
                        &p.boxes,
                        classes,
                        &singular_rgb,
                        Some(&mut cb),
                    )?
                }
                MeshFormat::Ply => {
                    gough_viz::ply::write_ply_boxes(tmp, &p.boxes, classes, Some(&mut cb))?
                }
            })
        })?;
        parts.push(gough_viz::vtu::PvdEntry {
            name: name.into(),
            file,
        });
        outln!("wrote {} ({n} boxes)", path.display())?;
        Ok(())
    };
    write_boxes("workspace", &scene.ws, ws_classes)?;
    if let Some(s) = &scene.sing {
        write_boxes("singularity", s, &[Status::Boundary, Status::Pending])?;
    }
    bar.finish_and_clear();
    if let Some((ball, pts)) = scene.msfs.as_ref().and_then(msfs_ball) {
        let ball_ext = if a.format == MeshFormat::Vtu {
            "vtp"
        } else {
            ext
        };
        let path = a.out_dir.join(format!("msfs-ball.{ball_ext}"));
        match a.format {
            MeshFormat::Vtu => {
                use gough_viz::vtu::{Field, PvdEntry};
                let mut f = scene_fields(&scene, None);
                f.push(("radius".into(), Field::Number(ball.radius)));
                for (k, c) in ["x", "y", "z"].iter().zip(ball.center) {
                    f.push((format!("center_{k}"), Field::Number(c)));
                }
                atomically(&path, |tmp| {
                    Ok(gough_viz::vtu::write_vtp_ball(tmp, &ball, 24, 48, &f)?)
                })?;
                let pp = a.out_dir.join("msfs-points.vtp");
                let f = scene_fields(&scene, None);
                atomically(&pp, |tmp| {
                    Ok(gough_viz::vtu::write_vtp_points(tmp, &pts, &f)?)
                })?;
                parts.push(PvdEntry {
                    name: "msfs-ball".into(),
                    file: "msfs-ball.vtp".into(),
                });
                parts.push(PvdEntry {
                    name: "msfs-points".into(),
                    file: "msfs-points.vtp".into(),
                });
                outln!("wrote {}", path.display())?;
                outln!("wrote {}", pp.display())?;
            }
            MeshFormat::VtkLegacy => {
                atomically(&path, |tmp| {
                    Ok(gough_viz::vtk::write_vtk_ball(tmp, &ball, 24, 48)?)
                })?;
                let pp = a.out_dir.join("msfs-points.vtk");
                atomically(&pp, |tmp| Ok(gough_viz::vtk::write_vtk_points(tmp, &pts)?))?;
                outln!("wrote {}", pp.display())?;
                outln!("wrote {}", path.display())?;
            }
            MeshFormat::Ply => {
                atomically(&path, |tmp| {
                    Ok(gough_viz::ply::write_ply_ball(tmp, &ball, 24, 48)?)
                })?;
                outln!("wrote {}", path.display())?;
            }
        }
    }
    if a.format == MeshFormat::Vtu {
        let path = a.out_dir.join("gough.pvd");
        atomically(&path, |tmp| Ok(gough_viz::vtu::write_pvd(tmp, &parts)?))?;
        outln!("wrote {} (opens the files above together)", path.display())?;
    }
    Ok(crate::exit::OK)
}

#[derive(Args, Clone, Debug)]
pub struct ReportArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Slice planes embedded in the report (repeat); default: through the MSFS.
    #[arg(long = "plane", value_name = "AXIS=VALUE", allow_hyphen_values = true)]
    pub planes: Vec<String>,
    /// Axes of the embedded slices, u0:u1,v0:v1 in mm (as in `gough plot --extent`); default:
    /// framed on each section.
    #[arg(long, value_name = "U0:U1,V0:V1", allow_hyphen_values = true)]
    pub extent: Option<String>,
    #[arg(long, help = NO_CLIP_HELP)]
    pub no_clip: bool,
    /// Output HTML file.
    #[arg(long, short, default_value = "gough-report.html")]
    pub output: PathBuf,
}

/// Bytes of memory the report needs per embedded box (the data, its JSON text and the page).
const REPORT_BYTES_PER_BOX: u64 = 512;

pub fn report(a: ReportArgs) -> Result<u8> {
    let (mut scene, planes) = scene_and_planes(&a.view, &a.planes, a.extent.as_deref(), 4.0)?;
    if !a.no_clip {
        if let Some(c) = scene.clip_singular() {
            outln!("{}", c.text())?;
            scene.notes.push(c.text());
        }
    }
    let boxes =
        scene.ws.boxes.len() as u64 + scene.sing.as_ref().map_or(0, |p| p.report.counts.boundary);
    let budget = crate::common::max_memory(a.view.max_memory)?;
    if boxes.saturating_mul(REPORT_BYTES_PER_BOX) > budget {
        return Err(bad(format!(
            "a report of {boxes} boxes needs about {} MB, more than the memory budget of {} MB: \
             use a larger --eps or --max-memory",
            (boxes * REPORT_BYTES_PER_BOX) >> 20,
            budget >> 20
        )));
    }
    let data = scene.report_data(&planes)?;
    atomically(&a.output, |tmp| Ok(gough_report::write_html(tmp, &data)?))?;
    outln!(
        "report {} | workspace: {} boundary boxes | singularity: {} boundary boxes | msfs radius {}",
        a.output.display(),
        scene.ws.report.counts.boundary,
        scene.sing.as_ref().map_or(0, |p| p.report.counts.boundary),
        scene
            .msfs
            .as_ref()
            .and_then(MsfsReport::radius)
            .map_or("-".to_string(), |r| format!(
                "[{:.9}, {}] mm",
                r.lo,
                r.hi.map_or("null".to_string(), |h| format!("{h:.9}"))
            ))
    )?;
    Ok(crate::exit::OK)
}

/// A static 3D picture (PNG) of a scene: the workspace's boundary boxes, the singular boxes
/// within the workspace's bounding box (plus 10 %), and the MSFS ball.
pub fn view3d(scene: &Scene, title: &str, png: &Path) -> Result<()> {
    use gough_core::{IntervalBox, Status};
    let boundary: Vec<IntervalBox> = scene
        .ws
        .boxes
        .iter()
        .filter(|(_, s, _)| *s == Status::Boundary)
        .map(|(b, _, _)| *b)
        .collect();
    let frame = boundary.iter().copied().reduce(|a, b| a.hull(&b));
    let singular: Vec<IntervalBox> = match (&scene.sing, frame) {
        (Some(p), Some(f)) => {
            let grow = 0.1 * f.edges().iter().map(|e| e.wid()).fold(0.0, f64::max);
            let near = IntervalBox::from_bounds(
                &f.edges()
                    .iter()
                    .map(|e| (e.inf() - grow, e.sup() + grow))
                    .collect::<Vec<_>>(),
            )
            .ok();
            p.boxes
                .iter()
                .filter(|(b, s, _)| {
                    *s == Status::Boundary && near.is_some_and(|n| !n.intersection(b).is_empty())
                })
                .map(|(b, _, _)| *b)
                .collect()
        }
        _ => Vec::new(),
    };
    let balls: Vec<gough_viz::Ball> = scene
        .msfs
        .as_ref()
        .and_then(msfs_ball)
        .map(|(b, _)| vec![b])
        .unwrap_or_default();
    let spec = gough_viz::view3d::View3dSpec {
        title: title.to_string(),
        layers: vec![
            (&boundary[..], gough_viz::class_rgb(Status::Boundary)),
            (&singular[..], gough_viz::SINGULAR_RGB),
        ],
        balls: &balls,
        ball_rgb: [0x00, 0x72, 0xB2],
        width: 900,
        height: 700,
        azimuth_deg: -60.0,
        elevation_deg: 25.0,
    };
    atomically(png, |tmp| Ok(gough_viz::view3d::view3d_png(&spec, tmp)?))
}
