//! SVG and PNG slices of a hand-made paving.

mod common;

use common::{paving, temp_dir, unwritable};
use gough_core::{IntervalBox, Status};
use gough_viz::{slice_png, slice_svg, Axis, Ball, Labels, Plane, SliceSpec, VizError};

// The Okabe–Ito palette (outer boxes stay light grey).
const INNER: &str = "fill=\"#009E73\"";
const BOUNDARY: &str = "fill=\"#E69F00\"";
const OUTER: &str = "fill=\"#D3D3D3\"";
const PENDING: &str = "fill=\"#CC79A7\"";
const SINGULAR: &str = "fill=\"#D55E00\"";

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
    let l = Labels::default();
    for label in [&l.inner, &l.boundary, &l.outer, &l.pending] {
        assert!(has_text(&svg, label), "{label}");
    }
    for label in ["inner: in the workspace", "x [mm]", "y [mm]"] {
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
    assert!(has_text(&svg, &l.pending));
    assert!(!has_text(&svg, &l.outer) && !has_text(&svg, &l.singular));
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
    let l = Labels::default();
    for label in [&l.singular, &l.ball, &l.points] {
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
    use gough_viz::slices_png_row;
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
    assert!(!has_text(&svg, &Labels::default().inner));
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

/// The numbers of the tick labels of an SVG (text elements that are numbers, read with the
/// minus sign U+2212), and whether any used an ASCII hyphen.
fn ticks(svg: &str) -> (Vec<f64>, bool) {
    let mut out = Vec::new();
    let mut hyphen = false;
    for t in svg.split(">\n").skip(1) {
        let Some(text) = t
            .split("\n</text")
            .next()
            .filter(|_| t.contains("\n</text"))
        else {
            continue;
        };
        hyphen |= text.starts_with('-') && text[1..].parse::<f64>().is_ok();
        if let Ok(v) = text.replace('\u{2212}', "-").parse::<f64>() {
            out.push(v);
        }
    }
    (out, hyphen)
}

/// Big outer boxes and a far inner box around a small section: the default axes frame the
/// section (the inner/boundary boxes meeting the plane, the ball's circle, the dots), not
/// the whole paving; `extent` overrides the frame.
#[test]
fn axes_frame_the_section_and_extent_overrides_them() {
    let bx = |b: [(f64, f64); 3]| IntervalBox::from_bounds(&b).unwrap();
    let p = vec![
        (
            bx([(-450.0, 450.0), (-450.0, 450.0), (0.0, 400.0)]),
            Status::Outer,
            1,
        ),
        (
            bx([(-450.0, 450.0), (-450.0, 450.0), (440.0, 900.0)]),
            Status::Outer,
            1,
        ),
        (
            bx([(10.0, 20.0), (-30.0, -20.0), (420.0, 440.0)]),
            Status::Inner,
            8,
        ),
        (
            bx([(20.0, 22.0), (-30.0, -28.0), (420.0, 440.0)]),
            Status::Boundary,
            9,
        ),
        // Not in the section: must not widen the axes.
        (
            bx([(-300.0, -200.0), (200.0, 300.0), (100.0, 200.0)]),
            Status::Inner,
            8,
        ),
    ];
    let plane = Plane {
        axis: Axis::Z,
        value: 430.0,
    };
    let balls = [Ball {
        center: [15.0, -25.0, 430.0],
        radius: 2.0,
    }];
    let mut spec = SliceSpec::new("z = 430 mm", plane, &p);
    spec.balls = &balls;
    let svg = slice_svg(&spec).unwrap();
    let (t, hyphen) = ticks(&svg);
    assert!(!hyphen, "negative ticks use the minus sign U+2212");
    assert!(t.len() >= 4, "{t:?}");
    // Section hull [10, 22] x [-30, -20], margin max(5 %, 3 mm) = 3 mm; equal scales widen
    // one side, by less than the other side's span.
    assert!(t.iter().all(|v| (-50.0..=45.0).contains(v)), "{t:?}");
    assert!(t.iter().any(|v| *v < 0.0), "{t:?}");
    assert!(svg.contains('\u{2212}'));

    // An explicit extent is drawn as given.
    spec.extent = Some([-400.0, 400.0, -400.0, 400.0]);
    let (t, _) = ticks(&slice_svg(&spec).unwrap());
    assert!(
        t.iter().any(|v| *v <= -300.0) && t.iter().any(|v| *v >= 300.0),
        "{t:?}"
    );
    spec.extent = Some([1.0, 1.0, 0.0, 1.0]);
    assert!(matches!(slice_svg(&spec), Err(VizError::Input(_))));

    // A section that meets nothing falls back to the hull of the paving.
    let far = Plane {
        axis: Axis::Z,
        value: 150.0,
    };
    let (t, _) = ticks(&slice_svg(&SliceSpec::new("", far, &p)).unwrap());
    assert!(t.iter().any(|v| *v <= -300.0), "{t:?}");
}

/// The region's section is a dashed frame, named in the legend, clipped to the axes; absent
/// when the plane misses the region.
#[test]
fn region_is_a_dashed_frame() {
    let p = paving();
    let plane = Plane {
        axis: Axis::Z,
        value: 15.0,
    };
    let mut spec = SliceSpec::new("", plane, &p);
    let plain = slice_svg(&spec).unwrap();
    spec.region = Some([(0.0, 40.0), (0.0, 40.0), (10.0, 30.0)]);
    let svg = slice_svg(&spec).unwrap();
    let label = Labels::default().region;
    assert!(has_text(&svg, &label) && !has_text(&plain, &label));
    // Dashes: many short segments in the frame's colour (four edges and the legend key).
    let dashes = svg.matches("stroke=\"#595959\"").count();
    assert!(dashes > 20, "{dashes} dashes");
    assert_eq!(plain.matches("stroke=\"#595959\"").count(), 0);
    spec.region = Some([(0.0, 40.0), (0.0, 40.0), (20.0, 30.0)]);
    assert!(!has_text(&slice_svg(&spec).unwrap(), &label));
}
