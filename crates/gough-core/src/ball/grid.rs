//! A uniform grid of boxes for neighbourhood queries (any dimension up to `MAX_DIM`).

use crate::ibox::{IntervalBox, MAX_DIM};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Most cells a query may visit; a wider query is refused.
pub const MAX_QUERY_CELLS: i64 = 4096;

type Key = [i64; MAX_DIM];

/// Multiplier of [`CellHasher`] (the Fx hash's).
const HASH_MUL: u64 = 0x517c_c1b7_2722_0a95;

/// A fast hasher for cell keys (the Fx hash: rotate, xor, multiply per 8 bytes).
#[derive(Default, Clone, Copy)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for c in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..c.len()].copy_from_slice(c);
            self.write_u64(u64::from_le_bytes(w));
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(HASH_MUL);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}

/// Boxes filed under every grid cell they meet.
#[derive(Clone, Debug)]
pub struct BoxGrid {
    cell: f64,
    map: HashMap<Key, Vec<usize>, BuildHasherDefault<CellHasher>>,
    items: Vec<IntervalBox>,
}

impl BoxGrid {
    /// An empty grid of cubic cells of side `cell` (positive and finite).
    #[must_use]
    pub fn new(cell: f64) -> Self {
        assert!(cell > 0.0 && cell.is_finite(), "grid cell {cell}");
        Self {
            cell,
            map: HashMap::default(),
            items: Vec::new(),
        }
    }

    /// The side of the cells.
    #[must_use]
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// The boxes, in insertion order (a box's id is its index).
    #[must_use]
    pub fn items(&self) -> &[IntervalBox] {
        &self.items
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    fn key(&self, v: f64) -> i64 {
        (v / self.cell).floor() as i64
    }

    /// Adds a bounded box; returns its id.
    pub fn insert(&mut self, b: IntervalBox) -> usize {
        let id = self.items.len();
        self.items.push(b);
        let (lo, hi) = self.span(&b, 0.0);
        for_each_cell(&lo[..b.dim()], &hi[..b.dim()], |k| {
            self.map.entry(*k).or_default().push(id);
        });
        id
    }

    /// Cell ranges of `b` grown by `r`, the grown bounds stepped outward by one ulp.
    fn span(&self, b: &IntervalBox, r: f64) -> (Key, Key) {
        let (mut lo, mut hi) = ([0; MAX_DIM], [0; MAX_DIM]);
        for (k, e) in b.edges().iter().enumerate() {
            if r == 0.0 {
                (lo[k], hi[k]) = (self.key(e.inf()), self.key(e.sup()));
            } else {
                lo[k] = self.key((e.inf() - r).next_down());
                hi[k] = self.key((e.sup() + r).next_up());
            }
        }
        (lo, hi)
    }

    /// Ids, sorted, of the boxes filed under a cell meeting `b` grown by `r` (a superset of the
    /// boxes within distance `r` of `b`); `false` when that spans more than
    /// [`MAX_QUERY_CELLS`] cells (then `out` is empty).
    pub fn near(&self, b: &IntervalBox, r: f64, out: &mut Vec<usize>) -> bool {
        out.clear();
        let n = b.dim();
        let (lo, hi) = self.span(b, r);
        let cells = (0..n).fold(1i64, |acc, k| {
            acc.saturating_mul(hi[k].saturating_sub(lo[k]).saturating_add(1))
        });
        if cells > MAX_QUERY_CELLS {
            return false;
        }
        for_each_cell(&lo[..n], &hi[..n], |k| {
            if let Some(v) = self.map.get(k) {
                out.extend_from_slice(v);
            }
        });
        out.sort_unstable();
        out.dedup();
        true
    }
}

/// Calls `f` on every key of the product of the ranges `lo[k]..=hi[k]` (none if one is empty).
fn for_each_cell(lo: &[i64], hi: &[i64], mut f: impl FnMut(&Key)) {
    if lo.iter().zip(hi).any(|(a, b)| a > b) {
        return;
    }
    let mut k: Key = [0; MAX_DIM];
    k[..lo.len()].copy_from_slice(lo);
    loop {
        f(&k);
        let mut i = 0;
        loop {
            if i == lo.len() {
                return;
            }
            if k[i] < hi[i] {
                k[i] += 1;
                break;
            }
            k[i] = lo[i];
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_finds_every_box_within_reach() {
        let mut g = BoxGrid::new(0.5);
        let boxes: Vec<IntervalBox> = (0..40)
            .map(|i| {
                let x = f64::from(i) * 0.37 - 7.0;
                IntervalBox::from_bounds(&[(x, x + 0.1), (-x, -x + 0.2)]).unwrap()
            })
            .collect();
        for b in &boxes {
            g.insert(*b);
        }
        let q = IntervalBox::from_bounds(&[(0.0, 0.0), (0.0, 0.0)]).unwrap();
        let mut out = Vec::new();
        assert!(g.near(&q, 2.0, &mut out));
        for (i, b) in boxes.iter().enumerate() {
            if super::super::dist_range(&q, b).inf() <= 2.0 {
                assert!(out.contains(&i), "{i}: {b}");
            }
        }
        assert!(!g.near(&q, 1e3, &mut out) && out.is_empty());
    }
}
