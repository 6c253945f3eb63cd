//! Sampling plans: each case's variable values as a pure function of the case index.
//!
//! - `grid`: full factorial. A range variable with `count` levels takes
//!   `min + i·step`, `step = (max − min)/(count − 1)` (the last level is `max` exactly; one
//!   level is `min`); a values-list variable is an axis of its own. The first variable varies
//!   slowest. Values are never accumulated (`x += step`).
//! - `values`: explicit design points, case i takes the i-th entry of every list.
//! - `lhs`: Latin hypercube. In dimension d, case i lies in stratum π_d(i), where π_d is a
//!   keyed pseudo-random permutation of 0..n (a 4-round Feistel network on the smallest
//!   even number of bits that holds n, with cycle walking; round keys from
//!   `SplitMix64::for_stream(seed, d)`), so a case needs O(1) memory and time whatever n;
//!   the position inside the stratum comes from `SplitMix64::for_stream(seed, D + i)`
//!   (D = number of variables).
//! - `sobol`: Sobol points in Gray-code order from the Joe–Kuo direction numbers
//!   (`new-joe-kuo-6.21201`, dimensions 1–40), 32 bits. Without a seed: the plain sequence,
//!   case i is point i + 1 (the origin, point 0, is skipped). With a seed: a random digital
//!   shift (XOR of every coordinate with a 32-bit word drawn from
//!   `SplitMix64::for_stream(seed, d)`), case i is point i. No Owen scrambling.
//!
//! For `lhs` and `sobol` a unit coordinate u ∈ [0, 1) maps to `min + u·(max − min)` for a
//! range and to `values[⌊u·n⌋]` for a list of n values.

use crate::rng::SplitMix64;

/// Largest number of variables a Sobol plan supports (rows of the direction table + 1).
pub const SOBOL_MAX_DIMENSIONS: usize = JOE_KUO.len() + 1;

/// What one variable may take.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// The closed interval [min, max].
    Range {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A list of values.
    List(Vec<f64>),
}

impl Domain {
    /// Smallest and largest value.
    pub fn bounds(&self) -> (f64, f64) {
        match self {
            Domain::Range { min, max } => (*min, *max),
            Domain::List(values) => values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                }),
        }
    }

    /// The value at unit coordinate `u` ∈ [0, 1).
    fn at_unit(&self, u: f64) -> f64 {
        match self {
            Domain::Range { min, max } => min + u * (max - min),
            Domain::List(values) => {
                let i = ((u * values.len() as f64) as usize).min(values.len() - 1);
                values[i]
            }
        }
    }
}

/// The levels of one grid axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Levels {
    /// `count` evenly spaced values from `min` to `max`.
    Range {
        /// First level.
        min: f64,
        /// Last level.
        max: f64,
        /// Number of levels (≥ 1).
        count: u64,
    },
    /// Listed values.
    List(Vec<f64>),
}

impl Levels {
    fn len(&self) -> u64 {
        match self {
            Levels::Range { count, .. } => *count,
            Levels::List(values) => values.len() as u64,
        }
    }

    fn at(&self, i: u64) -> f64 {
        match self {
            Levels::Range { min, max, count } => {
                if i + 1 == *count && *count > 1 {
                    *max
                } else if *count == 1 {
                    *min
                } else {
                    let step = (max - min) / (*count - 1) as f64;
                    min + i as f64 * step
                }
            }
            Levels::List(values) => values[i as usize],
        }
    }
}

/// A resolved sampling plan.
#[derive(Debug, Clone)]
pub enum Plan {
    /// Full factorial over the axes (first slowest).
    Grid(Vec<Levels>),
    /// Explicit points: `lists[d][i]` is variable d of case i.
    Values(Vec<Vec<f64>>),
    /// Latin hypercube.
    Lhs {
        /// Number of points.
        samples: u64,
        /// Seed.
        seed: u64,
        /// Domain of each variable.
        domains: Vec<Domain>,
        /// Feistel round keys of each dimension's stratum permutation.
        keys: Vec<[u64; 4]>,
    },
    /// Sobol points.
    Sobol {
        /// Number of points.
        samples: u64,
        /// Digital-shift seed (None: plain sequence skipping the origin).
        seed: Option<u64>,
        /// Domain of each variable.
        domains: Vec<Domain>,
        /// Direction numbers per dimension.
        directions: Vec<[u32; 32]>,
        /// Digital shift per dimension (zeros without a seed).
        shifts: Vec<u32>,
    },
}

