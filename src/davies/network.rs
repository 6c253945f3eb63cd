//! The network with its current geometry: freedoms (motion graph), passive constraints and
//! active actions (action graph), and the unit matrices [M̂N] and [ÂN].
//!
//! Freedoms are numbered coupling by coupling in series order; passive constraints likewise.
//! A revolute has two constraints (forces along u and v through its centre), a prismatic two
//! (the force normal to its direction through `at`, then a pure moment), a two-freedom
//! composite one (the wrench reciprocal to both freedoms, scaled to a unit force or moment:
//! along the normal k × d of its prismatic, or from its first revolute centre toward the
//! second, or a positive moment for two prismatics),
//! a three-freedom composite none. The active action on a revolute freedom is a pure moment
//! `[1; 0; 0]` (a torque); on a prismatic freedom a force along its direction through `at`.

use nalgebra::DMatrix;

use super::graph::{Coupling, Freedom, Graph, cut_sign};
use crate::screw::{LAMBDA, Twist, Wrench};

/// A freedom addressed by coupling index and position in the coupling's series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FreedomRef {
    /// Coupling index.
    pub coupling: usize,
    /// Freedom within the coupling (0 for simple couplings).
    pub freedom: usize,
}

/// A coupling network: fixed topology plus the geometry of the current pose.
#[derive(Debug, Clone)]
pub struct Network {
    graph: Graph,
    body_names: Vec<String>,
    couplings: Vec<Coupling>,
    freedom_offset: Vec<usize>,
    constraint_offset: Vec<usize>,
    n_freedoms: usize,
    n_constraints: usize,
}

impl Network {
    pub(crate) fn from_parts(
        graph: Graph,
        body_names: Vec<String>,
        couplings: Vec<Coupling>,
    ) -> Self {
        let mut freedom_offset = Vec::with_capacity(couplings.len() + 1);
        let mut constraint_offset = Vec::with_capacity(couplings.len() + 1);
        let (mut f, mut c) = (0, 0);
        for coupling in &couplings {
            freedom_offset.push(f);
            constraint_offset.push(c);
            f += coupling.freedoms.len();
            c += LAMBDA - coupling.freedoms.len();
        }
        freedom_offset.push(f);
        constraint_offset.push(c);
        Network {
            graph,
            body_names,
            couplings,
            freedom_offset,
            constraint_offset,
            n_freedoms: f,
            n_constraints: c,
        }
    }

    /// The topology.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The couplings with their current geometry.
    pub fn couplings(&self) -> &[Coupling] {
        &self.couplings
    }

