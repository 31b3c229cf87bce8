//! `gough msfs`.

use crate::checkpoint::{self, CheckpointArgs, Inputs, Saver};
use crate::common::{bad, progress_bar, ModelArgs};
use crate::paving::check_eps;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use gough_core::Flow;
use gough_robot::model::MsfsReportRun;
use gough_robot::msfs::{MsfsError, MsfsState};
use gough_robot::{
    parse_region, DetMethod, Model, ModelError, MsfsOptions, MsfsReport, MsfsResult, PaperOptions,
};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MsfsMethod {
    /// Certified global optimum with a proved radius bracket.
    Certified,
    /// The paper's Alg. A + B + C (greedy; radius known to about eps).
    Paper,
}

#[derive(Args, Clone, Debug)]
pub struct MsfsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Method.
    #[arg(long, value_enum, default_value_t = MsfsMethod::Certified)]
    pub method: MsfsMethod,
    /// Certified method: stop when r_hi − r_lo ≤ tol (mm).
    #[arg(long, default_value_t = 1e-6, allow_hyphen_values = true)]
    pub tol: f64,
    /// Also require the ball to lie inside the region (not only its centre).
    #[arg(long)]
    pub ball_in_region: bool,
    /// Paper method: Alg. A stop width (mm).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub eps: f64,
    /// Paper method: det J enclosure used by its Alg. A (`paper` is the naive 6x6 interval
    /// determinant, far slower and wider).
    #[arg(long, default_value = "bernstein")]
    pub det_method: String,
    /// Paper method: initial guess box x0:x1,y0:y1,z0:z1 (default: around the largest inner box).
    #[arg(long, allow_hyphen_values = true)]
    pub guess: Option<String>,
    /// Certified method: centre-box budget (then the bracket so far, exit code 3).
    #[arg(long, default_value_t = MsfsOptions::default().max_boxes)]
    pub max_boxes: u64,
    /// Certified method: time budget in seconds (then the bracket so far, exit code 3).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Certified method: budget of boxes over all the ball proofs (default 20,000,000; for a
    /// family of robots 100,000, whose proofs near a member's singular surface are slow:
    /// raise it when a family's run ends on its budget).
    #[arg(long)]
    pub max_proof_boxes: Option<u64>,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the JSON result to FILE (`-` for stdout).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// No progress indicator.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// Time budget of the views' MSFS over an orientation set (tilt-and-torsion sets can take
/// minutes to reach tol; the views then draw the ball of the bracket so far).
const VIEW_SET_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(60);

/// The certified MSFS with `tol`, with a progress indicator (for reports and figures).
pub fn certified(m: &Model, tol: f64, threads: usize, quiet: bool) -> Result<MsfsReport> {
    let pb = progress_bar(quiet, "msfs");
    let r = m.msfs(&MsfsOptions {
        tol,
        threads,
        time_limit: m.orientation_set().map(|_| VIEW_SET_TIME_LIMIT),
        ..MsfsOptions::default()
    })?;
    pb.finish_and_clear();
    Ok(r)
}

/// The certified method's options from the flags.
fn certified_options(a: &MsfsArgs) -> Result<MsfsOptions> {
    if !(a.tol.is_finite() && a.tol > 0.0) {
        return Err(bad(format!(
            "--tol must be a positive number of mm, got {}",
            a.tol
        )));
    }
    let defaults = MsfsOptions::default();
    #[allow(unused_mut)]
    let mut o = MsfsOptions {
        tol: a.tol,
        ball_in_region: a.ball_in_region,
        max_boxes: a.max_boxes,
        threads: crate::common::threads(a.threads),
        time_limit: crate::paving::time_limit(a.time_limit)?,
        cancel: None,
        max_memory: Some(gough_robot::model::default_max_memory()),
        max_proof_boxes: a.max_proof_boxes.unwrap_or(defaults.max_proof_boxes),
        family_max_proof_boxes: a.max_proof_boxes.unwrap_or(defaults.family_max_proof_boxes),
        ..defaults
    };
    #[cfg(feature = "mpi")]
    {
        o.exchange = crate::mpi::exchange();
    }
    Ok(o)
}

