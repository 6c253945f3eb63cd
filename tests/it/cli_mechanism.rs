//! The `mechanism` command on the shipped files and on broken files.

use serde_json::Value;

use crate::common::cli::{Dir, TestCommand};
use crate::common::root;

/// The analysis of the shipped mechanism file `name`.
fn shipped(name: &str) -> Value {
    let stdout = Dir::new()
        .command()
        .arg("mechanism")
        .arg(root().join("studies/mechanisms").join(name))
        .run_ok();
    serde_json::from_str(&stdout).expect("JSON on stdout")
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

#[test]
fn four_bar_file_reproduces_the_oracle() {
    let v = shipped("four_bar.json");
    assert_eq!(v["mobility"], 1);
    assert_eq!(v["rank_motion"], 3);
    assert_eq!(v["rank_action"], 9);
    assert_eq!(v["degree_of_constraint"], 1);
    assert_eq!(v["status"], "ok");
    assert_eq!(v["redundancy_rule"], "determinate");
    let vel = &v["velocities"];
    for (k, e) in [
        ("a", 1.0),
        ("b", -1.143090952),
        ("c", 0.686836568),
        ("d", 0.543745617),
    ] {
        assert!((num(&vel[k]) - e).abs() < 1e-9, "{k}: {}", vel[k]);
    }
    assert!((num(&v["actuators"]["a"]) - 5.437456).abs() < 1e-6);
    let a = &v["actions"]["a"]["reactions"];
    assert!((num(&a[0]) + 3.797863).abs() < 1e-6 && (num(&a[1]) + 1.140636).abs() < 1e-6);
    let d = &v["actions"]["d"]["reactions"];
    assert!((num(&d[0]) - 3.797863).abs() < 1e-6 && (num(&d[1]) - 1.140636).abs() < 1e-6);
    // Point C on the rocker: ω4 × (C − D).
    let w4 = num(&vel["d"]);
    let c = [4.830950434, 2.882624043];
    let p = &v["points"]["C"];
    assert!((num(&p[0]) + w4 * c[1]).abs() < 1e-8 && (num(&p[1]) - w4 * (c[0] - 4.0)).abs() < 1e-8);
}

#[test]
fn slider_crank_file_reproduces_the_oracle() {
    let v = shipped("slider_crank.json");
    assert_eq!(v["mobility"], 1);
    assert_eq!(v["status"], "ok");
    let vel = &v["velocities"];
    for (k, e) in [("b", -1.292770022), ("c", 0.292770022), ("d", -0.646385011)] {
        assert!((num(&vel[k]) - e).abs() < 1e-9, "{k}: {}", vel[k]);
    }
    // Virtual power: T·ω + F·v = 0 with F = −100 N along x on the slider.
    let t = num(&v["actuators"]["a"]);
    assert!((t + (-100.0) * num(&vel["d"])).abs() < 1e-9, "T = {t}");
    assert!((num(&v["points"]["B"][0]) - num(&vel["d"])).abs() < 1e-12);
}

/// `text` as `m.json` in a new test folder, and the command `pushrod mechanism` of it.
fn mechanism_file(text: &str) -> (Dir, TestCommand) {
    let dir = Dir::new();
    let path = dir.write("m.json", text);
    let mut command = dir.command();
    command.arg("mechanism").arg(path);
    (dir, command)
}

const GOOD: &str = r#"{"bodies": ["ground", "crank", "coupler", "rocker"],
 "couplings": [
  {"name": "a", "tail": "ground", "head": "crank", "type": "revolute", "at": [0, 0]},
  {"name": "b", "tail": "crank", "head": "coupler", "type": "revolute", "at": [1, 1.7320508075688772]},
  {"name": "c", "tail": "coupler", "head": "rocker", "type": "revolute", "at": [4.830950434138013, 2.882624043472518]},
  {"name": "d", "tail": "ground", "head": "rocker", "type": "revolute", "at": [4, 0]}],
 "inputs": {"a": 1.0}, "actuators": ["a"],
 "loads": [{"name": "M", "body": "rocker", "moment": -10.0}]}"#;

