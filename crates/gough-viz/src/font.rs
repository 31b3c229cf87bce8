//! The embedded font (DejaVu Sans, Bitstream Vera licence in `assets/`).

use crate::error::VizError;
use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

/// Family name under which the embedded font is registered.
pub(crate) const FAMILY: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded font with plotters once per process.
pub(crate) fn ensure() -> Result<(), VizError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err(VizError::Plot(
            "the embedded font could not be loaded".into(),
        ))
    }
}
