//! Shared fixtures and tolerances for the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use pushrod::vehicle::VehicleModel;
use serde_json::Value;

/// Closed-form algebra: round-off only.
pub const TOL_ALGEBRA: f64 = 1e-12;
/// Central finite differences with step ~∛ε·scale: truncation + round-off ≈ 1e-9 relative.
pub const TOL_FD: f64 = 1e-6;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped paper vehicle file.
pub fn paper_vehicle_path() -> PathBuf {
    root().join("studies/base/peugeot307_paper.json")
}

/// The paper vehicle document.
pub fn paper_document() -> Value {
    pushrod::json::read_value(&paper_vehicle_path()).expect("paper vehicle reads")
}

/// The paper vehicle with JSON-pointer patches applied.
pub fn vehicle_with(patches: &[(&str, Value)]) -> VehicleModel {
    let mut doc = paper_document();
    for (pointer, value) in patches {
        pushrod::json::set_pointer(&mut doc, pointer, value.clone()).expect("patch applies");
    }
    let base = paper_vehicle_path();
    VehicleModel::from_document(
        &doc,
        "test vehicle",
        base.parent().unwrap_or(Path::new(".")),
    )
    .unwrap_or_else(|e| panic!("test vehicle is valid: {e}"))
}
