//! Final outputs of a run, built from the stored records only (so an uninterrupted run, a
//! resumed one and merged shards give the same bytes):
//! - `evaluations.csv`: one row per case in case order, header with units, no timings;
//! - `report.json`: schema version, tool version, the spec embedded, counts by status, metric
//!   summaries, constraint and objective summaries (no timings, paths or host);
//! - `run.json`: what legitimately differs between runs (timings, threads, host, paths).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde_json::{Value, json};

use super::objective::Objective;
use super::spec::{ConstraintSpec, Sense};
use super::store::Record;
use super::validate::Study;
use crate::error::{Error, Result};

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

#[derive(Serialize)]
struct MetricSummary {
    unit: &'static str,
    count: u64,
    min: Option<f64>,
    min_case: Option<u64>,
    max: Option<f64>,
    max_case: Option<u64>,
    mean: Option<f64>,
}

/// The `report.json` document for records sorted by case index (sequential reductions only).
pub fn report(study: &Study, objective: &dyn Objective, records: &[Record]) -> Value {
    let mut counts: BTreeMap<&str, u64> = BTreeMap::new();
    for r in records {
        *counts.entry(r.status.name()).or_default() += 1;
    }
    let mut metrics = BTreeMap::new();
    for m in study.metrics() {
        let mut s = MetricSummary {
            unit: objective.metric_unit(m),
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
    let constraints: Vec<Value> = study
        .constraints()
        .iter()
        .map(|c| {
            let satisfied = records.iter().filter(|r| satisfies(c, r)).count();
            json!({"metric": c.metric, "min": c.min, "max": c.max, "satisfied": satisfied})
        })
        .collect();
    let feasible_count = records.iter().filter(|r| feasible(r)).count();
    let objectives: Vec<Value> = study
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
            json!({
                "metric": o.metric,
                "sense": o.sense,
                "best_feasible_case": best.map(|b| b.0),
                "best_feasible_value": best.map(|b| b.1),
            })
        })
        .collect();
    let failures: Vec<Value> = records
        .iter()
        .filter(|r| !r.status.is_ok())
        .take(LISTED_FAILURES)
        .map(|r| json!({"case": r.case, "name": r.name, "status": r.status, "reason": r.reason}))
        .collect();
    json!({
        "schema_version": 1,
        "tool": "pushrod",
        "tool_version": env!("CARGO_PKG_VERSION"),
        "study": study.name(),
        "study_key": study.study_key(),
        "seed": study.seed(),
        "spec": study.spec_value(),
        "cases": records.len(),
        "counts_by_status": counts,
        "metrics": metrics,
        "constraints": constraints,
        "feasible_cases": feasible_count,
        "objectives": objectives,
        "failures_listed": failures,
    })
}

/// True when the record's metric lies within the constraint's bounds (null never does).
fn satisfies(c: &ConstraintSpec, r: &Record) -> bool {
    r.metrics
        .get(&c.metric)
        .copied()
        .flatten()
        .is_some_and(|x| c.min.is_none_or(|lo| x >= lo) && c.max.is_none_or(|hi| x <= hi))
}

/// Write `evaluations.csv`, `pareto.csv` (two or more objectives) and `report.json` into
/// `dir`.
pub fn write_results(
    study: &Study,
    objective: &dyn Objective,
    records: &[Record],
    dir: &Path,
) -> Result<()> {
    write_results_with(study, objective, records, dir, serde_json::Map::new())
}

/// [`write_results`] with extra top-level `report.json` sections (a search's own results).
pub fn write_results_with(
    study: &Study,
    objective: &dyn Objective,
    records: &[Record],
    dir: &Path,
    extra: serde_json::Map<String, Value>,
) -> Result<()> {
    let csv = dir.join("evaluations.csv");
    std::fs::write(&csv, csv_text(study, objective, records)).map_err(|e| Error::io(&csv, e))?;
    let mut report = report(study, objective, records);
    if let Some((text, section)) = super::search::pareto_outputs(study, records) {
        let path = dir.join("pareto.csv");
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
        report["pareto"] = section;
    }
    for (key, value) in extra {
        report[key] = value;
    }
    // Last, and atomically: a report.json marks a finished run.
    let report_path = dir.join("report.json");
    crate::fsio::write_json_atomic(&report_path, &report, "report")
}

/// Facts about one run for `run.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// Always 1.
    pub schema_version: u32,
    /// `CARGO_PKG_VERSION`.
    pub tool_version: &'static str,
    /// The spec file as given.
    pub spec_file: String,
    /// The output folder.
    pub out_dir: String,
    /// The shard (`I/N`) or null.
    pub shard: Option<String>,
    /// Worker threads.
    pub threads: usize,
    /// Host name (from `HOSTNAME` or `/etc/hostname`).
    pub host: String,
    /// Start time (seconds since the Unix epoch).
    pub started_unix_s: f64,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Cases of this run (or shard).
    pub cases: u64,
    /// Cases evaluated by this invocation.
    pub evaluated: u64,
    /// Cases taken from an earlier, interrupted invocation.
    pub resumed: u64,
    /// Sum of the per-case evaluation times in the records (s).
    pub case_time_total_s: f64,
    /// Evaluated cases per second of wall time in this invocation.
    pub cases_per_s: f64,
}

/// The host name, best effort.
pub fn host_name() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| {
            std::fs::read_to_string("/etc/hostname")
                .ok()
                .map(|h| h.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}
