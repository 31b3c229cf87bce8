//! `gough figures`: analogues of the paper's Figs. 3–6.

use crate::common::{ModeArg, ModelArgs};
use crate::views::{Scene, ViewArgs};
use anyhow::{Context, Result};
use clap::Args;
use gough_viz::{slices_png_row, Axis, Plane};
use std::path::PathBuf;

#[derive(Args, Clone, Debug)]
pub struct FiguresArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/figures")]
    pub out_dir: PathBuf,
    /// Paving stop width (mm).
    #[arg(long, default_value_t = 1.0)]
    pub eps: f64,
    /// Tilted orientation (Euler zyx, degrees) where det J = 0 crosses the workspace.
    #[arg(long, default_value = "30,-40,30", allow_hyphen_values = true)]
    pub euler: String,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

fn view(
    a: &FiguresArgs,
    euler: Option<&str>,
    region: Option<&str>,
    eps: f64,
    msfs: bool,
) -> ViewArgs {
    set_view(a, euler, None, region, eps, msfs)
}

/// As [`view`], over the Euler ranges `euler_range` (with `mode`) when given.
fn set_view(
    a: &FiguresArgs,
    euler: Option<&str>,
    euler_range: Option<(&str, ModeArg)>,
    region: Option<&str>,
    eps: f64,
    msfs: bool,
) -> ViewArgs {
    ViewArgs {
        model: ModelArgs {
            euler: euler.map(String::from),
            euler_range: euler_range.map(|(r, _)| r.to_string()),
            region: region.map(String::from),
            euler_convention: "zyx".into(),
            ..ModelArgs::default()
        },
        eps: Some(eps),
        sing_eps: None,
        no_singularity: false,
        no_msfs: !msfs,
        tol: 1e-6,
        threads: a.threads,
        max_memory: None,
        quiet: a.quiet,
        mode: euler_range.map(|(_, m)| m),
        sing_max_boxes: None,
    }
}

fn centre(s: &Scene) -> Option<([f64; 3], f64)> {
    let m = s.msfs.as_ref()?;
    Some((m.center()?, m.radius()?.lo))
}

