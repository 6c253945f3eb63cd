//! The harness of the binary's tests (`tests/common/cli.rs`) checked on commands that break
//! its rules: each failure is caught, and its report names what the module doc promises.

use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::common::cli::Dir;
use serde_json::json;

/// The panic message of `f`, which must panic.
fn report_of(f: impl FnOnce()) -> String {
    let payload = catch_unwind(AssertUnwindSafe(f)).expect_err("the check did not fail");
    payload
        .downcast_ref::<String>()
        .cloned()
        .expect("a formatted panic message")
}

#[test]
fn a_failed_check_reports_the_command_its_folder_and_both_streams() {
    let dir = Dir::new();
    dir.write("notes/a.txt", "x");
    let report = report_of(|| {
        dir.command().args(["validate", "missing.json"]).run_ok();
    });
    let cwd = format!("cwd: {}", dir.path().display());
    for words in [
        "expected exit code 0",
        "\"validate\" \"missing.json\"",
        cwd.as_str(),
        "notes/\n  notes/a.txt (1 bytes)\n",
        "status: exit code 2",
        "stdout:\n\n",
        "stderr:\npushrod: missing.json: ",
    ] {
        assert!(report.contains(words), "expected '{words}' in:\n{report}");
    }
}

#[test]
fn a_refusal_that_writes_or_succeeds_fails_its_check() {
    let dir = Dir::new();
    let spec = dir.write_json(
        "spec.json",
        &json!({
            "schema_version": 1, "name": "s", "objective": {"analytic_test": {}},
            "vehicle": {"a": 0.0}, "kind": "sweep",
            "variables": [{"name": "a", "path": "/a", "min": 0, "max": 0.8}],
            "sampling": {"method": "grid", "counts": {"a": 3}}
        }),
    );
    // Refused at a planted link only after the run has stored its records.
    let outside = dir.write("precious.txt", "untouched");
    dir.create_dir("o");
    std::os::unix::fs::symlink(&outside, dir.join("o/evaluations.csv")).unwrap();
    let report = report_of(|| {
        dir.command()
            .arg("run")
            .arg(&spec)
            .args(["--out", "o"])
            .run_refused();
    });
    assert!(
        report.contains("a refused command writes nothing, but in the test folder it made ")
            && report.contains("o/evaluations.jsonl"),
        "{report}"
    );
    let report = report_of(|| {
        dir.command().arg("validate").arg(&spec).run_refused();
    });
    assert!(
        report.contains("expected a refusal: exit code 2"),
        "{report}"
    );
    assert!(report.contains("status: exit code 0"), "{report}");
}
