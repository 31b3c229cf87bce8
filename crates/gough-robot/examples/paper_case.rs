//! The paper's MSFS case with both methods: Table IV robot, identity orientation, centre region
//! = the default x, y range with z ∈ [510, 530].
//!
//! Run: `cargo run --release -p gough-robot --example paper_case [eps]` (eps of the paper's
//! Alg. A, default 4 mm; 2 mm takes a few times longer).

use gough_core::IntervalBox;
use gough_robot::msfs::{certified_msfs, paper_msfs, MsfsOptions};
use gough_robot::{
    default_region, DetCubic, DetMethod, Orientation, Robot, Singularity, Workspace,
};
use std::time::Instant;

/// f64 distance from `c` to each leg's rho_min and rho_max spheres (negative: violated).
fn leg_gaps(ws: &Workspace, c: [f64; 3]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (i, ci) in ws.centers_mid().iter().enumerate() {
        let d = ((c[0] - ci[0]).powi(2) + (c[1] - ci[1]).powi(2) + (c[2] - ci[2]).powi(2)).sqrt();
        let [lo, hi] = ws.robot.legs[i].stroke;
        out.push((format!("leg {} at rho_min", i + 1), d - lo));
        out.push((format!("leg {} at rho_max", i + 1), hi - d));
    }
    out
}

fn fmt_c(c: [f64; 3]) -> String {
    format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2])
}

fn main() {
    let eps: f64 = std::env::args()
        .nth(1)
        .map_or(4.0, |s| s.parse().expect("eps: a number of mm"));
    let robot = Robot::table4();
    let o = Orientation::identity();
    let ws = Workspace::new(&robot, &o);
    let d = default_region(&ws).expect("default region");
    let region = IntervalBox::from_bounds(&[
        (d.get(0).inf(), d.get(0).sup()),
        (d.get(1).inf(), d.get(1).sup()),
        (510.0, 530.0),
    ])
    .expect("region");
    println!("Table IV robot, identity orientation, centre region {region} mm\n");

    let t = Instant::now();
    let m = certified_msfs(
        &ws,
        DetCubic::new(&robot, &o),
        &region,
        &MsfsOptions::default(),
    )
    .expect("certified MSFS");
    let t_cert = t.elapsed().as_secs_f64();
    let c = m.center.expect("a feasible centre");

    let t = Instant::now();
    let sing = Singularity::new(&robot, &o, DetMethod::Bernstein);
    let p = paper_msfs(&ws, &sing, &region, eps, None, 0).expect("paper method");
    let t_paper = t.elapsed().as_secs_f64();

    // The paper's method has no notion of an active set: list the constraints within eps of
    // the nearest one at its centre (f64 estimate).
    let gaps = leg_gaps(&ws, p.center);
    let g_min = gaps.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
    let near: Vec<String> = gaps
        .iter()
        .filter(|g| g.1 <= g_min + eps)
        .map(|g| g.0.clone())
        .collect();

    let active: Vec<String> = m.active.iter().map(|a| a.describe()).collect();
    println!(
        "{:<26} {:<34} {:<34} {:>8}",
        "method", "radius [mm]", "centre [mm]", "time [s]"
    );
    println!(
        "{:<26} {:<34} {:<34} {:>8.3}",
        "certified (tol 1e-6)",
        format!("[{:.7}, {:.7}]", m.lo, m.hi),
        fmt_c(c),
        t_cert
    );
    println!(
        "{:<26} {:<34} {:<34} {:>8.3}",
        format!("paper A+B+C (eps {eps})"),
        format!("{:.7} (r_f)", p.radius),
        fmt_c(p.center),
        t_paper
    );
    println!();
    println!("certified active constraints: {}", active.join(", "));
    println!(
        "paper: constraints within eps of the nearest at its centre: {} (g_W there = {:.4} mm, \
         centre proved in W: {:?})",
        near.join(", "),
        g_min,
        p.center_in_workspace
    );
    println!(
        "paper: {} guess boxes{}, {} boundary boxes; r_f is {:.4} mm below the certified lower bound",
        p.guesses.len(),
        if p.guesses.len() > 50 {
            " (Alg. C hit its cap of 50 re-centrings: the optimum is on the face z = 530, so \
             the centre stays within eps of the clipped guess box's edge)"
        } else {
            ""
        },
        p.boundary_boxes,
        m.lo - p.radius
    );
    println!(
        "reference (data/reference/msfs.json, case b): r* = 20.1979545641, centre (0, -0.0030416, 530)"
    );
}
