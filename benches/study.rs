//! Study runner benchmarks: overhead per case with a trivial objective (with and without
//! the JSON-lines store), and scaling from 1 to 2 threads with the delayed analytic objective.
//!
//! `cargo bench --bench study -- --warm-up-time 1 --measurement-time 3`
//! Per-case time = reported time / cases (criterion also prints the element throughput).

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use pushrod::study::runner::{Mode, RunOptions, run_cases};
use pushrod::study::store::CaseRange;
use pushrod::study::{Appender, CaseResult, CaseStatus, Objective, Recorded, Study, objective_for};
use pushrod::{InputError, Result};
use serde_json::{Value, json};

/// Does nothing: what is left is the runner's own cost.
struct Trivial;

impl Objective for Trivial {
    fn metric_names(&self) -> Vec<&'static str> {
        vec!["f1", "f2", "g"]
    }
    fn check(&self, _: &Value, _: &str) -> Vec<InputError> {
        Vec::new()
    }
    fn evaluate(&self, _: &Value) -> CaseResult {
        CaseResult {
            status: CaseStatus::Ok,
            reason: None,
            metrics: BTreeMap::from([("f1".into(), Some(1.0)), ("f2".into(), Some(2.0))]),
        }
    }
    fn evaluate_recorded(&self, d: &Value) -> Result<Recorded> {
        Ok(Recorded::Document {
            document: d.clone(),
            result: self.evaluate(d),
        })
    }
}

fn study(counts: (u64, u64), delay_ms: u64) -> Study {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let spec = json!({
        "schema_version": 1,
        "name": "bench",
        "objective": {"analytic_test": {"delay_ms": delay_ms}},
        "vehicle": "vehicle_small.json",
        "kind": "sweep",
        "variables": [
            {"name": "spring", "path": "/spring/rate_n_per_m", "min": 20000, "max": 80000},
            {"name": "rocker", "path": "/hardpoints/pushrod_rocker/0", "min": 0.34, "max": 0.38}
        ],
        "sampling": {"method": "grid", "counts": {"spring": counts.0, "rocker": counts.1}}
    });
    let mut study = Study::from_value(spec, "bench.json", &dir).expect("valid bench spec");
    let objective = objective_for(&study).expect("analytic objective");
    study.check_with(objective.as_ref()).expect("checked");
    study
}

/// Run every case of `range` and drop the records.
fn run_discarding(
    study: &Study,
    objective: &dyn Objective,
    range: CaseRange,
    options: &RunOptions,
) {
    run_cases(
        study,
        objective,
        range,
        &|_| false,
        options,
        Mode::Evaluate,
        &|r| {
            black_box(r);
            Ok(())
        },
    )
    .expect("run");
}

fn overhead(c: &mut Criterion) {
    let study = study((64, 64), 0);
    let range = CaseRange::all(study.case_count());
    let options = RunOptions::quiet(1);
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("evaluations.jsonl");
    let mut group = c.benchmark_group("study_overhead");
    group.throughput(Throughput::Elements(range.len));
    group.bench_function("4096_cases_no_store", |b| {
        b.iter(|| run_discarding(&study, &Trivial, black_box(range), &options))
    });
    group.bench_function("4096_cases_jsonl_store", |b| {
        b.iter_batched(
            || {
                let _ = std::fs::remove_file(&path);
                Appender::open(&path).expect("store")
            },
            |store| {
                run_cases(
                    &study,
                    &Trivial,
                    black_box(range),
                    &|_| false,
                    &options,
                    Mode::Evaluate,
                    &|r| store.append(r),
                )
                .expect("run")
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let study = study((8, 4), 2);
    let objective = objective_for(&study).expect("analytic objective");
    let range = CaseRange::all(study.case_count());
    let mut group = c.benchmark_group("study_scaling_32_cases_2ms");
    group.sample_size(10);
    group.throughput(Throughput::Elements(range.len));
    for threads in [1, 2] {
        let options = RunOptions::quiet(threads);
        group.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| run_discarding(&study, objective.as_ref(), range, &options))
        });
    }
    group.finish();
}

criterion_group!(benches, overhead, scaling);
criterion_main!(benches);
