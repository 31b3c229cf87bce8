//! Compact, exact encoding of the report's boxes (`gough-boxes/1`).
//!
//! The page embeds the data JSON without its box lists (`workspace.boundary`,
//! `workspace.inner`, `singularity.boundary`) and the boxes once, in
//! `<script id="gough-boxes" type="application/octet-stream">`: base64 of a
//! zlib stream of
//!
//! ```text
//! "GBX1"                        magic
//! u32 n[3]                      distinct bounds per axis
//! f64 values                    the sorted distinct bounds of x, then y, then z
//! u32 count[3]                  boxes of workspace.boundary, workspace.inner, singularity.boundary
//! per set, per axis k (x, y, z):
//!   u32 lo[count]               index of the lower bound, as a difference from the previous box's
//!                               (wrapping; the first from 0)
//!   u32 hi[count]               index of the upper bound minus that of the lower
//! ```
//!
//! all little-endian. Bounds of a paving are few distinct values (bisection
//! points), so the indices are small and compress well, and the `f64` values
//! are kept bit for bit: the viewer rebuilds the full JSON for download, and
//! [`read_html`] the [`ReportData`].

use crate::error::{invalid, ReportError};
use crate::schema::{Bounds, ReportData};
use flate2::read::ZlibDecoder;
use flate2::write::ZlibEncoder;
use flate2::Compression;
use std::io::{Read, Write};

/// Element id of the packed boxes.
pub const BOXES_ID: &str = "gough-boxes";
const MAGIC: &[u8; 4] = b"GBX1";

/// The three box lists of `data`, in the packed order.
fn sets_mut(data: &mut ReportData) -> [Option<&mut Vec<Bounds>>; 3] {
    let (wb, wi) = match data.workspace.as_mut() {
        Some(w) => (Some(&mut w.boundary), Some(&mut w.inner)),
        None => (None, None),
    };
    [wb, wi, data.singularity.as_mut().map(|s| &mut s.boundary)]
}

/// Moves the box lists out of `data` (left empty) into the packed bytes (zlib).
pub(crate) fn take_and_pack(data: &mut ReportData) -> Vec<u8> {
    let sets: Vec<Vec<Bounds>> = sets_mut(data)
        .into_iter()
        .map(|s| s.map(std::mem::take).unwrap_or_default())
        .collect();
    let mut tables: [Vec<f64>; 3] = Default::default();
    for (k, t) in tables.iter_mut().enumerate() {
        t.extend(sets.iter().flatten().flat_map(|b| [b[2 * k], b[2 * k + 1]]));
        // -0.0 and 0.0 are kept apart (bit for bit).
        t.sort_by(f64::total_cmp);
        t.dedup_by(|a, b| a.to_bits() == b.to_bits());
    }
    let index = |k: usize, v: f64| -> u32 {
        tables[k]
            .binary_search_by(|x| x.total_cmp(&v))
            .expect("a bound of the table") as u32
    };
    let mut raw = Vec::new();
    raw.extend_from_slice(MAGIC);
    for t in &tables {
        raw.extend_from_slice(&(t.len() as u32).to_le_bytes());
    }
    for t in &tables {
        for v in t {
            raw.extend_from_slice(&v.to_le_bytes());
        }
    }
    for s in &sets {
        raw.extend_from_slice(&(s.len() as u32).to_le_bytes());
    }
    for s in &sets {
        for k in 0..3 {
            let lo: Vec<u32> = s.iter().map(|b| index(k, b[2 * k])).collect();
            let mut prev = 0u32;
            for &i in &lo {
                raw.extend_from_slice(&i.wrapping_sub(prev).to_le_bytes());
                prev = i;
            }
            for (b, &i) in s.iter().zip(&lo) {
                raw.extend_from_slice(&(index(k, b[2 * k + 1]) - i).to_le_bytes());
            }
        }
    }
    let mut e = ZlibEncoder::new(Vec::new(), Compression::best());
    e.write_all(&raw).expect("writing to memory");
    e.finish().expect("writing to memory")
}

