//! Loop closure: positions kept exact while a mechanism is driven (docs/model.md, *Positions*).
//!
//! Each freedom carries a displacement q (rad or m) from the reference pose, at which the unit
//! screws ξ are recorded. A body's pose is the product of exponentials along its tree path
//! from the ground (P_b = Π exp(±ξ q)); a freedom's current geometry is its reference geometry
//! moved by the pose of the tail body and of the freedoms before it in its coupling. Each chord
//! closes a circuit: E = P_tail · G_chord · P_head⁻¹ must be the identity. Newton's method on
//! log(E) = 0, with the circuit rows of [M̂N] at the current pose as the Jacobian (primaries
//! held), drives the closure error below [`CLOSURE_TOL`].

use super::graph::Freedom;
use super::kinematics::{KinematicSolver, Kinematics, fill_secondary_columns};
use super::network::{FreedomRef, Network};
use super::qr::Qr;
use super::status::Status;
use crate::screw::{Displacement, LAMBDA, Twist};

/// Target closure error (m): the largest loop gap at a chord joint plus angle × length scale.
pub const CLOSURE_TOL: f64 = 1e-10;

/// Newton iterations allowed per correction.
pub const MAX_ITERATIONS: usize = 30;

/// Outcome of a position correction or drive.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosureReport {
    /// Newton iterations done (summed over the steps of a drive).
    pub iterations: usize,
    /// Final closure error (m).
    pub error: f64,
    /// Outcome.
    pub status: Status,
}

/// Position state and solver of a network driven through its primary freedoms.
#[derive(Debug, Clone)]
pub struct Closure {
    reference: Vec<Freedom>,
    q: Vec<f64>,
    poses: Vec<Displacement>,
    primaries: Vec<usize>,
    secondaries: Vec<usize>,
    velocity: KinematicSolver,
    qr: Qr,
    eps: Vec<f64>,
    dq: Vec<f64>,
    unit: Vec<f64>,
    scale: f64,
}

impl Closure {
    /// Record `net`'s current pose as the reference (q = 0) and drive it by `primaries`.
    pub fn new(net: &Network, primaries: &[FreedomRef]) -> Self {
        let reference: Vec<Freedom> = (0..net.couplings().len())
            .flat_map(|c| net.couplings()[c].freedoms.clone())
            .collect();
        let f = reference.len();
        let prim: Vec<usize> = primaries.iter().map(|&r| net.freedom_index(r)).collect();
        let secondaries: Vec<usize> = (0..f).filter(|j| !prim.contains(j)).collect();
        let rows = LAMBDA * net.graph().circuits();
        Closure {
            reference,
            q: vec![0.0; f],
            poses: vec![Displacement::IDENTITY; net.body_names().len()],
            velocity: KinematicSolver::new(net, primaries),
            qr: Qr::new(rows, secondaries.len()),
            eps: vec![0.0; rows.max(1)],
            dq: vec![0.0; secondaries.len().max(1)],
            unit: vec![1.0; primaries.len()],
            primaries: prim,
            secondaries,
            scale: net.length_scale(),
        }
    }

    /// Displacements q of all freedoms from the reference pose (rad or m).
    pub fn positions(&self) -> &[f64] {
        &self.q
    }

    /// Pose of `body` relative to the reference pose.
    pub fn body_pose(&self, body: usize) -> Displacement {
        self.poses[body]
    }

    /// Recompute body poses and write the current freedom geometry into `net`.
    pub fn update_geometry(&mut self, net: &mut Network) {
        let graph = net.graph();
        for b in 0..self.poses.len() {
            let mut p = Displacement::IDENTITY;
            for &(e, s) in &graph.paths[b] {
                let range = net.freedoms_of(e);
                if s > 0.0 {
                    for f in range {
                        p = p.then_after(&self.exp(f, 1.0));
                    }
                } else {
                    for f in range.rev() {
                        p = p.then_after(&self.exp(f, -1.0));
                    }
                }
            }
            self.poses[b] = p;
        }
        for c in 0..net.couplings().len() {
            let mut g = self.poses[net.couplings()[c].tail];
            for (k, f) in net.freedoms_of(c).enumerate() {
                let moved = match self.reference[f] {
                    Freedom::Revolute { at } => Freedom::Revolute { at: g.apply(at) },
                    Freedom::Prismatic { at, direction } => Freedom::Prismatic {
                        at: g.apply(at),
                        direction: g.rotate(direction),
                    },
                };
                net.set_freedom(
                    FreedomRef {
                        coupling: c,
                        freedom: k,
                    },
                    moved,
                );
                g = g.then_after(&self.exp(f, 1.0));
            }
        }
    }

    fn exp(&self, f: usize, sign: f64) -> Displacement {
        let t = match self.reference[f] {
            Freedom::Revolute { at } => Twist::revolute(at),
            Freedom::Prismatic { direction, .. } => Twist::prismatic(direction),
        };
        Displacement::exp(&t.scaled(sign * self.q[f]))
    }

