//! `gough workspace` and `gough singularity`.

use crate::common::{bad, progress_bar, Model, ModelArgs};
use crate::output::{self, BoxWriter, Format};
use anyhow::{Context, Result};
use clap::Args;
use gough_core::{
    pave, IntervalBox, Order, PaveOptions, PaveSummary, SepFromTest, Separator, Sink, Status,
};
use gough_robot::{DetMethod, Singularity, WorkspaceMethod};
use serde_json::json;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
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
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub eps: f64,
    /// Enclosure method. workspace: contract (default) | plain (the paper's). singularity:
    /// bernstein (default) | centered | natural | paper (interval 6x6 determinant).
    #[arg(long)]
    pub method: Option<String>,
    /// Box processing order.
    #[arg(long, value_enum, default_value_t = OrderArg::Bfs)]
    pub order: OrderArg,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Box budget: once reached, undecided boxes are returned as Pending (exit code 3).
    #[arg(long, default_value_t = 10_000_000)]
    pub max_boxes: u64,
    /// Time budget in seconds (then Pending, exit code 3).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Write the result (summary and boxes) to FILE (`-` for stdout).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Format of --output: json (summary + boxes) or csv (boxes only).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Also write Outer boxes.
    #[arg(long)]
    pub include_outer: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The separator for a paving and the name of its method.
pub fn separator<'m>(
    m: &'m Model,
    kind: Kind,
    method: Option<&str>,
) -> Result<(Box<dyn Separator + 'm>, &'static str)> {
    Ok(match kind {
        Kind::Workspace => {
            let meth = match method {
                None => WorkspaceMethod::Contract,
                Some(s) => WorkspaceMethod::parse(s).ok_or_else(|| {
                    bad(format!(
                        "unknown workspace --method {s:?} (contract | plain)"
                    ))
                })?,
            };
            (m.workspace.separator(meth), meth.name())
        }
        Kind::Singularity => {
            let meth = match method {
                None => DetMethod::Bernstein,
                Some(s) => DetMethod::parse(s).ok_or_else(|| {
                    bad(format!("unknown singularity --method {s:?} (bernstein | centered | natural | paper)"))
                })?,
            };
            (
                Box::new(SepFromTest(Singularity::new(
                    &m.robot,
                    &m.orientation,
                    meth,
                ))),
                meth.name(),
            )
        }
    })
}

/// Keeps every box but the Outer ones.
#[derive(Default)]
pub struct KeepDecided {
    pub boxes: Vec<(IntervalBox, Status, u32)>,
    pub progress: Option<indicatif::ProgressBar>,
}
impl Sink for KeepDecided {
    fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
        if s != Status::Outer {
            self.boxes.push((*b, s, d));
        }
    }
    fn progress(&mut self, p: &gough_core::Progress) {
        if let Some(pb) = &self.progress {
            pb.set_message(format!("{} boxes done, {} waiting", p.processed, p.waiting));
        }
    }
}

/// A paving kept in memory (without Outer boxes).
pub struct Paved {
    pub boxes: Vec<(IntervalBox, Status, u32)>,
    pub summary: PaveSummary,
    pub method: &'static str,
    pub eps: f64,
}

/// Paves the model's region in memory.
pub fn pave_collect(
    m: &Model,
    kind: Kind,
    eps: f64,
    method: Option<&str>,
    threads: usize,
    quiet: bool,
) -> Result<Paved> {
    let (sep, method) = separator(m, kind, method)?;
    let opts = PaveOptions {
        eps,
        order: Order::BreadthFirst,
        max_boxes: Some(10_000_000),
        time_budget: None,
        threads,
    };
    let pb = progress_bar(
        quiet,
        if kind == Kind::Workspace {
            "workspace"
        } else {
            "singularity"
        },
    );
    let mut sink = KeepDecided {
        boxes: Vec::new(),
        progress: Some(pb.clone()),
    };
    let summary = pave(&m.region, sep.as_ref(), &opts, &mut sink)?;
    pb.finish_and_clear();
    Ok(Paved {
        boxes: sink.boxes,
        summary,
        method,
        eps,
    })
}

