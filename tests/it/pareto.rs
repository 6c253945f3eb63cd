//! Pareto sets: dominance, ranks, fronts, crowding and hypervolume against brute-force and
//! hand-computed truths.

use proptest::prelude::*;
use pushrod::pareto::{
    Candidate, crowding_distances, dominates, fronts, hypervolume_2d, hypervolume_3d,
    nondominated_ranks, pareto_dominates, pareto_front,
};
use pushrod::rng::SplitMix64;

fn feasible(points: &[&[f64]]) -> Vec<Candidate> {
    points
        .iter()
        .map(|p| Candidate::feasible(p.to_vec()))
        .collect()
}

/// Reference layering straight from the definition: peel off, again and again, the
/// candidates that no remaining candidate dominates. O(n³), obviously right.
fn brute_force_ranks(c: &[Candidate]) -> Vec<usize> {
    let mut rank = vec![usize::MAX; c.len()];
    let mut r = 0;
    while rank.contains(&usize::MAX) {
        let layer: Vec<usize> = (0..c.len())
            .filter(|&i| rank[i] == usize::MAX)
            .filter(|&i| (0..c.len()).all(|j| rank[j] != usize::MAX || !dominates(&c[j], &c[i])))
            .collect();
        for i in layer {
            rank[i] = r;
        }
        r += 1;
    }
    rank
}

/// Volume of the union of the boxes [p, reference] by inclusion–exclusion: the
/// intersection of the boxes of a subset S is [max over S of p, reference].
fn inclusion_exclusion<const D: usize>(points: &[[f64; D]], reference: [f64; D]) -> f64 {
    let n = points.len();
    let mut total = 0.0;
    for subset in 1u32..(1 << n) {
        let mut corner = [f64::NEG_INFINITY; D];
        for (i, p) in points.iter().enumerate() {
            if subset & (1 << i) != 0 {
                for k in 0..D {
                    corner[k] = corner[k].max(p[k]);
                }
            }
        }
        let volume: f64 = (0..D)
            .map(|k| (reference[k] - corner[k]).max(0.0))
            .product();
        total += if subset.count_ones() % 2 == 1 {
            volume
        } else {
            -volume
        };
    }
    total
}

fn shuffled<T: Clone>(items: &[T], seed: u64) -> (Vec<T>, Vec<usize>) {
    let mut rng = SplitMix64::new(seed);
    let mut perm: Vec<usize> = (0..items.len()).collect();
    for i in (1..perm.len()).rev() {
        perm.swap(i, rng.below(i as u64 + 1) as usize);
    }
    (perm.iter().map(|&i| items[i].clone()).collect(), perm)
}

/// Candidates on a coarse integer grid (many ties and duplicates), some infeasible.
fn candidates(m: usize, max_len: usize) -> impl Strategy<Value = Vec<Candidate>> {
    let violation = prop_oneof![4 => Just(0.0), 1 => Just(0.5), 1 => Just(2.0)];
    prop::collection::vec(
        (prop::collection::vec(0..6i32, m), violation).prop_map(|(f, violation)| Candidate {
            objectives: f.into_iter().map(f64::from).collect(),
            violation,
        }),
        0..max_len,
    )
}

fn random_points<const D: usize>(rng: &mut SplitMix64, n: usize) -> Vec<[f64; D]> {
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.uniform(0.0, 1.0)))
        .collect()
}

#[test]
fn constrained_dominance_rules() {
    let a = Candidate::feasible(vec![1.0, 1.0]);
    let b = Candidate::feasible(vec![1.0, 2.0]);
    let small = Candidate {
        objectives: vec![0.0, 0.0],
        violation: 0.1,
    };
    let large = Candidate {
        objectives: vec![-5.0, -5.0],
        violation: 3.0,
    };
    assert!(dominates(&a, &b) && !dominates(&b, &a));
    // feasible beats infeasible whatever the objectives
    assert!(dominates(&b, &small) && !dominates(&small, &b));
    // two infeasible: the smaller violation wins whatever the objectives
    assert!(dominates(&small, &large) && !dominates(&large, &small));
    // equal violations: neither
    assert!(!dominates(&large, &large.clone()));
    // a failed evaluation is dominated by any evaluated design
    assert!(dominates(&large, &Candidate::failed(2)));
    // Pareto: incomparable points
    assert!(!pareto_dominates(&[0.0, 2.0], &[1.0, 1.0]));
    assert!(!pareto_dominates(&[1.0, 1.0], &[0.0, 2.0]));
}

