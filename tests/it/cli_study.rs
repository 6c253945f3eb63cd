//! The study commands run as a user runs them: the binary on small specs in temporary
//! folders (base document: tests/data/vehicle_small.json).

use std::path::PathBuf;

use crate::common::cli::Dir;
use crate::common::root;
use pushrod::study::store::ABORT_AFTER_RECORDS;
use serde_json::{Value, json};

fn sweep_spec() -> Value {
    serde_json::from_str(&std::fs::read_to_string(root().join("tests/data/sweep.json")).unwrap())
        .unwrap()
}

/// A test folder holding the vehicle file and `spec` as `spec.json`.
fn setup(spec: &Value) -> (Dir, PathBuf) {
    let dir = Dir::new();
    dir.copy("tests/data/vehicle_small.json");
    let path = dir.write_json("spec.json", spec);
    (dir, path)
}

/// The result files of the runs in the test folder's `a` and `b` are equal.
fn assert_same_results(dir: &Dir, a: &str, b: &str) {
    for file in ["report.json", "evaluations.csv"] {
        assert!(
            dir.read_bytes(format!("{a}/{file}")) == dir.read_bytes(format!("{b}/{file}")),
            "{file} differs between {a} and {b}"
        );
    }
}

#[test]
fn one_and_two_threads_give_byte_identical_results() {
    let mut spec = sweep_spec();
    // LHS as well as the grid: the random plan must not depend on scheduling either.
    for (name, sampling) in [
        ("grid", spec["sampling"].clone()),
        ("lhs", json!({"method": "lhs", "samples": 150, "seed": 11})),
    ] {
        spec["sampling"] = sampling;
        let (dir, spec_path) = setup(&spec);
        for threads in ["1", "2"] {
            dir.command()
                .arg("run")
                .arg(&spec_path)
                .args(["--threads", threads, "--out", threads, "--quiet"])
                .run_ok();
        }
        assert_same_results(&dir, "1", "2");
        let csv = dir.read("1/evaluations.csv");
        assert_eq!(
            csv.lines().count(),
            1 + if name == "grid" { 195 } else { 150 }
        );
    }
}

#[test]
fn three_shards_in_separate_processes_merge_to_the_unsharded_run() {
    let (dir, spec_path) = setup(&sweep_spec());
    dir.command()
        .arg("run")
        .arg(&spec_path)
        .args(["--out", "whole", "--quiet"])
        .run_ok();
    let children: Vec<_> = (0..3)
        .map(|i| {
            dir.command()
                .arg("run")
                .arg(&spec_path)
                .args(["--out", "sharded", "--quiet", "--threads", "1"])
                .args(["--shard", &format!("{i}/3")])
                .spawn()
        })
        .collect();
    for child in children {
        child.wait_ok();
    }
    assert!(!dir.exists("sharded/report.json"));
    dir.command().args(["merge", "sharded"]).run_ok();
    assert_same_results(&dir, "whole", "sharded");
}

#[test]
fn merge_refuses_missing_or_incomplete_shards() {
    let (dir, spec_path) = setup(&sweep_spec());
    for i in [0, 2] {
        dir.command()
            .arg("run")
            .arg(&spec_path)
            .args(["--out", "o", "--quiet", "--shard", &format!("{i}/3")])
            .run_ok();
    }
    let refused = dir.command().args(["merge", "o"]).run_refused();
    assert!(refused.contains("shard 1/3 is missing"), "{refused}");
    assert!(!dir.exists("o/report.json"));
}

fn count_lines(text: &str) -> usize {
    text.matches('\n').count()
}

