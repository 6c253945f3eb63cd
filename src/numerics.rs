//! Thin wrappers around argmin's scalar solvers (stand-in until the tire branch lands).

use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::brent::BrentRoot;

/// Settings of a scalar root solve.
#[derive(Debug, Clone, Copy)]
pub struct RootSettings {
    /// Absolute tolerance on x.
    pub tol: f64,
    /// Iteration cap (argmin's default is unbounded; we never leave it so).
    pub max_iters: u64,
}

impl Default for RootSettings {
    fn default() -> Self {
        Self {
            tol: 1e-12,
            max_iters: 100,
        }
    }
}

/// A converged root.
#[derive(Debug, Clone, Copy)]
pub struct Root {
    /// The root.
    pub x: f64,
    /// The function value there.
    pub fx: f64,
    /// Iterations used.
    pub iterations: u64,
}

/// Why a scalar solve failed.
#[derive(Debug, Clone, PartialEq)]
pub enum NumericsFailure {
    /// f(lo) and f(hi) have the same sign.
    NoSignChange,
    /// The iteration cap was reached.
    NotConverged,
    /// The function returned a non-finite value.
    NonFinite,
}

struct Scalar<F>(F);

impl<F: Fn(f64) -> f64> CostFunction for Scalar<F> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, argmin::core::Error> {
        Ok((self.0)(*x))
    }
}

/// Root of `f` in [lo, hi] by argmin's Brent method.
pub fn find_root(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    settings: &RootSettings,
) -> Result<Root, NumericsFailure> {
    let solver = BrentRoot::new(lo, hi, settings.tol);
    let result = Executor::new(Scalar(f), solver)
        .configure(|state| state.max_iters(settings.max_iters))
        .run()
        .map_err(|_| NumericsFailure::NoSignChange)?;
    let state = result.state();
    if state.get_termination_status()
        != &TerminationStatus::Terminated(TerminationReason::SolverConverged)
    {
        return Err(NumericsFailure::NotConverged);
    }
    let x = *state.get_best_param().unwrap_or(&hi);
    Ok(Root {
        x,
        fx: state.get_best_cost(),
        iterations: state.get_iter(),
    })
}
