//! NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002) with an ask/tell interface.
//!
//! The optimiser never evaluates anything itself: [`Nsga2::ask`] hands out a batch of design
//! vectors, the caller evaluates them in any order and on any number of threads, and
//! [`Nsga2::tell`] takes the results back in the order of the batch. All randomness of
//! generation `g` comes from `SplitMix64::for_stream(seed, g)`, so a run is a pure function of
//! the bounds, the settings and the evaluations: bit-identical for a seed whatever the thread
//! count. The whole state is `Clone` and serde-serialisable between a `tell` and the next
//! `ask`, or between an `ask` and its `tell`, so a runner can store it and resume per
//! generation.
//!
//! Operators: simulated binary crossover with bounds (Deb and Agrawal 1995, in the bounded
//! form of Deb's reference NSGA-II code), polynomial mutation with bounds (Deb's bounded
//! form), binary tournament on (constrained rank, then crowding distance), and elitist
//! (μ + λ) survival that fills fronts in rank order and cuts the last one by crowding.
//! Generation 0 is a seeded Latin hypercube sample.
//!
//! Objectives are minimised. A failed evaluation must be told as
//! [`Candidate::failed`](crate::pareto::Candidate::failed) (infeasible with the largest
//! violation): it is the first to be discarded and never reaches the front.
//!
//! # References
//! - K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
//!   algorithm: NSGA-II", IEEE TEC 6(2), 2002, 182–197.
//! - K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search space", Complex
//!   Systems 9, 1995, 115–148.
//! - K. Deb, M. Goyal, "A combined genetic adaptive search (GeneAS) for engineering design",
//!   Computer Science and Informatics 26(4), 1996 (polynomial mutation).

use serde::{Deserialize, Serialize};

use crate::pareto::{Candidate, crowding_distances, fronts};
use crate::rng::SplitMix64;

/// NSGA-II settings. Defaults follow Deb's reference code: crossover probability 0.9,
/// distribution indices 20, mutation probability 1/(number of variables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Nsga2Settings {
    /// Parent (and offspring) population size μ = λ; at least 2. Default 100.
    pub population: usize,
    /// Number of evaluated batches including the initial sample, so a full run costs
    /// `population × generations` evaluations; at least 1. Default 100.
    pub generations: usize,
    /// Seed of every random choice. Default 0.
    pub seed: u64,
    /// Probability that a pair of parents is recombined by SBX, in [0, 1]. Default 0.9.
    pub crossover_probability: f64,
    /// SBX distribution index η_c ≥ 0 (larger keeps children closer to parents). Default 20.
    pub crossover_eta: f64,
    /// Probability that each variable is mutated, in [0, 1]; `None` means 1/(number of
    /// variables). Default `None`.
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index η_m ≥ 0. Default 20.
    pub mutation_eta: f64,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Self {
            population: 100,
            generations: 100,
            seed: 0,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
        }
    }
}

/// One member of the parent population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Member {
    x: Vec<f64>,
    candidate: Candidate,
}

/// The NSGA-II optimiser state (see the module docs for the protocol).
///
/// ```
/// use pushrod::nsga2::{Nsga2, Nsga2Settings};
/// use pushrod::pareto::Candidate;
///
/// let settings = Nsga2Settings { population: 20, generations: 5, seed: 7, ..Default::default() };
/// let mut opt = Nsga2::new(vec![(0.0, 1.0); 2], settings).unwrap();
/// while !opt.finished() {
///     let batch = opt.ask();
///     let evaluated = batch
///         .iter()
///         .map(|x| Candidate::feasible(vec![x[0], (1.0 - x[0]) + x[1]]))
///         .collect();
///     opt.tell(evaluated);
/// }
/// assert_eq!(opt.generation(), 5);
/// assert_eq!(opt.population().len(), 20);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2 {
    bounds: Vec<(f64, f64)>,
    settings: Nsga2Settings,
    generation: usize,
    parents: Vec<Member>,
    pending: Option<Vec<Vec<f64>>>,
}

