//! Error messages as a user meets them: every problem of a spec in one pass, the nearest
//! name for a misspelt key, metric or variant, the command to use for a file of another
//! kind, and the `.tir` warnings, each printed once.

use crate::common::cli::Dir;
use crate::common::root;
use serde_json::{Value, json};

/// A test folder with the analytic sweep of tests/data edited by `edit`, as `spec.json`.
fn spec_with(edit: impl FnOnce(&mut Value)) -> (Dir, String) {
    let dir = Dir::new();
    dir.copy("tests/data/vehicle_small.json");
    let mut spec: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("tests/data/sweep.json")).unwrap(),
    )
    .unwrap();
    edit(&mut spec);
    dir.write("spec.json", spec.to_string());
    (dir, "spec.json".to_string())
}

#[test]
fn a_spec_with_three_kinds_of_errors_lists_all_three_in_one_pass() {
    // An unknown key (serde), a pointer that addresses nothing, a misspelt metric.
    let (dir, spec) = spec_with(|s| {
        s["variables"][0]["colour"] = json!("red");
        s["variables"][2]["path"] = json!("/spring/rate");
        s["metrics"] = json!(["f1", "f3"]);
    });
    for command in ["validate", "run", "eval"] {
        let mut args = vec![command, spec.as_str()];
        if command == "eval" {
            args.extend(["--points", "points.csv"]);
        }
        assert_eq!(
            dir.command().args(&args).run_refused(),
            "pushrod: spec.json: /variables/0/colour: unknown field `colour`; expected one of \
             `name`, `path`, `min`, `max`, `values`, `unit`\n\
             spec.json: /variables/2/path: expected a pointer to a number of the vehicle \
             document, found '/spring/rate', which addresses no entry\n\
             spec.json: /metrics/1: expected a metric of the objective, found 'f3'; did you \
             mean 'f1'?\n",
            "{command}"
        );
    }
    // Without a structural error: a range error, a pointer error and a metric together.
    let (dir, spec) = spec_with(|s| {
        s["variables"][0]["min"] = json!(90000);
        s["variables"][2]["path"] = json!("/spring/rate");
        s["objectives"][0]["metric"] = json!("f_1");
    });
    let text = dir.command().args(["validate", &spec]).run_refused();
    for words in [
        "spec.json: /variables/0/max: expected max ≥ min (90000), found 80000",
        "spec.json: /variables/2/path: expected a pointer",
        "spec.json: /objectives/0/metric: expected a metric of the objective, found 'f_1'; did \
         you mean 'f1'?",
    ] {
        assert!(text.contains(words), "expected '{words}' in '{text}'");
    }
    assert_eq!(text.lines().count(), 3, "{text}");
}

#[test]
fn misspelt_keys_and_variants_get_the_nearest_name() {
    let (dir, spec) = spec_with(|s| {
        let kind = s.as_object_mut().unwrap().remove("kind").unwrap();
        s["kindd"] = kind;
        s["sampling"]["method"] = json!("gird");
        s["variables"][1]["nmae"] = json!("x");
    });
    let text = dir.command().args(["validate", &spec]).run_refused();
    for words in [
        "spec.json: /kindd: unknown field `kindd`; did you mean `kind`?",
        "spec.json: /sampling/method: unknown variant `gird`, expected one of `grid`, \
         `values`, `lhs`, `sobol`; did you mean `grid`?",
        "spec.json: /variables/1/nmae: unknown field `nmae`; did you mean `name`?",
    ] {
        assert!(text.contains(words), "expected '{words}' in '{text}'");
    }

    // A vehicle file: serde's list of expected fields gives the hint.
    let dir = Dir::new();
    let mut doc: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("studies/base/peugeot307_paper.json")).unwrap(),
    )
    .unwrap();
    doc["tire"]["file"] = json!(root().join("studies/base/tire_205_60R15.tir"));
    let steer = doc["vsa"]
        .as_object_mut()
        .unwrap()
        .remove("schedule")
        .unwrap();
    doc["vsa"]["shedule"] = steer;
    dir.write("v.json", doc.to_string());
    let text = dir
        .command()
        .args(["simulate", "v.json", "--out", "o"])
        .run_refused();
    assert!(
        text.starts_with("pushrod: v.json: /vsa/shedule: unknown field `shedule`, expected one of")
            && text.trim_end().ends_with("; did you mean `schedule`?"),
        "{text}"
    );
    assert!(!dir.exists("o"));
}

