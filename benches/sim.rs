//! One full paper run (1.4 s at 1 ms steps), single thread: with and without recording, per
//! integrator; one step evaluation; and the same run with the dynamic vehicle
//! (`peugeot307_dynamic.json`, docs/model-dynamic.md) beside the quasi-static one.
//!
//! Error against cost (issue 14): the quasi-static paper run at fixed steps of 0.5–5 ms and
//! with error control (`exponential_adaptive`), each timed, with its wheel-lift-margin error
//! against a 0.1 ms reference printed. And argmin's per-solve cost: the warm-started secant
//! through `numerics::find_root_near` (an argmin `Solver`) against the same iteration as a
//! plain loop, on a cheap residual.
//!
//! `simulate`'s work inside the process: the paper run with its files written by `RunWriter`
//! into a temporary folder (`timeseries.csv`, the charts, `metrics.json`), every step and
//! every 10th (`--every 10`); the command adds its start-up and exit.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::report::run::RunWriter;
use pushrod::vehicle::quasi_static::step::{self, Inputs, State};
use pushrod::vehicle::run::{Discard, Recorder};
use pushrod::vehicle::{VehicleModel, simulate};

fn paper(integrator: &str) -> VehicleModel {
    paper_with(integrator, 1e-3, None)
}

/// The paper vehicle with integrator, step (the largest, for `exponential_adaptive`) and
/// error tolerance.
fn paper_with(integrator: &str, dt: f64, tolerance_m: Option<f64>) -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base/peugeot307_paper.json");
    let mut doc = pushrod::json::read_value(&path).expect("paper vehicle");
    doc["simulation"]["integrator"] = integrator.into();
    doc["simulation"]["dt_s"] = dt.into();
    if let Some(tol) = tolerance_m {
        doc["simulation"]["tolerance_m"] = tol.into();
    }
    VehicleModel::from_document(&doc, "paper", path.parent().unwrap()).expect("valid")
}

/// The secant iteration of `numerics::find_root_near` as a plain loop (the reference for
/// argmin's per-solve cost).
fn plain_secant(f: impl Fn(f64) -> f64, mut x: f64, mut slope: f64, tol: f64) -> f64 {
    let mut fx = f(x);
    for _ in 0..8 {
        let correction = -fx / slope;
        if fx == 0.0 || correction.abs() <= tol {
            break;
        }
        let x_new = x + correction;
        let f_new = f(x_new);
        slope = (f_new - fx) / (x_new - x);
        (x, fx) = (x_new, f_new);
    }
    x
}

fn error_against_cost(c: &mut Criterion) {
    let reference = simulate(&paper_with("exponential", 1e-4, None), &mut Discard).metrics;
    let mut cases: Vec<(String, VehicleModel)> = [0.5e-3, 1e-3, 2e-3, 5e-3]
        .into_iter()
        .map(|dt| {
            let name = format!("paper run, error vs cost, fixed dt {} ms", dt * 1e3);
            (name, paper_with("exponential", dt, None))
        })
        .collect();
    for tol in [1e-4, 3e-4] {
        cases.push((
            format!("paper run, error vs cost, adaptive dt ≤ 5 ms, tolerance {tol:e} m"),
            paper_with("exponential_adaptive", 5e-3, Some(tol)),
        ));
    }
    for (name, model) in &cases {
        let m = simulate(model, &mut Discard).metrics;
        println!(
            "{name}: {} steps, margin error {:.2e}, margin-time error {:.1e} s, max-roll error \
             {:.1e} deg",
            m.steps,
            (m.wheel_lift_margin - reference.wheel_lift_margin).abs(),
            (m.min_margin_time_s - reference.min_margin_time_s).abs(),
            (m.max_roll_deg - reference.max_roll_deg).abs(),
        );
        c.bench_function(name, |b| {
            b.iter(|| simulate(black_box(model), &mut Discard))
        });
    }
}

fn argmin_per_solve(c: &mut Criterion) {
    use pushrod::numerics::{SecantSettings, find_root_near};
    let f = |x: f64| 1e5 * (0.07 - x) - 3e5 * (x - 0.07).powi(3);
    let settings = SecantSettings::default();
    assert!((find_root_near(f, 0.07001, -1.01e5, &settings).unwrap().x - 0.07).abs() < 1e-10);
    c.bench_function("secant solve, argmin Solver (find_root_near)", |b| {
        b.iter(|| find_root_near(f, black_box(0.07001), -1.01e5, &settings).map(|r| r.x))
    });
    c.bench_function("secant solve, plain loop (reference)", |b| {
        b.iter(|| plain_secant(f, black_box(0.07001), -1.01e5, 1e-10))
    });
}

