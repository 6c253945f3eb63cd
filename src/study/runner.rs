//! Parallel evaluation of cases: a local rayon pool of the requested size, one indicatif
//! bar, each finished case handed to a sink (the store) at once.
//!
//! Each case is a pure function of (study, case index): it patches its own copy of the base
//! document, so results do not depend on the thread count or on scheduling. Nothing here
//! reduces floats across threads.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::objective::{CaseResult, CaseStatus, Objective};
use super::store::Record;
use super::validate::{Case, Study};
use crate::error::{Error, Result};

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads (≥ 1).
    pub threads: usize,
    /// Draw the progress bar (on stderr).
    pub progress: bool,
}

/// Evaluates a named case and writes its full outputs: (case name, patched document) →
/// its result. Supplied by the caller, so that the study never writes reports itself.
pub type CaseWriter<'a> = dyn Fn(&str, &serde_json::Value) -> Result<CaseResult> + Sync + 'a;

/// What to do with each case.
#[derive(Clone, Copy)]
pub enum Mode<'a> {
    /// `Objective::evaluate` (sweeps).
    Evaluate,
    /// Named cases (simulate) through the writer, which keeps their full outputs.
    WriteCases(&'a CaseWriter<'a>),
}

/// Evaluate one case into a record (without writing it anywhere).
pub fn evaluate_case(
    study: &Study,
    objective: &dyn Objective,
    index: u64,
    mode: Mode<'_>,
) -> Result<Record> {
    evaluate_in(
        study,
        objective,
        study.case(index),
        mode,
        &mut study.base_document().clone(),
    )
}

/// Evaluate `case` using `doc` as the scratch document. `doc` must be the base
/// document or the base document patched by an earlier case of the same study: a sampled
/// case sets every variable, so patching in place gives exactly the case's document
/// without copying the whole base document per case; a named case starts from a fresh copy.
fn evaluate_in(
    study: &Study,
    objective: &dyn Objective,
    case: Case,
    mode: Mode<'_>,
    doc: &mut serde_json::Value,
) -> Result<Record> {
    let start = Instant::now();
    if case.name.is_some() {
        *doc = study.base_document().clone();
    }
    let result = match study.patch(doc, &case) {
        Ok(()) => match (mode, &case.name) {
            (Mode::WriteCases(write), Some(name)) => write(name, doc)?,
            _ => objective.evaluate(doc),
        },
        Err(reason) => CaseResult {
            status: CaseStatus::Failed,
            reason: Some(format!("patching the document: {reason}")),
            metrics: Default::default(),
        },
    };
    let time_s = start.elapsed().as_secs_f64();
    Ok(Record {
        case: case.index,
        key: study.case_key(&case),
        values: study
            .variables()
            .iter()
            .zip(&case.values)
            .map(|(v, &x)| (v.name.clone(), x))
            .collect(),
        name: case.name,
        metrics: study
            .metrics()
            .iter()
            .map(|m| {
                let value = result.metrics.get(m).copied().flatten();
                (m.clone(), value.filter(|x| x.is_finite()))
            })
            .collect(),
        status: result.status,
        reason: result.reason,
        time_s,
        check: None,
    })
}

/// A local pool of `threads` workers.
pub fn pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Usage(format!("--threads: cannot start {threads} threads: {e}")))
}

/// Evaluate the cases `indices` on a local pool, handing each record to `sink` as soon as
/// it is finished. Returns the number of failed cases.
pub fn run_cases(
    study: &Study,
    objective: &dyn Objective,
    indices: &[u64],
    options: &RunOptions,
    mode: Mode<'_>,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<u64> {
    run_each(
        indices,
        &|&i| study.case(i),
        study,
        objective,
        options,
        mode,
        sink,
    )
}

/// Evaluate explicit cases (a search's own design points; each case sets every variable) on
/// a local pool, handing each record to `sink` as soon as it is finished. Returns the number
/// of failed cases.
pub fn run_points(
    study: &Study,
    objective: &dyn Objective,
    cases: &[Case],
    options: &RunOptions,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<u64> {
    run_each(
        cases,
        &|c| c.clone(),
        study,
        objective,
        options,
        Mode::Evaluate,
        sink,
    )
}

/// Evaluate one explicit case on the calling thread (a sequential search inside one
/// parallel task).
pub fn evaluate_point(study: &Study, objective: &dyn Objective, case: Case) -> Result<Record> {
    evaluate_in(
        study,
        objective,
        case,
        Mode::Evaluate,
        &mut study.base_document().clone(),
    )
}

fn run_each<T: Sync>(
    items: &[T],
    to_case: &(dyn Fn(&T) -> Case + Sync),
    study: &Study,
    objective: &dyn Objective,
    options: &RunOptions,
    mode: Mode<'_>,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<u64> {
    let bar = progress_bar(items.len() as u64, options.progress);
    let failures = AtomicU64::new(0);
    pool(options.threads)?.install(|| {
        items
            .par_iter()
            .progress_with(bar.clone())
            .try_for_each_init(
                || study.base_document().clone(),
                |doc, item| {
                    let record = evaluate_in(study, objective, to_case(item), mode, doc)?;
                    if !record.status.is_ok() {
                        let n = failures.fetch_add(1, Ordering::Relaxed) + 1;
                        bar.set_message(format!("{n} failed"));
                    }
                    sink(&record)
                },
            )
    })?;
    bar.finish_and_clear();
    Ok(failures.into_inner())
}

/// Evaluate documents in parallel and return the results in input order (for `eval`).
pub fn collect_cases(
    objective: &dyn Objective,
    documents: &[serde_json::Value],
    options: &RunOptions,
) -> Result<Vec<CaseResult>> {
    let bar = progress_bar(documents.len() as u64, options.progress);
    let results = pool(options.threads)?.install(|| {
        documents
            .par_iter()
            .progress_with(bar.clone())
            .map(|doc| objective.evaluate(doc))
            .collect::<Vec<_>>()
    });
    bar.finish_and_clear();
    Ok(results)
}

fn progress_bar(len: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {per_sec}  {msg}  ETA {eta}")
            .expect("valid template"),
    );
    bar.set_message("0 failed");
    bar
}
