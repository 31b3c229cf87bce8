use gough_core::ball::alg_c;
use gough_core::{pave, Collect, IntervalBox, Order, PaveOptions, SepFromTest, Status};
use gough_robot::msfs::{certified_msfs, MsfsOptions};
use gough_robot::{DetCubic, DetMethod, Orientation, Robot, Singularity, Workspace};
fn bx(b: [(f64, f64); 3]) -> IntervalBox {
    IntervalBox::from_bounds(&b).unwrap()
}
fn main() {
    let r = Robot::table4();
    let o = Orientation::identity();
    let ws = Workspace::new(&r, &o);
    let region = bx([(-441.92, 441.92), (-463.62, 436.98), (510.0, 530.0)]);
    let eps: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(4.0);
    let d = bx(std::array::from_fn(|k| {
        (region.get(k).inf() - 25.0, region.get(k).sup() + 25.0)
    }));
    let popts = PaveOptions {
        eps,
        order: Order::DepthFirst,
        max_boxes: None,
        time_budget: None,
        threads: 0,
    };
    let mut c = Collect::default();
    pave(&d, &SepFromTest(&ws), &popts, &mut c).unwrap();
    let sing = Singularity::new(&r, &o, DetMethod::Bernstein);
    pave(&d, &SepFromTest(&sing), &popts, &mut c).unwrap();
    let bnd: Vec<IntervalBox> = c
        .boxes
        .iter()
        .filter(|(_, s, _)| matches!(s, Status::Boundary))
        .map(|(b, _, _)| *b)
        .collect();
    let m = certified_msfs(&ws, DetCubic::new(&r, &o), &region, &MsfsOptions::default()).unwrap();
    println!("cert {:?} {} {}", m.center, m.lo, m.hi);
    for g in [
        [91.66, -52.92, 520.0],
        [-91.66, -52.92, 520.0],
        [0.0, 100.0, 520.0],
        [100.0, 0.0, 520.0],
        [0.0, -100.0, 520.0],
        [150.0, 50.0, 520.0],
        [0.0, 0.0, 520.0],
    ] {
        for h in [5.0, 10.0, 25.0] {
            let gb = bx(std::array::from_fn(|k| (g[k] - h, g[k] + h)));
            let p = alg_c(&bnd, &gb, &region, eps, 50);
            println!(
                "guess {g:?} h {h}: centre {:?} r {} iters {}",
                p.center,
                p.radius,
                p.guesses.len()
            );
        }
    }
}
