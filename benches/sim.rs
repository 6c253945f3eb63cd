//! One full paper run (1.4 s at 1 ms steps), single thread: with and without recording, per
//! integrator; one step evaluation; and the same run with the dynamic vehicle
//! (`peugeot307_dynamic.json`, docs/model-dynamic.md) beside the quasi-static one.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::vehicle::sim::{Discard, Recorder};
use pushrod::vehicle::step::{self, Inputs, State};
use pushrod::vehicle::{VehicleModel, simulate};

fn paper(integrator: &str) -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base/peugeot307_paper.json");
    let mut doc = pushrod::json::read_value(&path).expect("paper vehicle");
    pushrod::json::set_pointer(&mut doc, "/simulation/integrator", integrator.into()).unwrap();
    VehicleModel::from_document(&doc, "paper", path.parent().unwrap()).expect("valid")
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

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
