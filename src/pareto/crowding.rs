//! Crowding distance (Deb 2002).

use super::dominance::Candidate;

/// Crowding distance of each of `members` (indices into `c`, usually one front), in the
/// order of `members`.
///
/// For every objective the members are sorted by value; the two extremes get `+∞` and each
/// other member adds `(f[next] − f[prev]) / (f_max − f_min)`. An objective on which all
/// members are equal adds nothing (it would divide by zero), so a front of duplicates has
/// distance 0 everywhere but where another objective spreads it. Fronts of one or two
/// members are all `+∞`. Equal values are ordered by candidate index, so the result does not
/// depend on the order of `members`.
///
/// ```
/// use pushrod::pareto::{Candidate, crowding_distances};
/// let c = [[0.0, 4.0], [1.0, 2.0], [4.0, 0.0]].map(|f| Candidate::feasible(f.to_vec()));
/// let d = crowding_distances(&c, &[0, 1, 2]);
/// // middle point: (4 − 0)/4 + (4 − 0)/4 = 2
/// assert_eq!(d, vec![f64::INFINITY, 2.0, f64::INFINITY]);
/// ```
///
/// # References
/// K. Deb et al., "A fast and elitist multiobjective genetic algorithm: NSGA-II", IEEE TEC
/// 6(2), 2002, section III-B.
pub fn crowding_distances(c: &[Candidate], members: &[usize]) -> Vec<f64> {
    let n = members.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let n_objectives = c[members[0]].objectives.len();
    let mut distance = vec![0.0; n];
    let mut order: Vec<usize> = (0..n).collect();
    for m in 0..n_objectives {
        let f = |k: usize| c[members[k]].objectives[m];
        order.sort_by(|&a, &b| f(a).total_cmp(&f(b)).then(members[a].cmp(&members[b])));
        let (lo, hi) = (f(order[0]), f(order[n - 1]));
        let range = hi - lo;
        if range <= 0.0 {
            continue;
        }
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        for w in order.windows(3) {
            distance[w[1]] += (f(w[2]) - f(w[0])) / range;
        }
    }
    distance
}
