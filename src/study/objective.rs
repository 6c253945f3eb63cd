//! What a study evaluates: the [`Objective`] trait, the built-in analytic test objective and
//! the factory `validate::objective_for`.
//!
//! ## The analytic test objective (`{"analytic_test": {"delay_ms": 0}}`)
//! A smooth closed-form function of the study's variables, for testing the runner, measuring
//! its overhead and checking a cluster setup without the simulation. Each variable's value v
//! (read from the patched document at its pointer) is scaled to x = (v − lo)/(hi − lo) with
//! the variable's bounds (x = 0 when lo = hi). With x₁ the first variable and x₂…xₙ the
//! others (ZDT1, Zitzler, Deb and Thiele 2000):
//!
//! - `g  = 1 + 9·mean(x₂…xₙ)` (g = 1 with one variable),
//! - `f1 = x₁`,
//! - `f2 = g·(1 − √(f1/g))`.
//!
//! **Failure region:** a case with x₁ > 0.9 fails with status `"failed"` and a reason (its
//! metrics are all null), standing in for a design that makes the linkage lock up. A case
//! sleeps `delay_ms` before returning, to imitate an expensive objective.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{InputError, Result};
use crate::tire::MagicFormula;
use crate::vehicle::run::Row;
use crate::vehicle::{RunOutcome, RunStatus, VehicleModel};

/// What a study evaluates. Implementations are pure: same document, same result.
pub trait Objective: Send + Sync {
    /// Metric names this objective produces (spec `metrics`/`objectives`/`constraints` are
    /// validated against them).
    fn metric_names(&self) -> Vec<&'static str>;
    /// The metrics a study records when its spec lists none, for this base document (by
    /// default all of them).
    fn default_metrics(&self, _base: &Value) -> Vec<&'static str> {
        self.metric_names()
    }
    /// Why the runs of this base document do not compute `metric` (one of
    /// [`Objective::metric_names`]), or `None` when they do.
    fn unavailable(&self, _base: &Value, _metric: &str) -> Option<&'static str> {
        None
    }
    /// Unit of a metric, for CSV headers (`1` for dimensionless; empty when unknown).
    fn metric_unit(&self, _metric: &str) -> &'static str {
        ""
    }
    /// Check one patched base document without evaluating it; each problem names its JSON
    /// pointer (`file` is the file the document came from).
    fn check(&self, document: &Value, file: &str) -> Vec<InputError>;
    /// Evaluate one case. Never panics on a document that passed `check`; physics failures
    /// are a non-ok status with a reason.
    fn evaluate(&self, document: &Value) -> CaseResult;
    /// kind "simulate": evaluate one named case and keep everything a report shows of it
    /// (the time series of a vehicle run). An error is bad input, not a physics failure.
    fn evaluate_recorded(&self, document: &Value) -> Result<Recorded>;
}

/// A case evaluated with its full outputs (kind `simulate`), for `report` to write.
#[derive(Debug)]
pub enum Recorded {
    /// A vehicle run with its time series.
    Vehicle {
        /// The validated vehicle.
        model: Box<VehicleModel>,
        /// How the run ended, and its metrics.
        outcome: RunOutcome,
        /// Every step.
        rows: Vec<Row>,
    },
    /// A case without a time series: its document and result.
    Document {
        /// The patched case document.
        document: Value,
        /// Its result.
        result: CaseResult,
    },
}

impl Recorded {
    /// The case result.
    pub fn result(&self) -> CaseResult {
        match self {
            Recorded::Vehicle { outcome, .. } => CaseResult::of_run(outcome),
            Recorded::Document { result, .. } => result.clone(),
        }
    }
}

/// How a case ended. Serialised as the words of earlier versions (`"ok"`, `"travel_limit"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    /// Evaluated to the end.
    Ok,
    /// The case document is not a valid input (reason given).
    Invalid,
    /// The objective could not evaluate it (reason given).
    Failed,
    /// The vehicle's linkage could not reach a pose.
    TravelLimit,
    /// A strut reached the end of its stroke (dynamic model).
    StrokeLimit,
    /// The chassis rolled over (dynamic model).
    Rollover,
    /// A value became non-finite.
    NonFinite,
}

impl CaseStatus {
    /// True for [`CaseStatus::Ok`].
    pub fn is_ok(self) -> bool {
        self == CaseStatus::Ok
    }

    /// The status word of files and reports.
    pub fn name(self) -> &'static str {
        match self {
            CaseStatus::Ok => "ok",
            CaseStatus::Invalid => "invalid",
            CaseStatus::Failed => "failed",
            CaseStatus::TravelLimit => "travel_limit",
            CaseStatus::StrokeLimit => "stroke_limit",
            CaseStatus::Rollover => "rollover",
            CaseStatus::NonFinite => "non_finite",
        }
    }
}

