//! Benchmarks (not tests): `cargo bench -p gough-cli`.
//!
//! Each case runs in its own child process so that its peak memory (VmHWM) is its own.
//! Prints a table; with `--with-codac`, also runs Codac's `sivia` on the same box and eps in the
//! same invocation and prints the ratios of that run (see the README's benchmark section).

use gough_core::{Counts, Discard, Order};
use gough_robot::design::{optimize, Design, OptimizeOptions};
use gough_robot::orientation_set::OrientationSet;
use gough_robot::set_predicates::SetMode;
use gough_robot::{orientation_workspace, OrientationWsOptions, Shape};
use gough_robot::{
    parse_region, DetMethod, Model, MsfsOptions, Orientation, PaperOptions, PavingOptions,
    PavingTarget, Robot, WorkspaceMethod,
};
use std::process::Command;
use std::time::Instant;

const CASES: &[(&str, &str)] = &[
    (
        "ws-a-eps2",
        "workspace contract, x,y in [-150,150], z in [400,560], eps 2",
    ),
    (
        "joints-eps2",
        "workspace contract, same box, eps 2, robots/table4-joints.toml (20 deg limits)",
    ),
    (
        "tolerance-eps2",
        "workspace contract, same box, eps 2, robots/table4-tolerances.toml (every member)",
    ),
    (
        "legs30-eps2",
        "workspace contract, same box, eps 2, Table IV with 30 mm legs (interference check)",
    ),
    (
        "msfs-robust",
        "certified robust MSFS, robots/table4-tolerances.toml, identity, tol 1e-6",
    ),
    (
        "design-2-1e-3",
        "design optimize designs/semi-regular-2.toml (2 free parameters), relative tol 1e-3",
    ),
    (
        "design-2-1e-6",
        "design optimize designs/semi-regular-2.toml, relative tol 1e-6",
    ),
    (
        "design-4-1e-3",
        "design optimize designs/semi-regular-4.toml (4 free parameters), relative tol 1e-3",
    ),
    (
        "design-4-1e-6",
        "design optimize designs/semi-regular-4.toml, relative tol 1e-6 (time limit 600 s)",
    ),
    (
        "ws-a-eps2-plain",
        "workspace plain (paper's Alg. A), same box, eps 2",
    ),
    ("ws-a-eps1", "workspace contract, same box, eps 1 (bfs)"),
    ("ws-a-eps1-dfs", "workspace contract, same box, eps 1 (dfs)"),
    (
        "ws-a-eps1-plain",
        "workspace plain (paper's Alg. A), same box, eps 1",
    ),
    (
        "ws-a-eps1-1thread",
        "workspace contract, same box, eps 1, one thread",
    ),
    (
        "ws-a-eps2-1thread",
        "workspace contract, same box, eps 2, one thread",
    ),
    (
        "sing-eps2-1thread",
        "singularity bernstein, x,y in [-150,150], z in [0,560], eps 2, one thread",
    ),
    (
        "ws-b-eps2",
        "workspace contract, x,y in [-250,250], z in [400,600], eps 2",
    ),
    (
        "ws-b-eps1",
        "workspace contract, whole-workspace box, eps 1",
    ),
    (
        "sing-eps2",
        "singularity bernstein, x,y in [-150,150], z in [0,560], eps 2",
    ),
    (
        "sing-eps2-centered",
        "singularity centred form, same box, eps 2",
    ),
    (
        "msfs-identity",
        "certified MSFS, identity, default region, tol 1e-6",
    ),
    (
        "msfs-10-5-0",
        "certified MSFS, euler 10,5,0, default region, tol 1e-6",
    ),
    (
        "msfs-30--40-30",
        "certified MSFS, euler 30,-40,30 (singularity active), tol 1e-6",
    ),
    (
        "set-total-eps2",
        "total orientation workspace, phi,theta,psi in [-5,5], box A, eps 2",
    ),
    (
        "set-inclusive-eps2",
        "inclusive orientation workspace, same set, box A, eps 2",
    ),
    (
        "set-tolerance-total-eps2",
        "total orientation workspace, same set, box A, eps 2, robots/table4-tolerances.toml",
    ),
    (
        "set-msfs-5",
        "certified MSFS over phi,theta,psi in [-5,5], default region, tol 1e-6",
    ),
    (
        "set-msfs-tilt2-1thread",
        "certified MSFS over tilt <= 2 deg (torsion 0), default region, tol 1e-6, one thread",
    ),
    (
        "set-msfs-tilt2-2threads",
        "certified MSFS over tilt <= 2 deg, same case, two threads (same result)",
    ),
    (
        "orientation-520",
        "orientation workspace at (0,0,520), box shape, tol 1e-6 deg",
    ),
    (
        "orientation-520-cone",
        "orientation workspace at (0,0,520), cone shape, tol 1e-6 deg",
    ),
    ("paper-identity", "paper's Alg. A+B+C, identity, eps 2"),
    ("paper-10-5-0", "paper's Alg. A+B+C, euler 10,5,0, eps 2"),
];

