//! NSGA-II: determinism, evaluation-order and thread-count independence, resume, and
//! convergence on problems with known fronts (ZDT1, CONSTR).

use pushrod::nsga2::{Nsga2, Nsga2Settings};
use pushrod::pareto::{Candidate, hypervolume_2d, pareto_front};
use rayon::prelude::*;

/// ZDT1 (Zitzler, Deb and Thiele 2000): x ∈ [0, 1]^n, f1 = x1,
/// g = 1 + 9·Σ_{i≥2} x_i/(n − 1), f2 = g·(1 − √(f1/g)). True front: g = 1, f2 = 1 − √f1.
fn zdt1(x: &[f64]) -> Candidate {
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    Candidate::feasible(vec![x[0], g * (1.0 - (x[0] / g).sqrt())])
}

/// CONSTR (Deb 2001, also in the NSGA-II paper): x1 ∈ [0.1, 1], x2 ∈ [0, 5],
/// f1 = x1, f2 = (1 + x2)/x1, subject to x2 + 9·x1 ≥ 6 and −x2 + 9·x1 ≥ 1.
fn constr(x: &[f64]) -> Candidate {
    let g1 = (6.0 - x[1] - 9.0 * x[0]).max(0.0);
    let g2 = (1.0 + x[1] - 9.0 * x[0]).max(0.0);
    Candidate {
        objectives: vec![x[0], (1.0 + x[1]) / x[0]],
        violation: g1 + g2,
    }
}

fn settings(population: usize, generations: usize, seed: u64) -> Nsga2Settings {
    Nsga2Settings {
        population,
        generations,
        seed,
        ..Default::default()
    }
}

fn run(bounds: Vec<(f64, f64)>, s: Nsga2Settings, f: impl Fn(&[f64]) -> Candidate) -> Nsga2 {
    let mut opt = Nsga2::new(bounds, s).expect("valid settings");
    while !opt.finished() {
        let batch = opt.ask();
        opt.tell(batch.iter().map(|x| f(x)).collect());
    }
    opt
}

/// Bit patterns of the whole population, so equality means bit-identical.
fn bits(opt: &Nsga2) -> Vec<(Vec<u64>, Vec<u64>, u64)> {
    opt.population()
        .iter()
        .map(|(x, c)| {
            (
                x.iter().map(|v| v.to_bits()).collect(),
                c.objectives.iter().map(|v| v.to_bits()).collect(),
                c.violation.to_bits(),
            )
        })
        .collect()
}

fn front_points(opt: &Nsga2) -> Vec<[f64; 2]> {
    let pop: Vec<Candidate> = opt.population().into_iter().map(|(_, c)| c).collect();
    pareto_front(&pop)
        .iter()
        .map(|&i| [pop[i].objectives[0], pop[i].objectives[1]])
        .collect()
}

#[test]
fn deterministic_for_a_seed() {
    let bounds = vec![(0.0, 1.0); 5];
    let a = run(bounds.clone(), settings(24, 8, 3), zdt1);
    let b = run(bounds.clone(), settings(24, 8, 3), zdt1);
    assert_eq!(bits(&a), bits(&b));
    let c = run(bounds, settings(24, 8, 4), zdt1);
    assert_ne!(bits(&a), bits(&c), "another seed gives another run");
}

/// The caller may evaluate a batch in any order and on any number of threads: only the
/// order of the results it passes to `tell` matters.
#[test]
fn independent_of_evaluation_order_and_thread_count() {
    let bounds = vec![(0.0, 1.0); 4];
    let reference = run(bounds.clone(), settings(20, 6, 11), zdt1);

    let mut reversed = Nsga2::new(bounds.clone(), settings(20, 6, 11)).unwrap();
    while !reversed.finished() {
        let batch = reversed.ask();
        let mut results: Vec<Option<Candidate>> = vec![None; batch.len()];
        for i in (0..batch.len()).rev() {
            results[i] = Some(zdt1(&batch[i]));
        }
        reversed.tell(results.into_iter().map(Option::unwrap).collect());
    }
    assert_eq!(bits(&reversed), bits(&reference));

    for threads in [1, 4] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut opt = Nsga2::new(bounds.clone(), settings(20, 6, 11)).unwrap();
        while !opt.finished() {
            let batch = opt.ask();
            let evaluated = pool.install(|| batch.par_iter().map(|x| zdt1(x)).collect());
            opt.tell(evaluated);
        }
        assert_eq!(bits(&opt), bits(&reference), "{threads} threads");
    }
}