/// Decodes [`take_and_pack`]'s bytes into the three box lists.
pub(crate) fn unpack(bytes: &[u8]) -> Result<[Vec<Bounds>; 3], String> {
    let mut raw = Vec::new();
    ZlibDecoder::new(bytes)
        .read_to_end(&mut raw)
        .map_err(|e| format!("not a zlib stream: {e}"))?;
    let mut pos = 0usize;
    let mut take = |n: usize| -> Result<&[u8], String> {
        let s = raw
            .get(pos..pos.checked_add(n).ok_or("too long")?)
            .ok_or("cut short")?;
        pos += n;
        Ok(s)
    };
    if take(4)? != MAGIC {
        return Err("no GBX1 magic".into());
    }
    let u32s = |b: &[u8]| -> Vec<u32> {
        b.chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect()
    };
    let n = u32s(take(12)?);
    let mut tables: [Vec<f64>; 3] = Default::default();
    for (k, t) in tables.iter_mut().enumerate() {
        *t = take(8 * n[k] as usize)?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
    }
    let counts = u32s(take(12)?);
    let mut out: [Vec<Bounds>; 3] = Default::default();
    for (s, &c) in out.iter_mut().zip(&counts) {
        let c = c as usize;
        *s = vec![[0.0; 6]; c];
        for (k, t) in tables.iter().enumerate() {
            let lo = u32s(take(4 * c)?);
            let hi = u32s(take(4 * c)?);
            let mut i = 0u32;
            for (j, b) in s.iter_mut().enumerate() {
                i = i.wrapping_add(lo[j]);
                let h = i.checked_add(hi[j]).ok_or("index overflow")?;
                let (l, h) = (t.get(i as usize), t.get(h as usize));
                match (l, h) {
                    (Some(&l), Some(&h)) => (b[2 * k], b[2 * k + 1]) = (l, h),
                    _ => return Err(format!("box {j}: index out of range")),
                }
            }
        }
    }
    Ok(out)
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding.
pub(crate) fn base64(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let v = u32::from(c[0]) << 16
            | u32::from(*c.get(1).unwrap_or(&0)) << 8
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(B64[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Decodes standard base64 (whitespace ignored).
pub(crate) fn unbase64(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for ch in text.bytes().filter(|b| !b.is_ascii_whitespace()) {
        if ch == b'=' {
            break;
        }
        let v = B64
            .iter()
            .position(|&b| b == ch)
            .ok_or_else(|| format!("not base64: {:?}", ch as char))? as u32;
        acc = acc << 6 | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

/// The text of `<script id="{id}" ...>TEXT</script>` in `html`.
fn script<'h>(html: &'h str, id: &str) -> Option<&'h str> {
    let open = format!("<script id=\"{id}\"");
    let i = html.find(&open)?;
    let start = i + html[i..].find('>')? + 1;
    let end = start + html[start..].find("</script>")?;
    Some(&html[start..end])
}

/// Reads the data of a report page written by [`crate::render_html`]: the embedded JSON with
/// its boxes decoded from the packed element (bit for bit as given to the renderer).
///
/// # Errors
/// [`ReportError::Invalid`] if the page has no data or its boxes do not decode, and the
/// errors of [`ReportData::from_json_str`].
pub fn read_html(html: &str) -> Result<ReportData, ReportError> {
    let json = script(html, "gough-data")
        .ok_or_else(|| invalid("gough-data", "the page has no embedded data"))?;
    // The JSON was escaped for the script element (`<` as `\u003c`): JSON reads it back.
    let mut data = ReportData::from_json_str(json)?;
    if let Some(text) = script(html, BOXES_ID) {
        let bytes = unbase64(text).map_err(|e| invalid(BOXES_ID, e))?;
        let sets = unpack(&bytes).map_err(|e| invalid(BOXES_ID, e))?;
        for (slot, boxes) in sets_mut(&mut data).into_iter().zip(sets) {
            match slot {
                Some(s) => *s = boxes,
                None if boxes.is_empty() => {}
                None => return Err(invalid(BOXES_ID, "boxes of a missing section")),
            }
        }
    }
    Ok(data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip() {
        for n in 0..10 {
            let b: Vec<u8> = (0..n).map(|i| (i * 37 + 250) as u8).collect();
            assert_eq!(unbase64(&base64(&b)).unwrap(), b);
        }
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert!(unbase64("TW!u").is_err());
    }

    #[test]
    fn boxes_round_trip_bit_for_bit() {
        let mut d = ReportData {
            workspace: Some(crate::schema::Paving {
                boundary: vec![
                    [0.1, 0.30000000000000004, -0.0, 0.0, 1e-300, 2.0],
                    [-5.0, 7.0, 0.0, 0.0, 2.0, 2.0],
                ],
                inner: vec![[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]],
                eps: 1.0,
                method: "contract".into(),
                counts: crate::schema::Counts {
                    inner: 1,
                    outer: 0,
                    boundary: 2,
                    pending: 0,
                },
                volume: crate::schema::Volume {
                    inner: 1.0,
                    inner_plus_boundary: 2.0,
                },
                elapsed_s: 0.0,
            }),
            singularity: None,
            ..ReportData::default()
        };
        let want = d.clone();
        let bytes = take_and_pack(&mut d);
        assert!(d.workspace.as_ref().unwrap().boundary.is_empty());
        let [b, i, s] = unpack(&bytes).unwrap();
        let w = want.workspace.unwrap();
        let bits =
            |v: &[Bounds]| -> Vec<[u64; 6]> { v.iter().map(|b| b.map(f64::to_bits)).collect() };
        assert_eq!(bits(&b), bits(&w.boundary));
        assert_eq!(bits(&i), bits(&w.inner));
        assert!(s.is_empty());
        assert!(unpack(&bytes[..bytes.len() / 2]).is_err());
    }
}