/// CPU seconds (user + system, all threads) of this process so far, from `/proc/self/stat`
/// (clock ticks of 1/100 s): less sensitive than wall time to other jobs on a shared machine.
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let rest = s.rsplit_once(')')?.1.to_string();
            let f: Vec<&str> = rest.split_whitespace().collect();
            // Fields 14 and 15 of stat(5); `rest` starts at field 3.
            let (u, k): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
            Some((u + k) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

fn peak_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(String::from)
        })
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Table IV with 20° passive-joint limits at base and platform.
const JOINTS_TOML: &str = include_str!("../../../robots/table4-joints.toml");
const TOLERANCE_TOML: &str = include_str!("../../../robots/table4-tolerances.toml");
const DESIGN2_TOML: &str = include_str!("../../../designs/semi-regular-2.toml");
const DESIGN4_TOML: &str = include_str!("../../../designs/semi-regular-4.toml");
const LEGS_TOML: &str = include_str!("../../../robots/table4-legs.toml");

fn paving(
    region: &str,
    eps: f64,
    order: Order,
    threads: usize,
    ws_method: Option<WorkspaceMethod>,
    det: Option<DetMethod>,
) -> (Counts, u64, f64, (f64, f64)) {
    paving_robot(Robot::table4(), region, eps, order, threads, ws_method, det)
}

fn paving_robot(
    robot: Robot,
    region: &str,
    eps: f64,
    order: Order,
    threads: usize,
    ws_method: Option<WorkspaceMethod>,
    det: Option<DetMethod>,
) -> (Counts, u64, f64, (f64, f64)) {
    let region = parse_region(region).expect("region");
    let model = Model::new(robot, Orientation::identity(), Some(region)).expect("model");
    let target = match ws_method {
        Some(m) => PavingTarget::Workspace(m),
        None => PavingTarget::Singularity(det.expect("method")),
    };
    let opts = PavingOptions {
        eps,
        order,
        max_boxes: None,
        threads,
        ..PavingOptions::new(target)
    };
    let t = Instant::now();
    let s = model.pave(&opts, &mut Discard).expect("pave");
    (
        s.counts,
        s.processed,
        t.elapsed().as_secs_f64(),
        (s.volume.inner, s.volume.inner_plus_boundary),
    )
}

/// The ±5° Euler set of the orientation-set benchmarks.
const SET_5: &str = "-5:5,-5:5,-5:5";

fn set_paving(region: &str, eps: f64, mode: SetMode) -> (Counts, u64, f64, (f64, f64)) {
    set_paving_robot(Robot::table4(), region, eps, mode)
}

fn set_paving_robot(
    robot: Robot,
    region: &str,
    eps: f64,
    mode: SetMode,
) -> (Counts, u64, f64, (f64, f64)) {
    let region = parse_region(region).expect("region");
    let set = OrientationSet::parse_euler_range(SET_5).expect("set");
    let model = Model::with_orientation_set(robot, set, mode, Some(region)).expect("model");
    let opts = PavingOptions {
        eps,
        max_boxes: None,
        ..PavingOptions::new(PavingTarget::Workspace(WorkspaceMethod::Contract))
    };
    let t = Instant::now();
    let s = model.pave(&opts, &mut Discard).expect("pave");
    (
        s.counts,
        s.processed,
        t.elapsed().as_secs_f64(),
        (s.volume.inner, s.volume.inner_plus_boundary),
    )
}

