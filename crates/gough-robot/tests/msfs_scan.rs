//! The certified MSFS against the independent orientation scan (`data/reference/msfs_scan.json`):
//! 42 orientations of Table IV, the reference value found by sampling and local optimisation.

use gough_robot::msfs::{certified_msfs, MsfsOptions};
use gough_robot::{Model, Orientation, Robot};

#[test]
fn certified_brackets_contain_the_scan_references() {
    let v = gough_test_support::reference("msfs_scan.json");
    let robot = Robot::table4();
    let mut seen = std::collections::HashSet::new();
    let mut checked = 0;
    for row in v["tilt_scan"].as_array().expect("tilt_scan") {
        let e: Vec<f64> = row["euler"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        if !seen.insert(format!("{e:?}")) {
            continue;
        }
        let r_ref = row["r_star"].as_f64().unwrap();
        let o = Orientation::from_euler_deg(e[0], e[1], e[2]).unwrap();
        let model = Model::new(robot.clone(), o, None).unwrap();
        let m = certified_msfs(
            model.workspace(),
            model.cubic().clone(),
            model.region(),
            &MsfsOptions::default(),
        )
        .unwrap();
        assert!(m.converged, "{e:?}: not converged");
        // The reference is rounded to 1e-7; allow that on both sides.
        assert!(
            m.lo <= r_ref + 1e-6 && r_ref - 1e-6 <= m.hi,
            "{e:?}: reference {r_ref} outside [{}, {}]",
            m.lo,
            m.hi
        );
        assert!(m.hi - m.lo <= 1e-6);
        let sing_ref = row["singularity_active"].as_bool().unwrap();
        let sing = m
            .active
            .iter()
            .any(|a| matches!(a, gough_robot::msfs::Active::Singularity { .. }));
        assert_eq!(sing, sing_ref, "{e:?}: singular constraint active");
        checked += 1;
    }
    assert!(checked >= 30, "only {checked} orientations checked");
}
