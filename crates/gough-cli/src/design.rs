//! `gough design optimize | map | check`.

use crate::common::{atomically, bad, progress_bar};
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use gough_robot::design::{
    map, optimize, Design, DesignError, Evaluation, MapOptions, MapReport, OptimizeOptions,
    OptimizeReport, Optimum,
};
use gough_robot::model::region_of;
use gough_robot::{Region, Robot};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

#[derive(Subcommand)]
pub enum DesignCmd {
    /// The certified best member of a design family: a design, its robot file, and a bracket
    /// [lo, hi] with lo its certified objective and hi a bound for every member.
    Optimize(OptimizeArgs),
    /// The certified objective on a grid of one or two parameters (the others at their
    /// nominal values): CSV/JSON and a heat map (or a line plot with the bracket as a band).
    Map(MapArgs),
    /// Validate a design file and print the family.
    Check {
        /// Design file (TOML).
        file: PathBuf,
    },
}

#[derive(Args, Clone, Debug)]
pub struct OptimizeArgs {
    /// Design file (TOML).
    pub file: PathBuf,
    /// Stop when hi − lo ≤ tol · hi (relative).
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    pub tol: f64,
    /// Also stop when hi − lo ≤ this (mm); 0: relative only.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub abs_tol: f64,
    /// Node budget (centre × design boxes); then the bracket so far, exit code 3.
    #[arg(long, default_value_t = OptimizeOptions::default().max_boxes)]
    pub max_boxes: u64,
    /// Time budget in seconds; then the bracket so far, exit code 3.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the JSON result to FILE; the optimum's robot file is written next to it
    /// (FILE with extension `.robot.toml`).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Where to write the optimum's robot file (default: next to --output, else
    /// `<design file stem>-optimum.toml` in the current directory).
    #[arg(long)]
    pub robot_out: Option<PathBuf>,
    /// No progress indicator.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args, Clone, Debug)]
pub struct MapArgs {
    /// Design file (TOML).
    pub file: PathBuf,
    /// One or two parameters to vary, comma-separated (e.g. base_radius,platform_radius).
    #[arg(long, value_delimiter = ',', required = true)]
    pub vary: Vec<String>,
    /// Grid values per varied parameter, comma-separated (e.g. 40,40).
    #[arg(long, value_delimiter = ',', required = true)]
    pub steps: Vec<usize>,
    /// MSFS tolerance per grid point (mm).
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    pub tol: f64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the grid to FILE: `.csv` (one row per point) or `.json`.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Draw the map to FILE (`.png` or `.svg`): a heat map with contour lines (two
    /// parameters) or the bracket as a band (one); the grid optimum and the nominal design
    /// are marked.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Label of the nominal design's mark on the plot.
    #[arg(long, default_value = "nominal design")]
    pub nominal_label: String,
    /// No progress indicator.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(cmd: DesignCmd) -> Result<u8> {
    match cmd {
        DesignCmd::Optimize(a) => run_optimize(&a),
        DesignCmd::Map(a) => run_map(&a),
        DesignCmd::Check { file } => check(&file),
    }
}

fn load(file: &Path) -> Result<Design> {
    Design::from_file(file).map_err(|e| match e {
        DesignError::Io { .. } => anyhow::Error::new(e),
        e => bad(e.to_string()),
    })
}

fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(crate::common::threads(threads))
        .build()
        .context("cannot start the worker threads")?;
    Ok(pool.install(f))
}

/// A cancel flag set by the first SIGINT/SIGTERM (a second one ends the process).
fn cancel_flag() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for (sig, code) in [
        (signal_hook::consts::SIGINT, 130),
        (signal_hook::consts::SIGTERM, 143),
    ] {
        signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&flag))
            .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&flag)))
            .context("cannot install the signal handlers")?;
    }
    Ok(flag)
}

/// Parameter name → value, in the family's order.
#[derive(Serialize)]
#[serde(transparent)]
struct Values(indexmap_like::Ordered);

mod indexmap_like {
    use serde::ser::{Serialize, SerializeMap, Serializer};
    pub struct Ordered(pub Vec<(String, f64)>);
    impl Serialize for Ordered {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut m = s.serialize_map(Some(self.0.len()))?;
            for (k, v) in &self.0 {
                m.serialize_entry(k, v)?;
            }
            m.end()
        }
    }
}

fn values(design: &Design, d: &[f64]) -> Values {
    Values(indexmap_like::Ordered(
        design
            .params
            .iter()
            .zip(d)
            .map(|(p, &v)| (p.name.clone(), v))
            .collect(),
    ))
}

