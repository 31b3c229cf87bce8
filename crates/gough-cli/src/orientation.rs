//! `gough orientation`: the certified orientation workspace at a point.

use crate::common::{atomically, bad};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use gough_robot::orientation_ws::{
    orientation_paving, AngleClass, OrientationWsReport, WitnessMember, BOX_CAP, DEFAULT_MAX_BOXES,
};
use gough_robot::{orientation_workspace, OrientationSet, OrientationWsOptions, Robot, Shape};
use gough_viz::{display_number, plane_png, plane_svg, Cell, CellClass, Curve, PlaneSpec};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShapeArg {
    /// (phi, theta) in [−α, α]² at --psi (Q = Rz(psi)·Ry(theta)·Rx(phi)).
    Box,
    /// every tilt up to α in every direction, torsion in --torsion.
    Cone,
}

#[derive(Args, Clone, Debug)]
pub struct OrientationArgs {
    /// The position p (mm).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub at: String,
    /// Robot description file (TOML); default: the embedded Table IV robot.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// The family of orientation sets whose size α is maximised.
    #[arg(long, value_enum, default_value_t = ShapeArg::Box)]
    pub shape: ShapeArg,
    /// Box shape: the fixed torsion psi (degrees; default 0).
    #[arg(long, allow_hyphen_values = true)]
    pub psi: Option<f64>,
    /// Cone shape: the torsion range T0:T1 (degrees; default 0:0).
    #[arg(long, value_name = "T0:T1", allow_hyphen_values = true)]
    pub torsion: Option<String>,
    /// Stop when α_hi − α_lo ≤ tol (degrees).
    #[arg(long, default_value_t = 1e-6, allow_hyphen_values = true)]
    pub tol: f64,
    /// Largest α searched (degrees; default and maximum 90 for the box, 180 for the cone). With
    /// no violation up to it the answer is `alpha = [cap, cap]`, `capped: true`.
    #[arg(long, allow_hyphen_values = true)]
    pub cap: Option<f64>,
    /// Budget of angle boxes (then the bracket so far, exit code 3).
    #[arg(long, default_value_t = DEFAULT_MAX_BOXES)]
    pub max_boxes: u64,
    /// Time budget in seconds (then the bracket so far, exit code 3).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Write the JSON result to FILE (`-` for stdout).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Draw the certified angle paving around α (SVG or PNG, by extension): box (phi, theta) at
    /// psi; cone (azimuth, tilt) at torsion T0 in polar coordinates.
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Option<PathBuf>,
    /// No progress indicator.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Parses `X,Y,Z` (mm).
fn parse_at(s: &str) -> Result<[f64; 3]> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    if v.len() != 3 {
        return Err(bad(format!(
            "--at must be three comma-separated numbers X,Y,Z (mm), got {s:?}"
        )));
    }
    let mut p = [0.0; 3];
    for (k, t) in v.iter().enumerate() {
        p[k] = t
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("--at: not a finite number: {t:?}")))?;
    }
    Ok(p)
}

/// The shape from `--shape`, `--psi`, `--torsion`.
fn shape(a: &OrientationArgs) -> Result<Shape> {
    match a.shape {
        ShapeArg::Box => {
            if a.torsion.is_some() {
                return Err(bad(
                    "--torsion applies to --shape cone (the box shape takes --psi)",
                ));
            }
            let psi = a.psi.unwrap_or(0.0);
            if !psi.is_finite() {
                return Err(bad(format!("--psi must be a finite angle, got {psi}")));
            }
            Ok(Shape::Box { psi: psi + 0.0 })
        }
        ShapeArg::Cone => {
            if a.psi.is_some() {
                return Err(bad(
                    "--psi applies to --shape box (the cone shape takes --torsion T0:T1)",
                ));
            }
            let torsion = match &a.torsion {
                // `parse_torsion` normalises −0.
                Some(t) => OrientationSet::parse_torsion(t).context("--torsion")?,
                None => [0.0, 0.0],
            };
            Ok(Shape::Cone { torsion })
        }
    }
}

fn options(a: &OrientationArgs, shape: Shape) -> Result<OrientationWsOptions> {
    if !(a.tol.is_finite() && a.tol > 0.0) {
        return Err(bad(format!(
            "--tol must be a positive number of degrees, got {}",
            a.tol
        )));
    }
    if a.max_boxes == 0 {
        return Err(bad("--max-boxes must be at least 1"));
    }
    Ok(OrientationWsOptions {
        shape,
        tol: a.tol,
        max_boxes: a.max_boxes,
        time_limit: crate::paving::time_limit(a.time_limit)?,
        cap: a.cap,
    })
}

