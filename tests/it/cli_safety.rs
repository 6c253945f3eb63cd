//! Output-folder safety and input limits, as a user meets them: the binary on temporary
//! folders that also hold a user's own files.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

use crate::common::{bin, root, text};
use serde_json::{Value, json};

fn run(args: &[&str], cwd: &Path) -> Output {
    bin().args(args).current_dir(cwd).output().unwrap()
}

fn assert_refused(out: &Output, words: &str) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(words), "expected '{words}' in '{stderr}'");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn assert_ok(out: &Output) {
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

/// An analytic sweep of `cases` cases, each taking `delay_ms`.
fn sweep(cases: u64, delay_ms: u64) -> Value {
    json!({
        "schema_version": 1, "name": "s", "objective": {"analytic_test": {"delay_ms": delay_ms}},
        "vehicle": {"a": 0.0}, "kind": "sweep",
        "variables": [{"name": "a", "path": "/a", "min": 0, "max": 0.8}],
        "sampling": {"method": "grid", "counts": {"a": cases}}
    })
}

fn analytic_simulate(case: &str) -> Value {
    json!({
        "schema_version": 1, "name": "named", "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"a": 0.0}, "kind": "simulate",
        "cases": [{"name": case, "set": {"/a": 0.5}}]
    })
}

fn write_spec(dir: &Path, spec: &Value) -> PathBuf {
    let path = dir.join("spec.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    path
}

#[test]
fn force_refuses_a_folder_that_holds_no_run_and_removes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(5, 0));
    let out = dir.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("report.md"), "my notes").unwrap();
    let result = run(
        &["run", spec.to_str().unwrap(), "--out", "mine", "--force"],
        dir.path(),
    );
    assert_refused(&result, "holds no pushrod run");
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        "my notes"
    );
}

#[test]
fn a_case_named_like_a_user_folder_is_refused_and_the_folder_kept() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &analytic_simulate("inputs"));
    let first = run(&["run", spec.to_str().unwrap(), "--out", "o"], dir.path());
    assert_ok(&first);
    // A user folder where a case folder would go, in a folder that holds a run.
    let spec = write_spec(dir.path(), &analytic_simulate("notes"));
    let user = dir.path().join("o/notes");
    std::fs::create_dir(&user).unwrap();
    std::fs::write(user.join("todo.txt"), "keep me").unwrap();
    let result = run(
        &["run", spec.to_str().unwrap(), "--out", "o", "--force"],
        dir.path(),
    );
    assert_refused(&result, "was not written by pushrod");
    assert_eq!(
        std::fs::read_to_string(user.join("todo.txt")).unwrap(),
        "keep me"
    );
    // --force replaces the run's own case folder, and stale outputs go with it.
    let spec = write_spec(dir.path(), &analytic_simulate("inputs"));
    std::fs::remove_dir_all(&user).unwrap();
    assert!(dir.path().join("o/inputs/case.json").is_file());
    let again = run(
        &["run", spec.to_str().unwrap(), "--out", "o", "--force"],
        dir.path(),
    );
    assert_ok(&again);
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(40, 50));
    let spec_arg = spec.to_str().unwrap().to_string();
    let mut first = bin()
        .args(["run", &spec_arg, "--out", "o", "--threads", "1", "--quiet"])
        .current_dir(dir.path())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The first run holds the lock once its records file exists.
    let records = dir.path().join("o/evaluations.jsonl");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while !records.exists() {
        assert!(
            std::time::Instant::now() < deadline,
            "the first run did not start"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    for extra in [&[][..], &["--resume"][..]] {
        let mut args = vec!["run", spec_arg.as_str(), "--out", "o"];
        args.extend_from_slice(extra);
        let second = run(&args, dir.path());
        assert_refused(&second, "another pushrod process");
    }
    assert!(first.wait().unwrap().success());
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/report.json")).unwrap())
            .unwrap();
    assert_eq!(report["cases"], 40);
}

#[test]
fn resume_of_a_finished_run_does_nothing_and_restores_missing_reports() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(5, 0));
    let spec_arg = spec.to_str().unwrap();
    assert_ok(&run(&["run", spec_arg, "--out", "o"], dir.path()));
    let report = std::fs::read(dir.path().join("o/report.json")).unwrap();
    std::fs::remove_file(dir.path().join("o/report.html")).unwrap();
    let again = run(&["run", spec_arg, "--out", "o", "--resume"], dir.path());
    assert_ok(&again);
    assert!(text(&again.stdout).contains("already finished"));
    assert!(dir.path().join("o/report.html").is_file());
    assert_eq!(
        std::fs::read(dir.path().join("o/report.json")).unwrap(),
        report
    );
}

