//! VTK XML files: pavings as `UnstructuredGrid` (`.vtu`), balls and points as `PolyData`
//! (`.vtp`), a ParaView collection (`.pvd`) tying them together, with readers.
//!
//! Arrays are binary, in one `AppendedData` section (raw bytes, little-endian, `UInt64`
//! headers), each compressed with zlib (`vtkZLibDataCompressor`, blocks of 1 MiB). A box is a
//! hexahedron (cell type 12) with its own 8 points, in `Float64`, so bounds survive a round
//! trip exactly; the cell data are the `Int32` arrays `class` (see [`class_code`]) and `depth`.
//! Field data ([`Field`]): numbers as one-tuple `Float64` arrays, text as `UInt8` arrays of
//! its UTF-8 bytes (VTK's `String` arrays are not read by every reader), repeated in an XML
//! comment for a human reader.

use crate::error::VizError;
use crate::fileio::{box_of_corners, hex_corners, parse_err, write_file};
use crate::geom::{check_points, class_code, class_from_code, select, Ball, PolyMesh, Ticker};
use crate::vtk::VTK_HEXAHEDRON;
use flate2::write::ZlibEncoder;
use flate2::Compression;
use gough_core::{IntervalBox, Status};
use std::io::{Read, Write};
use std::path::Path;

/// Uncompressed size of one zlib block.
const BLOCK: usize = 1 << 20;

/// A field-data value (a whole-dataset attribute such as the robot's name or eps).
#[derive(Clone, Debug, PartialEq)]
pub enum Field {
    /// Text, written as the `UInt8` array of its UTF-8 bytes.
    Text(String),
    /// A number, written as a one-tuple `Float64` array.
    Number(f64),
}

/// Named field data of a file.
pub type Fields = Vec<(String, Field)>;

/// Element type of a data array.
#[derive(Clone, Copy)]
enum Ty {
    F64,
    I64,
    I32,
    U8,
}

impl Ty {
    fn name(self) -> &'static str {
        match self {
            Ty::F64 => "Float64",
            Ty::I64 => "Int64",
            Ty::I32 => "Int32",
            Ty::U8 => "UInt8",
        }
    }
}

/// The appended arrays of a file being written.
struct Appended {
    xml: String,
    blob: Vec<u8>,
}

impl Appended {
    fn new() -> Self {
        Self {
            xml: String::new(),
            blob: Vec::new(),
        }
    }

