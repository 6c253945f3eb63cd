//! Final outputs of a run, built from the stored records only (so an uninterrupted run, a
//! resumed one and merged shards give the same bytes):
//! - `evaluations.csv`: one row per case in case order, header with units, no timings;
//! - `report.json` ([`StudyReport`]): schema version, tool version, the spec embedded, counts
//!   by status, metric summaries, constraint and objective summaries (no timings, paths or
//!   host);
//! - `run.json` (`session::RunInfo`): what legitimately differs between runs.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::objective::{CaseStatus, Objective};
use super::spec::{ConstraintSpec, ObjectiveTermSpec, Sense};
use super::store::{Layout, Record};
use super::validate::Study;
use crate::error::Result;
use crate::fsio;

/// At most this many failed cases are listed by index in `report.json`.
pub const LISTED_FAILURES: usize = 100;

/// `evaluations.csv` text for records sorted by case index.
pub fn csv_text(study: &Study, objective: &dyn Objective, records: &[Record]) -> String {
    let named = records.iter().any(|r| r.name.is_some());
    let mut header = vec!["case".to_string(), "key".to_string()];
    if named {
        header.push("name".into());
    }
    for v in study.variables() {
        header.push(with_unit(&v.name, &v.unit));
    }
    header.push("status".into());
    header.push("reason".into());
    for m in study.metrics() {
        header.push(with_unit(m, objective.metric_unit(m)));
    }
    let mut out = csv_line(&header);
    for r in records {
        let mut row = vec![r.case.to_string(), r.key.clone()];
        if named {
            row.push(r.name.clone().unwrap_or_default());
        }
        for v in study.variables() {
            row.push(
                r.values
                    .get(&v.name)
                    .map_or(String::new(), |x| x.to_string()),
            );
        }
        row.push(r.status.to_string());
        row.push(r.reason.clone().unwrap_or_default());
        for m in study.metrics() {
            row.push(
                r.metrics
                    .get(m)
                    .copied()
                    .flatten()
                    .map_or(String::new(), |x| x.to_string()),
            );
        }
        out.push_str(&csv_line(&row));
    }
    out
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// One CSV line (RFC 4180 quoting where needed).
pub fn csv_line(fields: &[String]) -> String {
    let mut line = fields
        .iter()
        .map(|f| {
            if f.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(",");
    line.push('\n');
    line
}

/// `report.json`: what a finished study found, deterministic (no timings, paths or host).
/// Written by [`write_results_with`] with its keys sorted; read back by `report`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyReport {
    /// Always 1.
    pub schema_version: u32,
    /// `pushrod`.
    pub tool: String,
    /// The version that wrote it.
    pub tool_version: String,
    /// The study's name.
    pub study: String,
    /// Key of spec + base document.
    pub study_key: String,
    /// Seed of a sampled plan.
    pub seed: Option<u64>,
    /// The spec exactly as read.
    pub spec: Value,
    /// Number of cases.
    pub cases: u64,
    /// Cases by status word.
    pub counts_by_status: BTreeMap<String, u64>,
    /// Summary of each study metric.
    pub metrics: BTreeMap<String, MetricSummary>,
    /// How many cases meet each constraint.
    pub constraints: Vec<ConstraintSummary>,
    /// Cases that are ok and meet every constraint.
    pub feasible_cases: u64,
    /// Best feasible case of each objective.
    pub objectives: Vec<ObjectiveSummary>,
    /// The first failed cases (at most [`LISTED_FAILURES`]).
    pub failures_listed: Vec<FailureSummary>,
    /// The Pareto front (two or more objectives).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<ParetoSection>,
    /// The min_vsa search: its settings and one row per grid point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_vsa: Option<Value>,
    /// The threshold search: its settings and one row per grid point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<Value>,
    /// The NSGA-II settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nsga2: Option<Value>,
    /// NSGA-II convergence, one entry per generation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generations: Option<Value>,
}

/// One metric over the cases that have it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSummary {
    /// Its unit.
    pub unit: String,
    /// Cases with a value.
    pub count: u64,
    /// Smallest value.
    pub min: Option<f64>,
    /// Case of the smallest value (first in case order).
    pub min_case: Option<u64>,
    /// Largest value.
    pub max: Option<f64>,
    /// Case of the largest value.
    pub max_case: Option<u64>,
    /// Mean over the cases with a value.
    pub mean: Option<f64>,
}

/// One constraint of the spec and how many cases meet it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSummary {
    /// Metric name.
    pub metric: String,
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// Cases within the bounds.
    pub satisfied: u64,
}

/// One objective of the spec and its best feasible case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSummary {
    /// Metric name.
    pub metric: String,
    /// Direction.
    pub sense: Sense,
    /// Best feasible case (first in case order among equals).
    pub best_feasible_case: Option<u64>,
    /// Its value.
    pub best_feasible_value: Option<f64>,
}

/// A failed case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureSummary {
    /// Case index.
    pub case: u64,
    /// Name of a named case.
    pub name: Option<String>,
    /// Its status.
    pub status: CaseStatus,
    /// Why.
    pub reason: Option<String>,
}

/// The Pareto front of a study with two or more objectives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParetoSection {
    /// The objectives, in spec order.
    pub objectives: Vec<ObjectiveTermSpec>,
    /// Front members (case indices) in `pareto.csv` order.
    pub front: Vec<u64>,
    /// Exact hypervolume (2 or 3 objectives).
    pub hypervolume: Option<f64>,
    /// Reference point, in the objectives' own units and senses.
    pub reference: Vec<f64>,
}

