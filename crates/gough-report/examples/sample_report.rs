//! Writes a realistic sample report, for looking at the page and for the
//! browser test in `report/test/`.
//!
//! ```text
//! cargo run --release -p gough-report --example sample_report -- out.html [eps_mm] [--bare]
//! ```
//!
//! The data follow the `gough-report/1` schema and are computed here with a
//! small, self-contained (not certified) paving of the Table IV robot at the
//! identity orientation: leg `i` is admissible where `|c - (a_i - b_i)|` lies
//! in its stroke, so the workspace is an intersection of six spherical shells
//! and its boundary about 10^5 boxes at the default `eps = 3 mm`. The "singular" boxes
//! cover a plane through the workspace, and the ball is the largest one found
//! by a pattern search that avoids the stroke limits and that plane.

use serde_json::{json, Value};
use std::time::Instant;

const LEGS: [([f64; 3], [f64; 3]); 6] = [
    ([92.58, 99.64, 23.10], [30.00, 73.00, -37.10]),
    ([132.58, 30.36, 23.10], [78.22, -10.52, -37.10]),
    ([40.00, -130.00, 23.10], [48.22, -62.48, -37.10]),
    ([-40.00, -130.00, 23.10], [-48.22, -62.48, -37.10]),
    ([-132.58, 30.36, 23.10], [-78.22, -10.52, -37.10]),
    ([-92.58, 99.64, 23.10], [-30.00, 73.00, -37.10]),
];
const RHO: [f64; 2] = [454.5, 504.5];
const REGION: [f64; 6] = [-300.0, 300.0, -300.0, 300.0, 300.0, 700.0];
/// The synthetic singular plane: `n · c = PLANE_D`.
const PLANE_N: [f64; 3] = [0.22, -0.12, 1.0];
const PLANE_D: f64 = 528.0;

type B = [f64; 6];

#[derive(Clone, Copy, PartialEq)]
enum Class {
    Inner,
    Outer,
    Boundary,
}

fn centres() -> [[f64; 3]; 6] {
    let mut d = [[0.0; 3]; 6];
    for (i, (a, b)) in LEGS.iter().enumerate() {
        for k in 0..3 {
            d[i][k] = a[k] - b[k];
        }
    }
    d
}

/// Exact range of `|c - d|` over the box.
fn dist_range(b: &B, d: &[f64; 3]) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, 0.0);
    for k in 0..3 {
        let (l, h) = (b[2 * k] - d[k], b[2 * k + 1] - d[k]);
        let near = if l > 0.0 {
            l
        } else if h < 0.0 {
            -h
        } else {
            0.0
        };
        let far = l.abs().max(h.abs());
        lo += near * near;
        hi += far * far;
    }
    (lo.sqrt(), hi.sqrt())
}

fn classify(b: &B, d: &[[f64; 3]; 6]) -> Class {
    let mut all_in = true;
    for di in d {
        let (lo, hi) = dist_range(b, di);
        if hi < RHO[0] || lo > RHO[1] {
            return Class::Outer;
        }
        all_in &= lo >= RHO[0] && hi <= RHO[1];
    }
    if all_in {
        Class::Inner
    } else {
        Class::Boundary
    }
}

fn width(b: &B, k: usize) -> f64 {
    b[2 * k + 1] - b[2 * k]
}

fn bisect(b: &B, k: usize) -> (B, B) {
    let m = 0.5 * (b[2 * k] + b[2 * k + 1]);
    let (mut l, mut r) = (*b, *b);
    l[2 * k + 1] = m;
    r[2 * k] = m;
    (l, r)
}

fn volume(b: &B) -> f64 {
    width(b, 0) * width(b, 1) * width(b, 2)
}

