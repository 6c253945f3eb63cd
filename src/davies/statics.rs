//! The static solve: the cut-set law [ÂN]·Ψ = 0 for the unknown actions, given known efforts
//! and external loads, and the explicit resolution of static indeterminacy.
//!
//! The determinate case goes through a fixed-pivot sparse LU of the per-body equilibrium form;
//! everything else through the rank-revealing QR of [ÂN], then the [`Redundancy`] rule:
//! minimum-norm efforts (a second QR stage for the passive reactions statics cannot fix), or
//! the constrained QP of [`crate::qp`] (bounds, unilateral contacts, friction cones). Storage
//! is allocated when the solver is built; a solve allocates nothing except on the QP path.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use nalgebra::DMatrix;

use super::network::{FreedomRef, Network};
use super::qr::{Qr, RESIDUAL_TOL};
use super::sparse::SparseLu;
use super::status::Status;
use crate::qp::{self, Qp, QpStatus, SocPair};
use crate::screw::{LAMBDA, Wrench};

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
    /// so that the limits are checked). When infeasible ([`Status::Infeasible`]) or when the
    /// solver fails ([`Status::SolverFailed`], with clarabel's reason), the values reported
    /// are the rank-revealing least-squares solution without limits.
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
            QpStatus::Failed(reason) => self.out.status = Status::SolverFailed { reason },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::graph::NetworkBuilder;
    use super::*;

    /// A block on a flat contact (prismatic along x), an actuator and friction on the slide,
    /// the contact unilateral, resolved by the constrained QP.
    fn block(mu: f64, bound: f64) -> (Network, StaticSolver) {
        let net = NetworkBuilder::new()
            .body("ground")
            .body("block")
            .prismatic("slide", "ground", "block", [0.0, 0.0], [1.0, 0.0])
            .build()
            .expect("a valid network");
        let slide = FreedomRef {
            coupling: 0,
            freedom: 0,
        };
        let normal = net.constraints_of(0).start;
        let mut spec = StaticSpec::actuators(vec![slide]);
        spec.bounds = vec![(-bound, bound)];
        spec.friction = vec![Friction {
            freedom: slide,
            normal,
            mu,
        }];
        spec.unilateral = vec![normal];
        spec.redundancy = Redundancy::ConstrainedQp;
        let st = StaticSolver::new(&net, spec);
        (net, st)
    }

    /// Issue 9: a clarabel failure used to become `NotConverged { iterations: 0, error: NaN }`,
    /// losing clarabel's reason. A NaN friction coefficient reaches clarabel (the mechanism
    /// file validator refuses it, the library does not) and ends in a numerical error.
    #[test]
    fn issue_9_a_failed_constrained_qp_keeps_the_solver_reason() {
        let (net, mut st) = block(f64::NAN, 1e6);
        let s = st.solve(&net, &[], &[Load::force(1, [0.0, 0.0], [90.0, -100.0])]);
        assert_eq!(s.rule, Rule::ConstrainedQp);
        assert_eq!(
            s.status,
            Status::SolverFailed {
                reason: "clarabel: NumericalError".to_string()
            }
        );
        assert_eq!(s.status.name(), "solver_failed");
        assert_eq!(s.status.message(), "clarabel: NumericalError");
        // The values reported are the least-squares solution without limits.
        assert!(s.residual < 1e-9 * 100.0, "residual {}", s.residual);
        assert!((s.reactions[0] - 100.0).abs() < 1e-9, "{:?}", s.reactions);
    }

    /// An infeasible constrained QP (the actuator bound is too small for the push that
    /// friction cannot hold) reports infeasibility with its reason, not a solver failure.
    #[test]
    fn an_infeasible_constrained_qp_reports_why() {
        let (net, mut st) = block(0.6, 10.0);
        let s = st.solve(&net, &[], &[Load::force(1, [0.0, 0.0], [200.0, -100.0])]);
        assert_eq!(s.status.name(), "infeasible");
        assert_eq!(
            s.status.message(),
            "no actions satisfy equilibrium with the limits, contacts and friction cones"
        );
    }
}
