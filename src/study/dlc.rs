//! The double-lane-change objective: the vehicle simulation as a study objective.
//!
//! Each case document is validated like a vehicle file (its `.tir` file is resolved against
//! the folder of the base vehicle file, or of the spec for an inline vehicle) and run through
//! the manoeuvre; the run's scalar metrics are the case's metrics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::objective::{CaseResult, Objective};
use crate::error::{InputError, Result};
use crate::report::compare::{CaseSummary, write_comparison};
use crate::report::run::write_run;
use crate::vehicle::sim::{Discard, Recorder};
use crate::vehicle::{Metrics, RunOutcome, VehicleModel, simulate};

/// The double lane change of MODEL.md §5 as an [`Objective`].
#[derive(Debug, Clone)]
pub struct DoubleLaneChange {
    /// Folder that relative paths in the vehicle document (the tire file) start from.
    base_dir: PathBuf,
    /// Title of comparison reports.
    title: String,
}

impl DoubleLaneChange {
    /// The objective for vehicle documents whose relative paths start at `base_dir`.
    pub fn new(base_dir: impl Into<PathBuf>, title: impl Into<String>) -> Self {
        Self {
            base_dir: base_dir.into(),
            title: title.into(),
        }
    }

    fn model(&self, document: &Value, file: &str) -> Result<VehicleModel> {
        VehicleModel::from_document(document, file, &self.base_dir)
    }
}

/// A run's outcome as a study case result.
pub fn case_result(outcome: &RunOutcome) -> CaseResult {
    CaseResult {
        status: outcome.status.name().to_string(),
        reason: outcome.status.reason().map(str::to_string),
        metrics: outcome
            .metrics
            .numeric()
            .map(|(name, value)| (name.to_string(), value))
            .collect(),
    }
}

fn invalid(message: String) -> CaseResult {
    CaseResult {
        status: "invalid".to_string(),
        reason: Some(message),
        metrics: BTreeMap::new(),
    }
}

impl Objective for DoubleLaneChange {
    fn metric_names(&self) -> Vec<&'static str> {
        Metrics::names()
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
            Ok(model) => case_result(&simulate(&model, &mut Discard)),
            Err(e) => invalid(e.to_string()),
        }
    }

    fn write_case(&self, document: &Value, case_dir: &Path) -> Result<CaseResult> {
        let model = self.model(document, "case")?;
        let mut recorder = Recorder::default();
        let outcome = simulate(&model, &mut recorder);
        write_run(case_dir, &model, &outcome, &recorder)?;
        Ok(case_result(&outcome))
    }

    fn write_summary(&self, cases: &[(String, CaseResult)], out_dir: &Path) -> Result<()> {
        let summaries: Vec<CaseSummary> = cases
            .iter()
            .map(|(name, result)| {
                let metrics_file = out_dir.join(name).join("metrics.json");
                let lift_tire = crate::json::read_value(&metrics_file)
                    .ok()
                    .and_then(|v| v.pointer("/metrics/lift_tire").cloned())
                    .and_then(|v| v.as_str().map(str::to_string));
                CaseSummary {
                    name: name.clone(),
                    status: result.status.clone(),
                    reason: result.reason.clone(),
                    metrics: result.metrics.clone(),
                    lift_tire,
                }
            })
            .collect();
        write_comparison(&summaries, out_dir, &self.title)
    }
}