/// The `report.json` document for records sorted by case index (sequential reductions only).
pub fn report(study: &Study, objective: &dyn Objective, records: &[Record]) -> StudyReport {
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for r in records {
        *counts.entry(r.status.name().to_string()).or_default() += 1;
    }
    let mut metrics = BTreeMap::new();
    for m in study.metrics() {
        let mut s = MetricSummary {
            unit: objective.metric_unit(m).to_string(),
            count: 0,
            min: None,
            min_case: None,
            max: None,
            max_case: None,
            mean: None,
        };
        let mut sum = 0.0;
        for r in records {
            if let Some(x) = r.metrics.get(m).copied().flatten() {
                s.count += 1;
                sum += x;
                if s.min.is_none_or(|v| x < v) {
                    (s.min, s.min_case) = (Some(x), Some(r.case));
                }
                if s.max.is_none_or(|v| x > v) {
                    (s.max, s.max_case) = (Some(x), Some(r.case));
                }
            }
        }
        if s.count > 0 {
            s.mean = Some(sum / s.count as f64);
        }
        metrics.insert(m.clone(), s);
    }
    let feasible =
        |r: &Record| r.status.is_ok() && study.constraints().iter().all(|c| satisfies(c, r));
    let constraints = study
        .constraints()
        .iter()
        .map(|c| ConstraintSummary {
            metric: c.metric.clone(),
            min: c.min,
            max: c.max,
            satisfied: records.iter().filter(|r| satisfies(c, r)).count() as u64,
        })
        .collect();
    let feasible_cases = records.iter().filter(|r| feasible(r)).count() as u64;
    let objectives = study
        .objective_terms()
        .iter()
        .map(|o| {
            let mut best: Option<(u64, f64)> = None;
            for r in records.iter().filter(|r| feasible(r)) {
                if let Some(x) = r.metrics.get(&o.metric).copied().flatten() {
                    let better = match (best, o.sense) {
                        (None, _) => true,
                        (Some((_, b)), Sense::Minimize) => x < b,
                        (Some((_, b)), Sense::Maximize) => x > b,
                    };
                    if better {
                        best = Some((r.case, x));
                    }
                }
            }
            ObjectiveSummary {
                metric: o.metric.clone(),
                sense: o.sense,
                best_feasible_case: best.map(|b| b.0),
                best_feasible_value: best.map(|b| b.1),
            }
        })
        .collect();
    let failures_listed = records
        .iter()
        .filter(|r| !r.status.is_ok())
        .take(LISTED_FAILURES)
        .map(|r| FailureSummary {
            case: r.case,
            name: r.name.clone(),
            status: r.status,
            reason: r.reason.clone(),
        })
        .collect();
    StudyReport {
        schema_version: 1,
        tool: "pushrod".into(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        study: study.name().to_string(),
        study_key: study.study_key(),
        seed: study.seed(),
        spec: study.spec_value().clone(),
        cases: records.len() as u64,
        counts_by_status: counts,
        metrics,
        constraints,
        feasible_cases,
        objectives,
        failures_listed,
        pareto: None,
        min_vsa: None,
        threshold: None,
        nsga2: None,
        generations: None,
    }
}

/// True when the record's metric lies within the constraint's bounds (null never does).
fn satisfies(c: &ConstraintSpec, r: &Record) -> bool {
    r.metrics
        .get(&c.metric)
        .copied()
        .flatten()
        .is_some_and(|x| c.min.is_none_or(|lo| x >= lo) && c.max.is_none_or(|hi| x <= hi))
}

/// The sections a search kind adds to `report.json`.
#[derive(Debug, Clone, Default)]
pub struct KindSections {
    /// `min_vsa`: its settings and rows.
    pub min_vsa: Option<Value>,
    /// `threshold`: its settings and rows.
    pub threshold: Option<Value>,
    /// `pareto`: the NSGA-II settings.
    pub nsga2: Option<Value>,
    /// `pareto`: the generation log.
    pub generations: Option<Value>,
}

/// Write `evaluations.csv` and `pareto.csv` (two or more objectives) into `dir`, and return
/// the study report with the kind's own sections. The caller writes it with
/// [`commit_report`] once everything else is in place: `report.json` marks a finished run.
pub fn write_results(
    study: &Study,
    objective: &dyn Objective,
    records: &[Record],
    dir: &Path,
    sections: KindSections,
) -> Result<StudyReport> {
    let layout = Layout::at(dir);
    fsio::write_text(
        &layout.file(Layout::EVALUATIONS_CSV),
        &csv_text(study, objective, records),
    )?;
    let mut report = report(study, objective, records);
    if let Some((text, section)) = super::search::pareto_outputs(study, records) {
        fsio::write_text(&layout.file(Layout::PARETO_CSV), &text)?;
        report.pareto = Some(section);
    }
    report.min_vsa = sections.min_vsa;
    report.threshold = sections.threshold;
    report.nsga2 = sections.nsga2;
    report.generations = sections.generations;
    Ok(report)
}

/// Write `report.json` atomically, keys sorted (as every earlier version wrote them).
pub fn commit_report(dir: &Path, report: &StudyReport) -> Result<()> {
    let layout = Layout::at(dir);
    let value = serde_json::to_value(report).expect("a report serialises");
    fsio::write_json_atomic(&layout.report(), &value, "report")
}