    /// Body names (index 0 is the ground).
    pub fn body_names(&self) -> &[String] {
        &self.body_names
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|b| b == name)
    }

    /// Index of a coupling by name.
    pub fn coupling_index(&self, name: &str) -> Option<usize> {
        self.couplings.iter().position(|c| c.name == name)
    }

    /// Total number of freedoms F.
    pub fn freedom_count(&self) -> usize {
        self.n_freedoms
    }

    /// Total number of passive constraints.
    pub fn constraint_count(&self) -> usize {
        self.n_constraints
    }

    /// Global index of a freedom.
    pub fn freedom_index(&self, r: FreedomRef) -> usize {
        self.freedom_offset[r.coupling] + r.freedom
    }

    /// Global index range of a coupling's freedoms.
    pub fn freedoms_of(&self, coupling: usize) -> std::ops::Range<usize> {
        self.freedom_offset[coupling]..self.freedom_offset[coupling + 1]
    }

    /// Global index range of a coupling's passive constraints.
    pub fn constraints_of(&self, coupling: usize) -> std::ops::Range<usize> {
        self.constraint_offset[coupling]..self.constraint_offset[coupling + 1]
    }

    /// Coupling owning global freedom `f`.
    pub fn coupling_of_freedom(&self, f: usize) -> usize {
        self.freedom_offset.partition_point(|&o| o <= f) - 1
    }

    /// Geometry of one freedom.
    pub fn freedom(&self, r: FreedomRef) -> Freedom {
        self.couplings[r.coupling].freedoms[r.freedom]
    }

    /// Replace the geometry of one freedom (same kind expected; the topology is unchanged).
    pub fn set_freedom(&mut self, r: FreedomRef, freedom: Freedom) {
        self.couplings[r.coupling].freedoms[r.freedom] = freedom;
    }

    /// Unit twist of global freedom `f`.
    pub fn unit_twist(&self, f: usize) -> Twist {
        let c = self.coupling_of_freedom(f);
        freedom_twist(&self.couplings[c].freedoms[f - self.freedom_offset[c]])
    }

    /// Unit wrench of the active action on global freedom `f`.
    pub fn active_wrench(&self, f: usize) -> Wrench {
        let c = self.coupling_of_freedom(f);
        match self.couplings[c].freedoms[f - self.freedom_offset[c]] {
            Freedom::Revolute { .. } => Wrench::moment(),
            Freedom::Prismatic { at, direction } => Wrench::force(at, direction),
        }
    }

    /// Unit wrenches of a coupling's passive constraints, written into `out`; returns how many.
    pub fn constraint_wrenches(&self, coupling: usize, out: &mut [Wrench; LAMBDA]) -> usize {
        let fr = &self.couplings[coupling].freedoms;
        match fr.as_slice() {
            [Freedom::Revolute { at }] => {
                out[0] = Wrench::force(*at, [1.0, 0.0]);
                out[1] = Wrench::force(*at, [0.0, 1.0]);
                2
            }
            [Freedom::Prismatic { at, direction }] => {
                out[0] = Wrench::force(*at, [-direction[1], direction[0]]);
                out[1] = Wrench::moment();
                2
            }
            [a, b] => {
                let w = freedom_twist(a).0.cross(&freedom_twist(b).0);
                let f = w[1].hypot(w[2]);
                let scale = if f > 1e-12 * w.norm() { f } else { w[0].abs() };
                // Orientation independent of the series order: along the normal k × d of the
                // first prismatic, else from the first revolute centre toward the second.
                let reference = match (a, b) {
                    (Freedom::Prismatic { direction: d, .. }, _)
                    | (_, Freedom::Prismatic { direction: d, .. }) => [-d[1], d[0]],
                    (Freedom::Revolute { at: p }, Freedom::Revolute { at: q }) => {
                        [q[0] - p[0], q[1] - p[1]]
                    }
                };
                let along = w[1] * reference[0] + w[2] * reference[1];
                let sign = if along < 0.0 || (f <= 1e-12 * w.norm() && w[0] < 0.0) {
                    -1.0
                } else {
                    1.0
                };
                out[0] = Wrench(if scale > 0.0 { w * (sign / scale) } else { w });
                1
            }
            _ => 0,
        }
    }

    /// Unit wrench of global passive constraint `k`.
    pub fn constraint_wrench(&self, k: usize) -> Wrench {
        let c = self.constraint_offset.partition_point(|&o| o <= k) - 1;
        let mut w = [Wrench::default(); LAMBDA];
        self.constraint_wrenches(c, &mut w);
        w[k - self.constraint_offset[c]]
    }

    /// Cut-set entry for an edge from `tail` to `head` (used for load edges from the ground).
    pub fn cut_entry(&self, cut: usize, tail: usize, head: usize) -> f64 {
        cut_sign(&self.graph.head_side[cut], tail, head)
    }

    /// Fill the network unit motion matrix [M̂N] (λν × F) into `out`.
    pub fn fill_motion_matrix(&self, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        for f in 0..self.n_freedoms {
            let c = self.coupling_of_freedom(f);
            let t = self.unit_twist(f);
            for i in 0..self.graph.circuits() {
                let s = self.graph.b[(i, c)];
                if s != 0.0 {
                    for r in 0..LAMBDA {
                        out[(LAMBDA * i + r, f)] = s * t.0[r];
                    }
                }
            }
        }
    }

    /// The network unit motion matrix [M̂N] (λν × F).
    pub fn motion_matrix(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(LAMBDA * self.graph.circuits(), self.n_freedoms);
        self.fill_motion_matrix(&mut m);
        m
    }

    /// The network unit action matrix \[ÂN\] (λk × C) of the passive constraints only.
    pub fn action_matrix(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(LAMBDA * self.graph.cuts(), self.n_constraints);
        let mut w = [Wrench::default(); LAMBDA];
        for c in 0..self.couplings.len() {
            let n = self.constraint_wrenches(c, &mut w);
            for (j, wj) in w.iter().enumerate().take(n) {
                self.put_action_column(&mut a, self.constraint_offset[c] + j, c, wj);
            }
        }
        a
    }

    /// Write `wrench` on coupling `c`'s edge, times [Q], into column `col` of `a`.
    pub(crate) fn put_action_column(&self, a: &mut DMatrix<f64>, col: usize, c: usize, w: &Wrench) {
        for i in 0..self.graph.cuts() {
            let s = self.graph.q[(i, c)];
            for r in 0..LAMBDA {
                a[(LAMBDA * i + r, col)] = s * w.0[r];
            }
        }
    }

    /// Absolute twist of `body` given all freedom magnitudes `phi` (tree path sum).
    pub fn body_twist(&self, body: usize, phi: &[f64]) -> Twist {
        let mut t = Twist::default();
        for &(e, s) in &self.graph.paths[body] {
            for f in self.freedoms_of(e) {
                t.0 += self.unit_twist(f).0 * (s * phi[f]);
            }
        }
        t
    }

    /// Length scale of the geometry (m): the largest coordinate magnitude, at least 1e-3.
    pub fn length_scale(&self) -> f64 {
        let mut l: f64 = 1e-3;
        for c in &self.couplings {
            for f in &c.freedoms {
                let at = match f {
                    Freedom::Revolute { at } | Freedom::Prismatic { at, .. } => at,
                };
                l = l.max(at[0].abs()).max(at[1].abs());
            }
        }
        l
    }
}

/// Unit twist of one freedom.
pub fn freedom_twist(f: &Freedom) -> Twist {
    match *f {
        Freedom::Revolute { at } => Twist::revolute(at),
        Freedom::Prismatic { direction, .. } => Twist::prismatic(direction),
    }
}
