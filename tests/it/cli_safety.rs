//! Output-folder safety and input limits, as a user meets them: the binary on temporary
//! folders that also hold a user's own files.

use std::path::PathBuf;

use crate::common::cli::Dir;
use crate::common::root;
use serde_json::{Value, json};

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

/// `spec` as the test folder's `spec.json`; its path.
fn write_spec(dir: &Dir, spec: &Value) -> PathBuf {
    dir.write("spec.json", spec.to_string())
}

#[test]
fn force_refuses_a_folder_that_holds_no_run_and_removes_nothing() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(5, 0));
    dir.write("mine/report.md", "my notes");
    let refused = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "mine", "--force"])
        .run_refused();
    assert!(refused.contains("holds no pushrod run"), "{refused}");
    assert_eq!(dir.read("mine/report.md"), "my notes");
}

#[test]
fn a_case_named_like_a_user_folder_is_refused_and_the_folder_kept() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &analytic_simulate("inputs"));
    dir.command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o"])
        .run_ok();
    // A user folder where a case folder would go, in a folder that holds a run.
    let spec = write_spec(&dir, &analytic_simulate("notes"));
    dir.write("o/notes/todo.txt", "keep me");
    let refused = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--force"])
        .run_refused();
    assert!(refused.contains("was not written by pushrod"), "{refused}");
    assert_eq!(dir.read("o/notes/todo.txt"), "keep me");
    // --force replaces the run's own case folder, and stale outputs go with it.
    let spec = write_spec(&dir, &analytic_simulate("inputs"));
    std::fs::remove_dir_all(dir.join("o/notes")).unwrap();
    assert!(dir.join("o/inputs/case.json").is_file());
    dir.command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--force"])
        .run_ok();
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(40, 50));
    let first = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--threads", "1", "--quiet"])
        .spawn();
    // The first run holds the lock once its records file exists.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while !dir.exists("o/evaluations.jsonl") {
        assert!(
            std::time::Instant::now() < deadline,
            "the first run did not start"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    for extra in [&[][..], &["--resume"][..]] {
        let refused = dir
            .command()
            .arg("run")
            .arg(&spec)
            .args(["--out", "o"])
            .args(extra)
            .may_write()
            .run_refused();
        assert!(refused.contains("another pushrod process"), "{refused}");
    }
    first.wait_ok();
    assert_eq!(dir.read_json("o/report.json")["cases"], 40);
}

#[test]
fn resume_of_a_finished_run_does_nothing_and_restores_missing_reports() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(5, 0));
    dir.command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o"])
        .run_ok();
    let report = dir.read_bytes("o/report.json");
    std::fs::remove_file(dir.join("o/report.html")).unwrap();
    let again = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--resume"])
        .run_ok();
    assert!(again.contains("already finished"), "{again}");
    assert!(dir.join("o/report.html").is_file());
    assert_eq!(dir.read_bytes("o/report.json"), report);
}

#[test]
fn a_planted_symlink_is_not_written_through() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(5, 0));
    let outside = dir.write("precious.txt", "untouched");
    dir.create_dir("o");
    std::os::unix::fs::symlink(&outside, dir.join("o/evaluations.csv")).unwrap();
    // The link is met where the finished run's table goes, after its records are stored.
    let refused = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o"])
        .may_write()
        .run_refused();
    assert!(refused.contains("symbolic link"), "{refused}");
    assert_eq!(dir.read("precious.txt"), "untouched");
    assert!(!dir.exists("o/report.json"));
}

#[test]
fn shard_counts_above_the_case_count_are_refused() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(5, 0));
    let refused = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--shard", "0/6"])
        .run_refused();
    assert!(
        refused.contains("at most as many shards as cases (5)"),
        "{refused}"
    );
}

#[test]
fn merging_twice_is_a_no_op_and_a_merge_is_never_overwritten_silently() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(6, 0));
    let run = |extra: &[&str]| {
        dir.command()
            .arg("run")
            .arg(&spec)
            .args(["--out", "o"])
            .args(extra)
            .run_ok()
    };
    for shard in ["0/2", "1/2"] {
        run(&["--shard", shard]);
    }
    dir.command().args(["merge", "o"]).run_ok();
    let report = dir.read_bytes("o/report.json");
    let again = dir.command().args(["merge", "o"]).run_ok();
    assert!(again.contains("already merged"), "{again}");
    assert_eq!(dir.read_bytes("o/report.json"), report);
    // Different shard results (a shard run again after its records were replaced).
    let lines: Vec<String> = dir
        .read("o/shards/shard-1-of-2.jsonl")
        .lines()
        .map(str::to_string)
        .collect();
    dir.write(
        "o/shards/shard-1-of-2.jsonl",
        format!("{}\n", lines[..lines.len() - 1].join("\n")),
    );
    std::fs::remove_file(dir.join("o/shards/shard-1-of-2.json")).unwrap();
    run(&["--shard", "1/2", "--resume"]);
    let refused = dir.command().args(["merge", "o"]).run_refused();
    assert!(refused.contains("use --force"), "{refused}");
    dir.command().args(["merge", "o", "--force"]).run_ok();
}

#[test]
fn an_edited_record_is_detected_on_resume() {
    let dir = Dir::new();
    let spec = write_spec(&dir, &sweep(6, 0));
    dir.command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--threads", "1"])
        .env(pushrod::study::store::ABORT_AFTER_RECORDS, "3")
        .run_aborted();
    let edited =
        dir.read("o/evaluations.jsonl")
            .replacen("\"status\":\"ok\"", "\"status\":\"failed\"", 1);
    dir.write("o/evaluations.jsonl", edited);
    let refused = dir
        .command()
        .arg("run")
        .arg(&spec)
        .args(["--out", "o", "--resume"])
        .run_refused();
    assert!(refused.contains("checksum"), "{refused}");
}

