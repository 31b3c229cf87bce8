//! `gough sweep msfs` and `gough sweep workspace`: one run per orientation of a grid or of a
//! cases file, in parallel (each case single-threaded), one row per case in case order.

use crate::common::bad;
use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use gough_core::Discard;
use gough_robot::{parse_region, Model, MsfsOptions, Orientation, PavingOptions, Robot};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Most cases a sweep runs.
pub const MAX_CASES: usize = 100_000;

#[derive(Subcommand)]
pub enum SweepCmd {
    /// The certified MSFS at each orientation: radius bracket, centre, active constraints.
    Msfs(SweepMsfsArgs),
    /// The constant-orientation workspace paving at each orientation: counts, volume bracket.
    Workspace(SweepWorkspaceArgs),
}

/// Output format of the rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RowFormat {
    Csv,
    Json,
}

#[derive(Args, Clone, Debug)]
pub struct SweepArgs {
    /// Orientation grid phi,theta,psi in degrees (Q = Rz(psi)·Ry(theta)·Rx(phi)); each
    /// component a number or LO:HI:STEP (HI included when it falls on the grid).
    #[arg(
        long,
        value_name = "PHI,THETA,PSI",
        allow_hyphen_values = true,
        required_unless_present = "cases",
        conflicts_with = "cases"
    )]
    pub euler: Option<String>,
    /// Cases file (CSV with a header): columns phi,theta,psi (degrees) and optionally robot
    /// (a robot file, relative to the cases file's directory; empty: --robot).
    #[arg(long, value_name = "FILE.csv")]
    pub cases: Option<PathBuf>,
    /// Robot description file (TOML); default: the embedded Table IV robot.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Region x0:x1,y0:y1,z0:z1 in mm; default: each case's default region.
    #[arg(long, value_name = "X0:X1,Y0:Y1,Z0:Z1", allow_hyphen_values = true)]
    pub region: Option<String>,
    /// Time budget of each case in seconds (then its result so far, exit code 3).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Cases run at once (0 = all cores); each case runs on one thread.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the rows to FILE (`-` or none: standard output).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Format of the rows: csv or json (an array of objects); default: from the --output
    /// extension (.json: json), else csv.
    #[arg(long, value_enum)]
    pub format: Option<RowFormat>,
    /// Plot (PNG or SVG) of the bracket against the swept angle (one angle: a line with the
    /// bracket as a band; two: a heat map).
    #[arg(long, value_name = "FILE.png|svg")]
    pub plot: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args, Clone, Debug)]
pub struct SweepMsfsArgs {
    #[command(flatten)]
    pub common: SweepArgs,
    /// Stop each case when r_hi − r_lo ≤ tol (mm).
    #[arg(long, default_value_t = 1e-6, allow_hyphen_values = true)]
    pub tol: f64,
    /// Also require the ball to lie inside the region (not only its centre).
    #[arg(long)]
    pub ball_in_region: bool,
    /// Centre-box budget of each case (then its bracket so far, exit code 3).
    #[arg(long, default_value_t = MsfsOptions::default().max_boxes)]
    pub max_boxes: u64,
}

#[derive(Args, Clone, Debug)]
pub struct SweepWorkspaceArgs {
    #[command(flatten)]
    pub common: SweepArgs,
    /// Stop width in mm: undecided boxes no wider than this are Boundary.
    #[arg(long, default_value_t = gough_robot::model::DEFAULT_EPS, allow_hyphen_values = true)]
    pub eps: f64,
    /// Enclosure method: contract (default) | plain (the paper's).
    #[arg(long)]
    pub method: Option<String>,
    /// Box budget of each case (then Pending, exit code 3).
    #[arg(long, default_value_t = gough_robot::model::DEFAULT_MAX_BOXES)]
    pub max_boxes: u64,
    /// Memory budget in MB of each case (then Pending, exit code 3); default: the physical
    /// memory's half shared by the cases run at once.
    #[arg(long, value_name = "MB")]
    pub max_memory: Option<f64>,
}

/// One case: an orientation and a robot.
#[derive(Clone, Debug)]
pub struct Case {
    pub euler: [f64; 3],
    pub robot: Arc<Robot>,
}

/// The angle names.
const NAMES: [&str; 3] = ["phi", "theta", "psi"];

