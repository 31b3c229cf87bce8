//! `gough workspace` and `gough singularity`.

use crate::checkpoint::{self, CheckpointArgs, Inputs, PartialOutput, Saver};
use crate::common::{bad, progress_bar, ModelArgs};
use crate::output::{self, BoxWriter, Format};
use anyhow::{Context, Result};
use clap::Args;
use gough_core::{Flow, IntervalBox, Order, PaveState, Progress, Sink, Status};
use gough_robot::model::PavingRun;
use gough_robot::{
    DetMethod, Model, Paving, PavingOptions, PavingReport, PavingTarget, WorkspaceMethod,
};
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Workspace,
    Singularity,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OrderArg {
    /// Breadth-first (the paper's list).
    Bfs,
    /// Depth-first (bounded memory).
    Dfs,
}

#[derive(Args, Clone, Debug)]
pub struct PaveArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Stop width in mm: undecided boxes no wider than this are Boundary.
    #[arg(long, default_value_t = gough_robot::model::DEFAULT_EPS, allow_hyphen_values = true)]
    pub eps: f64,
    /// Enclosure method: contract (default) | plain (the paper's). (`gough singularity`:
    /// bernstein | centered | natural | paper.)
    #[arg(long)]
    pub method: Option<String>,
    /// Box processing order.
    #[arg(long, value_enum, default_value_t = OrderArg::Bfs)]
    pub order: OrderArg,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Box budget: once reached, undecided boxes are returned as Pending (exit code 3).
    #[arg(long, default_value_t = gough_robot::model::DEFAULT_MAX_BOXES)]
    pub max_boxes: u64,
    /// Bisections of an undecided box before its pieces are separated, 1 to 4 (1: the
    /// paper's Alg. A). Default: 1 for `--method plain` and robots with joint limits, else 2.
    #[arg(long, value_name = "N")]
    pub split_levels: Option<u32>,
    /// Time budget in seconds (then Pending, exit code 3).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Memory budget in MB for the boxes waiting and kept (then Pending, exit code 3);
    /// default: half of the physical memory or of the address-space limit.
    #[arg(long, value_name = "MB")]
    pub max_memory: Option<f64>,
    /// Write the result (summary and boxes) to FILE (`-` for stdout).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Format of the result: json (summary + boxes, default) or csv (boxes only). Without
    /// --output the result goes to standard output (as with `--output -`).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Also write Outer boxes.
    #[arg(long)]
    pub include_outer: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
    /// workspace over --euler-range / --tilt-max: total (every orientation of the set,
    /// default) or inclusive (some orientation).
    #[arg(long, value_enum)]
    pub mode: Option<crate::common::ModeArg>,
}

/// `gough workspace --method` help.
pub const WORKSPACE_METHOD_HELP: &str =
    "Enclosure method: contract (default) | plain (the paper's)";
/// `gough singularity --method` help.
pub const SINGULARITY_METHOD_HELP: &str =
    "Enclosure method of det J: bernstein (default) | centered | natural | paper (interval 6x6 determinant)";
impl PaveArgs {
    /// `--format`, json by default.
    fn fmt(&self) -> Format {
        self.format.unwrap_or(Format::Json)
    }
}

/// The paving target of `kind` with `--method` (default: the best method).
pub fn target(kind: Kind, method: Option<&str>) -> Result<PavingTarget> {
    Ok(match kind {
        Kind::Workspace => PavingTarget::Workspace(match method {
            None => WorkspaceMethod::Contract,
            Some(s) => WorkspaceMethod::parse(s).ok_or_else(|| {
                bad(format!(
                    "unknown workspace --method {s:?} (contract | plain)"
                ))
            })?,
        }),
        Kind::Singularity => PavingTarget::Singularity(match method {
            None => DetMethod::Bernstein,
            Some(s) => DetMethod::parse(s).ok_or_else(|| {
                bad(format!(
                    "unknown singularity --method {s:?} (bernstein | centered | natural | paper)"
                ))
            })?,
        }),
    })
}

/// `eps` checked as a flag value.
pub fn check_eps(name: &str, eps: f64) -> Result<()> {
    if eps.is_finite() && eps > 0.0 {
        Ok(())
    } else {
        Err(bad(format!(
            "{name} must be a positive number of mm, got {eps}"
        )))
    }
}

/// `--time-limit` in seconds.
pub fn time_limit(t: Option<f64>) -> Result<Option<Duration>> {
    match t {
        Some(t) if !(t.is_finite() && t > 0.0) => Err(bad("--time-limit must be positive")),
        Some(t) => Ok(Some(
            Duration::try_from_secs_f64(t).unwrap_or(Duration::MAX),
        )),
        None => Ok(None),
    }
}