fn msfs(euler: [f64; 3], paper: bool) -> (f64, f64, f64) {
    let o = Orientation::from_euler_deg(euler[0], euler[1], euler[2]).expect("euler");
    let model = Model::new(Robot::table4(), o, None).expect("model");
    let t = Instant::now();
    let r = if paper {
        model.paper_msfs(&PaperOptions::default()).expect("paper")
    } else {
        model.msfs(&MsfsOptions::default()).expect("msfs")
    };
    let rad = r.radius().expect("feasible");
    (
        rad.lo,
        rad.hi.unwrap_or(f64::NAN),
        t.elapsed().as_secs_f64(),
    )
}

fn run_case(name: &str) -> String {
    let a = "-150:150,-150:150,400:560";
    let b = "-250:250,-250:250,400:600";
    let s = "-150:150,-150:150,0:560";
    let bfs = Order::BreadthFirst;
    let c = WorkspaceMethod::Contract;
    let p = WorkspaceMethod::Plain;
    let pav = |r: (Counts, u64, f64, (f64, f64))| {
        let (c, n, t, v) = r;
        format!(
            "\"inner\":{},\"outer\":{},\"boundary\":{},\"processed\":{},\"seconds\":{t},\"boxes_per_s\":{},\"volume\":[{},{}]",
            c.inner, c.outer, c.boundary, n, n as f64 / t, v.0, v.1
        )
    };
    let body = match name {
        "ws-a-eps2" => pav(paving(a, 2.0, bfs, 0, Some(c), None)),
        "joints-eps2" => {
            let r = Robot::from_toml_str(JOINTS_TOML).expect("robot");
            pav(paving_robot(r, a, 2.0, bfs, 0, Some(c), None))
        }
        "tolerance-eps2" => {
            let r = Robot::from_toml_str(TOLERANCE_TOML).expect("robot");
            pav(paving_robot(r, a, 2.0, bfs, 0, Some(c), None))
        }
        "legs30-eps2" => {
            let r =
                Robot::from_toml_str(&LEGS_TOML.replace("leg_diameter = 45", "leg_diameter = 30"))
                    .expect("robot");
            pav(paving_robot(r, a, 2.0, bfs, 0, Some(c), None))
        }
        "msfs-robust" => {
            let r = Robot::from_toml_str(TOLERANCE_TOML).expect("robot");
            let model = Model::new(r, Orientation::identity(), None).expect("model");
            let t = Instant::now();
            let m = model.msfs(&MsfsOptions::default()).expect("msfs");
            let rad = m.radius().expect("feasible");
            format!(
                "\"lo\":{},\"hi\":{},\"seconds\":{}",
                rad.lo,
                rad.hi.unwrap_or(f64::NAN),
                t.elapsed().as_secs_f64()
            )
        }
        "ws-a-eps2-plain" => pav(paving(a, 2.0, bfs, 0, Some(p), None)),
        "ws-a-eps1" => pav(paving(a, 1.0, bfs, 0, Some(c), None)),
        "ws-a-eps1-dfs" => pav(paving(a, 1.0, Order::DepthFirst, 0, Some(c), None)),
        "ws-a-eps1-plain" => pav(paving(a, 1.0, bfs, 0, Some(p), None)),
        "ws-a-eps1-1thread" => pav(paving(a, 1.0, bfs, 1, Some(c), None)),
        "ws-a-eps2-1thread" => pav(paving(a, 2.0, bfs, 1, Some(c), None)),
        "sing-eps2-1thread" => pav(paving(s, 2.0, bfs, 1, None, Some(DetMethod::Bernstein))),
        "ws-b-eps2" => pav(paving(b, 2.0, bfs, 0, Some(c), None)),
        "ws-b-eps1" => pav(paving(b, 1.0, bfs, 0, Some(c), None)),
        "sing-eps2" => pav(paving(s, 2.0, bfs, 0, None, Some(DetMethod::Bernstein))),
        "sing-eps2-centered" => pav(paving(s, 2.0, bfs, 0, None, Some(DetMethod::Centered))),
        "set-total-eps2" => pav(set_paving(a, 2.0, SetMode::Total)),
        "set-inclusive-eps2" => pav(set_paving(a, 2.0, SetMode::Inclusive)),
        "set-tolerance-total-eps2" => {
            let r = Robot::from_toml_str(TOLERANCE_TOML).expect("robot");
            pav(set_paving_robot(r, a, 2.0, SetMode::Total))
        }
        t if t.starts_with("set-msfs-tilt2-") => {
            let set = OrientationSet::tilt_torsion(2.0, [0.0, 0.0]).expect("set");
            let model = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, None)
                .expect("model");
            let threads = if t.ends_with("1thread") { 1 } else { 2 };
            let t = Instant::now();
            let r = model
                .msfs(&MsfsOptions {
                    threads,
                    ..MsfsOptions::default()
                })
                .expect("msfs");
            let rad = r.radius().expect("feasible");
            let boxes = match &r.result {
                gough_robot::MsfsResult::Certified(c) => c.center_boxes,
                gough_robot::MsfsResult::Paper(_) => 0,
            };
            format!(
                "\"r_lo\":{},\"r_hi\":{},\"seconds\":{},\"center_boxes\":{boxes}",
                rad.lo,
                rad.hi.unwrap_or(f64::NAN),
                t.elapsed().as_secs_f64()
            )
        }
        "set-msfs-5" => {
            let set = OrientationSet::parse_euler_range(SET_5).expect("set");
            let model = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, None)
                .expect("model");
            let t = Instant::now();
            let r = model.msfs(&MsfsOptions::default()).expect("msfs");
            let rad = r.radius().expect("feasible");
            format!(
                "\"r_lo\":{},\"r_hi\":{},\"seconds\":{}",
                rad.lo,
                rad.hi.unwrap_or(f64::NAN),
                t.elapsed().as_secs_f64()
            )
        }
        o if o.starts_with("orientation-") => {
            let shape = if o.ends_with("cone") {
                Shape::Cone {
                    torsion: [0.0, 0.0],
                }
            } else {
                Shape::Box { psi: 0.0 }
            };
            let t = Instant::now();
            let r = orientation_workspace(
                &Robot::table4(),
                [0.0, 0.0, 520.0],
                &OrientationWsOptions::new(shape),
            )
            .expect("orientation");
            let a = r.alpha.expect("alpha");
            format!(
                "\"r_lo\":{},\"r_hi\":{},\"seconds\":{}",
                a.lo,
                a.hi,
                t.elapsed().as_secs_f64()
            )
        }
        m if m.starts_with("design-") => {
            let text = if m.starts_with("design-2") {
                DESIGN2_TOML
            } else {
                DESIGN4_TOML
            };
            let d = Design::from_toml_str(text, None).expect("design");
            let opts = OptimizeOptions {
                tol: if m.ends_with("1e-6") { 1e-6 } else { 1e-3 },
                time_limit: Some(std::time::Duration::from_secs(600)),
                ..OptimizeOptions::default()
            };
            let t = Instant::now();
            let r = optimize(&d, &opts, &mut |_| {}).expect("optimize");
            let s = t.elapsed().as_secs_f64();
            format!(
                "\"r_lo\":{},\"r_hi\":{},\"seconds\":{s},\"converged\":{},\"nodes\":{},\"members\":{},\"boxes_per_s\":{},\"nominal_lo\":{}",
                r.lo,
                r.hi,
                r.converged,
                r.nodes,
                r.evaluated.len(),
                r.nodes as f64 / s,
                r.nominal.map_or(f64::NAN, |e| e.lo)
            )
        }
        m if m.starts_with("msfs-") || m.starts_with("paper-") => {
            let euler = match m.split_once('-').map(|x| x.1) {
                Some("identity") => [0.0, 0.0, 0.0],
                Some("10-5-0") => [10.0, 5.0, 0.0],
                _ => [30.0, -40.0, 30.0],
            };
            let (lo, hi, t) = msfs(euler, m.starts_with("paper-"));
            format!(
                "\"r_lo\":{lo},\"r_hi\":{},\"seconds\":{t}",
                if hi.is_nan() {
                    "null".into()
                } else {
                    hi.to_string()
                }
            )
        }
        _ => panic!("unknown case {name}"),
    };
    format!(
        "{{\"case\":\"{name}\",{body},\"cpu_seconds\":{},\"peak_mb\":{}}}",
        cpu_seconds(),
        peak_kb() as f64 / 1024.0
    )
}