#[derive(Serialize)]
struct Bracket {
    lo: f64,
    hi: f64,
}

#[derive(Serialize)]
struct Member {
    design: Values,
    objective: Bracket,
    converged: bool,
}

fn member(design: &Design, e: &Evaluation) -> Member {
    Member {
        design: values(design, &e.design),
        objective: Bracket { lo: e.lo, hi: e.hi },
        converged: e.converged,
    }
}

/// The `gough design optimize --output` document.
#[derive(Serialize)]
struct OptimizeJson<'a> {
    schema_version: u32,
    command: &'static str,
    name: &'a str,
    family: &'static str,
    maximize: &'static str,
    orientation: String,
    region: Region,
    ball_in_region: bool,
    free_parameters: Vec<&'a str>,
    /// `lo`: the certified objective of `design`; `hi`: no member has more.
    objective: Bracket,
    tol: f64,
    abs_tol: f64,
    converged: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    stop: Option<&'a str>,
    design: Values,
    robot_file: String,
    robot: &'a Robot,
    /// The certified MSFS of the optimum (centre, active constraints).
    optimum: &'a Optimum,
    #[serde(skip_serializing_if = "Option::is_none")]
    nominal: Option<Member>,
    evaluated: Vec<Member>,
    nodes: u64,
    open_nodes: usize,
    threads: usize,
    elapsed_s: f64,
}

/// The robot file of the optimum, with a header saying where it comes from.
fn robot_toml(design: &Design, r: &OptimizeReport) -> Result<String> {
    let body = toml::to_string(&r.robot).context("cannot write the robot as TOML")?;
    let mut head = format!(
        "# The best member found of the design family {:?} ({}), `gough design optimize`.\n\
         # Objective (maximize {}, {}): certified {} mm; no member exceeds {} mm.\n",
        design.name,
        design.family.name(),
        design.objective.kind.name(),
        design.objective.orientation.label(),
        r.lo,
        r.hi
    );
    for (p, v) in design.params.iter().zip(&r.design) {
        head.push_str(&format!("# {} = {v}\n", p.name));
    }
    Ok(head + &body)
}

