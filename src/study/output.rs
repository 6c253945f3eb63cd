//! Final outputs of a run, built from the stored records only (so an uninterrupted run, a
//! resumed one and merged shards give the same bytes):
//! - `evaluations.csv`: one row per case in case order, header with units, no timings;
//! - `report.json` ([`StudyReport`]): schema version, tool version, the spec embedded, counts
//!   by status, metric summaries, constraint and objective summaries (no timings, paths or
//!   host);
//! - `run.json` (`session::RunInfo`): what legitimately differs between runs.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::front::{ParetoInput, ParetoSection};
use super::objective::{CaseStatus, Objective};
use super::sections::KindSections;
use super::spec::{ConstraintSpec, Sense};
use super::store::{CaseIndex, Layout, Record};
use super::table::{csv_line, metric_headers, variable_headers};
use super::validate::Study;
use crate::error::Result;
use crate::format::number;
use crate::fsio;

/// At most this many failed cases are listed by index in `report.json`.
pub const LISTED_FAILURES: usize = 100;

/// The header of `evaluations.csv`. Columns, in the order every CSV of a study uses
/// (`pareto.csv`, `eval`): `case`, `key`, `name` (named cases only), the variables, the
/// metrics (each `name [unit]`), then `status` and `reason`.
fn csv_header(study: &Study, objective: &dyn Objective, named: bool) -> String {
    let mut header = vec!["case".to_string(), "key".to_string()];
    if named {
        header.push("name".into());
    }
    header.extend(variable_headers(study, true));
    header.extend(metric_headers(study.metrics(), objective, true));
    header.push("status".into());
    header.push("reason".into());
    csv_line(&header)
}

/// The `evaluations.csv` row of a record.
fn csv_row(study: &Study, named: bool, r: &Record) -> String {
    let mut row = vec![r.case.to_string(), r.key.clone()];
    if named {
        row.push(r.name.clone().unwrap_or_default());
    }
    for v in study.variables() {
        row.push(r.values.get(&v.name).map_or(String::new(), |&x| number(x)));
    }
    for m in study.metrics() {
        row.push(
            r.metrics
                .get(m)
                .copied()
                .flatten()
                .map_or(String::new(), number),
        );
    }
    row.push(r.status.to_string());
    row.push(r.reason.clone().unwrap_or_default());
    csv_line(&row)
}

/// `report.json`: what a finished study found, deterministic (no timings, paths or host).
/// Written by [`write_results`] with its keys sorted; read back by `report`.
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
    /// The search kind's own sections (`min_vsa`, `threshold`, `nsga2`, `generations`).
    #[serde(flatten)]
    pub kind: KindSections,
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

/// The `report.json` summaries, built from the records one at a time in case order
/// (sequential reductions only, so the sums are those of the case order).
struct Summaries<'a> {
    study: &'a Study,
    cases: u64,
    counts: BTreeMap<String, u64>,
    metrics: Vec<(MetricSummary, f64)>,
    satisfied: Vec<u64>,
    feasible_cases: u64,
    best: Vec<Option<(u64, f64)>>,
    failures_listed: Vec<FailureSummary>,
}

impl<'a> Summaries<'a> {
    fn new(study: &'a Study, objective: &dyn Objective) -> Self {
        let metric = |m: &String| MetricSummary {
            unit: objective.metric_unit(m).to_string(),
            count: 0,
            min: None,
            min_case: None,
            max: None,
            max_case: None,
            mean: None,
        };
        Self {
            study,
            cases: 0,
            counts: BTreeMap::new(),
            metrics: study.metrics().iter().map(|m| (metric(m), 0.0)).collect(),
            satisfied: vec![0; study.constraints().len()],
            feasible_cases: 0,
            best: vec![None; study.objective_terms().len()],
            failures_listed: Vec::new(),
        }
    }

    fn add(&mut self, r: &Record) {
        let study = self.study;
        self.cases += 1;
        *self.counts.entry(r.status.name().to_string()).or_default() += 1;
        for (m, (s, sum)) in study.metrics().iter().zip(&mut self.metrics) {
            if let Some(x) = r.metrics.get(m).copied().flatten() {
                s.count += 1;
                *sum += x;
                if s.min.is_none_or(|v| x < v) {
                    (s.min, s.min_case) = (Some(x), Some(r.case));
                }
                if s.max.is_none_or(|v| x > v) {
                    (s.max, s.max_case) = (Some(x), Some(r.case));
                }
            }
        }
        let mut within = true;
        for (c, n) in study.constraints().iter().zip(&mut self.satisfied) {
            let ok = satisfies(c, r);
            *n += u64::from(ok);
            within &= ok;
        }
        if r.status.is_ok() && within {
            self.feasible_cases += 1;
            for (o, best) in study.objective_terms().iter().zip(&mut self.best) {
                if let Some(x) = r.metrics.get(&o.metric).copied().flatten() {
                    let better = match (*best, o.sense) {
                        (None, _) => true,
                        (Some((_, b)), Sense::Minimize) => x < b,
                        (Some((_, b)), Sense::Maximize) => x > b,
                    };
                    if better {
                        *best = Some((r.case, x));
                    }
                }
            }
        }
        if !r.status.is_ok() && self.failures_listed.len() < LISTED_FAILURES {
            self.failures_listed.push(FailureSummary {
                case: r.case,
                name: r.name.clone(),
                status: r.status,
                reason: r.reason.clone(),
            });
        }
    }

