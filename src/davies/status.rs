//! The outcome of a Davies solve: a physics status, never an error.

/// The physics outcome of a solve. Never an error: the numbers that could be computed are
/// still returned.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Solved; every requested magnitude is determined.
    Ok,
    /// The equations are rank deficient where they should not be (e.g. a singular pose);
    /// `missing` magnitudes are left at their minimum-norm values.
    Underdetermined {
        /// Number of undetermined magnitudes.
        missing: usize,
        /// Explanation.
        reason: String,
    },
    /// The given inputs or loads contradict the equations (e.g. a free mobility carries a
    /// load, or an input drives a locked freedom); the least-squares answer is returned.
    Unbalanced {
        /// Norm of the equation residual (N, N·m or m/s, rad/s).
        residual: f64,
        /// Explanation.
        reason: String,
    },
    /// The constrained problem has no feasible point (limits, contact or friction violated).
    Infeasible {
        /// Explanation.
        reason: String,
    },
    /// The solver answered with reduced accuracy (clarabel "almost solved").
    ReducedAccuracy {
        /// Explanation.
        reason: String,
    },
    /// The constrained solver (clarabel, through `crate::qp`) stopped without an answer or an
    /// infeasibility certificate: iteration or time limit, numerical error, lack of progress,
    /// or rejected problem data. The values reported are the rank-revealing least-squares
    /// solution without limits.
    SolverFailed {
        /// The solver's own status or error, e.g. `clarabel: NumericalError`.
        reason: String,
    },
    /// An iterative solve stopped without converging.
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Last error measure.
        error: f64,
    },
    /// A pose the linkage cannot reach or a singular Jacobian during position solving.
    Singular {
        /// Explanation.
        reason: String,
    },
}

impl Status {
    /// Short name used in output files (`ok`, `underdetermined`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Underdetermined { .. } => "underdetermined",
            Status::Unbalanced { .. } => "unbalanced",
            Status::Infeasible { .. } => "infeasible",
            Status::ReducedAccuracy { .. } => "reduced_accuracy",
            Status::SolverFailed { .. } => "solver_failed",
            Status::NotConverged { .. } => "not_converged",
            Status::Singular { .. } => "singular",
        }
    }

    /// A sentence explaining the status (empty for `Ok`).
    pub fn message(&self) -> String {
        match self {
            Status::Ok => String::new(),
            Status::Underdetermined { missing, reason } => {
                format!("{missing} magnitude(s) undetermined: {reason}")
            }
            Status::Unbalanced { residual, reason } => {
                format!("{reason} (residual {residual:.3e})")
            }
            Status::Infeasible { reason }
            | Status::ReducedAccuracy { reason }
            | Status::SolverFailed { reason } => reason.clone(),
            Status::NotConverged { iterations, error } => {
                format!("not converged after {iterations} iterations (error {error:.3e})")
            }
            Status::Singular { reason } => reason.clone(),
        }
    }

    /// True for `Ok`.
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }
}
