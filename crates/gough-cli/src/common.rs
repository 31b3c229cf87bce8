//! Options shared by the commands: robot, orientation, region, progress.

use anyhow::{Context, Result};
use clap::Args;
use gough_robot::model::region_of;
use gough_robot::{parse_region, Model, Orientation, OrientationSet, Robot, SetMode};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Marks an error as bad user input (exit code 2).
#[derive(Debug)]
pub struct BadInput(pub String);
impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for BadInput {}

pub fn bad(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(msg.into()))
}

/// `--threads`: 0 (all cores) or at most the core count; more is capped, with a warning.
pub fn threads(n: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    if n > cores {
        if !crate::quiet_rank() {
            eprintln!("warning: --threads {n} capped at {cores}, the number of cores");
        }
        cores
    } else {
        n
    }
}

/// A fresh temporary file name for `path`, in the same directory, with the same extension.
pub fn temp_path(path: &Path) -> PathBuf {
    static SERIAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let serial = SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp_name = match path.extension() {
        Some(ext) => format!(
            ".{}.tmp-{}-{serial}.{}",
            name,
            std::process::id(),
            ext.to_string_lossy()
        ),
        None => format!(".{name}.tmp-{}-{serial}", std::process::id()),
    };
    path.with_file_name(tmp_name)
}

/// Writes `path` atomically: `write` fills a temporary file in the same directory (same
/// extension, so writers that look at it still work), which replaces `path` only on success. A
/// failed or killed run leaves the old file or none, never a truncated one.
pub fn atomically<T>(path: &Path, write: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
    let tmp = temp_path(path);
    match write(&tmp) {
        Ok(v) => {
            std::fs::rename(&tmp, path)
                .with_context(|| format!("cannot write output file {}", path.display()))?;
            Ok(v)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// `--max-memory` in MB, or the default budget, in bytes.
pub fn max_memory(mb: Option<f64>) -> Result<u64> {
    match mb {
        None => Ok(gough_robot::model::default_max_memory()),
        Some(v) if v.is_finite() && v > 0.0 => Ok((v * 1048576.0).min(u64::MAX as f64) as u64),
        Some(v) => Err(bad(format!(
            "--max-memory must be a positive number of MB, got {v}"
        ))),
    }
}

/// An error writing to standard output.
pub fn stdout_error(e: std::io::Error) -> anyhow::Error {
    anyhow::Error::new(e).context("cannot write to standard output")
}

/// The reader of our output went away (`gough ... | head`): exit quietly, as Unix tools do.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

pub fn exit_code_for(e: &anyhow::Error) -> u8 {
    if e.chain().any(|c| {
        c.is::<BadInput>()
            || c.is::<gough_robot::RobotError>()
            || c.is::<gough_robot::OrientationError>()
            || c.is::<gough_robot::OrientationSetError>()
            || c.is::<gough_robot::RegionError>()
            || c.is::<gough_core::PaveError>()
            || c.is::<gough_robot::msfs::MsfsError>()
            || c.is::<gough_robot::ModelError>()
    }) {
        crate::exit::BAD_INPUT
    } else {
        crate::exit::FAILURE
    }
}

/// Robot, orientation and region options.
#[derive(Args, Clone, Debug, Default)]
pub struct ModelArgs {
    /// Robot description file (TOML); default: the embedded Table IV robot.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// A robot description given as TOML text (for `gough figures`; wins over `robot`).
    #[arg(skip)]
    pub robot_text: Option<String>,
    /// Orientation as a row-major rotation matrix r11,r12,r13,r21,r22,r23,r31,r32,r33.
    #[arg(long, value_name = "R11,..,R33", allow_hyphen_values = true, conflicts_with_all = ["quaternion", "euler"])]
    pub rotation_matrix: Option<String>,
    /// Orientation as a quaternion w,x,y,z (normalised here).
    #[arg(
        long,
        value_name = "W,X,Y,Z",
        allow_hyphen_values = true,
        conflicts_with = "euler"
    )]
    pub quaternion: Option<String>,
    /// Orientation as Euler angles phi,theta,psi in degrees: Q = Rz(psi)·Ry(theta)·Rx(phi).
    #[arg(long, value_name = "PHI,THETA,PSI", allow_hyphen_values = true)]
    pub euler: Option<String>,
    /// An orientation set: Euler ranges in degrees (same convention as --euler); `a:a` is one
    /// angle. workspace: total or inclusive (--mode); singularity: the sign of det J over box ×
    /// set.
    #[arg(long, value_name = "PHI0:PHI1,THETA0:THETA1,PSI0:PSI1", allow_hyphen_values = true,
          conflicts_with_all = ["rotation_matrix", "quaternion", "euler", "tilt_max"])]
    pub euler_range: Option<String>,
    /// An orientation set: every tilt up to ALPHA degrees in every direction, with the torsion
    /// range of --torsion: { Rz(a)·Ry(t)·Rz(s − a) : a ∈ [0, 360), t ∈ [0, ALPHA], s ∈ [T0, T1] }.
    #[arg(long, value_name = "ALPHA", allow_hyphen_values = true,
          conflicts_with_all = ["rotation_matrix", "quaternion", "euler"])]
    pub tilt_max: Option<f64>,
    /// Torsion range T0:T1 (degrees) of --tilt-max (default 0:0).
    #[arg(
        long,
        value_name = "T0:T1",
        allow_hyphen_values = true,
        requires = "tilt_max"
    )]
    pub torsion: Option<String>,
    /// Euler convention name (only `zyx`, the one above).
    #[arg(long, default_value = "zyx", value_name = "NAME")]
    pub euler_convention: String,

    /// Region x0:x1,y0:y1,z0:z1 in mm; default: a box proved to contain the upper workspace
    /// component (z ≥ every shell centre), from the stroke spheres, or, when that component is
    /// empty (legs pointing downwards), one proved to contain the whole workspace.
    #[arg(long, value_name = "X0:X1,Y0:Y1,Z0:Z1", allow_hyphen_values = true)]
    pub region: Option<String>,
}

