//! Issue 14: the fast default solver settings give the metrics of a converged reference.
//!
//! Each shipped base vehicle runs twice, with its own settings and with the slip solve
//! converged to 1e-14 rad; every real metric must agree to 1e-8 relative, every count and the
//! status exactly (docs/performance.md states the tolerances this buys).

use std::path::Path;

use pushrod::vehicle::metrics::{Kind, METRICS};
use pushrod::vehicle::run::Discard;
use pushrod::vehicle::{RunOutcome, VehicleModel, simulate};
use serde_json::{Value, json};

use crate::common::root;

/// Relative agreement of the real metrics.
const REL: f64 = 1e-8;

/// Largest loop-closure error either run may report: it is round-off, not a result.
const CLOSURE_ROUND_OFF_M: f64 = 1e-12;

/// The vehicle file at `path` with each pointer set or added (a default setting may be
/// absent from the file).
fn patched(path: &Path, patches: &[(&str, Value)]) -> Value {
    let mut doc = pushrod::json::read_value(path).expect("vehicle reads");
    for (pointer, value) in patches {
        let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
        let object = doc.pointer_mut(parent).and_then(Value::as_object_mut);
        object
            .expect("the parent exists")
            .insert(key.to_string(), value.clone());
    }
    doc
}

fn run(path: &Path, patches: &[(&str, Value)]) -> RunOutcome {
    let doc = patched(path, patches);
    let base = path.parent().expect("a folder");
    let model = VehicleModel::from_document(&doc, "test vehicle", base).expect("valid");
    simulate(&model, &mut Discard)
}

/// Every metric of `fast` against `reference`.
fn assert_agree(name: &str, fast: &RunOutcome, reference: &RunOutcome) {
    assert_eq!(fast.status, reference.status, "{name}: status");
    assert_eq!(
        fast.metrics.lift_tire, reference.metrics.lift_tire,
        "{name}: lift_tire"
    );
    for def in METRICS {
        let (a, b) = ((def.get)(&fast.metrics), (def.get)(&reference.metrics));
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) if def.kind == Kind::Count => {
                assert_eq!(a, b, "{name}: {}", def.name);
            }
            (Some(a), Some(b)) if def.name == "max_closure_error_m" => {
                assert!(
                    a < CLOSURE_ROUND_OFF_M && b < CLOSURE_ROUND_OFF_M,
                    "{name}: {a} {b}"
                );
            }
            (Some(a), Some(b)) => {
                let scale = a.abs().max(b.abs());
                assert!(
                    (a - b).abs() <= REL * scale || a == b,
                    "{name}: {} = {a} against the reference {b} (relative {:.1e})",
                    def.name,
                    (a - b).abs() / scale
                );
            }
            _ => panic!("{name}: {} is {a:?} against the reference {b:?}", def.name),
        }
    }
}

fn check(file: &str, patches: &[(&str, Value)]) {
    let path = root().join("studies/base").join(file);
    let fast = run(&path, patches);
    let mut converged = patches.to_vec();
    converged.push(("/simulation/slip_tolerance_rad", json!(1e-14)));
    let reference = run(&path, &converged);
    assert_agree(file, &fast, &reference);
}

#[test]
fn quasi_static_paper_run_matches_the_converged_reference() {
    check("peugeot307_paper.json", &[]);
    check("peugeot307_switching.json", &[]);
}

#[test]
fn dynamic_paper_run_matches_the_converged_reference() {
    check("peugeot307_dynamic.json", &[]);
    // The dynamic model's kinematic turn (verification mode) solves the quasi-static slip
    // balance in every evaluation.
    check(
        "peugeot307_dynamic.json",
        &[
            ("/dynamic/turn", json!("kinematic")),
            ("/dynamic/relaxation_length_m", json!(0.0)),
        ],
    );
}

/// The paper vehicle with error control, against a fine fixed-step reference (0.1 ms): the
/// wheel-lift margin within 1e-5 with fewer steps than the 1 ms default run.
#[test]
fn error_controlled_run_keeps_the_margin_within_its_stated_error() {
    let path = root().join("studies/base/peugeot307_paper.json");
    let adaptive = run(
        &path,
        &[
            ("/simulation/integrator", json!("exponential_adaptive")),
            ("/simulation/dt_s", json!(0.005)),
            ("/simulation/tolerance_m", json!(1e-4)),
        ],
    );
    let fine = run(&path, &[("/simulation/dt_s", json!(1e-4))]);
    assert_eq!(adaptive.status, fine.status);
    let (a, f) = (&adaptive.metrics, &fine.metrics);
    assert!(
        (a.wheel_lift_margin - f.wheel_lift_margin).abs() < 1e-5,
        "{} vs {}",
        a.wheel_lift_margin,
        f.wheel_lift_margin
    );
    assert!((a.min_margin_time_s - f.min_margin_time_s).abs() < 1e-3);
    assert!(a.steps < 500, "{} steps", a.steps);
}

/// A wheel that lifts: with variable steps the lift time is still interpolated between the
/// two rows around the sign change of the normal force.
#[test]
fn error_controlled_run_finds_the_lift_time() {
    let path = root().join("studies/base/peugeot307_paper.json");
    let high_cg = ("/cg/height_m", json!(0.95));
    let adaptive = run(
        &path,
        &[
            high_cg.clone(),
            ("/simulation/integrator", json!("exponential_adaptive")),
            ("/simulation/dt_s", json!(0.005)),
        ],
    );
    let fine = run(&path, &[high_cg, ("/simulation/dt_s", json!(1e-4))]);
    let (a, f) = (&adaptive.metrics, &fine.metrics);
    assert_eq!(a.lift_tire, f.lift_tire);
    let (ta, tf) = (a.lift_time_s.expect("lifts"), f.lift_time_s.expect("lifts"));
    assert!((ta - tf).abs() < 1e-4, "{ta} vs {tf}");
}

#[test]
fn error_control_settings_are_checked() {
    let path = root().join("studies/base/peugeot307_paper.json");
    let load = |patches: &[(&str, Value)]| {
        let doc = patched(&path, patches);
        VehicleModel::from_document(&doc, "v.json", path.parent().expect("a folder"))
            .err()
            .map(|e| e.to_string())
    };
    let without_adaptive = load(&[("/simulation/tolerance_m", json!(1e-4))]).expect("refused");
    assert!(
        without_adaptive.contains("v.json") && without_adaptive.contains("/simulation/tolerance_m"),
        "{without_adaptive}"
    );
    assert!(!without_adaptive.contains('\n'));
    let negative = load(&[
        ("/simulation/integrator", json!("exponential_adaptive")),
        ("/simulation/tolerance_m", json!(-1.0)),
    ])
    .expect("refused");
    assert!(negative.contains("/simulation/tolerance_m"), "{negative}");
    let dynamic = root().join("studies/base/peugeot307_dynamic.json");
    let mut doc = pushrod::json::read_value(&dynamic).expect("reads");
    doc["simulation"]["integrator"] = json!("exponential_adaptive");
    let e = VehicleModel::from_document(&doc, "d.json", dynamic.parent().expect("a folder"))
        .expect_err("refused");
    assert!(e.to_string().contains("/simulation/integrator"), "{e}");
    assert!(load(&[("/simulation/integrator", json!("exponential_adaptive"))]).is_none());
}
