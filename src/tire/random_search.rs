//! The paper's slip-angle search, kept as a reference to compare the proper inverse with:
//! draw N slip angles uniformly at random and keep the one whose Magic Formula force is
//! closest to the target (Bernardi, Simas and Vieira, COBEM 2023, §4.1.6 and the discussion
//! of its Figures 9 and 12). Its error falls only like 1/N, which is why the paper's slip
//! angle curves are jagged.

use crate::rng::SplitMix64;
use crate::tire::magic_formula::{MagicFormula, is_on_ground};

/// The best of `n` uniformly random ISO slip angles in `range_rad = (lo, hi)` \[rad\] for the
/// target force `target_fy_n` \[N\] at load `fz_n` \[N\] and inclination `gamma_rad` \[rad\]: the
/// one minimising |Fy(α) − target| (the first such draw on ties). The draws come from
/// [`SplitMix64::new`]`(seed)`, so the answer is reproducible. `n = 0` gives NaN.
///
/// ```
/// use pushrod::tire::{random_search, MagicFormula};
/// let tire = MagicFormula::pacejka_205_60r15();
/// let alpha = random_search(&tire, 4000.0, 0.0, -2170.099672, 1000, (-0.3, 0.3), 7);
/// assert!((alpha - 0.0525).abs() < 2e-3);
/// ```
pub fn random_search(
    tire: &MagicFormula,
    fz_n: f64,
    gamma_rad: f64,
    target_fy_n: f64,
    n: usize,
    range_rad: (f64, f64),
    seed: u64,
) -> f64 {
    let factors = tire.factors(fz_n, gamma_rad);
    let off_ground = !is_on_ground(fz_n);
    let mut rng = SplitMix64::new(seed);
    let mut best_alpha = f64::NAN;
    let mut best_error = f64::INFINITY;
    for _ in 0..n {
        let alpha = rng.uniform(range_rad.0, range_rad.1);
        let fy = if off_ground {
            0.0
        } else {
            factors.force(alpha)
        };
        let error = (fy - target_fy_n).abs();
        if error < best_error || best_alpha.is_nan() {
            best_error = error;
            best_alpha = alpha;
        }
    }
    best_alpha
}
