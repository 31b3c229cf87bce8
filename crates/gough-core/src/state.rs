//! Exact serialisation of intervals and boxes for saved search states (checkpoints).
//!
//! An interval is written as its `[inf, sup]` pair and a box as the list of its edges' pairs.
//! With a JSON writer that prints shortest round-trip decimals (serde_json's
//! `float_roundtrip`), reading a state back gives the same floats, bit for bit, so a search
//! resumed from it continues exactly as it would have.

use crate::ibox::IntervalBox;
use inari::Interval;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `[inf, sup]` of a non-empty interval.
fn pair(x: Interval) -> [f64; 2] {
    [x.inf(), x.sup()]
}

/// The interval `[p[0], p[1]]`; refused when it is not a valid interval.
fn from_pair<E: serde::de::Error>(p: [f64; 2]) -> Result<Interval, E> {
    Interval::try_from((p[0], p[1]))
        .map_err(|_| E::custom(format!("[{}, {}] is not an interval", p[0], p[1])))
}

/// `#[serde(with = "gough_core::state::interval")]`: an interval as `[inf, sup]`.
pub mod interval {
    use super::*;

    pub fn serialize<S: Serializer>(x: &Interval, s: S) -> Result<S::Ok, S::Error> {
        pair(*x).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Interval, D::Error> {
        from_pair(<[f64; 2]>::deserialize(d)?)
    }
}

/// The edges of `b` as `[inf, sup]` pairs.
#[must_use]
pub fn box_pairs(b: &IntervalBox) -> Vec<[f64; 2]> {
    b.edges().iter().map(|e| pair(*e)).collect()
}

/// The box of edges `p` (finite, `inf ≤ sup`, dimension 1 to 6).
pub fn box_from_pairs<E: serde::de::Error>(p: &[[f64; 2]]) -> Result<IntervalBox, E> {
    let b: Vec<(f64, f64)> = p.iter().map(|e| (e[0], e[1])).collect();
    IntervalBox::from_bounds(&b).map_err(E::custom)
}

/// `#[serde(with = "gough_core::state::ibox")]`: a box as a list of `[inf, sup]` pairs.
pub mod ibox {
    use super::*;

    pub fn serialize<S: Serializer>(b: &IntervalBox, s: S) -> Result<S::Ok, S::Error> {
        box_pairs(b).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<IntervalBox, D::Error> {
        box_from_pairs(&Vec::<[f64; 2]>::deserialize(d)?)
    }
}

/// `#[serde(with = "gough_core::state::boxes")]`: a list of boxes.
pub mod boxes {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[IntervalBox], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(box_pairs).collect::<Vec<_>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<IntervalBox>, D::Error> {
        Vec::<Vec<[f64; 2]>>::deserialize(d)?
            .iter()
            .map(|p| box_from_pairs(p))
            .collect()
    }
}
