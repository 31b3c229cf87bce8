//! det J against independent high-precision values (data/reference/det_samples.json).

use gough_test_support::reference;

use gough_core::{IntervalBox, Test, Verdict};
use gough_robot::kin::{det6_lu, jacobian};
use gough_robot::{DetCubic, DetMethod, Orientation, Robot, Singularity};
use serde_json::Value;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

const METHODS: [DetMethod; 4] = [
    DetMethod::Paper,
    DetMethod::Natural,
    DetMethod::Centered,
    DetMethod::Bernstein,
];

#[test]
fn det_samples_match_certified_enclosures() {
    let j = reference("det_samples.json");
    assert_eq!(j["robot"], "table4");
    let r = Robot::table4();
    let cases = j["cases"].as_array().expect("cases");
    assert!(cases.len() >= 2);
    let (mut decided, mut total) = (0usize, 0usize);
    for case in cases {
        let e: Vec<f64> = case["euler"].as_array().unwrap().iter().map(num).collect();
        let o = Orientation::from_euler_deg(e[0], e[1], e[2]).unwrap();
        let cubic = DetCubic::new(&r, &o);
        let sing: Vec<Singularity> = METHODS
            .iter()
            .map(|&m| Singularity::new(&r, &o, m))
            .collect();
        let pts = case["points"].as_array().unwrap();
        assert!(!pts.is_empty());
        for (i, p) in pts.iter().enumerate() {
            let p = [0, 1, 2].map(|k| num(&p[k]));
            let det = num(&case["det"][i]);
            // The string has 30 digits: it agrees with the f64 value.
            let s: f64 = case["det_str"][i].as_str().unwrap().parse().unwrap();
            assert!((s - det).abs() <= 1e-15 * det.abs());
            // The reference robot is the decimal one; ours holds the nearest binary64 values
            // (relative change ≤ 2^-53 per datum, det is multilinear in the six rows), so allow
            // 1e-15 of the Hadamard bound.
            let h = num(&case["hadamard_bound"][i]);
            assert!(h >= det.abs());
            let tol = 1e-15 * h;
            let at = cubic.eval_point(p);
            assert!(
                at.inf() <= det + tol && det - tol <= at.sup(),
                "{} at {p:?}: enclosure {at:?} vs reference {det}",
                o.label
            );
            let lu = det6_lu(&jacobian(&r, &o.mid(), p));
            assert!(
                (lu - det).abs() <= 1e-3 * tol,
                "{}: LU {lu} vs {det}",
                o.label
            );
            // Small boxes around the point: every method's enclosure contains the value and
            // its verdict never contradicts the sign.
            let b = IntervalBox::from_bounds(&p.map(|v| (v - 1e-3, v + 1e-3))).unwrap();
            let pt = IntervalBox::from_bounds(&p.map(|v| (v, v))).unwrap();
            for s in &sing {
                let en = s.enclose(&b);
                assert!(
                    en.inf() <= det + tol && det - tol <= en.sup(),
                    "{:?} {}: {en:?} misses {det} at {p:?}",
                    s.method,
                    o.label
                );
                for x in [&b, &pt] {
                    let v = s.test(x);
                    if det.abs() > tol {
                        let wrong = if det > 0.0 {
                            Verdict::Outer
                        } else {
                            Verdict::Inner
                        };
                        assert_ne!(v, wrong, "{:?} {} at {p:?}", s.method, o.label);
                    }
                    total += 1;
                    decided += usize::from(v != Verdict::Boundary);
                }
            }
        }
    }
    // Away from det J = 0 the tests decide almost every sample.
    assert!(decided * 10 >= total * 9, "{decided} of {total} decided");
}