impl Nsga2 {
    /// An optimiser over the box `bounds` (one `(lower, upper)` pair per variable, finite,
    /// lower < upper). Returns a message naming the first invalid bound or setting.
    pub fn new(bounds: Vec<(f64, f64)>, settings: Nsga2Settings) -> Result<Self, String> {
        if bounds.is_empty() {
            return Err("NSGA-II needs at least one variable".into());
        }
        for (k, &(lo, hi)) in bounds.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(format!(
                    "bounds of variable {k}: expected finite lower < upper, found ({lo}, {hi})"
                ));
            }
        }
        let s = &settings;
        if s.population < 2 {
            return Err(format!(
                "population: expected at least 2, found {}",
                s.population
            ));
        }
        if s.generations < 1 {
            return Err("generations: expected at least 1, found 0".into());
        }
        let probability = |name: &str, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                Err(format!(
                    "{name}: expected a probability in [0, 1], found {p}"
                ))
            }
        };
        probability("crossover_probability", s.crossover_probability)?;
        if let Some(p) = s.mutation_probability {
            probability("mutation_probability", p)?;
        }
        for (name, eta) in [
            ("crossover_eta", s.crossover_eta),
            ("mutation_eta", s.mutation_eta),
        ] {
            if !(eta.is_finite() && eta >= 0.0) {
                return Err(format!(
                    "{name}: expected a finite distribution index >= 0, found {eta}"
                ));
            }
        }
        Ok(Self {
            bounds,
            settings,
            generation: 0,
            parents: Vec::new(),
            pending: None,
        })
    }

    /// The next batch of `population` design vectors, each inside the bounds: a Latin
    /// hypercube sample for generation 0, offspring of the parents afterwards. Calling `ask`
    /// again before `tell` returns the same batch.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(batch) = &self.pending {
            return batch.clone();
        }
        let mut rng = SplitMix64::for_stream(self.settings.seed, self.generation as u64);
        let batch = if self.generation == 0 {
            self.latin_hypercube(&mut rng)
        } else {
            self.offspring(&mut rng)
        };
        self.pending = Some(batch.clone());
        batch
    }

    /// The evaluations of the last [`ask`](Self::ask) batch, in the same order. Survival
    /// keeps the best `population` of parents and offspring and the generation advances.
    ///
    /// # Panics
    /// If no batch is pending, if `evaluated` has another length than the batch, or if the
    /// candidates have different numbers of objectives (all caller bugs).
    pub fn tell(&mut self, evaluated: Vec<Candidate>) {
        let batch = self
            .pending
            .take()
            .expect("Nsga2::tell needs a pending batch from ask");
        assert_eq!(
            batch.len(),
            evaluated.len(),
            "Nsga2::tell needs one candidate per design of the batch"
        );
        let n_objectives = evaluated[0].objectives.len();
        assert!(
            evaluated
                .iter()
                .chain(self.parents.iter().map(|m| &m.candidate))
                .all(|c| c.objectives.len() == n_objectives),
            "Nsga2::tell: every candidate needs the same number of objectives"
        );
        let mut pool = std::mem::take(&mut self.parents);
        pool.extend(
            batch
                .into_iter()
                .zip(evaluated)
                .map(|(x, candidate)| Member { x, candidate }),
        );
        self.parents = survivors(pool, self.settings.population);
        self.generation += 1;
    }

    /// The number of batches told so far (0 before the first `tell`); the next `ask` serves
    /// generation `generation()`.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Whether `settings.generations` batches have been told.
    pub fn finished(&self) -> bool {
        self.generation >= self.settings.generations
    }

    /// The current parent population: design vector and its evaluation (empty before the
    /// first `tell`). Its Pareto front is `pareto::pareto_front` of the candidates.
    pub fn population(&self) -> Vec<(Vec<f64>, Candidate)> {
        self.parents
            .iter()
            .map(|m| (m.x.clone(), m.candidate.clone()))
            .collect()
    }

    /// The settings in use.
    pub fn settings(&self) -> &Nsga2Settings {
        &self.settings
    }

    /// One stratum per variable and member, strata paired by independent random
    /// permutations (McKay, Beckman and Conover 1979).
    fn latin_hypercube(&self, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
        let n = self.settings.population;
        let mut batch = vec![Vec::with_capacity(self.bounds.len()); n];
        for &(lo, hi) in &self.bounds {
            let mut strata: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                strata.swap(i, rng.below(i as u64 + 1) as usize);
            }
            for (x, &s) in batch.iter_mut().zip(&strata) {
                let u = (s as f64 + rng.next_f64()) / n as f64;
                x.push((lo + (hi - lo) * u).clamp(lo, hi));
            }
        }
        batch
    }

    fn offspring(&self, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
        let candidates: Vec<Candidate> = self.parents.iter().map(|m| m.candidate.clone()).collect();
        let (rank, crowding) = rank_and_crowding(&candidates);
        let s = &self.settings;
        let mutation_probability = s
            .mutation_probability
            .unwrap_or(1.0 / self.bounds.len() as f64);
        let mut batch = Vec::with_capacity(s.population);
        while batch.len() < s.population {
            let a = tournament(&rank, &crowding, rng);
            let b = tournament(&rank, &crowding, rng);
            let (mut c1, mut c2) = (self.parents[a].x.clone(), self.parents[b].x.clone());
            if rng.next_f64() < s.crossover_probability {
                sbx(&mut c1, &mut c2, &self.bounds, s.crossover_eta, rng);
            }
            for child in [c1, c2] {
                if batch.len() < s.population {
                    let mut child = child;
                    polynomial_mutation(
                        &mut child,
                        &self.bounds,
                        mutation_probability,
                        s.mutation_eta,
                        rng,
                    );
                    batch.push(child);
                }
            }
        }
        batch
    }
}