impl ModelArgs {
    /// The robot, orientation and region these options name.
    pub fn load(&self) -> Result<Model> {
        self.load_with_mode(None)
    }

    /// The orientation set of `--euler-range` or `--tilt-max [--torsion]`, if any.
    pub fn orientation_set(&self) -> Result<Option<OrientationSet>> {
        if let Some(r) = &self.euler_range {
            return Ok(Some(
                OrientationSet::parse_euler_range(r).context("--euler-range")?,
            ));
        }
        if let Some(alpha) = self.tilt_max {
            let torsion = match &self.torsion {
                Some(t) => OrientationSet::parse_torsion(t).context("--torsion")?,
                None => [0.0, 0.0],
            };
            return Ok(Some(
                OrientationSet::tilt_torsion(alpha, torsion).context("--tilt-max")?,
            ));
        }
        Ok(None)
    }

    /// As [`ModelArgs::load`], with the workspace mode over an orientation set (`None`: total;
    /// refused without a set).
    pub fn load_with_mode(&self, mode: Option<SetMode>) -> Result<Model> {
        let robot = match (&self.robot_text, &self.robot) {
            (Some(t), _) => Robot::from_toml_str(t)?,
            (None, Some(p)) => Robot::from_file(p)?,
            (None, None) => Robot::table4(),
        };
        let set = self.orientation_set()?;
        if set.is_none() && mode.is_some() {
            return Err(bad(
                "--mode applies to an orientation set: give --euler-range or --tilt-max",
            ));
        }
        if let Some(set) = set {
            let region = match &self.region {
                Some(r) => Some(parse_region(r).context("--region")?),
                None => None,
            };
            let what = if self.region.is_none() {
                "default region"
            } else {
                "--region"
            };
            return region_context(
                Model::with_orientation_set(robot, set, mode.unwrap_or(SetMode::Total), region),
                what,
            );
        }
        let orientation = if let Some(m) = &self.rotation_matrix {
            Orientation::parse_matrix(m).context("--rotation-matrix")?
        } else if let Some(q) = &self.quaternion {
            Orientation::parse_quaternion(q).context("--quaternion")?
        } else if let Some(e) = &self.euler {
            if e.contains(':') {
                return Err(bad(format!(
                    "--euler {e}: one orientation phi,theta,psi; for a grid of orientations use \
                     `gough sweep msfs|workspace --euler {e}` (a range of orientations as one \
                     set: --euler-range)"
                )));
            }
            let conv = if self.euler_convention.is_empty() {
                "zyx"
            } else {
                &self.euler_convention
            };
            Orientation::parse_euler(e, conv).context("--euler")?
        } else {
            if !self.euler_convention.is_empty() && self.euler_convention != "zyx" {
                Orientation::parse_euler("0,0,0", &self.euler_convention)?;
            }
            Orientation::identity()
        };
        let region = match &self.region {
            Some(r) => Some(parse_region(r).context("--region")?),
            None => None,
        };
        region_context(
            Model::new(robot, orientation, region),
            if self.region.is_none() {
                "default region"
            } else {
                "--region"
            },
        )
    }
}

/// Names the region (`what`) in errors about it; other errors as they are.
fn region_context(m: Result<Model, gough_robot::ModelError>, what: &'static str) -> Result<Model> {
    m.map_err(|e| match e {
        gough_robot::ModelError::Region(_) => anyhow::Error::from(e).context(what),
        e => anyhow::Error::from(e),
    })
}