/// Duplicate policy: identical objective vectors never dominate each other, share a rank,
/// and every copy is on the front; crowding treats them as distinct points at zero distance.
#[test]
fn duplicates_share_a_rank_and_all_stay_on_the_front() {
    for m in [2, 3] {
        let p = vec![1.0; m];
        let q = vec![2.0; m];
        let c = feasible(&[&p, &q, &p, &p, &q]);
        assert!(!dominates(&c[0], &c[2]));
        assert_eq!(nondominated_ranks(&c), vec![0, 1, 0, 0, 1]);
        assert_eq!(pareto_front(&c), vec![0, 2, 3]);
    }
    // -0.0 and 0.0 are the same value: (0, 1) dominates (-0, 2) and duplicates (-0, 1)
    for extra in [vec![], vec![5.0]] {
        let with = |f: &[f64]| [f, &extra[..]].concat();
        let c = feasible(&[&with(&[-0.0, 2.0]), &with(&[0.0, 1.0]), &with(&[-0.0, 1.0])]);
        assert_eq!(nondominated_ranks(&c), vec![1, 0, 0]);
    }
    // copies of an infeasible design with equal violation share a rank
    let bad = Candidate {
        objectives: vec![0.0, 0.0],
        violation: 1.0,
    };
    let c = vec![bad.clone(), Candidate::feasible(vec![3.0, 3.0]), bad];
    assert_eq!(nondominated_ranks(&c), vec![1, 0, 1]);
}

#[test]
fn ranks_put_feasible_fronts_first_then_violation_levels() {
    let infeasible = |v: f64| Candidate {
        objectives: vec![0.0, 0.0],
        violation: v,
    };
    let c = vec![
        infeasible(2.0),
        Candidate::feasible(vec![2.0, 2.0]),
        Candidate::failed(2),
        Candidate::feasible(vec![1.0, 1.0]),
        infeasible(0.5),
        infeasible(2.0),
    ];
    // feasible fronts: {3}, {1}; then violation 0.5, 2.0, failed
    assert_eq!(nondominated_ranks(&c), vec![3, 1, 4, 0, 2, 3]);
    assert_eq!(
        fronts(&c),
        vec![vec![3], vec![1], vec![4], vec![0, 5], vec![2]]
    );
    assert_eq!(pareto_front(&c), vec![3]);
    // no feasible candidate: empty front, ranks by violation only
    let c = vec![infeasible(1.0), infeasible(0.5), Candidate::failed(2)];
    assert_eq!(nondominated_ranks(&c), vec![1, 0, 2]);
    assert!(pareto_front(&c).is_empty());
    assert!(pareto_front(&[]).is_empty());
}

/// Larger continuous sets (few ties) in 1 to 4 objectives against the brute-force layering.
#[test]
fn ranks_match_brute_force_on_random_continuous_sets() {
    let mut rng = SplitMix64::new(42);
    for m in 1..=4 {
        for n in [0, 1, 2, 17, 250] {
            let c: Vec<Candidate> = (0..n)
                .map(|_| Candidate {
                    objectives: (0..m).map(|_| rng.uniform(0.0, 1.0)).collect(),
                    violation: if rng.next_f64() < 0.2 {
                        rng.uniform(0.0, 1.0)
                    } else {
                        0.0
                    },
                })
                .collect();
            assert_eq!(
                nondominated_ranks(&c),
                brute_force_ranks(&c),
                "m = {m}, n = {n}"
            );
        }
    }
}

