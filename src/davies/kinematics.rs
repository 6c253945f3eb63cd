//! The velocity solve: the circuit law [M̂N]·Φ = 0 with the primary freedoms given.
//!
//! A fixed-pivot sparse LU of the secondary columns (analysed once per topology) solves the
//! regular case; singular poses, dependent or inconsistent inputs fall back to the
//! rank-revealing QR. Storage is allocated when the solver is built; a solve allocates nothing.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use nalgebra::DMatrix;

use super::network::{FreedomRef, Network};
use super::qr::{Qr, RESIDUAL_TOL};
use super::sparse::SparseLu;
use super::status::Status;
use crate::screw::{LAMBDA, Twist};

/// Visit every entry (row, column, value) of the [M̂N] columns of the freedoms `secondaries`
/// (λν rows, zeros included).
fn secondary_entries(net: &Network, secondaries: &[usize], mut put: impl FnMut(usize, usize, f64)) {
    let b = &net.graph().b;
    for (col, &f) in secondaries.iter().enumerate() {
        let c = net.coupling_of_freedom(f);
        let t = net.unit_twist(f);
        for i in 0..net.graph().circuits() {
            for r in 0..LAMBDA {
                put(LAMBDA * i + r, col, b[(i, c)] * t.0[r]);
            }
        }
    }
}

/// Write the columns of [M̂N] for the freedoms `secondaries` into `a` (λν rows).
pub(crate) fn fill_secondary_columns(net: &Network, secondaries: &[usize], a: &mut DMatrix<f64>) {
    secondary_entries(net, secondaries, |i, j, v| a[(i, j)] = v);
}

/// Fixed-pivot LU of the secondary columns of [M̂N], analysed at the current pose.
fn motion_lu(net: &Network, secondaries: &[usize]) -> Option<SparseLu> {
    let (m, n) = (LAMBDA * net.graph().circuits(), secondaries.len());
    let mut pattern = vec![false; m * n];
    let mut values = vec![0.0; m * n];
    for (col, &f) in secondaries.iter().enumerate() {
        let c = net.coupling_of_freedom(f);
        for i in 0..net.graph().circuits() {
            if net.graph().b[(i, c)] != 0.0 {
                for r in 0..LAMBDA {
                    pattern[(LAMBDA * i + r) * n + col] = true;
                }
            }
        }
    }
    secondary_entries(net, secondaries, |i, j, v| values[i * n + j] = v);
    SparseLu::analyse(m, n, &pattern, &values)
}

/// Result of a velocity solve.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// All freedom magnitudes (rad/s or m/s), by global freedom index.
    pub phi: Vec<f64>,
    /// Absolute twist of each body (ground first, zero).
    pub body_twists: Vec<Twist>,
    /// Rank of the secondary columns of [M̂N].
    pub rank: usize,
    /// Norm of the circuit-law residual.
    pub residual: f64,
    /// Outcome.
    pub status: Status,
}

impl Kinematics {
    /// Velocity (m/s) of the point of `body` currently at `p`.
    pub fn point_velocity(&self, body: usize, p: [f64; 2]) -> [f64; 2] {
        self.body_twists[body].velocity_at(p)
    }
}

/// Velocity solver for a fixed choice of primary freedoms.
#[derive(Debug, Clone)]
pub struct KinematicSolver {
    primaries: Vec<usize>,
    secondaries: Vec<usize>,
    rows: usize,
    qr: Qr,
    lu: Option<SparseLu>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    out: Kinematics,
}

impl KinematicSolver {
    /// A solver whose inputs are the magnitudes of `primaries` (in that order).
    pub fn new(net: &Network, primaries: &[FreedomRef]) -> Self {
        let f = net.freedom_count();
        let primaries: Vec<usize> = primaries.iter().map(|&r| net.freedom_index(r)).collect();
        let secondaries: Vec<usize> = (0..f).filter(|j| !primaries.contains(j)).collect();
        let rows = LAMBDA * net.graph().circuits();
        KinematicSolver {
            lu: motion_lu(net, &secondaries),
            qr: Qr::new(rows, secondaries.len()),
            rhs: vec![0.0; rows.max(1)],
            x: vec![0.0; secondaries.len().max(1)],
            primaries,
            secondaries,
            rows,
            out: Kinematics {
                phi: vec![0.0; f],
                body_twists: vec![Twist::default(); net.body_names().len()],
                rank: 0,
                residual: 0.0,
                status: Status::Ok,
            },
        }
    }

    /// Right-hand side −Σ (primary columns of [M̂N]) × inputs.
    fn fill_rhs(&mut self, net: &Network, inputs: &[f64]) {
        let b = &net.graph().b;
        self.rhs[..self.rows].fill(0.0);
        for (&f, &value) in self.primaries.iter().zip(inputs) {
            let c = net.coupling_of_freedom(f);
            let t = net.unit_twist(f);
            for i in 0..net.graph().circuits() {
                for r in 0..LAMBDA {
                    self.rhs[LAMBDA * i + r] -= b[(i, c)] * t.0[r] * value;
                }
            }
        }
    }

    /// Solve the circuit law [M̂N]·Φ = 0 with the primaries set to `inputs`.
    pub fn solve(&mut self, net: &Network, inputs: &[f64]) -> &Kinematics {
        self.fill_rhs(net, inputs);
        let rhs_norm = self.rhs[..self.rows]
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        let tol = RESIDUAL_TOL * rhs_norm.max(f64::MIN_POSITIVE);
        let mut solved = None;
        if let Some(lu) = &mut self.lu {
            let n = self.secondaries.len();
            let w = lu.values_mut();
            secondary_entries(net, &self.secondaries, |i, j, v| w[i * n + j] = v);
            if lu.factor() {
                let mut rhs = std::mem::take(&mut self.rhs);
                let leftover = lu.solve(&mut rhs, &mut self.x);
                self.rhs = rhs;
                if leftover <= tol {
                    solved = Some((n, leftover));
                }
            }
        }
        let (rank, residual) = match solved {
            Some(fast) => fast,
            None => {
                // Rank-revealing path (singular poses, dependent inputs, inconsistent inputs).
                self.fill_rhs(net, inputs);
                fill_secondary_columns(net, &self.secondaries, self.qr.matrix_mut());
                self.qr.factor(self.rows, self.secondaries.len());
                let residual = self.qr.solve_basic(&mut self.rhs, &mut self.x);
                (self.qr.rank(), residual)
            }
        };
        let out = &mut self.out;
        for (&f, &value) in self.primaries.iter().zip(inputs) {
            out.phi[f] = value;
        }
        for (col, &f) in self.secondaries.iter().enumerate() {
            out.phi[f] = self.x[col];
        }
        for body in 0..out.body_twists.len() {
            out.body_twists[body] = net.body_twist(body, &out.phi);
        }
        out.rank = rank;
        out.residual = residual;
        let missing = self.secondaries.len() - out.rank;
        out.status = if missing > 0 {
            Status::Underdetermined {
                missing,
                reason:
                    "the inputs do not determine the motion (too few inputs or a singular pose)"
                        .to_string(),
            }
        } else if residual > tol {
            Status::Unbalanced {
                residual,
                reason: "the inputs contradict the loop closure (an input drives a locked freedom)"
                    .to_string(),
            }
        } else {
            Status::Ok
        };
        &self.out
    }
}