/// `--mode` of a workspace over an orientation set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// Positions reachable with every orientation of the set.
    Total,
    /// Positions reachable with some orientation of the set.
    Inclusive,
}

impl ModeArg {
    /// The library's mode.
    #[must_use]
    pub fn set_mode(self) -> SetMode {
        match self {
            ModeArg::Total => SetMode::Total,
            ModeArg::Inclusive => SetMode::Inclusive,
        }
    }
}

/// The model of a paving command, with `--mode` (workspace only).
pub fn load_paving_model(m: &ModelArgs, mode: Option<ModeArg>, workspace: bool) -> Result<Model> {
    if mode.is_some() && !workspace {
        return Err(bad("--mode applies to `gough workspace` only"));
    }
    m.load_with_mode(mode.map(ModeArg::set_mode))
}

/// A progress bar on stderr, hidden when stderr is not a terminal or with `quiet`.
pub fn progress_bar(quiet: bool, msg: &str) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").expect("template"),
    );
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(120));
    pb
}

/// `v` for a thin `[v, v]`, else `mid±rad` (midpoint and half-width, 6 decimals).
fn nom([lo, hi]: [f64; 2]) -> String {
    if lo == hi {
        short(lo)
    } else {
        let x = gough_core::iv(lo, hi);
        format!("{}±{}", short(x.mid()), short(x.rad()))
    }
}

/// `v` with at most 6 decimals, trailing zeros removed.
fn short(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

pub fn robot_check(path: &Path) -> Result<u8> {
    let robot = Robot::from_file(path)?;
    outln!("robot {:?}: 6 legs, valid", robot.name)?;
    outln!(
        "{:>4} {:>28} {:>28} {:>18}",
        "leg",
        "base a_i [mm]",
        "platform b_i [mm]",
        "stroke [mm]"
    )?;
    for (i, l) in robot.legs.iter().enumerate() {
        let b = l.bounds();
        outln!(
            "{:>4} {:>28} {:>28} {:>18}",
            i + 1,
            format!(
                "({}, {}, {})",
                nom(b.base[0]),
                nom(b.base[1]),
                nom(b.base[2])
            ),
            format!(
                "({}, {}, {})",
                nom(b.platform[0]),
                nom(b.platform[1]),
                nom(b.platform[2])
            ),
            format!("[{}, {}]", nom(b.stroke[0]), nom(b.stroke[1]))
        )?;
    }
    for (i, l) in robot.legs.iter().enumerate() {
        for (which, frame, j) in [
            ("base", "fixed", &l.base_joint),
            ("platform", "moving", &l.platform_joint),
        ] {
            if let Some(j) = j {
                outln!(
                    "leg {}: {which} joint angle <= {} deg from axis ({}, {}, {}) ({frame} frame)",
                    i + 1,
                    short(j.max_angle),
                    short(j.axis[0]),
                    short(j.axis[1]),
                    short(j.axis[2])
                )?;
            }
        }
    }
    let diameters: Vec<String> = robot
        .legs
        .iter()
        .enumerate()
        .filter_map(|(i, l)| l.diameter.map(|d| format!("leg {} {} mm", i + 1, short(d))))
        .collect();
    let first = robot.legs[0].diameter;
    if first.is_some() && robot.legs.iter().all(|l| l.diameter == first) {
        outln!(
            "leg diameter {} mm (every pair of legs checked for interference)",
            short(first.unwrap_or_default())
        )?;
    } else if !diameters.is_empty() {
        outln!(
            "leg diameters (interference check of every pair with diameters): {}",
            diameters.join(", ")
        )?;
    }
    if robot.has_limits() {
        outln!(
            "passive-joint limits / leg interference: workspace pavings (also over an \
             orientation set), the certified MSFS (also over a set) and the orientation \
             workspace honour them; the paper's MSFS is not available for this robot"
        )?;
    }
    if robot.is_family() {
        outln!(
            "a family of robots (manufacturing tolerances): values shown as nominal ± tolerance \
             (midpoint ± half-width of [lo, hi]); workspace and singularity pavings hold for \
             every member, and the certified MSFS gives the robust ball (of every member)"
        )?;
    }
    if !robot.is_family() && !robot.has_limits() {
        outln!(
            "MSFS radius bound min_i (rho_max - rho_min)/2 = {} mm",
            short(robot.max_ball_bound())
        )?;
    }
    match Model::new(robot, Orientation::identity(), None) {
        Ok(m) => outln!(
            "default region at identity: {}{}",
            crate::output::region_text(&region_of(m.region())),
            crate::output::region_default_text(m.region_default())
        )?,
        Err(e) => outln!("default region at identity: {e}")?,
    }
    Ok(crate::exit::OK)
}
