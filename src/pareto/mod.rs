//! Pareto sets: constrained dominance, non-dominated sorting, crowding distance and exact
//! hypervolume.
//!
//! Pure algorithms on objective vectors: nothing here knows about vehicles, studies or files.
//! All objectives are **minimised**; a caller negates the ones it wants to maximise.
//!
//! Conventions shared by every function here:
//! - A [`Candidate`] is feasible when its `violation` is 0 and infeasible when it is > 0.
//!   Feasible candidates always rank before infeasible ones (Deb 2002).
//! - **Duplicates**: two candidates with identical objective vectors (and equal feasibility)
//!   neither dominate each other, so they share a rank and every copy stays on the front.
//!   `-0.0` and `0.0` are the same value.
//! - Objectives and violations must be finite: excluding NaN and ±∞ is the caller's job
//!   (checked by `debug_assert!`). A failed evaluation is passed as [`Candidate::failed`], i.e.
//!   infeasible with the largest violation, so it never enters a front.

mod crowding;
mod dominance;
mod hypervolume;
mod sort;

pub use crowding::crowding_distances;
pub use dominance::{Candidate, FAILED_VIOLATION, dominates, pareto_dominates};
pub use hypervolume::{hypervolume_2d, hypervolume_3d};
pub use sort::{fronts, nondominated_ranks, pareto_front};