impl std::fmt::Display for CaseStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl From<&RunStatus> for CaseStatus {
    fn from(status: &RunStatus) -> Self {
        match status {
            RunStatus::Ok => CaseStatus::Ok,
            RunStatus::TravelLimit { .. } => CaseStatus::TravelLimit,
            RunStatus::StrokeLimit { .. } => CaseStatus::StrokeLimit,
            RunStatus::Rollover { .. } => CaseStatus::Rollover,
            RunStatus::NonFinite { .. } => CaseStatus::NonFinite,
        }
    }
}

/// The outcome of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// How it ended.
    pub status: CaseStatus,
    /// For failures: the step and the reason.
    pub reason: Option<String>,
    /// Metric values; `None` is written as JSON null, never NaN.
    pub metrics: BTreeMap<String, Option<f64>>,
}

impl CaseResult {
    /// True when the status is ok.
    pub fn is_ok(&self) -> bool {
        self.status.is_ok()
    }

    /// A vehicle run's outcome as a case result: its status and every metric of the table.
    /// A run that completed with a non-finite metric is [`CaseStatus::NonFinite`].
    pub fn of_run(outcome: &RunOutcome) -> CaseResult {
        let (status, reason) = match (&outcome.status, outcome.metrics.non_finite()) {
            (RunStatus::Ok, Some(name)) => (
                CaseStatus::NonFinite,
                Some(format!(
                    "the run completed, but its metric {name} is not finite"
                )),
            ),
            (status, _) => (
                CaseStatus::from(status),
                status.reason().map(str::to_string),
            ),
        };
        CaseResult {
            status,
            reason,
            metrics: outcome
                .metrics
                .numeric()
                .map(|(name, value)| (name.to_string(), value))
                .collect(),
        }
    }

    /// An invalid case document.
    pub fn invalid(message: String) -> CaseResult {
        CaseResult {
            status: CaseStatus::Invalid,
            reason: Some(message),
            metrics: BTreeMap::new(),
        }
    }
}

/// The `.tir` files a study's cases name, parsed once (issue 14: every case used to read
/// and parse its tire file again). An entry is keyed by the resolved path and remembers the
/// file's length and modification time, so a file changed during a run is read again.
#[derive(Debug, Default)]
pub struct TireCache {
    entries:
        std::sync::Mutex<std::collections::HashMap<std::path::PathBuf, (FileStamp, MagicFormula)>>,
}

/// A file's length and modification time: a changed file has another stamp.
type FileStamp = (u64, Option<std::time::SystemTime>);

impl TireCache {
    /// The lateral tire law of the `.tir` file at `path`, parsed at most once per version
    /// of the file. Errors are those of [`crate::tire::read_tir`] and are not cached.
    pub fn load(&self, path: &std::path::Path) -> Result<MagicFormula> {
        let stamp: Option<FileStamp> = std::fs::metadata(path)
            .ok()
            .map(|m| (m.len(), m.modified().ok()));
        if let Some(stamp) = stamp
            && let Ok(entries) = self.entries.lock()
            && let Some((cached, tire)) = entries.get(path)
            && *cached == stamp
        {
            return Ok(*tire);
        }
        let tire = crate::tire::read_tir(path)?.magic_formula;
        if let Some(stamp) = stamp
            && let Ok(mut entries) = self.entries.lock()
        {
            entries.insert(path.to_path_buf(), (stamp, tire));
        }
        Ok(tire)
    }
}

/// The built-in ZDT1-like test objective (see the module docs).
#[derive(Debug, Clone)]
pub struct AnalyticTest {
    /// Variable pointers with their bounds (lo, hi).
    variables: Vec<(String, (f64, f64))>,
    delay_ms: u64,
}

/// Above this scaled first variable a case fails.
pub const ANALYTIC_FAIL_ABOVE: f64 = 0.9;

impl AnalyticTest {
    /// An analytic objective over the given (pointer, (lo, hi)) variables.
    pub fn new(variables: Vec<(String, (f64, f64))>, delay_ms: u64) -> Self {
        Self {
            variables,
            delay_ms,
        }
    }

