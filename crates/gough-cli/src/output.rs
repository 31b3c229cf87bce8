//! Text and box-stream writers shared by the commands.

use gough_core::{IntervalBox, Sink, Status};
use gough_robot::{PavedBox, Region, RegionDefault};
use std::io::Write;

/// `x 0:1, y 0:1, z 0:1 mm`.
pub fn region_text(r: &Region) -> String {
    format!(
        "x {}:{}, y {}:{}, z {}:{} mm",
        r[0][0], r[0][1], r[1][0], r[1][1], r[2][0], r[2][1]
    )
}

/// ` (default: upper component)` or ` (default: whole workspace)` after a default region;
/// nothing after a given one.
pub fn region_default_text(d: Option<RegionDefault>) -> String {
    d.map_or(String::new(), |d| format!(" (default: {})", d.name()))
}

/// Output format for box lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

/// Shows the paver's progress on a bar; keeps nothing.
pub struct ProgressSink(pub indicatif::ProgressBar);
impl Sink for ProgressSink {
    fn push(&mut self, _b: &IntervalBox, _s: Status, _d: u32) {}
    fn progress(&mut self, p: &gough_core::Progress) {
        self.0
            .set_message(format!("{} boxes done, {} waiting", p.processed, p.waiting));
    }
}

/// Streams boxes to a writer as JSON array items ([`PavedBox`] records) or CSV rows.
pub struct BoxWriter<W: Write> {
    pub out: W,
    pub format: Format,
    pub include_outer: bool,
    pub first: bool,
    /// False when there is no output file: nothing is formatted.
    pub enabled: bool,
    pub error: Option<std::io::Error>,
    pub progress: Option<indicatif::ProgressBar>,
    /// Reused formatting buffer.
    pub buf: Vec<u8>,
}

impl<W: Write> BoxWriter<W> {
    fn write_box(&mut self, b: &IntervalBox, s: Status, d: u32) -> std::io::Result<()> {
        let rec = PavedBox::new(b, s, d);
        match self.format {
            Format::Csv => {
                write!(self.out, "{},{}", s.name(), d)?;
                for v in rec.bounds {
                    write!(self.out, ",{v}")?;
                }
                writeln!(self.out)
            }
            Format::Json => {
                let sep = if self.first { "\n" } else { ",\n" };
                self.first = false;
                self.out.write_all(sep.as_bytes())?;
                // Formatted apart from the writer, so that write errors keep their kind.
                self.buf.clear();
                serde_json::to_writer(&mut self.buf, &rec).map_err(std::io::Error::other)?;
                self.out.write_all(&self.buf)
            }
        }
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