#[test]
fn a_run_killed_part_way_and_resumed_equals_an_uninterrupted_run() {
    let mut spec = sweep_spec();
    spec["objective"] = json!({"analytic_test": {"delay_ms": 0}});
    spec["sampling"]["counts"] = json!({"spring": 20, "rocker": 2});
    let (dir, spec_path) = setup(&spec);
    let run = |out: &str, extra: &[&str]| {
        let mut command = dir.command();
        command
            .arg("run")
            .arg(&spec_path)
            .args(["--out", out])
            .args(extra);
        command
    };
    let total = 20 * 3 * 2;

    // Interrupted right after the 37th stored record (no clean-up, like a SIGKILL).
    run("killed", &["--threads", "2", "--quiet"])
        .env(ABORT_AFTER_RECORDS, "37")
        .run_aborted();
    let stored = count_lines(&dir.read("killed/evaluations.jsonl"));
    assert_eq!(
        stored, 37,
        "the run stops right after the record that trips the switch"
    );
    assert!(!dir.exists("killed/report.json"));

    // Without --resume the unfinished run is not touched.
    let refused = run("killed", &["--quiet"]).run_refused();
    assert!(refused.contains("--resume"), "{refused}");

    let summary = run("killed", &["--resume", "--threads", "2"]).run_ok();
    assert!(
        summary.contains(&format!("{} resumed", stored)),
        "{summary}"
    );
    assert_eq!(count_lines(&dir.read("killed/evaluations.jsonl")), total);

    run("whole", &["--threads", "2", "--quiet"]).run_ok();
    assert_same_results(&dir, "killed", "whole");
}

/// Each broken spec: (what, edit, JSON path expected in the message, words expected).
fn broken_specs() -> Vec<(&'static str, Value, &'static str, &'static str)> {
    let base = sweep_spec();
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut s = base.clone();
        f(&mut s);
        s
    };
    vec![
        (
            "unknown key",
            edit(&|s| s["variables"][0]["colour"] = json!("red")),
            "/variables/0/colour",
            "unknown field `colour`",
        ),
        (
            "wrong type",
            edit(&|s| s["variables"][0]["min"] = json!("low")),
            "/variables/0/min",
            "expected f64",
        ),
        (
            "min > max",
            edit(&|s| {
                s["variables"][2]["min"] = json!(0.4);
                s["variables"][2]["max"] = json!(0.3);
            }),
            "/variables/2/max",
            "expected max ≥ min (0.4), found 0.3",
        ),
        (
            "zero count",
            edit(&|s| s["sampling"]["counts"]["spring"] = json!(0)),
            "/sampling/counts/spring",
            "expected a count ≥ 1, found 0",
        ),
        (
            "bad pointer",
            edit(&|s| s["variables"][0]["path"] = json!("/spring/rate")),
            "/variables/0/path",
            "addresses no entry",
        ),
        (
            "pointer to a non-number",
            edit(&|s| s["variables"][0]["path"] = json!("/vsa/schedule")),
            "/variables/0/path",
            "addressing a string",
        ),
        (
            "missing vehicle",
            edit(&|s| s["vehicle"] = json!("no_such_vehicle.json")),
            "/vehicle",
            "expected a readable vehicle file",
        ),
        (
            "unknown metric",
            edit(&|s| s["metrics"] = json!(["f1", "lift_margin"])),
            "/metrics/1",
            "found 'lift_margin'",
        ),
        (
            "duplicate variable name",
            edit(&|s| s["variables"][2]["name"] = json!("spring")),
            "/variables/2/name",
            "found 'spring' again",
        ),
        (
            "name with ../",
            edit(&|s| s["name"] = json!("../escape")),
            "/name",
            "found '../escape'",
        ),
    ]
}

#[test]
fn broken_specs_exit_2_name_the_path_and_write_nothing() {
    for (what, spec, pointer, words) in broken_specs() {
        let (dir, spec_path) = setup(&spec);
        let spec_arg = spec_path.to_str().unwrap();
        for command in ["validate", "run"] {
            let stderr = dir.command().args([command, spec_arg]).run_refused();
            let expected = format!("{spec_arg}: {pointer}: ");
            assert!(
                stderr.starts_with(&format!("pushrod: {expected}")),
                "{what}: expected '{expected}' in '{stderr}'"
            );
            assert!(
                stderr.contains(words),
                "{what}: expected '{words}' in '{stderr}'"
            );
        }
        assert_eq!(
            dir.names(),
            ["spec.json", "vehicle_small.json"],
            "{what} wrote files"
        );
    }
}

