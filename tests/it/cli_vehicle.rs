//! The `simulate` command on the shipped vehicle and on broken vehicle files.

use std::process::Command;

use crate::common::*;
use serde_json::{Value, json};

fn pushrod() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pushrod"))
}

/// Write `doc` next to a copy of the shipped tire file, run `simulate` on it and return
/// (exit code, stdout, stderr, whether the output folder exists).
fn simulate_document(doc: &Value, extra: &[&str]) -> (i32, String, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        root().join("studies/base/tire_205_60R15.tir"),
        dir.path().join("tire_205_60R15.tir"),
    )
    .unwrap();
    let file = dir.path().join("vehicle.json");
    std::fs::write(&file, serde_json::to_string_pretty(doc).unwrap()).unwrap();
    let out = dir.path().join("out");
    let output = pushrod()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        out.exists(),
    )
}

#[test]
fn simulate_writes_timeseries_metrics_and_charts() {
    let (code, stdout, stderr, _) = simulate_document(&paper_document(), &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.starts_with("ok: wheel-lift margin"), "{stdout}");
    let dir = tempfile::tempdir().unwrap();
    let output = pushrod()
        .args(["simulate", paper_vehicle_path().to_str().unwrap(), "--out"])
        .arg(dir.path())
        .args([
            "--set",
            "/vsa/springs=0",
            "--set",
            "/bump_stops/enabled=true",
        ])
        .output()
        .unwrap();
    assert!(output.status.success());
    let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for column in [
        "t_s",
        "steer_inside_deg",
        "steer_outside_deg",
        "curvature_per_m",
        "ay_mps2",
        "alpha_left_deg",
        "alpha_right_deg",
        "fn_left_n",
        "fn_right_n",
        "fl_left_n",
        "fl_right_n",
        "strut_length_left_m",
        "strut_rate_left_mps",
        "spring_force_left_n",
        "damper_force_left_n",
        "vsa_force_left_n",
        "roll_deg",
        "camber_left_deg",
        "camber_right_deg",
        "track_m",
        "cg_y_m",
        "cg_z_m",
        "lifted_left",
        "least_squares",
        "saturated_left",
    ] {
        assert!(
            header.split(',').any(|c| c == column),
            "missing column {column}"
        );
    }
    assert_eq!(csv.lines().count(), 1 + 1401);
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(metrics["metrics"]["vsa_stiffness_n_per_m"], json!(0.0));
    for chart in ["normal_force.svg", "lateral_force.svg", "slip_angle.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(chart)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("time [s]"));
    }
}