    /// Adds a `DataArray` tag for `bytes` (already little-endian) and its compressed blocks.
    fn array(&mut self, name: &str, ty: Ty, comps: usize, bytes: &[u8]) -> std::io::Result<()> {
        let comps = if comps > 1 {
            format!(r#" NumberOfComponents="{comps}""#)
        } else {
            String::new()
        };
        self.xml.push_str(&format!(
            "<DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"appended\" offset=\"{}\"/>\n",
            ty.name(),
            self.blob.len()
        ));
        // An empty array has no blocks (as VTK writes it).
        let chunks: Vec<&[u8]> = bytes.chunks(BLOCK).collect();
        let mut packed = Vec::with_capacity(chunks.len());
        for c in &chunks {
            let mut e = ZlibEncoder::new(Vec::new(), Compression::default());
            e.write_all(c)?;
            packed.push(e.finish()?);
        }
        // VTK's header: blocks, the block size, the size of a partial last block (0: none).
        let mut header = vec![
            chunks.len() as u64,
            BLOCK as u64,
            (bytes.len() % BLOCK) as u64,
        ];
        header.extend(packed.iter().map(|p| p.len() as u64));
        for h in header {
            self.blob.extend_from_slice(&h.to_le_bytes());
        }
        for p in packed {
            self.blob.extend_from_slice(&p);
        }
        Ok(())
    }

    /// Takes the tags written since the last call.
    fn take_xml(&mut self) -> String {
        std::mem::take(&mut self.xml)
    }
}

fn le_f64(v: impl IntoIterator<Item = f64>) -> Vec<u8> {
    v.into_iter().flat_map(f64::to_le_bytes).collect()
}

fn le_i64(v: impl IntoIterator<Item = i64>) -> Vec<u8> {
    v.into_iter().flat_map(i64::to_le_bytes).collect()
}

fn le_i32(v: impl IntoIterator<Item = i32>) -> Vec<u8> {
    v.into_iter().flat_map(i32::to_le_bytes).collect()
}

/// Escapes text for an XML attribute or element.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The `FieldData` element and a comment restating it.
fn field_xml(fields: &[(String, Field)]) -> Result<(String, String), VizError> {
    if fields.is_empty() {
        return Ok((String::new(), String::new()));
    }
    let mut xml = String::from("<FieldData>\n");
    let mut comment = String::new();
    for (name, f) in fields {
        match f {
            Field::Text(t) => {
                let bytes: Vec<String> = t.bytes().map(|b| b.to_string()).collect();
                xml.push_str(&format!(
                    "<DataArray type=\"UInt8\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"ascii\">{}</DataArray>\n",
                    esc(name),
                    bytes.len(),
                    bytes.join(" ")
                ));
                comment.push_str(&format!("{name}: {t}\n"));
            }
            Field::Number(x) => {
                if !x.is_finite() {
                    return Err(VizError::Input(format!("field {name} is not finite: {x}")));
                }
                xml.push_str(&format!(
                    "<DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{x:?}</DataArray>\n",
                    esc(name)
                ));
                comment.push_str(&format!("{name}: {x:?}\n"));
            }
        }
    }
    xml.push_str("</FieldData>\n");
    // `--` may not appear in an XML comment.
    let comment = format!("<!--\n{}-->\n", comment.replace("--", "- -"));
    Ok((xml, comment))
}

/// Writes the file: XML header, the body, then the appended data.
fn write_xml(
    path: &Path,
    kind: &str,
    comment: &str,
    body: &str,
    blob: &[u8],
) -> Result<(), VizError> {
    write_file(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        w.write_all(comment.as_bytes())?;
        writeln!(
            w,
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">"
        )?;
        writeln!(w, "<{kind}>")?;
        w.write_all(body.as_bytes())?;
        writeln!(w, "</{kind}>")?;
        write!(w, "<AppendedData encoding=\"raw\">\n_")?;
        w.write_all(blob)?;
        writeln!(w, "\n</AppendedData>\n</VTKFile>")?;
        Ok(())
    })
}

/// Writes the boxes whose class is in `classes` as hexahedra of a `.vtu` file with the field
/// data `fields`; returns the number of cells.
///
/// `progress(done, total)` counts written boxes.
pub fn write_vtu(
    path: &Path,
    boxes: &[(IntervalBox, Status, u32)],
    classes: &[Status],
    fields: &[(String, Field)],
    progress: Option<&mut dyn FnMut(u64, u64)>,
) -> Result<u64, VizError> {
    let sel = select(boxes, classes)?;
    let n = sel.len();
    let mut tick = Ticker::new(progress, n as u64);
    let (fxml, mut comment) = field_xml(fields)?;
    let names: Vec<&str> = classes.iter().map(|s| s.name()).collect();
    comment = format!(
        "<!-- gough paving ({}); class: 0 inner, 1 outer, 2 boundary, 3 pending -->\n{comment}",
        names.join(" ")
    );
    let wr = |e: std::io::Error| VizError::write(path, e);
    let mut a = Appended::new();
    let mut pts = Vec::with_capacity(24 * n);
    for (i, (b, _, _)) in sel.iter().enumerate() {
        for c in hex_corners(b) {
            pts.extend(c);
        }
        tick.tick(i as u64 + 1);
    }
    a.array("Points", Ty::F64, 3, &le_f64(pts)).map_err(wr)?;
    let points = a.take_xml();
    a.array("connectivity", Ty::I64, 1, &le_i64(0..8 * n as i64))
        .map_err(wr)?;
    a.array(
        "offsets",
        Ty::I64,
        1,
        &le_i64((1..=n as i64).map(|k| 8 * k)),
    )
    .map_err(wr)?;
    a.array("types", Ty::U8, 1, &vec![VTK_HEXAHEDRON; n])
        .map_err(wr)?;
    let cells = a.take_xml();
    a.array(
        "class",
        Ty::I32,
        1,
        &le_i32(sel.iter().map(|e| i32::from(class_code(e.1)))),
    )
    .map_err(wr)?;
    a.array("depth", Ty::I32, 1, &le_i32(sel.iter().map(|e| e.2 as i32)))
        .map_err(wr)?;
    let cell_data = a.take_xml();
    let body = format!(
        "{fxml}<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{n}\">\n<Points>\n{points}</Points>\n<Cells>\n{cells}</Cells>\n<CellData Scalars=\"class\">\n{cell_data}</CellData>\n</Piece>\n",
        8 * n
    );
    write_xml(path, "UnstructuredGrid", &comment, &body, &a.blob)?;
    tick.finish();
    Ok(n as u64)
}