/// Runs `scripts/peers/codac_sivia.py` at `eps` on box A in a venv with codac 2.1.2 (created
/// under target/ on first use); its JSON line.
fn codac(eps: f64) -> serde_json::Value {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let venv = root.join("target/peer-venv");
    let python = venv.join("bin/python");
    if !python.exists() {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .is_ok_and(|s| s.success())
            && Command::new(&python)
                .args(["-m", "pip", "install", "--quiet", "codac==2.1.2"])
                .status()
                .is_ok_and(|s| s.success());
        assert!(ok, "could not install codac==2.1.2 in {}", venv.display());
    }
    let out = Command::new(&python)
        .arg(root.join("scripts/peers/codac_sivia.py"))
        .arg(format!("--eps={eps}"))
        .arg("--box=-150:150,-150:150,400:560")
        .output()
        .expect("codac");
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|_| panic!("codac run failed: {}", String::from_utf8_lossy(&out.stderr)))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--case") {
        println!("{}", run_case(&args[i + 1]));
        return;
    }
    let filter: Vec<&String> = args
        .iter()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let exe = std::env::current_exe().expect("exe");
    let mut rows = Vec::new();
    println!(
        "{:<20} {:>9} {:>12} {:>10} {:>9}  what",
        "case", "seconds", "boxes/s", "boundary", "peak MB"
    );
    for (name, what) in CASES {
        if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let out = Command::new(&exe)
            .args(["--case", name])
            .output()
            .expect("child");
        let line = String::from_utf8_lossy(&out.stdout).trim().to_string();
        let v: serde_json::Value = serde_json::from_str(&line).unwrap_or_else(|_| {
            panic!(
                "case {name} failed: {}",
                String::from_utf8_lossy(&out.stderr)
            )
        });
        let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
        let extra = if v.get("r_lo").is_some() {
            let unit = if name.starts_with("orientation") {
                "alpha (deg)"
            } else {
                "r (mm)"
            };
            format!("{unit} in [{:.9}, {}]", num("r_lo"), v["r_hi"])
        } else {
            String::new()
        };
        println!(
            "{:<20} {:>9.3} {:>12.0} {:>10} {:>9.1}  {what} {extra}",
            name,
            num("seconds"),
            num("boxes_per_s"),
            v["boundary"].as_u64().map_or("-".into(), |b| b.to_string()),
            num("peak_mb")
        );
        rows.push(v);
    }
    let get = |case: &str, k: &str| {
        rows.iter()
            .find(|r| r["case"] == case)
            .and_then(|r| r[k].as_f64())
    };
    if args.iter().any(|a| a == "--with-codac") {
        println!("\nCodac sivia, run now (same box, same eps, same machine):");
        for (case, eps) in [("ws-a-eps2", 2.0), ("ws-a-eps1", 1.0)] {
            let Some(t) = get(case, "seconds") else {
                continue;
            };
            let c = codac(eps);
            if let Some(t1) = get(&format!("{case}-1thread"), "seconds") {
                println!(
                    "  eps {eps}, one thread: gough {t1:.3} s: {:.0}x faster than Codac (target 150x)",
                    c["seconds"].as_f64().unwrap_or(f64::NAN) / t1
                );
            }
            let num = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
            let b = get(case, "boundary").unwrap_or(f64::NAN);
            let m = get(case, "peak_mb").unwrap_or(f64::NAN);
            println!(
                "  eps {eps}: Codac {:.3} s, {} boundary, {:.0} MB; gough {t:.3} s, {b} boundary, {m:.1} MB: {:.0}x faster, {:.2}x the boundary boxes, {:.1}x less memory",
                num("seconds"),
                c["boundary"],
                num("peak_mb"),
                num("seconds") / t,
                b / num("boundary"),
                num("peak_mb") / m
            );
        }
    } else {
        println!("\n(--with-codac also runs Codac's sivia now, for ratios measured in this run)");
    }
    for c in ["ws-a-eps1", "ws-a-eps1-dfs"] {
        if let Some(m) = get(c, "peak_mb") {
            println!("  peak memory {c}: {m:.1} MB (target < 100 MB)");
        }
    }
    if let Some(b) = get("sing-eps2", "boundary") {
        println!("  singularity cover, eps 2: {b} boxes vs minimal 65536 ({:.2}x; Codac natural: 786432)", b / 65536.0);
    }
    // Orientation sets and joint limits against one orientation, same box and eps, this run.
    if let (Some(t1), Some(t), Some(c1), Some(c)) = (
        get("ws-a-eps2", "seconds"),
        get("joints-eps2", "seconds"),
        get("ws-a-eps2", "cpu_seconds"),
        get("joints-eps2", "cpu_seconds"),
    ) {
        println!(
            "  joints-eps2: {:.2}x the time of ws-a-eps2 (no limits), {:.2}x its CPU time, same box and eps (target: within 3x)",
            t / t1,
            c / c1
        );
    }
    if let Some(t1) = get("ws-a-eps2", "seconds") {
        for c in ["tolerance-eps2", "legs30-eps2"] {
            if let Some(t) = get(c, "seconds") {
                println!(
                    "  {c}: {:.2}x the time of ws-a-eps2, same box and eps (target: within 3x)",
                    t / t1
                );
            }
        }
    }
    for c in [
        "design-2-1e-3",
        "design-2-1e-6",
        "design-4-1e-3",
        "design-4-1e-6",
    ] {
        if let Some(r) = rows.iter().find(|r| r["case"] == c) {
            let n = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
            println!(
                "  {c}: [{:.9}, {:.9}] mm (relative width {:.1e}, converged {}) in {:.1} s; {} nodes ({:.0}/s), {} member MSFS ({:.2}/s); Table IV member {:.9} mm, Table IV at identity 24.99985 mm",
                n("r_lo"),
                n("r_hi"),
                (n("r_hi") - n("r_lo")) / n("r_hi"),
                r["converged"],
                n("seconds"),
                r["nodes"],
                n("boxes_per_s"),
                r["members"],
                n("members") / n("seconds"),
                n("nominal_lo")
            );
        }
    }
    if let Some(t) = get("msfs-robust", "seconds") {
        println!("  msfs-robust: {t:.3} s (target: under 2 s)");
    }
    if let Some(t1) = get("ws-a-eps2", "seconds") {
        for c in ["set-total-eps2", "set-inclusive-eps2"] {
            if let Some(t) = get(c, "seconds") {
                println!(
                    "  {c}: {:.2}x the identity time on box A, eps 2 (target for total: within 10x)",
                    t / t1
                );
            }
        }
    }
    let rel = |case: &str| {
        rows.iter().find(|r| r["case"] == case).and_then(|r| {
            let v = r["volume"].as_array()?;
            let (lo, hi) = (v[0].as_f64()?, v[1].as_f64()?);
            Some((lo, hi, (hi - lo) / hi))
        })
    };
    for c in [
        "ws-a-eps2",
        "joints-eps2",
        "tolerance-eps2",
        "legs30-eps2",
        "set-total-eps2",
        "set-inclusive-eps2",
    ] {
        if let Some((lo, hi, w)) = rel(c) {
            println!("  volume bracket {c}: [{lo:.0}, {hi:.0}] mm^3, relative width {w:.4}");
        }
    }
    for (one, all) in [
        ("ws-a-eps2-1thread", "ws-a-eps2"),
        ("ws-a-eps1-1thread", "ws-a-eps1"),
        ("sing-eps2-1thread", "sing-eps2"),
    ] {
        if let (Some(t1), Some(t2), Some(n)) = (
            get(one, "seconds"),
            get(all, "seconds"),
            get(one, "processed"),
        ) {
            println!(
                "  {all}: all cores {:.2}x the one-thread speed (target 1.8x on 2 cores); one thread {:.0} ns per separated box",
                t1 / t2,
                t1 / n * 1e9
            );
        }
    }
    if let (Some(t1), Some(t2), Some(c1), Some(c2)) = (
        get("set-msfs-tilt2-1thread", "seconds"),
        get("set-msfs-tilt2-2threads", "seconds"),
        get("set-msfs-tilt2-1thread", "center_boxes"),
        get("set-msfs-tilt2-2threads", "center_boxes"),
    ) {
        println!(
            "  threads: the MSFS over tilt <= 2 deg on two threads is {:.2}x the one-thread speed ({c1} and {c2} centre boxes)",
            t1 / t2
        );
    }
}