pub fn run(a: PaveArgs, kind: Kind) -> Result<u8> {
    let m = a.model.load()?;
    let name = match kind {
        Kind::Workspace => "workspace",
        Kind::Singularity => "singularity",
    };
    if !(a.eps.is_finite() && a.eps > 0.0) {
        return Err(bad(format!(
            "--eps must be a positive number of mm, got {}",
            a.eps
        )));
    }
    let time_budget = match a.time_limit {
        Some(t) if !(t.is_finite() && t > 0.0) => return Err(bad("--time-limit must be positive")),
        Some(t) => Some(Duration::try_from_secs_f64(t).unwrap_or(Duration::MAX)),
        None => None,
    };
    let (sep, method_name) = separator(&m, kind, a.method.as_deref())?;
    let opts = PaveOptions {
        eps: a.eps,
        order: match a.order {
            OrderArg::Bfs => Order::BreadthFirst,
            OrderArg::Dfs => Order::DepthFirst,
        },
        max_boxes: Some(a.max_boxes),
        time_budget,
        threads: a.threads,
    };
    let pb = progress_bar(a.quiet, name);
    let to_stdout = a.output.as_deref() == Some(std::path::Path::new("-"));
    let writer: Box<dyn Write> = match &a.output {
        None => Box::new(std::io::sink()),
        Some(_) if to_stdout => Box::new(std::io::stdout().lock()),
        Some(p) => Box::new(
            std::fs::File::create(p)
                .with_context(|| format!("cannot write output file {}", p.display()))?,
        ),
    };
    let mut sink = BoxWriter {
        out: BufWriter::new(writer),
        format: a.format,
        include_outer: a.include_outer,
        first: true,
        enabled: a.output.is_some(),
        error: None,
        progress: Some(pb.clone()),
    };
    if a.output.is_some() {
        match a.format {
            Format::Json => write!(sink.out, "{{\"boxes\":[")?,
            Format::Csv => writeln!(sink.out, "class,depth,x_lo,x_hi,y_lo,y_hi,z_lo,z_hi")?,
        }
    }
    let summary = pave(&m.region, sep.as_ref(), &opts, &mut sink)?;
    pb.finish_and_clear();
    if let Some(e) = sink.error.take() {
        return Err(e).context("writing boxes");
    }
    let (v_in, v_all) = summary.volume_bracket();
    let c = summary.counts;
    let doc = json!({
        "schema_version": output::SCHEMA_VERSION,
        "command": name,
        "robot": output::robot_json(&m.robot),
        "orientation": output::orientation_json(&m.orientation),
        "region": output::region_json(&m.region),
        "region_is_default": m.region_is_default,
        "eps": a.eps,
        "method": method_name,
        "order": format!("{:?}", a.order).to_lowercase(),
        "threads": a.threads,
        "counts": {"inner": c.inner, "outer": c.outer, "boundary": c.boundary, "pending": c.pending},
        "volume": {"inner": v_in, "inner_plus_boundary": v_all},
        "converged": summary.converged,
        "processed": summary.processed,
        "elapsed_s": summary.elapsed.as_secs_f64(),
    });
    if a.output.is_some() {
        if a.format == Format::Json {
            write!(sink.out, "\n]")?;
            for (k, v) in doc.as_object().expect("object") {
                write!(sink.out, ",\n\"{k}\":{v}")?;
            }
            writeln!(sink.out, "}}")?;
        }
        sink.out.flush().context("writing output")?;
    }
    let set = match kind {
        Kind::Workspace => "workspace",
        Kind::Singularity => "det J > 0 (inner) / det J < 0 (outer); boundary covers det J = 0",
    };
    let line = format!(
        "{name} [{set}] robot {} | {} | region {} | eps {} mm | method {method_name}: inner {} outer {} boundary {} pending {} | volume in [{:.6e}, {:.6e}] mm^3 | {:.3} s{}",
        m.robot.name,
        m.orientation.label,
        output::region_text(&m.region),
        a.eps,
        c.inner,
        c.outer,
        c.boundary,
        c.pending,
        v_in,
        v_all,
        summary.elapsed.as_secs_f64(),
        if summary.converged { "" } else { " | NOT CONVERGED (budget reached; pending boxes left)" }
    );
    if to_stdout {
        eprintln!("{line}");
    } else {
        println!("{line}");
    }
    Ok(if summary.converged {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    })
}
