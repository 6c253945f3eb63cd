//! Tyre benchmarks: one Magic Formula evaluation, one inverse solve (unsaturated and
//! saturated), the paper's random search at N = 100, 1000, 10 000, and the bare overhead of
//! the argmin wrappers. Each solver's slip-angle error against the exact root is printed
//! once in the setup (stderr).
//!
//! Run: `cargo bench --bench tire -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::numerics::{MinimizeSettings, RootSettings, find_root, minimize_bounded};
use pushrod::tire::{MagicFormula, invert_lateral_force, random_search};

/// The random search's range: ±0.4 rad covers every case's slip angle.
const RANGE_RAD: (f64, f64) = (-0.4, 0.4);

/// A case with a known answer: the force at `alpha` is the target, so `alpha` is the exact root.
#[derive(Clone, Copy)]
struct Case {
    fz: f64,
    gamma: f64,
    alpha: f64,
    target: f64,
}

/// 64 unsaturated cases: loads 1–7 kN, cambers ±3°, slip angles from −95% to 95% of the
/// peak's on both sides (deterministic grid).
fn cases(tire: &MagicFormula) -> Vec<Case> {
    (0..64)
        .map(|i| {
            let fz = 1000.0 + 6000.0 * (i % 8) as f64 / 7.0;
            let gamma = (-3.0 + 6.0 * (i / 8) as f64 / 7.0f64).to_radians();
            let fraction = -0.95 + 1.9 * ((i * 37) % 64) as f64 / 63.0;
            let (alpha_peak, _) = tire.peak(fz, gamma, fraction >= 0.0);
            let shy = tire.factors(fz, gamma).shy;
            let alpha = -shy + fraction.abs() * (alpha_peak + shy);
            Case {
                fz,
                gamma,
                alpha,
                target: tire.lateral_force(fz, alpha, gamma),
            }
        })
        .collect()
}

fn max_inverse_error(tire: &MagicFormula, cases: &[Case]) -> f64 {
    cases
        .iter()
        .map(|c| {
            (invert_lateral_force(tire, c.fz, c.gamma, c.target).alpha_iso_rad - c.alpha).abs()
        })
        .fold(0.0, f64::max)
}

/// Random-search errors over the cases: (mean, median, number of cases where the search
/// picked the other branch of the curve, beyond the peak, where the force matches as well).
fn random_errors(tire: &MagicFormula, cases: &[Case], n: usize) -> (f64, f64, usize) {
    let mut errors = Vec::with_capacity(cases.len());
    let mut far_branch = 0;
    for (i, c) in cases.iter().enumerate() {
        let alpha = random_search(tire, c.fz, c.gamma, c.target, n, RANGE_RAD, i as u64);
        let shy = tire.factors(c.fz, c.gamma).shy;
        let (alpha_peak, _) = tire.peak(c.fz, c.gamma, c.alpha + shy >= 0.0);
        if (alpha + shy).abs() > (alpha_peak + shy).abs() {
            far_branch += 1;
        }
        errors.push((alpha - c.alpha).abs());
    }
    errors.sort_by(f64::total_cmp);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    (mean, errors[errors.len() / 2], far_branch)
}

fn bench_tire(criterion: &mut Criterion) {
    let tire = MagicFormula::pacejka_205_60r15();
    let cases = cases(&tire);
    eprintln!(
        "inverse: max |alpha - exact| over {} cases = {:.2e} rad",
        cases.len(),
        max_inverse_error(&tire, &cases)
    );
    assert!(cases.iter().all(|c| c.alpha.abs() < RANGE_RAD.1));
    for n in [100, 1000, 10_000] {
        let (mean, median, far) = random_errors(&tire, &cases, n);
        eprintln!(
            "random search N = {n} on [{}, {}] rad: |alpha - exact| mean {mean:.2e}, \
             median {median:.2e} rad; {far} of {} cases on the far side of the peak",
            RANGE_RAD.0,
            RANGE_RAD.1,
            cases.len()
        );
    }

    let mut i = 0usize;
    criterion.bench_function("tire/forward", |b| {
        b.iter(|| {
            let c = cases[i % cases.len()];
            i += 1;
            tire.lateral_force(black_box(c.fz), black_box(c.alpha), black_box(c.gamma))
        })
    });
    let mut i = 0usize;
    criterion.bench_function("tire/inverse", |b| {
        b.iter(|| {
            let c = cases[i % cases.len()];
            i += 1;
            invert_lateral_force(
                &tire,
                black_box(c.fz),
                black_box(c.gamma),
                black_box(c.target),
            )
        })
    });
    let mut i = 0usize;
    criterion.bench_function("tire/inverse_saturated", |b| {
        b.iter(|| {
            let c = cases[i % cases.len()];
            i += 1;
            let beyond = c.target.signum() * 2.0 * c.fz;
            invert_lateral_force(
                &tire,
                black_box(c.fz),
                black_box(c.gamma),
                black_box(beyond),
            )
        })
    });
    for n in [100usize, 1000, 10_000] {
        let mut i = 0usize;
        criterion.bench_function(&format!("tire/random_search_{n}"), |b| {
            b.iter(|| {
                let c = cases[i % cases.len()];
                i += 1;
                random_search(
                    &tire,
                    c.fz,
                    c.gamma,
                    black_box(c.target),
                    n,
                    RANGE_RAD,
                    i as u64,
                )
            })
        });
    }

    // The wrappers' own cost: a root and a minimum of trivial functions, so nearly all the
    // time is argmin's executor and Brent's bookkeeping.
    let root = find_root(|x| x - 0.3, 0.0, 1.0, &RootSettings::default()).unwrap();
    let min = minimize_bounded(
        |x| (x - 0.3) * (x - 0.3),
        0.0,
        1.0,
        &MinimizeSettings::default(),
    )
    .unwrap();
    eprintln!(
        "numerics: find_root(x - 0.3) takes {} iterations, minimize_bounded((x - 0.3)^2) {}",
        root.iterations, min.iterations
    );
    criterion.bench_function("numerics/find_root_linear", |b| {
        b.iter(|| find_root(|x| x - black_box(0.3), 0.0, 1.0, &RootSettings::default()))
    });
    criterion.bench_function("numerics/minimize_bounded_quadratic", |b| {
        b.iter(|| {
            let c = black_box(0.3);
            minimize_bounded(
                |x| (x - c) * (x - c),
                0.0,
                1.0,
                &MinimizeSettings::default(),
            )
        })
    });
}

criterion_group!(benches, bench_tire);
criterion_main!(benches);
