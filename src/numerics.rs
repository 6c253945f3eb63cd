//! Thin adapters to argmin's one-dimensional solvers.
//!
//! This is the only module that imports argmin: its types, its `anyhow`-style errors and its
//! settings never leave this file. Both wrappers always set `max_iters` (argmin's default is
//! `u64::MAX`), leave the timer and observers off, and report failure as a [`NumericsFailure`]
//! value rather than a panic.
//!
//! They sit on the hot path of the vehicle simulation (thousands of calls per manoeuvre), so
//! they drive argmin's solvers directly (`drive`: `init`, then `next_iter` until the solver
//! terminates or `max_iters`), without the `Executor`'s timer, observers, interrupt handler
//! and checkpointing. argmin's own solvers evaluate through `Problem::cost`, which counts
//! every call in a `HashMap` (SipHash; one allocation per solve); the warm-started secant
//! solver of this module ([`find_root_near`], an argmin [`Solver`]) reads the function
//! through `Problem`'s public `problem` field instead, so its evaluations are neither hashed
//! nor counted. The measured cost is in docs/performance.md.
//!
//! # References
//! - R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall 1973,
//!   ch. 4 (root finding) and ch. 5 (minimisation).
//! - J. E. Dennis, R. B. Schnabel, *Numerical Methods for Unconstrained Optimization and
//!   Nonlinear Equations*, SIAM 1996, §2.6 (the secant method and its stopping test).

pub mod taylor;

use std::collections::HashMap;
use std::fmt;
use std::sync::LazyLock;
use std::time::Duration;

use argmin::core::{
    CostFunction, Error as ArgminError, IterState, KV, Problem, Solver, State, TerminationReason,
    TerminationStatus,
};
use argmin::solver::brent::{BrentOpt, BrentRoot};

/// Settings of [`find_root`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootSettings {
    /// Absolute tolerance on the root, in the unit of `x` (default 1e-10: the slip-angle
    /// accuracy the tire inversion promises). The solver stops when the bracket around the
    /// root is narrower than about `tol + 4·ε·|x|`.
    pub tol: f64,
    /// Maximum number of iterations (default 100: Brent's method needs at most about
    /// `log2(width/tol)²` steps and typically under 15 for smooth functions).
    pub max_iters: u64,
}

impl Default for RootSettings {
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_iters: 100,
        }
    }
}

/// Settings of [`minimize_bounded`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimizeSettings {
    /// Relative tolerance on the minimiser (default √ε ≈ 1.5e-8: below this, function values
    /// near a smooth minimum no longer differ in floating point).
    pub rel_tol: f64,
    /// Absolute tolerance on the minimiser, in the unit of `x` (default 1e-12).
    pub abs_tol: f64,
    /// Maximum number of iterations (default 200: golden-section steps alone shrink the
    /// interval by 0.618 per step, so 200 steps cover any bracket down to `abs_tol`).
    pub max_iters: u64,
}

impl Default for MinimizeSettings {
    fn default() -> Self {
        Self {
            rel_tol: f64::EPSILON.sqrt(),
            abs_tol: 1e-12,
            max_iters: 200,
        }
    }
}

/// A root found by [`find_root`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root.
    pub x: f64,
    /// The function value there.
    pub fx: f64,
    /// Solver iterations used (function evaluations are two more).
    pub iterations: u64,
}

/// A minimum found by [`minimize_bounded`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimum {
    /// The minimiser.
    pub x: f64,
    /// The function value there.
    pub fx: f64,
    /// Solver iterations used.
    pub iterations: u64,
}

/// Why a one-dimensional solve gave no answer.
#[derive(Debug, Clone, PartialEq)]
pub enum NumericsFailure {
    /// The function has the same sign at both ends of the bracket.
    NoSignChange {
        /// Left end of the bracket.
        lo: f64,
        /// Right end of the bracket.
        hi: f64,
        /// Function value at `lo`.
        f_lo: f64,
        /// Function value at `hi`.
        f_hi: f64,
    },
    /// The iteration limit was reached; the last iterate is given.
    NotConverged {
        /// Last iterate.
        x: f64,
        /// Function value at the last iterate.
        fx: f64,
        /// Iterations used.
        iterations: u64,
    },
    /// The function returned NaN or an infinity, or the bracket or settings were not finite.
    NonFinite {
        /// Where it happened.
        x: f64,
    },
    /// The solver stopped for another reason (argmin's own message).
    Solver(String),
}

