//! The search kinds and the Pareto outputs as a user runs them: the binary on small specs in
//! temporary folders.

use std::path::{Path, PathBuf};

use crate::common::cli::Dir;
use crate::common::root;
use pushrod::pareto::{Candidate, dominates, hypervolume_2d};
use pushrod::study::store::ABORT_AFTER_RECORDS;
use serde_json::{Value, json};

/// `spec` written as `spec.json` in a test folder, with the vehicle path made absolute.
fn setup(spec: &Value) -> (Dir, PathBuf) {
    let dir = Dir::new();
    let mut spec = spec.clone();
    if let Some(v) = spec["vehicle"].as_str() {
        spec["vehicle"] = json!(root().join(v).display().to_string());
    }
    let path = dir.write_json("spec.json", &spec);
    (dir, path)
}

/// `pushrod run SPEC --out OUT --quiet extra…`, which must succeed.
fn run(dir: &Dir, spec: &Path, out: &Path, extra: &[&str]) {
    dir.command()
        .arg("run")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .run_ok();
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn report(dir: &Path) -> Value {
    serde_json::from_str(&read(&dir.join("report.json"))).unwrap()
}

/// pareto.csv rows as (case, minimised objectives, violation, rank, on_front), with the
/// senses of the objectives.
fn pareto_rows(dir: &Path, senses: &[f64]) -> Vec<(u64, Candidate, usize, bool)> {
    let text = read(&dir.join("pareto.csv"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let n = header.len();
    assert_eq!(&header[n - 3..], ["violation", "rank", "on_front"]);
    assert_eq!(header[0], "case");
    let m = senses.len();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let objectives = (0..m)
                .map(|k| senses[k] * f[n - 3 - m + k].parse::<f64>().unwrap())
                .collect();
            let c = Candidate {
                objectives,
                violation: f[n - 3].parse().unwrap(),
            };
            (
                f[0].parse().unwrap(),
                c,
                f[n - 2].parse().unwrap(),
                f[n - 1] == "true",
            )
        })
        .collect()
}

/// No front member is dominated; every other row is dominated by a front member.
fn assert_front_is_pareto(rows: &[(u64, Candidate, usize, bool)]) {
    let front: Vec<&Candidate> = rows.iter().filter(|r| r.3).map(|r| &r.1).collect();
    assert!(!front.is_empty());
    for (case, c, rank, on_front) in rows {
        let dominated = rows.iter().any(|o| dominates(&o.1, c));
        if *on_front {
            assert!(!dominated, "front case {case} is dominated");
            assert_eq!(*rank, 0);
        } else {
            assert!(
                front.iter().any(|f| dominates(f, c)),
                "case {case} is off the front but no front member dominates it"
            );
        }
    }
}

fn analytic_sweep() -> Value {
    json!({
        "schema_version": 1, "name": "s", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": "sweep",
        "variables": [
            {"name": "a", "path": "/a", "min": 0, "max": 1},
            {"name": "b", "path": "/b", "min": 0, "max": 1}
        ],
        "sampling": {"method": "lhs", "samples": 300, "seed": 3},
        "objectives": [{"metric": "f1", "sense": "minimize"}, {"metric": "f2", "sense": "minimize"}],
        "constraints": [{"metric": "g", "max": 8.0}]
    })
}

#[test]
fn a_sweep_with_two_objectives_writes_its_pareto_front() {
    let (dir, spec) = setup(&analytic_sweep());
    let out = dir.join("out");
    run(&dir, &spec, &out, &["--threads", "2"]);
    let rows = pareto_rows(&out, &[1.0, 1.0]);
    let report = report(&out);
    // One row per ok case (f1 = a > 0.9 fails).
    assert_eq!(
        rows.len() as u64,
        report["counts_by_status"]["ok"].as_u64().unwrap()
    );
    assert!(report["counts_by_status"]["failed"].as_u64().unwrap() > 0);
    assert_front_is_pareto(&rows);
    assert!(
        rows.iter().any(|r| r.1.violation > 0.0),
        "g > 8 is infeasible"
    );
    // Sorted by rank, then by the first objective.
    assert!(
        rows.windows(2)
            .all(|w| (w[0].2, w[0].1.objectives[0]) <= (w[1].2, w[1].1.objectives[0]))
    );
    let section = &report["pareto"];
    let front: Vec<u64> = rows.iter().filter(|r| r.3).map(|r| r.0).collect();
    let listed: Vec<u64> = section["front"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    assert_eq!(listed, front);
    // Default reference: worst + 10 % of the range over the ok cases.
    let reference: Vec<f64> = section["reference"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (k, r) in reference.iter().enumerate() {
        let values = rows.iter().map(|r| r.1.objectives[k]);
        let (lo, hi) = (
            values.clone().fold(f64::MAX, f64::min),
            values.fold(f64::MIN, f64::max),
        );
        assert!((r - (hi + 0.1 * (hi - lo))).abs() < 1e-12);
    }
    let points: Vec<[f64; 2]> = rows
        .iter()
        .filter(|r| r.3)
        .map(|r| [r.1.objectives[0], r.1.objectives[1]])
        .collect();
    let h = hypervolume_2d(&points, [reference[0], reference[1]]);
    assert!((section["hypervolume"].as_f64().unwrap() - h).abs() <= 1e-12 * h);
}

fn analytic_pareto(delay_ms: u64, population: u64, generations: u64) -> Value {
    json!({
        "schema_version": 1, "name": "p", "objective": {"analytic_test": {"delay_ms": delay_ms}},
        "vehicle": {"a": 0.0, "b": [0.0, 0.0], "c": 0.5}, "kind": "pareto",
        "variables": [
            {"name": "a", "path": "/a", "min": 0, "max": 1},
            {"name": "b", "path": "/b/1", "min": 0, "max": 1},
            {"name": "c", "path": "/c", "values": [0.25]}
        ],
        "objectives": [{"metric": "f1", "sense": "maximize"}, {"metric": "f2", "sense": "minimize"}],
        "search": {"method": "nsga2", "population": population, "generations": generations,
                   "seed": 5}
    })
}

const OUTPUTS: [&str; 4] = [
    "report.json",
    "pareto.csv",
    "generations.csv",
    "evaluations.csv",
];

fn assert_same_outputs(a: &Path, b: &Path) {
    for f in OUTPUTS {
        assert!(read(&a.join(f)) == read(&b.join(f)), "{f} differs");
    }
}

#[test]
fn nsga2_study_is_identical_for_one_and_two_threads() {
    let (dir, spec) = setup(&analytic_pareto(0, 20, 6));
    let one = dir.join("one");
    let two = dir.join("two");
    run(&dir, &spec, &one, &["--threads", "1"]);
    run(&dir, &spec, &two, &["--threads", "2"]);
    assert_same_outputs(&one, &two);
    let rows = pareto_rows(&one, &[-1.0, 1.0]);
    assert_front_is_pareto(&rows);
    let generations = read(&one.join("generations.csv"));
    let lines: Vec<&str> = generations.lines().collect();
    assert_eq!(lines[0], "generation,evaluations,hypervolume,front_size");
    assert_eq!(lines.len(), 7);
    let h: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(
        h.windows(2).all(|w| w[0] <= w[1]),
        "cumulative fronts: {h:?}"
    );
    let report = report(&one);
    assert_eq!(report["generations"].as_array().unwrap().len(), 6);
    assert_eq!(report["nsga2"]["population"], 20);
    assert_eq!(report["cases"], 120);
}

/// Run into `out` and interrupt the process right after it stored `records` records (the
/// store's deterministic abort switch: no clean-up, like a SIGKILL); check that it had not
/// finished.
fn kill_midway(dir: &Dir, spec: &Path, out: &Path, records: u64) {
    dir.command()
        .arg("run")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "2"])
        .env(ABORT_AFTER_RECORDS, records.to_string())
        .run_aborted();
    assert!(
        !out.join("report.json").exists(),
        "the run finished before it was interrupted"
    );
}

#[test]
fn a_killed_nsga2_run_resumes_to_the_uninterrupted_result() {
    // 10 generations of 8 cases; the run is interrupted inside generation 4 (record 28).
    let (dir, spec) = setup(&analytic_pareto(0, 8, 10));
    let full = dir.join("full");
    run(&dir, &spec, &full, &["--threads", "2"]);
    let cut = dir.join("cut");
    kill_midway(&dir, &spec, &cut, 28);
    run(&dir, &spec, &cut, &["--threads", "1", "--resume"]);
    assert_same_outputs(&full, &cut);
    let info: Value = serde_json::from_str(&read(&cut.join("run.json"))).unwrap();
    assert!(info["resumed"].as_u64().unwrap() >= 8, "{info}");
}

/// The dynamic `min_vsa` answer is a real lift threshold: the search says which wheel limits
/// it, and separate simulations just below and just above the answer lift and do not.
#[test]
fn the_dynamic_min_vsa_answer_is_a_lift_threshold() {
    let spec = json!({
        "schema_version": 1, "name": "md", "vehicle": "studies/base/peugeot307_dynamic.json",
        "kind": "min_vsa",
        "variables": [
            {"name": "kv", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
            {"name": "ks", "path": "/spring/rate_n_per_m", "values": [30000]},
            {"name": "amp", "path": "/steering/profile/sine/amplitude_deg", "values": [5]}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz", "lift_time_s",
                    "lift_time_front_left_s", "lift_time_front_right_s",
                    "lift_time_rear_left_s", "lift_time_rear_right_s"],
        "search": {"target": 0.0, "tolerance": 1e-4}
    });
    let (dir, spec) = setup(&spec);
    let out = dir.join("out");
    run(&dir, &spec, &out, &[]);
    let report = report(&out);
    let row = &report["min_vsa"]["rows"][0];
    assert_eq!(row["status"], "found", "{row}");
    assert!(
        row["limited_by"].as_str().unwrap().starts_with("lift "),
        "{row}"
    );
    let answer = row["answer"].as_f64().unwrap();
    let vehicle = root().join("studies/base/peugeot307_dynamic.json");
    let simulate = |kv: f64, folder: &str| {
        dir.command()
            .arg("simulate")
            .arg(&vehicle)
            .args(["--out", folder])
            .args(["--set", "/spring/rate_n_per_m=30000"])
            .args(["--set", "/steering/profile/sine/amplitude_deg=5"])
            .arg("--set")
            .arg(format!("/vsa/spring_rate_n_per_m={kv}"))
            .run_ok();
        let metrics = dir.read_json(format!("{folder}/metrics.json"));
        metrics["metrics"]["wheel_lift_margin"].as_f64().unwrap()
    };
    assert!(
        simulate(answer * 0.99, "below") < 0.0,
        "lifts just below the answer"
    );
    assert!(
        simulate(answer * 1.01, "above") >= 0.0,
        "keeps contact just above it"
    );
}

#[test]
fn the_min_vsa_study_writes_its_tables() {
    let spec = json!({
        "schema_version": 1, "name": "m", "vehicle": "studies/base/peugeot307_paper.json",
        "kind": "min_vsa",
        "variables": [
            {"name": "kv", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
            {"name": "ks", "path": "/spring/rate_n_per_m", "values": [40000, 80000]}
        ],
        "search": {"target": 0.07}
    });
    let (dir, spec) = setup(&spec);
    let out = dir.join("out");
    run(&dir, &spec, &out, &[]);
    let table = read(&out.join("min_vsa.csv"));
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[0],
        "ks,answer,status,crossings,metric_at_answer,ride_frequency_hz,simulations,\
         grid_equivalent,limited_by"
    );
    assert!(lines[1].starts_with("40000,") && lines[1].contains(",found,"));
    // Below the answer the quasi-static design neither lifts nor fails: it falls short.
    assert!(lines[1].ends_with(",below target"), "{}", lines[1]);
    assert!(lines[2].starts_with("80000,0,met_at_min,,"));
    let samples = read(&out.join("min_vsa_samples.csv"));
    assert!(samples.starts_with("grid_point,x,metric,status\n"));
    let report = report(&out);
    let rows = report["min_vsa"]["rows"].as_array().unwrap();
    let sims: u64 = rows
        .iter()
        .map(|r| r["simulations"].as_u64().unwrap())
        .sum();
    assert_eq!(samples.lines().count() as u64 - 1, sims);
    assert_eq!(report["cases"].as_u64(), Some(sims));
    assert_eq!(report["min_vsa"]["variable"], "kv");
    // A rerun with --resume takes every evaluation from the store.
    std::fs::remove_file(out.join("report.json")).unwrap();
    let before = read(&out.join("min_vsa.csv"));
    run(&dir, &spec, &out, &["--resume"]);
    assert_eq!(read(&out.join("min_vsa.csv")), before);
    let info: Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(info["evaluated"], 0);
}

#[test]
fn bad_search_settings_are_refused_with_their_pointer() {
    for (patch, words) in [
        (json!({"population": 1}), "/search: population"),
        (json!({"method": "random"}), "/search/method"),
        (json!({"populaton": 8}), "/search"),
    ] {
        let mut spec = analytic_pareto(0, 8, 2);
        for (k, v) in patch.as_object().unwrap() {
            spec["search"][k] = v.clone();
        }
        let (dir, path) = setup(&spec);
        let stderr = dir.command().arg("validate").arg(&path).run_refused();
        assert!(stderr.contains(words), "expected '{words}' in '{stderr}'");
    }
    let mut one_objective = analytic_pareto(0, 8, 2);
    one_objective["objectives"] = json!([{"metric": "f1", "sense": "maximize"}]);
    let (dir, path) = setup(&one_objective);
    let stderr = dir.command().arg("validate").arg(&path).run_refused();
    assert!(stderr.contains("at least two objectives"), "{stderr}");
}

/// NSGA-II against a Latin hypercube of the same size (128 evaluations) on the analytic ZDT1
/// objective with five variables, for three seeds each: the front it finds has the larger
/// hypervolume (one fixed reference point) every time.
#[test]
fn nsga2_beats_a_latin_hypercube_of_the_same_size_for_every_seed() {
    let variables: Vec<Value> = (0..5)
        .map(|i| json!({"name": format!("x{i}"), "path": format!("/x/{i}"), "min": 0, "max": 1}))
        .collect();
    let base = json!({
        "schema_version": 1, "name": "zdt1", "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"x": [0.0, 0.0, 0.0, 0.0, 0.0]}, "variables": variables,
        "objectives": [{"metric": "f1", "sense": "minimize"}, {"metric": "f2", "sense": "minimize"}],
        "reference": [1.0, 11.0]
    });
    for seed in [1, 2, 3] {
        let mut nsga = base.clone();
        nsga["kind"] = json!("pareto");
        nsga["search"] = json!({"method": "nsga2", "population": 16, "generations": 8,
                                "seed": seed});
        let mut lhs = base.clone();
        lhs["kind"] = json!("sweep");
        lhs["sampling"] = json!({"method": "lhs", "samples": 128, "seed": seed});
        let h = |spec: &Value| {
            let (dir, path) = setup(spec);
            let out = dir.join("out");
            run(&dir, &path, &out, &[]);
            let report = report(&out);
            assert_eq!(report["cases"], 128);
            report["pareto"]["hypervolume"].as_f64().unwrap()
        };
        let (h_nsga, h_lhs) = (h(&nsga), h(&lhs));
        assert!(
            h_nsga > h_lhs,
            "seed {seed}: NSGA-II {h_nsga} vs LHS {h_lhs}"
        );
    }
}

#[test]
fn a_killed_min_vsa_run_resumes_to_the_uninterrupted_result() {
    // 4 grid points of about 20 evaluations each; interrupted after 30 records.
    let spec = json!({
        "schema_version": 1, "name": "m", "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"a": 0.0, "k": 0.0}, "kind": "min_vsa",
        "variables": [
            {"name": "a", "path": "/a", "values": [0.0, 0.2, 0.4, 0.6]},
            {"name": "k", "path": "/k", "min": 100.0, "max": 200.0}
        ],
        "search": {"variable": "k", "metric": "f2", "target": 3.0}
    });
    let (dir, spec) = setup(&spec);
    let full = dir.join("full");
    run(&dir, &spec, &full, &["--threads", "2"]);
    let cut = dir.join("cut");
    kill_midway(&dir, &spec, &cut, 30);
    run(&dir, &spec, &cut, &["--threads", "1", "--resume"]);
    for f in [
        "report.json",
        "min_vsa.csv",
        "min_vsa_samples.csv",
        "evaluations.csv",
    ] {
        assert!(read(&full.join(f)) == read(&cut.join(f)), "{f} differs");
    }
    let info: Value = serde_json::from_str(&read(&cut.join("run.json"))).unwrap();
    assert!(info["resumed"].as_u64().unwrap() > 0, "{info}");
    assert!(info["evaluated"].as_u64().unwrap() > 0, "{info}");
}

/// The ISO 3888-2 vehicle with a `critical_speed` section, written beside the spec.
fn critical_vehicle(dir: &Dir) -> PathBuf {
    let base = root().join("studies/base");
    let mut doc: Value =
        serde_json::from_str(&read(&base.join("peugeot307_iso3888_2.json"))).unwrap();
    doc["vsa"]["springs"] = json!(0);
    doc["tire"]["file"] = json!(base.join("tire_205_60R15.tir").display().to_string());
    doc["critical_speed"] = json!({"min_kph": 20, "max_kph": 100, "resolution_kph": 0.1});
    dir.write_json("vehicle.json", &doc)
}

/// The critical speed as a study metric (a nested search per case): a sweep over the front
/// anti-roll bar gives the same outputs with 1 and 2 threads, reports each case's
/// simulation count (at most 20 at 0.1 km/h), and the stiffer bar passes faster.
#[test]
fn critical_speed_is_a_study_metric_identical_across_threads() {
    let dir = Dir::new();
    let vehicle = critical_vehicle(&dir);
    let spec = json!({
        "schema_version": 1, "name": "critical", "vehicle": vehicle.display().to_string(),
        "kind": "sweep",
        "variables": [{"name": "front_arb", "path": "/dynamic/front_anti_roll_bar_nm_per_rad",
                       "values": [0, 20000]}],
        "sampling": {"method": "grid"},
        "metrics": ["critical_speed_kph", "critical_speed_simulations",
                    "critical_speed_saturated", "ride_frequency_hz", "lift_time_s"]
    });
    let path = dir.write("spec.json", spec.to_string());
    let (one, two) = (dir.join("one"), dir.join("two"));
    run(&dir, &path, &one, &["--threads", "1"]);
    run(&dir, &path, &two, &["--threads", "2"]);
    for f in ["evaluations.csv", "report.json"] {
        assert!(read(&one.join(f)) == read(&two.join(f)), "{f} differs");
    }
    let csv = read(&one.join("evaluations.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let speeds: Vec<f64> = rows
        .iter()
        .map(|r| r[col("critical_speed_kph")].parse().unwrap())
        .collect();
    for r in &rows {
        let n: u32 = r[col("critical_speed_simulations")].parse().unwrap();
        assert!((2..=20).contains(&n), "{n} simulations");
        assert_eq!(r[col("critical_speed_saturated")], "0");
        assert_eq!(
            r[col("lift_time_s")],
            "",
            "the run at the critical speed keeps its wheels down"
        );
    }
    assert!(speeds[1] > speeds[0] + 1.0, "{speeds:?}");
}

/// A critical-speed metric without the vehicle's `critical_speed` section, and a broken
/// section, are refused with their pointers.
#[test]
fn critical_speed_metric_needs_its_section() {
    let dir = Dir::new();
    let spec = json!({
        "schema_version": 1, "name": "critical",
        "vehicle": root().join("studies/base/peugeot307_iso3888_2.json").display().to_string(),
        "kind": "sweep",
        "variables": [{"name": "k", "path": "/spring/rate_n_per_m", "values": [40000]}],
        "sampling": {"method": "grid"},
        "metrics": ["critical_speed_kph"]
    });
    let path = dir.write("spec.json", spec.to_string());
    let err = dir.command().arg("validate").arg(&path).run_refused();
    assert!(
        err.contains("/metrics/0") && err.contains("critical_speed section"),
        "{err}"
    );
    let vehicle = critical_vehicle(&dir);
    let mut doc = dir.read_json("vehicle.json");
    doc["critical_speed"] = json!({"min_kph": 50, "max_kph": 40, "resolution_kph": 0});
    dir.write("vehicle.json", doc.to_string());
    let err = dir
        .command()
        .arg("simulate")
        .arg(&vehicle)
        .args(["--out", "out"])
        .run_refused();
    assert!(err.contains("/critical_speed/max_kph"), "{err}");
    assert!(err.contains("/critical_speed/resolution_kph"), "{err}");
    assert!(!dir.exists("out"));
}

/// Ctrl-C (SIGINT) during a run prints how to resume, exits with 130, and the printed
/// command completes the run to the uninterrupted result.
#[test]
fn an_interrupted_run_says_how_to_resume() {
    let (dir, spec) = setup(&analytic_pareto(20, 8, 10));
    let cut = dir.join("cut");
    let child = dir
        .command()
        .arg("run")
        .arg(&spec)
        .arg("--out")
        .arg(&cut)
        .spawn();
    let records = cut.join("evaluations.jsonl");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&records).map_or(0, |t| t.lines().count()) < 10 {
        assert!(started.elapsed().as_secs() < 60, "no records after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    dir.program("kill")
        .args(["-INT", &child.id().to_string()])
        .run_ok();
    let stderr = child.wait_with_code(130).stderr;
    let command = stderr
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("pushrod run"))
        .unwrap_or_else(|| panic!("no resume command in: {stderr}"));
    assert!(command.ends_with("--resume"), "{command}");
    assert!(!cut.join("report.json").exists());
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    dir.command().args(&args).arg("--quiet").run_ok();
    let full = dir.join("full");
    run(&dir, &spec, &full, &[]);
    assert_same_outputs(&full, &cut);
}

/// `validate` of a search estimates its run time from the planned simulation count.
#[test]
fn validate_estimates_a_search_from_its_planned_simulations() {
    let (dir, spec) = setup(&analytic_pareto(0, 8, 10));
    let text = dir.command().arg("validate").arg(&spec).run_ok();
    assert!(
        text.contains("; 80 simulations, estimated run time "),
        "{text}"
    );
}

/// Kind `threshold` writes its own tables and report section, and answers with the greatest
/// value: a = 0.2 in closed form (f2 = 1 − √(a/0.8) ≥ 0.5), and `pushrod eval` of the same
/// spec meets the target at the answer, with the metric the table reports, and misses it one
/// tolerance above.
#[test]
fn the_threshold_study_writes_its_tables_and_report() {
    let spec = json!({
        "schema_version": 1, "name": "greatest", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": "threshold",
        "variables": [
            {"name": "a", "path": "/a", "min": 0.0, "max": 0.8},
            {"name": "b", "path": "/b", "values": [0.0]}
        ],
        "search": {"variable": "a", "find": "greatest", "metric": "f2", "target": 0.5}
    });
    let (dir, path) = setup(&spec);
    let out = dir.join("out");
    run(&dir, &path, &out, &[]);
    let table = read(&out.join("threshold.csv"));
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[0],
        "b,answer,status,crossings,metric_at_answer,ride_frequency_hz,simulations,\
         grid_equivalent,limited_by"
    );
    assert_eq!(lines.len(), 2, "{table}");
    let cells: Vec<&str> = lines[1].split(',').collect();
    let answer: f64 = cells[1].parse().unwrap();
    let metric_at_answer: f64 = cells[4].parse().unwrap();
    assert_eq!(
        (cells[0], cells[2], cells[8]),
        ("0", "found", "below target")
    );
    assert!((answer - 0.2).abs() < 1e-4 * 0.2, "{answer}");
    assert!(out.join("threshold_samples.csv").exists());
    assert!(!out.join("min_vsa.csv").exists());
    let report = report(&out);
    let row = &report["threshold"]["rows"][0];
    assert_eq!(row["status"], "found");
    assert_eq!(row["answer"].as_f64(), Some(answer));
    assert_eq!(report["threshold"]["find"], "greatest");
    let tolerance = report["threshold"]["tolerance"].as_f64().unwrap();
    dir.write(
        "points.csv",
        format!("a,b\n{answer},0\n{},0\n", answer * (1.0 + tolerance)),
    );
    let rows = dir
        .command()
        .arg("eval")
        .arg(&path)
        .args(["--points", "points.csv", "--plain-headers"])
        .run_ok();
    let f2: Vec<f64> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    assert_eq!(f2[0], metric_at_answer, "{rows}");
    assert!(f2[0] >= 0.5 && f2[1] < 0.5, "{rows}");
    let html = read(&out.join("report.html"));
    assert!(html.contains("Answer: the greatest a"), "no answer heading");
    assert!(html.contains("what is the greatest"), "no question");
}

/// The shipped `greatest_steer_dynamic` study answers with lift thresholds (here for the
/// middle one of its front anti-roll bars, 800 N·m/rad, to keep the test short): `pushrod
/// simulate` of its vehicle at the answer gives the margin the table reports, and one
/// tolerance below the answer the wheels stay down, one above a wheel lifts.
#[test]
fn the_greatest_steer_study_answers_with_a_lift_threshold() {
    let mut spec: Value =
        serde_json::from_str(&read(&root().join("studies/greatest_steer_dynamic.json"))).unwrap();
    let vehicle = root().join("studies/base/peugeot307_dynamic.json");
    spec["vehicle"] = json!(vehicle.display().to_string());
    assert_eq!(spec["variables"][1]["name"], "front_arb");
    spec["variables"][1]["values"] = json!([800]);
    let (dir, path) = setup(&spec);
    let out = dir.join("out");
    run(&dir, &path, &out, &[]);
    let table = read(&out.join("threshold.csv"));
    let cells: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    assert_eq!((cells[0], cells[2]), ("800", "found"), "{table}");
    assert!(cells[8].starts_with("lift "), "{table}");
    let answer: f64 = cells[1].parse().unwrap();
    let metric_at_answer: f64 = cells[4].parse().unwrap();
    let tolerance = spec["search"]["tolerance"].as_f64().unwrap();
    let margin = |amplitude: f64, folder: &str| {
        dir.command()
            .arg("simulate")
            .arg(&vehicle)
            .args(["--out", folder])
            .arg("--set")
            .arg(format!("/steering/profile/sine/amplitude_deg={amplitude}"))
            .args(["--set", "/dynamic/front_anti_roll_bar_nm_per_rad=800"])
            .run_ok();
        let metrics = dir.read_json(format!("{folder}/metrics.json"));
        metrics["metrics"]["wheel_lift_margin"].as_f64().unwrap()
    };
    assert_eq!(margin(answer, "at"), metric_at_answer);
    assert!(metric_at_answer >= 0.0, "{table}");
    let below = margin(answer * (1.0 - tolerance), "below");
    let above = margin(answer * (1.0 + tolerance), "above");
    assert!(below >= 0.0, "no lift just below the answer: {below}");
    assert!(above < 0.0, "a wheel lifts just above the answer: {above}");
}
