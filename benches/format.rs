//! The cost of the time series' number text (`format::push_number_bytes`, shortest
//! round-trip through Żmij) on realistic values: every real cell of the paper run's
//! `timeseries.csv` (≈ 50 000 cells, ≈ 39 000 of them neither 0 nor whole, most with 15–17
//! significant digits), written as one buffer; beside it the same cells through Ryū (the
//! formatter it replaced, and the tests' reference), with the same `.0` trim.
//!
//! Alternatives measured earlier (callgrind, on the ≈ 39 000 values that reach the
//! formatter, thin LTO): Ryū with our `.0` trim ≈ 347 instructions per number;
//! `lexical-write-float` 1.0.6 (Dragonbox; `trim_floats` and exponent breaks −5 and 15 give
//! Ryū's layout) ≈ 308 but no faster in wall time, and not always shortest (whole numbers
//! near 10¹⁹: `1.835140267921088e19` as `1.8351402679210881e19`, 78 in 5·10⁷ random bit
//! patterns); std's `{:e}` ≈ 1 190.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::vehicle::columns::ColumnKind;
use pushrod::vehicle::run::Recorder;
use pushrod::vehicle::{VehicleModel, simulate};

/// The real cells of the paper run's time series, row by row.
fn paper_cells() -> Vec<f64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base/peugeot307_paper.json");
    let doc = pushrod::json::read_value(&path).expect("paper vehicle");
    let model = VehicleModel::from_document(&doc, "paper", path.parent().unwrap()).expect("valid");
    let mut recorder = Recorder::default();
    simulate(&model, &mut recorder);
    recorder
        .rows
        .iter()
        .flat_map(|row| (0..row.len()).map(move |i| row.cell(i)))
        .filter(|(kind, _)| matches!(kind, ColumnKind::Real))
        .map(|(_, v)| v)
        .collect()
}

fn bench(c: &mut Criterion) {
    let cells = paper_cells();
    let mut out = Vec::with_capacity(25 * cells.len());
    c.bench_function("paper time series cells, push_number_bytes", |b| {
        b.iter(|| {
            out.clear();
            for &x in &cells {
                pushrod::format::push_number_bytes(&mut out, black_box(x));
                out.push(b',');
            }
            black_box(out.len())
        })
    });
    c.bench_function("paper time series cells, ryu (reference)", |b| {
        b.iter(|| {
            out.clear();
            for &x in &cells {
                if x == 0.0 {
                    out.push(b'0');
                } else {
                    let mut buffer = ryu::Buffer::new();
                    let text = buffer.format_finite(black_box(x));
                    out.extend_from_slice(text.strip_suffix(".0").unwrap_or(text).as_bytes());
                }
                out.push(b',');
            }
            black_box(out.len())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
