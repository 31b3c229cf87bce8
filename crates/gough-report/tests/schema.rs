//! The checked-in JSON Schema of `gough-report/1` is the one the types give.

use gough_report::ReportData;
use std::path::Path;

const REGENERATE: &str = "GOUGH_UPDATE_SCHEMA=1 cargo test --release -p gough-report --test schema";

#[test]
fn checked_in_json_schema_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/schema/report.schema.json");
    let schema = schemars::schema_for!(ReportData);
    let generated = serde_json::to_string_pretty(&schema).expect("schema serialises") + "\n";
    if std::env::var_os("GOUGH_UPDATE_SCHEMA").is_some() {
        std::fs::write(&path, &generated).expect("write docs/schema/report.schema.json");
        return;
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        current == generated,
        "docs/schema/report.schema.json differs from the schema of gough_report::ReportData; \
         regenerate it with\n    {REGENERATE}"
    );
}
