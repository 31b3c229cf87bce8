//! Offline single-file HTML report of gough results.
//!
//! [`render_html`] turns a [`ReportData`] (schema `gough-report/1`, see
//! [`SCHEMA`]) into one HTML document that needs no network: inline CSS, the
//! data embedded as `<script id="gough-data" type="application/json">` without
//! its box lists, the boxes packed once in `<script id="gough-boxes">`
//! (`gough-boxes/1`: the distinct bounds per axis as `f64`, small indices per
//! box, zlib, base64; exact, a fraction of the JSON's size), and
//! an inline WebGL viewer ([`VIEWER_JS`], three.js bundled, built from
//! `report/` in the workspace and checked in, so building this crate needs
//! no npm). [`write_html`] writes it to a file.
//!
//! The page shows an interactive 3D view (workspace boundary and inner boxes,
//! singular boxes, the maximal singularity-free sphere and its touching
//! points, the robot at a reference pose, axes) with per-layer checkboxes, a
//! summary table and the 2D slices as inline SVG. Its "Download JSON" button
//! (`#download-json`) saves the whole data with every box at full precision;
//! [`read_html`] reads a page back into its [`ReportData`]. Every section
//! (`singularity`, `msfs`, `slices`, `timings`, box lists, ...) may be absent
//! or `null`.
//!
//! Certified brackets (volume, MSFS radius) are printed rounded outward, so
//! the printed interval always contains the computed one.
//!
//! # Data (`gough-report/1`)
//!
//! The types ([`ReportData`] and its parts) are the format; a JSON Schema of
//! it is checked in at `docs/schema/report.schema.json`. JSON input is read
//! with [`ReportData::from_json_str`] or [`ReportData::from_reader`], whose
//! errors name the path of the offending value (`workspace.boundary[3]`).
//! What the types cannot express is checked by [`ReportData::check`] (and by
//! [`render_html`]): the schema string, finite numbers, non-empty intervals,
//! six legs, and slices that load and run nothing.
//!
//! ```text
//! schema       "gough-report/1"             (a different value is an error)
//! title        string
//! robot        {name, legs: [{base: [x,y,z], platform: [x,y,z], stroke: [lo,hi]}; 6]}
//! orientation  {label, matrix: [[r11,r12,r13], [r21,..], [r31,..]],      (rows)
//!               matrix_enclosure: [[[lo,hi]; 3]; 3]}
//! orientation_set  {kind, label, ranges: {name: [lo,hi]}, mode} | null   (degrees)
//! region       [x0,x1,y0,y1,z0,z1]                                    (mm)
//! workspace    {eps, method, counts: {inner, outer, boundary, pending},
//!               volume: {inner, inner_plus_boundary}, elapsed_s,
//!               boundary: [box], inner: [box]}
//! singularity  the same | null
//! msfs         {method, feasible, center: [x,y,z], radius: {lo, hi}, active: [string],
//!               touching_points: [[x,y,z]], converged, tol, eps, note, elapsed_s} | null
//! slices       [{title, svg: "<svg ...>...</svg>"}]
//! timings      {workspace_s, singularity_s, msfs_s}
//! notes        [string]
//! ```
//!
//! A box is `[x0,x1,y0,y1,z0,z1]` in mm. The `msfs` section also accepts
//! (and drops) the other keys of a `gough msfs` JSON document. The ball is
//! drawn with radius `radius.lo`; the robot layer shows the legs with the
//! platform at the ball centre (or the centre of the data) in the given
//! orientation.
//!
//! # Page
//!
//! The canvas is `#view`; layer checkboxes are `#toggle-ws-boundary`,
//! `#toggle-ws-inner` (off by default), `#toggle-singular`, `#toggle-msfs`,
//! `#toggle-points`, `#toggle-robot` (off by default) and `#toggle-axes`; the
//! summary table is `#summary` and the slices are in `#slices`. The viewer
//! sets `window.__goughReady = true` after its first frame and exposes
//! `window.__gough = {layers, renderer, scene, camera, controls, render}`
//! (`layers.wsBoundary`, `wsInner`, `singular`, `msfs`, `points`, `robot`,
//! `axes`, each a three.js object with `visible`). A Content-Security-Policy
//! forbids every network load.

mod check;
mod error;
mod escape;
mod format;
mod pack;
mod page;
mod schema;

pub use crate::{
    error::ReportError,
    pack::{read_html, BOXES_ID},
    page::{render_html, write_html, THREE_LICENSE, VIEWER_JS},
    schema::{
        Bounds, Counts, Leg, Msfs, Orientation, OrientationSet, Paving, Point, Radius, ReportData,
        Robot, Slice, Timings, Volume, SCHEMA,
    },
};

#[cfg(test)]
mod tests;