impl fmt::Display for NumericsFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoSignChange { lo, hi, f_lo, f_hi } => write!(
                f,
                "no sign change on [{lo}, {hi}]: f(lo) = {f_lo}, f(hi) = {f_hi}"
            ),
            Self::NotConverged { x, fx, iterations } => write!(
                f,
                "not converged after {iterations} iterations (x = {x}, f = {fx})"
            ),
            Self::NonFinite { x } => write!(f, "non-finite value at x = {x}"),
            Self::Solver(message) => write!(f, "solver stopped: {message}"),
        }
    }
}

impl std::error::Error for NumericsFailure {}

/// Settings of [`find_root_near`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecantSettings {
    /// Absolute tolerance on the root, in the unit of `x`: the solve stops at an evaluated
    /// point whose Newton correction −f(x)/f′ (f′ the secant slope) is at most this.
    pub tol: f64,
    /// Largest step \[unit of `x`\]: a longer predicted step means the start was poor, and is
    /// shortened to this.
    pub max_step: f64,
    /// Maximum number of evaluations after the first (default 8: the secant converges with
    /// order 1.6 from a warm start, typically in 1–2).
    pub max_iters: u64,
}

impl Default for SecantSettings {
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_step: 0.05,
            max_iters: 8,
        }
    }
}

/// A root found by [`find_root_near`], with what the next warm start needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearRoot {
    /// The root (an evaluated point: `fx` is f there, not a re-evaluation).
    pub x: f64,
    /// The function value there.
    pub fx: f64,
    /// The last secant slope df/dx (the start's slope if one step sufficed).
    pub slope: f64,
    /// Function evaluations made (the start included).
    pub evaluations: u64,
}

/// Why [`find_root_near`] gave no answer, with the sign change it met on the way, if any
/// (two evaluated points `(x, f(x))` with f of opposite signs, `lo < hi`), so that a
/// bracketing solver can take over without evaluating those again.
#[derive(Debug, Clone, PartialEq)]
pub struct NearMiss {
    /// Why the secant iteration stopped.
    pub failure: NumericsFailure,
    /// A bracket of evaluated points around a sign change.
    pub bracket: Option<[(f64, f64); 2]>,
}

/// The secant method from a warm start, as an argmin [`Solver`]: x₀ and a slope s₀ known
/// from a neighbouring solve (the previous time step), then xₖ₊₁ = xₖ − f(xₖ)/sₖ with sₖ the
/// slope of the last two points. It stops at the first evaluated xₖ whose correction
/// |f(xₖ)/sₖ| ≤ tol (Dennis and Schnabel 1996, §2.6): with superlinear convergence the error
/// of xₖ is then about that correction, and xₖ's own evaluation is the answer's (no
/// re-evaluation). A change of the slope's sign (the function is not monotone there) or a
/// non-finite value stops it with `SolverExit`.
///
/// It evaluates through `Problem::problem` directly, not `Problem::cost`, so argmin's
/// per-call count (a `HashMap` update) is skipped; it keeps the sign changes it meets.
struct WarmSecant {
    x: f64,
    fx: f64,
    slope: f64,
    tol: f64,
    max_step: f64,
    evaluations: u64,
    bracket: Option<[(f64, f64); 2]>,
}

impl WarmSecant {
    /// f(x) without argmin's count.
    #[inline]
    fn eval<O: CostFunction<Param = f64, Output = f64>>(
        &mut self,
        problem: &Problem<O>,
        x: f64,
    ) -> Result<f64, ArgminError> {
        self.evaluations += 1;
        match problem.problem.as_ref() {
            Some(p) => p.cost(&x),
            None => Err(ArgminError::msg("the problem was taken")),
        }
    }
}

