//! Rank-revealing solves: mobility, primary/secondary partition, kinematic and static solutions,
//! and the explicit resolution of static indeterminacy.
//!
//! Every solve goes through a Householder QR with column pivoting on a column-equilibrated
//! matrix (each column scaled to unit length, so lengths and forces, rates and speeds, mix
//! without one unit dominating the rank decision). A pivot is zero when it is below
//! [`RANK_TOL`] times the largest one. Storage is allocated when a solver is built; a solve
//! fills numbers and allocates nothing (except the clarabel path of [`Redundancy::ConstrainedQp`]).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use nalgebra::DMatrix;

use super::network::{FreedomRef, Network};
use super::sparse::SparseLu;
use crate::qp::{self, Qp, QpStatus, SocPair};
use crate::screw::{LAMBDA, Twist, Wrench};

/// Relative pivot tolerance of the rank decisions.
pub const RANK_TOL: f64 = 1e-9;

/// Relative tolerance on the equation residual beyond which a system is inconsistent.
pub const RESIDUAL_TOL: f64 = 1e-9;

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
            Status::Infeasible { reason } | Status::ReducedAccuracy { reason } => reason.clone(),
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

/// In-place Householder QR with column pivoting on column-scaled storage.
#[derive(Debug, Clone)]
pub(crate) struct Qr {
    a: DMatrix<f64>,
    tau: Vec<f64>,
    perm: Vec<usize>,
    scale: Vec<f64>,
    norms: Vec<f64>,
    m: usize,
    n: usize,
    rank: usize,
}

impl Qr {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Qr {
            a: DMatrix::zeros(m.max(1), n.max(1)),
            tau: vec![0.0; n.max(1)],
            perm: (0..n.max(1)).collect(),
            scale: vec![1.0; n.max(1)],
            norms: vec![0.0; n.max(1)],
            m,
            n,
            rank: 0,
        }
    }

    /// Storage to fill (capacity rows × columns; only the top-left m × n block is used).
    pub(crate) fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.a
    }

    pub(crate) fn rank(&self) -> usize {
        self.rank
    }

    /// Factor the top-left `m × n` block.
    pub(crate) fn factor(&mut self, m: usize, n: usize) {
        self.m = m;
        self.n = n;
        let a = &mut self.a;
        for j in 0..n {
            let norm = (0..m).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>().sqrt();
            let s = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            self.scale[j] = s;
            for i in 0..m {
                a[(i, j)] *= s;
            }
            self.perm[j] = j;
        }
        let steps = m.min(n);
        let mut first = 0.0;
        self.rank = 0;
        for k in 0..steps {
            for j in k..n {
                self.norms[j] = (k..m).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>();
            }
            let p = (k..n)
                .max_by(|&x, &y| self.norms[x].total_cmp(&self.norms[y]))
                .unwrap_or(k);
            if p != k {
                a.swap_columns(p, k);
                self.perm.swap(p, k);
                self.scale.swap(p, k);
                self.norms.swap(p, k);
            }
            let alpha = self.norms[k].sqrt();
            if k == 0 {
                first = alpha;
            }
            if alpha <= RANK_TOL * first || alpha == 0.0 {
                break;
            }
            self.rank = k + 1;
            // Householder reflector H = I − τ v vᵀ with v[k] = 1, mapping column k to ∓alpha e_k.
            let x0 = a[(k, k)];
            let beta = if x0 >= 0.0 { -alpha } else { alpha };
            let v0 = x0 - beta;
            for i in k + 1..m {
                a[(i, k)] /= v0;
            }
            let tau = (beta - x0) / beta;
            self.tau[k] = tau;
            a[(k, k)] = beta;
            for j in k + 1..n {
                let mut dot = a[(k, j)];
                for i in k + 1..m {
                    dot += a[(i, k)] * a[(i, j)];
                }
                dot *= tau;
                a[(k, j)] -= dot;
                for i in k + 1..m {
                    let vi = a[(i, k)];
                    a[(i, j)] -= dot * vi;
                }
            }
        }
    }

    /// b ← Qᵀ b (length m).
    fn apply_qt(&self, b: &mut [f64]) {
        for k in 0..self.rank {
            let mut dot = b[k];
            for i in k + 1..self.m {
                dot += self.a[(i, k)] * b[i];
            }
            dot *= self.tau[k];
            b[k] -= dot;
            for i in k + 1..self.m {
                b[i] -= dot * self.a[(i, k)];
            }
        }
    }

    /// Back-substitute R11 y = c in place on the first `rank` entries of `c`.
    fn back_substitute(&self, c: &mut [f64]) {
        for k in (0..self.rank).rev() {
            let mut s = c[k];
            for j in k + 1..self.rank {
                s -= self.a[(k, j)] * c[j];
            }
            c[k] = s / self.a[(k, k)];
        }
    }

    /// Basic least-squares solution of A x = b (`b` is overwritten); returns the residual norm
    /// of the factored system.
    pub(crate) fn solve_basic(&self, b: &mut [f64], x: &mut [f64]) -> f64 {
        self.apply_qt(b);
        let residual = b[self.rank..self.m]
            .iter()
            .map(|r| r * r)
            .sum::<f64>()
            .sqrt();
        self.back_substitute(b);
        x[..self.n].fill(0.0);
        for k in 0..self.rank {
            x[self.perm[k]] = b[k] * self.scale[k];
        }
        residual
    }

    /// Null-space vector `j` (0 ≤ j < n − rank) into `x`, using `work` (length ≥ m).
    pub(crate) fn null_vector(&self, j: usize, work: &mut [f64], x: &mut [f64]) {
        let col = self.rank + j;
        for k in 0..self.rank {
            work[k] = -self.a[(k, col)];
        }
        self.back_substitute(work);
        x[..self.n].fill(0.0);
        for k in 0..self.rank {
            x[self.perm[k]] = work[k] * self.scale[k];
        }
        x[self.perm[col]] = self.scale[col];
    }

    /// Row `i < rank` of R·Pᵀ·S⁻¹: the independent equations in the original unknowns.
    fn reduced_row(&self, i: usize, row: &mut [f64]) {
        row[..self.n].fill(0.0);
        for k in i..self.n {
            row[self.perm[k]] = self.a[(i, k)] / self.scale[k];
        }
    }
}

