//! JSON/CSV writers shared by the commands.

use gough_core::{IntervalBox, Sink, Status};
use gough_robot::{Orientation, Robot};
use serde_json::{json, Value};
use std::io::Write;

pub const SCHEMA_VERSION: u32 = 1;

pub fn region_text(r: &IntervalBox) -> String {
    let e = r.edges();
    format!(
        "x {}:{}, y {}:{}, z {}:{} mm",
        e[0].inf() + 0.0,
        e[0].sup(),
        e[1].inf() + 0.0,
        e[1].sup(),
        e[2].inf() + 0.0,
        e[2].sup()
    )
}

pub fn region_json(r: &IntervalBox) -> Value {
    Value::Array(
        r.edges()
            .iter()
            .map(|e| json!([e.inf() + 0.0, e.sup()]))
            .collect(),
    )
}

pub fn robot_json(r: &Robot) -> Value {
    json!({
        "name": r.name,
        "legs": r.legs.iter().map(|l| json!({"base": l.base, "platform": l.platform, "stroke": l.stroke})).collect::<Vec<_>>(),
    })
}

pub fn orientation_json(o: &Orientation) -> Value {
    json!({
        "label": o.label,
        "matrix": o.mid(),
        "matrix_enclosure": o.q.map(|r| r.map(|e| [e.inf() + 0.0, e.sup()])),
    })
}

/// Output format for box lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

/// Streams boxes to a writer as JSON array items or CSV rows; counts what it wrote.
pub struct BoxWriter<W: Write> {
    pub out: W,
    pub format: Format,
    pub include_outer: bool,
    pub first: bool,
    /// False when there is no output file: nothing is formatted.
    pub enabled: bool,
    pub error: Option<std::io::Error>,
    pub progress: Option<indicatif::ProgressBar>,
}

impl<W: Write> BoxWriter<W> {
    fn write_box(&mut self, b: &IntervalBox, s: Status, d: u32) -> std::io::Result<()> {
        let (open, close) = match self.format {
            Format::Csv => ("", "\n"),
            Format::Json => ("\"box\":[", "]}"),
        };
        match self.format {
            Format::Csv => write!(self.out, "{},{},", s.name(), d)?,
            Format::Json => {
                let sep = if self.first { "" } else { "," };
                self.first = false;
                write!(
                    self.out,
                    "{sep}\n{{\"class\":\"{}\",\"depth\":{},{open}",
                    s.name(),
                    d
                )?;
            }
        }
        for (k, e) in b.edges().iter().enumerate() {
            // `+ 0.0` keeps a −0 lower bound from printing as "-0".
            let comma = if k == 0 { "" } else { "," };
            write!(self.out, "{comma}{},{}", e.inf() + 0.0, e.sup())?;
        }
        self.out.write_all(close.as_bytes())
    }
}

impl<W: Write> Sink for BoxWriter<W> {
    fn push(&mut self, b: &IntervalBox, s: Status, d: u32) {
        if !self.enabled || self.error.is_some() || (s == Status::Outer && !self.include_outer) {
            return;
        }
        if let Err(e) = self.write_box(b, s, d) {
            self.error = Some(e);
        }
    }
    fn progress(&mut self, p: &gough_core::Progress) {
        if let Some(pb) = &self.progress {
            pb.set_message(format!(
                "{} boxes done, {} waiting | inner {} outer {} boundary {}",
                p.processed, p.waiting, p.counts.inner, p.counts.outer, p.counts.boundary
            ));
        }
    }
}