/// `SolverExit` with a fixed reason (no allocation on the success path).
fn exit(state: SecantState, reason: &str) -> SecantState {
    state.terminate_with(TerminationReason::SolverExit(reason.to_string()))
}

/// The argmin [`State`] of [`WarmSecant`]: only what the iteration reads and reports (the
/// iterate and |f| there, the iteration count and limit, how it ended). argmin's `IterState`
/// carries about 300 bytes (previous and best iterates, gradient, Jacobian and Hessian
/// slots, an evaluation-count map, a timer), created per solve and moved through every
/// `next_iter`: on the slip solve, which runs twice per time step, that was most of the
/// solver's cost (docs/performance.md). The secant's best point is its last one (it stops at
/// the first point whose correction meets the tolerance), so `best` is the current iterate.
#[derive(Debug, Clone)]
struct SecantState {
    param: Option<f64>,
    cost: f64,
    iter: u64,
    max_iters: u64,
    status: TerminationStatus,
}

impl SecantState {
    fn max_iters(mut self, max_iters: u64) -> Self {
        self.max_iters = max_iters;
        self
    }

    #[inline]
    fn at(mut self, x: f64, abs_fx: f64) -> Self {
        self.param = Some(x);
        self.cost = abs_fx;
        self
    }
}

/// No evaluation counts are kept: the secant evaluates outside `Problem::cost`.
static NO_COUNTS: LazyLock<HashMap<String, u64>> = LazyLock::new(HashMap::new);

impl State for SecantState {
    type Param = f64;
    type Float = f64;

    fn new() -> Self {
        Self {
            param: None,
            cost: f64::INFINITY,
            iter: 0,
            max_iters: u64::MAX,
            status: TerminationStatus::NotTerminated,
        }
    }

    fn update(&mut self) {}

    fn get_param(&self) -> Option<&f64> {
        self.param.as_ref()
    }

    fn get_best_param(&self) -> Option<&f64> {
        self.param.as_ref()
    }

    fn get_max_iters(&self) -> u64 {
        self.max_iters
    }

    fn increment_iter(&mut self) {
        self.iter += 1;
    }

    fn get_iter(&self) -> u64 {
        self.iter
    }

    fn get_cost(&self) -> f64 {
        self.cost
    }

    fn get_best_cost(&self) -> f64 {
        self.cost
    }

    fn get_target_cost(&self) -> f64 {
        f64::NEG_INFINITY
    }

    fn func_counts<O>(&mut self, _problem: &Problem<O>) {}

    fn get_func_counts(&self) -> &HashMap<String, u64> {
        &NO_COUNTS
    }

    fn time(&mut self, _time: Option<Duration>) -> &mut Self {
        self
    }

    fn get_time(&self) -> Option<Duration> {
        None
    }

    fn get_last_best_iter(&self) -> u64 {
        self.iter
    }

    fn is_best(&self) -> bool {
        true
    }

    fn terminate_with(mut self, reason: TerminationReason) -> Self {
        self.status = TerminationStatus::Terminated(reason);
        self
    }

    fn get_termination_status(&self) -> &TerminationStatus {
        &self.status
    }

    fn get_termination_reason(&self) -> Option<&TerminationReason> {
        match &self.status {
            TerminationStatus::Terminated(reason) => Some(reason),
            TerminationStatus::NotTerminated => None,
        }
    }
}

