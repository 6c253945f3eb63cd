//! `pushrod case DIR N`: a stored case simulated again with full outputs gives the stored
//! metrics, its exported vehicle file simulates to them too, and bad requests are refused.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::{Value, json};

use crate::common::root;

fn pushrod(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pushrod"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(output: &Output) -> String {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn refused(output: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "'{needle}' not in: {err}");
}

/// A 3-case spring sweep of a copy of the paper vehicle (`dir/vehicle.json`), run into
/// `dir/run`.
fn sweep(dir: &Path) -> std::path::PathBuf {
    let base = root().join("studies/base");
    for f in ["peugeot307_paper.json", "tire_205_60R15.tir"] {
        std::fs::copy(base.join(f), dir.join(f)).unwrap();
    }
    let spec = json!({
        "schema_version": 1, "name": "case_test", "kind": "sweep",
        "vehicle": "peugeot307_paper.json",
        "variables": [{"name": "spring", "path": "/spring/rate_n_per_m",
                       "values": [30000, 40000, 50000]}],
        "sampling": {"method": "grid"},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"]
    });
    let path = dir.join("spec.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let out = dir.join("run");
    ok(&pushrod(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    out
}

fn margin_of(metrics_json: &Path) -> f64 {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(metrics_json).unwrap()).unwrap();
    v["metrics"]["wheel_lift_margin"].as_f64().unwrap()
}

#[test]
fn a_case_reruns_and_exports_to_its_stored_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let run = sweep(dir.path());
    let stored: Value = std::fs::read_to_string(run.join("evaluations.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .find(|r| r["case"] == 2)
        .unwrap();
    let stored_margin = stored["metrics"]["wheel_lift_margin"].as_f64().unwrap();
    let (out, export) = (dir.path().join("case2"), dir.path().join("case2.json"));
    let text = ok(&pushrod(&[
        "case",
        run.to_str().unwrap(),
        "2",
        "--out",
        out.to_str().unwrap(),
        "--export",
        export.to_str().unwrap(),
    ]));
    assert!(text.contains("outputs in"), "{text}");
    assert_eq!(margin_of(&out.join("metrics.json")), stored_margin);
    assert!(out.join("timeseries.csv").exists());
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["overrides"], json!(["/spring/rate_n_per_m=50000"]));
    // The exported file stands on its own, in another folder (its tire path is absolute).
    let moved = dir.path().join("elsewhere");
    std::fs::create_dir(&moved).unwrap();
    std::fs::rename(&export, moved.join("v.json")).unwrap();
    let again = dir.path().join("again");
    ok(&pushrod(&[
        "simulate",
        moved.join("v.json").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]));
    assert_eq!(margin_of(&again.join("metrics.json")), stored_margin);
    // The same export again needs --force.
    let export = moved.join("v.json");
    refused(
        &pushrod(&[
            "case",
            run.to_str().unwrap(),
            "2",
            "--export",
            export.to_str().unwrap(),
        ]),
        "--force",
    );
}

#[test]
fn bad_case_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = sweep(dir.path());
    let r = run.to_str().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    refused(&pushrod(&["case", r, "7", "--out", out]), "no case 7");
    refused(&pushrod(&["case", r, "1"]), "--out DIR");
    refused(
        &pushrod(&["case", dir.path().to_str().unwrap(), "1", "--out", out]),
        "study.json",
    );
    // The spec file may change after the run (the run keeps its own copy); the vehicle may
    // not: the case would not be the one that ran.
    std::fs::write(dir.path().join("spec.json"), "{}").unwrap();
    ok(&pushrod(&["case", r, "1", "--out", out]));
    let vehicle = dir.path().join("peugeot307_paper.json");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&vehicle).unwrap()).unwrap();
    doc["damper"]["coefficient_n_s_per_m"] = json!(2500);
    std::fs::write(&vehicle, doc.to_string()).unwrap();
    let other = dir.path().join("y");
    refused(
        &pushrod(&["case", r, "1", "--out", other.to_str().unwrap()]),
        "changed since the run",
    );
    assert!(!other.exists());
}