fn run_optimize(a: &OptimizeArgs) -> Result<u8> {
    let design = load(&a.file)?;
    let time_limit = match a.time_limit {
        None => None,
        Some(t) if t.is_finite() && t > 0.0 => Some(Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(bad(format!(
                "--time-limit must be a positive number of seconds, got {t}"
            )))
        }
    };
    if !(a.tol.is_finite() && a.tol >= 0.0 && a.abs_tol.is_finite() && a.abs_tol >= 0.0)
        || (a.tol == 0.0 && a.abs_tol == 0.0)
    {
        return Err(bad(format!(
            "--tol and --abs-tol must be finite and >= 0, not both 0 (got {} and {})",
            a.tol, a.abs_tol
        )));
    }
    let opts = OptimizeOptions {
        tol: a.tol,
        abs_tol: a.abs_tol,
        max_boxes: a.max_boxes,
        time_limit,
        cancel: Some(cancel_flag()?),
        exchange: exchange(),
    };
    let pb = progress_bar(a.quiet || crate::quiet_rank(), "design optimize");
    let threads = crate::common::threads(a.threads);
    let r = with_threads(threads, || {
        optimize(&design, &opts, &mut |p| {
            pb.set_message(format!(
                "objective in [{:.6}, {:.6}] {} | {} nodes, {} open | {} members certified",
                p.lo,
                p.hi,
                design.objective.kind.unit(),
                p.nodes,
                p.open,
                p.evaluations
            ));
        })
    })?
    .map_err(|e| match e {
        DesignError::Io { .. } => anyhow::Error::new(e),
        e => bad(e.to_string()),
    })?;
    pb.finish_and_clear();
    let code = if r.converged {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    };
    // Across MPI ranks every rank has the result; rank 0 writes it.
    if crate::quiet_rank() {
        return Ok(code);
    }
    let robot_path = match (&a.robot_out, &a.output) {
        (Some(p), _) => p.clone(),
        (None, Some(o)) => o.with_extension("robot.toml"),
        (None, None) => PathBuf::from(format!(
            "{}-optimum.toml",
            a.file
                .file_stem()
                .map_or_else(|| "design".into(), |s| s.to_string_lossy().into_owned())
        )),
    };
    let text = robot_toml(&design, &r)?;
    atomically(&robot_path, |tmp| {
        std::fs::write(tmp, &text)
            .with_context(|| format!("cannot write robot file {}", robot_path.display()))
    })?;
    if let Some(out) = &a.output {
        let doc = OptimizeJson {
            schema_version: gough_robot::SCHEMA_VERSION,
            command: "design optimize",
            name: &design.name,
            family: design.family.name(),
            maximize: design.objective.kind.name(),
            orientation: design.objective.orientation.label(),
            region: region_of(&r.region),
            ball_in_region: design.objective.ball_in_region,
            free_parameters: design
                .params
                .iter()
                .filter(|p| p.is_free())
                .map(|p| p.name.as_str())
                .collect(),
            objective: Bracket { lo: r.lo, hi: r.hi },
            tol: a.tol,
            abs_tol: a.abs_tol,
            converged: r.converged,
            stop: r.stop.as_deref(),
            design: values(&design, &r.design),
            robot_file: robot_path.display().to_string(),
            robot: &r.robot,
            optimum: &r.optimum,
            nominal: r.nominal.as_ref().map(|e| member(&design, e)),
            evaluated: r.evaluated.iter().map(|e| member(&design, e)).collect(),
            nodes: r.nodes,
            open_nodes: r.open,
            threads: rayon_threads(threads),
            elapsed_s: r.elapsed_s,
        };
        let json = serde_json::to_string_pretty(&doc)? + "\n";
        atomically(out, |tmp| {
            std::fs::write(tmp, &json)
                .with_context(|| format!("cannot write output file {}", out.display()))
        })?;
    }
    let mut line = format!(
        "design optimize [{}] {} ({}) | maximize {} over {} | objective in [{:.9}, {:.9}] {}{} | ",
        design.family.name(),
        design.name,
        design.params.iter().filter(|p| p.is_free()).count(),
        design.objective.kind.name(),
        design.objective.orientation.label(),
        r.lo,
        r.hi,
        design.objective.kind.unit(),
        if r.converged { "" } else { " (not converged)" },
    );
    let free: Vec<String> = design
        .params
        .iter()
        .zip(&r.design)
        .filter(|(p, _)| p.is_free())
        .map(|(p, v)| format!("{} = {v:.6}", p.name))
        .collect();
    line.push_str(&format!("best: {} | ", free.join(", ")));
    if let Some(n) = &r.nominal {
        line.push_str(&format!(
            "nominal: [{:.9}, {:.9}] {} | ",
            n.lo,
            n.hi,
            design.objective.kind.unit()
        ));
    }
    line.push_str(&format!(
        "{} nodes, {} members certified | robot file {} | {:.3} s",
        r.nodes,
        r.evaluated.len(),
        robot_path.display(),
        r.elapsed_s
    ));
    if let Some(s) = &r.stop {
        line.push_str(&format!(" | {s}"));
    }
    outln!("{line}")?;
    Ok(code)
}

fn rayon_threads(n: usize) -> usize {
    if n == 0 {
        std::thread::available_parallelism().map_or(1, usize::from)
    } else {
        n
    }
}

fn check(file: &Path) -> Result<u8> {
    let design = load(file)?;
    let region = design.region().map_err(|e| bad(e.to_string()))?;
    outln!(
        "design {:?}: family {}, maximize {} over {}",
        design.name,
        design.family.name(),
        design.objective.kind.name(),
        design.objective.orientation.label()
    )?;
    for p in &design.params {
        if p.is_free() {
            outln!(
                "  {:<24} [{}, {}]  nominal {}",
                p.name,
                p.range[0],
                p.range[1],
                p.nominal
            )?;
        } else {
            outln!("  {:<24} {} (fixed)", p.name, p.range[0])?;
        }
    }
    let r = region_of(&region);
    outln!(
        "  region {:?}{}",
        r,
        if design.objective.region.is_none() {
            " (default: contains every member's upper workspace component)"
        } else {
            ""
        }
    )?;
    let c = design.constraints;
    let mut cs = Vec::new();
    if let Some(k) = c.min_stroke_ratio {
        cs.push(format!("rho_max >= {k} rho_min"));
    }
    if let Some(k) = c.max_stroke_ratio {
        cs.push(format!("rho_max <= {k} rho_min"));
    }
    if let Some(s) = c.min_joint_spacing {
        cs.push(format!("joints at least {s} mm apart"));
    }
    outln!(
        "  constraints: {}",
        if cs.is_empty() {
            "none".into()
        } else {
            cs.join(", ")
        }
    )?;
    Ok(crate::exit::OK)
}

