//! SVG and PNG slices of a hand-made paving.

mod common;

use common::{paving, temp_dir, unwritable};
use gough_core::{IntervalBox, Status};
use gough_viz::{slice_png, slice_svg, Axis, Ball, Plane, SliceSpec, VizError};

const INNER: &str = "fill=\"#2EA043\"";
const BOUNDARY: &str = "fill=\"#FFA500\"";
const OUTER: &str = "fill=\"#D3D3D3\"";
const PENDING: &str = "fill=\"#800080\"";
const SINGULAR: &str = "fill=\"#D62728\"";

fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{text}\n</text>"))
}

fn rects(svg: &str, fill: &str) -> usize {
    svg.match_indices("<rect")
        .filter(|(i, _)| svg[*i..].split('>').next().unwrap().contains(fill))
        .count()
}

/// Boxes of class `s` meeting the plane.
fn meeting(p: &[(IntervalBox, Status, u32)], plane: Plane, s: Status) -> usize {
    let a = plane.axis.index();
    p.iter()
        .filter(|e| e.1 == s && e.0.get(a).inf() <= plane.value && plane.value <= e.0.get(a).sup())
        .count()
}

#[test]
fn svg_draws_the_boxes_meeting_the_plane() {
    let p = paving();
    let plane = Plane {
        axis: Axis::Z,
        value: 15.0,
    };
    let mut spec = SliceSpec::new("Workspace slice z = 15 mm", plane, &p);
    spec.draw_outer = true;
    let svg = slice_svg(&spec).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(has_text(&svg, "Workspace slice z = 15 mm"));
    for label in ["inner", "boundary", "outer", "pending", "x [mm]", "y [mm]"] {
        assert!(has_text(&svg, label), "{label}");
    }
    // One rectangle per box meeting the plane, plus one legend marker per class.
    assert_eq!(rects(&svg, INNER), meeting(&p, plane, Status::Inner) + 1);
    assert_eq!(
        rects(&svg, BOUNDARY),
        meeting(&p, plane, Status::Boundary) + 1
    );
    assert_eq!(rects(&svg, OUTER), meeting(&p, plane, Status::Outer) + 1);
    assert_eq!(
        rects(&svg, PENDING),
        meeting(&p, plane, Status::Pending) + 1
    );
    assert_eq!(meeting(&p, plane, Status::Inner), 4);
    assert_eq!(meeting(&p, plane, Status::Pending), 0);
    let low = Plane {
        axis: Axis::Z,
        value: 5.0,
    };
    let svg = slice_svg(&SliceSpec::new("z = 5", low, &p)).unwrap();
    assert_eq!(meeting(&p, low, Status::Pending), 1);
    assert_eq!(rects(&svg, PENDING), 2);

    // Outer boxes are skipped unless asked for; a face-aligned plane meets two layers; the
    // legend shows `pending` as the paving has a pending box, though not in this slice.
    let plane = Plane {
        axis: Axis::X,
        value: 20.0,
    };
    let svg = slice_svg(&SliceSpec::new("x = 20", plane, &p)).unwrap();
    assert_eq!(rects(&svg, OUTER), 0);
    assert!(has_text(&svg, "pending"));
    assert!(!has_text(&svg, "outer") && !has_text(&svg, "singular"));
    assert_eq!(rects(&svg, INNER), meeting(&p, plane, Status::Inner) + 1);
    assert_eq!(meeting(&p, plane, Status::Inner), 8);
    assert!(has_text(&svg, "y [mm]") && has_text(&svg, "z [mm]"));
}

#[test]
fn svg_draws_singular_boxes_balls_and_points() {
    let p = paving();
    let sing = vec![
        (
            IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0), (14.0, 16.0)]).unwrap(),
            Status::Boundary,
            3,
        ),
        (
            IntervalBox::from_bounds(&[(5.0, 6.0), (0.0, 1.0), (14.0, 16.0)]).unwrap(),
            Status::Boundary,
            3,
        ),
        (
            IntervalBox::from_bounds(&[(5.0, 6.0), (0.0, 1.0), (30.0, 31.0)]).unwrap(),
            Status::Boundary,
            3,
        ),
        (
            IntervalBox::from_bounds(&[(0.0, 9.0), (0.0, 9.0), (14.0, 16.0)]).unwrap(),
            Status::Outer,
            3,
        ),
    ];
    let balls = [Ball {
        center: [20.0, 20.0, 20.0],
        radius: 10.0,
    }];
    let points = [[25.0, 20.0, 15.0], [20.0, 20.0, 30.0]];
    let plane = Plane {
        axis: Axis::Z,
        value: 15.0,
    };
    let mut spec = SliceSpec::new("with singularities", plane, &p);
    spec.singular = &sing;
    spec.balls = &balls;
    spec.points = &points;
    let svg = slice_svg(&spec).unwrap();
    assert_eq!(rects(&svg, SINGULAR), 2 + 1);
    for label in ["singular", "MSFS", "touching points"] {
        assert!(has_text(&svg, label), "{label}");
    }
    // The dot near the plane and the legend dot; the far point is not drawn.
    assert_eq!(svg.matches("<circle").count(), 2);
}