fn dynamic_paper() -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base/peugeot307_dynamic.json");
    VehicleModel::load(&path).expect("dynamic paper vehicle")
}

/// The paper's dynamic vehicle through ISO 3888-2 at 70 km/h, 1 ms steps, from the entry
/// lane to the exit lane's end (61 m); the driver's preview at 1 s so the run completes (at
/// the tuned 0.6 s this tall-CG vehicle rolls over in the side lane and the run stops early).
fn iso3888_2() -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base/peugeot307_iso3888_2.json");
    let mut doc = pushrod::json::read_value(&path).expect("ISO 3888-2 vehicle");
    for (pointer, value) in [
        ("/manoeuvre/iso3888_2/lead_in_m", 0.0),
        ("/manoeuvre/iso3888_2/lead_out_m", 0.0),
        ("/manoeuvre/iso3888_2/driver/preview_time_s", 1.0),
    ] {
        pushrod::json::set_pointer(&mut doc, pointer, value.into()).unwrap();
    }
    VehicleModel::from_document(&doc, "iso3888_2", path.parent().unwrap()).expect("valid")
}

fn bench(c: &mut Criterion) {
    let iso = iso3888_2();
    assert_eq!(
        simulate(&iso, &mut Discard).status,
        pushrod::vehicle::RunStatus::Ok
    );
    c.bench_function(
        "ISO 3888-2 run, dynamic, 61 m at 70 km/h, metrics only",
        |b| b.iter(|| simulate(black_box(&iso), &mut Discard)),
    );
    let quasi_static = paper("exponential");
    let dynamic = dynamic_paper();
    c.bench_function("paper run, quasi-static, metrics only", |b| {
        b.iter(|| simulate(black_box(&quasi_static), &mut Discard))
    });
    c.bench_function("paper run, dynamic, metrics only", |b| {
        b.iter(|| simulate(black_box(&dynamic), &mut Discard))
    });
    c.bench_function("paper run, dynamic, recording", |b| {
        b.iter(|| {
            let mut recorder = Recorder::default();
            simulate(black_box(&dynamic), &mut recorder);
            recorder.rows.len()
        })
    });
    for integrator in ["exponential", "rk4", "euler"] {
        let model = paper(integrator);
        c.bench_function(&format!("paper run, {integrator}, metrics only"), |b| {
            b.iter(|| simulate(black_box(&model), &mut Discard))
        });
    }
    let model = paper("exponential");
    c.bench_function("paper run, exponential, recording", |b| {
        b.iter(|| {
            let mut recorder = Recorder::default();
            simulate(black_box(&model), &mut recorder);
            recorder.rows.len()
        })
    });
    let statics = step::statics(&model).expect("static pose");
    let state = State {
        strut_m: [0.255, 0.188],
        drift_m: 0.0,
    };
    let cold = Inputs::at(&model, 0.1, 40_000.0, None);
    c.bench_function("step evaluation, cold slip solve", |b| {
        b.iter(|| step::evaluate(&model, &statics, black_box(&cold), black_box(&state)))
    });
    let alpha = step::evaluate(&model, &statics, &cold, &state)
        .expect("evaluates")
        .outputs
        .alpha_rad[0];
    let warm = Inputs::at(
        &model,
        0.1,
        40_000.0,
        Some(step::SlipHint {
            center: alpha + 1e-5,
            half_width: 4e-5,
            slope: None,
        }),
    );
    c.bench_function("step evaluation, warm slip solve", |b| {
        b.iter(|| step::evaluate(&model, &statics, black_box(&warm), black_box(&state)))
    });
}

/// The paper run with its files, as `simulate` writes them, every step and every 10th.
fn run_with_files(c: &mut Criterion) {
    let model = paper("exponential");
    let steps = (model.duration_s / model.simulation.dt_s).ceil() as u64 + 1;
    let tmp = tempfile::tempdir().expect("temporary folder");
    for every in [1, 10] {
        let dir = tmp.path().join(format!("every_{every}"));
        c.bench_function(
            &format!("paper simulate with its files, every {every}"),
            |b| {
                b.iter(|| {
                    let mut writer = RunWriter::create(&dir, &model, steps, every).expect("folder");
                    let outcome = simulate(black_box(&model), &mut writer);
                    writer.finish(&outcome, &[]).expect("files written");
                })
            },
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench, error_against_cost, argmin_per_solve, run_with_files
}
criterion_main!(benches);