fn plot_kind(p: &Path) -> Result<bool> {
    match p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => Ok(true),
        Some("png") => Ok(false),
        _ => Err(bad(format!(
            "--plot must name a .svg or .png file, got {}",
            p.display()
        ))),
    }
}

pub fn run(a: OrientationArgs) -> Result<u8> {
    let p = parse_at(&a.at)?;
    let shape = shape(&a)?;
    let opts = options(&a, shape)?;
    if let Some(pl) = &a.plot {
        plot_kind(pl)?;
    }
    let robot = match &a.robot {
        Some(f) => Robot::from_file(f)?,
        None => Robot::table4(),
    };
    let pb = crate::common::progress_bar(a.quiet, "orientation");
    let report = orientation_workspace(&robot, p, &opts).map_err(|e| bad(e.to_string()))?;
    pb.finish_and_clear();
    let text = summary(&report);
    if let Some(pl) = &a.plot {
        draw(&robot, &report, pl)?;
    }
    match a.output.as_deref() {
        Some(o) if o == Path::new("-") => {
            outln!("{}", serde_json::to_string_pretty(&report)?)?;
            eprintln!("{text}");
        }
        Some(o) => {
            let json = serde_json::to_string_pretty(&report)? + "\n";
            atomically(o, |tmp| {
                std::fs::write(tmp, &json)
                    .with_context(|| format!("cannot write output file {}", o.display()))
            })?;
            outln!("{text}")?;
        }
        None => outln!("{text}")?,
    }
    Ok(if report.converged || report.stalled {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    })
}

/// The figure of `gough figures`: the certified orientation workspace of Table IV at `p` in
/// `shape` (default options), drawn to `path`.
pub fn figure(p: [f64; 3], shape: Shape, path: &Path) -> Result<()> {
    let opts = OrientationWsOptions::new(shape);
    let robot = Robot::table4();
    let report = orientation_workspace(&robot, p, &opts).map_err(|e| bad(e.to_string()))?;
    draw(&robot, &report, path)
}

fn shape_text(s: &Shape) -> String {
    match s {
        Shape::Box { psi } => format!("box (phi, theta) in [-a, a]^2 at psi {psi} deg"),
        Shape::Cone { torsion } => {
            format!("cone tilt <= a, torsion {}:{} deg", torsion[0], torsion[1])
        }
    }
}

/// The one-line text summary.
pub fn summary(r: &OrientationWsReport) -> String {
    let [x, y, z] = r.point;
    let head = format!(
        "orientation robot {} | point ({x}, {y}, {z}) mm | {}",
        r.robot.name,
        shape_text(&r.shape)
    );
    let tail = format!("{} boxes | {:.3} s", r.boxes, r.elapsed_s);
    let Some(al) = r.alpha else {
        return format!(
            "{head} | not feasible: {} | {tail}",
            r.reason.as_deref().unwrap_or("-")
        );
    };
    let mut s = format!("{head} | alpha in [{:.9}, {:.9}] deg", al.lo, al.hi);
    if r.capped {
        s.push_str(&format!(" (capped at {} deg: no violation)", r.cap));
    }
    if !r.feasible {
        s.push_str(&format!(
            " | not feasible: {}",
            r.reason.as_deref().unwrap_or("-")
        ));
    }
    if let Some(b) = &r.binding {
        let [ph, th, ps] = b.euler;
        s.push_str(&format!(
            " | limit: {} at euler ({ph:.6}, {th:.6}, {ps:.6})",
            b.constraint
        ));
        if let Some(t) = &b.tilt_torsion {
            s.push_str(&format!(
                " = azimuth {:.6}, tilt {:.6}, torsion {:.6}",
                t.azimuth, t.tilt, t.torsion
            ));
        }
        s.push_str(" deg");
        if let Some(m) = b.member {
            s.push_str(match m {
                WitnessMember::EveryMember => " (every member)",
                WitnessMember::Nominal => " (nominal member)",
                WitnessMember::Corner => " (a tolerance corner member)",
            });
        }
    }
    if r.stalled {
        s.push_str(" | bracket wider than tol: held by the tolerances (the family's enclosure)");
    } else if !r.converged {
        s.push_str(" | NOT CONVERGED (budget reached)");
    }
    format!("{s} | {tail}")
}