/// Constrained rank and crowding distance (within its front) of every candidate.
fn rank_and_crowding(c: &[Candidate]) -> (Vec<usize>, Vec<f64>) {
    let mut rank = vec![0; c.len()];
    let mut crowding = vec![0.0; c.len()];
    for (r, front) in fronts(c).iter().enumerate() {
        for (&i, d) in front.iter().zip(crowding_distances(c, front)) {
            rank[i] = r;
            crowding[i] = d;
        }
    }
    (rank, crowding)
}

/// Binary tournament: two distinct random members, the lower rank wins, then the larger
/// crowding distance; a full tie is decided by a coin.
fn tournament(rank: &[usize], crowding: &[f64], rng: &mut SplitMix64) -> usize {
    let n = rank.len() as u64;
    let a = rng.below(n) as usize;
    let mut b = rng.below(n - 1) as usize;
    if b >= a {
        b += 1;
    }
    let better =
        |i: usize, j: usize| rank[i] < rank[j] || (rank[i] == rank[j] && crowding[i] > crowding[j]);
    if better(a, b) {
        a
    } else if better(b, a) {
        b
    } else if rng.next_u64() >> 63 == 0 {
        a
    } else {
        b
    }
}

/// Elitist (μ + λ) survival: whole fronts in rank order, the last one cut by decreasing
/// crowding distance (ties by position in the pool). Survivors keep their pool order.
fn survivors(pool: Vec<Member>, size: usize) -> Vec<Member> {
    let candidates: Vec<Candidate> = pool.iter().map(|m| m.candidate.clone()).collect();
    let mut keep = Vec::with_capacity(size);
    for front in fronts(&candidates) {
        if keep.len() + front.len() <= size {
            keep.extend(front);
        } else {
            let d = crowding_distances(&candidates, &front);
            let mut order: Vec<usize> = (0..front.len()).collect();
            order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(front[a].cmp(&front[b])));
            keep.extend(order[..size - keep.len()].iter().map(|&k| front[k]));
        }
        if keep.len() == size {
            break;
        }
    }
    keep.sort_unstable();
    let mut pool: Vec<Option<Member>> = pool.into_iter().map(Some).collect();
    keep.into_iter()
        .map(|i| {
            pool[i]
                .take()
                .expect("each pool member survives at most once")
        })
        .collect()
}

/// Simulated binary crossover with bounds, applied in place to a pair of parents. Each
/// variable is recombined with probability 1/2 (as in Deb's reference code) when the parents
/// differ; the spread factor is drawn from the polynomial distribution of index `eta`
/// truncated so that each child stays inside the bounds.
fn sbx(x1: &mut [f64], x2: &mut [f64], bounds: &[(f64, f64)], eta: f64, rng: &mut SplitMix64) {
    let exponent = 1.0 / (eta + 1.0);
    for (k, &(lo, hi)) in bounds.iter().enumerate() {
        if rng.next_f64() > 0.5 || (x1[k] - x2[k]).abs() <= 1e-14 * (hi - lo) {
            continue;
        }
        let (y1, y2) = (x1[k].min(x2[k]), x1[k].max(x2[k]));
        let u = rng.next_f64();
        // beta_q for the child towards `bound`, whose distance from the parents' mid-range
        // side is `room`: the distribution is truncated at the bound.
        let beta_q = |room: f64| {
            let beta = 1.0 + 2.0 * room / (y2 - y1);
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(exponent)
            } else {
                (1.0 / (2.0 - u * alpha)).powf(exponent)
            }
        };
        let c1 = 0.5 * ((y1 + y2) - beta_q(y1 - lo) * (y2 - y1));
        let c2 = 0.5 * ((y1 + y2) + beta_q(hi - y2) * (y2 - y1));
        let (c1, c2) = (c1.clamp(lo, hi), c2.clamp(lo, hi));
        if rng.next_f64() <= 0.5 {
            (x1[k], x2[k]) = (c2, c1);
        } else {
            (x1[k], x2[k]) = (c1, c2);
        }
    }
}

