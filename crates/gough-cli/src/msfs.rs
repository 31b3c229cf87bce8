//! `gough msfs`.

use crate::common::{bad, progress_bar, Model, ModelArgs};
use crate::output;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use gough_robot::msfs::{certified_msfs, paper_msfs, MsfsOptions};
use gough_robot::{parse_region, DetCubic, DetMethod, Singularity};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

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
    /// Certified method: centre-box budget.
    #[arg(long, default_value_t = 2_000_000)]
    pub max_boxes: u64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the JSON result to FILE (`-` for stdout).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// No progress indicator.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the MSFS and returns the JSON document and whether it converged.
pub fn compute(a: &MsfsArgs) -> Result<(serde_json::Value, bool)> {
    let m = a.model.load()?;
    compute_on(&m, a)
}

/// Certified MSFS on a loaded model with default options but `tol` (for reports and figures).
pub fn certified_on(m: &Model, tol: f64, threads: usize, quiet: bool) -> Result<serde_json::Value> {
    let a = MsfsArgs {
        model: ModelArgs::default(),
        method: MsfsMethod::Certified,
        tol,
        ball_in_region: false,
        eps: 2.0,
        det_method: "bernstein".into(),
        guess: None,
        max_boxes: 2_000_000,
        threads,
        output: None,
        quiet,
    };
    Ok(compute_on(m, &a)?.0)
}

/// Runs the MSFS on a loaded model.
pub fn compute_on(m: &Model, a: &MsfsArgs) -> Result<(serde_json::Value, bool)> {
    let start = Instant::now();
    let pb = progress_bar(a.quiet, "msfs");
    let (doc, converged) = match a.method {
        MsfsMethod::Certified => {
            if !(a.tol.is_finite() && a.tol > 0.0) {
                return Err(bad(format!(
                    "--tol must be a positive number of mm, got {}",
                    a.tol
                )));
            }
            let cubic = DetCubic::new(&m.robot, &m.orientation);
            let opts = MsfsOptions {
                tol: a.tol,
                ball_in_region: a.ball_in_region,
                max_boxes: a.max_boxes,
                threads: a.threads,
            };
            let r = certified_msfs(&m.workspace, cubic, &m.region, &opts)?;
            let feasible = r.center.is_some();
            let doc = json!({
                "method": "certified",
                "feasible": feasible,
                "center": r.center,
                "radius": if feasible { json!({"lo": r.lo, "hi": r.hi}) } else { json!(null) },
                "radius_upper_bound": if r.hi.is_finite() { json!(r.hi) } else { json!(null) },
                "tol": a.tol,
                "converged": r.converged,
                "active": r.active.iter().map(|x| x.describe()).collect::<Vec<_>>(),
                "touching_points": r.active.iter().map(|x| x.point()).collect::<Vec<_>>(),
                "singular_relevant": r.singular_relevant,
                "singular_cover_boxes": r.singular_cover,
                "centre_boxes": r.boxes,
            });
            (doc, r.converged || !feasible)
        }
        MsfsMethod::Paper => {
            if !(a.eps.is_finite() && a.eps > 0.0) {
                return Err(bad(format!(
                    "--eps must be a positive number of mm, got {}",
                    a.eps
                )));
            }
            let guess = match &a.guess {
                Some(g) => Some(parse_region(g).context("--guess")?),
                None => None,
            };
            let meth = DetMethod::parse(&a.det_method).ok_or_else(|| {
                bad(format!(
                    "unknown --det-method {:?} (bernstein | centered | natural | paper)",
                    a.det_method
                ))
            })?;
            let sing = Singularity::new(&m.robot, &m.orientation, meth);
            match paper_msfs(&m.workspace, &sing, &m.region, a.eps, guess, a.threads) {
                Err(gough_robot::msfs::MsfsError::NoWorkspace) => (
                    json!({"method": "paper", "feasible": false, "center": null, "radius": null, "eps": a.eps}),
                    true,
                ),
                Err(e) => return Err(e.into()),
                Ok(r) => (
                    json!({
                        "method": "paper",
                        "feasible": true,
                        "center": r.center,
                        "radius": {"lo": r.radius, "hi": null},
                        "paper_radius": r.radius,
                        "eps": a.eps,
                        "center_in_workspace": r.center_in_workspace,
                        "guess_boxes": r.guesses.iter().map(output::region_json).collect::<Vec<_>>(),
                        "boundary_boxes": r.boundary_boxes,
                        "note": "greedy (Alg. B/C): may miss the global optimum; radius is a distance to boundary boxes, known to about eps",
                    }),
                    true,
                ),
            }
        }
    };
    pb.finish_and_clear();
    let mut doc = doc;
    let o = doc.as_object_mut().expect("object");
    o.insert("schema_version".into(), json!(output::SCHEMA_VERSION));
    o.insert("command".into(), json!("msfs"));
    o.insert("robot".into(), output::robot_json(&m.robot));
    o.insert(
        "orientation".into(),
        output::orientation_json(&m.orientation),
    );
    o.insert("region".into(), output::region_json(&m.region));
    o.insert("region_is_default".into(), json!(m.region_is_default));
    o.insert("ball_in_region".into(), json!(a.ball_in_region));
    o.insert("elapsed_s".into(), json!(start.elapsed().as_secs_f64()));
    Ok((doc, converged))
}

