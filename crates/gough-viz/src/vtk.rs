//! VTK legacy ASCII files: pavings, balls and points, with readers.
//!
//! Balls and points are `UNSTRUCTURED_GRID`s of triangles and vertex cells (meshio reads no
//! legacy `POLYDATA`); [`read_vtk_polydata`] reads those and the older `POLYDATA` files.
//!
//! Pavings are written as `DATASET UNSTRUCTURED_GRID`: each box is a hexahedron (cell type
//! 12) with its own 8 points, and `CELL_DATA` holds the int arrays `class` (see
//! [`class_code`]) and `depth`. Coordinates are written in the shortest
//! form that reads back to the same `f64`, so boxes survive a round trip exactly.

use crate::error::VizError;
use crate::fileio::{box_of_corners, hex_corners, parse_err, read_text, write_file, Tokens};
use crate::geom::{check_points, class_code, class_from_code, select, Ball, PolyMesh, Ticker};
use gough_core::{IntervalBox, Status};
use std::io::Write;
use std::path::Path;

/// VTK cell type of a hexahedron.
pub const VTK_HEXAHEDRON: u8 = 12;

/// Writes the boxes whose class is in `classes` as hexahedra; returns the number of cells.
///
/// `progress(done, total)` counts written boxes.
pub fn write_vtk(
    path: &Path,
    boxes: &[(IntervalBox, Status, u32)],
    classes: &[Status],
    progress: Option<&mut dyn FnMut(u64, u64)>,
) -> Result<u64, VizError> {
    let sel = select(boxes, classes)?;
    let n = sel.len();
    let mut tick = Ticker::new(progress, n as u64);
    let names: Vec<&str> = classes.iter().map(|s| s.name()).collect();
    write_file(path, |w| {
        writeln!(w, "# vtk DataFile Version 3.0")?;
        writeln!(w, "gough paving ({})", names.join(" "))?;
        writeln!(
            w,
            "ASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS {} double",
            8 * n
        )?;
        for (i, (b, _, _)) in sel.iter().enumerate() {
            for [x, y, z] in hex_corners(b) {
                writeln!(w, "{x:?} {y:?} {z:?}")?;
            }
            tick.tick(i as u64 + 1);
        }
        writeln!(w, "CELLS {n} {}", 9 * n)?;
        for i in 0..n {
            let p = 8 * i;
            writeln!(
                w,
                "8 {} {} {} {} {} {} {} {}",
                p,
                p + 1,
                p + 2,
                p + 3,
                p + 4,
                p + 5,
                p + 6,
                p + 7
            )?;
        }
        writeln!(w, "CELL_TYPES {n}")?;
        for _ in 0..n {
            writeln!(w, "{VTK_HEXAHEDRON}")?;
        }
        if n > 0 {
            writeln!(
                w,
                "CELL_DATA {n}\nSCALARS class int 1\nLOOKUP_TABLE default"
            )?;
            for (_, s, _) in &sel {
                writeln!(w, "{}", class_code(*s))?;
            }
            writeln!(w, "SCALARS depth int 1\nLOOKUP_TABLE default")?;
            for (_, _, d) in &sel {
                writeln!(w, "{d}")?;
            }
        }
        Ok(())
    })?;
    tick.finish();
    Ok(n as u64)
}

