//! The paper's MSFS case with both methods: Table IV robot, identity orientation, centre region
//! = the default x, y range with z ∈ [510, 530].
//!
//! Run: `cargo run --release -p gough-robot --example paper_case [eps]` (eps of the paper's
//! Alg. A, default 4 mm; 2 mm takes a few times longer).

use gough_core::IntervalBox;
use gough_robot::{Model, MsfsOptions, MsfsResult, Orientation, PaperOptions, Robot, Workspace};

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
    let d = *Model::new(Robot::table4(), Orientation::identity(), None)
        .expect("default region")
        .region();
    let region = IntervalBox::from_bounds(&[
        (d.get(0).inf(), d.get(0).sup()),
        (d.get(1).inf(), d.get(1).sup()),
        (510.0, 530.0),
    ])
    .expect("region");
    let model =
        Model::new(Robot::table4(), Orientation::identity(), Some(region)).expect("the model");
    println!("Table IV robot, identity orientation, centre region {region} mm\n");

    let cert = model.msfs(&MsfsOptions::default()).expect("certified MSFS");
    let paper = model
        .paper_msfs(&PaperOptions {
            eps,
            ..PaperOptions::default()
        })
        .expect("paper method");
    let (MsfsResult::Certified(m), MsfsResult::Paper(p)) = (&cert.result, &paper.result) else {
        unreachable!("each method reports its own result")
    };
    let c = m.center.expect("a feasible centre");
    let r = m.radius.expect("a bracket");
    let (pc, pr) = (
        p.center.expect("the paper's centre"),
        p.paper_radius.expect("the paper's radius"),
    );

    // The paper's method has no notion of an active set: list the constraints within eps of
    // the nearest one at its centre (f64 estimate).
    let gaps = leg_gaps(model.workspace(), pc);
    let g_min = gaps.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
    let near: Vec<String> = gaps
        .iter()
        .filter(|g| g.1 <= g_min + eps)
        .map(|g| g.0.clone())
        .collect();

    println!(
        "{:<26} {:<34} {:<34} {:>8}",
        "method", "radius [mm]", "centre [mm]", "time [s]"
    );
    println!(
        "{:<26} {:<34} {:<34} {:>8.3}",
        "certified (tol 1e-6)",
        format!("[{:.7}, {:.7}]", r.lo, r.hi.unwrap_or(f64::NAN)),
        fmt_c(c),
        cert.elapsed_s
    );
    println!(
        "{:<26} {:<34} {:<34} {:>8.3}",
        format!("paper A+B+C (eps {eps})"),
        format!("{pr:.7} (r_f)"),
        fmt_c(pc),
        paper.elapsed_s
    );
    println!();
    println!("certified active constraints: {}", m.active.join(", "));
    println!(
        "paper: constraints within eps of the nearest at its centre: {} (g_W there = {:.4} mm, \
         centre proved in W: {:?})",
        near.join(", "),
        g_min,
        p.center_in_workspace
    );
    println!(
        "paper: {} guess boxes{}, {} boundary boxes; r_f is {:.4} mm below the certified lower bound",
        p.guess_boxes.len(),
        if p.guess_boxes.len() > 50 {
            " (Alg. C hit its cap of 50 re-centrings: the optimum is on the face z = 530, so \
             the centre stays within eps of the clipped guess box's edge)"
        } else {
            ""
        },
        p.boundary_boxes,
        r.lo - pr
    );
    println!(
        "reference (data/reference/msfs.json, case b): r* = 20.1979545641, centre (0, -0.0030416, 530)"
    );
}