#[test]
fn every_problem_of_a_spec_is_listed_one_per_line() {
    let mut spec = sweep_spec();
    spec["sampling"]["counts"]["spring"] = json!(0);
    spec["variables"][1]["path"] = json!("/vsa/nothing");
    spec["name"] = json!("a b");
    let (dir, spec_path) = setup(&spec);
    let spec_arg = spec_path.to_str().unwrap();
    let refused = dir.command().args(["validate", spec_arg]).run_refused();
    let expected = format!(
        "pushrod: {f}: /name: expected 1 to 64 letters, digits, '-' or '_' (it names a folder \
         or a column), found 'a b'\n\
         {f}: /variables/1/path: expected a pointer to a number of the vehicle document, found \
         '/vsa/nothing', which addresses no entry\n\
         {f}: /sampling/counts/spring: expected a count ≥ 1, found 0\n",
        f = spec_arg
    );
    assert_eq!(refused, expected);
}

#[test]
fn failing_cases_are_recorded_and_the_study_completes() {
    let (dir, spec_path) = setup(&sweep_spec());
    dir.command()
        .arg("run")
        .arg(&spec_path)
        .args(["--out", "o", "--quiet"])
        .run_ok();
    // spring levels 20000 + i·5000: scaled i/12 > 0.9 for i = 11, 12: 2 × 3 × 5 = 30 cases.
    let report = dir.read_json("o/report.json");
    assert_eq!(report["counts_by_status"], json!({"failed": 30, "ok": 165}));
    assert_eq!(report["failures_listed"][0]["case"], 165);
    let csv = dir.read("o/evaluations.csv");
    let row = csv.lines().nth(166).unwrap();
    assert!(row.starts_with("165,"), "{row}");
    assert!(row.ends_with(",,,,failed,analytic_test: first variable scaled to 0.9166666666666666 > 0.9 (the documented failure region)"), "{row}");

    dir.command()
        .arg("run")
        .arg(&spec_path)
        .args(["--out", "s", "--quiet", "--strict"])
        .run_with_code(1);
    assert!(dir.exists("s/report.json"));
}

#[test]
fn a_finished_run_is_kept_unless_forced() {
    let (dir, spec_path) = setup(&sweep_spec());
    let run = |extra: &[&str]| {
        let mut command = dir.command();
        command
            .arg("run")
            .arg(&spec_path)
            .arg("--quiet")
            .args(extra);
        command
    };
    run(&[]).run_ok();
    // Default output folder: results/<name>/ under the current folder.
    let report = "results/test_sweep/report.json";
    let first = dir.read_bytes(report);
    let refused = run(&[]).run_refused();
    assert!(refused.contains("--force"), "{refused}");
    run(&["--force"]).run_ok();
    assert_eq!(dir.read_bytes(report), first);
}

#[test]
fn simulate_writes_each_named_case_and_a_summary() {
    let spec = json!({
        "schema_version": 1,
        "name": "vsa_compare",
        "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": "vehicle_small.json",
        "kind": "simulate",
        "cases": [{"name": "without_vsa", "set": {"/vsa/springs": 0}},
                  {"name": "with_vsa", "set": {}}]
    });
    let (dir, spec_path) = setup(&spec);
    dir.command()
        .arg("run")
        .arg(&spec_path)
        .arg("--quiet")
        .run_ok();
    let case = dir.read_json("results/vsa_compare/without_vsa/case.json");
    assert_eq!(case["document"]["vsa"]["springs"], 0);
    assert_eq!(case["result"]["status"], "ok");
    let case = dir.read_json("results/vsa_compare/with_vsa/case.json");
    assert_eq!(case["document"]["vsa"]["springs"], 2);
    let summary = dir.read("results/vsa_compare/summary.md");
    assert!(summary.contains("| without_vsa | ok |"), "{summary}");
    let csv = dir.read("results/vsa_compare/evaluations.csv");
    assert!(
        csv.starts_with("case,key,name,f1 [1],f2 [1],g [1],status,reason\n"),
        "{csv}"
    );

    let mut bad = spec.clone();
    bad["cases"][1]["name"] = json!("../up");
    bad["cases"][0]["set"] = json!({"/vsa/spring_count": 0});
    let (dir, spec_path) = setup(&bad);
    let refused = dir.command().arg("validate").arg(&spec_path).run_refused();
    for words in ["/cases/0/set/~1vsa~1spring_count", "/cases/1/name"] {
        assert!(refused.contains(words), "expected '{words}' in '{refused}'");
    }
}