impl<O: CostFunction<Param = f64, Output = f64>> Solver<O, SecantState> for WarmSecant {
    fn name(&self) -> &str {
        "warm-started secant"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: SecantState,
    ) -> Result<(SecantState, Option<KV>), ArgminError> {
        self.fx = self.eval(problem, self.x)?;
        let state = state.at(self.x, self.fx.abs());
        if !self.fx.is_finite() {
            return Ok((exit(state, NON_FINITE), None));
        }
        Ok((state, None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: SecantState,
    ) -> Result<(SecantState, Option<KV>), ArgminError> {
        let correction = -self.fx / self.slope;
        if self.fx == 0.0 || correction.abs() <= self.tol {
            let state = state.at(self.x, self.fx.abs());
            return Ok((
                state.terminate_with(TerminationReason::SolverConverged),
                None,
            ));
        }
        if !correction.is_finite() {
            return Ok((exit(state, NON_FINITE), None));
        }
        let x_new = self.x + correction.clamp(-self.max_step, self.max_step);
        let f_new = self.eval(problem, x_new)?;
        let state = state.at(x_new, f_new.abs());
        if !f_new.is_finite() {
            return Ok((exit(state, NON_FINITE), None));
        }
        if (f_new < 0.0) != (self.fx < 0.0) || f_new == 0.0 {
            let (a, b) = ((self.x, self.fx), (x_new, f_new));
            self.bracket = Some(if a.0 < b.0 { [a, b] } else { [b, a] });
        }
        let slope = (f_new - self.fx) / (x_new - self.x);
        self.x = x_new;
        self.fx = f_new;
        if slope.is_finite() && slope != 0.0 {
            if (slope < 0.0) != (self.slope < 0.0) {
                return Ok((exit(state, NOT_MONOTONE), None));
            }
            self.slope = slope;
        }
        Ok((state, None))
    }
}

/// `SolverExit` reasons of [`WarmSecant`].
const NON_FINITE: &str = "non-finite value";
const NOT_MONOTONE: &str = "the slope changed sign";

/// A root of `f` near `x0` by the warm-started secant method (an argmin [`Solver`] driven
/// like the others), given the slope `slope0` of f expected there (from a neighbouring
/// solve; its sign must be right, its size only speeds convergence).
///
/// On success the root is an evaluated point and its value is returned with the last slope,
/// for the next warm start. On failure ([`NearMiss`]) any sign change met on the way is
/// returned, so that [`find_root_between`] can certify the root on it.
///
/// ```
/// use pushrod::numerics::{find_root_near, SecantSettings};
/// let root = find_root_near(|x| 2.0 - x * x, 1.4, -2.8, &SecantSettings::default()).unwrap();
/// assert!((root.x - 2f64.sqrt()).abs() < 1e-10 && root.evaluations <= 4);
/// ```
pub fn find_root_near(
    f: impl Fn(f64) -> f64,
    x0: f64,
    slope0: f64,
    settings: &SecantSettings,
) -> Result<NearRoot, NearMiss> {
    let miss = |failure, bracket| Err(NearMiss { failure, bracket });
    if !x0.is_finite() || !slope0.is_finite() || slope0 == 0.0 || settings.tol.is_nan() {
        return miss(NumericsFailure::NonFinite { x: x0 }, None);
    }
    let mut solver = WarmSecant {
        x: x0,
        fx: f64::NAN,
        slope: slope0,
        tol: settings.tol,
        max_step: settings.max_step,
        evaluations: 0,
        bracket: None,
    };
    let start = SecantState::new().max_iters(settings.max_iters);
    let state = match drive(Scalar(&f), &mut solver, start) {
        Ok((state, _)) => state,
        Err(failure) => return miss(failure, solver.bracket),
    };
    let (x, fx) = (solver.x, solver.fx);
    match state.get_termination_reason() {
        Some(TerminationReason::SolverConverged) => Ok(NearRoot {
            x,
            fx,
            slope: solver.slope,
            evaluations: solver.evaluations,
        }),
        Some(TerminationReason::MaxItersReached) => miss(
            NumericsFailure::NotConverged {
                x,
                fx,
                iterations: state.get_iter(),
            },
            solver.bracket,
        ),
        Some(TerminationReason::SolverExit(reason)) if reason == NON_FINITE => {
            miss(NumericsFailure::NonFinite { x }, solver.bracket)
        }
        other => miss(
            NumericsFailure::Solver(format!("{other:?}")),
            solver.bracket,
        ),
    }
}

/// A closure seen as an argmin cost function.
struct Scalar<F>(F);

impl<F: Fn(f64) -> f64> CostFunction for Scalar<F> {
    type Param = f64;
    type Output = f64;

    #[inline]
    fn cost(&self, x: &f64) -> Result<f64, ArgminError> {
        Ok((self.0)(*x))
    }
}

/// A closure whose values at the bracket ends are already known (argmin's `BrentRoot`
/// evaluates the ends again in its `init`; this saves those two evaluations). It remembers
/// its last evaluation, which is usually the point Brent's method returns, so the answer's
/// value is not computed twice.
struct Bracketed<F> {
    f: F,
    ends: [(f64, f64); 2],
    last: std::cell::Cell<(f64, f64)>,
}

impl<F: Fn(f64) -> f64> CostFunction for Bracketed<F> {
    type Param = f64;
    type Output = f64;

    #[inline]
    fn cost(&self, x: &f64) -> Result<f64, ArgminError> {
        let [(lo, f_lo), (hi, f_hi)] = self.ends;
        Ok(if *x == lo {
            f_lo
        } else if *x == hi {
            f_hi
        } else {
            let fx = (self.f)(*x);
            self.last.set((*x, fx));
            fx
        })
    }
}

/// The state type of argmin's scalar Brent solvers.
type ScalarState = IterState<f64, (), (), (), (), f64>;

/// Run an argmin solver to termination the way argmin's `Executor` does (init, then
/// `terminate_internal` / `next_iter` until terminated or `max_iters`), without the
/// executor's per-run and per-iteration bookkeeping (interrupt flag, timers, observers,
/// checkpoints, and the function-count map copied into the state with a fresh `String` per
/// iteration), which costs more than the iterations themselves on the simulation's hot path:
/// measured, the tire inverse drops from 0.50 to 0.41 µs and a paper run by 11 %.
fn drive<P, S, I>(problem: P, solver: &mut S, start: I) -> Result<(I, P), NumericsFailure>
where
    S: Solver<P, I>,
    I: State,
{
    let fail = |e: ArgminError| NumericsFailure::Solver(e.to_string());
    let mut problem = Problem::new(problem);
    let (mut state, _) = solver.init(&mut problem, start).map_err(fail)?;
    state.update();
    loop {
        if !state.terminated()
            && let TerminationStatus::Terminated(reason) = solver.terminate_internal(&state)
        {
            state = state.terminate_with(reason);
        }
        if state.terminated() {
            let problem = problem.take_problem().ok_or_else(|| {
                NumericsFailure::Solver("argmin did not hand the problem back".to_string())
            })?;
            return Ok((state, problem));
        }
        let (next, _) = solver.next_iter(&mut problem, state).map_err(fail)?;
        state = next;
        state.update();
        state.increment_iter();
    }
}

/// A root of `f` in the bracket `[lo, hi]` by Brent's method (argmin `BrentRoot`).
///
/// `f(lo)` and `f(hi)` must have opposite signs (or one of them be exactly zero, which is then
/// returned at once). The answer lies within `settings.tol` of a sign change of `f`.
///
/// ```
/// use pushrod::numerics::{find_root, RootSettings};
/// let root = find_root(|x| x * x - 2.0, 0.0, 2.0, &RootSettings::default()).unwrap();
/// assert!((root.x - 2f64.sqrt()).abs() < 1e-10);
/// ```
pub fn find_root(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    settings: &RootSettings,
) -> Result<Root, NumericsFailure> {
    if !lo.is_finite() || !hi.is_finite() || settings.tol.is_nan() || settings.tol < 0.0 {
        return Err(NumericsFailure::NonFinite {
            x: if lo.is_finite() { hi } else { lo },
        });
    }
    let f_lo = f(lo);
    let f_hi = f(hi);
    find_root_between(f, (lo, f_lo), (hi, f_hi), settings)
}

/// [`find_root`] on a bracket whose end values are already known, `(lo, f(lo))` and
/// `(hi, f(hi))` (e.g. the sign change a [`find_root_near`] miss reports): Brent's method
/// without evaluating the ends again.
pub fn find_root_between(
    f: impl Fn(f64) -> f64,
    (lo, f_lo): (f64, f64),
    (hi, f_hi): (f64, f64),
    settings: &RootSettings,
) -> Result<Root, NumericsFailure> {
    if !lo.is_finite() || !hi.is_finite() || settings.tol.is_nan() || settings.tol < 0.0 {
        return Err(NumericsFailure::NonFinite {
            x: if lo.is_finite() { hi } else { lo },
        });
    }
    if !f_lo.is_finite() {
        return Err(NumericsFailure::NonFinite { x: lo });
    }
    if !f_hi.is_finite() {
        return Err(NumericsFailure::NonFinite { x: hi });
    }
    if f_lo == 0.0 || f_hi == 0.0 {
        let (x, fx) = if f_lo == 0.0 { (lo, f_lo) } else { (hi, f_hi) };
        return Ok(Root {
            x,
            fx,
            iterations: 0,
        });
    }
    if f_lo.signum() == f_hi.signum() {
        return Err(NumericsFailure::NoSignChange { lo, hi, f_lo, f_hi });
    }
    let mut solver = BrentRoot::new(lo, hi, settings.tol);
    let problem = Bracketed {
        f: &f,
        ends: [(lo, f_lo), (hi, f_hi)],
        last: std::cell::Cell::new((f64::NAN, f64::NAN)),
    };
    let (state, problem) = drive(
        problem,
        &mut solver,
        ScalarState::new().max_iters(settings.max_iters),
    )?;
    let (last_x, last_fx) = problem.last.get();
    let x = state.get_param().copied().unwrap_or(f64::NAN);
    // argmin keeps only |f(x)|: reuse the evaluation at x (an end, or Brent's last point).
    let fx = if x == lo {
        f_lo
    } else if x == hi {
        f_hi
    } else if x == last_x {
        last_fx
    } else if x.is_finite() {
        f(x)
    } else {
        f64::NAN
    };
    let (x, fx, iterations) = conclude(x, fx, &state)?;
    Ok(Root { x, fx, iterations })
}

/// `(x, fx, 0)` if both are finite.
fn conclude_point(x: f64, fx: f64) -> Result<(f64, f64, u64), NumericsFailure> {
    if x.is_finite() && fx.is_finite() {
        Ok((x, fx, 0))
    } else {
        Err(NumericsFailure::NonFinite { x })
    }
}

/// The outcome of an argmin run ending at `(x, fx)`: the point if converged, else the reason.
fn conclude(x: f64, fx: f64, state: &impl State) -> Result<(f64, f64, u64), NumericsFailure> {
    let iterations = state.get_iter();
    conclude_point(x, fx)?;
    match state.get_termination_reason() {
        Some(TerminationReason::SolverConverged) => Ok((x, fx, iterations)),
        Some(TerminationReason::MaxItersReached) => {
            Err(NumericsFailure::NotConverged { x, fx, iterations })
        }
        other => Err(NumericsFailure::Solver(format!("{other:?}"))),
    }
}

/// A local minimum of `f` on `[lo, hi]` by Brent's method (argmin `BrentOpt`).
///
/// For a unimodal `f` this is the minimum on the interval (possibly at an end). The answer is
/// within about `3·(rel_tol·|x| + abs_tol)` of the minimiser. The ends may come in either
/// order; an empty interval (`lo == hi`) gives that point.
///
/// ```
/// use pushrod::numerics::{minimize_bounded, MinimizeSettings};
/// let min = minimize_bounded(|x| (x - 0.3).powi(2), 0.0, 1.0, &MinimizeSettings::default())
///     .unwrap();
/// assert!((min.x - 0.3).abs() < 1e-7);
/// ```
pub fn minimize_bounded(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    settings: &MinimizeSettings,
) -> Result<Minimum, NumericsFailure> {
    if !lo.is_finite() || !hi.is_finite() {
        return Err(NumericsFailure::NonFinite {
            x: if lo.is_finite() { hi } else { lo },
        });
    }
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if lo == hi {
        let fx = f(lo);
        let (x, fx, _) = conclude_point(lo, fx)?;
        return Ok(Minimum {
            x,
            fx,
            iterations: 0,
        });
    }
    let solver = BrentOpt::new(lo, hi).set_tolerance(settings.rel_tol, settings.abs_tol);
    let mut solver = solver;
    let (state, _) = drive(
        Scalar(&f),
        &mut solver,
        ScalarState::new().max_iters(settings.max_iters),
    )?;
    let x = state.get_param().copied().unwrap_or(f64::NAN);
    let (x, fx, iterations) = conclude(x, state.get_cost(), &state)?;
    Ok(Minimum { x, fx, iterations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_of_cubic_matches_closed_form() {
        // x³ − x − 1 has the plastic number as its only real root.
        let plastic = ((9.0 + 69f64.sqrt()) / 18.0).cbrt() + ((9.0 - 69f64.sqrt()) / 18.0).cbrt();
        let root = find_root(|x| x * x * x - x - 1.0, 1.0, 2.0, &RootSettings::default()).unwrap();
        assert!((root.x - plastic).abs() < 1e-10, "{root:?} vs {plastic}");
        assert!(root.iterations > 0);
    }

    #[test]
    fn root_at_bracket_end_is_returned_without_iterating() {
        let root = find_root(|x| x - 1.0, 1.0, 3.0, &RootSettings::default()).unwrap();
        assert_eq!(root.x, 1.0);
        assert_eq!(root.iterations, 0);
    }

    #[test]
    fn same_sign_is_reported() {
        let failure = find_root(|x| x * x + 1.0, -1.0, 1.0, &RootSettings::default());
        assert!(matches!(failure, Err(NumericsFailure::NoSignChange { .. })));
    }

    #[test]
    fn nan_is_reported() {
        let failure = find_root(|_| f64::NAN, -1.0, 1.0, &RootSettings::default());
        assert!(matches!(failure, Err(NumericsFailure::NonFinite { .. })));
        let failure = find_root(|x| x, f64::NAN, 1.0, &RootSettings::default());
        assert!(matches!(failure, Err(NumericsFailure::NonFinite { .. })));
    }

    #[test]
    fn iteration_limit_is_reported() {
        let settings = RootSettings {
            tol: 0.0,
            max_iters: 2,
        };
        let failure = find_root(|x| x.exp() - 2.0, 0.0, 5.0, &settings);
        assert!(
            matches!(
                failure,
                Err(NumericsFailure::NotConverged { iterations: 2, .. })
            ),
            "{failure:?}"
        );
    }

    #[test]
    fn minimum_of_cosine_is_pi() {
        let min = minimize_bounded(f64::cos, 2.0, 4.0, &MinimizeSettings::default()).unwrap();
        // Near a smooth minimum f is flat to second order, so the minimiser is known only to
        // about sqrt(2·ε·|f| / f'') ≈ 2e-8.
        assert!((min.x - std::f64::consts::PI).abs() < 1e-7, "{min:?}");
        assert!((min.fx + 1.0).abs() < 1e-14);
    }

    #[test]
    fn minimum_at_interval_end() {
        let min = minimize_bounded(|x| x, 1.0, 2.0, &MinimizeSettings::default()).unwrap();
        assert!((min.x - 1.0).abs() < 1e-7, "{min:?}");
    }

    #[test]
    fn reversed_and_empty_intervals() {
        let settings = MinimizeSettings::default();
        let min = minimize_bounded(|x| (x - 1.5).powi(2), 2.0, 1.0, &settings).unwrap();
        assert!((min.x - 1.5).abs() < 1e-7);
        let point = minimize_bounded(|x| x * x, 0.5, 0.5, &settings).unwrap();
        assert_eq!((point.x, point.fx, point.iterations), (0.5, 0.25, 0));
        let nan = minimize_bounded(|_| f64::NAN, 0.5, 0.5, &settings);
        assert!(matches!(nan, Err(NumericsFailure::NonFinite { .. })));
    }

    #[test]
    fn minimiser_iteration_limit_is_reported() {
        let settings = MinimizeSettings {
            max_iters: 1,
            ..MinimizeSettings::default()
        };
        let failure = minimize_bounded(f64::cos, 2.0, 4.0, &settings);
        assert!(matches!(failure, Err(NumericsFailure::NotConverged { .. })));
    }
}