#[test]
fn an_analytic_delay_that_would_hang_the_run_is_refused() {
    // Found by the mutated-spec property test: u64::MAX ms per case slept for ever.
    let dir = Dir::new();
    let mut spec = sweep(2, 0);
    spec["objective"]["analytic_test"]["delay_ms"] = json!(u64::MAX);
    let path = write_spec(&dir, &spec);
    let refused = dir
        .command()
        .arg("run")
        .arg(&path)
        .args(["--out", "o"])
        .run_refused();
    assert!(
        refused.contains("/objective/analytic_test/delay_ms"),
        "{refused}"
    );
    assert!(!dir.exists("o"));
}

#[test]
fn merge_of_a_folder_without_a_study_writes_nothing() {
    let dir = Dir::new();
    dir.command().args(["merge", "missing"]).run_refused();
    assert!(!dir.exists("missing"));
}

#[test]
fn inputs_must_be_regular_files() {
    let dir = Dir::new();
    for (args, words) in [
        (vec!["run", "/dev/zero"], "expected a regular file"),
        (vec!["validate", "/tmp"], "expected a regular file"),
        (vec!["simulate", "/dev/null"], "expected a regular file"),
    ] {
        let refused = dir.command().args(&args).run_refused();
        assert!(refused.contains(words), "{args:?}: {refused}");
    }
}

#[test]
fn ranges_of_infinite_width_and_repeated_pointers_are_refused() {
    let dir = Dir::new();
    let mut spec = sweep(3, 0);
    spec["variables"][0]["min"] = json!(-1e308);
    spec["variables"][0]["max"] = json!(1e308);
    spec["variables"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "b", "path": "/a", "values": [0.1]}));
    let path = write_spec(&dir, &spec);
    let refused = dir.command().arg("run").arg(&path).run_refused();
    assert!(refused.contains("/variables/0/max"), "{refused}");
    assert!(refused.contains("/variables/1/path"), "{refused}");
    assert!(!dir.exists("results"), "nothing written");
}

#[test]
fn simulate_keeps_an_earlier_run_and_records_its_overrides() {
    let dir = Dir::new();
    let vehicle = root().join("studies/base/peugeot307_paper.json");
    let simulate = |extra: &[&str]| {
        let mut command = dir.command();
        command
            .arg("simulate")
            .arg(&vehicle)
            .args(["--out", "o", "--set", "/vsa/springs=0"])
            .args(extra);
        command
    };
    simulate(&[]).run_ok();
    let metrics = dir.read_json("o/metrics.json");
    assert_eq!(metrics["overrides"], json!(["/vsa/springs=0"]));
    assert_eq!(metrics["tool_version"], env!("CARGO_PKG_VERSION"));
    let refused = simulate(&[]).run_refused();
    assert!(refused.contains("--force"), "{refused}");
    simulate(&["--force"]).run_ok();
    // A folder pushrod did not write is never used.
    dir.write("mine/a.txt", "x");
    let refused = dir
        .command()
        .arg("simulate")
        .arg(&vehicle)
        .args(["--out", "mine", "--force"])
        .run_refused();
    assert!(refused.contains("not written by pushrod"), "{refused}");
}

#[test]
fn a_bad_override_is_blamed_on_the_flag() {
    let dir = Dir::new();
    let vehicle = root().join("studies/base/peugeot307_paper.json");
    let refused = dir
        .command()
        .arg("simulate")
        .arg(&vehicle)
        .args(["--out", "o", "--set", "/spring/rate_n_per_m=-5"])
        .args(["--set", "/nope=1"])
        .run_refused();
    assert!(refused.contains("--set /nope=1"), "{refused}");
    assert!(!dir.exists("o"));
    let negative = dir
        .command()
        .arg("simulate")
        .arg(&vehicle)
        .args(["--out", "o", "--set", "/spring/rate_n_per_m=-5"])
        .run_refused();
    assert!(
        negative.contains("<command line>: --set /spring/rate_n_per_m=-5"),
        "{negative}"
    );
}

#[test]
fn echoed_input_is_cut() {
    let dir = Dir::new();
    let mut spec = sweep(3, 0);
    spec["name"] = json!("x/".repeat(5000));
    let path = write_spec(&dir, &spec);
    let refused = dir.command().arg("validate").arg(&path).run_refused();
    assert!(refused.contains("(cut)"), "{refused}");
    assert!(refused.len() < 2000);
}

#[test]
fn searches_whose_size_overflows_are_refused_before_anything_runs() {
    let dir = Dir::new();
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
        let path = write_spec(&dir, &spec);
        for command in ["validate", "run"] {
            let refused = dir.command().arg(command).arg(&path).run_refused();
            assert!(refused.contains(words), "{command}: {refused}");
        }
        assert!(!dir.exists("results"), "nothing written");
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
            let dir = Dir::new();
            let path = write_spec(&dir, &spec);
            let ran = dir
                .command()
                .arg("run")
                .arg(&path)
                .args(["--out", "o", "--quiet"])
                .run_ok_or_refused();
            if let Err(refused) = ran {
                prop_assert!(!dir.exists("o"), "written on exit 2: {refused}");
            }
        }
    }
}
