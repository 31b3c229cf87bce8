//! `gough plot`, `gough export`, `gough report` and `gough figures`.

use crate::common::{bad, ModelArgs};
use crate::paving::{pave_collect, Kind, Paved};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use gough_core::Status;
use gough_viz::{slice_png, slice_svg, Axis, Ball, Plane, SliceSpec};
use serde_json::Value;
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

fn plane_name(p: &Plane) -> String {
    format!("{}{}", p.axis.name(), p.value)
}

/// MSFS ball and touching points from an msfs JSON document.
fn msfs_ball(doc: &Value) -> Option<(Ball, Vec<[f64; 3]>)> {
    let c = doc["center"].as_array()?;
    let center = [c[0].as_f64()?, c[1].as_f64()?, c[2].as_f64()?];
    let radius = doc["radius"]["lo"].as_f64()?;
    let pts = doc["touching_points"]
        .as_array()
        .map(|v| {
            v.iter()
                .filter_map(|p| Some([p[0].as_f64()?, p[1].as_f64()?, p[2].as_f64()?]))
                .collect()
        })
        .unwrap_or_default();
    Some((Ball { center, radius }, pts))
}

#[derive(Args, Clone, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Stop width of the workspace paving (mm); default 2 (report: 4, to keep the file light).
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
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Everything a picture needs.
pub struct Scene {
    pub model: crate::common::Model,
    pub ws: Paved,
    pub sing: Option<Paved>,
    pub msfs: Option<Value>,
}

impl ViewArgs {
    pub fn compute(&self) -> Result<Scene> {
        self.compute_with(2.0)
    }

    /// As [`Self::compute`], with the command's default eps.
    pub fn compute_with(&self, default_eps: f64) -> Result<Scene> {
        let eps = self.eps.unwrap_or(default_eps);
        for (name, v) in [("--eps", Some(eps)), ("--sing-eps", self.sing_eps)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(format!(
                        "{name} must be a positive number of mm, got {v}"
                    )));
                }
            }
        }
        let model = self.model.load()?;
        let ws = pave_collect(&model, Kind::Workspace, eps, None, self.threads, self.quiet)?;
        let sing = if self.no_singularity {
            None
        } else {
            Some(pave_collect(
                &model,
                Kind::Singularity,
                self.sing_eps.unwrap_or(eps),
                None,
                self.threads,
                self.quiet,
            )?)
        };
        let msfs = if self.no_msfs {
            None
        } else {
            Some(crate::msfs::certified_on(
                &model,
                self.tol,
                self.threads,
                self.quiet,
            )?)
        };
        Ok(Scene {
            model,
            ws,
            sing,
            msfs,
        })
    }
}