/// Checks the flags and runs the chosen method.
pub fn compute(m: &Model, a: &MsfsArgs) -> Result<MsfsReport> {
    let pb = progress_bar(a.quiet || crate::quiet_rank(), "msfs");
    let r = match a.method {
        MsfsMethod::Certified => m.msfs(&certified_options(a)?)?,
        MsfsMethod::Paper => {
            check_eps("--eps", a.eps)?;
            let guess = match &a.guess {
                Some(g) => Some(parse_region(g).context("--guess")?),
                None => None,
            };
            let det_method = DetMethod::parse(&a.det_method).ok_or_else(|| {
                bad(format!(
                    "unknown --det-method {:?} (bernstein | centered | natural | paper)",
                    a.det_method
                ))
            })?;
            m.paper_msfs(&PaperOptions {
                eps: a.eps,
                det_method,
                guess,
                threads: crate::common::threads(a.threads),
            })?
        }
    };
    pb.finish_and_clear();
    Ok(r)
}

/// The options of a certified MSFS that decide its output (compared on `--resume`).
fn inputs(a: &MsfsArgs, m: &Model) -> Inputs {
    let mut i = Inputs::model(m, &a.model);
    i.set("--method", "certified")
        .set("--tol", a.tol)
        .set("--ball-in-region", a.ball_in_region)
        .set("--max-boxes", a.max_boxes)
        .set("--time-limit", a.time_limit)
        .set("--max-proof-boxes", a.max_proof_boxes)
        .set("--output", &a.output);
    i
}