#[test]
fn validate_reports_the_case_count() {
    let (dir, spec_path) = setup(&sweep_spec());
    let stdout = dir.command().arg("validate").arg(&spec_path).run_ok();
    assert!(stdout.contains("with 195 cases"), "{stdout}");
    assert!(stdout.contains("estimated run time"), "{stdout}");
    assert_eq!(dir.names().len(), 2, "validate wrote files");
}

#[test]
fn vehicle_objective_validates_the_base_document_as_a_vehicle() {
    // The default objective is the double lane change: a document that is not a vehicle
    // file is refused before anything runs, naming what is missing.
    let mut spec = sweep_spec();
    for key in ["objective", "metrics", "objectives", "constraints"] {
        spec.as_object_mut().unwrap().remove(key);
    }
    let (dir, spec_path) = setup(&spec);
    let refused = dir.command().arg("run").arg(&spec_path).run_refused();
    assert!(
        refused.contains("vehicle_small.json: /_source: unknown field `_source`"),
        "{refused}"
    );
    assert!(!dir.exists("results"));
}

#[test]
fn a_search_without_its_method_is_refused() {
    let mut spec = sweep_spec();
    spec["kind"] = json!("pareto");
    spec.as_object_mut().unwrap().remove("sampling");
    spec["search"] = json!({"population": 40, "generations": 30});
    let (dir, spec_path) = setup(&spec);
    let refused = dir.command().arg("validate").arg(&spec_path).run_refused();
    assert!(
        refused.contains("/search/method: expected \"nsga2\""),
        "{refused}"
    );
}

#[test]
fn too_large_studies_need_allow_large() {
    let mut spec = sweep_spec();
    spec["sampling"] = json!({"method": "sobol", "samples": 20_000_000u64});
    let (dir, spec_path) = setup(&spec);
    let refused = dir.command().arg("validate").arg(&spec_path).run_refused();
    assert!(refused.contains("--allow-large"), "{refused}");
}

#[test]
fn the_shipped_slurm_script_runs_shards_and_merges_like_one_run() {
    // The array tasks and the merge job of studies/slurm/run_array.sbatch, run one after
    // another with the variables Slurm would set.
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    let script = root().join("studies/slurm/run_array.sbatch");
    let job = |vars: &[(&str, &str)]| {
        let mut command = dir.program("bash");
        command.arg(&script).env("OUT", "array");
        for (key, value) in vars {
            command.env(key, value);
        }
        command.run_ok();
    };
    for task in ["0", "1", "2", "3"] {
        job(&[
            ("SPEC", spec_arg),
            ("SHARDS", "4"),
            ("SLURM_ARRAY_TASK_ID", task),
        ]);
    }
    job(&[("MERGE", "1")]);
    dir.command()
        .args(["run", spec_arg, "--out", "whole", "--quiet"])
        .run_ok();
    assert_same_results(&dir, "array", "whole");
    // A requeued task whose shard is complete succeeds without work; the merge again.
    job(&[
        ("SPEC", spec_arg),
        ("SHARDS", "4"),
        ("SLURM_ARRAY_TASK_ID", "1"),
    ]);
    job(&[("MERGE", "1")]);
    assert_same_results(&dir, "array", "whole");
}

