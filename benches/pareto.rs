//! Pareto sets and NSGA-II: sorting, hypervolume, and the optimiser's own cost per generation.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::nsga2::{Nsga2, Nsga2Settings};
use pushrod::pareto::{Candidate, hypervolume_2d, hypervolume_3d, nondominated_ranks};
use pushrod::rng::SplitMix64;

fn random_candidates(n: usize, m: usize, seed: u64) -> Vec<Candidate> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| Candidate::feasible((0..m).map(|_| rng.next_f64()).collect()))
        .collect()
}

/// A cheap 3-variable, 2-objective problem (ZDT1 in three variables).
fn zdt1(x: &[f64]) -> Candidate {
    let g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    Candidate::feasible(vec![x[0], g * (1.0 - (x[0] / g).sqrt())])
}

fn nsga2_generation(c: &mut Criterion) {
    let settings = Nsga2Settings {
        population: 100,
        generations: 1000,
        seed: 1,
        ..Default::default()
    };
    let mut state = Nsga2::new(vec![(0.0, 1.0); 3], settings).expect("valid settings");
    for _ in 0..20 {
        let batch = state.ask();
        state.tell(batch.iter().map(|x| zdt1(x)).collect());
    }
    // ask + tell only: cloning the state and evaluating the batch are not timed
    c.bench_function("nsga2 generation overhead (pop 100, 2 obj, 3 vars)", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let mut opt = state.clone();
                let start = Instant::now();
                let batch = opt.ask();
                total += start.elapsed();
                let evaluated: Vec<Candidate> = batch.iter().map(|x| zdt1(x)).collect();
                let start = Instant::now();
                opt.tell(black_box(evaluated));
                total += start.elapsed();
                black_box(&opt);
            }
            total
        })
    });
}

fn sorting(c: &mut Criterion) {
    for (n, m) in [(1000, 2), (10_000, 2), (1000, 3), (10_000, 3)] {
        let candidates = random_candidates(n, m, n as u64);
        c.bench_function(
            &format!("nondominated_ranks {n} points, {m} objectives"),
            |b| b.iter(|| nondominated_ranks(black_box(&candidates))),
        );
    }
}

fn hypervolume(c: &mut Criterion) {
    // 1000 points on the front f2 = 1 − √f1, shuffled, plus 1000 random points (mostly dominated)
    let mut rng = SplitMix64::new(3);
    let front: Vec<[f64; 2]> = (0..1000)
        .map(|_| {
            let f1 = rng.next_f64();
            [f1, 1.0 - f1.sqrt()]
        })
        .collect();
    c.bench_function("hypervolume_2d 1000 front points", |b| {
        b.iter(|| hypervolume_2d(black_box(&front), [1.1, 1.1]))
    });
    let random: Vec<[f64; 2]> = (0..1000)
        .map(|_| [rng.next_f64(), rng.next_f64()])
        .collect();
    c.bench_function("hypervolume_2d 1000 random points", |b| {
        b.iter(|| hypervolume_2d(black_box(&random), [1.1, 1.1]))
    });
    // 1000 points on the sphere octant f1² + f2² + f3² = 1 (all non-dominated)
    let sphere: Vec<[f64; 3]> = (0..1000)
        .map(|_| {
            let v = [rng.next_f64(), rng.next_f64(), rng.next_f64()];
            let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| x / r)
        })
        .collect();
    c.bench_function("hypervolume_3d 1000 front points", |b| {
        b.iter(|| hypervolume_3d(black_box(&sphere), [1.1, 1.1, 1.1]))
    });
}

criterion_group!(benches, nsga2_generation, sorting, hypervolume);
criterion_main!(benches);
