//! The det J cubic against direct determinants, and its range enclosures against samples.

use gough_core::{point, IntervalBox};
use gough_robot::kin::{det6, det6_lu, jacobian};
use gough_robot::{DetCubic, DetMethod, Orientation, Robot, Singularity};
use proptest::prelude::*;

fn orientations() -> Vec<Orientation> {
    vec![
        Orientation::identity(),
        Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap(),
        Orientation::from_euler_deg(0.0, 0.0, 30.0).unwrap(),
        Orientation::from_euler_deg(20.0, -15.0, 40.0).unwrap(),
    ]
}

#[test]
fn identity_det_is_k_z_minus_60_2_cubed() {
    let r = Robot::table4();
    let c = DetCubic::new(&r, &Orientation::identity());
    let k = c.coeff(0, 0, 3);
    // K = 706044618580470637356/30517578125 * 125 (from the exact rational expansion).
    let k_exact = 706044618580470637356.0 / 30517578125.0 * 125.0;
    assert!(
        (k.mid() / k_exact - 1.0).abs() < 1e-12,
        "{k:?} vs {k_exact}"
    );
    assert!((k.mid() - 2.892e12).abs() < 1e9);
    // Only z-terms: K (z − 60.2)^3.
    for (i, j, kk) in [
        (1, 0, 0),
        (0, 1, 0),
        (1, 1, 0),
        (2, 0, 0),
        (1, 0, 1),
        (0, 2, 1),
        (3, 0, 0),
    ] {
        let v = c.coeff(i, j, kk);
        assert!(
            v.mag() < 1e-6 * k.mid(),
            "coefficient x^{i} y^{j} z^{kk} = {v:?}"
        );
    }
    let c2 = c.coeff(0, 0, 2);
    assert!((c2.mid() / (-3.0 * 60.2 * k_exact) - 1.0).abs() < 1e-9);
}

#[test]
fn cubic_matches_lu_determinants() {
    let r = Robot::table4();
    let mut rng = 12345u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for o in orientations() {
        let c = DetCubic::new(&r, &o);
        let q = o.mid();
        for _ in 0..200 {
            let p = [
                300.0 * next() - 150.0,
                300.0 * next() - 150.0,
                560.0 * next(),
            ];
            let lu = det6_lu(&jacobian(&r, &q, p));
            let cu = c.eval_f64(p);
            let scale = 1e22; // size of the products in the expansion
            assert!(
                (lu - cu).abs() < 1e-9 * scale,
                "{} at {p:?}: lu {lu} cubic {cu}",
                o.label
            );
            // The rigorous enclosure at the point meets the exact-expansion interval det.
            let e = c.eval_point(p);
            let d = det6(&jacobian(&r, &o.q, p.map(point)));
            assert!(!e.intersection(d).is_empty(), "{e:?} {d:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Every method's enclosure over a box contains the certified value at sampled points.
    #[test]
    fn enclosures_contain_samples(
        lo in prop::array::uniform3(-150.0f64..150.0),
        w in prop::array::uniform3(0.01f64..40.0),
        t in prop::array::uniform3(0.0f64..1.0),
        which in 0usize..4,
    ) {
        let r = Robot::table4();
        let o = &orientations()[which];
        let lo = [lo[0], lo[1], lo[2] + 250.0];
        let b = IntervalBox::from_bounds(&[(lo[0], lo[0] + w[0]), (lo[1], lo[1] + w[1]), (lo[2], lo[2] + w[2])]).unwrap();
        let p = [lo[0] + t[0] * w[0], lo[1] + t[1] * w[1], lo[2] + t[2] * w[2]];
        let at = DetCubic::new(&r, o).eval_point(p);
        let lu = det6_lu(&jacobian(&r, &o.mid(), p));
        for m in [DetMethod::Paper, DetMethod::Natural, DetMethod::Centered, DetMethod::Bernstein] {
            let s = Singularity::new(&r, o, m);
            let e = s.enclose(&b);
            prop_assert!(e.inf() <= at.sup() && at.inf() <= e.sup(), "{m:?} {e:?} misses {at:?}");
            prop_assert!(e.inf() <= lu + 1e-9 * 1e22 && lu - 1e-9 * 1e22 <= e.sup());
        }
    }
}

#[test]
fn bernstein_is_tighter_than_natural() {
    let r = Robot::table4();
    let o = Orientation::from_euler_deg(10.0, 5.0, 0.0).unwrap();
    let c = DetCubic::new(&r, &o);
    let b = IntervalBox::from_bounds(&[(-10.0, 10.0), (20.0, 40.0), (500.0, 520.0)]).unwrap();
    let n = c.enclose_natural(&b).wid();
    let ce = c.enclose_centered(&b).wid();
    let be = c.enclose_bernstein(&b).wid();
    assert!(
        be < ce && ce < n,
        "bernstein {be} centered {ce} natural {n}"
    );
}