    /// Fill the circuit errors log(E) into `self.eps`; returns the closure error (m).
    fn circuit_errors(&mut self, net: &Network) -> f64 {
        let graph = net.graph();
        let mut worst: f64 = 0.0;
        for (i, &chord) in graph.chords.iter().enumerate() {
            let (t, h) = graph.edges[chord];
            let mut e = self.poses[t];
            for f in net.freedoms_of(chord) {
                e = e.then_after(&self.exp(f, 1.0));
            }
            let e = e.then_after(&self.poses[h].inverse());
            let first = FreedomRef {
                coupling: chord,
                freedom: 0,
            };
            let p = match net.freedom(first) {
                Freedom::Revolute { at } | Freedom::Prismatic { at, .. } => at,
            };
            let moved = e.apply(p);
            let gap = (moved[0] - p[0]).hypot(moved[1] - p[1]) + e.angle().abs() * self.scale;
            worst = worst.max(gap);
            let log = e.log();
            for r in 0..LAMBDA {
                self.eps[LAMBDA * i + r] = log.0[r];
            }
        }
        worst
    }

    /// Current closure error (m), after `update_geometry`.
    pub fn closure_error(&mut self, net: &Network) -> f64 {
        self.circuit_errors(net)
    }

    /// Newton-correct the secondary positions with the primaries held.
    pub fn correct(&mut self, net: &mut Network) -> ClosureReport {
        self.update_geometry(net);
        let rows = LAMBDA * net.graph().circuits();
        let mut error = self.circuit_errors(net);
        for iteration in 0..MAX_ITERATIONS {
            if error < CLOSURE_TOL {
                return ClosureReport {
                    iterations: iteration,
                    error,
                    status: Status::Ok,
                };
            }
            fill_secondary_columns(net, &self.secondaries, self.qr.matrix_mut());
            self.qr.factor(rows, self.secondaries.len());
            for v in &mut self.eps[..rows] {
                *v = -*v;
            }
            self.qr.solve_basic(&mut self.eps, &mut self.dq);
            for (k, &f) in self.secondaries.iter().enumerate() {
                self.q[f] += self.dq[k];
            }
            self.update_geometry(net);
            let next = self.circuit_errors(net);
            if !next.is_finite() || (iteration > 5 && next > error) {
                return ClosureReport {
                    iterations: iteration + 1,
                    error: next,
                    status: Status::Singular {
                        reason: "loop closure diverges: the pose is out of reach or at a toggle"
                            .to_string(),
                    },
                };
            }
            error = next;
        }
        if error < CLOSURE_TOL {
            return ClosureReport {
                iterations: MAX_ITERATIONS,
                error,
                status: Status::Ok,
            };
        }
        ClosureReport {
            iterations: MAX_ITERATIONS,
            error,
            status: Status::NotConverged {
                iterations: MAX_ITERATIONS,
                error,
            },
        }
    }

    /// One explicit Euler step: primaries advance by `delta`, every freedom by the velocity
    /// solution for those rates over unit time. Positions drift off closure without
    /// [`Closure::correct`].
    pub fn euler_step(&mut self, net: &mut Network, delta: &[f64]) -> Status {
        let sol: &Kinematics = self.velocity.solve(net, delta);
        let status = sol.status.clone();
        for (q, phi) in self.q.iter_mut().zip(&sol.phi) {
            *q += phi;
        }
        self.update_geometry(net);
        status
    }

    /// Drive the primaries by `total` in `steps` equal steps, correcting after each step when
    /// `correct` is set. Stops at the first non-`Ok` status.
    pub fn drive(
        &mut self,
        net: &mut Network,
        total: &[f64],
        steps: usize,
        correct: bool,
    ) -> ClosureReport {
        for (u, t) in self.unit.iter_mut().zip(total) {
            *u = t / steps.max(1) as f64;
        }
        let delta = std::mem::take(&mut self.unit);
        let mut report = ClosureReport {
            iterations: 0,
            error: 0.0,
            status: Status::Ok,
        };
        for _ in 0..steps {
            let status = self.euler_step(net, &delta);
            if !status.is_ok() {
                report.status = status;
                break;
            }
            if correct {
                let r = self.correct(net);
                report.iterations += r.iterations;
                report.error = r.error;
                if !r.status.is_ok() {
                    report.status = r.status;
                    break;
                }
            } else {
                report.error = self.circuit_errors(net);
            }
        }
        self.unit = delta;
        report
    }

    /// Drive the primaries to the displacements `targets` (rad or m from the reference pose,
    /// order of the primaries) in `steps` corrected steps.
    pub fn move_to(&mut self, net: &mut Network, targets: &[f64], steps: usize) -> ClosureReport {
        let total: Vec<f64> = self
            .primaries
            .iter()
            .zip(targets)
            .map(|(&f, &t)| t - self.q[f])
            .collect();
        self.drive(net, &total, steps, true)
    }

    /// Current position (m) of the point of `body` that was at `reference` in the reference pose.
    pub fn point_position(&self, body: usize, reference: [f64; 2]) -> [f64; 2] {
        self.poses[body].apply(reference)
    }

    /// Indices of the primary freedoms.
    pub fn primaries(&self) -> &[usize] {
        &self.primaries
    }
}
