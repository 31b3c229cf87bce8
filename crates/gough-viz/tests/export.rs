//! VTK and PLY exports read back to the same boxes.

mod common;

use common::{count, paving, temp_dir, unwritable, volume};
use gough_core::{IntervalBox, Status};
use gough_viz::ply::{read_ply_boxes, read_ply_mesh, write_ply_ball, write_ply_boxes};
use gough_viz::vtk::{read_vtk, read_vtk_polydata, write_vtk, write_vtk_ball, write_vtk_points};
use gough_viz::{Ball, VizError};

const ALL: [Status; 4] = [
    Status::Inner,
    Status::Outer,
    Status::Boundary,
    Status::Pending,
];

#[test]
fn paving_has_every_class() {
    let p = paving();
    assert_eq!(p.len(), 64);
    for s in ALL {
        assert!(count(&p, s) > 0, "{s:?}");
    }
}

#[test]
fn vtk_round_trip_all_classes() {
    let p = paving();
    let dir = temp_dir("vtk");
    let path = dir.join("paving.vtk");
    let mut calls = Vec::new();
    let n = write_vtk(&path, &p, &ALL, Some(&mut |d, t| calls.push((d, t)))).unwrap();
    assert_eq!(n, 64);
    assert_eq!(calls.first(), Some(&(0, 64)));
    assert_eq!(calls.last(), Some(&(64, 64)));
    let back = read_vtk(&path).unwrap();
    assert_eq!(back, p);
    assert_eq!(volume(&back), volume(&p));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("DATASET UNSTRUCTURED_GRID"));
    assert!(text.contains("SCALARS class int 1"));
    assert!(text.contains("SCALARS depth int 1"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn vtk_filter_keeps_selected_classes() {
    let p = paving();
    let dir = temp_dir("vtk-filter");
    let path = dir.join("wb.vtk");
    let classes = [Status::Inner, Status::Boundary];
    let n = write_vtk(&path, &p, &classes, None).unwrap();
    let back = read_vtk(&path).unwrap();
    assert_eq!(n as usize, back.len());
    for s in ALL {
        let want = if classes.contains(&s) {
            count(&p, s)
        } else {
            0
        };
        assert_eq!(count(&back, s), want, "{s:?}");
    }
    let kept: Vec<_> = p
        .iter()
        .copied()
        .filter(|e| classes.contains(&e.1))
        .collect();
    assert_eq!(back, kept);
    assert!((volume(&back) - volume(&kept)).abs() <= 1e-9 * volume(&kept));

    let empty = dir.join("empty.vtk");
    assert_eq!(write_vtk(&empty, &p, &[], None).unwrap(), 0);
    assert!(read_vtk(&empty).unwrap().is_empty());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ply_round_trip_boundary_cover() {
    let p = paving();
    let dir = temp_dir("ply");
    let path = dir.join("boundary.ply");
    let n = write_ply_boxes(&path, &p, &[Status::Boundary], None).unwrap();
    assert_eq!(n as usize, count(&p, Status::Boundary));
    let back = read_ply_boxes(&path).unwrap();
    let kept: Vec<_> = p
        .iter()
        .copied()
        .filter(|e| e.1 == Status::Boundary)
        .collect();
    assert_eq!(back, kept);
    assert_eq!(volume(&back), volume(&kept));
    let mesh = read_ply_mesh(&path).unwrap();
    assert_eq!(mesh.vertices.len(), 8 * kept.len());
    assert_eq!(mesh.faces.len(), 6 * kept.len());
    assert!(mesh.faces.iter().all(|f| f.len() == 4));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn exact_bounds_survive() {
    let b =
        IntervalBox::from_bounds(&[(0.1, 0.30000000000000004), (-1e-7, 3e20), (1.0 / 3.0, 0.5)])
            .unwrap();
    let p = vec![(b, Status::Boundary, 41)];
    let dir = temp_dir("exact");
    write_vtk(&dir.join("a.vtk"), &p, &ALL, None).unwrap();
    write_ply_boxes(&dir.join("a.ply"), &p, &ALL, None).unwrap();
    assert_eq!(read_vtk(&dir.join("a.vtk")).unwrap(), p);
    assert_eq!(read_ply_boxes(&dir.join("a.ply")).unwrap(), p);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ball_and_points() {
    let ball = Ball {
        center: [10.0, 20.0, 30.0],
        radius: 5.0,
    };
    let dir = temp_dir("ball");
    write_vtk_ball(&dir.join("ball.vtk"), &ball, 16, 32).unwrap();
    write_ply_ball(&dir.join("ball.ply"), &ball, 16, 32).unwrap();
    for m in [
        read_vtk_polydata(&dir.join("ball.vtk")).unwrap(),
        read_ply_mesh(&dir.join("ball.ply")).unwrap(),
    ] {
        assert_eq!(m, ball.mesh(16, 32).unwrap());
        assert_eq!(m.faces.len(), 2 * 15 * 32);
        assert!(m.faces.iter().all(|f| f.len() == 3));
    }
    let pts = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
    write_vtk_points(&dir.join("pts.vtk"), &pts).unwrap();
    let m = read_vtk_polydata(&dir.join("pts.vtk")).unwrap();
    assert_eq!(m.vertices, pts.to_vec());
    assert_eq!(m.faces, vec![vec![0], vec![1]]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn unwritable_paths_are_errors() {
    let p = paving();
    let ball = Ball {
        center: [0.0; 3],
        radius: 1.0,
    };
    let errs = [
        write_vtk(&unwritable("a.vtk"), &p, &ALL, None).unwrap_err(),
        write_ply_boxes(&unwritable("a.ply"), &p, &ALL, None).unwrap_err(),
        write_vtk_ball(&unwritable("b.vtk"), &ball, 8, 8).unwrap_err(),
        write_ply_ball(&unwritable("b.ply"), &ball, 8, 8).unwrap_err(),
        write_vtk_points(&unwritable("p.vtk"), &[[0.0; 3]]).unwrap_err(),
    ];
    for e in errs {
        assert!(matches!(e, VizError::Write { .. }), "{e}");
        assert!(e.to_string().contains("cannot write"), "{e}");
    }
    assert!(matches!(
        read_vtk(&unwritable("a.vtk")),
        Err(VizError::Read { .. })
    ));
}

#[test]
fn bad_input_is_an_error() {
    let dir = temp_dir("bad");
    let flat = IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0)]).unwrap();
    let e = write_vtk(&dir.join("a.vtk"), &[(flat, Status::Inner, 0)], &ALL, None);
    assert!(matches!(e, Err(VizError::Input(_))));
    let empty = IntervalBox::empty(3);
    let e = write_ply_boxes(&dir.join("a.ply"), &[(empty, Status::Inner, 0)], &ALL, None);
    assert!(matches!(e, Err(VizError::Input(_))));
    let bad_ball = Ball {
        center: [f64::NAN, 0.0, 0.0],
        radius: 1.0,
    };
    assert!(write_vtk_ball(&dir.join("b.vtk"), &bad_ball, 8, 8).is_err());
    assert!(write_vtk_points(&dir.join("p.vtk"), &[[f64::INFINITY, 0.0, 0.0]]).is_err());

    std::fs::write(dir.join("junk.vtk"), "hello\n").unwrap();
    assert!(matches!(
        read_vtk(&dir.join("junk.vtk")),
        Err(VizError::Parse { .. })
    ));
    std::fs::write(
        dir.join("junk.ply"),
        "ply\nformat binary_little_endian 1.0\nend_header\n",
    )
    .unwrap();
    assert!(matches!(
        read_ply_boxes(&dir.join("junk.ply")),
        Err(VizError::Parse { .. })
    ));
    let p = paving();
    write_vtk(&dir.join("cut.vtk"), &p, &ALL, None).unwrap();
    let text = std::fs::read_to_string(dir.join("cut.vtk")).unwrap();
    std::fs::write(dir.join("cut.vtk"), &text[..text.len() / 2]).unwrap();
    assert!(matches!(
        read_vtk(&dir.join("cut.vtk")),
        Err(VizError::Parse { .. })
    ));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn progress_counts_boxes() {
    let b = IntervalBox::from_bounds(&[(0.0, 1.0), (0.0, 1.0), (0.0, 1.0)]).unwrap();
    let p = vec![(b, Status::Boundary, 9); 10_000];
    let dir = temp_dir("progress");
    let mut calls = Vec::new();
    write_ply_boxes(
        &dir.join("a.ply"),
        &p,
        &[Status::Boundary],
        Some(&mut |d, t| calls.push((d, t))),
    )
    .unwrap();
    assert_eq!(
        calls,
        vec![
            (0, 10_000),
            (4096, 10_000),
            (8192, 10_000),
            (10_000, 10_000)
        ]
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// Every face carries `uchar red, green, blue` after `class` and `depth`: the plots' colour of
/// its class (Okabe–Ito), or the one given; the file still reads back to the paving.
#[test]
fn ply_faces_carry_the_class_colours() {
    use gough_viz::ply::write_ply_boxes_colored;
    use gough_viz::{class_code, class_rgb, SINGULAR_RGB};
    let p = paving();
    let dir = temp_dir("ply-rgb");
    let path = dir.join("a.ply");
    write_ply_boxes(&path, &p, &ALL, None).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let (head, body) = text.split_once("end_header\n").unwrap();
    assert!(head.ends_with(
        "property uchar class\nproperty int depth\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
    ));
    let faces: Vec<Vec<u32>> = body
        .lines()
        .skip(8 * p.len())
        .map(|l| l.split(' ').map(|t| t.parse().unwrap()).collect())
        .collect();
    assert_eq!(faces.len(), 6 * p.len());
    for (i, f) in faces.iter().enumerate() {
        let (_, s, d) = &p[i / 6];
        assert_eq!(f.len(), 10, "{f:?}");
        assert_eq!(f[5], u32::from(class_code(*s)));
        assert_eq!(f[6], *d);
        assert_eq!([f[7], f[8], f[9]], class_rgb(*s).map(u32::from), "{s:?}");
    }
    assert_eq!(class_rgb(Status::Inner), [0x00, 0x9E, 0x73]);
    assert_eq!(class_rgb(Status::Boundary), [0xE6, 0x9F, 0x00]);
    assert_eq!(read_ply_boxes(&path).unwrap(), p);

    let sing = |_: Status| SINGULAR_RGB;
    write_ply_boxes_colored(&path, &p, &[Status::Boundary], &sing, None).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.ends_with(" 213 94 0"), "{last}");
    std::fs::remove_dir_all(dir).unwrap();
}
