//! The Davies method (Kirchhoff–Davies network analysis, docs/model.md) for planar mechanisms.
//!
//! Build a [`Network`] with [`NetworkBuilder`] (in code, or from a mechanism file through
//! `crate::mechanism`), then solve velocities with [`KinematicSolver`], actions with
//! [`StaticSolver`], and positions with [`closure::Closure`]. Topology and storage are fixed at
//! construction; each solve only refills numbers from the current geometry.
//!
//! The engine depends only on `screw`, `qp` (the constrained static solve) and `error`
//! (network construction errors). Files: `graph` (topology), `network` (geometry and the unit
//! matrices), `qr` (rank-revealing pivoted QR), `sparse` (fixed-pivot LU), `mobility` (rank,
//! mobility, degree of constraint), `kinematics` (velocity solve), `statics` (static solve,
//! redundancy rules, constrained QP), `closure` (positions), `status` (solve outcomes).

pub mod closure;
mod graph;
mod kinematics;
mod mobility;
mod network;
mod qr;
mod sparse;
mod statics;
mod status;
#[cfg(test)]
mod testing;

pub use closure::{Closure, ClosureReport};
pub use graph::{Coupling, Freedom, Graph, NetworkBuilder};
pub use kinematics::{KinematicSolver, Kinematics};
pub use mobility::{MobilityCounts, mobility, mobility_counts, primary_candidates, rank};
pub use network::{FreedomRef, Network, freedom_twist};
pub use statics::{Friction, Load, Redundancy, Rule, StaticSolver, StaticSpec, Statics};
pub use status::Status;