/// Rank of a matrix with the same column-equilibrated, pivoted QR as the solvers.
pub fn rank(matrix: &DMatrix<f64>) -> usize {
    let mut qr = Qr::new(matrix.nrows(), matrix.ncols());
    qr.matrix_mut()
        .view_mut((0, 0), (matrix.nrows(), matrix.ncols()))
        .copy_from(matrix);
    qr.factor(matrix.nrows(), matrix.ncols());
    qr.rank()
}

/// Net mobility F − rank[M̂N] at the current pose.
pub fn mobility(net: &Network) -> usize {
    net.freedom_count() - rank(&net.motion_matrix())
}

/// A primary/secondary partition at the current pose: the freedoms left out of the pivoted
/// QR's independent columns of [M̂N] (as many as the mobility), by global freedom index.
/// Driving these determines every other magnitude.
pub fn primary_candidates(net: &Network) -> Vec<usize> {
    let m = net.motion_matrix();
    let mut qr = Qr::new(m.nrows(), m.ncols());
    qr.matrix_mut()
        .view_mut((0, 0), (m.nrows(), m.ncols()))
        .copy_from(&m);
    qr.factor(m.nrows(), m.ncols());
    let mut primaries: Vec<usize> = qr.perm[qr.rank()..m.ncols()].to_vec();
    primaries.sort_unstable();
    primaries
}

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

