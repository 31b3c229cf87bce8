//! 2D slice plots and 3D exports of gough pavings.
//!
//! A paving is a slice `&[(IntervalBox, Status, u32)]` of 3D boxes (x, y, z in mm) with
//! their class and bisection depth, as in `gough_core::Collect::boxes`.
//!
//! - [`slice`](mod@slice): the boxes meeting a plane `x`, `y` or `z = value`, drawn as SVG
//!   ([`slice_svg`]) or PNG ([`slice_png`]), with singular boxes, ball cross-sections,
//!   points, axes in mm, a legend and a title. Text uses an embedded DejaVu Sans font
//!   (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`), so no system font is needed.
//! - [`vtk`]: VTK legacy ASCII files: boxes as an `UNSTRUCTURED_GRID` of hexahedra with the
//!   cell data `class` and `depth`, balls as triangulated spheres, points as vertices;
//!   and readers for what is written.
//! - [`ply`]: ASCII PLY files: boxes as quads with face properties `class` and `depth`,
//!   balls as triangulated spheres; and readers.
//!
//! Class codes in files ([`class_code`]): 0 inner, 1 outer, 2 boundary, 3 pending.
//! Exporters take an optional progress callback `(done, total)` counted in boxes; it is
//! called at the start, every 4096 boxes and once with `done == total` when the file is
//! complete. Bad input (non-3D or empty boxes, non-finite numbers) is an error, not a panic.

mod error;
mod fileio;
mod font;
mod geom;
pub mod ply;
pub mod slice;
pub mod vtk;

pub use error::VizError;
pub use geom::{class_code, class_from_code, Ball, PolyMesh};
pub use slice::{slice_png, slice_svg, Axis, Plane, SliceSpec};
