//! Slip-angle and force sign conventions: the one place where the vehicle's sign meets the
//! tyre file's ISO sign.
//!
//! - Tyre files and everything in [`crate::tire`] use ISO 8855 / ISO-W: the slip angle is the
//!   direction of the contact point's velocity in the wheel frame (x forward, y left, z up),
//!   positive counter-clockwise seen from above, and a usual tyre pushes to the right (Fy < 0)
//!   at a positive ISO slip angle.
//! - The vehicle model (docs/model.md, one time step) uses a slip angle positive **toward the turn**: in a left
//!   turn the wheel heads to the left of its velocity, α_vehicle > 0.
//!
//! So α_ISO = −α_vehicle, and the vehicle's lateral force F_L (+y = left, the chassis frame's
//! y) is the ISO Fy itself: both frames share the y axis. A left turn (α_vehicle > 0) gives
//! F_L > 0, toward the centre of the turn.

use crate::tire::magic_formula::LateralTire;

/// ISO slip angle \[rad\] from the vehicle's slip angle \[rad\] (positive toward the turn).
#[inline]
pub fn iso_slip(alpha_vehicle_rad: f64) -> f64 {
    -alpha_vehicle_rad
}

/// Vehicle slip angle \[rad\] (positive toward the turn) from the ISO slip angle \[rad\].
#[inline]
pub fn vehicle_slip(alpha_iso_rad: f64) -> f64 {
    -alpha_iso_rad
}

/// Lateral force F_L \[N\] on the wheel in the vehicle frame (+y = left) at normal load `fz_n`
/// \[N\], vehicle slip angle `alpha_vehicle_rad` \[rad\] (positive toward the turn) and
/// inclination `gamma_rad` \[rad\] as the tyre file defines it.
///
/// ```
/// use pushrod::tire::{slip, MagicFormula};
/// let tire = MagicFormula::pacejka_205_60r15();
/// assert!(slip::vehicle_lateral_force(&tire, 4000.0, 0.05, 0.0) > 0.0); // left turn: left
/// ```
#[inline]
pub fn vehicle_lateral_force(
    tire: &impl LateralTire,
    fz_n: f64,
    alpha_vehicle_rad: f64,
    gamma_rad: f64,
) -> f64 {
    tire.lateral_force(fz_n, iso_slip(alpha_vehicle_rad), gamma_rad)
}