/// The values of one grid component: `v` or `lo:hi:step` (hi included when on the grid).
pub fn parse_component(name: &str, s: &str) -> Result<Vec<f64>> {
    let num = |t: &str, what: &str| -> Result<f64> {
        let v: f64 = t.trim().parse().map_err(|_| {
            bad(format!(
                "--euler {name}: {what} {:?} is not a number",
                t.trim()
            ))
        })?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(format!("--euler {name}: {what} {v} is not finite")))
        }
    };
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [v] => Ok(vec![num(v, "value")?]),
        [lo, hi, step] => {
            let (lo, hi, step) = (num(lo, "start")?, num(hi, "end")?, num(step, "step")?);
            if !(step > 0.0) {
                return Err(bad(format!(
                    "--euler {name}: the step must be positive, got {step}"
                )));
            }
            if hi < lo {
                return Err(bad(format!(
                    "--euler {name}: the end {hi} is below the start {lo}"
                )));
            }
            let span = (hi - lo) / step;
            if !(span < MAX_CASES as f64) {
                return Err(bad(format!(
                    "--euler {name}: {lo}:{hi}:{step} has more than {MAX_CASES} values"
                )));
            }
            // The last index: hi itself when it falls on the grid (up to rounding).
            let n = (span + 1e-9).floor() as usize;
            Ok((0..=n)
                .map(|i| {
                    let v = lo + i as f64 * step;
                    if i == n && (v - hi).abs() <= 1e-9 * step {
                        hi
                    } else {
                        v
                    }
                })
                .collect())
        }
        _ => Err(bad(format!(
            "--euler {name}: {s:?} is neither a number nor LO:HI:STEP"
        ))),
    }
}

/// The grid `phi,theta,psi`: each component's values (psi varies fastest in the cases).
pub fn parse_grid(s: &str) -> Result<[Vec<f64>; 3]> {
    let comps: Vec<&str> = s.split(',').collect();
    if comps.len() != 3 {
        return Err(bad(format!(
            "--euler needs 3 components phi,theta,psi (each a number or LO:HI:STEP), got {s:?}"
        )));
    }
    let mut out: [Vec<f64>; 3] = Default::default();
    for k in 0..3 {
        out[k] = parse_component(NAMES[k], comps[k])?;
    }
    let total = out.iter().try_fold(1usize, |a, v| a.checked_mul(v.len()));
    match total {
        Some(t) if t <= MAX_CASES => Ok(out),
        _ => Err(bad(format!(
            "--euler {s}: {} x {} x {} cases, more than {MAX_CASES}",
            out[0].len(),
            out[1].len(),
            out[2].len()
        ))),
    }
}

/// Loads robot files once each.
struct Robots {
    default: Arc<Robot>,
    files: HashMap<PathBuf, Arc<Robot>>,
}

impl Robots {
    fn new(robot: Option<&Path>) -> Result<Self> {
        let default = match robot {
            Some(p) => Robot::from_file(p)?,
            None => Robot::table4(),
        };
        Ok(Self {
            default: Arc::new(default),
            files: HashMap::new(),
        })
    }
    fn get(&mut self, p: &Path) -> Result<Arc<Robot>> {
        if let Some(r) = self.files.get(p) {
            return Ok(r.clone());
        }
        let r = Arc::new(Robot::from_file(p)?);
        self.files.insert(p.to_path_buf(), r.clone());
        Ok(r)
    }
}

/// The cases of a cases file.
fn read_cases(path: &Path, robots: &mut Robots) -> Result<Vec<Case>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("cannot read --cases {}: {e}", path.display())))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let at = |n: usize, msg: String| bad(format!("--cases {} line {n}: {msg}", path.display()));
    let (hn, header) = lines
        .next()
        .ok_or_else(|| bad(format!("--cases {}: no header line", path.display())))?;
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let find = |name: &str| cols.iter().position(|c| c == name);
    for c in &cols {
        if !["phi", "theta", "psi", "robot"].contains(&c.as_str()) {
            return Err(at(
                hn,
                format!("unknown column {c:?} (phi, theta, psi and optionally robot)"),
            ));
        }
    }
    let idx: Vec<usize> = NAMES
        .iter()
        .map(|n| find(n).ok_or_else(|| at(hn, format!("no column {n:?} in the header"))))
        .collect::<Result<_>>()?;
    let robot_col = find("robot");
    let mut cases = Vec::new();
    for (n, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(at(
                n,
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        let mut e = [0.0; 3];
        for k in 0..3 {
            let t = f[idx[k]];
            e[k] = t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(n, format!("{} {t:?} is not a finite number", NAMES[k])))?;
        }
        let robot = match robot_col.map(|c| f[c]) {
            Some(r) if !r.is_empty() => robots
                .get(&dir.join(r))
                .with_context(|| format!("--cases {} line {n}", path.display()))?,
            _ => robots.default.clone(),
        };
        cases.push(Case { euler: e, robot });
        if cases.len() > MAX_CASES {
            return Err(at(n, format!("more than {MAX_CASES} cases")));
        }
    }
    if cases.is_empty() {
        return Err(bad(format!("--cases {}: no case", path.display())));
    }
    Ok(cases)
}

