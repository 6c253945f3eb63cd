//! The metric names of a spec: every name in `metrics`, `objectives` and `constraints` must
//! be a metric of the objective that the base document's runs compute, and `metrics` may not
//! repeat one.

use std::collections::BTreeSet;

use serde_json::Value;

use crate::error::InputError;
use crate::json::{from_value, nearest};
use crate::study::objective::Objective;
use crate::study::spec::ObjectiveSpec;

/// The metric names of the objective a raw spec asks for (the double lane change when its
/// `objective` is absent or unreadable), without resolving the study.
pub(super) fn objective_metric_names(spec: &Value) -> Vec<&'static str> {
    let objective = spec
        .get("objective")
        .and_then(|o| from_value::<ObjectiveSpec>(o, "").ok())
        .unwrap_or(ObjectiveSpec::VehicleDlc);
    match objective {
        ObjectiveSpec::VehicleDlc => crate::study::dlc::DoubleLaneChange::new(".").metric_names(),
        ObjectiveSpec::AnalyticTest(_) => {
            crate::study::objective::AnalyticTest::new(Vec::new(), 0).metric_names()
        }
    }
}

/// Every metric name of a (raw) spec that is not one of `known` (with the nearest name as
/// a hint) or that the base document's runs do not compute (`unavailable` says why), and
/// every repeat in `metrics`.
pub(super) fn metric_problems(
    file: &str,
    spec: &Value,
    known: &[&str],
    unavailable: &dyn Fn(&str) -> Option<&'static str>,
) -> Vec<InputError> {
    let list = |key: &str| {
        spec.get(key)
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default()
    };
    let metrics = list("metrics");
    let mut uses: Vec<(String, &str)> = Vec::new();
    for (i, m) in metrics.iter().enumerate() {
        if let Some(m) = m.as_str() {
            uses.push((format!("/metrics/{i}"), m));
        }
    }
    let (objectives, constraints) = (list("objectives"), list("constraints"));
    for (key, entries) in [("objectives", &objectives), ("constraints", &constraints)] {
        for (i, entry) in entries.iter().enumerate() {
            if let Some(m) = entry.get("metric").and_then(Value::as_str) {
                uses.push((format!("/{key}/{i}/metric"), m));
            }
        }
    }
    let mut errors = Vec::new();
    for (location, metric) in uses {
        if let Some(why) = unavailable(metric) {
            errors.push(InputError::new(
                file,
                location,
                format!("metric '{metric}' is not computed for this vehicle: {why}"),
            ));
        } else if !known.contains(&metric) {
            let hint = match nearest(metric, known) {
                Some(name) => format!("did you mean '{name}'?"),
                None => format!("the objective's metrics are {}", known.join(", ")),
            };
            errors.push(InputError::new(
                file,
                location,
                format!("expected a metric of the objective, found '{metric}'; {hint}"),
            ));
        }
    }
    let mut seen = BTreeSet::new();
    for (i, m) in metrics.iter().enumerate() {
        if let Some(m) = m.as_str()
            && !seen.insert(m)
        {
            errors.push(InputError::new(
                file,
                format!("/metrics/{i}"),
                format!("expected each metric once, found '{m}' again"),
            ));
        }
    }
    errors
}
