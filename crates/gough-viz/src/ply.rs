//! ASCII PLY files: pavings and balls, with readers.
//!
//! A box is 8 vertices (VTK hexahedron order) and 6 outward quads; each face carries the
//! properties `class` (see [`class_code`]) and `depth` of its box, and its colour as
//! `uchar red, green, blue` (shown by MeshLab and ParaView): the plots' Okabe–Ito colour of
//! the class ([`class_rgb`]), or another per class with [`write_ply_boxes_colored`]. The
//! usual export is the boundary cover: `classes = &[Status::Boundary]`.

use crate::error::VizError;
use crate::fileio::{box_of_corners, hex_corners, parse_err, read_text, write_file, Tokens};
use crate::geom::{class_code, class_from_code, select, Ball, PolyMesh, Ticker};
pub use crate::style::class_rgb;
use gough_core::{IntervalBox, Status};
use std::io::Write;
use std::path::Path;

/// Quads of a box over its corners in VTK hexahedron order, counter-clockwise from outside.
const HEX_FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [3, 7, 6, 2],
    [0, 4, 7, 3],
    [1, 2, 6, 5],
];

/// Writes the boxes whose class is in `classes` as quads coloured by [`class_rgb`]; returns the
/// number of boxes.
///
/// `progress(done, total)` counts written boxes.
pub fn write_ply_boxes(
    path: &Path,
    boxes: &[(IntervalBox, Status, u32)],
    classes: &[Status],
    progress: Option<&mut dyn FnMut(u64, u64)>,
) -> Result<u64, VizError> {
    write_ply_boxes_colored(path, boxes, classes, &class_rgb, progress)
}

/// As [`write_ply_boxes`], with the face colour `rgb(class)` (e.g. the singular colour for the
/// boundary cover of det J = 0).
pub fn write_ply_boxes_colored(
    path: &Path,
    boxes: &[(IntervalBox, Status, u32)],
    classes: &[Status],
    rgb: &dyn Fn(Status) -> [u8; 3],
    progress: Option<&mut dyn FnMut(u64, u64)>,
) -> Result<u64, VizError> {
    let sel = select(boxes, classes)?;
    let n = sel.len();
    let mut tick = Ticker::new(progress, n as u64);
    let names: Vec<&str> = classes.iter().map(|s| s.name()).collect();
    write_file(path, |w| {
        writeln!(w, "ply\nformat ascii 1.0")?;
        writeln!(w, "comment gough paving ({})", names.join(" "))?;
        writeln!(w, "comment class: 0 inner, 1 outer, 2 boundary, 3 pending")?;
        writeln!(w, "element vertex {}", 8 * n)?;
        writeln!(w, "property double x\nproperty double y\nproperty double z")?;
        writeln!(w, "element face {}", 6 * n)?;
        writeln!(w, "property list uchar int vertex_indices")?;
        writeln!(w, "property uchar class\nproperty int depth")?;
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
        writeln!(w, "end_header")?;
        for (i, (b, _, _)) in sel.iter().enumerate() {
            for [x, y, z] in hex_corners(b) {
                writeln!(w, "{x:?} {y:?} {z:?}")?;
            }
            tick.tick(i as u64 + 1);
        }
        for (i, (_, s, d)) in sel.iter().enumerate() {
            let c = class_code(*s);
            let [r, g, bl] = rgb(*s);
            for f in HEX_FACES {
                let [a, b, e, h] = f.map(|k| 8 * i + k);
                writeln!(w, "4 {a} {b} {e} {h} {c} {d} {r} {g} {bl}")?;
            }
        }
        Ok(())
    })?;
    tick.finish();
    Ok(n as u64)
}

/// Writes `ball` as a triangulated UV sphere, see [`Ball::mesh`], its faces coloured as the
/// plots' balls (Okabe–Ito blue `#0072B2`).
pub fn write_ply_ball(path: &Path, ball: &Ball, stacks: u32, slices: u32) -> Result<(), VizError> {
    let m = ball.mesh(stacks, slices)?;
    write_file(path, |w| {
        writeln!(w, "ply\nformat ascii 1.0\ncomment gough ball")?;
        writeln!(w, "element vertex {}", m.vertices.len())?;
        writeln!(w, "property double x\nproperty double y\nproperty double z")?;
        writeln!(w, "element face {}", m.faces.len())?;
        writeln!(w, "property list uchar int vertex_indices")?;
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
        writeln!(w, "end_header")?;
        for [x, y, z] in &m.vertices {
            writeln!(w, "{x:?} {y:?} {z:?}")?;
        }
        let [r, g, b] = crate::style::BALL_RGB;
        for f in &m.faces {
            writeln!(w, "3 {} {} {} {r} {g} {b}", f[0], f[1], f[2])?;
        }
        Ok(())
    })
}

/// Reads the vertices and faces of an ASCII PLY file.
pub fn read_ply_mesh(path: &Path) -> Result<PolyMesh, VizError> {
    let text = read_text(path)?;
    Ok(parse(path, &text)?.mesh)
}