/// The cases of `--euler` or `--cases`.
fn cases(a: &SweepArgs) -> Result<Vec<Case>> {
    let mut robots = Robots::new(a.robot.as_deref())?;
    if let Some(p) = &a.cases {
        return read_cases(p, &mut robots);
    }
    let grid = parse_grid(a.euler.as_deref().unwrap_or_default())?;
    let mut out = Vec::new();
    for &phi in &grid[0] {
        for &theta in &grid[1] {
            for &psi in &grid[2] {
                out.push(Case {
                    euler: [phi, theta, psi],
                    robot: robots.default.clone(),
                });
            }
        }
    }
    Ok(out)
}

/// The angles (0 phi, 1 theta, 2 psi) that take more than one value over the cases.
fn swept(cases: &[Case]) -> Vec<usize> {
    (0..3)
        .filter(|&k| cases.iter().any(|c| c.euler[k] != cases[0].euler[k]))
        .collect()
}

/// One MSFS row.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MsfsRow {
    pub case: usize,
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    pub robot: String,
    pub feasible: bool,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub converged: bool,
    pub x: Option<f64>,
    pub y: Option<f64>,
    pub z: Option<f64>,
    pub active: String,
    pub seconds: f64,
    /// Why the case could not run (empty when it ran).
    pub error: String,
}

/// One workspace row.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct WorkspaceRow {
    pub case: usize,
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    pub robot: String,
    pub inner: u64,
    pub outer: u64,
    pub boundary: u64,
    pub pending: u64,
    pub volume_lo: Option<f64>,
    pub volume_hi: Option<f64>,
    pub converged: bool,
    pub seconds: f64,
    pub error: String,
}

/// The model of a case.
fn model(c: &Case, region: Option<gough_core::IntervalBox>) -> Result<Model> {
    let o = Orientation::from_euler_deg(c.euler[0], c.euler[1], c.euler[2])?;
    Ok(Model::new((*c.robot).clone(), o, region)?)
}

/// An error as one line (its chain).
fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for c in e.chain() {
        let t = c.to_string();
        if !msg.contains(&t) {
            if !msg.is_empty() {
                msg.push_str(": ");
            }
            msg.push_str(&t);
        }
    }
    msg.replace([',', '\n'], ";")
}

fn msfs_case(
    i: usize,
    c: &Case,
    region: Option<gough_core::IntervalBox>,
    o: &MsfsOptions,
) -> MsfsRow {
    let start = Instant::now();
    let mut row = MsfsRow {
        case: i,
        phi: c.euler[0],
        theta: c.euler[1],
        psi: c.euler[2],
        robot: c.robot.name.clone(),
        feasible: false,
        lo: None,
        hi: None,
        converged: false,
        x: None,
        y: None,
        z: None,
        active: String::new(),
        seconds: 0.0,
        error: String::new(),
    };
    let r = model(c, region).and_then(|m| Ok(m.msfs(o)?));
    match r {
        Ok(rep) => {
            row.seconds = rep.elapsed_s;
            if let gough_robot::MsfsResult::Certified(r) = &rep.result {
                row.feasible = r.feasible;
                row.converged = r.converged;
                row.lo = r.radius.map(|r| r.lo);
                row.hi = r.radius.and_then(|r| r.hi).or(r.radius_upper_bound);
                if let Some(p) = r.center {
                    (row.x, row.y, row.z) = (Some(p[0]), Some(p[1]), Some(p[2]));
                }
                row.active = r.active.join(";");
            }
        }
        Err(e) => {
            row.seconds = start.elapsed().as_secs_f64();
            row.error = one_line(&e);
        }
    }
    row
}