#[test]
fn a_planted_symlink_is_not_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(5, 0));
    let outside = dir.path().join("precious.txt");
    std::fs::write(&outside, "untouched").unwrap();
    let out = dir.path().join("o");
    std::fs::create_dir(&out).unwrap();
    std::os::unix::fs::symlink(&outside, out.join("evaluations.csv")).unwrap();
    let result = run(&["run", spec.to_str().unwrap(), "--out", "o"], dir.path());
    assert_refused(&result, "symbolic link");
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "untouched");
    assert!(!out.join("report.json").exists());
}

#[test]
fn shard_counts_above_the_case_count_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(5, 0));
    let result = run(
        &[
            "run",
            spec.to_str().unwrap(),
            "--out",
            "o",
            "--shard",
            "0/6",
        ],
        dir.path(),
    );
    assert_refused(&result, "at most as many shards as cases (5)");
}

#[test]
fn merging_twice_is_a_no_op_and_a_merge_is_never_overwritten_silently() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(6, 0));
    let spec_arg = spec.to_str().unwrap();
    for shard in ["0/2", "1/2"] {
        let out = run(
            &["run", spec_arg, "--out", "o", "--shard", shard],
            dir.path(),
        );
        assert_ok(&out);
    }
    assert_ok(&run(&["merge", "o"], dir.path()));
    let report = std::fs::read(dir.path().join("o/report.json")).unwrap();
    let again = run(&["merge", "o"], dir.path());
    assert_ok(&again);
    assert!(text(&again.stdout).contains("already merged"));
    assert_eq!(
        std::fs::read(dir.path().join("o/report.json")).unwrap(),
        report
    );
    // Different shard results (a shard run again after its records were replaced).
    let shard = dir.path().join("o/shards/shard-1-of-2.jsonl");
    let lines: Vec<String> = std::fs::read_to_string(&shard)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    std::fs::write(&shard, format!("{}\n", lines[..lines.len() - 1].join("\n"))).unwrap();
    std::fs::remove_file(dir.path().join("o/shards/shard-1-of-2.json")).unwrap();
    assert_ok(&run(
        &["run", spec_arg, "--out", "o", "--shard", "1/2", "--resume"],
        dir.path(),
    ));
    let refused = run(&["merge", "o"], dir.path());
    assert_refused(&refused, "use --force");
    assert_ok(&run(&["merge", "o", "--force"], dir.path()));
}

#[test]
fn an_edited_record_is_detected_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &sweep(6, 0));
    let spec_arg = spec.to_str().unwrap();
    let status = bin()
        .args(["run", spec_arg, "--out", "o", "--threads", "1"])
        .env(pushrod::study::store::ABORT_AFTER_RECORDS, "3")
        .current_dir(dir.path())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(!status.success());
    let records = dir.path().join("o/evaluations.jsonl");
    let edited = std::fs::read_to_string(&records).unwrap().replacen(
        "\"status\":\"ok\"",
        "\"status\":\"failed\"",
        1,
    );
    std::fs::write(&records, edited).unwrap();
    let resumed = run(&["run", spec_arg, "--out", "o", "--resume"], dir.path());
    assert_refused(&resumed, "checksum");
}