/// Stopping after any generation, storing the state as JSON and resuming gives the same run.
#[test]
fn resumes_from_serialised_state() {
    let bounds = vec![(0.1, 1.0), (0.0, 5.0)];
    let reference = run(bounds.clone(), settings(16, 7, 5), constr);
    let mut opt = Nsga2::new(bounds, settings(16, 7, 5)).unwrap();
    while !opt.finished() {
        // store and reload between generations, and once between ask and tell
        opt = serde_json::from_str(&serde_json::to_string(&opt).unwrap()).unwrap();
        let batch = opt.ask();
        let mut stored: Nsga2 =
            serde_json::from_str(&serde_json::to_string(&opt).unwrap()).unwrap();
        assert_eq!(
            stored.ask(),
            batch,
            "a pending batch survives the round trip"
        );
        stored.tell(batch.iter().map(|x| constr(x)).collect());
        opt = stored;
    }
    assert_eq!(bits(&opt), bits(&reference));
}

#[test]
fn batches_stay_in_bounds_and_generation_0_is_a_latin_hypercube() {
    let bounds = vec![(-2.0, 3.0), (10.0, 10.5), (0.0, 1e-3)];
    let n = 30;
    let mut opt = Nsga2::new(bounds.clone(), settings(n, 4, 1)).unwrap();
    let first = opt.ask();
    assert_eq!(first, opt.ask(), "asking twice gives the same batch");
    assert_eq!(first.len(), n);
    for (k, &(lo, hi)) in bounds.iter().enumerate() {
        // exactly one point in each of the n equal strata of every variable
        let mut strata: Vec<usize> = first
            .iter()
            .map(|x| (((x[k] - lo) / (hi - lo) * n as f64) as usize).min(n - 1))
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..n).collect::<Vec<_>>(), "variable {k}");
    }
    let f = |x: &[f64]| Candidate::feasible(vec![x[0] + x[2], -x[0] + x[1]]);
    opt.tell(first.iter().map(|x| f(x)).collect());
    while !opt.finished() {
        let batch = opt.ask();
        assert_eq!(batch.len(), n);
        for x in &batch {
            for (v, &(lo, hi)) in x.iter().zip(&bounds) {
                assert!((lo..=hi).contains(v), "{v} outside [{lo}, {hi}]");
            }
        }
        opt.tell(batch.iter().map(|x| f(x)).collect());
    }
    assert_eq!(opt.generation(), 4);
}

#[test]
fn invalid_settings_are_rejected_with_a_message() {
    let ok = || settings(10, 5, 0);
    let err = |b: Vec<(f64, f64)>, s: Nsga2Settings| Nsga2::new(b, s).unwrap_err();
    assert!(err(vec![], ok()).contains("at least one variable"));
    assert!(err(vec![(0.0, 1.0), (2.0, 2.0)], ok()).contains("variable 1"));
    assert!(err(vec![(0.0, f64::NAN)], ok()).contains("variable 0"));
    let one = || vec![(0.0, 1.0)];
    assert!(err(one(), settings(1, 5, 0)).contains("population"));
    assert!(err(one(), settings(10, 0, 0)).contains("generations"));
    let p = Nsga2Settings {
        crossover_probability: 1.5,
        ..ok()
    };
    assert!(err(one(), p).contains("crossover_probability"));
    let p = Nsga2Settings {
        mutation_probability: Some(-0.1),
        ..ok()
    };
    assert!(err(one(), p).contains("mutation_probability"));
    let p = Nsga2Settings {
        mutation_eta: -1.0,
        ..ok()
    };
    assert!(err(one(), p).contains("mutation_eta"));
}