fn workspace_case(
    i: usize,
    c: &Case,
    region: Option<gough_core::IntervalBox>,
    o: &PavingOptions,
) -> WorkspaceRow {
    let start = Instant::now();
    let mut row = WorkspaceRow {
        case: i,
        phi: c.euler[0],
        theta: c.euler[1],
        psi: c.euler[2],
        robot: c.robot.name.clone(),
        inner: 0,
        outer: 0,
        boundary: 0,
        pending: 0,
        volume_lo: None,
        volume_hi: None,
        converged: false,
        seconds: 0.0,
        error: String::new(),
    };
    match model(c, region).and_then(|m| Ok(m.pave(o, &mut Discard)?)) {
        Ok(rep) => {
            let k = rep.counts;
            (row.inner, row.outer, row.boundary, row.pending) =
                (k.inner, k.outer, k.boundary, k.pending);
            row.volume_lo = Some(rep.volume.inner);
            row.volume_hi = Some(rep.volume.inner_plus_boundary);
            row.converged = rep.converged;
            row.seconds = rep.elapsed_s;
        }
        Err(e) => {
            row.seconds = start.elapsed().as_secs_f64();
            row.error = one_line(&e);
        }
    }
    row
}

/// The worker count of `--threads` (0: all cores), resolved once (the cap warns once).
fn workers(a: &SweepArgs) -> usize {
    static RESOLVED: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *RESOLVED.get_or_init(|| match crate::common::threads(a.threads) {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    })
}

/// Runs `f` on every case with `--threads` workers (each case on one of them); results in
/// case order.
///
/// The workers are plain threads taking the next case from a shared counter, not a rayon pool:
/// a rayon worker waiting inside a case (the MSFS search's pool) would run further cases
/// nested inside the first one (wrong timings, more memory).
fn run_all<R: Send>(
    a: &SweepArgs,
    cases: &[Case],
    f: impl Fn(usize, &Case) -> R + Sync,
) -> Result<Vec<R>> {
    let threads = workers(a).min(cases.len()).max(1);
    let pb = if a.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let pb = ProgressBar::new(cases.len() as u64);
        pb.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} cases, ETA {eta}",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        pb
    };
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<R>>> = cases.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(c) = cases.get(i) else { break };
                let r = f(i, c);
                *slots[i]
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(r);
                pb.inc(1);
            });
        }
    });
    pb.finish_and_clear();
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .context("a case did not run")
        })
        .collect()
}

/// A CSV field: numbers in full (round-trip) precision, `None` empty.
trait Field {
    fn field(&self) -> String;
}
impl Field for f64 {
    fn field(&self) -> String {
        format!("{self:?}")
    }
}
impl Field for Option<f64> {
    fn field(&self) -> String {
        self.map_or_else(String::new, |v| v.field())
    }
}
impl Field for u64 {
    fn field(&self) -> String {
        self.to_string()
    }
}
impl Field for usize {
    fn field(&self) -> String {
        self.to_string()
    }
}
impl Field for bool {
    fn field(&self) -> String {
        self.to_string()
    }
}
impl Field for String {
    fn field(&self) -> String {
        self.replace([',', '\n'], ";")
    }
}

/// The CSV header of MSFS rows.
pub const MSFS_HEADER: &str =
    "case,phi,theta,psi,robot,feasible,lo,hi,converged,x,y,z,active,seconds,error";
/// The CSV header of workspace rows.
pub const WORKSPACE_HEADER: &str = "case,phi,theta,psi,robot,inner,outer,boundary,pending,volume_lo,volume_hi,converged,seconds,error";

fn msfs_csv(r: &MsfsRow) -> String {
    [
        r.case.field(),
        r.phi.field(),
        r.theta.field(),
        r.psi.field(),
        r.robot.field(),
        r.feasible.field(),
        r.lo.field(),
        r.hi.field(),
        r.converged.field(),
        r.x.field(),
        r.y.field(),
        r.z.field(),
        r.active.field(),
        format!("{:.6}", r.seconds),
        r.error.field(),
    ]
    .join(",")
}

fn workspace_csv(r: &WorkspaceRow) -> String {
    [
        r.case.field(),
        r.phi.field(),
        r.theta.field(),
        r.psi.field(),
        r.robot.field(),
        r.inner.field(),
        r.outer.field(),
        r.boundary.field(),
        r.pending.field(),
        r.volume_lo.field(),
        r.volume_hi.field(),
        r.converged.field(),
        format!("{:.6}", r.seconds),
        r.error.field(),
    ]
    .join(",")
}

