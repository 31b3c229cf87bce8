//! The exact det J ≡ 0 test against the independent rational-arithmetic reference
//! (`data/reference/det_zero.json`, made by `scripts/reference/ref_det_zero.py`).

use gough_robot::exact::det_identically_zero;
use gough_robot::{Orientation, Robot};
use gough_test_support::reference;
use std::path::PathBuf;

#[test]
fn exact_test_agrees_with_the_rational_reference() {
    let v = reference("det_zero.json");
    let mut checked = 0;
    for c in v["cases"].as_array().expect("cases") {
        // Cases with a rational rotation that is not an Euler triple are only in the reference.
        let Some(e) = c["euler"].as_array() else {
            continue;
        };
        let e: Vec<f64> = e.iter().map(|x| x.as_f64().unwrap()).collect();
        let path: PathBuf = [
            env!("CARGO_MANIFEST_DIR"),
            "..",
            "..",
            c["robot"].as_str().unwrap(),
        ]
        .iter()
        .collect();
        let robot = Robot::from_file(&path).expect("robot");
        let o = Orientation::from_euler_deg(e[0], e[1], e[2]).unwrap();
        let want = c["identically_zero"].as_bool().unwrap();
        assert_eq!(
            det_identically_zero(&robot, &o),
            Some(want),
            "{}",
            c["case"]
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
}