proptest! {
    #[test]
    fn ranks_match_brute_force_2_objectives(c in candidates(2, 40)) {
        prop_assert_eq!(nondominated_ranks(&c), brute_force_ranks(&c));
    }

    #[test]
    fn ranks_match_brute_force_3_objectives(c in candidates(3, 40)) {
        prop_assert_eq!(nondominated_ranks(&c), brute_force_ranks(&c));
    }

    /// No front member is dominated by any candidate, and every other candidate is
    /// dominated by some front member (when the front is not empty).
    #[test]
    fn front_is_nondominated_and_dominates_the_rest(m in 2usize..4, c in candidates(3, 40)) {
        let c: Vec<Candidate> = c
            .into_iter()
            .map(|x| Candidate { objectives: x.objectives[..m].to_vec(), ..x })
            .collect();
        let front = pareto_front(&c);
        for &i in &front {
            prop_assert!(c[i].is_feasible());
            prop_assert!(c.iter().all(|other| !dominates(other, &c[i])));
        }
        let any_feasible = c.iter().any(Candidate::is_feasible);
        prop_assert_eq!(front.is_empty(), !any_feasible);
        for i in (0..c.len()).filter(|i| !front.contains(i)) {
            if any_feasible {
                prop_assert!(front.iter().any(|&j| dominates(&c[j], &c[i])), "{} undominated", i);
            }
        }
    }

    /// Shuffling the input permutes the ranks and the front and changes nothing else;
    /// crowding distances do not depend on the order of the members either.
    #[test]
    fn front_ranks_and_crowding_do_not_depend_on_input_order(
        m in 2usize..4, c in candidates(3, 40), seed in any::<u64>()
    ) {
        let c: Vec<Candidate> = c
            .into_iter()
            .map(|x| Candidate { objectives: x.objectives[..m].to_vec(), ..x })
            .collect();
        let (s, perm) = shuffled(&c, seed);
        let mut expected: Vec<usize> = pareto_front(&c);
        let mut got: Vec<usize> = pareto_front(&s).into_iter().map(|k| perm[k]).collect();
        expected.sort_unstable();
        got.sort_unstable();
        prop_assert_eq!(got, expected);
        let ranks = nondominated_ranks(&c);
        let shuffled_ranks = nondominated_ranks(&s);
        for (k, &i) in perm.iter().enumerate() {
            prop_assert_eq!(shuffled_ranks[k], ranks[i]);
        }
        let members: Vec<usize> = (0..c.len()).collect();
        let (shuffled_members, _) = shuffled(&members, seed ^ 1);
        let d = crowding_distances(&c, &members);
        let ds = crowding_distances(&c, &shuffled_members);
        for (k, &i) in shuffled_members.iter().enumerate() {
            prop_assert_eq!(ds[k], d[i]);
        }
    }

    /// The staircase sweep equals inclusion–exclusion over all subsets.
    #[test]
    fn hypervolume_3d_matches_inclusion_exclusion(
        points in prop::collection::vec(prop::array::uniform3(0..5i32), 0..9)
    ) {
        let points: Vec<[f64; 3]> = points.iter().map(|p| p.map(f64::from)).collect();
        let reference = [4.5, 5.0, 4.0];
        let exact = inclusion_exclusion(&points, reference);
        prop_assert!((hypervolume_3d(&points, reference) - exact).abs() <= 1e-9 * exact.max(1.0));
    }

    #[test]
    fn hypervolume_2d_matches_inclusion_exclusion(
        points in prop::collection::vec(prop::array::uniform2(0..5i32), 0..10)
    ) {
        let points: Vec<[f64; 2]> = points.iter().map(|p| p.map(f64::from)).collect();
        let reference = [4.5, 4.0];
        let exact = inclusion_exclusion(&points, reference);
        prop_assert!((hypervolume_2d(&points, reference) - exact).abs() <= 1e-9 * exact.max(1.0));
    }
}

#[test]
fn hypervolume_3d_matches_inclusion_exclusion_on_continuous_sets() {
    let mut rng = SplitMix64::new(9);
    for n in 1..=10 {
        let points = random_points::<3>(&mut rng, n);
        let reference = [1.0, 1.1, 1.2];
        let exact = inclusion_exclusion(&points, reference);
        let got = hypervolume_3d(&points, reference);
        assert!((got - exact).abs() <= 1e-12, "n = {n}: {got} vs {exact}");
    }
    // flat sets: the 3-D volume is the 2-D area times the height
    let flat: Vec<[f64; 3]> = random_points::<2>(&mut rng, 200)
        .iter()
        .map(|p| [p[0], p[1], 0.25])
        .collect();
    let flat2: Vec<[f64; 2]> = flat.iter().map(|p| [p[0], p[1]]).collect();
    let area = hypervolume_2d(&flat2, [1.0, 1.0]);
    assert!((hypervolume_3d(&flat, [1.0, 1.0, 1.0]) - 0.75 * area).abs() <= 1e-12);
}

