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
use crate::vehicle::metrics::{MetricDef, Scope};
use crate::vehicle::run::{Discard, Recorder};
use crate::vehicle::{Metrics, VehicleModel, run};

/// Why the runs of `model` do not compute metric `d`, or `None` when they do (a track's
/// metrics need the dynamic model first).
fn unavailable(model: &VehicleModel, d: &MetricDef) -> Option<&'static str> {
    if model.computes(d.scope) {
        return None;
    }
    let missing = if d.scope == Scope::Track && !model.computes(Scope::Dynamic) {
        Scope::Dynamic
    } else {
        d.scope
    };
    Some(missing.requirement())
}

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

    /// The metrics this base document's runs compute: the quasi-static model's, the dynamic
    /// model's too for a dynamic vehicle, a driven track's for a track manoeuvre, the critical
    /// speed's for a vehicle with a `critical_speed` section.
    /// (A base document that is no vehicle on its own, which the case checks report, gets
    /// the metrics every run computes.)
    fn default_metrics(&self, base: &Value) -> Vec<&'static str> {
        let model = self.model(base, "base").ok();
        crate::vehicle::metrics::METRICS
            .iter()
            .filter(|d| match &model {
                Some(model) => model.computes(d.scope),
                None => d.scope == Scope::Every,
            })
            .map(|d| d.name)
            .collect()
    }

    fn unavailable(&self, base: &Value, metric: &str) -> Option<&'static str> {
        let d = crate::vehicle::metrics::metric(metric)?;
        unavailable(&self.model(base, "base").ok()?, d)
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
            Ok(model) => CaseResult::of_run(&run(&model, &mut Discard)),
            Err(e) => CaseResult::invalid(e.to_string()),
        }
    }

    fn evaluate_recorded(&self, document: &Value) -> Result<Recorded> {
        let model = self.model(document, "case")?;
        let mut recorder = Recorder::default();
        let outcome = run(&model, &mut recorder);
        Ok(Recorded::Vehicle {
            model: Box::new(model),
            outcome,
            rows: recorder.rows,
        })
    }
}