/// A run whose end cannot be held in memory (here 10¹⁰ cases, allowed by
/// `--allow-large`) is refused by `validate` and `run` with exit 2 before anything is
/// written, instead of aborting on an allocation hours later.
#[test]
fn a_run_too_large_for_memory_is_refused_before_it_starts() {
    let dir = Dir::new();
    let spec = dir.write(
        "big.json",
        serde_json::json!({
            "schema_version": 1, "name": "big", "objective": {"analytic_test": {}},
            "vehicle": {"a": 0.0, "b": 0.0}, "kind": "sweep",
            "variables": [{"name": "a", "path": "/a", "min": 0, "max": 1},
                          {"name": "b", "path": "/b", "min": 0, "max": 1}],
            "sampling": {"method": "grid", "counts": {"a": 100000, "b": 100000}},
            // Two objectives: the Pareto ranks are what a run holds per case (about 1 TB
            // here), more than any machine this runs on has.
            "objectives": [{"metric": "f1", "sense": "minimize"},
                           {"metric": "f2", "sense": "minimize"}]
        })
        .to_string(),
    );
    let spec = spec.to_str().unwrap();
    for args in [
        vec!["validate", spec, "--allow-large"],
        vec!["run", spec, "--allow-large", "--out", "out"],
    ] {
        let err = dir.command().args(&args).run_refused();
        assert!(err.contains("10000000000 records at its end"), "{err}");
    }
    assert!(!dir.exists("out"));
}

/// An analytic sweep with two objectives over `a × b` grid levels of `a, b ∈ [0, 1]`.
fn analytic_grid(a: u64, b: u64) -> Value {
    json!({
        "schema_version": 1, "name": "grid", "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": "sweep",
        "variables": [{"name": "a", "path": "/a", "min": 0, "max": 1},
                      {"name": "b", "path": "/b", "min": 0, "max": 1}],
        "sampling": {"method": "grid", "counts": {"a": a, "b": b}},
        "objectives": [{"metric": "f1", "sense": "minimize"},
                       {"metric": "f2", "sense": "minimize"}]
    })
}

/// Every file a finished run writes but `run.json` and the records, equal in both folders.
fn assert_same_outputs(dir: &Dir, a: &str, b: &str) {
    for file in [
        "report.json",
        "evaluations.csv",
        "pareto.csv",
        "report.md",
        "report.html",
        "pareto.svg",
    ] {
        // The reports name their own folder (in the commands that re-run a case), as given
        // to --out.
        let strip = |folder: &str| dir.read(format!("{folder}/{file}")).replace(folder, "DIR");
        assert!(strip(a) == strip(b), "{file} differs between {a} and {b}");
    }
}

/// A resumed run whose store holds its records out of case order, some twice and some not
/// at all, ends with the outputs of a straight run: the records are read back in case
/// order and the first copy of a case counts.
#[test]
fn a_resumed_run_over_a_shuffled_store_with_duplicates_matches_a_straight_run() {
    // 4 200 cases: more designs off the front than the report draws (3 000), so the drawn
    // selection is made too.
    let (dir, spec_path) = setup(&analytic_grid(70, 60));
    let spec_arg = spec_path.to_str().unwrap();
    dir.command()
        .args(["run", spec_arg, "--out", "straight", "--quiet"])
        .run_ok();
    let records = dir.read("straight/evaluations.jsonl");
    let lines: Vec<&str> = records.lines().collect();
    // Reversed, every 7th dropped (left to the resume), every 5th stored twice.
    let mut shuffled = String::new();
    for (i, line) in lines.iter().enumerate().rev() {
        if i % 7 == 3 {
            continue;
        }
        shuffled.push_str(line);
        shuffled.push('\n');
        if i % 5 == 0 {
            shuffled.push_str(line);
            shuffled.push('\n');
        }
    }
    dir.write("resumed/study.json", dir.read_bytes("straight/study.json"));
    dir.write("resumed/evaluations.jsonl", shuffled);
    dir.command()
        .args(["run", spec_arg, "--out", "resumed", "--quiet", "--resume"])
        .run_ok();
    assert_same_outputs(&dir, "straight", "resumed");
    assert_eq!(dir.read_json("resumed/report.json")["cases"], 4200);
    let html = dir.read("resumed/report.html");
    assert!(html.contains("every 2-th in case order"), "{html}");
}