/// Reads a file written by [`write_vtk`] back to `(box, class, depth)`, in file order.
pub fn read_vtk(path: &Path) -> Result<Vec<(IntervalBox, Status, u32)>, VizError> {
    let text = read_text(path)?;
    let mut t = body(path, &text)?;
    t.expect("DATASET")?;
    t.expect("UNSTRUCTURED_GRID")?;
    let pts = read_points(&mut t)?;
    t.expect("CELLS")?;
    let n: usize = t.num()?;
    let size: usize = t.num()?;
    if size != 9 * n {
        return Err(t.err(format!("CELLS size {size} is not 9 × {n}")));
    }
    let mut cells = Vec::with_capacity(n.min(1 << 20));
    for _ in 0..n {
        let k: usize = t.num()?;
        if k != 8 {
            return Err(t.err(format!("a cell has {k} points, expected 8")));
        }
        let mut c = [0usize; 8];
        for p in &mut c {
            *p = t.num()?;
            if *p >= pts.len() {
                return Err(t.err(format!("point index {p} out of range")));
            }
        }
        cells.push(c);
    }
    t.expect("CELL_TYPES")?;
    if t.num::<usize>()? != n {
        return Err(t.err("CELL_TYPES count differs from CELLS"));
    }
    for _ in 0..n {
        let ty: u8 = t.num()?;
        if ty != VTK_HEXAHEDRON {
            return Err(t.err(format!("cell type {ty} is not a hexahedron")));
        }
    }
    let (mut class, mut depth) = (None, None);
    if !t.at_end() {
        t.expect("CELL_DATA")?;
        if t.num::<usize>()? != n {
            return Err(t.err("CELL_DATA count differs from CELLS"));
        }
        while !t.at_end() {
            t.expect("SCALARS")?;
            let name = t.next_tok()?;
            let _ty = t.next_tok()?;
            if t.peek() != Some("LOOKUP_TABLE") {
                let comps: usize = t.num()?;
                if comps != 1 {
                    return Err(t.err(format!("array `{name}` has {comps} components")));
                }
            }
            t.expect("LOOKUP_TABLE")?;
            t.next_tok()?;
            let mut v = Vec::with_capacity(n.min(1 << 20));
            for _ in 0..n {
                v.push(t.num::<i64>()?);
            }
            match name {
                "class" => class = Some(v),
                "depth" => depth = Some(v),
                _ => {}
            }
        }
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let missing = |a| parse_err(path, 0, format!("no cell array `{a}`"));
    let class = class.ok_or_else(|| missing("class"))?;
    let depth = depth.ok_or_else(|| missing("depth"))?;
    let mut out = Vec::with_capacity(n);
    for (i, c) in cells.iter().enumerate() {
        let bad = |m: String| parse_err(path, 0, format!("cell {i}: {m}"));
        let b = box_of_corners(c.iter().map(|&p| &pts[p]))
            .ok_or_else(|| bad("not an axis-aligned box".into()))?;
        let b = IntervalBox::from_bounds(&b).map_err(|e| bad(e.to_string()))?;
        let s = class_from_code(class[i]).ok_or_else(|| bad(format!("class {}", class[i])))?;
        let d = u32::try_from(depth[i]).map_err(|_| bad(format!("depth {}", depth[i])))?;
        out.push((b, s, d));
    }
    Ok(out)
}

/// VTK cell type of a vertex.
pub const VTK_VERTEX: u8 = 1;
/// VTK cell type of a triangle.
pub const VTK_TRIANGLE: u8 = 5;
/// VTK cell type of a polygon.
pub const VTK_POLYGON: u8 = 7;

/// Writes `ball` as a triangulated UV sphere (an `UNSTRUCTURED_GRID` of triangles, which
/// meshio reads, unlike `POLYDATA`), see [`Ball::mesh`].
pub fn write_vtk_ball(path: &Path, ball: &Ball, stacks: u32, slices: u32) -> Result<(), VizError> {
    let m = ball.mesh(stacks, slices)?;
    write_polydata(path, "gough ball", &m, VTK_TRIANGLE)
}

/// Writes points as an `UNSTRUCTURED_GRID` of vertex cells.
pub fn write_vtk_points(path: &Path, points: &[[f64; 3]]) -> Result<(), VizError> {
    check_points(points)?;
    let m = PolyMesh {
        vertices: points.to_vec(),
        faces: (0..points.len() as u32).map(|i| vec![i]).collect(),
    };
    write_polydata(path, "gough points", &m, VTK_VERTEX)
}

/// Reads a ball or points file written here (an `UNSTRUCTURED_GRID` of triangles or
/// vertices), or a `POLYDATA` with `POLYGONS` or `VERTICES` (as written before), into a mesh.
pub fn read_vtk_polydata(path: &Path) -> Result<PolyMesh, VizError> {
    let text = read_text(path)?;
    let mut t = body(path, &text)?;
    t.expect("DATASET")?;
    if t.peek() == Some("UNSTRUCTURED_GRID") {
        t.next_tok()?;
        let vertices = read_points(&mut t)?;
        t.expect("CELLS")?;
        let n: usize = t.num()?;
        let _size: usize = t.num()?;
        let mut faces = Vec::with_capacity(n.min(1 << 20));
        for _ in 0..n {
            let k: usize = t.num()?;
            let mut f = Vec::with_capacity(k.min(64));
            for _ in 0..k {
                let p: u32 = t.num()?;
                if p as usize >= vertices.len() {
                    return Err(t.err(format!("point index {p} out of range")));
                }
                f.push(p);
            }
            faces.push(f);
        }
        t.expect("CELL_TYPES")?;
        if t.num::<usize>()? != n {
            return Err(t.err("CELL_TYPES count differs from CELLS"));
        }
        for _ in 0..n {
            let ty: u8 = t.num()?;
            if ![VTK_VERTEX, VTK_TRIANGLE, VTK_POLYGON].contains(&ty) {
                return Err(t.err(format!("cell type {ty} is not a vertex or polygon")));
            }
        }
        return Ok(PolyMesh { vertices, faces });
    }
    t.expect("POLYDATA")?;
    let vertices = read_points(&mut t)?;
    let mut faces = Vec::new();
    while !t.at_end() {
        let kw = t.next_tok()?;
        if !["POLYGONS", "VERTICES", "LINES", "TRIANGLE_STRIPS"].contains(&kw) {
            return Err(t.err(format!("unsupported section `{kw}`")));
        }
        let n: usize = t.num()?;
        let _size: usize = t.num()?;
        for _ in 0..n {
            let k: usize = t.num()?;
            let mut f = Vec::with_capacity(k);
            for _ in 0..k {
                let p: u32 = t.num()?;
                if p as usize >= vertices.len() {
                    return Err(t.err(format!("point index {p} out of range")));
                }
                f.push(p);
            }
            faces.push(f);
        }
    }
    Ok(PolyMesh { vertices, faces })
}

/// Writes a mesh as an `UNSTRUCTURED_GRID` whose cells are its faces, of type `cell_type`
/// (triangles of three points become `VTK_TRIANGLE`, others `VTK_POLYGON`, for faces).
fn write_polydata(path: &Path, title: &str, m: &PolyMesh, cell_type: u8) -> Result<(), VizError> {
    write_file(path, |w| {
        writeln!(
            w,
            "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET UNSTRUCTURED_GRID"
        )?;
        writeln!(w, "POINTS {} double", m.vertices.len())?;
        for [x, y, z] in &m.vertices {
            writeln!(w, "{x:?} {y:?} {z:?}")?;
        }
        let size: usize = m.faces.iter().map(|f| f.len() + 1).sum();
        writeln!(w, "CELLS {} {size}", m.faces.len())?;
        for f in &m.faces {
            write!(w, "{}", f.len())?;
            for i in f {
                write!(w, " {i}")?;
            }
            writeln!(w)?;
        }
        writeln!(w, "CELL_TYPES {}", m.faces.len())?;
        for f in &m.faces {
            let ty = match (cell_type, f.len()) {
                (VTK_VERTEX, _) => VTK_VERTEX,
                (_, 3) => VTK_TRIANGLE,
                _ => VTK_POLYGON,
            };
            writeln!(w, "{ty}")?;
        }
        Ok(())
    })
}

/// Checks the three header lines and returns the tokens after them.
fn body<'a>(path: &'a Path, text: &'a str) -> Result<Tokens<'a>, VizError> {
    let mut lines = text.lines();
    let l1 = lines.next().unwrap_or("");
    if !l1.starts_with("# vtk DataFile Version") {
        return Err(parse_err(path, 1, "not a VTK legacy file"));
    }
    lines.next();
    if !lines
        .next()
        .unwrap_or("")
        .trim()
        .eq_ignore_ascii_case("ASCII")
    {
        return Err(parse_err(path, 3, "only ASCII VTK files are supported"));
    }
    Ok(Tokens::new(path, lines, 4))
}

/// Reads `POINTS n type` and its `3n` finite coordinates.
fn read_points(t: &mut Tokens) -> Result<Vec<[f64; 3]>, VizError> {
    t.expect("POINTS")?;
    let n: usize = t.num()?;
    let ty = t.next_tok()?;
    if ty != "double" && ty != "float" {
        return Err(t.err(format!("unsupported point type `{ty}`")));
    }
    let mut pts = Vec::with_capacity(n.min(1 << 20));
    for _ in 0..n {
        pts.push([t.finite()?, t.finite()?, t.finite()?]);
    }
    Ok(pts)
}
