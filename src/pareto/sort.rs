//! Non-dominated sorting with feasibility first.

use std::cmp::Ordering;

use super::dominance::{Candidate, pareto_dominates};

/// Constrained non-domination rank of every candidate (0 = first front), in input order.
///
/// Feasible candidates take ranks 0..k by Pareto dominance; infeasible ones follow with
/// ranks k, k + 1, ... in increasing violation (equal violations share a rank). This is
/// exactly the layering of [`dominates`](super::dominates). Works for any number of
/// objectives; identical objective vectors share a rank (see the module docs).
///
/// Algorithm: candidates are sorted lexicographically by objectives, so a candidate can only
/// be dominated by one before it. For two objectives each front is then represented by its
/// last member and the front of a new point is found by binary search: O(n log n) (Jensen
/// 2003). For other counts each point is placed in the first front (binary search over fronts)
/// none of whose members dominates it (Zhang et al. 2015, ENS): O(m n²) in the worst case
/// like Deb's fast non-dominated sort, but with O(n) memory instead of Deb's O(n²) lists.
///
/// ```
/// use pushrod::pareto::{Candidate, nondominated_ranks};
/// let c = [
///     Candidate::feasible(vec![1.0, 4.0]),
///     Candidate::feasible(vec![2.0, 5.0]), // dominated by the first
///     Candidate::feasible(vec![3.0, 1.0]),
///     Candidate { objectives: vec![0.0, 0.0], violation: 2.0 },
/// ];
/// assert_eq!(nondominated_ranks(&c), vec![0, 1, 0, 2]);
/// ```
///
/// # References
/// - K. Deb et al., "A fast and elitist multiobjective genetic algorithm: NSGA-II", IEEE TEC
///   6(2), 2002.
/// - M. T. Jensen, "Reducing the run-time complexity of multiobjective EAs: the NSGA-II and
///   other algorithms", IEEE TEC 7(5), 2003.
/// - X. Zhang, Y. Tian, R. Cheng, Y. Jin, "An efficient approach to nondominated sorting for
///   evolutionary multiobjective optimization", IEEE TEC 19(2), 2015.
pub fn nondominated_ranks(c: &[Candidate]) -> Vec<usize> {
    for candidate in c {
        candidate.debug_check();
    }
    debug_assert!(
        c.windows(2)
            .all(|w| w[0].objectives.len() == w[1].objectives.len()),
        "all candidates must have the same number of objectives"
    );
    let (feasible, mut infeasible): (Vec<usize>, Vec<usize>) =
        (0..c.len()).partition(|&i| c[i].is_feasible());
    let mut ranks = vec![0; c.len()];
    let n_fronts = pareto_ranks(c, &feasible, &mut ranks);

    infeasible.sort_by(|&a, &b| c[a].violation.total_cmp(&c[b].violation));
    let mut rank = n_fronts;
    for (k, &i) in infeasible.iter().enumerate() {
        if k > 0 && c[i].violation > c[infeasible[k - 1]].violation {
            rank += 1;
        }
        ranks[i] = rank;
    }
    ranks
}

/// The candidates grouped by [`nondominated_ranks`]: `fronts(c)[r]` lists, in input order,
/// the indices of rank `r`.
///
/// ```
/// use pushrod::pareto::{Candidate, fronts};
/// let c = [[2.0, 2.0], [1.0, 1.0], [0.0, 3.0]].map(|f| Candidate::feasible(f.to_vec()));
/// assert_eq!(fronts(&c), vec![vec![1, 2], vec![0]]);
/// ```
pub fn fronts(c: &[Candidate]) -> Vec<Vec<usize>> {
    let ranks = nondominated_ranks(c);
    let mut fronts = vec![Vec::new(); ranks.iter().max().map_or(0, |r| r + 1)];
    for (i, &r) in ranks.iter().enumerate() {
        fronts[r].push(i);
    }
    fronts
}

/// Indices, in input order, of the feasible candidates that no other candidate dominates.
/// Infeasible and failed candidates never enter the front; with no feasible candidate the
/// front is empty. All copies of a duplicated front point are members.
///
/// ```
/// use pushrod::pareto::{Candidate, pareto_front};
/// let c = [
///     Candidate::feasible(vec![1.0, 1.0]),
///     Candidate::feasible(vec![2.0, 2.0]),
///     Candidate::feasible(vec![1.0, 1.0]), // a duplicate: stays on the front
///     Candidate { objectives: vec![0.0, 0.0], violation: 0.5 },
/// ];
/// assert_eq!(pareto_front(&c), vec![0, 2]);
/// ```
pub fn pareto_front(c: &[Candidate]) -> Vec<usize> {
    let ranks = nondominated_ranks(c);
    (0..c.len())
        .filter(|&i| ranks[i] == 0 && c[i].is_feasible())
        .collect()
}

/// `-0.0` and `0.0` compare equal under `<=`, so they must also sort together.
fn key(x: f64) -> f64 {
    x + 0.0
}

fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| key(*x).total_cmp(&key(*y)))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// Pareto ranks of the (feasible) candidates `subset`, written into `ranks`; returns the
/// number of fronts.
fn pareto_ranks(c: &[Candidate], subset: &[usize], ranks: &mut [usize]) -> usize {
    let mut order = subset.to_vec();
    order.sort_by(|&a, &b| lexicographic(&c[a].objectives, &c[b].objectives));
    if order.first().is_some_and(|&i| c[i].objectives.len() == 2) {
        // The last point added to a front has the smallest f2 of that front (and among equal
        // f2 the largest f1); a front dominates the new point p iff its last point does, and
        // that predicate holds for a prefix of the fronts.
        let mut last: Vec<[f64; 2]> = Vec::new();
        for &i in &order {
            let p = [c[i].objectives[0], c[i].objectives[1]];
            let r = last.partition_point(|q| q[1] < p[1] || (q[1] == p[1] && q[0] < p[0]));
            if r == last.len() {
                last.push(p);
            } else {
                last[r] = p;
            }
            ranks[i] = r;
        }
        last.len()
    } else {
        // If some member of front k + 1 dominates p, so does some member of front k
        // (transitivity), so the dominating fronts are a prefix.
        let mut fronts: Vec<Vec<usize>> = Vec::new();
        for &i in &order {
            let p = &c[i].objectives;
            let r = fronts.partition_point(|front| {
                front
                    .iter()
                    .rev()
                    .any(|&q| pareto_dominates(&c[q].objectives, p))
            });
            if r == fronts.len() {
                fronts.push(vec![i]);
            } else {
                fronts[r].push(i);
            }
            ranks[i] = r;
        }
        fronts.len()
    }
}
