//! Exact hypervolume (Lebesgue measure of the dominated region) in two and three
//! objectives.

/// Area dominated by `points` and bounded by `reference` (minimisation): the measure of the
/// union of the boxes `[p, reference]`. Points that do not strictly dominate the reference
/// in both coordinates contribute nothing; dominated points and duplicates are harmless.
///
/// Sweep: sort by f1; each point that lowers the running minimum of f2 adds the strip
/// `(r1 − p1)·(f2_min − p2)`. O(n log n), exact up to rounding.
///
/// ```
/// use pushrod::pareto::hypervolume_2d;
/// // boxes [1,4]×[3,4] (area 3) and [2,4]×[1,4] (area 6) overlap in [2,4]×[3,4] (area 2)
/// assert_eq!(hypervolume_2d(&[[1.0, 3.0], [2.0, 1.0]], [4.0, 4.0]), 7.0);
/// ```
///
/// # References
/// E. Zitzler, L. Thiele, "Multiobjective evolutionary algorithms: a comparative case study
/// and the strength Pareto approach", IEEE TEC 3(4), 1999 (the S metric).
pub fn hypervolume_2d(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut inside = strictly_inside(points, reference);
    inside.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut f2_min = reference[1];
    for p in inside {
        if p[1] < f2_min {
            area += (reference[0] - p[0]) * (f2_min - p[1]);
            f2_min = p[1];
        }
    }
    area
}

/// Volume dominated by `points` and bounded by `reference` (minimisation), exactly.
///
/// Sweep over the third objective: points are inserted in increasing f3 into a 2-D
/// non-dominated staircase of (f1, f2); between consecutive f3 levels the dominated volume
/// is the staircase area times the slab thickness. O(n²) time, O(n) memory, which is ample
/// for fronts of a few thousand points.
///
/// ```
/// use pushrod::pareto::hypervolume_3d;
/// // two unit-cornered boxes: [0,2]×[0,2]×[1,2] (volume 4) and [1,2]×[1,2]×[0,2] (volume 2)
/// // overlap in [1,2]×[1,2]×[1,2] (volume 1): 4 + 2 − 1 = 5
/// let v = hypervolume_3d(&[[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]], [2.0, 2.0, 2.0]);
/// assert_eq!(v, 5.0);
/// ```
///
/// # References
/// C. M. Fonseca, L. Paquete, M. López-Ibáñez, "An improved dimension-sweep algorithm for the
/// hypervolume indicator", IEEE CEC 2006 (the same sweep, with a balanced tree for
/// O(n log n)).
pub fn hypervolume_3d(points: &[[f64; 3]], reference: [f64; 3]) -> f64 {
    let mut inside = strictly_inside(points, reference);
    inside.sort_by(|a, b| a[2].total_cmp(&b[2]));
    // Staircase: sorted by f1 ascending with f2 strictly descending.
    let mut stairs: Vec<[f64; 2]> = Vec::new();
    let mut volume = 0.0;
    for (k, p) in inside.iter().enumerate() {
        insert_stair(&mut stairs, [p[0], p[1]]);
        let next_level = inside.get(k + 1).map_or(reference[2], |q| q[2]);
        if next_level > p[2] {
            volume += staircase_area(&stairs, [reference[0], reference[1]]) * (next_level - p[2]);
        }
    }
    volume
}

/// The points that strictly dominate the reference point (the others bound no volume).
fn strictly_inside<const D: usize>(points: &[[f64; D]], reference: [f64; D]) -> Vec<[f64; D]> {
    debug_assert!(
        points
            .iter()
            .flatten()
            .chain(&reference)
            .all(|x| x.is_finite()),
        "hypervolume needs finite coordinates"
    );
    points
        .iter()
        .copied()
        .filter(|p| p.iter().zip(&reference).all(|(x, r)| x < r))
        .collect()
}

/// Insert `p` into a staircase (f1 ascending, f2 strictly descending), dropping the points
/// it weakly dominates; a point that is weakly dominated changes nothing.
fn insert_stair(stairs: &mut Vec<[f64; 2]>, p: [f64; 2]) {
    // first step with f1 > p1; the step before it (if any) has the smallest f2 among f1 <= p1
    let at = stairs.partition_point(|q| q[0] <= p[0]);
    if at > 0 && stairs[at - 1][1] <= p[1] {
        return;
    }
    // steps from `start` with f2 >= p2 are weakly dominated by p
    let start = if at > 0 && stairs[at - 1][0] == p[0] {
        at - 1
    } else {
        at
    };
    let end = start + stairs[start..].partition_point(|q| q[1] >= p[1]);
    stairs.splice(start..end, [p]);
}

fn staircase_area(stairs: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut area = 0.0;
    for (k, s) in stairs.iter().enumerate() {
        let right = stairs.get(k + 1).map_or(reference[0], |q| q[0]);
        area += (right - s[0]) * (reference[1] - s[1]);
    }
    area
}