/// Writes a mesh as a `.vtp` `PolyData`: its faces as `Polys`, or as `Verts` if `verts`.
fn write_vtp(
    path: &Path,
    m: &PolyMesh,
    verts: bool,
    fields: &[(String, Field)],
) -> Result<(), VizError> {
    let (fxml, comment) = field_xml(fields)?;
    let wr = |e: std::io::Error| VizError::write(path, e);
    let mut a = Appended::new();
    a.array(
        "Points",
        Ty::F64,
        3,
        &le_f64(m.vertices.iter().flatten().copied()),
    )
    .map_err(wr)?;
    let points = a.take_xml();
    a.array(
        "connectivity",
        Ty::I64,
        1,
        &le_i64(m.faces.iter().flatten().map(|&i| i64::from(i))),
    )
    .map_err(wr)?;
    let mut end = 0i64;
    let offsets: Vec<i64> = m
        .faces
        .iter()
        .map(|f| {
            end += f.len() as i64;
            end
        })
        .collect();
    a.array("offsets", Ty::I64, 1, &le_i64(offsets))
        .map_err(wr)?;
    let cells = a.take_xml();
    let (tag, count) = if verts {
        ("Verts", "NumberOfVerts")
    } else {
        ("Polys", "NumberOfPolys")
    };
    let body = format!(
        "{fxml}<Piece NumberOfPoints=\"{}\" {count}=\"{}\">\n<Points>\n{points}</Points>\n<{tag}>\n{cells}</{tag}>\n</Piece>\n",
        m.vertices.len(),
        m.faces.len()
    );
    write_xml(path, "PolyData", &comment, &body, &a.blob)
}

/// Writes `ball` as a triangulated UV sphere (`Polys`), see [`Ball::mesh`].
pub fn write_vtp_ball(
    path: &Path,
    ball: &Ball,
    stacks: u32,
    slices: u32,
    fields: &[(String, Field)],
) -> Result<(), VizError> {
    let m = ball.mesh(stacks, slices)?;
    write_vtp(path, &m, false, fields)
}

/// Writes points as a `PolyData` of vertices (`Verts`).
pub fn write_vtp_points(
    path: &Path,
    points: &[[f64; 3]],
    fields: &[(String, Field)],
) -> Result<(), VizError> {
    check_points(points)?;
    let m = PolyMesh {
        vertices: points.to_vec(),
        faces: (0..points.len() as u32).map(|i| vec![i]).collect(),
    };
    write_vtp(path, &m, true, fields)
}

/// One dataset of a [`write_pvd`] collection.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PvdEntry {
    /// Its name in ParaView's pipeline (`name` attribute).
    pub name: String,
    /// The file, relative to the `.pvd`.
    pub file: String,
}

/// Writes a ParaView Data collection (`.pvd`): each entry one part at time step 0.
pub fn write_pvd(path: &Path, entries: &[PvdEntry]) -> Result<(), VizError> {
    write_file(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>"
        )?;
        for (k, e) in entries.iter().enumerate() {
            writeln!(
                w,
                "<DataSet timestep=\"0\" group=\"\" part=\"{k}\" name=\"{}\" file=\"{}\"/>",
                esc(&e.name),
                esc(&e.file)
            )?;
        }
        writeln!(w, "</Collection>\n</VTKFile>")?;
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Readers (of what is written here).

/// A parsed file: the XML text before the appended data, and the appended bytes.
struct Parsed<'a> {
    path: &'a Path,
    xml: String,
    blob: Vec<u8>,
}

/// The value of attribute `name` in tag text `tag`.
fn attr<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')?;
    Some(&tag[i..i + j])
}