/// The certified MSFS with `--checkpoint` / `--resume`: the report, or `None` when a signal
/// stopped it (the state is saved).
fn compute_resumable(m: &Model, a: &MsfsArgs) -> Result<Option<(MsfsReport, Saver)>> {
    let opts = certified_options(a)?;
    let ck = &a.checkpoint;
    let (mut saver, resumed) = checkpoint::start::<MsfsState>(ck, "msfs", inputs(a, m))?;
    let (had_state, state) = match resumed {
        Some(r) => (r.state.is_some(), r.state),
        None => (false, None),
    };
    let pb = progress_bar(a.quiet, "msfs");
    let mut error = None;
    let run = m.msfs_resumable(
        &opts,
        state,
        Some(saver.interrupt_flag()),
        &mut |state| match saver.poll(|| Ok(None), state) {
            Ok(false) => Flow::Continue,
            Ok(true) => Flow::Suspend,
            Err(e) => {
                error = Some(e);
                Flow::Suspend
            }
        },
    );
    pb.finish_and_clear();
    if let Some(e) = error {
        return Err(e);
    }
    match run {
        Ok(MsfsReportRun::Finished(r)) => Ok(Some((*r, saver))),
        Ok(MsfsReportRun::Suspended(_)) => {
            saver.tell_resume();
            Ok(None)
        }
        Err(ModelError::Msfs(MsfsError::Interrupted)) => {
            // Stopped while the cover was computed: a checkpoint resumed from is still good;
            // otherwise one that says to start over.
            if !had_state {
                saver.save::<MsfsState>(None, None)?;
            }
            saver.tell_resume();
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}

pub fn run(a: MsfsArgs) -> Result<u8> {
    let m = a.model.load()?;
    #[cfg(feature = "mpi")]
    if crate::mpi::rank_size().1 > 1 && (a.checkpoint.enabled() || a.method == MsfsMethod::Paper) {
        return Err(bad(
            "across MPI ranks `gough msfs` runs the certified method without checkpoints \
             (--method paper, --checkpoint and --resume need one rank)",
        ));
    }
    let (report, saver) = if a.checkpoint.enabled() {
        if m.orientation_set().is_some() {
            return Err(bad(gough_robot::model::SET_CHECKPOINT_UNSUPPORTED));
        }
        if a.method == MsfsMethod::Paper {
            return Err(bad(
                "--checkpoint and --resume apply to the certified method only (not --method paper)",
            ));
        }
        match compute_resumable(&m, &a)? {
            Some((r, s)) => (r, Some(s)),
            None => return Ok(crate::exit::INCOMPLETE),
        }
    } else {
        (compute(&m, &a)?, None)
    };
    let code = if report.converged() {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    };
    // Across MPI ranks every rank has the report; rank 0 writes it.
    if crate::quiet_rank() {
        return Ok(code);
    }
    let text = summary(&report);
    match a.output.as_deref() {
        Some(p) if p == std::path::Path::new("-") => {
            outln!("{}", serde_json::to_string_pretty(&report)?)?;
            eprintln!("{text}");
        }
        Some(p) => {
            let json = serde_json::to_string_pretty(&report)? + "\n";
            crate::common::atomically(p, |tmp| {
                std::fs::write(tmp, &json)
                    .with_context(|| format!("cannot write output file {}", p.display()))
            })?;
            outln!("{text}")?;
        }
        None => outln!("{text}")?,
    }
    if let Some(s) = saver {
        s.finish();
    }
    Ok(code)
}

fn fmt_center(c: Option<[f64; 3]>) -> String {
    c.map_or_else(
        || "none".into(),
        |c| c.map(|v| format!("{v:.9}")).join(", "),
    )
}

/// An angle in degrees, to 1e-6, without trailing zeros.
fn fmt_angle(v: f64) -> String {
    let t = format!("{:.6}", v + 0.0);
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.into()
    }
}

/// The one-line text summary.
pub fn summary(r: &MsfsReport) -> String {
    let (robot, t) = (&r.robot.name, r.elapsed_s);
    // A default region that is not the usual upper component is named after the orientation.
    let orient = match r.region_default {
        Some(d @ gough_robot::RegionDefault::WholeWorkspace) => {
            format!("{} | default region: {}", r.orientation.label, d.name())
        }
        _ => r.orientation.label.clone(),
    };
    match &r.result {
        MsfsResult::Certified(c) if !c.feasible => match c.radius {
            Some(rad) => format!(
                "msfs [certified] robot {robot} | {orient} | no centre proved: {} | radius in [{:.9}, {:.9}] mm | {}{t:.3} s",
                c.reason.as_deref().unwrap_or("-"),
                rad.lo,
                rad.hi.unwrap_or(f64::NAN),
                if c.converged { "" } else { "NOT CONVERGED (budget reached) | " }
            ),
            None => format!(
                "msfs [certified] robot {robot} | {orient} | no feasible centre: {} | {t:.3} s",
                c.reason.as_deref().unwrap_or("-")
            ),
        },
        MsfsResult::Paper(p) if !p.feasible => format!(
            "msfs [paper] robot {robot} | {orient} | no feasible centre: {} | {t:.3} s",
            p.reason.as_deref().unwrap_or("-")
        ),
        MsfsResult::Paper(p) => format!(
            "msfs [paper Alg. A+B+C] robot {robot} | {orient} | centre ({}) | radius {:.6} mm (greedy, to about eps {} mm) | centre in workspace: {} | {t:.3} s",
            fmt_center(p.center),
            p.paper_radius.unwrap_or(f64::NAN),
            p.eps,
            p.center_in_workspace.map_or("null".to_string(), |b| b.to_string()),
        ),
        MsfsResult::Certified(c) => {
            let rad = c.radius.unwrap_or(gough_robot::Radius { lo: f64::NAN, hi: None });
            // Over a set, each constraint with the orientation at which it touches.
            let active: Vec<String> = if c.constraints.len() == c.active.len() {
                c.constraints
                    .iter()
                    .map(|a| match a.orientation() {
                        Some(e) => format!(
                            "{} at (phi={}, theta={}, psi={}) deg",
                            a.describe(),
                            fmt_angle(e[0]),
                            fmt_angle(e[1]),
                            fmt_angle(e[2])
                        ),
                        None => a.describe(),
                    })
                    .collect()
            } else {
                c.active.clone()
            };
            format!(
                "msfs [certified] robot {robot} | {orient} | centre ({}) | radius in [{:.9}, {:.9}] mm | active: {} | {}{t:.3} s",
                fmt_center(c.center),
                rad.lo,
                rad.hi.unwrap_or(f64::NAN),
                if active.is_empty() { "-".to_string() } else { active.join(", ") },
                if c.converged { "" } else { "NOT CONVERGED (budget reached) | " }
            )
        }
    }
}
