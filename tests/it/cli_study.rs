//! The study commands run as a user runs them: the binary on small specs in temporary
//! folders (base document: tests/data/vehicle_small.json).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use crate::common::{bin, text};
use pushrod::study::store::ABORT_AFTER_RECORDS;
use serde_json::{Value, json};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn sweep_spec() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("sweep.json")).unwrap()).unwrap()
}

/// A temp folder holding the vehicle file and `spec` as `spec.json`.
fn setup(spec: &Value) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        data("vehicle_small.json"),
        dir.path().join("vehicle_small.json"),
    )
    .unwrap();
    let path = dir.path().join("spec.json");
    std::fs::write(&path, serde_json::to_string_pretty(spec).unwrap()).unwrap();
    (dir, path)
}

fn run(args: &[&str], cwd: &Path) -> Output {
    bin().args(args).current_dir(cwd).output().unwrap()
}

/// The command was refused as bad input: exit 2, `words` in the message, no panic.
fn assert_refused(out: &Output, words: &str) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(words), "expected '{words}' in '{stderr}'");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_same_results(a: &Path, b: &Path) {
    for file in ["report.json", "evaluations.csv"] {
        assert!(
            read(&a.join(file)) == read(&b.join(file)),
            "{file} differs between {} and {}",
            a.display(),
            b.display()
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
        let spec_arg = spec_path.to_str().unwrap();
        for threads in ["1", "2"] {
            let out = run(
                &[
                    "run",
                    spec_arg,
                    "--threads",
                    threads,
                    "--out",
                    threads,
                    "--quiet",
                ],
                dir.path(),
            );
            assert_eq!(out.status.code(), Some(0), "{name}: {}", text(&out.stderr));
        }
        assert_same_results(&dir.path().join("1"), &dir.path().join("2"));
        let csv = text(&read(&dir.path().join("1/evaluations.csv")));
        assert_eq!(
            csv.lines().count(),
            1 + if name == "grid" { 195 } else { 150 }
        );
    }
}

#[test]
fn three_shards_in_separate_processes_merge_to_the_unsharded_run() {
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    let whole = run(&["run", spec_arg, "--out", "whole", "--quiet"], dir.path());
    assert_eq!(whole.status.code(), Some(0), "{}", text(&whole.stderr));
    let children: Vec<_> = (0..3)
        .map(|i| {
            bin()
                .args([
                    "run",
                    spec_arg,
                    "--out",
                    "sharded",
                    "--quiet",
                    "--threads",
                    "1",
                ])
                .args(["--shard", &format!("{i}/3")])
                .current_dir(dir.path())
                .stdout(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut child in children {
        assert!(child.wait().unwrap().success());
    }
    assert!(!dir.path().join("sharded/report.json").exists());
    let merged = run(&["merge", "sharded"], dir.path());
    assert_eq!(merged.status.code(), Some(0), "{}", text(&merged.stderr));
    assert_same_results(&dir.path().join("whole"), &dir.path().join("sharded"));
}

#[test]
fn merge_refuses_missing_or_incomplete_shards() {
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    for i in [0, 2] {
        let s = format!("{i}/3");
        let out = run(
            &["run", spec_arg, "--out", "o", "--quiet", "--shard", &s],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(0));
    }
    let merged = run(&["merge", "o"], dir.path());
    assert_refused(&merged, "shard 1/3 is missing");
    assert!(!dir.path().join("o/report.json").exists());
}

fn count_lines(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.matches('\n').count())
}

#[test]
fn a_run_killed_part_way_and_resumed_equals_an_uninterrupted_run() {
    let mut spec = sweep_spec();
    spec["objective"] = json!({"analytic_test": {"delay_ms": 0}});
    spec["sampling"]["counts"] = json!({"spring": 20, "rocker": 2});
    let (dir, spec_path) = setup(&spec);
    let spec_arg = spec_path.to_str().unwrap();
    let total = 20 * 3 * 2;

    // Interrupted right after the 37th stored record (no clean-up, like a SIGKILL).
    let status = bin()
        .args([
            "run",
            spec_arg,
            "--out",
            "killed",
            "--threads",
            "2",
            "--quiet",
        ])
        .env(ABORT_AFTER_RECORDS, "37")
        .current_dir(dir.path())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(!status.success());
    let jsonl = dir.path().join("killed/evaluations.jsonl");
    let stored = count_lines(&jsonl);
    assert_eq!(
        stored, 37,
        "the run stops right after the record that trips the switch"
    );
    assert!(!dir.path().join("killed/report.json").exists());

    // Without --resume the unfinished run is not touched.
    let refused = run(&["run", spec_arg, "--out", "killed", "--quiet"], dir.path());
    assert_refused(&refused, "--resume");

    let resumed = run(
        &[
            "run",
            spec_arg,
            "--out",
            "killed",
            "--resume",
            "--threads",
            "2",
        ],
        dir.path(),
    );
    assert_eq!(resumed.status.code(), Some(0), "{}", text(&resumed.stderr));
    let summary = text(&resumed.stdout);
    assert!(
        summary.contains(&format!("{} resumed", stored)),
        "{summary}"
    );
    assert_eq!(count_lines(&jsonl), total);

    let whole = run(
        &[
            "run",
            spec_arg,
            "--out",
            "whole",
            "--threads",
            "2",
            "--quiet",
        ],
        dir.path(),
    );
    assert_eq!(whole.status.code(), Some(0));
    assert_same_results(&dir.path().join("killed"), &dir.path().join("whole"));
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
            let out = run(&[command, spec_arg], dir.path());
            let stderr = text(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{what} ({command}): {stderr}");
            let expected = format!("{spec_arg}: {pointer}: ");
            assert!(
                stderr.starts_with(&format!("pushrod: {expected}")),
                "{what}: expected '{expected}' in '{stderr}'"
            );
            assert!(
                stderr.contains(words),
                "{what}: expected '{words}' in '{stderr}'"
            );
            assert!(!stderr.contains("panicked"), "{what}: {stderr}");
        }
        let mut left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(
            left,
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
    let out = run(&["validate", spec_arg], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let expected = format!(
        "pushrod: {f}: /name: expected 1 to 64 letters, digits, '-' or '_' (it names a folder \
         or a column), found 'a b'\n\
         {f}: /variables/1/path: expected a pointer to a number of the vehicle document, found \
         '/vsa/nothing', which addresses no entry\n\
         {f}: /sampling/counts/spring: expected a count ≥ 1, found 0\n",
        f = spec_arg
    );
    assert_eq!(text(&out.stderr), expected);
}

#[test]
fn failing_cases_are_recorded_and_the_study_completes() {
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    let out = run(&["run", spec_arg, "--out", "o", "--quiet"], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // spring levels 20000 + i·5000: scaled i/12 > 0.9 for i = 11, 12: 2 × 3 × 5 = 30 cases.
    let report: Value = serde_json::from_slice(&read(&dir.path().join("o/report.json"))).unwrap();
    assert_eq!(report["counts_by_status"], json!({"failed": 30, "ok": 165}));
    assert_eq!(report["failures_listed"][0]["case"], 165);
    let csv = text(&read(&dir.path().join("o/evaluations.csv")));
    let row = csv.lines().nth(166).unwrap();
    assert!(row.starts_with("165,"), "{row}");
    assert!(row.ends_with(",,,,failed,analytic_test: first variable scaled to 0.9166666666666666 > 0.9 (the documented failure region)"), "{row}");

    let strict = run(
        &["run", spec_arg, "--out", "s", "--quiet", "--strict"],
        dir.path(),
    );
    assert_eq!(strict.status.code(), Some(1));
    assert!(dir.path().join("s/report.json").exists());
}

#[test]
fn a_finished_run_is_kept_unless_forced() {
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    assert!(
        run(&["run", spec_arg, "--quiet"], dir.path())
            .status
            .success()
    );
    // Default output folder: results/<name>/ under the current folder.
    let report = dir.path().join("results/test_sweep/report.json");
    let first = read(&report);
    let again = run(&["run", spec_arg, "--quiet"], dir.path());
    assert_refused(&again, "--force");
    let forced = run(&["run", spec_arg, "--quiet", "--force"], dir.path());
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert_eq!(read(&report), first);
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
    let out = run(&["run", spec_path.to_str().unwrap(), "--quiet"], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let root = dir.path().join("results/vsa_compare");
    let case: Value = serde_json::from_slice(&read(&root.join("without_vsa/case.json"))).unwrap();
    assert_eq!(case["document"]["vsa"]["springs"], 0);
    assert_eq!(case["result"]["status"], "ok");
    let case: Value = serde_json::from_slice(&read(&root.join("with_vsa/case.json"))).unwrap();
    assert_eq!(case["document"]["vsa"]["springs"], 2);
    let summary = text(&read(&root.join("summary.md")));
    assert!(summary.contains("| without_vsa | ok |"), "{summary}");
    let csv = text(&read(&root.join("evaluations.csv")));
    assert!(
        csv.starts_with("case,key,name,f1 [1],f2 [1],g [1],status,reason\n"),
        "{csv}"
    );

    let mut bad = spec.clone();
    bad["cases"][1]["name"] = json!("../up");
    bad["cases"][0]["set"] = json!({"/vsa/spring_count": 0});
    let (dir, spec_path) = setup(&bad);
    let out = run(&["validate", spec_path.to_str().unwrap()], dir.path());
    assert_refused(&out, "/cases/0/set/~1vsa~1spring_count");
    assert_refused(&out, "/cases/1/name");
}

#[test]
fn validate_reports_the_case_count() {
    let (dir, spec_path) = setup(&sweep_spec());
    let out = run(&["validate", spec_path.to_str().unwrap()], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("with 195 cases"), "{stdout}");
    assert!(stdout.contains("estimated run time"), "{stdout}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 2, "validate wrote files");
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
    let out = run(&["run", spec_path.to_str().unwrap()], dir.path());
    assert_refused(
        &out,
        "vehicle_small.json: /_source: unknown field `_source`",
    );
    assert!(!dir.path().join("results").exists());
}

#[test]
fn a_search_without_its_method_is_refused() {
    let mut spec = sweep_spec();
    spec["kind"] = json!("pareto");
    spec.as_object_mut().unwrap().remove("sampling");
    spec["search"] = json!({"population": 40, "generations": 30});
    let (dir, spec_path) = setup(&spec);
    let out = run(&["validate", spec_path.to_str().unwrap()], dir.path());
    assert_refused(&out, "/search/method: expected \"nsga2\"");
}

#[test]
fn too_large_studies_need_allow_large() {
    let mut spec = sweep_spec();
    spec["sampling"] = json!({"method": "sobol", "samples": 20_000_000u64});
    let (dir, spec_path) = setup(&spec);
    let out = run(&["validate", spec_path.to_str().unwrap()], dir.path());
    assert_refused(&out, "--allow-large");
}

#[test]
fn the_shipped_slurm_script_runs_shards_and_merges_like_one_run() {
    // The array tasks and the merge job of studies/slurm/run_array.sbatch, run one after
    // another with the variables Slurm would set.
    let (dir, spec_path) = setup(&sweep_spec());
    let spec_arg = spec_path.to_str().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/slurm/run_array.sbatch");
    let job = |vars: &[(&str, &str)]| {
        let status = Command::new("bash")
            .arg(&script)
            .env("PUSHROD", env!("CARGO_BIN_EXE_pushrod"))
            .env("OUT", "array")
            .envs(vars.iter().copied())
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "{vars:?}");
    };
    for task in ["0", "1", "2", "3"] {
        job(&[
            ("SPEC", spec_arg),
            ("SHARDS", "4"),
            ("SLURM_ARRAY_TASK_ID", task),
        ]);
    }
    job(&[("MERGE", "1")]);
    let whole = run(&["run", spec_arg, "--out", "whole", "--quiet"], dir.path());
    assert!(whole.status.success());
    assert_same_results(&dir.path().join("array"), &dir.path().join("whole"));
    // A requeued task whose shard is complete succeeds without work; the merge again.
    job(&[
        ("SPEC", spec_arg),
        ("SHARDS", "4"),
        ("SLURM_ARRAY_TASK_ID", "1"),
    ]);
    job(&[("MERGE", "1")]);
    assert_same_results(&dir.path().join("array"), &dir.path().join("whole"));
}

/// A run whose end cannot be held in memory (here 10¹⁰ cases, allowed by
/// `--allow-large`) is refused by `validate` and `run` with exit 2 before anything is
/// written, instead of aborting on an allocation hours later.
#[test]
fn a_run_too_large_for_memory_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("big.json");
    std::fs::write(
        &spec,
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
    )
    .unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["validate", spec.to_str().unwrap(), "--allow-large"],
        vec![
            "run",
            spec.to_str().unwrap(),
            "--allow-large",
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pushrod"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("10000000000 records at its end"), "{err}");
    }
    assert!(!out.exists());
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
fn assert_same_outputs(a: &Path, b: &Path) {
    for file in [
        "report.json",
        "evaluations.csv",
        "pareto.csv",
        "report.md",
        "report.html",
        "pareto.svg",
    ] {
        let (x, y) = (read(&a.join(file)), read(&b.join(file)));
        // The reports name their own folder (in the commands that re-run a case), as given
        // to --out.
        let strip = |bytes: Vec<u8>, dir: &Path| {
            let name = dir.file_name().unwrap().to_str().unwrap();
            text(&bytes).replace(name, "DIR")
        };
        assert!(
            strip(x, a) == strip(y, b),
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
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
    let straight = run(
        &["run", spec_arg, "--out", "straight", "--quiet"],
        dir.path(),
    );
    assert_eq!(
        straight.status.code(),
        Some(0),
        "{}",
        text(&straight.stderr)
    );
    let records = text(&read(&dir.path().join("straight/evaluations.jsonl")));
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
    let resumed = dir.path().join("resumed");
    std::fs::create_dir(&resumed).unwrap();
    std::fs::copy(
        dir.path().join("straight/study.json"),
        resumed.join("study.json"),
    )
    .unwrap();
    std::fs::write(resumed.join("evaluations.jsonl"), shuffled).unwrap();
    let out = run(
        &["run", spec_arg, "--out", "resumed", "--quiet", "--resume"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_same_outputs(&dir.path().join("straight"), &resumed);
    let report: Value = serde_json::from_slice(&read(&resumed.join("report.json"))).unwrap();
    assert_eq!(report["cases"], 4200);
    let html = text(&read(&resumed.join("report.html")));
    assert!(html.contains("every 2-th in case order"), "{html}");
}

/// Shards of a sweep merge to the outputs of the unsharded run, every file of them.
#[test]
fn four_shards_of_an_analytic_sweep_merge_to_the_unsharded_outputs() {
    let (dir, spec_path) = setup(&analytic_grid(50, 70));
    let spec_arg = spec_path.to_str().unwrap();
    let whole = run(&["run", spec_arg, "--out", "whole", "--quiet"], dir.path());
    assert_eq!(whole.status.code(), Some(0), "{}", text(&whole.stderr));
    for i in 0..4 {
        let shard = format!("{i}/4");
        let out = run(
            &[
                "run", spec_arg, "--out", "sharded", "--quiet", "--shard", &shard,
            ],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    }
    let merged = run(&["merge", "sharded"], dir.path());
    assert_eq!(merged.status.code(), Some(0), "{}", text(&merged.stderr));
    assert_same_outputs(&dir.path().join("whole"), &dir.path().join("sharded"));
    // A second merge of the same shards changes nothing.
    let again = run(&["merge", "sharded"], dir.path());
    assert!(
        text(&again.stdout).contains("already merged"),
        "{}",
        text(&again.stdout)
    );
}

/// A 10⁵-case analytic sweep: its rows agree with the closed form (ZDT1 with the failure
/// region x₁ > 0.9, docs of `study::objective`), and so do the counts of its report.
#[test]
fn a_hundred_thousand_case_analytic_sweep_agrees_with_the_closed_form() {
    let (na, nb) = (200u64, 500u64);
    let (dir, spec_path) = setup(&analytic_grid(na, nb));
    let out = run(
        &["run", spec_path.to_str().unwrap(), "--out", "o", "--quiet"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let csv = text(&read(&dir.path().join("o/evaluations.csv")));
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
    let report: Value = serde_json::from_slice(&read(&dir.path().join("o/report.json"))).unwrap();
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
    let pareto = text(&read(&dir.path().join("o/pareto.csv")));
    assert_eq!(pareto.lines().count(), 90_001);
}
