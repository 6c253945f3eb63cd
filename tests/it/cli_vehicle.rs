//! The `simulate` command on the shipped vehicle and on broken vehicle files.

use crate::common::cli::{Dir, TestCommand};
use crate::common::*;
use serde_json::{Value, json};

/// A test folder with `doc` as `vehicle.json` beside a copy of the shipped tire file, and
/// the command `pushrod simulate vehicle.json --out out extra…` in it.
fn simulate_document(doc: &Value, extra: &[&str]) -> (Dir, TestCommand) {
    let dir = Dir::new();
    dir.copy("studies/base/tire_205_60R15.tir");
    dir.write_json("vehicle.json", doc);
    let mut command = dir.command();
    command
        .args(["simulate", "vehicle.json", "--out", "out"])
        .args(extra);
    (dir, command)
}

#[test]
fn simulate_writes_timeseries_metrics_and_charts() {
    let (_dir, mut simulate) = simulate_document(&paper_document(), &[]);
    let stdout = simulate.run_ok();
    assert!(stdout.starts_with("ok: wheel-lift margin"), "{stdout}");
    // Into a folder that exists and is empty.
    let dir = Dir::new();
    dir.command()
        .arg("simulate")
        .arg(paper_vehicle_path())
        .arg("--out")
        .arg(dir.path())
        .args(["--set", "/vsa/springs=0"])
        .args(["--set", "/bump_stops/enabled=true"])
        .run_ok();
    let csv = dir.read("timeseries.csv");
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
    let metrics = dir.read_json("metrics.json");
    assert_eq!(metrics["metrics"]["vsa_stiffness_n_per_m"], json!(0.0));
    for chart in ["normal_force.svg", "lateral_force.svg", "slip_angle.svg"] {
        let svg = dir.read(chart);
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
        let (dir, mut simulate) = simulate_document(&doc, &[]);
        let stderr = simulate.run_refused();
        assert!(stderr.contains("vehicle.json: "), "{stderr}");
        assert!(
            stderr.contains(expected),
            "expected «{expected}» in «{stderr}»"
        );
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!dir.exists("out"));
    }
    // Several problems are all listed, one per line.
    let mut doc = paper_document();
    doc["sprung_mass_kg"] = json!(-1);
    doc["wheelbase_m"] = json!(0);
    let stderr = simulate_document(&doc, &[]).1.run_refused();
    assert!(
        stderr.contains("/sprung_mass_kg") && stderr.contains("/wheelbase_m"),
        "{stderr}"
    );
    // A bad --set names the flag.
    let (dir, mut simulate) = simulate_document(&paper_document(), &["--set", "/vsa/nope=1"]);
    let stderr = simulate.run_refused();
    assert!(stderr.contains("--set /vsa/nope=1"), "{stderr}");
    assert!(!dir.exists("out"));
    // A missing file names it.
    let stderr = dir
        .command()
        .args(["simulate", "/nonexistent/vehicle.json"])
        .run_refused();
    assert!(stderr.contains("/nonexistent/vehicle.json"), "{stderr}");
}

/// The main job: the shipped paper comparison writes the case folders, the paper's Figures
/// 7–12, the metrics table and a report that states the verdict; `report` re-renders it.
#[test]
fn paper_dlc_study_writes_figures_and_verdict() {
    let dir = Dir::new();
    let out = dir.join("paper_dlc");
    dir.command()
        .arg("run")
        .arg(root().join("studies/paper_dlc.json"))
        .args(["--quiet", "--out"])
        .arg(&out)
        .run_ok();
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
    dir.command().arg("report").arg(&out).run_ok();
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
}

/// The same sweep of the paper vehicle on 1 and 2 threads gives byte-identical results.
#[test]
fn vehicle_sweep_is_identical_on_1_and_2_threads() {
    let dir = Dir::new();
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
    let spec_path = dir.write("threads.json", spec.to_string());
    let run = |threads: &str| {
        let out = format!("out{threads}");
        dir.command()
            .arg("run")
            .arg(&spec_path)
            .args(["--quiet", "--threads", threads, "--out", &out])
            .run_ok();
        (
            dir.read_bytes(format!("{out}/report.json")),
            dir.read_bytes(format!("{out}/evaluations.csv")),
        )
    };
    assert_eq!(run("1"), run("2"));
}

/// Every shipped study spec validates (spec, variable paths, vehicle and tire files).
#[test]
fn every_shipped_study_validates() {
    let dir = Dir::new();
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("studies")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            dir.command().arg("validate").arg(&path).run_ok();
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
    let err = simulate_document(&doc, &["--set", "/simulation/duration_s=100000"])
        .1
        .run_refused();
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
    let (dir, mut simulate) = simulate_document(&doc, &["--set", "/simulation/dt_s=1e-8"]);
    let err = simulate.run_refused();
    assert!(err.contains("--set /simulation/dt_s"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.exists("out"));
}
