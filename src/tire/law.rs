//! A wheel's lateral tire law as both vehicle models use it, in the vehicle's convention
//! (+y, slip positive toward the turn; the ISO conversion is [`super::slip`]'s): the Magic
//! Formula of a `.tir` file at the wheel's inclination ([`SideTire`]), or the linear law
//! F_L = (C_α/F_N,0)·F_N·α. Adding a law is one variant of [`TireLaw`] and its arms here.

use super::magic_formula::{CurveMemo, InclinedTire, MagicFormula};
use super::slip;

/// The Magic Formula tire of one side at one inclination. The right tire is the mirror image
/// of the file's tire unless the vehicle says otherwise: mirroring y flips the slip, the
/// inclination and the force, F_R(α, γ) = −F(−α, −γ), so it is the file's tire at −γ with
/// the force's sign turned.
#[derive(Debug, Clone, Copy)]
pub struct SideTire {
    tire: InclinedTire,
    mirrored: bool,
}

impl SideTire {
    /// The file's tire `tire` at inclination `gamma` \[rad\], `mirrored` for the right side
    /// of a vehicle whose right tire is the left one's mirror image.
    #[inline]
    pub fn new(tire: &MagicFormula, mirrored: bool, gamma: f64) -> Self {
        let gamma = if mirrored { -gamma } else { gamma };
        Self {
            tire: tire.at_inclination(gamma),
            mirrored,
        }
    }

    /// ISO slip of the file's tire for vehicle slip `alpha`: −α, or α for the mirrored one.
    #[inline]
    fn iso_slip(&self, alpha: f64) -> f64 {
        let iso = slip::iso_slip(alpha);
        if self.mirrored { -iso } else { iso }
    }

    /// ±1: the sign between the file's ISO force (and ISO slip) and the vehicle's F_L.
    #[inline]
    fn sign(&self) -> f64 {
        if self.mirrored { -1.0 } else { 1.0 }
    }

    /// Lateral force F_L \[N\] at normal load `fz` and vehicle slip `alpha`.
    #[inline]
    pub fn force(&self, fz: f64, alpha: f64) -> f64 {
        self.sign() * self.tire.lateral_force(fz, self.iso_slip(alpha))
    }

    /// [`SideTire::force`] with the tire's transcendental calls through `memo`, and the sine's
    /// argument θ of the file's curve ([`crate::tire::LateralFactors::force_near`]).
    #[inline]
    pub fn force_near(&self, fz: f64, alpha: f64, memo: &CurveMemo) -> (f64, f64) {
        let (force, theta) = self.tire.force_near(fz, self.iso_slip(alpha), memo);
        (self.sign() * force, theta)
    }

    /// Whether the tire at normal load `fz` and vehicle slip `alpha`, where its curve's sine
    /// argument is `theta` ([`SideTire::force_near`]), works past the peak: the slope has
    /// turned against the cornering stiffness, cos θ < 0
    /// ([`crate::tire::LateralFactors::past_peak`]). The curve is odd (F(−α) = −F(α) without
    /// offsets), so this holds past the peak on either side. A wheel off the ground, or at
    /// zero slip (|α| ≤ 1 µrad), is never saturated.
    #[inline]
    pub fn past_peak_at(&self, fz: f64, alpha: f64, theta: f64) -> bool {
        fz > 0.0 && alpha.abs() > 1e-6 && self.tire.factors(fz).past_peak(theta)
    }

    /// [`SideTire::past_peak_at`] with the curve's sine argument computed here.
    #[inline]
    pub fn past_peak(&self, fz: f64, alpha: f64) -> bool {
        let theta = self.tire.factors(fz).sine_argument(self.iso_slip(alpha));
        self.past_peak_at(fz, alpha, theta)
    }
}

/// A wheel's lateral tire law at one inclination, in the vehicle's convention.
#[derive(Debug, Clone, Copy)]
pub enum TireLaw {
    /// The MF 5.2 lateral Magic Formula of a `.tir` file.
    MagicFormula52(SideTire),
    /// F_L = k·F_N·α with k = C_α(F_N,0)/F_N,0 [1/rad], the cornering stiffness per unit load
    /// at the static load: no saturation, no camber thrust.
    Linear {
        /// C_α/F_N at the static load [1/rad].
        per_load: f64,
    },
}

impl TireLaw {
    /// Lateral force \[N\] at normal load `fz` and slip `alpha` (0 off the ground).
    #[inline]
    pub fn force(&self, fz: f64, alpha: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        match self {
            Self::MagicFormula52(tire) => tire.force(fz, alpha),
            Self::Linear { per_load } => per_load * fz * alpha,
        }
    }

    /// Whether the tire works past the peak of its curve (never, for the linear law).
    #[inline]
    pub fn past_peak(&self, fz: f64, alpha: f64) -> bool {
        match self {
            Self::MagicFormula52(tire) => tire.past_peak(fz, alpha),
            Self::Linear { .. } => false,
        }
    }
}

/// Cornering stiffness dF_L/dα at α = 0, γ = 0 of the file's tire in the vehicle sign
/// [N/rad] at load `fz`: the Magic Formula's slope at zero slip by central difference
/// (h = 1e-6 rad), which includes its horizontal shift (B·C·D is the slope at α + S_Hy = 0
/// instead). 0 off the ground.
pub fn cornering_stiffness(tire: &MagicFormula, fz: f64) -> f64 {
    if fz <= 0.0 {
        return 0.0;
    }
    let h = 1e-6;
    let f = tire.factors(fz, 0.0);
    -(f.force(h) - f.force(-h)) / (2.0 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mirrored tire is the file's tire reflected: F_R(α, γ) = −F(−α, −γ); the linear
    /// law is k·F_N·α and never saturates; both give nothing off the ground.
    #[test]
    fn mirror_linear_law_and_airborne_wheel() {
        let mf = MagicFormula::pacejka_205_60r15();
        let (fz, alpha, gamma) = (4000.0, 0.05, 0.02);
        let left = SideTire::new(&mf, false, -gamma);
        let right = SideTire::new(&mf, true, gamma);
        assert_eq!(right.force(fz, alpha), -left.force(fz, -alpha));
        let linear = TireLaw::Linear { per_load: 20.0 };
        assert_eq!(linear.force(fz, alpha), 20.0 * fz * alpha);
        assert!(!linear.past_peak(fz, 1.0));
        assert_eq!(TireLaw::MagicFormula52(left).force(0.0, alpha), 0.0);
        // The cornering stiffness is the curve's slope at zero slip.
        let c = cornering_stiffness(&mf, fz);
        let law = TireLaw::MagicFormula52(SideTire::new(&mf, false, 0.0));
        let slope = (law.force(fz, 1e-4) - law.force(fz, -1e-4)) / 2e-4;
        assert!((slope - c).abs() < 1e-4 * c.abs(), "{slope} vs {c}");
    }
}