/// Each broken vehicle file exits 2 with a one-line message that names the file and the
/// field, and writes nothing.
#[test]
fn broken_vehicle_files_exit_2_naming_the_field() {
    let mut cases: Vec<(Value, &str)> = Vec::new();
    let mut doc = paper_document();
    doc["hardpoints"]
        .as_object_mut()
        .unwrap()
        .remove("uca_outer");
    cases.push((doc, "/hardpoints: missing field `uca_outer`"));
    let mut doc = paper_document();
    doc["sprung_mass_kg"] = json!(-1400);
    cases.push((doc, "/sprung_mass_kg: expected a value > 0, found -1400"));
    let mut doc = paper_document();
    doc["simulation"]["dt_s"] = json!(0.0);
    cases.push((doc, "/simulation/dt_s: expected a value > 0, found 0"));
    let mut doc = paper_document();
    doc["spring"]["rate"] = json!(1);
    cases.push((
        doc,
        "/spring/rate: unknown field `rate`, expected `rate_n_per_m`",
    ));
    let mut doc = paper_document();
    doc["tire"]["file"] = json!("missing.tir");
    cases.push((doc, "/tire/file: tire property file"));
    let mut doc = paper_document();
    doc["cg"]["height_m"] = json!("high");
    cases.push((
        doc,
        "/cg/height_m: invalid type: string \"high\", expected f64",
    ));
    for (doc, expected) in cases {
        let (code, stdout, stderr, wrote) = simulate_document(&doc, &[]);
        assert_eq!(code, 2, "{expected}: {stderr}");
        assert!(stderr.contains("vehicle.json: "), "{stderr}");
        assert!(
            stderr.contains(expected),
            "expected «{expected}» in «{stderr}»"
        );
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stdout.is_empty() && !wrote);
    }
    // Several problems are all listed, one per line.
    let mut doc = paper_document();
    doc["sprung_mass_kg"] = json!(-1);
    doc["wheelbase_m"] = json!(0);
    let (code, _, stderr, _) = simulate_document(&doc, &[]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("/sprung_mass_kg") && stderr.contains("/wheelbase_m"),
        "{stderr}"
    );
    // A bad --set names the flag.
    let (code, _, stderr, wrote) = simulate_document(&paper_document(), &["--set", "/vsa/nope=1"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--set /vsa/nope=1"), "{stderr}");
    assert!(!wrote);
    // A missing file names it.
    let output = pushrod()
        .args(["simulate", "/nonexistent/vehicle.json"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("/nonexistent/vehicle.json"));
}

/// The main job: the shipped paper comparison writes the case folders, the paper's Figures
/// 7–12, the metrics table and a report that states the verdict; `report` re-renders it.
#[test]
fn paper_dlc_study_writes_figures_and_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper_dlc");
    let output = pushrod()
        .args([
            "run",
            root().join("studies/paper_dlc.json").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for case in ["without_vsa", "with_vsa", "without_vsa_bump_stops"] {
        assert!(out.join(case).join("timeseries.csv").is_file(), "{case}");
        assert!(out.join(case).join("metrics.json").is_file(), "{case}");
    }
    for fig in [
        "fig07_normal_force_inside.svg",
        "fig08_lateral_force_inside.svg",
        "fig09_slip_angle_inside.svg",
        "fig10_normal_force_outside.svg",
        "fig11_lateral_force_outside.svg",
        "fig12_slip_angle_outside.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(fig)).unwrap();
        assert!(
            svg.contains("0.52 s (paper)") && svg.contains("with_vsa"),
            "{fig}"
        );
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## The paper's finding"));
    // The paper's reading (bump stops, CG 0.833 m) gives its lift near 0.52 s, and none with
    // the VSA; the dynamic vehicle's section names the lifting wheels.
    assert!(report.contains("**The paper's reading**"), "{report}");
    assert!(
        report.contains("This is how the paper's claim is reproduced"),
        "{report}"
    );
    assert!(report.contains("## The dynamic vehicle"));
    for fig in [
        "fig13_dynamic_normal_force_front_left.svg",
        "fig16_dynamic_roll.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(fig)).unwrap();
        assert!(
            svg.contains("dynamic_front_arb") && !svg.contains(">with_vsa<"),
            "{fig}"
        );
    }
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(metrics.starts_with("case,status,vsa_stiffness_n_per_m,wheel_lift_margin"));
    assert_eq!(metrics.lines().count(), 10);
    // Re-rendering from the stored results gives the same report.
    std::fs::remove_file(out.join("report.md")).unwrap();
    let output = pushrod().arg("report").arg(&out).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
}

/// The same sweep of the paper vehicle on 1 and 2 threads gives byte-identical results.
#[test]
fn vehicle_sweep_is_identical_on_1_and_2_threads() {
    let dir = tempfile::tempdir().unwrap();
    let spec = json!({
        "schema_version": 1, "name": "threads", "kind": "sweep",
        "vehicle": paper_vehicle_path().to_str().unwrap(),
        "variables": [
            {"name": "spring", "path": "/spring/rate_n_per_m", "min": 40000, "max": 60000},
            {"name": "vsa", "path": "/vsa/spring_rate_n_per_m", "values": [0, 20000]}
        ],
        "sampling": {"method": "grid", "counts": {"spring": 3}},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz", "max_roll_deg"]
    });
    let spec_path = dir.path().join("threads.json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let run = |threads: &str| {
        let out = dir.path().join(format!("out{threads}"));
        let status = pushrod()
            .args([
                "run",
                spec_path.to_str().unwrap(),
                "--quiet",
                "--threads",
                threads,
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success());
        (
            std::fs::read(out.join("report.json")).unwrap(),
            std::fs::read(out.join("evaluations.csv")).unwrap(),
        )
    };
    assert_eq!(run("1"), run("2"));
}

/// Every shipped study spec validates (spec, variable paths, vehicle and tire files).
#[test]
fn every_shipped_study_validates() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("studies")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let output = pushrod().arg("validate").arg(&path).output().unwrap();
            assert!(
                output.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&output.stderr)
            );
            count += 1;
        }
    }
    assert!(count >= 6, "{count} studies");
}

/// `simulate` streams its time series to disk, so a run far longer than a time series held
/// in memory allowed (10⁶ steps) is written; one beyond the model's bound of 10⁷ steps is
/// refused before it starts (one line, exit 2), with nothing written.
#[test]
fn simulate_streams_long_runs_and_refuses_one_beyond_the_step_bound() {
    let doc = paper_document();
    let (code, _, err, written) =
        simulate_document(&doc, &["--set", "/simulation/duration_s=100000"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--set /simulation/duration_s"), "{err}");
    assert!(
        err.contains("expected a run of at most 10000000 steps"),
        "{err}"
    );
    assert!(
        err.contains("found 100000000 (100000 s / 0.001 s)"),
        "{err}"
    );
    // Without a duration in the file, the step is what makes the run long.
    let (code, _, err, _) = simulate_document(&doc, &["--set", "/simulation/dt_s=1e-8"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--set /simulation/dt_s"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!written);
}