/// Paving of `region` (axes with zero width are kept fixed, for slices).
fn pave(region: B, eps: f64, d: &[[f64; 3]; 6]) -> (Vec<B>, Vec<B>, usize) {
    let (mut inner, mut boundary, mut outer) = (Vec::new(), Vec::new(), 0);
    let mut stack = vec![region];
    while let Some(b) = stack.pop() {
        match classify(&b, d) {
            Class::Inner => inner.push(b),
            Class::Outer => outer += 1,
            Class::Boundary => {
                let k = (0..3)
                    .max_by(|&i, &j| width(&b, i).total_cmp(&width(&b, j)))
                    .unwrap();
                if width(&b, k) <= eps {
                    boundary.push(b);
                } else {
                    let (l, r) = bisect(&b, k);
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
    }
    (inner, boundary, outer)
}

fn plane_range(b: &B) -> (f64, f64) {
    let (mut lo, mut hi) = (-PLANE_D, -PLANE_D);
    for k in 0..3 {
        let (x, y) = (PLANE_N[k] * b[2 * k], PLANE_N[k] * b[2 * k + 1]);
        lo += x.min(y);
        hi += x.max(y);
    }
    (lo, hi)
}

/// Boxes of width <= eps covering the plane inside the workspace.
fn singular_cover(eps: f64, d: &[[f64; 3]; 6]) -> (Vec<B>, usize) {
    let (mut cover, mut outer) = (Vec::new(), 0);
    let mut stack = vec![REGION];
    while let Some(b) = stack.pop() {
        let (lo, hi) = plane_range(&b);
        if lo > 0.0 || hi < 0.0 || classify(&b, d) == Class::Outer {
            outer += 1;
            continue;
        }
        let k = (0..3)
            .max_by(|&i, &j| width(&b, i).total_cmp(&width(&b, j)))
            .unwrap();
        if width(&b, k) <= eps {
            cover.push(b);
        } else {
            let (l, r) = bisect(&b, k);
            stack.push(l);
            stack.push(r);
        }
    }
    (cover, outer)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Slack of every constraint at `c`: (label, slack, outward unit direction).
fn slacks(c: [f64; 3], d: &[[f64; 3]; 6]) -> Vec<(String, f64, [f64; 3])> {
    let mut out = Vec::new();
    for (i, di) in d.iter().enumerate() {
        let v = [c[0] - di[0], c[1] - di[1], c[2] - di[2]];
        let r = norm(v);
        let u = [v[0] / r, v[1] / r, v[2] / r];
        out.push((format!("leg {} at rho_max", i + 1), RHO[1] - r, u));
        out.push((
            format!("leg {} at rho_min", i + 1),
            r - RHO[0],
            [-u[0], -u[1], -u[2]],
        ));
    }
    let n = norm(PLANE_N);
    let f = (PLANE_N[0] * c[0] + PLANE_N[1] * c[1] + PLANE_N[2] * c[2] - PLANE_D) / n;
    let s = -f.signum();
    out.push((
        "singularity".into(),
        f.abs(),
        [s * PLANE_N[0] / n, s * PLANE_N[1] / n, s * PLANE_N[2] / n],
    ));
    out
}

fn radius_at(c: [f64; 3], d: &[[f64; 3]; 6]) -> f64 {
    slacks(c, d)
        .iter()
        .map(|s| s.1)
        .fold(f64::INFINITY, f64::min)
}

/// Compass search for the centre of the largest admissible ball.
fn msfs(d: &[[f64; 3]; 6], start: [f64; 3]) -> ([f64; 3], f64) {
    let mut c = start;
    let mut r = radius_at(c, d);
    let mut step = 20.0;
    while step > 1e-7 {
        let mut moved = false;
        for k in 0..3 {
            for s in [-1.0, 1.0] {
                let mut t = c;
                t[k] += s * step;
                let rt = radius_at(t, d);
                if rt > r {
                    c = t;
                    r = rt;
                    moved = true;
                }
            }
        }
        // Diagonal moves help along the ridges of a max-min function.
        for dx in [-1.0, 1.0] {
            for dy in [-1.0, 1.0] {
                for dz in [-1.0, 1.0] {
                    let t = [c[0] + dx * step, c[1] + dy * step, c[2] + dz * step];
                    let rt = radius_at(t, d);
                    if rt > r {
                        c = t;
                        r = rt;
                        moved = true;
                    }
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    (c, r)
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// A slice as SVG: `fixed` is the axis held at `at`, (u, v) the drawn axes.
fn slice_svg(d: &[[f64; 3]; 6], fixed: usize, at: f64, eps: f64) -> String {
    let mut region = REGION;
    region[2 * fixed] = at;
    region[2 * fixed + 1] = at;
    let (inner, boundary, _) = pave(region, eps, d);
    let axes: Vec<usize> = (0..3).filter(|&k| k != fixed).collect();
    let (u, v) = (axes[0], axes[1]);
    let names = ["x", "y", "z"];
    let (u0, u1, v0, v1) = (
        REGION[2 * u],
        REGION[2 * u + 1],
        REGION[2 * v],
        REGION[2 * v + 1],
    );
    let (w, h) = (u1 - u0, v1 - v0);
    let px = 320.0 / w.max(h);
    let (pw, ph) = (w * px, h * px);
    let m = 44.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" font-family=\"sans-serif\" font-size=\"11\">",
        pw + 2.0 * m,
        ph + 2.0 * m,
        pw + 2.0 * m,
        ph + 2.0 * m
    );
    s.push_str(&format!(
        "<rect x=\"{m}\" y=\"{m}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"#f7f7f7\" stroke=\"#999\"/>"
    ));
    for (boxes, fill) in [(&inner, "#3f9b5a"), (&boundary, "#f2c14e")] {
        s.push_str(&format!("<g fill=\"{fill}\" stroke=\"none\">"));
        for b in boxes.iter() {
            let x = m + (b[2 * u] - u0) * px;
            let y = m + (v1 - b[2 * v + 1]) * px;
            s.push_str(&format!(
                "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{:.2}\" height=\"{:.2}\"/>",
                (b[2 * u + 1] - b[2 * u]) * px,
                (b[2 * v + 1] - b[2 * v]) * px
            ));
        }
        s.push_str("</g>");
    }
    s.push_str(&format!(
        "<text x=\"{m}\" y=\"{:.1}\">{} = {u0}</text><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{u1} mm</text>",
        m + ph + 16.0,
        names[u],
        m + pw,
        m + ph + 16.0
    ));
    s.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{} = {v1}</text><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{v0}</text>",
        m - 4.0,
        m + 10.0,
        names[v],
        m - 4.0,
        m + ph
    ));
    s.push_str(&format!(
        "<text x=\"{m}\" y=\"{:.1}\"><tspan fill=\"#3f9b5a\">■</tspan> inner ({}) <tspan fill=\"#f2c14e\">■</tspan> boundary ({})</text>",
        m - 12.0,
        inner.len(),
        boundary.len()
    ));
    s.push_str("</svg>");
    s
}

fn boxes_json(v: &[B]) -> Value {
    Value::Array(v.iter().map(|b| json!(b)).collect())
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // --bare: only the workspace (singularity absent, msfs null, no slices),
    // to check that a report without the optional parts renders.
    let bare = args.iter().any(|a| a == "--bare");
    args.retain(|a| a != "--bare");
    let usage = "usage: sample_report OUT.html [eps_mm] [--bare]";
    let (out, eps) = match args.as_slice() {
        [out] => (out.clone(), 3.0),
        [out, eps] => match eps.parse::<f64>() {
            Ok(e) if e > 0.0 && e.is_finite() => (out.clone(), e),
            _ => {
                eprintln!("eps_mm must be a positive number\n{usage}");
                std::process::exit(2);
            }
        },
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    let d = centres();

    let t = Instant::now();
    let (inner, boundary, outer) = pave(REGION, eps, &d);
    let ws_s = t.elapsed().as_secs_f64();
    let v_inner: f64 = inner.iter().map(volume).sum();
    let v_bound: f64 = boundary.iter().map(volume).sum();

    let t = Instant::now();
    let (sing, sing_outer) = singular_cover(2.0 * eps, &d);
    let sing_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    // Start the search from the inner box farthest from everything.
    let start = inner
        .iter()
        .map(|b| {
            [
                0.5 * (b[0] + b[1]),
                0.5 * (b[2] + b[3]),
                0.5 * (b[4] + b[5]),
            ]
        })
        .max_by(|a, b| radius_at(*a, &d).total_cmp(&radius_at(*b, &d)))
        .unwrap_or([0.0, 0.0, 520.0]);
    let (c, r) = msfs(&d, start);
    let mut sl = slacks(c, &d);
    sl.sort_by(|a, b| a.1.total_cmp(&b.1));
    let active: Vec<_> = sl.iter().take(3).collect();
    let touching: Vec<Value> = active
        .iter()
        .map(|(_, _, u)| {
            json!([
                round3(c[0] + r * u[0]),
                round3(c[1] + r * u[1]),
                round3(c[2] + r * u[2])
            ])
        })
        .collect();
    let msfs_s = t.elapsed().as_secs_f64();

    let slices = vec![
        json!({"title": "z = 520 mm", "svg": slice_svg(&d, 2, 520.0, 2.0 * eps)}),
        json!({"title": "x = 0 mm", "svg": slice_svg(&d, 0, 0.0, 2.0 * eps)}),
    ];

    let legs: Vec<Value> = LEGS
        .iter()
        .map(|(a, b)| json!({"base": a, "platform": b, "stroke": RHO}))
        .collect();
    let data = json!({
        "schema": "gough-report/1",
        "title": "gough report: table4, identity (sample data)",
        "robot": {"name": "table4", "legs": legs},
        "orientation": {"label": "identity", "matrix": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]},
        "region": REGION,
        "workspace": {
            "eps": eps, "method": "contract",
            "counts": {"inner": inner.len(), "outer": outer, "boundary": boundary.len(), "pending": 0},
            "volume": {"inner": v_inner, "inner_plus_boundary": v_inner + v_bound},
            "elapsed_s": ws_s,
            "boundary": boxes_json(&boundary),
            "inner": boxes_json(&inner)
        },
        "singularity": {
            "eps": 2.0 * eps, "method": "bernstein",
            "counts": {"boundary": sing.len(), "outer": sing_outer, "pending": 0},
            "elapsed_s": sing_s,
            "boundary": boxes_json(&sing)
        },
        "msfs": {
            "center": [round3(c[0]), round3(c[1]), round3(c[2])],
            "radius": {"lo": r - 1e-3, "hi": r + 1e-3},
            "active": active.iter().map(|a| a.0.clone()).collect::<Vec<_>>(),
            "touching_points": touching,
            "method": "certified",
            "elapsed_s": msfs_s
        },
        "slices": slices,
        "timings": {"workspace_s": ws_s, "singularity_s": sing_s, "msfs_s": msfs_s}
    });

    let mut data = data;
    if bare {
        let m = data.as_object_mut().expect("object");
        m.remove("singularity");
        m.insert("msfs".into(), Value::Null);
        m.remove("slices");
        m.insert(
            "title".into(),
            json!("gough report: table4, identity (sample data, workspace only)"),
        );
        m.insert("timings".into(), json!({"workspace_s": ws_s}));
    }
    if let Err(e) = gough_report::write_html(&out, &data) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    println!(
        "wrote {out}: {} boundary, {} inner, {} singular boxes; ball r = {r:.3} mm at ({:.1}, {:.1}, {:.1})",
        boundary.len(),
        inner.len(),
        sing.len(),
        c[0],
        c[1],
        c[2]
    );
}