impl Scene {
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
            let r = self.model.region.get(2);
            (lo, hi) = (r.inf(), r.sup());
        }
        [0.25, 0.5, 0.75]
            .map(|t| Plane {
                axis: Axis::Z,
                value: lo + t * (hi - lo),
            })
            .to_vec()
    }

    pub fn title(&self, plane: &Plane) -> String {
        format!(
            "{} | {} | {} = {} mm",
            self.model.robot.name,
            self.model.orientation.label,
            plane.axis.name(),
            plane.value
        )
    }

    fn spec<'a>(
        &'a self,
        plane: Plane,
        balls: &'a [Ball],
        points: &'a [[f64; 3]],
    ) -> SliceSpec<'a> {
        let mut s = SliceSpec::new(self.title(&plane), plane, &self.ws.boxes);
        if let Some(p) = &self.sing {
            s.singular = &p.boxes;
        }
        s.balls = balls;
        s.points = points;
        s
    }

    /// SVG and/or PNG of one slice.
    pub fn slice(&self, plane: Plane, svg: Option<&Path>, png: Option<&Path>) -> Result<String> {
        let (balls, points) = match self.msfs.as_ref().and_then(msfs_ball) {
            Some((b, p)) => (vec![b], p),
            None => (vec![], vec![]),
        };
        let spec = self.spec(plane, &balls, &points);
        let text = slice_svg(&spec)?;
        if let Some(p) = svg {
            std::fs::write(p, &text).with_context(|| format!("cannot write {}", p.display()))?;
        }
        if let Some(p) = png {
            slice_png(&spec, p)?;
        }
        Ok(text)
    }

    /// The report section of a paving, with its boundary (and, if asked, inner) boxes.
    fn paving_section(p: &Paved, with_inner: bool) -> gough_report::Paving {
        let c = p.summary.counts;
        let (inner, inner_plus_boundary) = p.summary.volume_bracket();
        let boxes = |class: Status| -> Vec<gough_report::Bounds> {
            p.boxes
                .iter()
                .filter(|(_, s, _)| *s == class)
                .map(|(b, _, _)| {
                    let e = b.edges();
                    [
                        e[0].inf(),
                        e[0].sup(),
                        e[1].inf(),
                        e[1].sup(),
                        e[2].inf(),
                        e[2].sup(),
                    ]
                })
                .collect()
        };
        gough_report::Paving {
            eps: p.eps,
            method: p.method.into(),
            counts: gough_report::Counts {
                inner: c.inner,
                outer: c.outer,
                boundary: c.boundary,
                pending: c.pending,
            },
            volume: gough_report::Volume {
                inner,
                inner_plus_boundary,
            },
            elapsed_s: p.summary.elapsed.as_secs_f64(),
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
        for p in planes {
            slices.push(gough_report::Slice {
                title: self.title(p),
                svg: self.slice(*p, None, None)?,
            });
        }
        let e = self.model.region.edges();
        let r = &self.model.robot;
        let o = &self.model.orientation;
        let msfs = self.msfs.as_ref().map(msfs_section);
        Ok(gough_report::ReportData {
            title: format!("gough report: {}, {}", r.name, o.label),
            robot: Some(gough_report::Robot {
                name: r.name.clone(),
                legs: r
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
                label: o.label.clone(),
                matrix: o.mid(),
                matrix_enclosure: Some(o.q.map(|r| r.map(|e| [e.inf() + 0.0, e.sup()]))),
            }),
            region: Some([
                e[0].inf() + 0.0,
                e[0].sup(),
                e[1].inf() + 0.0,
                e[1].sup(),
                e[2].inf() + 0.0,
                e[2].sup(),
            ]),
            workspace: Some(Self::paving_section(&self.ws, true)),
            singularity: self.sing.as_ref().map(|p| Self::paving_section(p, false)),
            timings: Some(gough_report::Timings {
                workspace_s: Some(self.ws.summary.elapsed.as_secs_f64()),
                singularity_s: self.sing.as_ref().map(|p| p.summary.elapsed.as_secs_f64()),
                msfs_s: msfs.as_ref().map(|m| m.elapsed_s),
            }),
            msfs,
            slices,
            ..gough_report::ReportData::default()
        })
    }
}