#[test]
fn broken_files_exit_2_naming_the_entry() {
    // The base file is valid.
    mechanism_file(GOOD).1.run_ok();
    let cases = [
        (
            GOOD.replace(
                r#""name": "d", "tail": "ground", "head": "rocker""#,
                r#""name": "d", "tail": "ground", "head": "rockr""#,
            ),
            "/couplings/3/head",
        ),
        (
            GOOD.replace(r#"{"name": "c""#, r#"{"name": "b""#),
            "/couplings/2/name",
        ),
        (
            GOOD.replace(
                r#""type": "revolute", "at": [0, 0]}"#,
                r#""type": "prismatic", "at": [0, 0], "direction": [0, 0]}"#,
            ),
            "/couplings/0/direction",
        ),
        (
            GOOD.replace(r#""inputs""#, r#""speed": 3, "inputs""#),
            "unknown field `speed`",
        ),
        (
            GOOD.replace(r#""at": [0, 0]}"#, r#""at": [0, 0], "colour": 1}"#),
            "/couplings/0",
        ),
        (
            GOOD.replace(r#""body": "rocker""#, r#""body": "moon""#),
            "/loads/0/body",
        ),
        (
            GOOD.replace(r#""actuators": ["a"]"#, r#""actuators": ["z"]"#),
            "/actuators/0",
        ),
        (
            GOOD.replace(r#""inputs": {"a": 1.0}"#, r#""inputs": {"q": 1.0}"#),
            "/inputs/q",
        ),
        (
            GOOD.replace(
                r#""type": "revolute", "at": [4, 0]"#,
                r#""type": "hinge", "at": [4, 0]"#,
            ),
            "/couplings/3/type",
        ),
        (
            GOOD.replace("\"ground\", \"crank\"", "\"ground\", \"crank\", \"lost\""),
            "/bodies/2",
        ),
        (GOOD.replace("]}", "]"), "line"),
    ];
    for (text, needle) in cases {
        let err = mechanism_file(&text).1.run_refused();
        assert!(err.contains("m.json"), "names the file: {err}");
        assert!(err.contains(needle), "expected '{needle}' in: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    }
}

fn analyse(text: &str) -> Value {
    let out = mechanism_file(text).1.run_ok();
    serde_json::from_str(&out).expect("JSON on stdout")
}

#[test]
fn constrained_qp_file_splits_the_push_between_friction_and_actuator() {
    // Block on a flat contact, P = 90 N sideways, W = 100 N, μ = 0.6: friction takes
    // μW = 60 N, the actuator the remaining 30 N (closed form).
    let v = analyse(
        r#"{"bodies": ["ground", "block"],
 "couplings": [{"name": "slide", "tail": "ground", "head": "block", "type": "prismatic", "at": [0, 0], "direction": [1, 0]}],
 "actuators": ["slide"],
 "loads": [{"name": "P", "body": "block", "force": [90, -100], "at": [0, 0]}],
 "unilateral": ["slide/0"],
 "friction": [{"freedom": "slide", "normal": "slide/0", "mu": 0.6}],
 "redundancy": "constrained_qp"}"#,
    );
    assert_eq!(v["redundancy_rule"], "constrained_qp");
    assert_eq!(v["status_detail"]["statics"], "ok");
    assert!((num(&v["actuators"]["slide"]) + 30.0).abs() < 1e-6);
    assert!((num(&v["friction"]["slide"]) + 60.0).abs() < 1e-6);
    assert!((num(&v["actions"]["slide"]["reactions"][0]) - 100.0).abs() < 1e-6);
}

#[test]
fn missing_inputs_and_unbalanced_loads_are_statuses_not_errors() {
    let v = analyse(&GOOD.replace(r#""inputs": {"a": 1.0}, "actuators": ["a"],"#, ""));
    assert_eq!(v["status"], "underdetermined");
    let suggested = v["status_detail"]["kinematics"]["suggested_inputs"]
        .as_array()
        .unwrap();
    assert_eq!(
        suggested.len(),
        1,
        "one input drives a four-bar: {suggested:?}"
    );
    assert_eq!(v["status_detail"]["statics"]["status"], "unbalanced");
    assert!(num(&v["residual"]) > 1.0);
}

/// A mechanism too large for the dense Davies solve is refused at once, naming the sections.
#[test]
fn an_oversized_mechanism_is_refused_before_it_is_solved() {
    let n = pushrod::mechanism::MAX_BODIES + 1;
    let bodies: Vec<String> = std::iter::once("ground".to_string())
        .chain((0..n).map(|i| format!("b{i}")))
        .collect();
    let couplings: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            serde_json::json!({"name": format!("c{i}"), "tail": bodies[i], "head": bodies[i + 1],
                               "type": "revolute", "at": [i as f64, 0.0]})
        })
        .collect();
    let (_dir, mut mechanism) =
        mechanism_file(&serde_json::json!({"bodies": bodies, "couplings": couplings}).to_string());
    let started = std::time::Instant::now();
    let err = mechanism.run_refused();
    assert!(
        err.contains("/bodies: expected at most 500 entries"),
        "{err}"
    );
    assert!(
        started.elapsed().as_secs() < 10,
        "refused only after solving"
    );
}
