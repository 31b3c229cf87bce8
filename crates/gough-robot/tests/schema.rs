//! The JSON Schemas under `docs/schema/` are generated from the result types; this test fails
//! when a checked-in schema differs from the generated one. Regenerate with
//! `GOUGH_WRITE_SCHEMA=1 cargo test --release -p gough-robot --test schema`.

use gough_robot::{MsfsReport, OrientationWsReport, Paving};
use std::path::PathBuf;

fn check(name: &str, schema: schemars::Schema) {
    let text = serde_json::to_string_pretty(&schema).expect("schema serialises") + "\n";
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "docs",
        "schema",
        name,
    ]
    .iter()
    .collect();
    if std::env::var_os("GOUGH_WRITE_SCHEMA").is_some() {
        std::fs::write(&path, &text).expect("write schema");
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == text,
        "{} is out of date: run GOUGH_WRITE_SCHEMA=1 cargo test --release -p gough-robot --test schema",
        path.display()
    );
}

#[test]
fn paving_schema_is_current() {
    check("paving.schema.json", schemars::schema_for!(Paving));
}

#[test]
fn msfs_schema_is_current() {
    check("msfs.schema.json", schemars::schema_for!(MsfsReport));
}

#[test]
fn orientation_schema_is_current() {
    check(
        "orientation.schema.json",
        schemars::schema_for!(OrientationWsReport),
    );
}