/// Polynomial mutation in Deb's bounded form: each variable mutates with probability `p` by
/// a perturbation whose distribution (index `eta`) is scaled to the distance to each bound,
/// so the result always stays inside them.
fn polynomial_mutation(
    x: &mut [f64],
    bounds: &[(f64, f64)],
    p: f64,
    eta: f64,
    rng: &mut SplitMix64,
) {
    let exponent = 1.0 / (eta + 1.0);
    for (k, &(lo, hi)) in bounds.iter().enumerate() {
        if rng.next_f64() >= p {
            continue;
        }
        let y = x[k];
        let width = hi - lo;
        let (delta1, delta2) = ((y - lo) / width, (hi - y) / width);
        let u = rng.next_f64();
        let delta_q = if u <= 0.5 {
            let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - delta1).powf(eta + 1.0);
            v.powf(exponent) - 1.0
        } else {
            let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - delta2).powf(eta + 1.0);
            1.0 - v.powf(exponent)
        };
        x[k] = (y + delta_q * width).clamp(lo, hi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bounded SBX keeps children inside the bounds; far from the bounds it is the
    /// unbounded SBX, whose children are symmetric about the parents' mean and whose spread
    /// factor β = |c1 − c2| / |y1 − y2| is ≤ 1 with probability 1/2 (Deb and Agrawal 1995:
    /// contracting and expanding crossovers are equally likely).
    #[test]
    fn sbx_stays_in_bounds_keeps_the_mean_and_contracts_half_the_time() {
        let bounds = vec![(-1.0, 1.0); 4];
        let mut rng = SplitMix64::new(3);
        for _ in 0..2000 {
            let mut a: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut b: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
            sbx(&mut a, &mut b, &bounds, 20.0, &mut rng);
            assert!(a.iter().chain(&b).all(|v| (-1.0..=1.0).contains(v)));
        }
        let wide = vec![(-1e9, 1e9)];
        let (mut crossed, mut contracted) = (0, 0);
        for _ in 0..20_000 {
            let (mut a, mut b) = (vec![rng.uniform(-1.0, 1.0)], vec![rng.uniform(-1.0, 1.0)]);
            let (mean, gap) = (0.5 * (a[0] + b[0]), (a[0] - b[0]).abs());
            let before = (a[0], b[0]);
            sbx(&mut a, &mut b, &wide, 20.0, &mut rng);
            assert!((0.5 * (a[0] + b[0]) - mean).abs() < 1e-12);
            if (a[0], b[0]) != before && (a[0], b[0]) != (before.1, before.0) {
                crossed += 1;
                contracted += usize::from((a[0] - b[0]).abs() <= gap);
            }
        }
        let fraction = contracted as f64 / crossed as f64;
        assert!((fraction - 0.5).abs() < 0.02, "{fraction} of {crossed}");
        // each variable crosses with probability 1/2
        assert!((crossed as f64 / 20_000.0 - 0.5).abs() < 0.02, "{crossed}");
    }

    /// In the middle of a wide range the bounded mutation is the unbounded polynomial
    /// distribution, whose tail is P(|δ| > t) = (1 − t)^(η + 1) (Deb and Goyal 1996):
    /// 0.95²¹ = 0.3406 for t = 0.05, η = 20.
    #[test]
    fn polynomial_mutation_has_the_polynomial_tail() {
        let bounds = vec![(0.0, 1.0)];
        let mut rng = SplitMix64::new(11);
        let n = 40_000;
        let mut beyond = 0;
        for _ in 0..n {
            let mut x = vec![0.5];
            polynomial_mutation(&mut x, &bounds, 1.0, 20.0, &mut rng);
            beyond += usize::from((x[0] - 0.5).abs() > 0.05);
        }
        let tail = beyond as f64 / n as f64;
        assert!((tail - 0.95f64.powi(21)).abs() < 0.01, "{tail}");
    }

    /// Polynomial mutation stays inside the bounds, and with p = 1 and a huge eta moves
    /// only a little.
    #[test]
    fn polynomial_mutation_stays_in_bounds() {
        let bounds = vec![(0.0, 2.0); 3];
        let mut rng = SplitMix64::new(5);
        for _ in 0..5000 {
            let mut x: Vec<f64> = (0..3).map(|_| rng.uniform(0.0, 2.0)).collect();
            polynomial_mutation(&mut x, &bounds, 1.0, 5.0, &mut rng);
            assert!(x.iter().all(|v| (0.0..=2.0).contains(v)));
        }
        let mut x = vec![1.0; 3];
        polynomial_mutation(&mut x, &bounds, 1.0, 1e6, &mut rng);
        assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-4));
    }
}