/// The report's MSFS section from an msfs JSON document.
fn msfs_section(doc: &Value) -> gough_report::Msfs {
    let ball = msfs_ball(doc);
    gough_report::Msfs {
        method: doc["method"].as_str().unwrap_or("?").into(),
        feasible: doc["feasible"].as_bool().unwrap_or(false),
        center: ball.as_ref().map(|(b, _)| b.center),
        radius: ball.as_ref().map(|(b, _)| gough_report::Radius {
            lo: b.radius,
            hi: doc["radius"]["hi"].as_f64(),
        }),
        active: doc["active"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default(),
        touching_points: ball.map(|(_, p)| p).unwrap_or_default(),
        converged: doc["converged"].as_bool(),
        tol: doc["tol"].as_f64(),
        eps: doc["eps"].as_f64(),
        note: doc["note"].as_str().map(String::from),
        elapsed_s: doc["elapsed_s"].as_f64().unwrap_or(0.0),
    }
}

#[derive(Args, Clone, Debug)]
pub struct PlotArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Slice planes such as z=520 or x=0 (repeat the option); default: through the MSFS.
    #[arg(long = "plane", value_name = "AXIS=VALUE", allow_hyphen_values = true)]
    pub planes: Vec<String>,
    /// Output directory (files `slice-<plane>.svg` / `.png`).
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
    /// Image formats to write.
    #[arg(long, value_enum, default_value_t = ImageFormat::Both)]
    pub format: ImageFormat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ImageFormat {
    Svg,
    Png,
    Both,
}

/// Parses the planes (before the long computation), computes the scene, defaults the planes.
fn scene_and_planes(
    view: &ViewArgs,
    planes: &[String],
    default_eps: f64,
) -> Result<(Scene, Vec<Plane>)> {
    let planes: Vec<Plane> = planes
        .iter()
        .map(|s| parse_plane(s))
        .collect::<Result<_>>()?;
    let scene = view.compute_with(default_eps)?;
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
    let (scene, planes) = scene_and_planes(&a.view, &a.planes, 2.0)?;
    ensure_dir(&a.out_dir)?;
    for p in &planes {
        let base = a.out_dir.join(format!("slice-{}", plane_name(p)));
        let svg = (a.format != ImageFormat::Png).then(|| base.with_extension("svg"));
        let png = (a.format != ImageFormat::Svg).then(|| base.with_extension("png"));
        scene.slice(*p, svg.as_deref(), png.as_deref())?;
        for f in svg.iter().chain(png.iter()) {
            println!("wrote {}", f.display());
        }
    }
    Ok(crate::exit::OK)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MeshFormat {
    Vtk,
    Ply,
}

#[derive(Args, Clone, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// File format.
    #[arg(long, value_enum, default_value_t = MeshFormat::Vtk)]
    pub format: MeshFormat,
    /// Also write the workspace's inner boxes (default: boundary cover only).
    #[arg(long)]
    pub inner: bool,
    /// Output directory.
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
}

pub fn export(a: ExportArgs) -> Result<u8> {
    let scene = a.view.compute()?;
    ensure_dir(&a.out_dir)?;
    let ext = match a.format {
        MeshFormat::Vtk => "vtk",
        MeshFormat::Ply => "ply",
    };
    let ws_classes: &[Status] = if a.inner {
        &[Status::Inner, Status::Boundary, Status::Pending]
    } else {
        &[Status::Boundary, Status::Pending]
    };
    let bar = crate::common::progress_bar(a.view.quiet, "export");
    let write_boxes = |name: &str, p: &Paved, classes: &[Status]| -> Result<()> {
        let path = a.out_dir.join(format!("{name}.{ext}"));
        let mut cb = |d: u64, t: u64| bar.set_message(format!("{name}: {d}/{t} boxes"));
        let n = match a.format {
            MeshFormat::Vtk => gough_viz::vtk::write_vtk(&path, &p.boxes, classes, Some(&mut cb))?,
            MeshFormat::Ply => {
                gough_viz::ply::write_ply_boxes(&path, &p.boxes, classes, Some(&mut cb))?
            }
        };
        println!("wrote {} ({n} boxes)", path.display());
        Ok(())
    };
    write_boxes("workspace", &scene.ws, ws_classes)?;
    if let Some(s) = &scene.sing {
        write_boxes("singularity", s, &[Status::Boundary, Status::Pending])?;
    }
    bar.finish_and_clear();
    if let Some((ball, pts)) = scene.msfs.as_ref().and_then(msfs_ball) {
        let path = a.out_dir.join(format!("msfs-ball.{ext}"));
        match a.format {
            MeshFormat::Vtk => {
                gough_viz::vtk::write_vtk_ball(&path, &ball, 24, 48)?;
                let pp = a.out_dir.join("msfs-points.vtk");
                gough_viz::vtk::write_vtk_points(&pp, &pts)?;
                println!("wrote {}", pp.display());
            }
            MeshFormat::Ply => gough_viz::ply::write_ply_ball(&path, &ball, 24, 48)?,
        }
        println!("wrote {}", path.display());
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
    /// Output HTML file.
    #[arg(long, short, default_value = "gough-report.html")]
    pub output: PathBuf,
}

pub fn report(a: ReportArgs) -> Result<u8> {
    let (scene, planes) = scene_and_planes(&a.view, &a.planes, 4.0)?;
    let data = scene.report_data(&planes)?;
    gough_report::write_html(&a.output, &data)?;
    println!(
        "report {} | workspace: {} boundary boxes | singularity: {} boundary boxes | msfs radius {}",
        a.output.display(),
        scene.ws.summary.counts.boundary,
        scene.sing.as_ref().map_or(0, |p| p.summary.counts.boundary),
        scene.msfs.as_ref().map_or("-".to_string(), |m| format!("[{}, {}] mm", m["radius"]["lo"], m["radius"]["hi"]))
    );
    Ok(crate::exit::OK)
}