/// Shards of a sweep merge to the outputs of the unsharded run, every file of them.
#[test]
fn four_shards_of_an_analytic_sweep_merge_to_the_unsharded_outputs() {
    let (dir, spec_path) = setup(&analytic_grid(50, 70));
    let spec_arg = spec_path.to_str().unwrap();
    dir.command()
        .args(["run", spec_arg, "--out", "whole", "--quiet"])
        .run_ok();
    for i in 0..4 {
        dir.command()
            .args(["run", spec_arg, "--out", "sharded", "--quiet"])
            .args(["--shard", &format!("{i}/4")])
            .run_ok();
    }
    dir.command().args(["merge", "sharded"]).run_ok();
    assert_same_outputs(&dir, "whole", "sharded");
    // A second merge of the same shards changes nothing.
    let again = dir.command().args(["merge", "sharded"]).run_ok();
    assert!(again.contains("already merged"), "{again}");
}

/// A 10⁵-case analytic sweep: its rows agree with the closed form (ZDT1 with the failure
/// region x₁ > 0.9, docs of `study::objective`), and so do the counts of its report.
#[test]
fn a_hundred_thousand_case_analytic_sweep_agrees_with_the_closed_form() {
    let (na, nb) = (200u64, 500u64);
    let (dir, spec_path) = setup(&analytic_grid(na, nb));
    dir.command()
        .arg("run")
        .arg(&spec_path)
        .args(["--out", "o", "--quiet"])
        .run_ok();
    let csv = dir.read("o/evaluations.csv");
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "case,key,a,b,f1 [1],f2 [1],g [1],status,reason");
    assert_eq!(rows.len() as u64, na * nb + 1);
    let level = |i: u64, n: u64| {
        if i + 1 == n {
            1.0
        } else {
            // Grid levels are min + i·step with step = (max − min)/(n − 1).
            i as f64 * (1.0 / (n - 1) as f64)
        }
    };
    for case in [0u64, 1, 499, 500, 12_345, 54_321, 89_999, 90_000, 99_999] {
        let cells: Vec<&str> = rows[case as usize + 1].split(',').collect();
        assert_eq!(cells[0], case.to_string());
        let (a, b) = (level(case / nb, na), level(case % nb, nb));
        assert_eq!(cells[2].parse::<f64>().unwrap(), a, "case {case}");
        assert_eq!(cells[3].parse::<f64>().unwrap(), b, "case {case}");
        if a > 0.9 {
            assert_eq!(cells[7], "failed", "case {case}");
            assert_eq!(cells[4..7], ["", "", ""], "case {case}");
            continue;
        }
        let g = 1.0 + 9.0 * b;
        let f2 = g * (1.0 - (a / g).sqrt());
        let cell = |k: usize| cells[k].parse::<f64>().unwrap();
        assert_eq!(cells[7], "ok", "case {case}");
        assert!((cell(4) - a).abs() <= 1e-15, "case {case}: f1 {}", cells[4]);
        assert!(
            (cell(5) - f2).abs() <= 1e-12 * f2.abs().max(1.0),
            "case {case}"
        );
        assert!((cell(6) - g).abs() <= 1e-12 * g, "case {case}");
    }
    // a > 0.9 from level 180 of 200 on: 20 levels × 500 cases fail.
    let report = dir.read_json("o/report.json");
    assert_eq!(report["cases"], 100_000);
    assert_eq!(report["counts_by_status"]["failed"], 10_000);
    assert_eq!(report["counts_by_status"]["ok"], 90_000);
    assert_eq!(report["metrics"]["f1"]["max"], level(179, na));
    assert_eq!(report["failures_listed"][0]["case"], 90_000);
    // The front of ZDT1 is b = 0 (g = 1): one design per ok level of a.
    let front = report["pareto"]["front"].as_array().unwrap();
    assert_eq!(front.len(), 180);
    assert!(
        front.iter().all(|c| c.as_u64().unwrap() % nb == 0),
        "{front:?}"
    );
    let pareto = dir.read("o/pareto.csv");
    assert_eq!(pareto.lines().count(), 90_001);
}
