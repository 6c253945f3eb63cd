//! Rank, mobility and degree of constraint at the current pose, and a primary/secondary
//! partition of the freedoms.

use nalgebra::DMatrix;

use super::network::Network;
use super::qr::Qr;
use super::statics::{Load, StaticSpec};
use crate::screw::LAMBDA;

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
    let mut primaries: Vec<usize> = qr.perm()[qr.rank()..m.ncols()].to_vec();
    primaries.sort_unstable();
    primaries
}

/// The ranks and counts of a mechanism at the current pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MobilityCounts {
    /// Rank of the motion matrix [M̂N].
    pub rank_motion: usize,
    /// Net mobility F − rank[M̂N].
    pub mobility: usize,
    /// Rank of \[ÂN\] with every action as a column: passive constraints, unknown actuator and
    /// friction actions, known efforts and loads.
    pub rank_action: usize,
    /// Degree of constraint: the number of those action columns minus `rank_action`.
    pub degree_of_constraint: usize,
}

/// Rank of [M̂N], mobility, rank of the full action matrix and degree of constraint of `net`
/// at its current pose, with the actions of `statics` and the external `loads`.
pub fn mobility_counts(net: &Network, statics: &StaticSpec, loads: &[Load]) -> MobilityCounts {
    let rank_motion = rank(&net.motion_matrix());
    let full = full_action_matrix(net, statics, loads);
    let rank_action = rank(&full);
    MobilityCounts {
        rank_motion,
        mobility: net.freedom_count() - rank_motion,
        rank_action,
        degree_of_constraint: full.ncols() - rank_action,
    }
}

/// [ÂN] with every action as a column: passive constraints, actuators, friction, known
/// efforts, loads.
fn full_action_matrix(net: &Network, statics: &StaticSpec, loads: &[Load]) -> DMatrix<f64> {
    let passive = net.action_matrix();
    let extra =
        statics.actuators.len() + statics.friction.len() + statics.known.len() + loads.len();
    let rows = LAMBDA * net.graph().cuts();
    let mut a = DMatrix::zeros(rows, passive.ncols() + extra);
    a.view_mut((0, 0), (rows, passive.ncols()))
        .copy_from(&passive);
    let mut col = passive.ncols();
    let friction = statics.friction.iter().map(|f| &f.freedom);
    for r in statics
        .actuators
        .iter()
        .chain(friction)
        .chain(&statics.known)
    {
        let f = net.freedom_index(*r);
        net.put_action_column(&mut a, col, r.coupling, &net.active_wrench(f));
        col += 1;
    }
    for load in loads {
        for i in 0..net.graph().cuts() {
            let s = net.cut_entry(i, 0, load.body);
            for r in 0..LAMBDA {
                a[(LAMBDA * i + r, col)] = s * load.wrench.0[r];
            }
        }
        col += 1;
    }
    a
}