#[test]
fn a_file_of_another_kind_names_the_command_that_reads_it() {
    let studies = root().join("studies");
    let cases = [
        (
            vec!["simulate", "paper_dlc.json", "--out", "/nonexistent/o"],
            "pushrod: paper_dlc.json: expected a vehicle file, found a study spec: use \
             `pushrod run (or validate, eval)`\n",
        ),
        (
            vec![
                "run",
                "base/peugeot307_paper.json",
                "--out",
                "/nonexistent/o",
            ],
            "pushrod: base/peugeot307_paper.json: expected a study spec, found a vehicle \
             file: use `pushrod simulate`\n",
        ),
        (
            vec!["validate", "base/peugeot307_paper.json"],
            "pushrod: base/peugeot307_paper.json: expected a study spec, found a vehicle \
             file: use `pushrod simulate`\n",
        ),
        (
            vec!["validate", "base/tire_205_60R15.tir"],
            "pushrod: base/tire_205_60R15.tir: expected a study spec, found a .tir tire \
             file: use `pushrod tire curve (or invert)`\n",
        ),
        (
            vec!["mechanism", "paper_dlc.json"],
            "pushrod: paper_dlc.json: expected a mechanism file, found a study spec: use \
             `pushrod run (or validate, eval)`\n",
        ),
        (
            vec![
                "simulate",
                "mechanisms/four_bar.json",
                "--out",
                "/nonexistent/o",
            ],
            "pushrod: mechanisms/four_bar.json: expected a vehicle file, found a mechanism \
             file: use `pushrod mechanism`\n",
        ),
        (
            vec![
                "tire",
                "curve",
                "base/peugeot307_paper.json",
                "--fz",
                "4000",
                "--alpha-deg",
                "1",
            ],
            "pushrod: base/peugeot307_paper.json: line 1: expected a .tir property file \
             ([SECTION] headers, KEY = value lines), found a JSON document; a vehicle file \
             names its .tir file at /tire/file\n",
        ),
    ];
    let dir = Dir::new();
    for (args, expected) in cases {
        let refused = dir
            .command()
            .current_dir(&studies)
            .args(&args)
            .run_refused();
        assert_eq!(refused, expected);
    }
}

#[test]
fn ignored_tir_contents_are_warned_about_once() {
    let dir = Dir::new();
    let text = std::fs::read_to_string(root().join("studies/base/tire_205_60R15.tir")).unwrap();
    let text = text
        .replace(
            "[LATERAL_COEFFICIENTS]",
            "[LATERAL_COEFFICIENTS]\nPKY6 = -0.9\nPPY1 = 0.3\nPPY2 = 0",
        )
        .replace(
            "[VERTICAL]",
            "[OPERATING_CONDITIONS]\nINFLPRES = 180000\n[VERTICAL]",
        );
    dir.write("mf61.tir", text);
    for args in [
        vec![
            "tire",
            "curve",
            "mf61.tir",
            "--fz",
            "2000,4000",
            "--alpha-deg",
            "-2:2:1",
        ],
        vec!["tire", "invert", "mf61.tir", "--fz", "4000", "--fy", "1000"],
    ] {
        let text = dir.command().args(&args).run_with_code(0).stderr;
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert_eq!(
            lines[0],
            "pushrod: warning: mf61.tir: the MF 6.x terms PKY6, PPY1 are ignored: the lateral \
             force uses the MF 5.2 equations, exact at zero camber and nominal pressure only"
        );
        assert!(
            lines[1].starts_with("pushrod: warning: mf61.tir: line ")
                && lines[1].contains("INFLPRES: the inflation pressure 180000 is ignored"),
            "{text}"
        );
    }
    // The shipped file gives no warning.
    let out = dir
        .command()
        .current_dir(root().join("studies"))
        .args(["tire", "invert", "base/tire_205_60R15.tir"])
        .args(["--fz", "4000", "--fy", "1"])
        .run_with_code(0);
    assert!(out.stderr.is_empty(), "{}", out.stderr);
}

/// A command-line mistake (an unknown or misspelt subcommand or flag, a non-number, a missing
/// argument) is one line with clap's message, its tip and the command's usage, exit 2;
/// `--help`, `--version` and a bare `pushrod` still print clap's help.
#[test]
fn a_command_line_mistake_is_one_line() {
    let dir = Dir::new();
    let pushrod = || {
        let mut command = dir.command();
        command.current_dir(root());
        command
    };
    let vehicle = "studies/base/peugeot307_paper.json";
    for (args, expected) in [
        (
            &["simulate", vehicle, "--forse"][..],
            "pushrod: unexpected argument '--forse' found; a similar argument exists: '--force' (usage: pushrod simulate --force <VEHICLE>)\n",
        ),
        (
            &["simulat"][..],
            "pushrod: unrecognized subcommand 'simulat'; a similar subcommand exists: 'simulate' (usage: pushrod <COMMAND>)\n",
        ),
        (
            &["simulate", vehicle, "--every", "x"][..],
            "pushrod: invalid value 'x' for '--every <K>': invalid digit found in string\n",
        ),
        (
            &["simulate"][..],
            "pushrod: the following required arguments were not provided: <VEHICLE> (usage: pushrod simulate <VEHICLE>)\n",
        ),
    ] {
        assert_eq!(pushrod().args(args).run_refused(), expected);
    }
    let help = pushrod().args(["simulate", "--help"]).run_ok();
    assert!(help.contains("--every <K>"), "{help}");
    let version = pushrod().arg("--version").run_ok();
    assert!(version.starts_with("pushrod "), "{version}");
    let bare = pushrod().run_with_code(2).stderr;
    assert!(bare.contains("Usage: pushrod <COMMAND>"), "{bare}");
}
