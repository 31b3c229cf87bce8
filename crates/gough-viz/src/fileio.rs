//! File helpers shared by the exporters and readers.

use crate::error::VizError;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::str::FromStr;

/// Creates `path`, runs `body` on a buffered writer and flushes; I/O errors name the path.
pub(crate) fn write_file(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), VizError> {
    let file = File::create(path).map_err(|e| VizError::write(path, e))?;
    let mut w = BufWriter::with_capacity(1 << 16, file);
    body(&mut w)
        .and_then(|()| w.flush())
        .map_err(|e| VizError::write(path, e))
}

/// Reads `path` as UTF-8 text.
pub(crate) fn read_text(path: &Path) -> Result<String, VizError> {
    std::fs::read_to_string(path).map_err(|e| VizError::read(path, e))
}

/// Whitespace-separated tokens with their 1-based line numbers, read lazily.
pub(crate) struct Tokens<'a> {
    path: &'a Path,
    lines: Box<dyn Iterator<Item = (usize, &'a str)> + 'a>,
    cur: std::str::SplitWhitespace<'a>,
    cur_line: usize,
    peeked: Option<(usize, &'a str)>,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    /// Tokens of `lines`, numbered from `first_line`.
    pub(crate) fn new(
        path: &'a Path,
        lines: impl Iterator<Item = &'a str> + 'a,
        first_line: usize,
    ) -> Self {
        Self {
            path,
            lines: Box::new(lines.enumerate().map(move |(i, l)| (first_line + i, l))),
            cur: "".split_whitespace(),
            cur_line: first_line,
            peeked: None,
            last_line: first_line,
        }
    }

    fn fetch(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some(t) = self.cur.next() {
                return Some((self.cur_line, t));
            }
            let (n, l) = self.lines.next()?;
            self.cur_line = n;
            self.cur = l.split_whitespace();
        }
    }

    /// An error at the last token read.
    pub(crate) fn err(&self, msg: impl Into<String>) -> VizError {
        parse_err(self.path, self.last_line, msg)
    }

    /// True when all tokens are consumed.
    pub(crate) fn at_end(&mut self) -> bool {
        self.peek().is_none()
    }

    /// The next token, without consuming it.
    pub(crate) fn peek(&mut self) -> Option<&'a str> {
        if self.peeked.is_none() {
            self.peeked = self.fetch();
        }
        self.peeked.map(|t| t.1)
    }

    /// The next token.
    pub(crate) fn next_tok(&mut self) -> Result<&'a str, VizError> {
        let (line, t) = self
            .peeked
            .take()
            .or_else(|| self.fetch())
            .ok_or_else(|| parse_err(self.path, 0, "unexpected end of file"))?;
        self.last_line = line;
        Ok(t)
    }

    /// Consumes `word` (ASCII case-insensitive).
    pub(crate) fn expect(&mut self, word: &str) -> Result<(), VizError> {
        let t = self.next_tok()?;
        if t.eq_ignore_ascii_case(word) {
            Ok(())
        } else {
            Err(self.err(format!("expected `{word}`, found `{t}`")))
        }
    }

    /// Parses the next token as a `T`.
    pub(crate) fn num<T: FromStr>(&mut self) -> Result<T, VizError> {
        let t = self.next_tok()?;
        t.parse().map_err(|_| {
            self.err(format!(
                "`{t}` is not a valid {}",
                std::any::type_name::<T>()
            ))
        })
    }

    /// Parses the next token as a finite `f64`.
    pub(crate) fn finite(&mut self) -> Result<f64, VizError> {
        let x: f64 = self.num()?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(format!("{x} is not finite")))
        }
    }
}

/// A parse error at `line` of `path`.
pub(crate) fn parse_err(path: &Path, line: usize, msg: impl Into<String>) -> VizError {
    VizError::Parse {
        path: path.to_path_buf(),
        line,
        msg: msg.into(),
    }
}

/// Box corners in VTK hexahedron order: bottom face counter-clockwise, then the top face.
pub(crate) fn hex_corners(b: &[(f64, f64); 3]) -> [[f64; 3]; 8] {
    let [(x0, x1), (y0, y1), (z0, z1)] = *b;
    [
        [x0, y0, z0],
        [x1, y0, z0],
        [x1, y1, z0],
        [x0, y1, z0],
        [x0, y0, z1],
        [x1, y0, z1],
        [x1, y1, z1],
        [x0, y1, z1],
    ]
}

/// Bounds of an axis-aligned box from its corners; `None` if a corner is not on the bounds.
pub(crate) fn box_of_corners<'p>(
    corners: impl Iterator<Item = &'p [f64; 3]> + Clone,
) -> Option<[(f64, f64); 3]> {
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for c in corners.clone() {
        for k in 0..3 {
            b[k].0 = b[k].0.min(c[k]);
            b[k].1 = b[k].1.max(c[k]);
        }
    }
    let ok = corners
        .into_iter()
        .all(|c| (0..3).all(|k| c[k] == b[k].0 || c[k] == b[k].1));
    (ok && b.iter().all(|e| e.0 <= e.1)).then_some(b)
}
