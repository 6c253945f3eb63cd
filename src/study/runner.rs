//! Parallel evaluation of cases: a local rayon pool of the requested size, one indicatif
//! bar over the whole run ([`Progress`]), each finished case handed to a sink (the store) at
//! once.
//!
//! Each case is a pure function of (study, case index): it patches its own copy of the base
//! document, so results do not depend on the thread count or on scheduling. Nothing here
//! reduces floats across threads.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use rayon::prelude::*;

use super::objective::{CaseResult, CaseStatus, Objective};
use super::store::{CaseRange, Record};
use super::validate::{Case, Study};
use crate::error::{Error, Result};

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads (≥ 1).
    pub threads: usize,
    /// The run's progress bar ([`Progress::hidden`] for none).
    pub progress: Progress,
}

impl RunOptions {
    /// `threads` workers, no progress bar.
    pub fn quiet(threads: usize) -> Self {
        Self {
            threads,
            progress: Progress::hidden(),
        }
    }
}

/// One progress bar over a whole run (on stderr), so that its rate and ETA hold across a
/// search's stages: `[bar] 512/1280 sims, gen 9/20  41.3/s  ETA 18s  2 failed`, at most 80
/// columns. The run's kind sets the total and the stage; the runner counts cases and failures.
#[derive(Debug, Clone)]
pub struct Progress {
    bar: ProgressBar,
    visible: bool,
    failed: Arc<AtomicU64>,
}

impl Progress {
    /// A bar that draws nothing.
    pub fn hidden() -> Self {
        Self {
            bar: ProgressBar::hidden(),
            visible: false,
            failed: Arc::default(),
        }
    }

    /// A bar on stderr (hidden unless `visible`); its total is set by the run's kind.
    pub fn new(visible: bool) -> Self {
        if !visible {
            return Self::hidden();
        }
        let style =
            ProgressStyle::with_template("{bar:20} {pos}/{len} {prefix}  {rate}  ETA {eta}  {msg}")
                .expect("valid template")
                .with_key(
                    "rate",
                    |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{}/s", three_digits(state.per_sec()));
                    },
                );
        // Drawn from `start` on, once the total is known.
        let bar =
            ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::hidden()).with_style(style);
        Self {
            bar,
            visible: true,
            failed: Arc::default(),
        }
    }

    /// Start counting `total` items of `unit` (`cases`, `sims`, `grid points`).
    pub fn start(&self, total: u64, unit: &str) {
        self.bar.set_length(total);
        self.bar.set_position(0);
        self.bar.reset_eta();
        self.bar.set_prefix(unit.to_string());
        if self.bar.is_hidden() && self.visible {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Name the stage in progress after the unit (`sims, gen 3/20`).
    pub fn stage(&self, unit_and_stage: String) {
        self.bar.set_prefix(unit_and_stage);
    }

    /// One item done; `ok` false counts a failure.
    pub fn done(&self, ok: bool) {
        if !ok {
            let n = self.failed.fetch_add(1, Ordering::Relaxed) + 1;
            self.bar.set_message(format!("{n} failed"));
        }
        self.bar.inc(1);
    }

    /// Remove the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A rate with three significant digits (`0.412`, `41.2`, `412`, `4120`).
fn three_digits(x: f64) -> String {
    if !x.is_finite() || x <= 0.0 {
        return "0".into();
    }
    let decimals = (2 - x.log10().floor() as i32).clamp(0, 3) as usize;
    format!("{x:.decimals$}")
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

/// Cases a run hands to its pool at once: the store then holds the records about in case
/// order (interleaved within a block by the threads), so that they are read back in case
/// order in one buffered pass; the threads wait for each other only at a block's end.
const BLOCK: u64 = 2048;

/// Evaluate the cases of `range` that `stored` (given a position in the range) does not
/// mark, on a local pool, handing each record to `sink` as soon as it is finished. The
/// cases are taken from the range block by block, never listed. Returns the number of
/// failed cases.
pub fn run_cases(
    study: &Study,
    objective: &dyn Objective,
    range: CaseRange,
    stored: &(dyn Fn(u64) -> bool + Sync),
    options: &RunOptions,
    mode: Mode<'_>,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<u64> {
    let failures = AtomicU64::new(0);
    pool(options.threads)?.install(|| {
        (0..range.len.div_ceil(BLOCK)).try_for_each(|block| {
            let positions = block * BLOCK..((block + 1) * BLOCK).min(range.len);
            positions
                .into_par_iter()
                .filter(|&p| !stored(p))
                .try_for_each_init(
                    || study.base_document().clone(),
                    |doc, p| {
                        let case = study.case(range.case(p));
                        evaluate_to(study, objective, case, mode, doc, &failures, options, sink)
                    },
                )
        })
    })?;
    Ok(failures.into_inner())
}

/// Evaluate `case` into `sink`, counting a failure.
#[allow(clippy::too_many_arguments)]
fn evaluate_to(
    study: &Study,
    objective: &dyn Objective,
    case: Case,
    mode: Mode<'_>,
    doc: &mut serde_json::Value,
    failures: &AtomicU64,
    options: &RunOptions,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<()> {
    let record = evaluate_in(study, objective, case, mode, doc)?;
    if !record.status.is_ok() {
        failures.fetch_add(1, Ordering::Relaxed);
    }
    options.progress.done(record.status.is_ok());
    sink(&record)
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
    let failures = AtomicU64::new(0);
    pool(options.threads)?.install(|| {
        cases.par_iter().try_for_each_init(
            || study.base_document().clone(),
            |doc, case| {
                let (mode, case) = (Mode::Evaluate, case.clone());
                evaluate_to(study, objective, case, mode, doc, &failures, options, sink)
            },
        )
    })?;
    Ok(failures.into_inner())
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

#[cfg(test)]
mod tests {
    #[test]
    fn rates_have_three_significant_digits() {
        assert_eq!(super::three_digits(0.41234), "0.412");
        assert_eq!(super::three_digits(41.234), "41.2");
        assert_eq!(super::three_digits(412.34), "412");
        assert_eq!(super::three_digits(4123.4), "4123");
        assert_eq!(super::three_digits(f64::NAN), "0");
    }
}