/// ZDT1 with 30 variables, 100 × 100 = 10 000 evaluations, reference point (1.1, 1.1).
/// True front f2 = 1 − √f1 on [0, 1]; its hypervolume in closed form:
///   ∫₀¹ (1.1 − (1 − √f1)) df1 + (1.1 − 1)·1.1 = 0.1 + 2/3 + 0.11 = 0.876 666…
#[test]
fn zdt1_reaches_95_percent_of_the_true_hypervolume_in_10000_evaluations() {
    let true_hv = 0.1 + 2.0 / 3.0 + 0.1 * 1.1;
    // check the closed form against a dense sample of the true front
    let dense: Vec<[f64; 2]> = (0..=100_000)
        .map(|i| {
            let f1 = f64::from(i) / 100_000.0;
            [f1, 1.0 - f1.sqrt()]
        })
        .collect();
    let sampled = hypervolume_2d(&dense, [1.1, 1.1]);
    assert!(sampled < true_hv && true_hv - sampled < 1e-4, "{sampled}");

    for seed in [1, 2] {
        let opt = run(vec![(0.0, 1.0); 30], settings(100, 100, seed), zdt1);
        let hv = hypervolume_2d(&front_points(&opt), [1.1, 1.1]);
        eprintln!(
            "ZDT1 seed {seed}: hypervolume {hv} = {:.4} of the true front",
            hv / true_hv
        );
        assert!(hv >= 0.95 * true_hv, "seed {seed}: {hv} < 0.95·{true_hv}");
        assert!(hv <= true_hv, "cannot beat the true front");
    }
}

/// CONSTR: the final population is feasible and its front lies on the known constrained
/// front f2*(f1) = (1 + max(0, 6 − 9·f1))/f1 for f1 ∈ [7/18, 1] (constraint 1 active below
/// f1 = 2/3, x2 = 0 above). Hypervolume of the true front for the reference (1.1, 10):
///   ∫_{7/18}^{2/3} (10 − (7/f1 − 9)) df1 + ∫_{2/3}^{1} (10 − 1/f1) df1 + 0.1·(10 − 1)
///   = 19·5/18 − 7·ln(12/7) + 10/3 − ln(3/2) + 0.9 = 5.332 670…
#[test]
fn constr_final_front_is_feasible_and_on_the_true_front() {
    let true_front = |f1: f64| (1.0 + (6.0 - 9.0 * f1).max(0.0)) / f1;
    let true_hv = 95.0 / 18.0 - 7.0 * (12.0f64 / 7.0).ln() + 10.0 / 3.0 - 1.5f64.ln() + 0.9;
    let dense: Vec<[f64; 2]> = (0..=100_000)
        .map(|i| 7.0 / 18.0 + (11.0 / 18.0) * f64::from(i) / 100_000.0)
        .map(|f1| [f1, true_front(f1)])
        .collect();
    let sampled = hypervolume_2d(&dense, [1.1, 10.0]);
    assert!(sampled < true_hv && true_hv - sampled < 1e-4, "{sampled}");

    let opt = run(vec![(0.1, 1.0), (0.0, 5.0)], settings(60, 60, 7), constr);
    assert!(opt.population().iter().all(|(_, c)| c.violation == 0.0));
    let front = front_points(&opt);
    assert!(front.len() >= 30, "{} front points", front.len());
    for &[f1, f2] in &front {
        assert!(f1 >= 7.0 / 18.0 - 1e-12, "f1 = {f1} is infeasible");
        let best = true_front(f1);
        assert!(
            f2 >= best * (1.0 - 1e-12),
            "({f1}, {f2}) beats the true front"
        );
        // within 6 % of the front's f2 range (1 to 9)
        assert!(
            f2 - best <= 0.5,
            "({f1}, {f2}) is far above the true front {best}"
        );
    }
    let hv = hypervolume_2d(&front, [1.1, 10.0]);
    assert!(hv >= 0.98 * true_hv && hv <= true_hv, "{hv} vs {true_hv}");
}

/// Failed evaluations (told as `Candidate::failed`) are the first to be discarded and never
/// reach the front.
#[test]
fn failed_evaluations_never_survive_while_enough_others_exist() {
    let f = |x: &[f64]| {
        if x[1] > 0.7 {
            Candidate::failed(2)
        } else {
            zdt1(x)
        }
    };
    let opt = run(vec![(0.0, 1.0); 3], settings(30, 10, 2), f);
    let population = opt.population();
    assert!(
        population
            .iter()
            .all(|(x, c)| x[1] <= 0.7 && c.is_feasible())
    );
}