/// Visit the entries of the per-body equilibrium matrix (row block of body b − 1; columns:
/// passive constraints, then the active unknowns `active`): an edge's action enters its head
/// with +1 and its tail with −1; the ground has no row. Entries may repeat (add them).
fn node_entries(net: &Network, active: &[usize], mut put: impl FnMut(usize, usize, f64)) {
    let column = |col: usize, c: usize, w: &Wrench, put: &mut dyn FnMut(usize, usize, f64)| {
        let (t, h) = net.graph().edges[c];
        for (body, sign) in [(h, 1.0), (t, -1.0)] {
            if body > 0 {
                for r in 0..LAMBDA {
                    put(LAMBDA * (body - 1) + r, col, sign * w.0[r]);
                }
            }
        }
    };
    let mut w = [Wrench::default(); LAMBDA];
    for c in 0..net.couplings().len() {
        let count = net.constraint_wrenches(c, &mut w);
        let first = net.constraints_of(c).start;
        for (j, wj) in w.iter().enumerate().take(count) {
            column(first + j, c, wj, &mut put);
        }
    }
    let np = net.constraint_count();
    for (k, &f) in active.iter().enumerate() {
        column(
            np + k,
            net.coupling_of_freedom(f),
            &net.active_wrench(f),
            &mut put,
        );
    }
}

/// Fixed-pivot LU of the per-body equilibrium form, analysed at the current pose.
fn node_lu(net: &Network, active: &[usize]) -> Option<SparseLu> {
    let m = LAMBDA * net.graph().cuts();
    let n = net.constraint_count() + active.len();
    let mut pattern = vec![false; m * n];
    let mut values = vec![0.0; m * n];
    node_entries(net, active, |i, j, v| {
        pattern[i * n + j] = true;
        values[i * n + j] += v;
    });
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

/// An external load on a body: an extra edge from the ground to that body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// Loaded body index.
    pub body: usize,
    /// The wrench applied to the body (N·m about the origin, N).
    pub wrench: Wrench,
}

impl Load {
    /// A force `f` (N) on `body` whose line passes through `at` (m).
    pub fn force(body: usize, at: [f64; 2], f: [f64; 2]) -> Self {
        Load {
            body,
            wrench: Wrench::of_force(at, f),
        }
    }

    /// A pure moment `m` (N·m, positive about the plane's axis) on `body`.
    pub fn moment(body: usize, m: f64) -> Self {
        Load {
            body,
            wrench: Wrench::moment().0.scale(m).into(),
        }
    }
}

impl From<nalgebra::Vector3<f64>> for Wrench {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Wrench(v)
    }
}

/// How a statically indeterminate system is resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum Redundancy {
    /// Minimum Euclidean norm of the actuator efforts only; remaining freedom (passive
    /// reactions that statics cannot fix) takes its minimum-norm value and is reported.
    MinActuatorEffort,
    /// Minimum norm of every unknown (all reactions and efforts): a reference, not physics.
    MinAllActions,
    /// Minimum norm of the actuator efforts subject to bounds, unilateral contacts and
    /// friction cones, solved with clarabel (also when equilibrium alone fixes the answer,
    /// so that the limits are checked). When infeasible, the values reported are the
    /// rank-revealing least-squares solution without limits.
    ConstrainedQp,
}

/// The rule actually used by a static solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// The unknowns are fixed by equilibrium alone.
    Determinate,
    /// Minimum norm of actuator efforts.
    MinActuatorEffort,
    /// Minimum norm of all unknowns.
    MinAllActions,
    /// Constrained optimisation (clarabel).
    ConstrainedQp,
}

impl Rule {
    /// Name used in output files.
    pub fn name(&self) -> &'static str {
        match self {
            Rule::Determinate => "determinate",
            Rule::MinActuatorEffort => "min_actuator_effort",
            Rule::MinAllActions => "min_all_actions",
            Rule::ConstrainedQp => "constrained_qp",
        }
    }
}

/// A friction contact: an unknown tangential action on a freedom limited by a cone around a
/// passive normal constraint, |F_T| ≤ μ·F_N (used by [`Redundancy::ConstrainedQp`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// The freedom carrying the tangential action (its active unit wrench).
    pub freedom: FreedomRef,
    /// Global index of the passive constraint carrying the normal force.
    pub normal: usize,
    /// Friction coefficient μ (–).
    pub mu: f64,
}

