//! The CLI's JSON files are the serialised library results: they read back into the typed
//! structs, and the values agree with a library call on the same inputs.

mod support;
use gough_core::Status;
use gough_robot::{
    parse_region, Model, MsfsOptions, MsfsReport, MsfsResult, Orientation, PavedBox, Paving,
    PavingOptions, PavingTarget, Robot, WorkspaceMethod,
};
use support::{code, gough};

fn read<T: serde::de::DeserializeOwned>(p: &std::path::Path) -> T {
    let text = std::fs::read_to_string(p).expect("output file written");
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{} does not read back: {e}", p.display()))
}

#[test]
fn workspace_file_reads_back_as_the_library_paving() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ws.json");
    let region = "-150:150,-150:150,400:560";
    let o = gough(&[
        "workspace",
        "--quiet",
        "--eps",
        "8",
        "--region",
        region,
        "--euler",
        "5,0,0",
        "--threads",
        "1",
        "-o",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0);
    let file: Paving = read(&f);
    let model = Model::new(
        Robot::table4(),
        Orientation::from_euler_deg(5.0, 0.0, 0.0).unwrap(),
        Some(parse_region(region).unwrap()),
    )
    .unwrap();
    let opts = PavingOptions {
        eps: 8.0,
        threads: 1,
        ..PavingOptions::new(PavingTarget::Workspace(WorkspaceMethod::Contract))
    };
    let lib = model
        .paving(&opts, false, &mut gough_core::Discard)
        .unwrap();
    let records = |p: &Paving| -> Vec<PavedBox> {
        p.boxes
            .iter()
            .map(|(b, s, d)| PavedBox::new(b, *s, *d))
            .collect()
    };
    assert_eq!(
        records(&file),
        records(&lib),
        "same boxes, same order, bit for bit"
    );
    let (mut a, mut b) = (file.report.clone(), lib.report.clone());
    a.elapsed_s = 0.0;
    b.elapsed_s = 0.0;
    assert_eq!(a, b);
    assert_eq!(file.report.threads, 1, "threads records what ran");
    assert!(file.boxes.iter().all(|(_, s, _)| *s != Status::Outer));
}

#[test]
fn msfs_file_reads_back_and_uses_center_spelling() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("m.json");
    let o = gough(&["msfs", "--quiet", "-o", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0);
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.contains("\"center_boxes\"") && !text.contains("centre_boxes"));
    let file: MsfsReport = read(&f);
    let lib = Model::new(Robot::table4(), Orientation::identity(), None)
        .unwrap()
        .msfs(&MsfsOptions::default())
        .unwrap();
    let (MsfsResult::Certified(a), MsfsResult::Certified(b)) = (&file.result, &lib.result) else {
        panic!("certified results expected");
    };
    assert_eq!(a, b);
    assert_eq!(file.robot, lib.robot);
    assert_eq!(file.region, lib.region);
    let r = file.radius().unwrap();
    // Independent reference r* = 24.999852981695994 (data/reference/msfs.json, case a).
    assert!(r.lo <= 24.999852981695994 && 24.999852981695994 <= r.hi.unwrap());
}
