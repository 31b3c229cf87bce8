//! Colours, font sizes and number formatting shared by the plots.
//!
//! The class colours are the Okabe–Ito palette (Okabe & Ito, "Color Universal Design", 2008),
//! which stays distinguishable under the common forms of colour blindness.

use plotters::style::RGBColor;

/// Okabe–Ito bluish green: inner boxes, inside cells.
pub(crate) const INNER: RGBColor = RGBColor(0x00, 0x9E, 0x73);
/// Okabe–Ito orange: boundary boxes and cells.
pub(crate) const BOUNDARY: RGBColor = RGBColor(0xE6, 0x9F, 0x00);
/// Okabe–Ito vermillion: singular boxes and cells.
pub(crate) const SINGULAR: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
/// Okabe–Ito reddish purple: pending boxes.
pub(crate) const PENDING: RGBColor = RGBColor(0xCC, 0x79, 0xA7);
/// Okabe–Ito blue: balls (the MSFS).
pub(crate) const BALL: RGBColor = RGBColor(0x00, 0x72, 0xB2);
/// Light grey: outer boxes, outside cells (the background class).
pub(crate) const OUTER: RGBColor = RGBColor(0xD3, 0xD3, 0xD3);
/// Dark grey: the dashed frame of the region, marked parameter values.
pub(crate) const REGION: RGBColor = RGBColor(0x59, 0x59, 0x59);
/// Near-black: contour lines.
pub(crate) const CONTOUR: RGBColor = RGBColor(0x1A, 0x1A, 0x1A);

/// The colour of a class in the plots, as `[red, green, blue]`: inner `#009E73`, boundary
/// `#E69F00`, pending `#CC79A7`, outer `#D3D3D3` (also the PLY face colours).
#[must_use]
pub fn class_rgb(s: gough_core::Status) -> [u8; 3] {
    let c = match s {
        gough_core::Status::Inner => INNER,
        gough_core::Status::Boundary => BOUNDARY,
        gough_core::Status::Pending => PENDING,
        gough_core::Status::Outer => OUTER,
    };
    [c.0, c.1, c.2]
}

/// The colour of singular boxes (det J may vanish) in the plots, `#D55E00`.
pub const SINGULAR_RGB: [u8; 3] = [SINGULAR.0, SINGULAR.1, SINGULAR.2];

/// The colour of balls in the plots, `#0072B2`.
pub(crate) const BALL_RGB: [u8; 3] = [BALL.0, BALL.1, BALL.2];

/// Tick labels (px).
pub(crate) const TICK_FONT: u32 = 16;
/// Axis names (px).
pub(crate) const AXIS_FONT: u32 = 18;
/// Legend rows (px).
pub(crate) const LEGEND_FONT: u32 = 15;

/// `v` rounded to at most `decimals` places, without trailing zeros, `-0` written `0`, with
/// an ASCII `-` (for file names and machine-read text): `decimal(534.8515, 2) == "534.85"`,
/// `decimal(-1.1e-6, 2) == "0"`, `decimal(520.0, 2) == "520"`.
#[must_use]
pub fn decimal(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// As [`decimal`], with the minus sign U+2212 (for text people read: titles, ticks).
#[must_use]
pub fn display_number(v: f64, decimals: usize) -> String {
    decimal(v, decimals).replace('-', "\u{2212}")
}

/// Decimals of the tick labels of an axis spanning `span`: two significant digits of the span.
pub(crate) fn tick_decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 0;
    }
    let d = 2.0 - span.log10().floor();
    // Bounded in 0..=12 before the cast.
    d.clamp(0.0, 12.0) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_rounded_trimmed_and_signed() {
        assert_eq!(decimal(534.851_536_355_156_3, 2), "534.85");
        assert_eq!(decimal(-0.000_001_117_587_089_538_574_2, 2), "0");
        assert_eq!(decimal(520.0, 2), "520");
        assert_eq!(decimal(520.2, 2), "520.2");
        assert_eq!(decimal(-12.5, 2), "-12.5");
        assert_eq!(display_number(-12.5, 2), "\u{2212}12.5");
        assert_eq!(display_number(-0.0, 0), "0");
        assert_eq!(tick_decimals(900.0), 0);
        assert_eq!(tick_decimals(90.0), 1);
        assert_eq!(tick_decimals(0.5), 3);
    }
}
