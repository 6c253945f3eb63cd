//! What the sections of a study report share: the study folder, its report and spec, the
//! records it names, and how to name a variable, a metric or a design.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use crate::report::html::Table;
use crate::report::labels;
use crate::study::output::StudyReport;
use crate::study::spec::{Sense, StudySpec};
use crate::study::store::Record;

/// A typed value as JSON, for display.
pub(super) fn json_of(value: &impl serde::Serialize) -> Value {
    serde_json::to_value(value).unwrap_or(Value::Null)
}

/// A JSON value as a table cell: a string as it is, null as `–`.
pub(super) fn text_of(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Null => "–".into(),
        other => other.to_string(),
    }
}

/// What a report needs to name things: the study folder, units and the records by case.
pub(super) struct Context<'a> {
    pub(super) dir: &'a Path,
    pub(super) report: &'a StudyReport,
    pub(super) spec: &'a StudySpec,
    pub(super) records: &'a [Record],
    pub(super) by_case: BTreeMap<u64, &'a Record>,
}

impl<'a> Context<'a> {
    pub(super) fn new(
        dir: &'a Path,
        report: &'a StudyReport,
        spec: &'a StudySpec,
        records: &'a [Record],
    ) -> Self {
        Self {
            dir,
            report,
            spec,
            records,
            by_case: records.iter().map(|r| (r.case, r)).collect(),
        }
    }

    /// The unit of a study variable.
    pub(super) fn variable_unit(&self, name: &str) -> String {
        self.spec
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| {
                v.unit
                    .clone()
                    .unwrap_or_else(|| crate::units::of_pointer(&v.path).to_string())
            })
            .unwrap_or_default()
    }

    pub(super) fn variable_label(&self, name: &str) -> String {
        labels::variable(name, &self.variable_unit(name))
    }

    /// The unit the study recorded for a metric.
    pub(super) fn metric_unit(&self, name: &str) -> String {
        self.report
            .metrics
            .get(name)
            .map(|m| m.unit.clone())
            .unwrap_or_else(|| crate::units::of_metric(name).to_string())
    }

    pub(super) fn metric_label(&self, name: &str) -> String {
        labels::metric(name, &self.metric_unit(name))
    }

    /// The stored metric names, in the spec's order (or the records' when it lists none).
    pub(super) fn metric_names(&self) -> Vec<String> {
        if self.spec.metrics.is_empty() {
            self.report.metrics.keys().cloned().collect()
        } else {
            self.spec.metrics.clone()
        }
    }

    /// Hover text of a stored design.
    pub(super) fn design_title(&self, record: &Record) -> String {
        let values: Vec<(String, f64, String)> = self
            .spec
            .variables
            .iter()
            .filter_map(|v| {
                Some((
                    v.name.clone(),
                    *record.values.get(&v.name)?,
                    self.variable_unit(&v.name),
                ))
            })
            .collect();
        let metrics = record
            .metrics
            .iter()
            .map(|(m, v)| (m.clone(), (*v, self.metric_unit(m))))
            .collect();
        labels::design(
            record.case,
            record.name.as_deref(),
            record.status.name(),
            &values,
            &metrics,
        )
    }

    /// The command that re-simulates case `n` with its full outputs.
    pub(super) fn case_command(&self, n: u64) -> String {
        case_command(self.dir, n)
    }

    /// One row per design: case, variables, metrics (numbers to 4 significant digits).
    pub(super) fn design_table(&self, records: &[&Record], metrics: &[String]) -> Table {
        let mut header = vec!["case".to_string()];
        header.extend(
            self.spec
                .variables
                .iter()
                .map(|v| self.variable_label(&v.name)),
        );
        header.extend(metrics.iter().map(|m| self.metric_label(m)));
        let rows = records
            .iter()
            .map(|r| {
                let mut row = vec![r.case.to_string()];
                row.extend(self.spec.variables.iter().map(|v| {
                    r.values
                        .get(&v.name)
                        .map_or("–".into(), |x| labels::num(*x))
                }));
                row.extend(metrics.iter().map(|m| {
                    r.metrics
                        .get(m)
                        .copied()
                        .flatten()
                        .map_or("–".into(), labels::num)
                }));
                row
            })
            .collect();
        Table { header, rows }
    }
}

/// `pushrod case DIR N --out DIR/case_N`: re-simulate case N of the study in `dir` with its
/// full outputs (time series, metrics, charts).
pub fn case_command(dir: &Path, n: u64) -> String {
    let d = dir.display().to_string();
    let quoted = if d.contains([' ', '\'', '"']) {
        format!("'{}'", d.replace('\'', "'\\''"))
    } else {
        d
    };
    format!("pushrod case {quoted} {n} --out {quoted}/case_{n}")
}

/// A bound in words: `max roll [deg] ≤ 8`.
pub(super) fn bound_text(label: &str, min: Option<f64>, max: Option<f64>) -> String {
    match (min, max) {
        (Some(lo), Some(hi)) => format!("{} ≤ {label} ≤ {}", labels::num(lo), labels::num(hi)),
        (Some(lo), None) => format!("{label} ≥ {}", labels::num(lo)),
        (None, Some(hi)) => format!("{label} ≤ {}", labels::num(hi)),
        _ => label.to_string(),
    }
}

/// The word of a sense (`minimize`).
pub(super) fn sense_word(sense: Sense) -> &'static str {
    match sense {
        Sense::Minimize => "minimize",
        Sense::Maximize => "maximize",
    }
}