    /// The metrics of scaled coordinates `x`, or the failure reason.
    pub fn formula(x: &[f64]) -> std::result::Result<[f64; 3], String> {
        let x1 = x.first().copied().unwrap_or(0.0);
        if x1 > ANALYTIC_FAIL_ABOVE {
            return Err(format!(
                "analytic_test: first variable scaled to {x1} > {ANALYTIC_FAIL_ABOVE} (the \
                 documented failure region)"
            ));
        }
        let g = if x.len() > 1 {
            let rest = &x[1..];
            1.0 + 9.0 * rest.iter().sum::<f64>() / rest.len() as f64
        } else {
            1.0
        };
        let f1 = x1;
        let f2 = g * (1.0 - (f1 / g).sqrt());
        Ok([f1, f2, g])
    }

    fn scaled(&self, document: &Value) -> std::result::Result<Vec<f64>, String> {
        self.variables
            .iter()
            .map(|(pointer, (lo, hi))| {
                let v = document
                    .pointer(pointer)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| format!("'{pointer}' does not address a number"))?;
                Ok(if hi > lo { (v - lo) / (hi - lo) } else { 0.0 })
            })
            .collect()
    }
}

impl Objective for AnalyticTest {
    fn metric_names(&self) -> Vec<&'static str> {
        vec!["f1", "f2", "g"]
    }

    fn metric_unit(&self, _metric: &str) -> &'static str {
        "1"
    }

    fn check(&self, document: &Value, file: &str) -> Vec<InputError> {
        self.variables
            .iter()
            .filter_map(|(pointer, _)| match document.pointer(pointer) {
                Some(Value::Number(_)) => None,
                Some(other) => Some(InputError::new(
                    file,
                    pointer.as_str(),
                    format!("expected a number, found a {}", crate::json::kind_of(other)),
                )),
                None => Some(InputError::new(
                    file,
                    pointer.as_str(),
                    "expected a number, found no such entry",
                )),
            })
            .collect()
    }

    fn evaluate(&self, document: &Value) -> CaseResult {
        if self.delay_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(self.delay_ms));
        }
        let names = self.metric_names();
        match self.scaled(document).and_then(|x| Self::formula(&x)) {
            Ok(values) => CaseResult {
                status: CaseStatus::Ok,
                reason: None,
                metrics: names
                    .iter()
                    .zip(values)
                    .map(|(n, v)| (n.to_string(), Some(v)))
                    .collect(),
            },
            Err(reason) => CaseResult {
                status: CaseStatus::Failed,
                reason: Some(reason),
                metrics: names.iter().map(|n| (n.to_string(), None)).collect(),
            },
        }
    }

    fn evaluate_recorded(&self, document: &Value) -> Result<Recorded> {
        Ok(Recorded::Document {
            document: document.clone(),
            result: self.evaluate(document),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zdt1_closed_form() {
        // x = (0.25, 0.5, 0.5): g = 1 + 9·0.5 = 5.5, f2 = 5.5·(1 − √(0.25/5.5)).
        let [f1, f2, g] = AnalyticTest::formula(&[0.25, 0.5, 0.5]).unwrap();
        assert_eq!(f1, 0.25);
        assert_eq!(g, 5.5);
        assert!((f2 - 5.5 * (1.0 - (0.25f64 / 5.5).sqrt())).abs() < 1e-15);
        // On the Pareto front (g = 1), f2 = 1 − √f1.
        let [_, f2, g] = AnalyticTest::formula(&[0.64]).unwrap();
        assert_eq!(g, 1.0);
        assert!((f2 - 0.2).abs() < 1e-15);
        assert!(AnalyticTest::formula(&[0.95, 0.0]).is_err());
        assert!(AnalyticTest::formula(&[0.9, 0.0]).is_ok());
    }

    #[test]
    fn evaluates_the_patched_document() {
        let objective = AnalyticTest::new(
            vec![("/a".into(), (0.0, 4.0)), ("/b/0".into(), (10.0, 20.0))],
            0,
        );
        let doc = serde_json::json!({"a": 1.0, "b": [15.0]});
        let r = objective.evaluate(&doc);
        assert_eq!(r.status, CaseStatus::Ok);
        assert_eq!(r.metrics["f1"], Some(0.25));
        assert_eq!(r.metrics["g"], Some(5.5));
        let failing = objective.evaluate(&serde_json::json!({"a": 3.9, "b": [15.0]}));
        assert_eq!(failing.status, CaseStatus::Failed);
        assert!(failing.reason.unwrap().contains("failure region"));
        assert_eq!(failing.metrics["f1"], None);
        let errors = objective.check(&serde_json::json!({"a": "x"}), "v.json");
        assert_eq!(errors.len(), 2);
        assert_eq!(errors[0].location, "/a");
        assert_eq!(errors[1].location, "/b/0");
    }
}
