//! The certified MSFS search evaluates batches of centre boxes on several threads: its report
//! (bracket bits, centre, box counts, constraints) is the same for 1, 2 and 3 threads, at one
//! orientation with and without an active singularity, over an orientation set, for a family
//! of robots and with pose limits (also when a box budget ends the search). Only the timing
//! and the thread count may differ.

use gough_core::Flow;
use gough_robot::model::MsfsReportRun;
use gough_robot::msfs::MsfsState;
use gough_robot::{Model, MsfsOptions, MsfsReport, Orientation, OrientationSet, Robot, SetMode};
use serde_json::Value;

const FAMILY: &str = include_str!("../../../robots/table4-tolerances.toml");
const JOINTS: &str = include_str!("../../../robots/table4-joints.toml");
const LEGS: &str = include_str!("../../../robots/table4-legs.toml");

/// The report as JSON, without the fields that depend on the run (time, threads).
fn comparable(r: &MsfsReport) -> Value {
    let mut v = serde_json::to_value(r).unwrap();
    let o = v.as_object_mut().unwrap();
    assert!(o.remove("elapsed_s").is_some());
    assert!(o.remove("threads").is_some());
    v
}

/// The reports on 1, 2 and 3 threads agree; the one-thread report.
fn same_on_threads(m: &Model, opts: &MsfsOptions) -> Value {
    let runs: Vec<Value> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            let r = m
                .msfs(&MsfsOptions {
                    threads,
                    ..opts.clone()
                })
                .unwrap();
            assert_eq!(r.threads, threads);
            comparable(&r)
        })
        .collect();
    for (k, r) in runs.iter().enumerate().skip(1) {
        assert_eq!(&runs[0], r, "{} threads", k + 1);
    }
    runs[0].clone()
}

fn radius(v: &Value) -> (f64, f64) {
    let r = &v["radius"];
    (r["lo"].as_f64().unwrap(), r["hi"].as_f64().unwrap())
}

#[test]
fn table4_identity_is_the_same_on_any_thread_count() {
    let m = Model::new(Robot::table4(), Orientation::identity(), None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    let (lo, hi) = radius(&v);
    assert!(v["converged"].as_bool().unwrap());
    assert!(lo <= hi && hi - lo <= 1e-6, "[{lo}, {hi}]");
    assert!(v["center_boxes"].as_u64().unwrap() > 10);
}

#[test]
fn an_active_singularity_is_the_same_on_any_thread_count() {
    let o = Orientation::from_euler_deg(30.0, -40.0, 30.0).unwrap();
    let m = Model::new(Robot::table4(), o, None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    assert!(v["converged"].as_bool().unwrap());
    assert!(v["active"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "singularity"));
}

#[test]
fn an_orientation_set_is_the_same_on_any_thread_count() {
    let set = OrientationSet::tilt_torsion(2.0, [0.0, 0.0]).unwrap();
    let m = Model::with_orientation_set(Robot::table4(), set, SetMode::Total, None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    let (lo, hi) = radius(&v);
    assert!(v["converged"].as_bool().unwrap());
    assert!(lo > 0.0 && hi - lo <= 1e-6, "[{lo}, {hi}]");
}

#[test]
fn a_family_is_the_same_on_any_thread_count() {
    let robot = Robot::from_toml_str(FAMILY).unwrap();
    let m = Model::new(robot, Orientation::identity(), None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    let (lo, hi) = radius(&v);
    assert!(lo > 0.0 && lo <= hi, "[{lo}, {hi}]");
}

#[test]
fn a_family_over_a_set_is_the_same_on_any_thread_count() {
    let robot = Robot::from_toml_str(FAMILY).unwrap();
    let set = OrientationSet::parse_euler_range("-2:2,-2:2,-2:2").unwrap();
    let m = Model::with_orientation_set(robot, set, SetMode::Total, None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    let (lo, hi) = radius(&v);
    assert!(v["converged"].as_bool().unwrap());
    assert!(lo > 0.0 && hi - lo <= 1e-6, "[{lo}, {hi}]");
}

#[test]
fn joint_limits_are_the_same_on_any_thread_count() {
    let robot = Robot::from_toml_str(JOINTS).unwrap();
    let m = Model::new(robot, Orientation::identity(), None).unwrap();
    let v = same_on_threads(&m, &MsfsOptions::default());
    assert!(v["converged"].as_bool().unwrap());
}

/// Interference at one orientation and joint limits over a set, each ended by the box budget:
/// the budget is counted alike on any thread count.
#[test]
fn budgeted_limited_searches_are_the_same_on_any_thread_count() {
    let opts = MsfsOptions {
        max_boxes: 300,
        ..MsfsOptions::default()
    };
    let robot = Robot::from_toml_str(LEGS).unwrap();
    let m = Model::new(robot, Orientation::identity(), None).unwrap();
    let v = same_on_threads(&m, &opts);
    assert!(!v["converged"].as_bool().unwrap());
    assert!((300..302).contains(&v["center_boxes"].as_u64().unwrap()));
    let robot = Robot::from_toml_str(JOINTS).unwrap();
    let set = OrientationSet::tilt_torsion(1.0, [0.0, 0.0]).unwrap();
    let m = Model::with_orientation_set(robot, set, SetMode::Total, None).unwrap();
    let v = same_on_threads(&m, &opts);
    assert!(!v["converged"].as_bool().unwrap());
    let (lo, hi) = radius(&v);
    assert!(lo <= hi, "[{lo}, {hi}]");
}

/// A search on two threads suspended every few hundred batches and resumed from its state
/// (through JSON, witnesses and proof counters included) gives the one-thread report.
#[test]
fn a_resumed_search_on_two_threads_is_the_uninterrupted_one() {
    let o = Orientation::from_euler_deg(30.0, -40.0, 30.0).unwrap();
    let m = Model::new(Robot::table4(), o, None).unwrap();
    let whole = comparable(
        &m.msfs(&MsfsOptions {
            threads: 1,
            ..MsfsOptions::default()
        })
        .unwrap(),
    );
    let opts = MsfsOptions {
        threads: 2,
        ..MsfsOptions::default()
    };
    let mut resume: Option<MsfsState> = None;
    let mut suspensions = 0;
    let mut witnesses = 0;
    let pieces = loop {
        let mut calls = 0;
        let run = m
            .msfs_resumable(&opts, resume.take(), None, &mut |_| {
                calls += 1;
                if calls > 300 {
                    Flow::Suspend
                } else {
                    Flow::Continue
                }
            })
            .unwrap();
        match run {
            MsfsReportRun::Finished(r) => break comparable(&r),
            MsfsReportRun::Suspended(st) => {
                let text = serde_json::to_string(&st).unwrap();
                let back: MsfsState = serde_json::from_str(&text).unwrap();
                assert_eq!(back, st);
                witnesses = witnesses.max(back.problem.witnesses.len());
                resume = Some(back);
                suspensions += 1;
            }
        }
    };
    assert!(suspensions >= 3, "{suspensions}");
    assert!(witnesses > 0, "the search added no witness");
    assert_eq!(whole, pieces);
}
