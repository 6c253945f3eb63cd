//! `pushrod case DIR N`: a stored case simulated again with full outputs gives the stored
//! metrics, its exported vehicle file simulates to them too, and bad requests are refused.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::common::cli::Dir;

/// `pushrod ARGS…` in the test folder, which must be refused with `needle` in its message.
fn refused(dir: &Dir, args: &[&str], needle: &str) {
    let err = dir.command().args(args).run_refused();
    assert!(err.contains(needle), "'{needle}' not in: {err}");
}

/// A 3-case spring sweep of a copy of the paper vehicle (`peugeot307_paper.json` in the
/// test folder), run into the folder's `run`.
fn sweep(dir: &Dir) -> PathBuf {
    for f in ["peugeot307_paper.json", "tire_205_60R15.tir"] {
        dir.copy(&format!("studies/base/{f}"));
    }
    let spec = json!({
        "schema_version": 1, "name": "case_test", "kind": "sweep",
        "vehicle": "peugeot307_paper.json",
        "variables": [{"name": "spring", "path": "/spring/rate_n_per_m",
                       "values": [30000, 40000, 50000]}],
        "sampling": {"method": "grid"},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"]
    });
    let path = dir.write("spec.json", spec.to_string());
    let out = dir.join("run");
    dir.command()
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .run_ok();
    out
}

fn margin_of(metrics_json: &Path) -> f64 {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(metrics_json).unwrap()).unwrap();
    v["metrics"]["wheel_lift_margin"].as_f64().unwrap()
}

#[test]
fn a_case_reruns_and_exports_to_its_stored_metrics() {
    let dir = Dir::new();
    let run = sweep(&dir);
    let stored: Value = std::fs::read_to_string(run.join("evaluations.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .find(|r| r["case"] == 2)
        .unwrap();
    let stored_margin = stored["metrics"]["wheel_lift_margin"].as_f64().unwrap();
    let (out, export) = (dir.join("case2"), dir.join("case2.json"));
    let text = dir
        .command()
        .arg("case")
        .arg(&run)
        .arg("2")
        .arg("--out")
        .arg(&out)
        .arg("--export")
        .arg(&export)
        .run_ok();
    assert!(text.contains("outputs in"), "{text}");
    assert_eq!(margin_of(&out.join("metrics.json")), stored_margin);
    assert!(out.join("timeseries.csv").exists());
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["overrides"], json!(["/spring/rate_n_per_m=50000"]));
    // The exported file stands on its own, in another folder (its tire path is absolute).
    let moved = dir.join("elsewhere");
    std::fs::create_dir(&moved).unwrap();
    std::fs::rename(&export, moved.join("v.json")).unwrap();
    let again = dir.join("again");
    dir.command()
        .arg("simulate")
        .arg(moved.join("v.json"))
        .arg("--out")
        .arg(&again)
        .run_ok();
    assert_eq!(margin_of(&again.join("metrics.json")), stored_margin);
    // The same export again needs --force.
    let export = moved.join("v.json");
    let run = run.to_str().unwrap();
    let export = export.to_str().unwrap();
    refused(&dir, &["case", run, "2", "--export", export], "--force");
}

#[test]
fn bad_case_requests_are_refused() {
    let dir = Dir::new();
    let run = sweep(&dir);
    let r = run.to_str().unwrap();
    let out = dir.join("x");
    let out = out.to_str().unwrap();
    refused(&dir, &["case", r, "7", "--out", out], "no case 7");
    refused(&dir, &["case", r, "1"], "--out DIR");
    let here = dir.path().to_str().unwrap();
    refused(&dir, &["case", here, "1", "--out", out], "study.json");
    // The spec file may change after the run (the run keeps its own copy); the vehicle may
    // not: the case would not be the one that ran.
    dir.write("spec.json", "{}");
    dir.command().args(["case", r, "1", "--out", out]).run_ok();
    let mut doc = dir.read_json("peugeot307_paper.json");
    doc["damper"]["coefficient_n_s_per_m"] = json!(2500);
    dir.write("peugeot307_paper.json", doc.to_string());
    let other = dir.join("y");
    refused(
        &dir,
        &["case", r, "1", "--out", other.to_str().unwrap()],
        "changed since the run",
    );
    assert!(!other.exists());
}