/// What is unknown and what is given in a static solve.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticSpec {
    /// Freedoms carrying an unknown actuator effort (torque or force).
    pub actuators: Vec<FreedomRef>,
    /// Freedoms carrying a known active effort (values given per solve, same order).
    pub known: Vec<FreedomRef>,
    /// Friction contacts (unknown tangential actions).
    pub friction: Vec<Friction>,
    /// Global passive-constraint indices that are unilateral (F ≥ 0), for the QP.
    pub unilateral: Vec<usize>,
    /// Bounds (lower, upper) per actuator for the QP (±∞ when absent).
    pub bounds: Vec<(f64, f64)>,
    /// Resolution rule for indeterminate systems.
    pub redundancy: Redundancy,
}

impl StaticSpec {
    /// Unknown actuators only, minimum-effort resolution, no limits.
    pub fn actuators(actuators: Vec<FreedomRef>) -> Self {
        StaticSpec {
            bounds: vec![(f64::NEG_INFINITY, f64::INFINITY); actuators.len()],
            actuators,
            known: Vec::new(),
            friction: Vec::new(),
            unilateral: Vec::new(),
            redundancy: Redundancy::MinActuatorEffort,
        }
    }
}

/// Result of a static solve. Action magnitudes are actions of tail on head along the unit
/// wrenches of `Network` (N or N·m).
#[derive(Debug, Clone)]
pub struct Statics {
    /// Passive reactions by global constraint index.
    pub reactions: Vec<f64>,
    /// Actuator efforts, in the order of `StaticSpec::actuators`.
    pub actuators: Vec<f64>,
    /// Friction (tangential) actions, in the order of `StaticSpec::friction`.
    pub friction: Vec<f64>,
    /// Rank of the unknowns' columns of \[ÂN\].
    pub rank: usize,
    /// The rule used.
    pub rule: Rule,
    /// Norm of the cut-set-law residual (N, N·m).
    pub residual: f64,
    /// Outcome.
    pub status: Status,
}

/// Static solver for a fixed choice of unknowns.
#[derive(Debug, Clone)]
pub struct StaticSolver {
    spec: StaticSpec,
    known_index: Vec<usize>,
    unknown_active: Vec<usize>,
    rows: usize,
    cols: usize,
    a: DMatrix<f64>,
    lu: Option<SparseLu>,
    node_rhs: Vec<f64>,
    qr: Qr,
    qr2: Qr,
    null: DMatrix<f64>,
    null2: DMatrix<f64>,
    rhs: Vec<f64>,
    work: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
    col: Vec<f64>,
    out: Statics,
}

impl StaticSolver {
    /// A solver for `spec` on `net`'s topology.
    pub fn new(net: &Network, spec: StaticSpec) -> Self {
        let rows = LAMBDA * net.graph().cuts();
        let unknown_active: Vec<usize> = spec
            .actuators
            .iter()
            .chain(spec.friction.iter().map(|f| &f.freedom))
            .map(|&r| net.freedom_index(r))
            .collect();
        let known_index = spec.known.iter().map(|&r| net.freedom_index(r)).collect();
        let cols = net.constraint_count() + unknown_active.len();
        let big = rows.max(cols).max(1);
        let lu = node_lu(net, &unknown_active);
        StaticSolver {
            lu,
            node_rhs: vec![0.0; rows.max(1)],
            known_index,
            unknown_active,
            rows,
            cols,
            a: DMatrix::zeros(rows.max(1), cols.max(1)),
            qr: Qr::new(rows, cols),
            qr2: Qr::new(big, cols),
            null: DMatrix::zeros(cols.max(1), cols.max(1)),
            null2: DMatrix::zeros(cols.max(1), cols.max(1)),
            rhs: vec![0.0; big],
            work: vec![0.0; big],
            x: vec![0.0; cols.max(1)],
            z: vec![0.0; big],
            col: vec![0.0; big],
            out: Statics {
                reactions: vec![0.0; net.constraint_count()],
                actuators: vec![0.0; spec.actuators.len()],
                friction: vec![0.0; spec.friction.len()],
                rank: 0,
                rule: Rule::Determinate,
                residual: 0.0,
                status: Status::Ok,
            },
            spec,
        }
    }

