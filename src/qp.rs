//! The only module that talks to clarabel: a small convex QP with equalities, bounds and
//! planar friction cones, used to resolve statically indeterminate action distributions
//! (minimum actuator effort under limits, unilateral contacts F ≥ 0 and |F_T| ≤ μ·F_N, in the
//! manner of Weihmann 2011).
//!
//! clarabel runs with `verbose = false`; its status is mapped explicitly: `Solved`,
//! `AlmostSolved` (kept, flagged as reduced accuracy), infeasibility (primal, also "almost"),
//! and anything else (iteration or time limit, numerical error) as a failure.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

/// One planar friction cone ‖x_tangential‖ ≤ μ·x_normal (a second-order cone of size 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocPair {
    /// Index of the normal-force variable.
    pub normal: usize,
    /// Index of the tangential-force variable.
    pub tangential: usize,
    /// Friction coefficient μ (–), ≥ 0.
    pub mu: f64,
}

/// minimise ½ Σ wᵢ xᵢ² subject to A x = b, xᵢ ≥ lᵢ, xᵢ ≤ uᵢ, friction cones.
#[derive(Debug, Clone, PartialEq)]
pub struct Qp {
    /// Diagonal weights wᵢ ≥ 0 of the objective (length n).
    pub weights: Vec<f64>,
    /// Equality matrix A (rows × n), full row rank expected.
    pub eq_a: DMatrix<f64>,
    /// Equality right-hand side b.
    pub eq_b: Vec<f64>,
    /// Lower bounds (variable, value).
    pub lower: Vec<(usize, f64)>,
    /// Upper bounds (variable, value).
    pub upper: Vec<(usize, f64)>,
    /// Friction cones.
    pub cones: Vec<SocPair>,
}

/// Outcome of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub enum QpStatus {
    /// Solved to full accuracy.
    Solved,
    /// clarabel's "almost solved": a solution of reduced accuracy.
    AlmostSolved,
    /// No point satisfies the constraints.
    Infeasible,
    /// The solver stopped for another reason (named).
    Failed(String),
}

/// Solve the QP; returns the status and x (zeros unless solved or almost solved).
pub fn solve(qp: &Qp) -> (QpStatus, Vec<f64>) {
    let n = qp.weights.len();
    let p = diagonal(&qp.weights);
    let q = vec![0.0; n];
    // Rows of A x + s = b: equalities (zero cone), bounds (nonnegative cone), cones (SOC).
    let (mut rows, mut cols, mut vals, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut r = 0;
    for i in 0..qp.eq_a.nrows() {
        for j in 0..n {
            let v = qp.eq_a[(i, j)];
            if v != 0.0 {
                rows.push(r);
                cols.push(j);
                vals.push(v);
            }
        }
        b.push(qp.eq_b[i]);
        r += 1;
    }
    let mut cones = vec![SupportedConeT::ZeroConeT(qp.eq_a.nrows())];
    // x ≥ l  ⇔  −x + s = −l, s ≥ 0;   x ≤ u  ⇔  x + s = u, s ≥ 0.
    for &(j, l) in &qp.lower {
        rows.push(r);
        cols.push(j);
        vals.push(-1.0);
        b.push(-l);
        r += 1;
    }
    for &(j, u) in &qp.upper {
        rows.push(r);
        cols.push(j);
        vals.push(1.0);
        b.push(u);
        r += 1;
    }
    let bounds = qp.lower.len() + qp.upper.len();
    if bounds > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(bounds));
    }
    // s = (μ x_N, x_T) ∈ SOC(2):  −μ x_N + s₀ = 0, −x_T + s₁ = 0.
    for c in &qp.cones {
        rows.extend([r, r + 1]);
        cols.extend([c.normal, c.tangential]);
        vals.extend([-c.mu, -1.0]);
        b.extend([0.0, 0.0]);
        r += 2;
        cones.push(SupportedConeT::SecondOrderConeT(2));
    }
    let a = CscMatrix::new_from_triplets(r, n, rows, cols, vals);
    let settings = DefaultSettings::<f64> {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(e) => {
            return (
                QpStatus::Failed(format!("clarabel setup: {e}")),
                vec![0.0; n],
            );
        }
    };
    solver.solve();
    let x = solver.solution.x.clone();
    match solver.solution.status {
        SolverStatus::Solved => (QpStatus::Solved, x),
        SolverStatus::AlmostSolved => (QpStatus::AlmostSolved, x),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            (QpStatus::Infeasible, vec![0.0; n])
        }
        other => (
            QpStatus::Failed(format!("clarabel: {other:?}")),
            vec![0.0; n],
        ),
    }
}

fn diagonal(w: &[f64]) -> CscMatrix<f64> {
    let n = w.len();
    let idx: Vec<usize> = (0..n).filter(|&i| w[i] != 0.0).collect();
    let vals = idx.iter().map(|&i| w[i]).collect();
    CscMatrix::new_from_triplets(n, n, idx.clone(), idx, vals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_least_effort_hits_its_bound() {
        // min ½(x0² + x1²) s.t. x0 + x1 = 2, x0 ≤ 0.5 → x = (0.5, 1.5).
        let qp = Qp {
            weights: vec![1.0, 1.0],
            eq_a: DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            eq_b: vec![2.0],
            lower: vec![],
            upper: vec![(0, 0.5)],
            cones: vec![],
        };
        let (status, x) = solve(&qp);
        assert_eq!(status, QpStatus::Solved);
        assert!(
            (x[0] - 0.5).abs() < 1e-7 && (x[1] - 1.5).abs() < 1e-7,
            "{x:?}"
        );
    }

    #[test]
    fn contradictory_bounds_are_infeasible() {
        let qp = Qp {
            weights: vec![1.0],
            eq_a: DMatrix::from_row_slice(1, 1, &[1.0]),
            eq_b: vec![2.0],
            lower: vec![],
            upper: vec![(0, 1.0)],
            cones: vec![],
        };
        assert_eq!(solve(&qp).0, QpStatus::Infeasible);
    }

    #[test]
    fn a_solver_failure_names_clarabels_status() {
        // A NaN friction coefficient: clarabel stops with a numerical error.
        let qp = Qp {
            weights: vec![1.0, 1.0],
            eq_a: DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            eq_b: vec![2.0],
            lower: vec![(0, 0.0)],
            upper: vec![],
            cones: vec![SocPair {
                normal: 0,
                tangential: 1,
                mu: f64::NAN,
            }],
        };
        assert_eq!(
            solve(&qp).0,
            QpStatus::Failed("clarabel: NumericalError".to_string())
        );
    }
}
