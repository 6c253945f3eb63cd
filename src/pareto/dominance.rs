//! Candidates and constrained dominance (Deb 2002).

use serde::{Deserialize, Serialize};

/// The violation given to a failed evaluation by [`Candidate::failed`]: larger than any real
/// constraint excess, so failed designs rank after every evaluated one.
pub const FAILED_VIOLATION: f64 = f64::MAX;

/// One evaluated design as the Pareto algorithms see it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Objective values, all minimised (negate an objective to maximise it). Must be finite.
    pub objectives: Vec<f64>,
    /// Constraint violation: 0 for a feasible design, otherwise the sum of the constraint
    /// excesses (> 0, finite).
    pub violation: f64,
}

impl Candidate {
    /// A feasible candidate (violation 0).
    ///
    /// ```
    /// let c = pushrod::pareto::Candidate::feasible(vec![1.0, 2.0]);
    /// assert!(c.is_feasible());
    /// ```
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Self {
            objectives,
            violation: 0.0,
        }
    }

    /// A failed evaluation (the simulation diverged, a pose was singular, ...): infeasible
    /// with [`FAILED_VIOLATION`] and `n_objectives` zero placeholder objectives, so it ranks
    /// after every evaluated design and never enters a front.
    ///
    /// ```
    /// use pushrod::pareto::{Candidate, dominates};
    /// let failed = Candidate::failed(2);
    /// let poor = Candidate { objectives: vec![9.0, 9.0], violation: 1e6 };
    /// assert!(dominates(&poor, &failed));
    /// ```
    pub fn failed(n_objectives: usize) -> Self {
        Self {
            objectives: vec![0.0; n_objectives],
            violation: FAILED_VIOLATION,
        }
    }

    /// Whether the candidate satisfies every constraint (violation not above 0).
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }

    pub(crate) fn debug_check(&self) {
        debug_assert!(
            self.violation.is_finite() && self.violation >= 0.0,
            "violation must be finite and >= 0, got {}",
            self.violation
        );
        debug_assert!(
            self.objectives.iter().all(|f| f.is_finite()),
            "objectives must be finite, got {:?}",
            self.objectives
        );
    }
}

/// Pareto dominance of objective vectors (minimisation): `a` is nowhere worse than `b` and
/// better in at least one objective. Identical vectors do not dominate each other.
///
/// ```
/// use pushrod::pareto::pareto_dominates;
/// assert!(pareto_dominates(&[1.0, 2.0], &[1.0, 3.0]));
/// assert!(!pareto_dominates(&[1.0, 2.0], &[1.0, 2.0]));
/// assert!(!pareto_dominates(&[0.0, 3.0], &[1.0, 2.0]));
/// ```
pub fn pareto_dominates(a: &[f64], b: &[f64]) -> bool {
    debug_assert_eq!(a.len(), b.len(), "objective counts differ");
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// Constrained dominance (Deb, Pratap, Agarwal and Meyarivan 2002, definition 1): a feasible
/// candidate dominates an infeasible one; of two infeasible candidates the one with the
/// smaller violation dominates; two feasible candidates compare by Pareto dominance.
///
/// ```
/// use pushrod::pareto::{Candidate, dominates};
/// let good = Candidate::feasible(vec![5.0, 5.0]);
/// let bad = Candidate { objectives: vec![0.0, 0.0], violation: 0.1 };
/// assert!(dominates(&good, &bad) && !dominates(&bad, &good));
/// ```
///
/// # References
/// K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
/// algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2), 2002, section VI.
pub fn dominates(a: &Candidate, b: &Candidate) -> bool {
    a.debug_check();
    b.debug_check();
    match (a.is_feasible(), b.is_feasible()) {
        (true, true) => pareto_dominates(&a.objectives, &b.objectives),
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation < b.violation,
    }
}