fn unesc(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

impl<'a> Parsed<'a> {
    fn read(path: &'a Path, kind: &str) -> Result<Self, VizError> {
        let raw = std::fs::read(path).map_err(|e| VizError::read(path, e))?;
        let key = b"<AppendedData encoding=\"raw\">";
        let start = raw
            .windows(key.len())
            .position(|w| w == key)
            .ok_or_else(|| parse_err(path, 0, "no raw AppendedData section"))?;
        let xml = String::from_utf8(raw[..start].to_vec())
            .map_err(|_| parse_err(path, 0, "the XML part is not UTF-8"))?;
        if !xml.contains(&format!("<VTKFile type=\"{kind}\""))
            || !xml.contains("header_type=\"UInt64\"")
            || !xml.contains("compressor=\"vtkZLibDataCompressor\"")
            || !xml.contains("byte_order=\"LittleEndian\"")
        {
            return Err(parse_err(
                path,
                1,
                format!("not a little-endian zlib-compressed VTK XML {kind} file"),
            ));
        }
        let rest = &raw[start + key.len()..];
        let u = rest
            .iter()
            .position(|&b| b == b'_')
            .ok_or_else(|| parse_err(path, 0, "AppendedData does not start with `_`"))?;
        Ok(Self {
            path,
            xml,
            blob: rest[u + 1..].to_vec(),
        })
    }

    fn err(&self, m: impl Into<String>) -> VizError {
        parse_err(self.path, 0, m)
    }

    /// The tag text of the appended `DataArray` named `name` (the first one).
    fn tag(&self, name: &str) -> Result<&str, VizError> {
        let key = format!(" Name=\"{name}\"");
        self.xml
            .match_indices("<DataArray ")
            .map(|(i, _)| &self.xml[i..i + self.xml[i..].find('>').unwrap_or(0)])
            .find(|t| t.contains(&key))
            .ok_or_else(|| self.err(format!("no array `{name}`")))
    }

    /// The decompressed bytes of array `name`, checked to be of type `ty`.
    fn bytes(&self, name: &str, ty: Ty) -> Result<Vec<u8>, VizError> {
        let tag = self.tag(name)?;
        if attr(tag, "type") != Some(ty.name()) {
            return Err(self.err(format!("array `{name}` is not {}", ty.name())));
        }
        let off: usize = attr(tag, "offset")
            .and_then(|o| o.parse().ok())
            .ok_or_else(|| self.err(format!("array `{name}` has no offset")))?;
        let u64_at = |k: usize| -> Result<u64, VizError> {
            let b = self
                .blob
                .get(k..k + 8)
                .ok_or_else(|| self.err(format!("array `{name}` is cut short")))?;
            Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
        };
        let nb = u64_at(off)? as usize;
        if nb > self.blob.len() {
            return Err(self.err(format!("array `{name}`: bad block count {nb}")));
        }
        let mut pos = off + 8 * (3 + nb);
        let mut out = Vec::new();
        for k in 0..nb {
            let len = u64_at(off + 8 * (3 + k))? as usize;
            let block = self
                .blob
                .get(pos..pos.saturating_add(len))
                .ok_or_else(|| self.err(format!("array `{name}` is cut short")))?;
            flate2::read::ZlibDecoder::new(block)
                .read_to_end(&mut out)
                .map_err(|e| self.err(format!("array `{name}`: {e}")))?;
            pos += len;
        }
        Ok(out)
    }

    fn f64s(&self, name: &str) -> Result<Vec<f64>, VizError> {
        let b = self.bytes(name, Ty::F64)?;
        Ok(b.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    fn i64s(&self, name: &str) -> Result<Vec<i64>, VizError> {
        let b = self.bytes(name, Ty::I64)?;
        Ok(b.chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    fn i32s(&self, name: &str) -> Result<Vec<i32>, VizError> {
        let b = self.bytes(name, Ty::I32)?;
        Ok(b.chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }

    fn points(&self) -> Result<Vec<[f64; 3]>, VizError> {
        let p = self.f64s("Points")?;
        if p.len() % 3 != 0 || !p.iter().all(|x| x.is_finite()) {
            return Err(self.err("points are not finite triples"));
        }
        Ok(p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Cells as point-index lists, from `connectivity` and `offsets`.
    fn cells(&self, npts: usize) -> Result<Vec<Vec<usize>>, VizError> {
        let conn = self.i64s("connectivity")?;
        let offs = self.i64s("offsets")?;
        let mut out = Vec::with_capacity(offs.len());
        let mut start = 0usize;
        for o in offs {
            let end = usize::try_from(o).map_err(|_| self.err("negative offset"))?;
            if end < start || end > conn.len() {
                return Err(self.err(format!("offset {end} out of range")));
            }
            let c: Vec<usize> = conn[start..end]
                .iter()
                .map(|&p| usize::try_from(p).ok().filter(|&p| p < npts))
                .collect::<Option<_>>()
                .ok_or_else(|| self.err("point index out of range"))?;
            out.push(c);
            start = end;
        }
        Ok(out)
    }

    /// The field data.
    fn fields(&self) -> Result<Fields, VizError> {
        let Some(i) = self.xml.find("<FieldData>") else {
            return Ok(Vec::new());
        };
        let j = self.xml[i..]
            .find("</FieldData>")
            .ok_or_else(|| self.err("FieldData is not closed"))?;
        let mut out = Vec::new();
        for part in self.xml[i..i + j].split("<DataArray ").skip(1) {
            let (tag, rest) = part
                .split_once('>')
                .ok_or_else(|| self.err("bad field array"))?;
            let tag = &format!(" {tag}");
            let text = rest.split("</DataArray>").next().unwrap_or("");
            let name = unesc(attr(tag, "Name").ok_or_else(|| self.err("unnamed field"))?);
            let f = match attr(tag, "type") {
                Some("UInt8") => {
                    let b: Vec<u8> = text
                        .split_whitespace()
                        .map(|t| t.parse().map_err(|_| self.err(format!("field {name}"))))
                        .collect::<Result<_, _>>()?;
                    Field::Text(
                        String::from_utf8(b)
                            .map_err(|_| self.err(format!("field {name} is not UTF-8")))?,
                    )
                }
                Some("Float64") => Field::Number(
                    text.trim()
                        .parse()
                        .map_err(|_| self.err(format!("field {name}")))?,
                ),
                t => return Err(self.err(format!("field {name} of type {t:?}"))),
            };
            out.push((name, f));
        }
        Ok(out)
    }
}

/// Reads a file written by [`write_vtu`] back to `(box, class, depth)` in file order, and its
/// field data.
#[allow(clippy::type_complexity)]
pub fn read_vtu(path: &Path) -> Result<(Vec<(IntervalBox, Status, u32)>, Fields), VizError> {
    let p = Parsed::read(path, "UnstructuredGrid")?;
    let pts = p.points()?;
    let cells = p.cells(pts.len())?;
    let types = p.bytes("types", Ty::U8)?;
    let class = p.i32s("class")?;
    let depth = p.i32s("depth")?;
    let n = cells.len();
    if types.len() != n || class.len() != n || depth.len() != n {
        return Err(p.err("array lengths differ from the number of cells"));
    }
    let mut out = Vec::with_capacity(n);
    for (i, c) in cells.iter().enumerate() {
        let bad = |m: String| p.err(format!("cell {i}: {m}"));
        if types[i] != VTK_HEXAHEDRON || c.len() != 8 {
            return Err(bad("not a hexahedron".into()));
        }
        let b = box_of_corners(c.iter().map(|&k| &pts[k]))
            .ok_or_else(|| bad("not an axis-aligned box".into()))?;
        let b = IntervalBox::from_bounds(&b).map_err(|e| bad(e.to_string()))?;
        let s = class_from_code(i64::from(class[i]))
            .ok_or_else(|| bad(format!("class {}", class[i])))?;
        let d = u32::try_from(depth[i]).map_err(|_| bad(format!("depth {}", depth[i])))?;
        out.push((b, s, d));
    }
    Ok((out, p.fields()?))
}

/// Reads a `.vtp` written here (`Polys` or `Verts`) into a mesh, with its field data.
pub fn read_vtp(path: &Path) -> Result<(PolyMesh, Fields), VizError> {
    let p = Parsed::read(path, "PolyData")?;
    let vertices = p.points()?;
    let faces = p
        .cells(vertices.len())?
        .into_iter()
        .map(|c| c.into_iter().map(|k| k as u32).collect())
        .collect();
    Ok((PolyMesh { vertices, faces }, p.fields()?))
}

/// Reads a `.pvd` written by [`write_pvd`].
pub fn read_pvd(path: &Path) -> Result<Vec<PvdEntry>, VizError> {
    let text = crate::fileio::read_text(path)?;
    if !text.contains("<VTKFile type=\"Collection\"") {
        return Err(parse_err(path, 1, "not a VTK Collection file"));
    }
    text.match_indices("<DataSet ")
        .map(|(i, _)| {
            let tag = &text[i..i + text[i..].find('>').unwrap_or(0)];
            match (attr(tag, "name"), attr(tag, "file")) {
                (Some(n), Some(f)) => Ok(PvdEntry {
                    name: unesc(n),
                    file: unesc(f),
                }),
                _ => Err(parse_err(path, 0, "a DataSet without name or file")),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(b: [(f64, f64); 3]) -> IntervalBox {
        IntervalBox::from_bounds(&b).unwrap()
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("gough-vtu-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join(name)
    }

    #[test]
    fn vtu_round_trip_is_exact_with_fields() {
        let boxes = vec![
            (
                bx([(0.1, 0.3), (-1.0, 2.0), (1e-300, 3.0)]),
                Status::Inner,
                0,
            ),
            (
                bx([(1.0 / 3.0, 0.5), (0.0, 0.0), (5.0, 7.5)]),
                Status::Boundary,
                7,
            ),
            (bx([(9.0, 10.0), (1.0, 2.0), (3.0, 4.0)]), Status::Outer, 2),
            (
                bx([(-9.0, -8.0), (1.0, 2.0), (3.0, 4.0)]),
                Status::Pending,
                31,
            ),
        ];
        let fields = vec![
            (
                "robot".to_string(),
                Field::Text("table4 <é> & \"q\" --".into()),
            ),
            ("eps".to_string(), Field::Number(0.1)),
        ];
        let p = tmp("a.vtu");
        let n = write_vtu(
            &p,
            &boxes,
            &[Status::Inner, Status::Boundary, Status::Pending],
            &fields,
            None,
        )
        .unwrap();
        assert_eq!(n, 3);
        let (back, f) = read_vtu(&p).unwrap();
        let want: Vec<_> = boxes
            .iter()
            .filter(|b| b.1 != Status::Outer)
            .cloned()
            .collect();
        assert_eq!(back, want);
        assert_eq!(f, fields);
        // Empty sets are valid files too.
        write_vtu(&p, &boxes, &[], &[], None).unwrap();
        assert_eq!(read_vtu(&p).unwrap(), (vec![], vec![]));
    }

    #[test]
    fn vtu_blocks_of_a_large_paving() {
        // More than one 1 MiB block of points.
        let boxes: Vec<_> = (0..6000)
            .map(|i| {
                let x = f64::from(i);
                (
                    bx([(x, x + 0.5), (0.0, 1.0), (2.0, 3.0)]),
                    Status::Boundary,
                    i as u32,
                )
            })
            .collect();
        let p = tmp("big.vtu");
        write_vtu(&p, &boxes, &[Status::Boundary], &[], None).unwrap();
        assert_eq!(read_vtu(&p).unwrap().0, boxes);
    }

    #[test]
    fn vtp_ball_points_and_pvd() {
        let ball = Ball {
            center: [1.0, 2.0, 3.0],
            radius: 4.0,
        };
        let p = tmp("b.vtp");
        write_vtp_ball(&p, &ball, 6, 8, &[]).unwrap();
        let (m, _) = read_vtp(&p).unwrap();
        assert_eq!(m, ball.mesh(6, 8).unwrap());
        assert!(m.faces.iter().all(|f| f.len() == 3));
        let q = tmp("p.vtp");
        let pts = [[1.0, 2.0, 3.0], [0.1, 0.2, 0.3]];
        write_vtp_points(&q, &pts, &[("n".into(), Field::Number(2.0))]).unwrap();
        let (m, f) = read_vtp(&q).unwrap();
        assert_eq!(m.vertices, pts.to_vec());
        assert_eq!(m.faces, vec![vec![0], vec![1]]);
        assert_eq!(f, vec![("n".to_string(), Field::Number(2.0))]);
        let c = tmp("all.pvd");
        let e = vec![
            PvdEntry {
                name: "ball".into(),
                file: "b.vtp".into(),
            },
            PvdEntry {
                name: "points".into(),
                file: "p.vtp".into(),
            },
        ];
        write_pvd(&c, &e).unwrap();
        assert_eq!(read_pvd(&c).unwrap(), e);
        assert!(write_vtp_points(&q, &[[f64::NAN, 0.0, 0.0]], &[]).is_err());
    }
}
