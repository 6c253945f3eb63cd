//! `min_vsa` on the paper vehicle, one grid point (spring rate 40 kN/m, k_v in [0, 60] kN/m):
//! the simulations the search uses (printed once) and its wall time, for the smooth target
//! 0.07 and for the default target 0 (whose answer is the edge of the travel-limit region).
//!
//! `cargo bench --bench search -- --warm-up-time 1 --measurement-time 3`

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::study::kinds::threshold::{MIN_VSA, Settings, search_all};
use pushrod::study::spec::SearchSpec;
use pushrod::study::validate::Kind;
use pushrod::study::{RunOptions, Study, objective_for};
use serde_json::json;

fn bench(c: &mut Criterion) {
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let mut group = c.benchmark_group("min_vsa");
    group.sample_size(10);
    for (target, ks) in [(0.07, 40000.0), (0.0, 20000.0)] {
        let spec = json!({
            "schema_version": 1, "name": "bench", "vehicle": "base/peugeot307_paper.json",
            "kind": "min_vsa",
            "variables": [
                {"name": "kv", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
                {"name": "ks", "path": "/spring/rate_n_per_m", "values": [ks]}
            ],
            "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
            "search": {"target": target}
        });
        let mut study = Study::from_value(spec, "bench.json", &studies).unwrap();
        let objective = objective_for(&study).unwrap();
        study.check_with(objective.as_ref()).unwrap();
        let Kind::Search(SearchSpec::MinVsa(search)) = study.kind() else {
            unreachable!("a min_vsa study")
        };
        let settings = Settings::of(&study, search, MIN_VSA).unwrap();
        let search = || {
            search_all(
                &study,
                objective.as_ref(),
                &settings,
                &RunOptions::quiet(1),
                &BTreeMap::new(),
                &|_| Ok(()),
            )
            .unwrap()
        };
        let (rows, _) = search();
        let row = &rows[0];
        println!(
            "min_vsa target {target}, spring {ks} N/m: {} {:?} N/m in {} simulations \
             (a uniform grid of the same precision: {:?})",
            row.status, row.answer, row.simulations, row.grid_equivalent
        );
        group.bench_function(format!("target_{target}_spring_{ks}"), |b| {
            b.iter(|| black_box(search()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