#[test]
fn png_has_signature_and_size() {
    let p = paving();
    let dir = temp_dir("png");
    let path = dir.join("slice.png");
    let mut spec = SliceSpec::new(
        "PNG slice",
        Plane {
            axis: Axis::Y,
            value: 25.0,
        },
        &p,
    );
    spec.width = 640;
    spec.height = 480;
    slice_png(&spec, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (640, 480));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_slices_are_errors() {
    let p = paving();
    let plane = Plane {
        axis: Axis::Z,
        value: 15.0,
    };
    let spec = SliceSpec::new("t", plane, &p);
    let e = slice_png(&spec, &unwritable("s.png")).unwrap_err();
    assert!(matches!(e, VizError::Write { .. }), "{e}");

    let mut s = spec.clone();
    s.width = 10;
    assert!(matches!(slice_svg(&s), Err(VizError::Input(_))));
    let mut s = spec.clone();
    s.plane.value = f64::NAN;
    assert!(matches!(slice_svg(&s), Err(VizError::Input(_))));
    let flat = [(
        IntervalBox::from_bounds(&[(0.0, 1.0)]).unwrap(),
        Status::Inner,
        0,
    )];
    assert!(matches!(
        slice_svg(&SliceSpec::new("t", plane, &flat)),
        Err(VizError::Input(_))
    ));
    let empty: [(IntervalBox, Status, u32); 0] = [];
    assert!(slice_svg(&SliceSpec::new("nothing", plane, &empty)).is_ok());
}

#[test]
fn many_boxes_stay_fast() {
    // 50³ = 125 000 cubes; a plane through a layer meets 2 500 of them.
    let n = 50;
    let mut p = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let lo = [i, j, k].map(|v| v as f64);
                let b = IntervalBox::from_bounds(&[
                    (lo[0], lo[0] + 1.0),
                    (lo[1], lo[1] + 1.0),
                    (lo[2], lo[2] + 1.0),
                ])
                .unwrap();
                let s = if (i + j + k) % 2 == 0 {
                    Status::Inner
                } else {
                    Status::Boundary
                };
                p.push((b, s, 12));
            }
        }
    }
    let plane = Plane {
        axis: Axis::Z,
        value: 24.5,
    };
    let t = std::time::Instant::now();
    let svg = slice_svg(&SliceSpec::new("big", plane, &p)).unwrap();
    assert_eq!(rects(&svg, INNER) + rects(&svg, BOUNDARY), n * n + 2);
    let dir = temp_dir("big");
    slice_png(&SliceSpec::new("big", plane, &p), &dir.join("big.png")).unwrap();
    assert!(t.elapsed().as_secs_f64() < 20.0, "{:?}", t.elapsed());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn panels_side_by_side_share_their_size_and_labels_name_the_layers() {
    use gough_viz::{slices_png_row, Labels};
    let a = [(
        IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0), (0.0, 1.0)]).unwrap(),
        Status::Inner,
        0,
    )];
    let b = [(
        IntervalBox::from_bounds(&[(5.0, 9.0), (0.0, 1.0), (0.0, 1.0)]).unwrap(),
        Status::Boundary,
        0,
    )];
    let plane = Plane {
        axis: Axis::Z,
        value: 0.5,
    };
    let mut s1 = SliceSpec::new("left", plane, &a);
    s1.width = 300;
    s1.height = 250;
    s1.labels = Labels {
        inner: "inner (total workspace)".into(),
        ..Labels::default()
    };
    let s2 = SliceSpec::new("right", plane, &b);
    let svg = slice_svg(&s1).unwrap();
    assert!(
        has_text(&svg, "inner (total workspace)"),
        "the legend uses the label"
    );
    assert!(!has_text(&svg, "inner"));
    let dir = temp_dir("row");
    let path = dir.join("row.png");
    slices_png_row(&[s1, s2], &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width then height, big-endian; every panel has the first one's size.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (600, 250));
    assert!(slices_png_row(&[], &path).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
