//! The slip angle that gives a wanted lateral force: the inverse of the Magic Formula at one
//! load and camber, done properly (the paper searched N random angles instead; see
//! [`crate::tire::random_search`]).
//!
//! Fy(α) = SVy ± |Dy|·sin(Cy·atan(g(|By|·|αy|))) with g(x) = x − Ey·(x − atan x) increasing
//! (Ey ≤ 1). Between αy = 0 and the peak the curve is monotone, so the root is unique there:
//! the side of αy = 0 on which the target lies is chosen, the level is mapped through the
//! sine (ψ = asin(|Fy − SVy| / |Dy|) / Cy), and g(|By|·t) = tan ψ is bracketed from the bounds
//! min(1, 1 − E)·x ≤ g(x) ≤ max(1, 1 − E)·x, narrowed by Halley steps, and solved (certified
//! by the sign change) with [`crate::numerics::find_root`] to 1e-12 rad. Beyond the peak the
//! least-squares answer (the peak's slip angle) is found with
//! [`crate::numerics::minimize_bounded`] and flagged.

use crate::numerics::{MinimizeSettings, minimize_bounded};
use crate::tire::magic_formula::{MagicFormula, SLIP_LIMIT_RAD, Side};

/// The slip angle that produces a target lateral force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inversion {
    /// ISO slip angle \[rad\].
    pub alpha_iso_rad: f64,
    /// Fy(α) − target \[N\]: rounding-level where not saturated, −shortfall·sgn(target − SVy)
    /// where saturated.
    pub residual_n: f64,
    /// True where the target lies beyond the curve's peak (or the wheel is off the ground):
    /// no slip angle gives it, and `alpha_iso_rad` is the least-squares answer.
    pub saturated: bool,
    /// |target − Fy(α)| \[N\] where saturated, 0 otherwise.
    pub shortfall_n: f64,
}

/// The ISO slip angle at which `tire` gives `target_fy_n` \[N\] (ISO sign) at normal load
/// `fz_n` \[N\] and inclination `gamma_rad` \[rad\].
///
/// Within reach, the root on the rising branch of the curve (between αy = 0 and the peak) to
/// about 1e-12 rad in the transformed equation; the force then matches to rounding, and the
/// answer is continuous in the load, camber and target. Beyond the peak, the peak's slip
/// angle on the target's side (least squares, found with Brent's minimiser to about 1e-8
/// relative: the curve is flat there), with `saturated = true` and the shortfall. A wheel off
/// the ground (`fz_n <= 0`) gives α = 0, saturated unless the target is 0. Non-finite inputs
/// give a NaN angle.
///
/// ```
/// use pushrod::tire::{invert_lateral_force, MagicFormula};
/// let tire = MagicFormula::pacejka_205_60r15();
/// let inv = invert_lateral_force(&tire, 4000.0, 0.0, -2170.099672);
/// assert!((inv.alpha_iso_rad - 0.0525).abs() < 1e-9 && !inv.saturated);
/// assert!(invert_lateral_force(&tire, 4000.0, 0.0, 9000.0).saturated);
/// ```
pub fn invert_lateral_force(
    tire: &MagicFormula,
    fz_n: f64,
    gamma_rad: f64,
    target_fy_n: f64,
) -> Inversion {
    if !fz_n.is_finite() || !gamma_rad.is_finite() || !target_fy_n.is_finite() {
        return Inversion {
            alpha_iso_rad: f64::NAN,
            residual_n: f64::NAN,
            saturated: false,
            shortfall_n: f64::NAN,
        };
    }
    if fz_n <= 0.0 {
        return Inversion {
            alpha_iso_rad: 0.0,
            residual_n: -target_fy_n,
            saturated: target_fy_n != 0.0,
            shortfall_n: target_fy_n.abs(),
        };
    }
    let factors = tire.factors(fz_n, gamma_rad);
    let side = Side::toward(&factors, target_fy_n);
    let level = (target_fy_n - side.svy) * side.sign;
    // The usual tyre (Cy > 1, peak within 90°) first: with |Fy − SVy| ≤ |Dy| the level is on
    // the rising branch unless the root lands at the end of the slip range. Everything else
    // takes the general path below.
    if level <= side.d && side.c > 1.0 {
        let t = side.solve_g((level / side.d).asin() / side.c);
        if t < SLIP_LIMIT_RAD {
            let alpha = side.alpha(t);
            return unsaturated(alpha, factors.force(alpha) - target_fy_n);
        }
    }
    if level <= side.reach_n() {
        let psi = (level / side.d).min(1.0).asin() / side.c;
        let alpha = side.alpha(side.solve_g(psi));
        return unsaturated(alpha, factors.force(alpha) - target_fy_n);
    }
    let t = if side.has_interior_peak() {
        let (lo, hi) = side.bracket(std::f64::consts::FRAC_PI_2 / side.c);
        let squared = |t: f64| {
            let r = factors.force(side.alpha(t)) - target_fy_n;
            r * r
        };
        match minimize_bounded(squared, lo, hi, &MinimizeSettings::default()) {
            Ok(min) => min.x,
            // The bracket holds the peak by construction; should the minimiser still fail,
            // the peak from its stationarity condition is the same answer.
            Err(_) => side.peak_slip(),
        }
    } else {
        SLIP_LIMIT_RAD
    };
    let alpha = side.alpha(t);
    let residual = factors.force(alpha) - target_fy_n;
    Inversion {
        alpha_iso_rad: alpha,
        residual_n: residual,
        saturated: true,
        shortfall_n: residual.abs(),
    }
}

fn unsaturated(alpha_iso_rad: f64, residual_n: f64) -> Inversion {
    Inversion {
        alpha_iso_rad,
        residual_n,
        saturated: false,
        shortfall_n: 0.0,
    }
}