impl Plan {
    /// A grid plan; the case count is checked by the caller with [`grid_count`].
    pub fn grid(levels: Vec<Levels>) -> Self {
        Plan::Grid(levels)
    }

    /// A Latin hypercube of `samples` points.
    pub fn lhs(domains: Vec<Domain>, samples: u64, seed: u64) -> Self {
        let keys = (0..domains.len())
            .map(|d| {
                let mut rng = SplitMix64::for_stream(seed, d as u64);
                [
                    rng.next_u64(),
                    rng.next_u64(),
                    rng.next_u64(),
                    rng.next_u64(),
                ]
            })
            .collect();
        Plan::Lhs {
            samples,
            seed,
            domains,
            keys,
        }
    }

    /// A Sobol plan (at most [`SOBOL_MAX_DIMENSIONS`] variables, samples < 2³²).
    pub fn sobol(domains: Vec<Domain>, samples: u64, seed: Option<u64>) -> Self {
        let directions = (0..domains.len()).map(sobol_directions).collect();
        let shifts = (0..domains.len())
            .map(|d| match seed {
                Some(s) => (SplitMix64::for_stream(s, d as u64).next_u64() >> 32) as u32,
                None => 0,
            })
            .collect();
        Plan::Sobol {
            samples,
            seed,
            domains,
            directions,
            shifts,
        }
    }

    /// Number of cases.
    pub fn len(&self) -> u64 {
        match self {
            Plan::Grid(levels) => grid_count(levels).unwrap_or(u64::MAX),
            Plan::Values(lists) => lists.first().map_or(1, |l| l.len() as u64),
            Plan::Lhs { samples, .. } | Plan::Sobol { samples, .. } => *samples,
        }
    }

    /// True when the plan has no case.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The seed, for the report.
    pub fn seed(&self) -> Option<u64> {
        match self {
            Plan::Lhs { seed, .. } => Some(*seed),
            Plan::Sobol { seed, .. } => *seed,
            _ => None,
        }
    }

    /// The variable values of case `index` (index < len).
    pub fn values(&self, index: u64) -> Vec<f64> {
        match self {
            Plan::Grid(levels) => {
                let mut rest = index;
                let mut out = vec![0.0; levels.len()];
                for (d, axis) in levels.iter().enumerate().rev() {
                    let n = axis.len();
                    out[d] = axis.at(rest % n);
                    rest /= n;
                }
                out
            }
            Plan::Values(lists) => lists.iter().map(|l| l[index as usize]).collect(),
            Plan::Lhs {
                samples,
                seed,
                domains,
                keys,
            } => {
                let mut rng = SplitMix64::for_stream(*seed, domains.len() as u64 + index);
                domains
                    .iter()
                    .zip(keys)
                    .map(|(domain, key)| {
                        let stratum = permute(index, *samples, key);
                        let u = (stratum as f64 + rng.next_f64()) / *samples as f64;
                        domain.at_unit(u)
                    })
                    .collect()
            }
            Plan::Sobol {
                seed,
                domains,
                directions,
                shifts,
                ..
            } => {
                let n = if seed.is_some() { index } else { index + 1 };
                domains
                    .iter()
                    .zip(directions.iter().zip(shifts))
                    .map(|(domain, (v, shift))| domain.at_unit(sobol_unit(v, n, *shift)))
                    .collect()
            }
        }
    }
}

/// A keyed bijection of 0..n (n ≥ 1): a 4-round Feistel network over `bits` bits (even,
/// 2^bits ≥ n) with cycle walking, which stays a bijection on 0..n because the network is
/// one on 0..2^bits. Round function: the SplitMix64 finaliser of (half ⊕ key).
pub fn permute(index: u64, n: u64, keys: &[u64; 4]) -> u64 {
    let needed = 64 - (n.max(2) - 1).leading_zeros();
    let half = needed.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut x = index;
    loop {
        let (mut left, mut right) = (x >> half, x & mask);
        for key in keys {
            let mut z = right ^ key;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (left, right) = (right, left ^ (z & mask));
        }
        x = (left << half) | right;
        if x < n {
            return x;
        }
    }
}

/// Number of grid cases, or None on overflow of u64.
pub fn grid_count(levels: &[Levels]) -> Option<u64> {
    levels
        .iter()
        .try_fold(1u64, |acc, l| acc.checked_mul(l.len()))
}

/// Coordinate of Sobol point `n` (Gray-code order) with direction numbers `v`, shifted.
pub fn sobol_unit(v: &[u32; 32], n: u64, shift: u32) -> f64 {
    let gray = n ^ (n >> 1);
    let mut x = shift;
    for (bit, direction) in v.iter().enumerate() {
        if (gray >> bit) & 1 == 1 {
            x ^= direction;
        }
    }
    x as f64 / 4_294_967_296.0
}