    /// The specification.
    pub fn spec(&self) -> &StaticSpec {
        &self.spec
    }

    /// Solve the cut-set law with `known` active efforts (order of `StaticSpec::known`) and
    /// external `loads`.
    pub fn solve(&mut self, net: &Network, known: &[f64], loads: &[Load]) -> &Statics {
        // Limits and contacts must be checked even when equilibrium alone fixes the answer.
        let constrained = self.spec.redundancy == Redundancy::ConstrainedQp;
        if !constrained && self.solve_fast(net, known, loads) {
            return &self.out;
        }
        self.solve_ranked(net, known, loads)
    }

    /// The determinate case through the fixed-pivot LU of the per-body equilibrium form
    /// (the same equations as the cut-set law: [Q] is the tree part's inverse times the
    /// incidence, so both have the same solutions). False when that path does not apply.
    fn solve_fast(&mut self, net: &Network, known: &[f64], loads: &[Load]) -> bool {
        let Some(lu) = &mut self.lu else {
            return false;
        };
        let n = self.cols;
        let w = lu.values_mut();
        w.fill(0.0);
        node_entries(net, &self.unknown_active, |i, j, v| w[i * n + j] += v);
        let b = &mut self.node_rhs;
        b.fill(0.0);
        let mut put = |body: usize, wrench: &Wrench, sign: f64| {
            if body > 0 {
                for r in 0..LAMBDA {
                    b[LAMBDA * (body - 1) + r] -= sign * wrench.0[r];
                }
            }
        };
        for (&f, &value) in self.known_index.iter().zip(known) {
            let c = net.coupling_of_freedom(f);
            let (t, h) = net.graph().edges[c];
            let wr = net.active_wrench(f);
            put(h, &wr, value);
            put(t, &wr, -value);
        }
        for load in loads {
            put(load.body, &load.wrench, 1.0);
        }
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !lu.factor() {
            return false;
        }
        let leftover = lu.solve(b, &mut self.x);
        if leftover > RESIDUAL_TOL * b_norm.max(f64::MIN_POSITIVE) {
            return false;
        }
        self.out.rank = n;
        self.out.rule = Rule::Determinate;
        self.out.status = Status::Ok;
        self.out.residual = leftover;
        self.copy_out(net.constraint_count());
        true
    }

    fn copy_out(&mut self, np: usize) {
        let n = self.cols;
        self.out.reactions.copy_from_slice(&self.x[..np]);
        let na = self.spec.actuators.len();
        self.out.actuators.copy_from_slice(&self.x[np..np + na]);
        self.out.friction.copy_from_slice(&self.x[np + na..n]);
    }