/// Paves the model's region in memory (no Outer boxes), with a progress bar and a box budget
/// (`None`: the default budget; boxes left undecided by it are Pending).
pub fn pave_collect(
    m: &Model,
    kind: Kind,
    eps: f64,
    threads: usize,
    max_memory: u64,
    quiet: bool,
    max_boxes: Option<u64>,
) -> Result<Paving> {
    let defaults = PavingOptions::new(target(kind, None)?);
    let opts = PavingOptions {
        eps,
        threads,
        max_memory: Some(max_memory),
        max_boxes: max_boxes.or(defaults.max_boxes),
        ..defaults
    };
    let pb = progress_bar(quiet, opts.target.command());
    let mut sink = output::ProgressSink(pb.clone());
    let p = m.paving(&opts, false, &mut sink)?;
    pb.finish_and_clear();
    if p.report.note.as_deref() == Some(gough_robot::model::MEMORY_NOTE) {
        return Err(bad(format!(
            "the {} paving at eps {} mm does not fit in the memory budget of {} MB: use a \
             larger --eps or --max-memory",
            opts.target.command(),
            eps,
            max_memory >> 20
        )));
    }
    Ok(p)
}

/// The one-line text summary: the command once, then the counts in the command's words
/// (`gough singularity`: `det J > 0`, `det J < 0`, `may vanish` for inner, outer, boundary).
pub fn summary_line(r: &PavingReport) -> String {
    let c = r.counts;
    let singular = r.command == "singularity";
    let counts = if singular {
        format!(
            "det J > 0 {} | det J < 0 {} | may vanish {} | pending {}",
            c.inner, c.outer, c.boundary, c.pending
        )
    } else {
        format!(
            "inner {} outer {} boundary {} pending {}",
            c.inner, c.outer, c.boundary, c.pending
        )
    };
    let volume = if singular {
        "volume of {det J > 0} in"
    } else {
        "volume in"
    };
    format!(
        "{} robot {} | {} | region {}{} | eps {} mm | method {}: {counts} | {volume} [{:.6e}, {:.6e}] mm^3 | {:.3} s{}",
        r.command,
        r.robot.name,
        r.orientation.label.clone() + &r.mode.map_or(String::new(), |m| format!(" | mode {}", m.name())),
        output::region_text(&r.region),
        output::region_default_text(r.region_default),
        r.eps,
        r.method,
        r.volume.inner,
        r.volume.inner_plus_boundary,
        r.elapsed_s,
        if r.converged { "" } else { " | NOT CONVERGED (budget reached; pending boxes left)" }
    ) + &r.note.as_ref().map_or(String::new(), |n| format!(" | {n}"))
}

/// The summary of a JSON result file (an object; a singularity paving carries `counts_named`
/// and `volume_named`, see [`gough_robot::PavingReport`]).
pub fn report_json(r: &PavingReport) -> Result<String> {
    Ok(serde_json::to_string(r)?)
}

/// `--format` without `--output` writes the result to standard output, as `--output -`.
fn with_format_output(a: PaveArgs) -> PaveArgs {
    let mut a = a;
    if a.output.is_none() && a.format.is_some() {
        a.output = Some(PathBuf::from("-"));
    }
    a
}