/// The 32 direction numbers of Sobol dimension `dim` (0-based; dimension 0 is van der
/// Corput), after Joe and Kuo's construction: v_k = m_k·2^(31−k) for k < s, then the
/// recurrence of the primitive polynomial of degree s with coefficients a.
pub fn sobol_directions(dim: usize) -> [u32; 32] {
    let mut v = [0u32; 32];
    if dim == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1u32 << (31 - k);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[dim - 1];
    let s = s as usize;
    for k in 0..32 {
        if k < s {
            v[k] = m[k] << (31 - k);
        } else {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            for j in 1..s {
                if (a >> (s - 1 - j)) & 1 == 1 {
                    x ^= v[k - j];
                }
            }
            v[k] = x;
        }
    }
    v
}

/// Joe–Kuo direction numbers (S. Joe and F. Y. Kuo, "Constructing Sobol sequences with
/// better two-dimensional projections", SIAM J. Sci. Comput. 30, 2635–2654, 2008; file
/// `new-joe-kuo-6.21201`), dimensions 2 to 40: (degree s, polynomial coefficients a,
/// initial numbers m_1 … m_s).
pub(crate) const JOE_KUO: &[(u32, u32, &[u32])] = &[
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
    (7, 50, &[1, 3, 1, 3, 5, 53, 69]),
    (7, 55, &[1, 1, 5, 5, 23, 33, 13]),
    (7, 56, &[1, 1, 7, 7, 1, 61, 123]),
    (7, 59, &[1, 1, 7, 9, 13, 61, 49]),
    (7, 62, &[1, 3, 3, 5, 3, 55, 33]),
    (8, 14, &[1, 3, 1, 15, 31, 13, 49, 245]),
    (8, 21, &[1, 3, 5, 15, 31, 59, 63, 97]),
    (8, 22, &[1, 3, 1, 11, 11, 11, 77, 249]),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Multiply two polynomials over GF(2) modulo `p` (degree s, bit s set).
    fn mulmod(a: u64, b: u64, p: u64, s: u32) -> u64 {
        let mut r = 0;
        let mut a = a;
        let mut b = b;
        while b != 0 {
            if b & 1 == 1 {
                r ^= a;
            }
            b >>= 1;
            a <<= 1;
            if (a >> s) & 1 == 1 {
                a ^= p;
            }
        }
        r
    }

    #[test]
    fn direction_table_is_well_formed() {
        // Each row's polynomial x^s + a_1 x^(s-1) + … + a_(s-1) x + 1 must be primitive
        // (x has order 2^s − 1), the m_k odd and below 2^k, and the rows distinct.
        for (row, &(s, a, m)) in JOE_KUO.iter().enumerate() {
            assert_eq!(m.len(), s as usize, "row {row}");
            for (k, &mk) in m.iter().enumerate() {
                assert!(mk % 2 == 1 && mk < (1 << (k + 1)), "row {row} m_{}", k + 1);
            }
            let p = (1u64 << s) | ((a as u64) << 1) | 1;
            let order = (1u64 << s) - 1;
            let mut x = 1u64;
            for step in 1..=order {
                x = mulmod(x, 2, p, s);
                if x == 1 {
                    assert_eq!(step, order, "row {row}: polynomial {p:b} is not primitive");
                }
            }
            assert_eq!(x, 1, "row {row}");
        }
    }

    #[test]
    fn first_sobol_points_match_the_published_sequence() {
        // Joe and Kuo's sobol.cc output for dimensions 1-3 (points 0..8, Gray-code order).
        let expected = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        let v: Vec<_> = (0..3).map(sobol_directions).collect();
        for (n, point) in expected.iter().enumerate() {
            for d in 0..3 {
                assert_eq!(
                    sobol_unit(&v[d], n as u64, 0),
                    point[d],
                    "point {n} dim {d}"
                );
            }
        }
    }

    #[test]
    fn sobol_points_are_stratified_in_every_dimension_and_pair() {
        // A Sobol sequence is a (t, s)-sequence: the first 2^m points put exactly one point in
        // each of the 2^m elementary intervals of every single dimension, and each 2-D
        // projection onto the first two dimensions (t = 0) has one point per 2^a x 2^b box.
        let m = 10;
        let n = 1u64 << m;
        for d in 0..SOBOL_MAX_DIMENSIONS {
            let v = sobol_directions(d);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let cell = (sobol_unit(&v, i, 0) * n as f64) as usize;
                assert!(!seen[cell], "dimension {d}: two points in cell {cell}");
                seen[cell] = true;
            }
        }
        let (v0, v1) = (sobol_directions(0), sobol_directions(1));
        for a in 0..=m {
            let b = m - a;
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let x = (sobol_unit(&v0, i, 0) * (1u64 << a) as f64) as usize;
                let y = (sobol_unit(&v1, i, 0) * (1u64 << b) as f64) as usize;
                let cell = x * (1 << b) + y;
                assert!(!seen[cell], "boxes 2^{a} x 2^{b}");
                seen[cell] = true;
            }
        }
    }

    #[test]
    fn digital_shift_keeps_stratification_and_is_seeded() {
        let domains = vec![Domain::Range { min: 0.0, max: 1.0 }; 3];
        let plan = Plan::sobol(domains.clone(), 256, Some(7));
        let again = Plan::sobol(domains.clone(), 256, Some(7));
        let other = Plan::sobol(domains, 256, Some(8));
        let mut seen = vec![false; 256];
        for i in 0..256 {
            let x = plan.values(i);
            assert_eq!(x, again.values(i));
            let cell = (x[2] * 256.0) as usize;
            assert!(!seen[cell]);
            seen[cell] = true;
        }
        assert_ne!(plan.values(0), other.values(0));
    }

    #[test]
    fn plain_sobol_skips_the_origin() {
        let plan = Plan::sobol(
            vec![
                Domain::Range {
                    min: 10.0,
                    max: 20.0
                };
                2
            ],
            3,
            None,
        );
        assert_eq!(plan.values(0), vec![15.0, 15.0]);
        assert_eq!(plan.values(1), vec![17.5, 12.5]);
    }

    #[test]
    fn grid_levels_are_exact_and_ordered() {
        let plan = Plan::grid(vec![
            Levels::Range {
                min: 0.1,
                max: 0.7,
                count: 7,
            },
            Levels::List(vec![5.0, 6.0]),
        ]);
        assert_eq!(plan.len(), 14);
        // min + i·step, never accumulated: level 3 is 0.1 + 3·0.1 computed in one go.
        let step = (0.7 - 0.1) / 6.0;
        for i in 0..7u64 {
            let expected = if i == 6 { 0.7 } else { 0.1 + i as f64 * step };
            assert_eq!(plan.values(2 * i)[0], expected);
            assert_eq!(plan.values(2 * i + 1), vec![expected, 6.0]);
        }
        assert_eq!(plan.values(13), vec![0.7, 6.0]);
        let single = Levels::Range {
            min: 2.0,
            max: 3.0,
            count: 1,
        };
        assert_eq!(single.at(0), 2.0);
    }

    #[test]
    fn lhs_has_one_point_per_stratum_and_depends_on_the_seed() {
        let domains = vec![
            Domain::Range {
                min: -1.0,
                max: 1.0,
            },
            Domain::Range {
                min: 100.0,
                max: 200.0,
            },
        ];
        let n = 50;
        let plan = Plan::lhs(domains.clone(), n, 42);
        for (d, (lo, width)) in [(-1.0, 2.0), (100.0, 100.0)].into_iter().enumerate() {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let x = plan.values(i)[d];
                let cell = ((x - lo) / width * n as f64) as usize;
                assert!(!seen[cell], "dimension {d}");
                seen[cell] = true;
            }
        }
        assert_eq!(plan.values(3), Plan::lhs(domains.clone(), n, 42).values(3));
        assert_ne!(plan.values(3), Plan::lhs(domains, n, 43).values(3));
    }

    #[test]
    fn feistel_permutations_are_bijections() {
        for n in [1u64, 2, 3, 5, 7, 64, 100, 1000, 4097] {
            let keys = [n, 2 * n + 1, 77, 5];
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute(i, n, &keys);
                assert!(p < n && !seen[p as usize], "n = {n}");
                seen[p as usize] = true;
            }
        }
        // A huge plan costs no memory: the last case of 2^40 samples is found directly.
        let p = permute((1 << 40) - 1, 1 << 40, &[1, 2, 3, 4]);
        assert!(p < 1 << 40);
    }

    #[test]
    fn list_domains_map_unit_coordinates_to_entries() {
        let d = Domain::List(vec![3.0, 1.0, 2.0]);
        assert_eq!(d.at_unit(0.0), 3.0);
        assert_eq!(d.at_unit(0.34), 1.0);
        assert_eq!(d.at_unit(0.999), 2.0);
        assert_eq!(d.bounds(), (1.0, 3.0));
    }
}