/// The plot: box shape in (phi, theta) at psi; cone in polar coordinates (tilt·cos a,
/// tilt·sin a) at torsion T0.
fn draw(robot: &Robot, r: &OrientationWsReport, path: &Path) -> Result<()> {
    let svg = plot_kind(path)?;
    let alpha = r.alpha.map(|a| a.lo);
    let half = match r.alpha {
        Some(a) if a.hi > 0.0 => (1.5 * a.hi).min(r.cap),
        _ => 10.0f64.min(r.cap),
    };
    let Some(paving) = orientation_paving(robot, r.point, r.shape, half, half / 100.0, 200_000)
        .map_err(|e| bad(e.to_string()))?
    else {
        eprintln!("warning: no plot: det J has no proved sign at the centre orientation");
        return Ok(());
    };
    let class = |c: AngleClass| match c {
        AngleClass::Inside => CellClass::Inside,
        AngleClass::Outside => CellClass::Outside,
        AngleClass::Singular => CellClass::Singular,
        AngleClass::Boundary => CellClass::Boundary,
    };
    // Titles: rounded, with the minus sign U+2212.
    let point_text = |p: [f64; 3]| {
        format!(
            "({}, {}, {})",
            display_number(p[0], 3),
            display_number(p[1], 3),
            display_number(p[2], 3)
        )
    };
    let polar = |a: f64, t: f64| [t * a.to_radians().cos(), t * a.to_radians().sin()];
    let (cells, curves, title, xl, yl, range): (Vec<Cell>, Vec<Curve>, String, &str, &str, _) =
        match r.shape {
            Shape::Box { psi } => {
                let cells = paving
                    .cells
                    .iter()
                    .map(|(b, c)| Cell::rect(b[0], b[1], class(*c)))
                    .collect();
                let curves = alpha
                    .filter(|a| *a > 0.0)
                    .map(|a| Curve {
                        label: format!("alpha_lo = {a:.6} deg"),
                        points: vec![[-a, -a], [a, -a], [a, a], [-a, a], [-a, -a]],
                    })
                    .into_iter()
                    .collect();
                let h = half.min(BOX_CAP);
                (
                    cells,
                    curves,
                    format!(
                        "orientation workspace at {} mm, psi = {} deg",
                        point_text(r.point),
                        display_number(psi, 3)
                    ),
                    "phi [deg]",
                    "theta [deg]",
                    [-h, h, -h, h],
                )
            }
            Shape::Cone { torsion } => {
                let cells = paving
                    .cells
                    .iter()
                    .map(|(b, c)| {
                        let [a0, a1] = b[0];
                        let [t0, t1] = b[1];
                        let n = ((a1 - a0) / 3.0).ceil().max(1.0) as usize;
                        let mut poly: Vec<[f64; 2]> = (0..=n)
                            .map(|k| polar(a0 + (a1 - a0) * k as f64 / n as f64, t1))
                            .collect();
                        if t0 > 0.0 {
                            poly.extend(
                                (0..=n)
                                    .rev()
                                    .map(|k| polar(a0 + (a1 - a0) * k as f64 / n as f64, t0)),
                            );
                        } else {
                            poly.push([0.0, 0.0]);
                        }
                        Cell {
                            polygon: poly,
                            class: class(*c),
                        }
                    })
                    .collect();
                let curves = alpha
                    .filter(|a| *a > 0.0)
                    .map(|a| Curve {
                        label: format!("tilt = alpha_lo = {a:.6} deg"),
                        points: (0..=360).map(|k| polar(f64::from(k), a)).collect(),
                    })
                    .into_iter()
                    .collect();
                (
                    cells,
                    curves,
                    format!(
                        "orientation workspace at {} mm, cone at torsion {} deg",
                        point_text(r.point),
                        display_number(torsion[0], 3)
                    ),
                    "tilt * cos(azimuth) [deg]",
                    "tilt * sin(azimuth) [deg]",
                    [-half, half, -half, half],
                )
            }
        };
    let mut spec = PlaneSpec::new(title, xl, yl, &cells);
    spec.curves = &curves;
    spec.range = Some(range);
    atomically(path, |tmp| {
        if svg {
            let text = plane_svg(&spec)?;
            std::fs::write(tmp, text)
                .with_context(|| format!("cannot write plot {}", path.display()))
        } else {
            plane_png(&spec, tmp).map_err(anyhow::Error::from)
        }
    })
}