pub fn run(mut a: FiguresArgs) -> Result<u8> {
    // Every input is checked before the first file is written.
    gough_robot::Orientation::parse_euler(&a.euler, "zyx").context("--euler")?;
    crate::paving::check_eps("--eps", a.eps)?;
    a.threads = crate::common::threads(a.threads);
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create directory {}", a.out_dir.display()))?;
    let mut written = Vec::new();
    // Figures written outside `out` before its last use.
    let mut early = Vec::new();
    let mut out = |s: &Scene, name: &str, plane: Plane| -> Result<()> {
        let png = a.out_dir.join(format!("{name}.png"));
        s.slice(plane, None, Some(&png))?;
        outln!("wrote {}", png.display())?;
        written.push(png);
        Ok(())
    };
    let z = |value| Plane {
        axis: Axis::Z,
        value,
    };
    let x = |value| Plane {
        axis: Axis::X,
        value,
    };
    // Figs. 3, 5, 6 at identity: the paper's section z ∈ [510, 530] (centres restricted to it).
    let sec = view(&a, None, Some("-150:150,-150:150,510:530"), a.eps, true).compute()?;
    for v in [510.0, 520.0, 530.0] {
        out(&sec, &format!("fig3-workspace-identity-z{v}"), z(v))?;
    }
    if let Some((c, r)) = centre(&sec) {
        out(&sec, "fig5-msfs-identity-x-centre", x(c[0]))?;
        for (k, v) in [("a", c[2] - r / 2.0), ("b", c[2]), ("c", c[2] + r / 2.0)] {
            out(&sec, &format!("fig6-msfs-identity-section-{k}"), z(v))?;
        }
        // The paper's Fig. 6 as one figure: sections of the ball inside the paved slab side by
        // side, same axes, the ball's circle in each.
        let (balls, points) = match sec.msfs.as_ref().and_then(crate::views::msfs_ball) {
            Some((b, p)) => (vec![b], p),
            None => (vec![], vec![]),
        };
        let specs: Vec<_> = [0.75, 0.5, 0.25, 0.0]
            .iter()
            .map(|&f| {
                let mut spec = sec.spec(z(c[2] - f * r), &balls, &points);
                spec.width = 600;
                spec.height = 600;
                spec
            })
            .collect();
        let png = a.out_dir.join("fig6-msfs-identity-sections.png");
        crate::common::atomically(&png, |tmp| Ok(slices_png_row(&specs, tmp)?))?;
        outln!("wrote {}", png.display())?;
        early.push(png);
    }
    // Fig. 4 at identity: det J = 0 is the plane z = 60.2, far below the section.
    let mut tall = view(
        &a,
        None,
        Some("-300:300,-300:300,0:600"),
        (a.eps * 4.0).max(2.0),
        false,
    )
    .compute()?;
    // The figure is about det J = 0 outside the workspace: frame the whole region's section.
    tall.extent = Some([-300.0, 300.0, 0.0, 600.0]);
    out(&tall, "fig4-singularity-identity-x0", x(0.0))?;
    // Tilted orientation: the singular surface crosses the workspace and touches the MSFS.
    let tilt = view(&a, Some(&a.euler), None, a.eps * 2.0, true).compute()?;
    if let Some((c, r)) = centre(&tilt) {
        out(&tilt, "fig4-singularity-tilted-z-centre", z(c[2]))?;
        // Zoom on the ball: pave a box around it finely, keep the MSFS of the full region.
        let h = 6.0 * r.max(1.0);
        let zoom_region = format!(
            "{}:{},{}:{},{}:{}",
            c[0] - h,
            c[0] + h,
            c[1] - h,
            c[1] + h,
            c[2] - h,
            c[2] + h
        );
        let mut zoom =
            view(&a, Some(&a.euler), Some(&zoom_region), a.eps / 4.0, false).compute()?;
        zoom.msfs = tilt.msfs.clone();
        out(&zoom, "fig5-msfs-tilted-x-centre", x(c[0]))?;
        out(&zoom, "fig6-msfs-tilted-section-a", z(c[2] - r / 2.0))?;
        out(&zoom, "fig6-msfs-tilted-section-b", z(c[2]))?;
        out(&zoom, "fig6-msfs-tilted-section-c", z(c[2] + r / 2.0))?;
    }
    written.extend(early);
    // Orientation sets: the total workspace T, the workspace at the identity W(I) and the
    // inclusive workspace I over phi, theta, psi in [-5, 5] degrees, section z = 520, side by
    // side with the same axes: T ⊆ W(I) ⊆ I. A slab around the plane keeps the run short.
    let (range, slab, plane) = ("-5:5,-5:5,-5:5", "-200:200,-200:200,518:522", z(520.0));
    let eps = a.eps * 2.0;
    let mut panels = Vec::new();
    for (set, title) in [
        (
            Some(ModeArg::Total),
            "T: total, every Q with phi, theta, psi in [-5°, 5°]",
        ),
        (None, "W(I): identity orientation"),
        (
            Some(ModeArg::Inclusive),
            "I: inclusive, some Q with phi, theta, psi in [-5°, 5°]",
        ),
    ] {
        let mut v = set_view(&a, None, set.map(|m| (range, m)), Some(slab), eps, false);
        v.no_singularity = true;
        let scene = v.compute()?;
        panels.push((scene, title));
    }
    let specs: Vec<_> = panels
        .iter()
        .map(|(s, title)| {
            let mut spec = s.spec(plane, &[], &[]);
            spec.title = format!("{title}, z = 520 mm");
            spec.width = 700;
            spec.height = 700;
            spec
        })
        .collect();
    let png = a.out_dir.join("fig-set-total-inclusive-z520.png");
    crate::common::atomically(&png, |tmp| Ok(slices_png_row(&specs, tmp)?))?;
    outln!("wrote {}", png.display())?;
    written.push(png);
    // A built robot: how each constraint shrinks the section z = 520 of Table IV at euler
    // (10, 5, 0), side by side with the same axes (a slab around the plane keeps it short).
    let legs55 = include_str!("../../../robots/table4-legs.toml")
        .replace("leg_diameter = 45", "leg_diameter = 55");
    let mut panels = Vec::new();
    for (text, title) in [
        (None, "nominal Table IV"),
        (
            Some(include_str!("../../../robots/table4-tolerances.toml").to_string()),
            "robust: every member, ±0.5 mm joints, ±0.2 mm strokes",
        ),
        (
            Some(include_str!("../../../robots/table4-joints.toml").to_string()),
            "joint limits: 20° at base and platform",
        ),
        (Some(legs55), "interference: 55 mm legs"),
    ] {
        let mut v = view(
            &a,
            Some("10,5,0"),
            Some("-200:200,-200:200,518:522"),
            a.eps * 2.0,
            false,
        );
        v.model.robot_text = text;
        v.no_singularity = true;
        let scene = v.compute()?;
        panels.push((scene, title));
    }
    let specs: Vec<_> = panels
        .iter()
        .map(|(s, title)| {
            let mut spec = s.spec(z(520.0), &[], &[]);
            spec.title = format!("{title}, z = 520 mm");
            spec.width = 600;
            spec.height = 600;
            spec
        })
        .collect();
    let png = a.out_dir.join("fig-real-robot-constraints-z520.png");
    crate::common::atomically(&png, |tmp| Ok(slices_png_row(&specs, tmp)?))?;
    outln!("wrote {}", png.display())?;
    written.push(png);
    // Static 3D pictures like the paper's Figs. 3(b), 4(b) and 5: the workspace's boundary
    // boxes with the MSFS at the identity, and at the tilted orientation with the singular
    // boxes near the workspace.
    for (name, euler, eps, title) in [
        (
            "fig3b-workspace-identity-3d",
            None,
            8.0,
            "workspace boundary boxes and the MSFS, identity".to_string(),
        ),
        (
            "fig4b-singularity-tilted-3d",
            Some(a.euler.as_str()),
            4.0,
            format!(
                "workspace boundary, singular boxes (det J may vanish) and the MSFS, euler ({})",
                a.euler
            ),
        ),
    ] {
        let scene = view(&a, euler, None, eps, true).compute()?;
        let png = a.out_dir.join(format!("{name}.png"));
        crate::views::view3d(&scene, &title, &png)?;
        outln!("wrote {}", png.display())?;
        written.push(png);
    }
    // The orientation workspace at the point (0, 0, 520): the largest Euler box (phi, theta) at
    // psi 0 and the largest tilt cone at torsion 0 kept in the workspace and non-singular.
    for (name, shape) in [
        (
            "fig-orientation-box-0-0-520",
            gough_robot::Shape::Box { psi: 0.0 },
        ),
        (
            "fig-orientation-cone-0-0-520",
            gough_robot::Shape::Cone {
                torsion: [0.0, 0.0],
            },
        ),
    ] {
        let png = a.out_dir.join(format!("{name}.png"));
        crate::orientation::figure([0.0, 0.0, 520.0], shape, &png)?;
        outln!("wrote {}", png.display())?;
        written.push(png);
    }
    outln!("{} figures in {}", written.len(), a.out_dir.display())?;
    Ok(crate::exit::OK)
}