/// The rows as text in the chosen format.
fn render<R: Serialize>(
    a: &SweepArgs,
    rows: &[R],
    header: &str,
    csv: impl Fn(&R) -> String,
) -> Result<String> {
    let fmt = a.format.unwrap_or_else(|| {
        match a
            .output
            .as_deref()
            .and_then(Path::extension)
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
        {
            Some(e) if e == "json" => RowFormat::Json,
            _ => RowFormat::Csv,
        }
    });
    Ok(match fmt {
        RowFormat::Json => serde_json::to_string_pretty(rows)? + "\n",
        RowFormat::Csv => {
            let mut s = String::from(header);
            s.push('\n');
            for r in rows {
                s.push_str(&csv(r));
                s.push('\n');
            }
            s
        }
    })
}

/// Writes the rows to --output (or standard output).
fn write_rows(a: &SweepArgs, text: &str) -> Result<()> {
    match a.output.as_deref() {
        Some(p) if p != Path::new("-") => crate::common::atomically(p, |tmp| {
            std::fs::write(tmp, text)
                .with_context(|| format!("cannot write output file {}", p.display()))
        }),
        _ => {
            use std::io::Write as _;
            std::io::stdout()
                .lock()
                .write_all(text.as_bytes())
                .map_err(crate::common::stdout_error)
        }
    }
}

/// The message of the run on stderr (or stdout when the rows go to a file).
fn tell(a: &SweepArgs, line: &str) -> Result<()> {
    match a.output.as_deref() {
        Some(p) if p != Path::new("-") => outln!("{line}"),
        _ => {
            eprintln!("{line}");
            Ok(())
        }
    }
}

/// The plot's file checks, before any case runs.
fn check_plot(a: &SweepArgs, cases: &[Case]) -> Result<()> {
    let Some(p) = &a.plot else { return Ok(()) };
    crate::sweep_plot::kind(p)?;
    let s = swept(cases);
    match s.len() {
        1 | 2 => crate::sweep_plot::check_grid(cases, &s),
        0 => Err(bad(
            "--plot: no angle is swept (one case per orientation): nothing to plot",
        )),
        _ => Err(bad(
            "--plot: phi, theta and psi are all swept; a plot shows one swept angle (a line) \
             or two (a heat map): fix one angle, or plot the rows with another tool",
        )),
    }
}

/// Shared tail: rows out, plot, summary and exit code.
fn finish(
    a: &SweepArgs,
    text: &str,
    errors: usize,
    unconverged: usize,
    n: usize,
    elapsed: f64,
) -> Result<u8> {
    write_rows(a, text)?;
    let workers = workers(a).min(n).max(1);
    let mut line = format!(
        "sweep: {n} case{} in {elapsed:.3} s on {workers} thread{}",
        if n == 1 { "" } else { "s" },
        if workers == 1 { "" } else { "s" }
    );
    if unconverged > 0 {
        line.push_str(&format!(
            " | {unconverged} NOT CONVERGED (budget reached; brackets so far)"
        ));
    }
    if errors > 0 {
        line.push_str(&format!(" | {errors} failed (see the error column)"));
    }
    if let (Some(p), Some(_)) = (&a.plot, a.output.as_ref()) {
        line.push_str(&format!(" | plot {}", p.display()));
    }
    tell(a, &line)?;
    Ok(if errors > 0 {
        crate::exit::BAD_INPUT
    } else if unconverged > 0 {
        crate::exit::INCOMPLETE
    } else {
        crate::exit::OK
    })
}

pub fn run(cmd: SweepCmd) -> Result<u8> {
    match cmd {
        SweepCmd::Msfs(a) => run_msfs(&a),
        SweepCmd::Workspace(a) => run_workspace(&a),
    }
}

fn region(a: &SweepArgs) -> Result<Option<gough_core::IntervalBox>> {
    match &a.region {
        Some(r) => Ok(Some(parse_region(r).context("--region")?)),
        None => Ok(None),
    }
}