    fn report(self) -> StudyReport {
        let study = self.study;
        let metrics = study
            .metrics()
            .iter()
            .zip(self.metrics)
            .map(|(m, (mut s, sum))| {
                if s.count > 0 {
                    s.mean = Some(sum / s.count as f64);
                }
                (m.clone(), s)
            })
            .collect();
        let constraints = study
            .constraints()
            .iter()
            .zip(self.satisfied)
            .map(|(c, satisfied)| ConstraintSummary {
                metric: c.metric.clone(),
                min: c.min,
                max: c.max,
                satisfied,
            })
            .collect();
        let objectives = study
            .objective_terms()
            .iter()
            .zip(self.best)
            .map(|(o, best)| ObjectiveSummary {
                metric: o.metric.clone(),
                sense: o.sense,
                best_feasible_case: best.map(|b| b.0),
                best_feasible_value: best.map(|b| b.1),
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
            cases: self.cases,
            counts_by_status: self.counts,
            metrics,
            constraints,
            feasible_cases: self.feasible_cases,
            objectives,
            failures_listed: self.failures_listed,
            pareto: None,
            kind: KindSections::default(),
        }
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

/// The records of a finished run, handed to the outputs one at a time in case order.
#[derive(Debug)]
pub enum Records {
    /// Held in memory, sorted by case, one per case (the search kinds).
    Held(Vec<Record>),
    /// In a records file, by the index of each case's first record (sweeps, `simulate`
    /// studies, merged shards): nothing is held.
    Stored {
        /// The records file.
        path: PathBuf,
        /// Where each case is in it.
        index: CaseIndex,
        /// The count of the indexed records.
        tally: Tally,
    },
}

/// Counts over the records of a run, for `run.json` and the summary line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    /// Records.
    pub cases: u64,
    /// Of which not `ok`.
    pub failed: u64,
    /// Sum of their evaluation times (s).
    pub time_s: f64,
}

impl Tally {
    /// Count one record.
    pub fn add(&mut self, r: &Record) {
        self.cases += 1;
        self.failed += u64::from(!r.status.is_ok());
        self.time_s += r.time_s;
    }
}

impl Records {
    /// The counts of the records.
    pub fn tally(&self) -> Tally {
        match self {
            Records::Held(records) => {
                let mut tally = Tally::default();
                records.iter().for_each(|r| tally.add(r));
                tally
            }
            Records::Stored { tally, .. } => *tally,
        }
    }

    /// Hand every record to `visit` in case order.
    pub fn for_each(&self, mut visit: impl FnMut(&Record) -> Result<()>) -> Result<()> {
        match self {
            Records::Held(records) => records.iter().try_for_each(visit),
            Records::Stored { path, index, .. } => index.read_in_order(path, |r| visit(&r)),
        }
    }

    /// The variable values of stored case `case`, in variable order: a held record's, or
    /// the plan's (stored records were checked against it).
    fn values_of(&self, study: &Study, case: u64) -> Vec<Option<f64>> {
        match self {
            Records::Held(records) => {
                let record = records
                    .binary_search_by_key(&case, |r| r.case)
                    .ok()
                    .map(|i| &records[i]);
                study
                    .variables()
                    .iter()
                    .map(|v| record.and_then(|r| r.values.get(&v.name).copied()))
                    .collect()
            }
            Records::Stored { .. } => study.case(case).values.into_iter().map(Some).collect(),
        }
    }
}

/// Write a file through a buffer (never through a symbolic link).
fn write_buffered(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    fsio::refuse_symlink(path)?;
    let file = std::fs::File::create(path).map_err(|e| crate::error::Error::io(path, e))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
    write(&mut out)?;
    out.flush().map_err(|e| crate::error::Error::io(path, e))
}

/// Write `evaluations.csv` and `pareto.csv` (two or more objectives) into `dir` in one pass
/// over the records in case order, and return the study report with the kind's own
/// sections. The caller writes it with [`commit_report`] once everything else is in place:
/// `report.json` marks a finished run.
pub fn write_results(
    study: &Study,
    objective: &dyn Objective,
    records: &Records,
    dir: &Path,
    sections: KindSections,
) -> Result<StudyReport> {
    let layout = Layout::at(dir);
    let named = !study.kind().named_cases().is_empty();
    let mut summaries = Summaries::new(study, objective);
    let mut pareto = ParetoInput::new(study);
    let csv_path = layout.file(Layout::EVALUATIONS_CSV);
    let io = |e| crate::error::Error::io(&csv_path, e);
    write_buffered(&csv_path, |out| {
        out.write_all(csv_header(study, objective, named).as_bytes())
            .map_err(io)?;
        records.for_each(|r| {
            summaries.add(r);
            if let Some(pareto) = &mut pareto {
                pareto.add(r);
            }
            out.write_all(csv_row(study, named, r).as_bytes())
                .map_err(io)
        })
    })?;
    let mut report = summaries.report();
    if let Some(pareto) = pareto {
        let path = layout.file(Layout::PARETO_CSV);
        let mut section = None;
        write_buffered(&path, |out| {
            let values_of = |case| records.values_of(study, case);
            section = Some(
                pareto
                    .write(objective, &values_of, out)
                    .map_err(|e| crate::error::Error::io(&path, e))?,
            );
            Ok(())
        })?;
        report.pareto = section;
    }
    report.kind = sections;
    Ok(report)
}

/// Write `report.json` atomically, keys sorted (as every earlier version wrote them).
pub fn commit_report(dir: &Path, report: &StudyReport) -> Result<()> {
    let layout = Layout::at(dir);
    let value = serde_json::to_value(report).expect("a report serialises");
    fsio::write_json_atomic(&layout.report(), &value, "report")
}
