//! The Davies method (Kirchhoff–Davies network analysis, MODEL.md §2) for planar mechanisms.
//!
//! Build a [`Network`] with [`NetworkBuilder`] (in code or from a mechanism file), then
//! solve velocities with [`KinematicSolver`], actions with [`StaticSolver`], and positions
//! with [`closure::Closure`]. Topology and storage are fixed at construction; each solve
//! only refills numbers from the current geometry.

pub mod closure;
mod graph;
pub mod mechanism;
mod network;
mod solve;
mod sparse;

pub use closure::{Closure, ClosureReport};
pub use graph::{Coupling, Freedom, Graph, NetworkBuilder};
pub use network::{FreedomRef, Network, freedom_twist};
pub use solve::{
    Friction, KinematicSolver, Kinematics, Load, Redundancy, Rule, StaticSolver, StaticSpec,
    Statics, Status, mobility, primary_candidates, rank,
};