    /// The general path, always taken when the fast one does not apply: rank-revealing QR of
    /// the cut-set law \[ÂN\], then the redundancy rule.
    pub fn solve_ranked(&mut self, net: &Network, known: &[f64], loads: &[Load]) -> &Statics {
        let (m, n) = (self.rows, self.cols);
        let np = net.constraint_count();
        // Unknown columns: passive constraints, then actuators and friction.
        let mut w = [Wrench::default(); LAMBDA];
        for c in 0..net.couplings().len() {
            let count = net.constraint_wrenches(c, &mut w);
            let first = net.constraints_of(c).start;
            for (j, wj) in w.iter().enumerate().take(count) {
                net.put_action_column(&mut self.a, first + j, c, wj);
            }
        }
        for (k, &f) in self.unknown_active.iter().enumerate() {
            let c = net.coupling_of_freedom(f);
            net.put_action_column(&mut self.a, np + k, c, &net.active_wrench(f));
        }
        // Right-hand side: minus the known actions and loads.
        self.rhs[..m].fill(0.0);
        let q = &net.graph().q;
        for (&f, &value) in self.known_index.iter().zip(known) {
            let c = net.coupling_of_freedom(f);
            let wr = net.active_wrench(f);
            for i in 0..net.graph().cuts() {
                for r in 0..LAMBDA {
                    self.rhs[LAMBDA * i + r] -= q[(i, c)] * wr.0[r] * value;
                }
            }
        }
        for load in loads {
            for i in 0..net.graph().cuts() {
                let s = net.cut_entry(i, 0, load.body);
                for r in 0..LAMBDA {
                    self.rhs[LAMBDA * i + r] -= s * load.wrench.0[r];
                }
            }
        }
        let rhs_norm = self.rhs[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
        self.col[..m].copy_from_slice(&self.rhs[..m]);
        self.qr
            .matrix_mut()
            .view_mut((0, 0), (m, n))
            .copy_from(&self.a.view((0, 0), (m, n)));
        self.qr.factor(m, n);
        let rank = self.qr.rank();
        let residual = self.qr.solve_basic(&mut self.rhs, &mut self.x);
        self.out.rank = rank;
        self.out.status = Status::Ok;
        self.out.rule = Rule::Determinate;
        let scale = rhs_norm.max(f64::MIN_POSITIVE);
        if residual > RESIDUAL_TOL * scale {
            self.out.status = Status::Unbalanced {
                residual,
                reason: "the given loads are not in equilibrium: a free mobility carries load"
                    .to_string(),
            };
        } else if rank < n || self.spec.redundancy == Redundancy::ConstrainedQp {
            match self.spec.redundancy {
                Redundancy::ConstrainedQp => self.solve_qp(n, rank),
                Redundancy::MinActuatorEffort => self.min_norm(np, n - rank, true),
                Redundancy::MinAllActions => self.min_norm(np, n - rank, false),
            }
        }
        // Final residual on the original equations.
        let mut r2 = 0.0;
        for i in 0..m {
            let mut s = -self.col[i];
            for j in 0..n {
                s += self.a[(i, j)] * self.x[j];
            }
            r2 += s * s;
        }
        self.out.residual = r2.sqrt();
        self.copy_out(np);
        &self.out
    }

    /// x ← x0 + N z minimising the norm of the actuators (or of all unknowns), then the rest.
    fn min_norm(&mut self, np: usize, d: usize, actuators_only: bool) {
        let n = self.cols;
        for j in 0..d {
            self.qr.null_vector(j, &mut self.work, &mut self.z);
            for i in 0..n {
                self.null[(i, j)] = self.z[i];
            }
        }
        let na = self.spec.actuators.len();
        self.out.rule = if actuators_only {
            Rule::MinActuatorEffort
        } else {
            Rule::MinAllActions
        };
        let rows = if actuators_only { np..np + na } else { 0..n };
        let first = self.stage(rows, d, false);
        if first < d {
            // Passive reactions statics cannot fix: among the minimum-effort solutions take
            // the one of minimum norm (null directions of stage one, mapped through N).
            let d2 = d - first;
            for j in 0..d2 {
                self.qr2.null_vector(j, &mut self.work, &mut self.z);
                for i in 0..n {
                    self.null2[(i, j)] = (0..d).map(|k| self.null[(i, k)] * self.z[k]).sum();
                }
            }
            self.stage(0..n, d2, true);
            self.out.status = Status::Underdetermined {
                missing: d2,
                reason: "passive reactions are statically indeterminate; minimum-norm values \
                         reported"
                    .to_string(),
            };
        }
    }

    /// Minimise ‖x[rows] + (N z)[rows]‖ over z (d columns of the null basis, the second one
    /// when `second`), update x; returns the stage's rank (d minus the directions left free).
    fn stage(&mut self, rows: std::ops::Range<usize>, d: usize, second: bool) -> usize {
        let basis = if second { &self.null2 } else { &self.null };
        let len = rows.len();
        let g = self.qr2.matrix_mut();
        for (r, i) in rows.clone().enumerate() {
            for j in 0..d {
                g[(r, j)] = basis[(i, j)];
            }
            self.rhs[r] = -self.x[i];
        }
        self.qr2.factor(len, d);
        self.qr2.solve_basic(&mut self.rhs, &mut self.z);
        for i in 0..self.cols {
            let dx: f64 = (0..d).map(|j| basis[(i, j)] * self.z[j]).sum();
            self.x[i] += dx;
        }
        self.qr2.rank()
    }

    fn solve_qp(&mut self, n: usize, rank: usize) {
        let np = self.out.reactions.len();
        let na = self.spec.actuators.len();
        // Independent equations: the first `rank` rows of R·Pᵀ·S⁻¹ and of Qᵀ b.
        let mut eq_a = DMatrix::zeros(rank, n);
        let mut row = vec![0.0; n];
        for i in 0..rank {
            self.qr.reduced_row(i, &mut row);
            for j in 0..n {
                eq_a[(i, j)] = row[j];
            }
        }
        let mut qtb = self.col[..self.rows].to_vec();
        self.qr.apply_qt(&mut qtb);
        let mut weights = vec![0.0; n];
        weights[np..np + na].fill(1.0);
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for (k, &(lo, hi)) in self.spec.bounds.iter().enumerate() {
            if lo.is_finite() {
                lower.push((np + k, lo));
            }
            if hi.is_finite() {
                upper.push((np + k, hi));
            }
        }
        for &u in &self.spec.unilateral {
            lower.push((u, 0.0));
        }
        let cones = self
            .spec
            .friction
            .iter()
            .enumerate()
            .map(|(k, f)| SocPair {
                normal: f.normal,
                tangential: np + na + k,
                mu: f.mu,
            })
            .collect();
        let problem = Qp {
            weights,
            eq_a,
            eq_b: qtb[..rank].to_vec(),
            lower,
            upper,
            cones,
        };
        self.out.rule = Rule::ConstrainedQp;
        let (status, x) = qp::solve(&problem);
        match status {
            QpStatus::Solved => self.x[..n].copy_from_slice(&x),
            QpStatus::AlmostSolved => {
                self.x[..n].copy_from_slice(&x);
                self.out.status = Status::ReducedAccuracy {
                    reason: "clarabel: almost solved (reduced accuracy)".to_string(),
                };
            }
            QpStatus::Infeasible => {
                self.out.status = Status::Infeasible {
                    reason: "no actions satisfy equilibrium with the limits, contacts and \
                             friction cones"
                        .to_string(),
                };
            }
            QpStatus::Failed(why) => {
                self.out.status = Status::NotConverged {
                    iterations: 0,
                    error: f64::NAN,
                };
                let _ = why;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn pivoted_qr_solves_and_finds_null_space() {
        let mut rng = SplitMix64::new(7);
        for &(m, n, r) in &[(9, 9, 9), (9, 7, 7), (6, 9, 6), (9, 9, 7), (12, 10, 8)] {
            // A = L·R with inner dimension r gives rank r.
            let l = DMatrix::from_fn(m, r, |_, _| rng.uniform(-1.0, 1.0));
            let rr = DMatrix::from_fn(r, n, |_, _| rng.uniform(-1.0, 1.0) * 10.0);
            let mut a = &l * &rr;
            a.column_mut(0).scale_mut(1e3);
            let x_true = DMatrix::from_fn(n, 1, |_, _| rng.uniform(-1.0, 1.0));
            let b = &a * &x_true;
            let mut qr = Qr::new(m, n);
            qr.matrix_mut().copy_from(&a);
            qr.factor(m, n);
            assert_eq!(qr.rank(), r, "{m}x{n}");
            let mut bb: Vec<f64> = b.iter().copied().collect();
            let mut x = vec![0.0; n];
            let res = qr.solve_basic(&mut bb, &mut x);
            let ax = &a * DMatrix::from_column_slice(n, 1, &x);
            assert!((ax - &b).norm() < 1e-9 * b.norm(), "{m}x{n} residual {res}");
            let mut work = vec![0.0; m.max(n)];
            for j in 0..n - r {
                qr.null_vector(j, &mut work, &mut x);
                let an = &a * DMatrix::from_column_slice(n, 1, &x);
                assert!(an.norm() < 1e-9 * a.norm(), "{m}x{n} null {j}");
            }
        }
    }
}