#[test]
fn an_analytic_delay_that_would_hang_the_run_is_refused() {
    // Found by the mutated-spec property test: u64::MAX ms per case slept for ever.
    let dir = tempfile::tempdir().unwrap();
    let mut spec = sweep(2, 0);
    spec["objective"]["analytic_test"]["delay_ms"] = json!(u64::MAX);
    let path = write_spec(dir.path(), &spec);
    let out = run(&["run", path.to_str().unwrap(), "--out", "o"], dir.path());
    assert_refused(&out, "/objective/analytic_test/delay_ms");
    assert!(!dir.path().join("o").exists());
}

#[test]
fn merge_of_a_folder_without_a_study_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(&["merge", "missing"], dir.path());
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(!dir.path().join("missing").exists());
}

#[test]
fn inputs_must_be_regular_files() {
    let dir = tempfile::tempdir().unwrap();
    for (args, words) in [
        (vec!["run", "/dev/zero"], "expected a regular file"),
        (vec!["validate", "/tmp"], "expected a regular file"),
        (vec!["simulate", "/dev/null"], "expected a regular file"),
    ] {
        assert_refused(&run(&args, dir.path()), words);
    }
}

#[test]
fn ranges_of_infinite_width_and_repeated_pointers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut spec = sweep(3, 0);
    spec["variables"][0]["min"] = json!(-1e308);
    spec["variables"][0]["max"] = json!(1e308);
    spec["variables"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "b", "path": "/a", "values": [0.1]}));
    let path = write_spec(dir.path(), &spec);
    let out = run(&["run", path.to_str().unwrap()], dir.path());
    assert_refused(&out, "/variables/0/max");
    assert!(text(&out.stderr).contains("/variables/1/path"));
    assert!(!dir.path().join("results").exists(), "nothing written");
}

#[test]
fn simulate_keeps_an_earlier_run_and_records_its_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let vehicle = root().join("studies/base/peugeot307_paper.json");
    let vehicle = vehicle.to_str().unwrap();
    let args = ["simulate", vehicle, "--out", "o", "--set", "/vsa/springs=0"];
    assert_ok(&run(&args, dir.path()));
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/metrics.json")).unwrap())
            .unwrap();
    assert_eq!(metrics["overrides"], json!(["/vsa/springs=0"]));
    assert_eq!(metrics["tool_version"], env!("CARGO_PKG_VERSION"));
    assert_refused(&run(&args, dir.path()), "--force");
    let mut forced = args.to_vec();
    forced.push("--force");
    assert_ok(&run(&forced, dir.path()));
    // A folder pushrod did not write is never used.
    std::fs::create_dir(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/a.txt"), "x").unwrap();
    let result = run(
        &["simulate", vehicle, "--out", "mine", "--force"],
        dir.path(),
    );
    assert_refused(&result, "not written by pushrod");
}

#[test]
fn a_bad_override_is_blamed_on_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let vehicle = root().join("studies/base/peugeot307_paper.json");
    let out = run(
        &[
            "simulate",
            vehicle.to_str().unwrap(),
            "--out",
            "o",
            "--set",
            "/spring/rate_n_per_m=-5",
            "--set",
            "/nope=1",
        ],
        dir.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--set /nope=1"), "{stderr}");
    assert!(!dir.path().join("o").exists());
    let negative = run(
        &[
            "simulate",
            vehicle.to_str().unwrap(),
            "--out",
            "o",
            "--set",
            "/spring/rate_n_per_m=-5",
        ],
        dir.path(),
    );
    assert_refused(&negative, "<command line>: --set /spring/rate_n_per_m=-5");
}

#[test]
fn echoed_input_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    let mut spec = sweep(3, 0);
    spec["name"] = json!("x/".repeat(5000));
    let path = write_spec(dir.path(), &spec);
    let out = run(&["validate", path.to_str().unwrap()], dir.path());
    assert_refused(&out, "(cut)");
    assert!(text(&out.stderr).len() < 2000);
}