pub fn run(a: MsfsArgs) -> Result<u8> {
    let (doc, converged) = compute(&a)?;
    let text = summary(&doc);
    match a.output.as_deref() {
        Some(p) if p == std::path::Path::new("-") => {
            println!("{}", serde_json::to_string_pretty(&doc)?);
            eprintln!("{text}");
        }
        Some(p) => {
            std::fs::write(p, serde_json::to_string_pretty(&doc)? + "\n")
                .with_context(|| format!("cannot write output file {}", p.display()))?;
            println!("{text}");
        }
        None => println!("{text}"),
    }
    Ok(if converged {
        crate::exit::OK
    } else {
        crate::exit::INCOMPLETE
    })
}

fn summary(doc: &serde_json::Value) -> String {
    let robot = doc["robot"]["name"].as_str().unwrap_or("?");
    let orient = doc["orientation"]["label"].as_str().unwrap_or("?");
    let t = doc["elapsed_s"].as_f64().unwrap_or(0.0);
    let c = &doc["center"];
    let fmt_c = |c: &serde_json::Value| {
        c.as_array()
            .map(|v| {
                v.iter()
                    .map(|x| format!("{:.9}", x.as_f64().unwrap_or(f64::NAN)))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_else(|| "none".into())
    };
    if doc["feasible"] == false {
        return format!("msfs [{}] robot {robot} | {orient} | no feasible centre: no point of the region is proved inside the workspace | {t:.3} s", doc["method"].as_str().unwrap_or("?"));
    }
    if doc["method"] == "paper" {
        return format!(
            "msfs [paper Alg. A+B+C] robot {robot} | {orient} | centre ({}) | radius {:.6} mm (greedy, to about eps {} mm) | centre in workspace: {} | {t:.3} s",
            fmt_c(c),
            doc["paper_radius"].as_f64().unwrap_or(f64::NAN),
            doc["eps"],
            doc["center_in_workspace"]
        );
    }
    let active: Vec<String> = doc["active"]
        .as_array()
        .map(|v| {
            v.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    format!(
        "msfs [certified] robot {robot} | {orient} | centre ({}) | radius in [{:.9}, {:.9}] mm | active: {} | {}{t:.3} s",
        fmt_c(c),
        doc["radius"]["lo"].as_f64().unwrap_or(f64::NAN),
        doc["radius"]["hi"].as_f64().unwrap_or(f64::NAN),
        if active.is_empty() { "-".to_string() } else { active.join(", ") },
        if doc["converged"] == true { "" } else { "NOT CONVERGED (budget reached) | " }
    )
}
