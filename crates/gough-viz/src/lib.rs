//! 2D slice plots and 3D exports of gough pavings.
//!
//! A paving is a slice `&[(IntervalBox, Status, u32)]` of 3D boxes (x, y, z in mm) with
//! their class and bisection depth, as in `gough_core::Collect::boxes`. This crate knows boxes,
//! classes and balls, not robots: it draws what `gough_core::pave` (the paper's Alg. A) and the
//! sphere searches produce.
//!
//! # What it draws and writes
//!
//! | output | items | content |
//! |---|---|---|
//! | SVG slice (a string) | [`slice_svg`] with a [`SliceSpec`] | the boxes meeting a plane `x`, `y` or `z = value`, by class; singular boxes; ball cross-sections; points; axes in mm, legend, title |
//! | PNG slice (a file) | [`slice_png`] | the same picture as an RGB image |
//! | 2D cell plot (SVG string, PNG file) | [`plane_svg`], [`plane_png`] with a [`PlaneSpec`] | classified polygons (inside / outside / singular / boundary) in any two named coordinates, overlay curves, legend |
//! | VTK XML (ParaView, meshio) | [`vtu::write_vtu`], [`vtu::write_vtp_ball`], [`vtu::write_vtp_points`], [`vtu::write_pvd`] | boxes as a `.vtu` of hexahedra with cell data `class`, `depth` and field data (robot, orientation, eps, ...); balls and points as `.vtp`; a `.pvd` collection of them; binary appended arrays compressed with zlib |
//! | VTK legacy ASCII (ParaView) | [`vtk::write_vtk`], [`vtk::write_vtk_ball`], [`vtk::write_vtk_points`] | boxes as hexahedra with cell data `class` and `depth`; balls as triangulated spheres; points as vertices |
//! | ASCII PLY | [`ply::write_ply_boxes`], [`ply::write_ply_ball`] | boxes as quads with face properties `class`, `depth` and the colour `red`, `green`, `blue` of the class; balls as triangulated spheres |
//! | readers | [`vtu::read_vtu`], [`vtu::read_vtp`], [`vtu::read_pvd`], [`vtk::read_vtk`], [`vtk::read_vtk_polydata`], [`ply::read_ply_boxes`], [`ply::read_ply_mesh`] | what the writers wrote, bounds exactly as written |
//!
//! - [`slice`](mod@slice): every box that meets the plane is drawn as a rectangle in the two
//!   other coordinates. Text uses an embedded DejaVu Sans font (Bitstream Vera licence,
//!   `assets/DejaVuSans-LICENSE.txt`), so no system font is needed.
//! - [`vtu`]: VTK XML files: boxes as an `UnstructuredGrid` (`.vtu`), balls and points as
//!   `PolyData` (`.vtp`), a ParaView collection (`.pvd`); and readers for what is written.
//! - [`vtk`]: VTK legacy ASCII files: boxes as an `UNSTRUCTURED_GRID` of hexahedra with the
//!   cell data `class` and `depth`, balls as triangulated spheres, points as vertices;
//!   and readers for what is written.
//! - [`ply`]: ASCII PLY files: boxes as quads with face properties `class` and `depth` and
//!   per-face RGB colours (`uchar red, green, blue`, the plots' palette), balls as
//!   triangulated spheres; and readers.
//!
//! Class codes in files ([`class_code`]): 0 inner, 1 outer, 2 boundary, 3 pending.
//! Exporters take an optional progress callback `(done, total)` counted in boxes; it is
//! called at the start, every 4096 boxes and once with `done == total` when the file is
//! complete. Bad input (non-3D or empty boxes, non-finite numbers) is an error, not a panic.
//!
//! # Example
//!
//! Two boxes and a ball: an SVG slice through them, and a VTK file that reads back exactly.
//!
//! ```
//! use gough_core::{IntervalBox, Status};
//! use gough_viz::vtk::{read_vtk, write_vtk};
//! use gough_viz::{slice_svg, Axis, Ball, Plane, SliceSpec};
//!
//! let bx = |b: [(f64, f64); 3]| IntervalBox::from_bounds(&b).unwrap();
//! let boxes = vec![
//!     (bx([(0.0, 10.0), (0.0, 10.0), (0.0, 10.0)]), Status::Inner, 3),
//!     (bx([(10.0, 12.5), (0.0, 2.5), (5.0, 7.5)]), Status::Boundary, 5),
//! ];
//!
//! let plane = Plane { axis: Axis::Z, value: 6.0 };
//! let balls = [Ball { center: [5.0, 5.0, 5.0], radius: 4.0 }];
//! let mut spec = SliceSpec::new("z = 6 mm", plane, &boxes);
//! spec.balls = &balls;
//! let svg = slice_svg(&spec)?;
//! assert!(svg.starts_with("<svg"));
//! // The inner box and its legend key are bluish green (Okabe–Ito); the ball is drawn and
//! // named in the legend.
//! assert_eq!(svg.matches(r##"fill="#009E73""##).count(), 2);
//! assert!(svg.contains(">\nMSFS ball (section)\n</text>"));
//!
//! let dir = std::env::temp_dir().join(format!("gough-viz-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("paving.vtk");
//! let cells = write_vtk(&path, &boxes, &[Status::Inner, Status::Boundary], None)?;
//! assert_eq!(cells, 2);
//! assert_eq!(read_vtk(&path)?, boxes);
//! std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod fileio;
mod font;
mod geom;
pub mod plane;
pub mod ply;
pub mod slice;
mod style;
pub mod sweep;
pub mod view3d;
pub mod vtk;
pub mod vtu;

pub use error::VizError;
pub use geom::{class_code, class_from_code, Ball, PolyMesh};
pub use plane::{plane_png, plane_svg, Cell, CellClass, Curve, PlaneSpec};
pub use slice::{slice_png, slice_svg, slices_png_row, Axis, Labels, Plane, SliceSpec};
pub use style::{class_rgb, decimal, display_number, SINGULAR_RGB};
