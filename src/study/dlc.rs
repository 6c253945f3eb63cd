//! The double-lane-change objective: the vehicle simulation as a study objective.
//!
//! Each case document is validated like a vehicle file (its `.tir` file is resolved against
//! the folder of the base vehicle file, or of the spec for an inline vehicle) and run through
//! the manoeuvre; the run's scalar metrics are the case's metrics.

use std::path::PathBuf;
use std::sync::Arc;

use serde_json::Value;

use super::objective::{CaseResult, Objective, Recorded, TireCache};
use crate::error::{InputError, Result};
use crate::vehicle::sim::{Discard, Recorder};
use crate::vehicle::{Metrics, VehicleModel, simulate};

/// The double lane change (docs/model.md) as an [`Objective`].
#[derive(Debug, Clone)]
pub struct DoubleLaneChange {
    /// Folder that relative paths in the vehicle document (the tire file) start from.
    base_dir: PathBuf,
    /// The tire files the cases name, parsed once.
    tires: Arc<TireCache>,
}

impl DoubleLaneChange {
    /// The objective for vehicle documents whose relative paths start at `base_dir`.
    pub fn new(base_dir: impl Into<PathBuf>) -> Self {
        Self {
            base_dir: base_dir.into(),
            tires: Arc::default(),
        }
    }

    fn model(&self, document: &Value, file: &str) -> Result<VehicleModel> {
        let read = |path: &std::path::Path| self.tires.load(path);
        VehicleModel::from_document_with_tires(document, file, &self.base_dir, &read)
    }
}

impl Objective for DoubleLaneChange {
    fn metric_names(&self) -> Vec<&'static str> {
        Metrics::names()
    }

    /// The quasi-static model's metrics, and the dynamic model's too for a dynamic vehicle.
    fn default_metrics(&self, base: &Value) -> Vec<&'static str> {
        let dynamic = base.get("model").and_then(Value::as_str) == Some("dynamic");
        crate::vehicle::metrics::METRICS
            .iter()
            .filter(|d| dynamic || !d.dynamic)
            .map(|d| d.name)
            .collect()
    }

    fn metric_unit(&self, metric: &str) -> &'static str {
        crate::units::of_metric(metric)
    }

    fn check(&self, document: &Value, file: &str) -> Vec<InputError> {
        match self.model(document, file) {
            Ok(_) => Vec::new(),
            Err(e) => {
                let list = e.input_errors();
                if list.is_empty() {
                    vec![InputError::new(file, "", e.to_string())]
                } else {
                    list
                }
            }
        }
    }

    fn evaluate(&self, document: &Value) -> CaseResult {
        match self.model(document, "case") {
            Ok(model) => CaseResult::of_run(&simulate(&model, &mut Discard)),
            Err(e) => CaseResult::invalid(e.to_string()),
        }
    }

    fn evaluate_recorded(&self, document: &Value) -> Result<Recorded> {
        let model = self.model(document, "case")?;
        let mut recorder = Recorder::default();
        let outcome = simulate(&model, &mut recorder);
        Ok(Recorded::Vehicle {
            model: Box::new(model),
            outcome,
            rows: recorder.rows,
        })
    }
}