fn run_msfs(a: &SweepMsfsArgs) -> Result<u8> {
    let c = &a.common;
    if !(a.tol.is_finite() && a.tol > 0.0) {
        return Err(bad(format!(
            "--tol must be a positive number of mm, got {}",
            a.tol
        )));
    }
    let opts = MsfsOptions {
        tol: a.tol,
        ball_in_region: a.ball_in_region,
        max_boxes: a.max_boxes,
        threads: 1,
        time_limit: crate::paving::time_limit(c.time_limit)?,
        cancel: None,
        max_memory: Some(gough_robot::model::default_max_memory()),
        ..MsfsOptions::default()
    };
    let region = region(c)?;
    let cases = cases(c)?;
    check_plot(c, &cases)?;
    let start = Instant::now();
    let rows = run_all(c, &cases, |i, k| msfs_case(i, k, region, &opts))?;
    let elapsed = start.elapsed().as_secs_f64();
    let text = render(c, &rows, MSFS_HEADER, msfs_csv)?;
    let points = rows
        .iter()
        .map(|r| point_of(r.phi, r.theta, r.psi, r.lo, r.hi));
    let status: Vec<_> = rows
        .iter()
        .map(|r| (r.error.is_empty(), r.converged))
        .collect();
    conclude(
        c,
        &cases,
        &text,
        points,
        &status,
        elapsed,
        ("MSFS radius", "mm"),
    )
}

fn run_workspace(a: &SweepWorkspaceArgs) -> Result<u8> {
    let c = &a.common;
    crate::paving::check_eps("--eps", a.eps)?;
    let workers = workers(c);
    let max_memory = match a.max_memory {
        Some(_) => crate::common::max_memory(a.max_memory)?,
        None => gough_robot::model::default_max_memory() / workers as u64,
    };
    let opts = PavingOptions {
        target: crate::paving::target(crate::paving::Kind::Workspace, a.method.as_deref())?,
        eps: a.eps,
        max_boxes: Some(a.max_boxes),
        time_limit: crate::paving::time_limit(c.time_limit)?,
        threads: 1,
        max_memory: Some(max_memory),
        ..PavingOptions::new(crate::paving::target(crate::paving::Kind::Workspace, None)?)
    };
    let region = region(c)?;
    let cases = cases(c)?;
    check_plot(c, &cases)?;
    let start = Instant::now();
    let rows = run_all(c, &cases, |i, k| workspace_case(i, k, region, &opts))?;
    let elapsed = start.elapsed().as_secs_f64();
    let text = render(c, &rows, WORKSPACE_HEADER, workspace_csv)?;
    let points = rows
        .iter()
        .map(|r| point_of(r.phi, r.theta, r.psi, r.volume_lo, r.volume_hi));
    let status: Vec<_> = rows
        .iter()
        .map(|r| (r.error.is_empty(), r.converged))
        .collect();
    conclude(
        c,
        &cases,
        &text,
        points,
        &status,
        elapsed,
        ("workspace volume", "mm^3"),
    )
}

fn point_of(
    phi: f64,
    theta: f64,
    psi: f64,
    lo: Option<f64>,
    hi: Option<f64>,
) -> crate::sweep_plot::Point {
    crate::sweep_plot::Point {
        euler: [phi, theta, psi],
        lo,
        hi,
    }
}

/// The plot (when asked) and the output of a sweep; `status` per row: (ran, converged).
fn conclude(
    c: &SweepArgs,
    cases: &[Case],
    text: &str,
    points: impl Iterator<Item = crate::sweep_plot::Point>,
    status: &[(bool, bool)],
    elapsed: f64,
    (what, unit): (&str, &str),
) -> Result<u8> {
    if let Some(p) = &c.plot {
        let pts: Vec<_> = points.collect();
        crate::sweep_plot::draw(p, &pts, &swept(cases), what, unit)?;
    }
    let errors = status.iter().filter(|s| !s.0).count();
    let unconverged = status.iter().filter(|s| s.0 && !s.1).count();
    finish(c, text, errors, unconverged, status.len(), elapsed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_components() {
        assert_eq!(parse_component("phi", "5").unwrap(), vec![5.0]);
        assert_eq!(
            parse_component("phi", "0:30:10").unwrap(),
            vec![0.0, 10.0, 20.0, 30.0]
        );
        // 0.3 is not exactly 3 × 0.1 in binary: the end is still included, as given.
        let v = parse_component("phi", "0:0.3:0.1").unwrap();
        assert_eq!(v.len(), 4);
        assert_eq!(v[3], 0.3);
        assert_eq!(
            parse_component("phi", "0:25:10").unwrap(),
            vec![0.0, 10.0, 20.0]
        );
        assert_eq!(parse_component("phi", "-5:-5:1").unwrap(), vec![-5.0]);
        for bad in [
            "0:10:0",
            "0:10:-1",
            "10:0:1",
            "0:10",
            "a",
            "0:1:nan",
            "0:1e9:1e-3",
        ] {
            assert!(parse_component("phi", bad).is_err(), "{bad}");
        }
    }
}
