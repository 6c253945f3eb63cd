//! Issue 14: the fast default solver settings give the metrics of a converged reference.
//!
//! Each shipped base vehicle runs twice, with its own settings and with the slip solve
//! converged to 1e-14 rad; every real metric must agree to 1e-8 relative, every count and the
//! status exactly (docs/performance.md states the tolerances this buys).

use std::path::Path;

use pushrod::vehicle::metrics::{Kind, METRICS};
use pushrod::vehicle::sim::Discard;
use pushrod::vehicle::{RunOutcome, VehicleModel, simulate};
use serde_json::{Value, json};

use crate::common::root;

/// Relative agreement of the real metrics.
const REL: f64 = 1e-8;

/// Largest loop-closure error either run may report: it is round-off, not a result.
const CLOSURE_ROUND_OFF_M: f64 = 1e-12;

fn run(path: &Path, patches: &[(&str, Value)]) -> RunOutcome {
    let mut doc = pushrod::json::read_value(path).expect("vehicle reads");
    for (pointer, value) in patches {
        // Set or add the key (a default setting may be absent from the file).
        let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
        let object = doc.pointer_mut(parent).and_then(Value::as_object_mut);
        object
            .expect("the parent exists")
            .insert(key.to_string(), value.clone());
    }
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
