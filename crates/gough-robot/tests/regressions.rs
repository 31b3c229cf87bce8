//! Regression tests for certification holes found in review.

use gough_core::{IntervalBox, Test, Verdict};
use gough_robot::{DetCubic, Orientation, Robot, Workspace, WorkspaceMethod};

/// An f64 overflow followed by 0·∞ made NaN coefficients that the f64 Bernstein range skipped.
#[test]
fn bernstein_range_survives_overflow() {
    let r = Robot::table4();
    let o = Orientation::from_euler_deg(10.0, 5.0, 3.0).unwrap();
    let c = DetCubic::new(&r, &o);
    for b in [
        [(0.0, 1e300), (0.0, 0.0), (0.0, 0.0)],
        [(0.0, 1e300), (0.0, 1.0), (0.0, 1.0)],
    ] {
        let bx = IntervalBox::from_bounds(&b).unwrap();
        let e = c.bernstein_range(&bx);
        for x in [0.0, 1.0, 1e5, 1e10, 1e20] {
            let v = c.eval_point([x, b[1].1, b[2].1]);
            assert!(
                e.inf() <= v.sup() && v.inf() <= e.sup(),
                "x = {x}: {v:?} not in {e:?}"
            );
        }
    }
}

/// Inner claims must use the stroke range rounded inward: here ρ₁² = 2 < 1.4142135623730951².
#[test]
fn inner_claims_use_inward_rounded_strokes() {
    let mut toml = String::from("name = \"edge\"\n");
    toml.push_str("[[legs]]\nbase = [0.0, 0.0, 0.0]\nplatform = [1.0, 1.0, 0.0]\nstroke = [1.4142135623730951, 3.0]\n");
    for i in 1..6 {
        let x = 10.0 * i as f64;
        toml.push_str(&format!(
            "[[legs]]\nbase = [{x}, 0.0, 0.0]\nplatform = [{x}, 2.0, 0.0]\nstroke = [1.0, 3.0]\n"
        ));
    }
    let robot = Robot::from_toml_str(&toml).unwrap();
    let ws = Workspace::new(&robot, &Orientation::identity());
    let p = IntervalBox::from_bounds(&[(0.0, 0.0); 3]).unwrap();
    assert_ne!(ws.test(&p), Verdict::Inner);
    assert_ne!(ws.contains_point([0.0, 0.0, 0.0]), Some(true));
    // The separator may not claim the point inside either.
    let sep = ws.separator(WorkspaceMethod::Contract);
    let (xin, _) = sep.separate(&p);
    assert!(
        xin.contains_point(&[0.0, 0.0, 0.0]),
        "point claimed inside: x_in = {xin}"
    );
}