#[test]
fn searches_whose_size_overflows_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    for (population, generations, words) in [
        (4_294_967_296u64, 4_294_967_296u64, "more than 2⁶⁴"),
        (100_000, 1_000, "100000000"),
    ] {
        let spec = json!({
            "schema_version": 1, "name": "p", "objective": {"analytic_test": {"delay_ms": 0}},
            "vehicle": {"a": 0.0, "b": 0.0}, "kind": "pareto",
            "variables": [
                {"name": "a", "path": "/a", "min": 0, "max": 1},
                {"name": "b", "path": "/b", "min": 0, "max": 1}
            ],
            "objectives": [{"metric": "f1", "sense": "minimize"},
                           {"metric": "f2", "sense": "minimize"}],
            "search": {"method": "nsga2", "population": population,
                       "generations": generations, "seed": 1}
        });
        let path = write_spec(dir.path(), &spec);
        for command in ["validate", "run"] {
            let out = run(&[command, path.to_str().unwrap()], dir.path());
            assert_refused(&out, words);
        }
        assert!(!dir.path().join("results").exists(), "nothing written");
    }
}

mod mutated_specs {
    //! Property: a mutated valid spec (a value replaced by another type or an extreme
    //! number, a key removed, an unknown key added) gives exit 0 or 2, never a panic or an
    //! abort, and on exit 2 nothing is written.

    use super::*;
    use proptest::prelude::*;

    /// Every JSON pointer of `value` (objects and arrays included).
    fn pointers(value: &Value, at: String, out: &mut Vec<String>) {
        match value {
            Value::Object(map) => {
                for (k, v) in map {
                    let p = format!("{at}/{}", pushrod::json::escape_pointer(k));
                    out.push(p.clone());
                    pointers(v, p, out);
                }
            }
            Value::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    let p = format!("{at}/{i}");
                    out.push(p.clone());
                    pointers(v, p, out);
                }
            }
            _ => {}
        }
    }

    fn replacements() -> Vec<Value> {
        vec![
            json!(null),
            json!(-1),
            json!(0),
            json!(1e308),
            json!(-1e308),
            json!(1e-320),
            json!(18446744073709551615u64),
            json!("text"),
            json!([]),
            json!({}),
            json!(true),
            json!("x".repeat(10_000)),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        #[test]
        fn exit_0_or_2_and_nothing_written_on_2(pick in 0usize..10_000, with in 0usize..12,
                                                  action in 0u8..3) {
            let mut spec = sweep(4, 0);
            spec["objectives"] = json!([{"metric": "f1", "sense": "minimize"},
                                        {"metric": "f2", "sense": "minimize"}]);
            let mut all = Vec::new();
            pointers(&spec, String::new(), &mut all);
            let target = all[pick % all.len()].clone();
            match action {
                0 => {
                    *spec.pointer_mut(&target).unwrap() = replacements()[with].clone();
                }
                1 => {
                    let (parent, key) = target.rsplit_once('/').unwrap();
                    let parent = if parent.is_empty() { &mut spec } else {
                        spec.pointer_mut(parent).unwrap()
                    };
                    match parent {
                        Value::Object(map) => { map.remove(key); }
                        Value::Array(items) => { items.remove(key.parse::<usize>().unwrap()); }
                        _ => {}
                    }
                }
                _ => {
                    if let Some(Value::Object(map)) = spec.pointer_mut(&target) {
                        map.insert("unknown_key".into(), json!(1));
                    } else {
                        spec["unknown_key"] = json!(1);
                    }
                }
            }
            let dir = tempfile::tempdir().unwrap();
            let path = write_spec(dir.path(), &spec);
            let out = run(&["run", path.to_str().unwrap(), "--out", "o", "--quiet"], dir.path());
            let stderr = text(&out.stderr);
            let code = out.status.code();
            prop_assert!(code == Some(0) || code == Some(2), "{code:?}: {stderr}");
            prop_assert!(!stderr.contains("panicked"), "{stderr}");
            if code == Some(2) {
                prop_assert!(!dir.path().join("o").exists(), "written on exit 2: {stderr}");
                prop_assert_eq!(stderr.lines().filter(|l| !l.is_empty()).count() > 0, true);
            }
        }
    }
}