/// Reads a file written by [`write_ply_boxes`] back to `(box, class, depth)`, in file order.
pub fn read_ply_boxes(path: &Path) -> Result<Vec<(IntervalBox, Status, u32)>, VizError> {
    let text = read_text(path)?;
    let p = parse(path, &text)?;
    let faces = &p.mesh.faces;
    if faces.len() % 6 != 0 {
        return Err(parse_err(path, 0, "face count is not a multiple of 6"));
    }
    let missing = |a| parse_err(path, 0, format!("no face property `{a}`"));
    let class = p.class.ok_or_else(|| missing("class"))?;
    let depth = p.depth.ok_or_else(|| missing("depth"))?;
    let mut out = Vec::with_capacity(faces.len() / 6);
    for (i, group) in faces.chunks(6).enumerate() {
        let bad = |m: String| parse_err(path, 0, format!("box {i}: {m}"));
        let (c, d) = (class[6 * i], depth[6 * i]);
        if (1..6).any(|k| class[6 * i + k] != c || depth[6 * i + k] != d) {
            return Err(bad("faces disagree on class or depth".into()));
        }
        let corners = group
            .iter()
            .flatten()
            .map(|&v| &p.mesh.vertices[v as usize]);
        let b = box_of_corners(corners).ok_or_else(|| bad("not an axis-aligned box".into()))?;
        let b = IntervalBox::from_bounds(&b).map_err(|e| bad(e.to_string()))?;
        let s = class_from_code(c).ok_or_else(|| bad(format!("class {c}")))?;
        let d = u32::try_from(d).map_err(|_| bad(format!("depth {d}")))?;
        out.push((b, s, d));
    }
    Ok(out)
}

/// A parsed file: the mesh and the optional face properties `class` and `depth`.
struct Parsed {
    mesh: PolyMesh,
    class: Option<Vec<i64>>,
    depth: Option<Vec<i64>>,
}

/// A property of an element.
enum Prop {
    Scalar(String),
    List(String),
}

struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
}

fn parse(path: &Path, text: &str) -> Result<Parsed, VizError> {
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err(parse_err(path, 1, "not a PLY file"));
    }
    let mut elements: Vec<Element> = Vec::new();
    let mut line_no = 1;
    let mut ascii = false;
    loop {
        line_no += 1;
        let line = lines
            .next()
            .ok_or_else(|| parse_err(path, line_no, "no end_header"))?;
        let w: Vec<&str> = line.split_whitespace().collect();
        let bad = |m: &str| parse_err(path, line_no, m);
        match w.as_slice() {
            ["end_header"] => break,
            ["format", f, _] => {
                if *f != "ascii" {
                    return Err(bad("only ASCII PLY files are supported"));
                }
                ascii = true;
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => elements.push(Element {
                name: (*name).to_string(),
                count: count.parse().map_err(|_| bad("bad element count"))?,
                props: Vec::new(),
            }),
            ["property", "list", _, _, name] | ["property", _, name] => {
                let e = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element"))?;
                e.props.push(if w[1] == "list" {
                    Prop::List((*name).to_string())
                } else {
                    Prop::Scalar((*name).to_string())
                });
            }
            _ => return Err(bad("unexpected header line")),
        }
    }
    if !ascii {
        return Err(parse_err(path, line_no, "no format line"));
    }
    let mut t = Tokens::new(path, lines, line_no + 1);
    let mut mesh = PolyMesh::default();
    let (mut class, mut depth) = (None, None);
    for e in &elements {
        let cap = e.count.min(1 << 20);
        let mut scalars: Vec<Vec<f64>> = vec![Vec::with_capacity(cap); e.props.len()];
        for _ in 0..e.count {
            for (k, p) in e.props.iter().enumerate() {
                match p {
                    Prop::Scalar(_) => scalars[k].push(t.finite()?),
                    Prop::List(name) => {
                        let len: usize = t.num()?;
                        let mut f = Vec::with_capacity(len.min(256));
                        for _ in 0..len {
                            f.push(t.num::<u32>()?);
                        }
                        if e.name == "face" && (name == "vertex_indices" || name == "vertex_index")
                        {
                            mesh.faces.push(f);
                        }
                    }
                }
            }
        }
        let col = |want: &str| {
            e.props
                .iter()
                .position(|p| matches!(p, Prop::Scalar(n) if n == want))
        };
        if e.name == "vertex" {
            let (x, y, z) = match (col("x"), col("y"), col("z")) {
                (Some(x), Some(y), Some(z)) => (x, y, z),
                _ => return Err(parse_err(path, 0, "vertex element lacks x, y or z")),
            };
            mesh.vertices = (0..e.count)
                .map(|i| [scalars[x][i], scalars[y][i], scalars[z][i]])
                .collect();
        } else if e.name == "face" {
            let ints = |k: usize| scalars[k].iter().map(|&v| v as i64).collect::<Vec<_>>();
            class = col("class").map(ints);
            depth = col("depth").map(ints);
        }
    }
    if !t.at_end() {
        return Err(t.err("data after the last element"));
    }
    let nv = mesh.vertices.len();
    if mesh.faces.iter().flatten().any(|&v| v as usize >= nv) {
        return Err(parse_err(path, 0, "face index out of range"));
    }
    Ok(Parsed { mesh, class, depth })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fileio::hex_corners;

    #[test]
    fn quads_face_outward() {
        let c = hex_corners(&[(0.0, 1.0), (0.0, 2.0), (0.0, 3.0)]);
        for f in HEX_FACES {
            // Newell normal of the quad and vector from the centre to the face centre.
            let mut n = [0.0; 3];
            for k in 0..4 {
                let (p, q) = (c[f[k]], c[f[(k + 1) % 4]]);
                n[0] += (p[1] - q[1]) * (p[2] + q[2]);
                n[1] += (p[2] - q[2]) * (p[0] + q[0]);
                n[2] += (p[0] - q[0]) * (p[1] + q[1]);
            }
            let m: Vec<f64> = (0..3)
                .map(|k| f.iter().map(|&i| c[i][k]).sum::<f64>() / 4.0 - [0.5, 1.0, 1.5][k])
                .collect();
            assert!(n[0] * m[0] + n[1] * m[1] + n[2] * m[2] > 0.0, "{f:?}");
        }
    }
}