#[test]
fn hypervolume_2d_by_hand() {
    let reference = [5.0, 5.0];
    // staircase (1,4), (2,2), (4,1); sweep in f1:
    //   (1,4): (5−1)·(5−4) = 4
    //   (2,2): (5−2)·(4−2) = 6
    //   (4,1): (5−4)·(2−1) = 1                      total 11
    // (3,3) is dominated by (2,2), (6,0) lies outside the reference box, (1,4) twice is a
    // duplicate: none of them changes the area.
    let points = [
        [4.0, 1.0],
        [3.0, 3.0],
        [1.0, 4.0],
        [6.0, 0.0],
        [2.0, 2.0],
        [1.0, 4.0],
    ];
    assert_eq!(hypervolume_2d(&points, reference), 11.0);
    // a point on the reference boundary adds nothing
    assert_eq!(hypervolume_2d(&[[0.0, 5.0], [5.0, 0.0]], reference), 0.0);
    assert_eq!(hypervolume_2d(&[], reference), 0.0);
    // single box 0.5 × 0.25 = 0.125 (exact in binary)
    assert_eq!(hypervolume_2d(&[[0.5, 0.75]], [1.0, 1.0]), 0.125);
}

#[test]
fn hypervolume_3d_by_hand() {
    let reference = [4.0, 4.0, 4.0];
    // A = (0,0,3): box 4·4·1 = 16
    // B = (2,2,0): box 2·2·4 = 16
    // C = (0,3,2): box 4·1·2 = 8
    // A∩B = [2,4]×[2,4]×[3,4] = 4;  A∩C = [0,4]×[3,4]×[3,4] = 4;  B∩C = [2,4]×[3,4]×[2,4] = 4
    // A∩B∩C = [2,4]×[3,4]×[3,4] = 2
    // union = 16 + 16 + 8 − 4 − 4 − 4 + 2 = 30
    let points = [[0.0, 0.0, 3.0], [2.0, 2.0, 0.0], [0.0, 3.0, 2.0]];
    assert_eq!(hypervolume_3d(&points, reference), 30.0);
    // adding a dominated point (3,3,3) and a duplicate of B changes nothing
    let more = [points[0], points[1], points[2], [3.0, 3.0, 3.0], points[1]];
    assert_eq!(hypervolume_3d(&more, reference), 30.0);
    assert_eq!(hypervolume_3d(&[], reference), 0.0);
}

#[test]
fn crowding_distance_by_hand() {
    // front of four points in two objectives; ranges: f1 6 − 0 = 6, f2 6 − 0 = 6
    let c = feasible(&[&[6.0, 0.0], &[0.0, 6.0], &[2.0, 3.0], &[3.0, 1.0]]);
    let d = crowding_distances(&c, &[0, 1, 2, 3]);
    // sorted by f1: 1 (0), 2 (2), 3 (3), 0 (6); by f2: 0 (0), 3 (1), 2 (3), 1 (6)
    //   point 2: (3 − 0)/6 + (6 − 1)/6 = 8/6
    //   point 3: (6 − 2)/6 + (3 − 0)/6 = 7/6
    assert_eq!(d[0], f64::INFINITY);
    assert_eq!(d[1], f64::INFINITY);
    assert!((d[2] - 8.0 / 6.0).abs() < 1e-15);
    assert!((d[3] - 7.0 / 6.0).abs() < 1e-15);
    // a subset of members is measured on its own
    assert_eq!(crowding_distances(&c, &[2, 3]), vec![f64::INFINITY; 2]);
    // all duplicates: no objective has a range, every distance is 0
    let dup = feasible(&[&[1.0, 1.0], &[1.0, 1.0], &[1.0, 1.0]]);
    assert_eq!(crowding_distances(&dup, &[0, 1, 2]), vec![0.0; 3]);
}