pub fn run(a: PaveArgs, kind: Kind) -> Result<u8> {
    let a = &with_format_output(a);
    let m = crate::common::load_paving_model(&a.model, a.mode, kind == Kind::Workspace)?;
    check_eps("--eps", a.eps)?;
    let time_limit = time_limit(a.time_limit)?;
    if let Some(l) = a.split_levels {
        if !(1..=gough_core::MAX_SPLIT_LEVELS).contains(&l) {
            return Err(bad(format!(
                "--split-levels must be 1 to {}, got {l}",
                gough_core::MAX_SPLIT_LEVELS
            )));
        }
    }
    let opts = PavingOptions {
        target: target(kind, a.method.as_deref())?,
        eps: a.eps,
        order: match a.order {
            OrderArg::Bfs => Order::BreadthFirst,
            OrderArg::Dfs => Order::DepthFirst,
        },
        max_boxes: Some(a.max_boxes),
        time_limit,
        threads: crate::common::threads(a.threads),
        max_memory: Some(crate::common::max_memory(a.max_memory)?),
        runner: None,
        split_levels: a.split_levels,
    };
    #[cfg(feature = "mpi")]
    let opts = PavingOptions {
        runner: crate::mpi::runner(),
        ..opts
    };
    #[cfg(feature = "mpi")]
    if crate::mpi::rank_size().0 != 0 {
        return serve(&m, &opts);
    }
    if a.output.is_none() && a.include_outer {
        eprintln!("warning: --include-outer only applies with --output FILE (or --format)");
    }
    let to_stdout = a.output.as_deref() == Some(std::path::Path::new("-"));
    if a.checkpoint.enabled() {
        if to_stdout {
            return Err(bad(
                "--checkpoint and --resume need --output FILE (not `-`, nor --format without \
                 --output: standard output cannot be resumed) or no --output",
            ));
        }
        return run_resumable(a, &m, &opts);
    }
    let pb = progress_bar(a.quiet, opts.target.command());
    let run = |writer: Box<dyn Write + '_>| -> Result<PavingReport> {
        let mut sink = BoxWriter {
            out: BufWriter::new(writer),
            format: a.fmt(),
            include_outer: a.include_outer,
            first: true,
            enabled: a.output.is_some(),
            error: None,
            progress: Some(pb.clone()),
            buf: Vec::new(),
        };
        if a.output.is_some() {
            match a.fmt() {
                Format::Json => write!(sink.out, "{{\"boxes\":[")?,
                Format::Csv => writeln!(sink.out, "class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi")?,
            }
        }
        let report = m.pave(&opts, &mut sink)?;
        pb.finish_and_clear();
        if let Some(e) = sink.error.take() {
            return Err(e).context("writing boxes");
        }
        if a.output.is_some() {
            if a.fmt() == Format::Json {
                // The summary's keys follow the boxes: the file is a serialised `Paving`.
                let tail = report_json(&report)?;
                write!(sink.out, "\n],\n{}", &tail[1..])?;
                writeln!(sink.out)?;
            }
            sink.out.flush().context("writing output")?;
        }
        Ok(report)
    };
    let report = match &a.output {
        None => run(Box::new(std::io::sink()))?,
        Some(_) if to_stdout => run(Box::new(std::io::stdout().lock()))?,
        Some(p) => crate::common::atomically(p, |tmp| {
            let f = std::fs::File::create(tmp)
                .with_context(|| format!("cannot write output file {}", p.display()))?;
            run(Box::new(f))
        })?,
    };
    let line = summary_line(&report);
    if to_stdout {
        eprintln!("{line}");
    } else {
        outln!("{line}")?;
    }
    Ok(if report.converged {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    })
}

/// A worker rank's paving: it separates the lead's slices and ends with the lead's result
/// (the same exit code), writing nothing.
#[cfg(feature = "mpi")]
fn serve(m: &Model, opts: &PavingOptions) -> Result<u8> {
    Ok(
        match m.pave_resumable(opts, &mut gough_core::Discard, None)? {
            PavingRun::Finished(r) if r.converged => crate::exit::OK,
            _ => crate::exit::INCOMPLETE,
        },
    )
}

/// The options of a paving that decide its output (compared on `--resume`).
fn inputs(a: &PaveArgs, m: &Model, opts: &PavingOptions) -> Inputs {
    let mut i = Inputs::model(m, &a.model);
    i.set("--eps", a.eps)
        .set("--method", opts.target.method_name())
        .set("--order", opts.order)
        .set("--max-boxes", a.max_boxes)
        .set("--split-levels", a.split_levels)
        .set("--time-limit", a.time_limit)
        .set("--max-memory", a.max_memory)
        .set("--output", &a.output)
        .set("--format", format!("{:?}", a.fmt()).to_lowercase())
        .set("--include-outer", a.include_outer)
        .set("--mode", a.mode.map(|m| format!("{m:?}").to_lowercase()));
    i
}

/// The paver's output going to the box writer, with a checkpoint between chunks when due.
struct Checkpointing<'a, W: Write> {
    writer: BoxWriter<BufWriter<W>>,
    temp: Option<&'a Path>,
    saver: &'a mut Saver,
    error: Option<anyhow::Error>,
}

impl<W: Write> Checkpointing<'_, W> {
    /// The temporary output file after a flush.
    fn partial(&mut self) -> Result<Option<PartialOutput>> {
        let Some(temp) = self.temp else {
            return Ok(None);
        };
        self.writer.out.flush().context("writing output")?;
        let len = std::fs::metadata(temp)
            .with_context(|| format!("cannot read {}", temp.display()))?
            .len();
        Ok(Some(PartialOutput {
            temp: temp.to_path_buf(),
            len,
            first: self.writer.first,
        }))
    }
}