/// The `gough design map --output FILE.json` document.
#[derive(Serialize)]
struct MapJson<'a> {
    schema_version: u32,
    command: &'static str,
    name: &'a str,
    family: &'static str,
    maximize: &'static str,
    orientation: String,
    region: Region,
    vary: &'a [String],
    axes: &'a [Vec<f64>],
    /// The other parameters, at their nominal values.
    others: BTreeMap<&'a str, f64>,
    tol: f64,
    /// Row-major, the first parameter fastest.
    points: Vec<MapPointJson<'a>>,
    /// Index of the grid point with the largest lower bound.
    best: Option<usize>,
    elapsed_s: f64,
}

#[derive(Serialize)]
struct MapPointJson<'a> {
    values: &'a [f64],
    /// `null` where the design constraints fail.
    lo: Option<f64>,
    hi: Option<f64>,
    converged: bool,
}

fn map_csv(r: &MapReport) -> String {
    let mut s = r.vary.join(",") + ",lo,hi,converged\n";
    for p in &r.points {
        let v: Vec<String> = p.values.iter().map(|v| format!("{v}")).collect();
        let (lo, hi) = p.bracket.map_or((String::new(), String::new()), |[l, h]| {
            (format!("{l}"), format!("{h}"))
        });
        s.push_str(&format!("{},{lo},{hi},{}\n", v.join(","), p.converged));
    }
    s
}

/// The MPI ranks' exchange when the run has more than one (`None` otherwise).
fn exchange() -> Option<std::sync::Arc<dyn gough_core::ball::Exchange>> {
    #[cfg(feature = "mpi")]
    return crate::mpi::exchange();
    #[cfg(not(feature = "mpi"))]
    None
}

fn run_map(a: &MapArgs) -> Result<u8> {
    let design = load(&a.file)?;
    let opts = MapOptions {
        vary: a.vary.clone(),
        steps: a.steps.clone(),
        tol: a.tol,
        cancel: Some(cancel_flag()?),
        exchange: exchange(),
    };
    let pb = progress_bar(a.quiet || crate::quiet_rank(), "design map");
    let r = with_threads(a.threads, || {
        map(&design, &opts, &|done, total| {
            pb.set_message(format!("{done}/{total} designs"));
        })
    })?
    .map_err(|e| bad(e.to_string()))?;
    pb.finish_and_clear();
    let unconverged = r.points.iter().filter(|p| !p.converged).count();
    if crate::quiet_rank() {
        return Ok(if unconverged > 0 {
            crate::exit::INCOMPLETE
        } else {
            crate::exit::OK
        });
    }
    if let Some(out) = &a.output {
        let is_csv = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let text = if is_csv {
            map_csv(&r)
        } else {
            let doc = MapJson {
                schema_version: gough_robot::SCHEMA_VERSION,
                command: "design map",
                name: &design.name,
                family: design.family.name(),
                maximize: design.objective.kind.name(),
                orientation: design.objective.orientation.label(),
                region: region_of(&r.region),
                vary: &r.vary,
                axes: &r.axes,
                others: r.others.iter().map(|(k, v)| (k.as_str(), *v)).collect(),
                tol: a.tol,
                points: r
                    .points
                    .iter()
                    .map(|p| MapPointJson {
                        values: &p.values,
                        lo: p.bracket.map(|b| b[0]),
                        hi: p.bracket.map(|b| b[1]),
                        converged: p.converged,
                    })
                    .collect(),
                best: r.best,
                elapsed_s: r.elapsed_s,
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        };
        atomically(out, |tmp| {
            std::fs::write(tmp, &text)
                .with_context(|| format!("cannot write output file {}", out.display()))
        })?;
    }
    if let Some(p) = &a.plot {
        crate::design_plot::draw(&design, &r, p, &a.nominal_label)?;
    }
    let best = r.best.map(|i| &r.points[i]);
    outln!(
        "design map {} | {} over {} | {} designs | best grid point: {} | {:.3} s{}",
        design.name,
        r.vary.join(" × "),
        design.objective.orientation.label(),
        r.points.len(),
        best.map_or_else(
            || "none (every point fails the design constraints)".into(),
            |p| format!(
                "{} → [{:.6}, {:.6}] {}",
                p.values
                    .iter()
                    .zip(&r.vary)
                    .map(|(v, n)| format!("{n} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                p.bracket.map_or(0.0, |b| b[0]),
                p.bracket.map_or(0.0, |b| b[1]),
                design.objective.kind.unit()
            )
        ),
        r.elapsed_s,
        if unconverged > 0 {
            format!(" | {unconverged} points not converged")
        } else {
            String::new()
        }
    )?;
    Ok(if unconverged > 0 {
        crate::exit::INCOMPLETE
    } else {
        crate::exit::OK
    })
}