impl<W: Write> Sink for Checkpointing<'_, W> {
    fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
        self.writer.push(b, s, d);
    }
    fn progress(&mut self, p: &Progress) {
        self.writer.progress(p);
    }
    fn checkpoint(&mut self, state: &dyn Fn() -> PaveState) -> Flow {
        if self.writer.error.is_some() || !self.saver.due() {
            // A write error is reported when the run ends.
            return Flow::Continue;
        }
        let output = match self.partial() {
            Ok(o) => o,
            Err(e) => {
                self.error = Some(e);
                return Flow::Suspend;
            }
        };
        match self.saver.poll(|| Ok(output), state) {
            Ok(false) => Flow::Continue,
            Ok(true) => Flow::Suspend,
            Err(e) => {
                self.error = Some(e);
                Flow::Suspend
            }
        }
    }
}

/// A paving with `--checkpoint` / `--resume` (output to a file or none).
fn run_resumable(a: &PaveArgs, m: &Model, opts: &PavingOptions) -> Result<u8> {
    let command = opts.target.command();
    let ck = &a.checkpoint;
    let (mut saver, resumed) = checkpoint::start::<PaveState>(ck, command, inputs(a, m, opts))?;
    let (partial, state) = match resumed {
        // A checkpoint taken before any work: start over.
        Some(r) if r.state.is_some() => (r.output, r.state),
        _ => (None, None),
    };
    let output = a.output.as_deref();
    // The temporary output file: the checkpoint's, cut to its length then, or a new one.
    let (temp, file, first) = match (output, partial) {
        (None, _) => (None, None, true),
        (Some(_), Some(part)) if state.is_some() => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(&part.temp)
                .map_err(|e| {
                    bad(format!(
                        "the partial output {} of the checkpointed run cannot be opened ({e}); \
                         delete the checkpoint to start over",
                        part.temp.display()
                    ))
                })?;
            let len = f.metadata()?.len();
            if len < part.len {
                return Err(bad(format!(
                    "the partial output {} is shorter than the checkpoint says ({len} < {} \
                     bytes); delete the checkpoint to start over",
                    part.temp.display(),
                    part.len
                )));
            }
            f.set_len(part.len)?;
            f.seek(std::io::SeekFrom::End(0))?;
            (Some(part.temp), Some(f), part.first)
        }
        (Some(p), _) => {
            let temp = crate::common::temp_path(p);
            let f = std::fs::File::create(&temp)
                .with_context(|| format!("cannot write output file {}", p.display()))?;
            (Some(temp), Some(f), true)
        }
    };
    let pb = progress_bar(a.quiet, command);
    let fresh = state.is_none();
    let mut sink = Checkpointing {
        writer: BoxWriter {
            out: BufWriter::new(match file {
                Some(f) => Box::new(f) as Box<dyn Write>,
                None => Box::new(std::io::sink()),
            }),
            format: a.fmt(),
            include_outer: a.include_outer,
            first,
            enabled: output.is_some(),
            error: None,
            progress: Some(pb.clone()),
            buf: Vec::new(),
        },
        temp: temp.as_deref(),
        saver: &mut saver,
        error: None,
    };
    let remove_temp = || {
        if let Some(t) = &temp {
            let _ = std::fs::remove_file(t);
        }
    };
    if output.is_some() && fresh {
        let w = &mut sink.writer.out;
        match a.fmt() {
            Format::Json => write!(w, "{{\"boxes\":[")?,
            Format::Csv => writeln!(w, "class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi")?,
        }
    }
    let run = m.pave_resumable(opts, &mut sink, state);
    pb.finish_and_clear();
    if let Some(e) = sink.error.take() {
        return Err(e);
    }
    let report = match run {
        Err(e) => {
            remove_temp();
            return Err(e.into());
        }
        Ok(PavingRun::Suspended(_)) => {
            // The state went to the checkpoint in `Sink::checkpoint`.
            sink.saver.tell_resume();
            return Ok(crate::exit::INCOMPLETE);
        }
        Ok(PavingRun::Finished(r)) => *r,
    };
    if let Some(e) = sink.writer.error.take() {
        remove_temp();
        return Err(e).context("writing boxes");
    }
    if let (Some(p), Some(t)) = (output, &temp) {
        if a.fmt() == Format::Json {
            let tail = report_json(&report)?;
            write!(sink.writer.out, "\n],\n{}", &tail[1..])?;
            writeln!(sink.writer.out)?;
        }
        sink.writer.out.flush().context("writing output")?;
        std::fs::rename(t, p)
            .with_context(|| format!("cannot write output file {}", p.display()))?;
    }
    saver.finish();
    outln!("{}", summary_line(&report))?;
    Ok(if report.converged {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    })
}
