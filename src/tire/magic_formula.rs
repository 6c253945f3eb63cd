//! Lateral pure-slip Magic Formula: MF 5.2 / PAC2002 with camber and scaling factors, and the
//! simple B, C, D, E form.
//!
//! Everything here uses the **ISO sign** of the property file: the slip angle is
//! α = atan(v_y / v_x), the direction of the contact point's velocity in the wheel frame
//! (ISO 8855 / ISO-W: x forward, y left, z up), positive counter-clockwise seen from above;
//! a tyre of the usual kind gives a *negative* Fy for a positive α. The conversion to the
//! vehicle's sign lives in [`crate::tire::slip`] and nowhere else.
//!
//! Scope: steady-state lateral force under pure side slip (no longitudinal slip, no
//! relaxation length, no turn slip), nominal inflation pressure. Inputs in SI: Fz in N, α and
//! γ in rad; output in N.
//!
//! # References
//! - H. B. Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., Butterworth-Heinemann 2006, §4.3.2,
//!   eqs. (4.E19)–(4.E30) (MF 5.2 lateral pure slip), Appendix 3 (the 205/60R15 set).
//! - MSC Software, *Adams/Tire PAC2002 help*: the `.tir` key names used for the fields.

use crate::numerics::taylor::Memo;
use std::f64::consts::FRAC_PI_2;

/// A tyre law for the lateral force, in the ISO sign of the tyre's property file.
///
/// Implemented by [`MagicFormula`] and [`SimpleMagicFormula`]. The vehicle model holds a
/// [`MagicFormula`] (shared read-only across threads); the trait lets the inversion and the
/// tests use either.
pub trait LateralTire: Send + Sync {
    /// Lateral force Fy \[N\] (ISO sign) at normal load `fz_n` \[N\], ISO slip angle
    /// `alpha_iso_rad` \[rad\] and inclination (camber) angle `gamma_rad` \[rad\]. Exactly 0.0 for
    /// `fz_n <= 0` (the wheel is off the ground).
    fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, gamma_rad: f64) -> f64;
}

/// Scaling factors of the lateral pure-slip force (`[SCALING_COEFFICIENTS]`), all
/// dimensionless, 1 for the unscaled tyre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingCoefficients {
    /// LFZO: scale of the nominal load FNOMIN.
    pub lfzo: f64,
    /// LCY: scale of the shape factor Cy.
    pub lcy: f64,
    /// LMUY: scale of the peak friction coefficient μy (also scales SVy).
    pub lmuy: f64,
    /// LEY: scale of the curvature factor Ey.
    pub ley: f64,
    /// LKY: scale of the cornering stiffness Kya.
    pub lky: f64,
    /// LHY: scale of the horizontal shift SHy.
    pub lhy: f64,
    /// LVY: scale of the vertical shift SVy.
    pub lvy: f64,
    /// LGAY: scale of the inclination angle γ (PAC2002; absent, i.e. 1, in MF 6.x files).
    pub lgay: f64,
}

impl Default for ScalingCoefficients {
    /// All factors 1: the tyre as measured.
    fn default() -> Self {
        Self {
            lfzo: 1.0,
            lcy: 1.0,
            lmuy: 1.0,
            ley: 1.0,
            lky: 1.0,
            lhy: 1.0,
            lvy: 1.0,
            lgay: 1.0,
        }
    }
}

/// Lateral pure-slip coefficients (`[LATERAL_COEFFICIENTS]`), dimensionless; those
/// multiplying γ are per radian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralCoefficients {
    /// PCY1: shape factor Cy.
    pub pcy1: f64,
    /// PDY1: lateral friction μy at nominal load (negative in ISO sign for the usual tyre).
    pub pdy1: f64,
    /// PDY2: variation of μy with load.
    pub pdy2: f64,
    /// PDY3: variation of μy with γ² \[1/rad²\].
    pub pdy3: f64,
    /// PEY1: curvature Ey at nominal load.
    pub pey1: f64,
    /// PEY2: variation of Ey with load.
    pub pey2: f64,
    /// PEY3: asymmetry of Ey (multiplies sgn αy).
    pub pey3: f64,
    /// PEY4: asymmetry of Ey with camber \[1/rad\].
    pub pey4: f64,
    /// PKY1: maximum of Kya / FNOMIN \[1/rad\] (negative in ISO sign).
    pub pky1: f64,
    /// PKY2: load at which Kya peaks, in units of FNOMIN.
    pub pky2: f64,
    /// PKY3: variation of Kya with |γ| \[1/rad\].
    pub pky3: f64,
    /// PKY4: curvature of Kya over load (MF 6.x key; MF 5.2 / PAC2002 is the case PKY4 = 2).
    pub pky4: f64,
    /// PHY1: horizontal shift SHy at nominal load \[rad\].
    pub phy1: f64,
    /// PHY2: variation of SHy with load \[rad\].
    pub phy2: f64,
    /// PHY3: variation of SHy with γ (PAC2002; absent, i.e. 0, in MF 6.x files).
    pub phy3: f64,
    /// PVY1: vertical shift SVy / Fz at nominal load.
    pub pvy1: f64,
    /// PVY2: variation of SVy / Fz with load.
    pub pvy2: f64,
    /// PVY3: variation of SVy / Fz with γ \[1/rad\].
    pub pvy3: f64,
    /// PVY4: variation of SVy / Fz with γ and load \[1/rad\].
    pub pvy4: f64,
}

/// MF 5.2 / PAC2002 lateral pure-slip Magic Formula of one tyre (immutable model).
///
/// Fy0 = Dy·sin(Cy·atan(By·αy − Ey·(By·αy − atan(By·αy)))) + SVy with αy = α + SHy, the
/// factors as in [`MagicFormula::factors`]. Ey is clamped to ≤ 1, as the model requires.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagicFormula {
    /// FNOMIN: nominal wheel load \[N\], > 0.
    pub fnomin: f64,
    /// Scaling factors.
    pub scaling: ScalingCoefficients,
    /// Lateral pure-slip coefficients.
    pub lateral: LateralCoefficients,
}

/// The Magic Formula factors at one load and camber: what the force curve Fy(α) is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralFactors {
    /// Stiffness factor By \[1/rad\].
    pub by: f64,
    /// Shape factor Cy.
    pub cy: f64,
    /// Peak factor Dy = μy·Fz \[N\].
    pub dy: f64,
    /// Curvature factor Ey for αy > 0 (clamped to ≤ 1).
    pub ey_positive: f64,
    /// Curvature factor Ey for αy < 0 (clamped to ≤ 1).
    pub ey_negative: f64,
    /// Horizontal shift SHy \[rad\]: αy = α + SHy.
    pub shy: f64,
    /// Vertical shift SVy \[N\].
    pub svy: f64,
}

impl LateralFactors {
    /// Factors that make the force identically zero (a wheel off the ground).
    const OFF_GROUND: Self = Self {
        by: 0.0,
        cy: 0.0,
        dy: 0.0,
        ey_positive: 0.0,
        ey_negative: 0.0,
        shy: 0.0,
        svy: 0.0,
    };

    /// x = By·αy and the curvature factor Ey of its side, at ISO slip angle `alpha_rad`.
    #[inline]
    fn shifted(&self, alpha_rad: f64) -> (f64, f64) {
        let alpha_y = alpha_rad + self.shy;
        let ey = if alpha_y >= 0.0 {
            self.ey_positive
        } else {
            self.ey_negative
        };
        (self.by * alpha_y, ey)
    }

    /// Fy \[N\] at ISO slip angle `alpha_rad`, from these factors.
    #[inline]
    pub fn force(&self, alpha_rad: f64) -> f64 {
        self.dy * self.sine_argument(alpha_rad).sin() + self.svy
    }

    /// The sine's argument θ = Cy·atan g at ISO slip angle `alpha_rad` (what
    /// [`LateralFactors::past_peak`] reads), without the sine.
    #[inline]
    pub fn sine_argument(&self, alpha_rad: f64) -> f64 {
        let (bx, ey) = self.shifted(alpha_rad);
        self.cy * (bx - ey * (bx - bx.atan())).atan()
    }

    /// [`LateralFactors::force`] with its three transcendental calls through `memo` (exact
    /// to rounding, cheaper near the memo's last slip: [`crate::numerics::taylor`]), and the
    /// sine's argument θ = Cy·atan g, which [`LateralFactors::past_peak`] reads.
    #[inline]
    pub fn force_near(&self, alpha_rad: f64, memo: &CurveMemo) -> (f64, f64) {
        let (bx, ey) = self.shifted(alpha_rad);
        let theta = self.cy * memo.shape.atan(bx - ey * (bx - memo.slip.atan(bx)));
        (self.dy * memo.sine.sin(theta) + self.svy, theta)
    }

    /// Whether the curve's slope dFy/dα, at the point where the sine's argument is `theta`
    /// ([`LateralFactors::force_near`]), has the opposite sign to the cornering stiffness: the
    /// tyre works past the peak. From [`LateralFactors::slope`]'s closed form the slope's sign
    /// is that of By·Cy·Dy·cos θ (g′ > 0 for Ey ≤ 1), so no further call is needed: cos θ < 0
    /// exactly where π/2 < |θ| < 3π/2 (|θ| < Cy·π/2, and Cy < 3 for any real tyre; beyond,
    /// the cosine itself is taken). False where the slope is zero (no grip).
    #[inline]
    pub fn past_peak(&self, theta: f64) -> bool {
        let stiffness = self.by * self.cy * self.dy;
        let cos_negative = if theta.abs() < 1.5 * std::f64::consts::PI {
            theta.abs() > std::f64::consts::FRAC_PI_2
        } else {
            theta.cos() < 0.0
        };
        stiffness != 0.0 && cos_negative
    }

    /// The slope dFy/dα \[N/rad\] at ISO slip angle `alpha_rad`, in closed form: with
    /// x = By·αy, g = x − Ey·(x − atan x) and θ = Cy·atan g,
    /// dFy/dα = Dy·cos θ·Cy·By·g′(x)/(1 + g²), g′(x) = 1 − Ey·x²/(1 + x²) (≥ 0 for Ey ≤ 1).
    /// Its sign turns where θ passes ±π/2, the peak of the curve.
    #[inline]
    pub fn slope(&self, alpha_rad: f64) -> f64 {
        let (x, ey) = self.shifted(alpha_rad);
        let x2 = x * x;
        let g = x - ey * (x - x.atan());
        let dg = 1.0 - ey * x2 / (1.0 + x2);
        self.dy * (self.cy * g.atan()).cos() * self.cy * self.by * dg / (1.0 + g * g)
    }

    /// Cornering stiffness dFy/dα at αy = 0: By·Cy·Dy \[N/rad\] (negative in ISO sign).
    #[inline]
    pub fn cornering_stiffness(&self) -> f64 {
        self.by * self.cy * self.dy
    }
}

/// The transcendental calls of one curve evaluation ([`LateralFactors::force_near`]), kept
/// for the next evaluation at a nearby slip (a slip solve's second residual).
#[derive(Debug, Default)]
pub struct CurveMemo {
    slip: Memo,
    shape: Memo,
    sine: Memo,
}

/// A [`MagicFormula`] at one inclination (from [`MagicFormula::at_inclination`]): each
/// factor is its camber-dependent coefficient (computed once) times a polynomial in
/// dfz = (Fz − Fz0′)/Fz0′, so the factors at a load cost a few multiplications and no
/// transcendental call for the MF 5.2 case (PKY4 = 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InclinedTire {
    /// Fz0′ = FNOMIN·LFZO \[N\].
    fz0: f64,
    /// 1/Fz0′ \[1/N\].
    inverse_fz0: f64,
    /// SHy = shy\[0\] + shy\[1\]·dfz \[rad\].
    shy: [f64; 2],
    /// Cy.
    cy: f64,
    /// μy = mu_y\[0\] + mu_y\[1\]·dfz.
    mu_y: [f64; 2],
    /// Ey before its asymmetry, (PEY1 + PEY2·dfz)·LEY.
    ey: [f64; 2],
    /// The asymmetry factors 1 ∓ (PEY3 + PEY4·γy) for αy > 0 and αy < 0.
    ey_sides: [f64; 2],
    /// 1/(PKY2·Fz0′) \[1/N\].
    inverse_pky2_fz0: f64,
    /// PKY4.
    pky4: f64,
    /// PKY1·Fz0′·(1 − PKY3·|γy|)·LKY \[N/rad\].
    kya_scale: f64,
    /// SVy/Fz = svy\[0\] + svy\[1\]·dfz.
    svy: [f64; 2],
}

impl InclinedTire {
    /// The factors at normal load `fz_n` \[N\] (zero for `fz_n <= 0`): the formulas of
    /// [`MagicFormula::factors`].
    #[inline]
    pub fn factors(&self, fz_n: f64) -> LateralFactors {
        if !is_on_ground(fz_n) {
            return LateralFactors::OFF_GROUND;
        }
        let dfz = (fz_n - self.fz0) * self.inverse_fz0;
        let shy = self.shy[0] + self.shy[1] * dfz;
        let dy = (self.mu_y[0] + self.mu_y[1] * dfz) * fz_n;
        let e0 = self.ey[0] + self.ey[1] * dfz;
        let u = fz_n * self.inverse_pky2_fz0;
        // sin(2·atan u) = 2u/(1 + u²): the MF 5.2 case without two transcendental calls.
        let load_shape = if self.pky4 == 2.0 {
            2.0 * u / (1.0 + u * u)
        } else {
            (self.pky4 * u.atan()).sin()
        };
        let svy = fz_n * (self.svy[0] + self.svy[1] * dfz);
        if dy == 0.0 {
            // μy vanishes at this load: no grip, only the vertical shift (also 0 by μy).
            return LateralFactors {
                svy,
                shy,
                ..LateralFactors::OFF_GROUND
            };
        }
        LateralFactors {
            by: self.kya_scale * load_shape / (self.cy * dy),
            cy: self.cy,
            dy,
            ey_positive: (e0 * self.ey_sides[0]).min(1.0),
            ey_negative: (e0 * self.ey_sides[1]).min(1.0),
            shy,
            svy,
        }
    }

    /// [`InclinedTire::lateral_force`] through `memo`, with the factors and the sine's
    /// argument θ ([`LateralFactors::force_near`]; the force is 0.0 and θ 0.0 off the ground).
    #[inline]
    pub fn force_near(&self, fz_n: f64, alpha_iso_rad: f64, memo: &CurveMemo) -> (f64, f64) {
        if !is_on_ground(fz_n) {
            return (0.0, 0.0);
        }
        self.factors(fz_n).force_near(alpha_iso_rad, memo)
    }

    /// Lateral force Fy \[N\], ISO sign, at load `fz_n` \[N\] and ISO slip `alpha_iso_rad`
    /// \[rad\]; 0.0 for `fz_n <= 0`.
    #[inline]
    pub fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64) -> f64 {
        if !is_on_ground(fz_n) {
            return 0.0;
        }
        self.factors(fz_n).force(alpha_iso_rad)
    }
}

impl MagicFormula {
    /// The 205/60R15 91V tyre at 2.2 bar of Pacejka (2006), Appendix 3, Table A3.1, in ISO
    /// sign, all scaling factors 1 (the project's reference tyre; the same numbers as
    /// `studies/base/tire_205_60R15.tir`).
    pub fn pacejka_205_60r15() -> Self {
        Self {
            fnomin: 4000.0,
            scaling: ScalingCoefficients::default(),
            lateral: LateralCoefficients {
                pcy1: 1.193,
                pdy1: -0.990,
                pdy2: 0.145,
                pdy3: -11.23,
                pey1: -1.003,
                pey2: -0.537,
                pey3: -0.083,
                pey4: -4.787,
                pky1: -14.95,
                pky2: 2.130,
                pky3: -0.028,
                pky4: 2.0,
                phy1: 0.003,
                phy2: -0.001,
                phy3: 0.0,
                pvy1: 0.045,
                pvy2: -0.024,
                pvy3: -0.532,
                pvy4: 0.039,
            },
        }
    }

    /// The factors By, Cy, Dy, Ey, SHy, SVy at normal load `fz_n` \[N\] and inclination
    /// `gamma_rad` \[rad\] (Pacejka 2006, eqs. 4.E19–4.E30):
    ///
    /// ```text
    /// Fz0' = FNOMIN·LFZO            dfz = (Fz − Fz0')/Fz0'        γy = γ·LGAY
    /// SHy  = (PHY1 + PHY2·dfz)·LHY + PHY3·γy
    /// Cy   = PCY1·LCY
    /// μy   = (PDY1 + PDY2·dfz)·(1 − PDY3·γy²)·LMUY                Dy = μy·Fz
    /// Ey   = (PEY1 + PEY2·dfz)·(1 − (PEY3 + PEY4·γy)·sgn αy)·LEY  (≤ 1)
    /// Kya  = PKY1·Fz0'·sin(PKY4·atan(Fz/(PKY2·Fz0')))·(1 − PKY3·|γy|)·LKY
    /// By   = Kya/(Cy·Dy)
    /// SVy  = Fz·((PVY1 + PVY2·dfz)·LVY + (PVY3 + PVY4·dfz)·γy)·LMUY
    /// ```
    ///
    /// For `fz_n <= 0` all factors are zero (the force is zero).
    #[inline]
    pub fn factors(&self, fz_n: f64, gamma_rad: f64) -> LateralFactors {
        self.at_inclination(gamma_rad).factors(fz_n)
    }

    /// The tyre at a fixed inclination `gamma_rad` \[rad\]: the camber-dependent parts of the
    /// factors of [`MagicFormula::factors`] computed once, for many loads and slips at that
    /// inclination (a vehicle's slip solve within one time step).
    #[inline]
    pub fn at_inclination(&self, gamma_rad: f64) -> InclinedTire {
        let s = &self.scaling;
        let p = &self.lateral;
        let fz0 = self.fnomin * s.lfzo;
        let gamma_y = gamma_rad * s.lgay;
        let camber_mu = (1.0 - p.pdy3 * gamma_y * gamma_y) * s.lmuy;
        let asym = p.pey3 + p.pey4 * gamma_y;
        InclinedTire {
            fz0,
            shy: [p.phy1 * s.lhy + p.phy3 * gamma_y, p.phy2 * s.lhy],
            cy: p.pcy1 * s.lcy,
            mu_y: [p.pdy1 * camber_mu, p.pdy2 * camber_mu],
            ey: [p.pey1 * s.ley, p.pey2 * s.ley],
            ey_sides: [1.0 - asym, 1.0 + asym],
            inverse_fz0: 1.0 / fz0,
            inverse_pky2_fz0: 1.0 / (p.pky2 * fz0),
            pky4: p.pky4,
            kya_scale: p.pky1 * fz0 * (1.0 - p.pky3 * gamma_y.abs()) * s.lky,
            svy: [
                (p.pvy1 * s.lvy + p.pvy3 * gamma_y) * s.lmuy,
                (p.pvy2 * s.lvy + p.pvy4 * gamma_y) * s.lmuy,
            ],
        }
    }

    /// Lateral force Fy \[N\], ISO sign, at normal load `fz_n` \[N\], ISO slip angle
    /// `alpha_iso_rad` \[rad\] and inclination `gamma_rad` \[rad\]. Exactly 0.0 for `fz_n <= 0`
    /// (off the ground); continuous as `fz_n → 0+`, since Dy, SVy → 0 with Fz while By stays
    /// finite.
    ///
    /// ```
    /// use pushrod::tire::MagicFormula;
    /// let tire = MagicFormula::pacejka_205_60r15();
    /// let fy = tire.lateral_force(4000.0, 0.021, 0.0);
    /// assert!((fy - -910.5073904).abs() < 1e-3); // Oracle table, Fz = 4000 N
    /// assert_eq!(tire.lateral_force(0.0, 0.1, 0.0), 0.0);
    /// ```
    #[inline]
    pub fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, gamma_rad: f64) -> f64 {
        if !is_on_ground(fz_n) {
            return 0.0;
        }
        self.factors(fz_n, gamma_rad).force(alpha_iso_rad)
    }

    /// Cornering stiffness By·Cy·Dy = Kya \[N/rad\], the slope dFy/dα at αy = 0 (ISO sign, so
    /// negative for the usual tyre). Zero for `fz_n <= 0`.
    #[inline]
    pub fn cornering_stiffness(&self, fz_n: f64, gamma_rad: f64) -> f64 {
        self.factors(fz_n, gamma_rad).cornering_stiffness()
    }

    /// The extremum of the curve Fy(α) on one side: `(alpha_iso_rad, fy_n)`.
    ///
    /// `positive_side` selects αy = α + SHy > 0 (the negative-force side of a usual ISO tyre)
    /// or αy < 0. Where Cy > 1 the extremum is the point where the sine's argument reaches
    /// π/2, so the force there is exactly SVy ± Dy; it is found by solving that condition
    /// with [`crate::numerics::find_root`] to 1e-12 rad. Where the curve has no interior
    /// extremum within |αy| ≤ [`SLIP_LIMIT_RAD`] (Cy ≤ 1, or Ey close to 1) the extremum is
    /// the end of that range. For `fz_n <= 0` it is `(0.0, 0.0)`.
    ///
    /// ```
    /// use pushrod::tire::MagicFormula;
    /// let tire = MagicFormula::pacejka_205_60r15();
    /// let (alpha, fy) = tire.peak(4000.0, 0.0, true);
    /// let f = tire.factors(4000.0, 0.0);
    /// assert!(alpha > 0.0 && (fy - (f.svy + f.dy)).abs() < 1e-9);
    /// ```
    pub fn peak(&self, fz_n: f64, gamma_rad: f64, positive_side: bool) -> (f64, f64) {
        if !is_on_ground(fz_n) {
            return (0.0, 0.0);
        }
        let factors = self.factors(fz_n, gamma_rad);
        let side = Side::of(&factors, positive_side);
        let alpha = side.alpha(side.peak_slip());
        (alpha, factors.force(alpha))
    }
}

impl LateralTire for MagicFormula {
    #[inline]
    fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, gamma_rad: f64) -> f64 {
        MagicFormula::lateral_force(self, fz_n, alpha_iso_rad, gamma_rad)
    }
}

/// True for a positive load; false for `fz_n <= 0` and for NaN, so a NaN load gives a zero
/// force, never a panic.
#[inline]
pub(crate) fn is_on_ground(fz_n: f64) -> bool {
    fz_n > 0.0
}

/// Largest |αy| \[rad\] the solvers consider: 90°, beyond which a slip angle means nothing.
pub const SLIP_LIMIT_RAD: f64 = FRAC_PI_2;

/// One side (αy > 0 or αy < 0) of a force curve, written as a magnitude curve
/// Fy = SVy + `sign`·m(t), with t = |αy| ≥ 0 and m(t) = |Dy|·sin(Cy·atan(g(|By|·t))),
/// g(x) = x − Ey·(x − atan x). For Ey ≤ 1, g is increasing, so m rises until
/// Cy·atan(g) = π/2 (the peak).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Side {
    /// +1 for αy > 0, −1 for αy < 0.
    pub sigma: f64,
    /// Sign of the force change on this side: sgn(Dy·By)·σ.
    pub sign: f64,
    /// |By| \[1/rad\].
    pub b: f64,
    /// Cy.
    pub c: f64,
    /// |Dy| \[N\].
    pub d: f64,
    /// Ey on this side.
    pub e: f64,
    /// SHy \[rad\].
    pub shy: f64,
    /// SVy \[N\].
    pub svy: f64,
}

impl Side {
    pub fn of(f: &LateralFactors, positive_side: bool) -> Self {
        let sigma = if positive_side { 1.0 } else { -1.0 };
        Self {
            sigma,
            sign: (f.dy * f.by).signum() * sigma,
            b: f.by.abs(),
            c: f.cy,
            d: f.dy.abs(),
            e: if positive_side {
                f.ey_positive
            } else {
                f.ey_negative
            },
            shy: f.shy,
            svy: f.svy,
        }
    }

    /// The side whose forces lie beyond SVy in the direction of `target_fy_n`.
    pub fn toward(f: &LateralFactors, target_fy_n: f64) -> Self {
        let positive = Self::of(f, true);
        if (target_fy_n - f.svy) * positive.sign >= 0.0 {
            positive
        } else {
            Self::of(f, false)
        }
    }

    /// ISO slip angle \[rad\] at slip magnitude `t` on this side.
    #[inline]
    pub fn alpha(&self, t: f64) -> f64 {
        self.sigma * t - self.shy
    }

    /// g(x) = x − E·(x − atan x).
    #[inline]
    pub fn g(&self, x: f64) -> f64 {
        x - self.e * (x - x.atan())
    }

    /// Largest value of the sine's argument Cy·atan(g) on the rising branch within the slip
    /// limit, ≤ π/2.
    fn theta_max(&self) -> f64 {
        (self.c * self.g(self.b * SLIP_LIMIT_RAD).atan()).min(FRAC_PI_2)
    }

    /// Largest force magnitude |Fy − SVy| reachable on this side \[N\].
    pub fn reach_n(&self) -> f64 {
        self.d * self.theta_max().sin()
    }

    /// True if the curve has its extremum inside the slip range: Cy > 1 and the sine's
    /// argument reaches π/2 before |αy| = [`SLIP_LIMIT_RAD`].
    pub fn has_interior_peak(&self) -> bool {
        self.c > 1.0 && self.theta_max() >= FRAC_PI_2
    }

    /// Slip magnitude t \[rad\] of the extremum on this side.
    pub fn peak_slip(&self) -> f64 {
        if self.has_interior_peak() {
            self.solve_g(FRAC_PI_2 / self.c)
        } else {
            SLIP_LIMIT_RAD
        }
    }

    /// A bracket \[lo, hi\] of t where atan(g(|By|·t)) = ψ (0 ≤ ψ < π/2), from
    /// min(1, 1 − E)·x ≤ g(x) ≤ max(1, 1 − E)·x, widened by 1e-9 against rounding and clipped
    /// to the slip range.
    pub fn bracket(&self, psi: f64) -> (f64, f64) {
        self.bracket_of(psi.tan())
    }

    /// [`Side::bracket`] for g(|By|·t) = φ.
    fn bracket_of(&self, phi: f64) -> (f64, f64) {
        let x_a = phi;
        let x_b = if self.e < 1.0 {
            phi / (1.0 - self.e)
        } else {
            f64::INFINITY
        };
        let (x_lo, x_hi) = if x_a <= x_b { (x_a, x_b) } else { (x_b, x_a) };
        let lo = (x_lo * (1.0 - 1e-9) / self.b).max(0.0);
        let hi = (x_hi * (1.0 + 1e-9) / self.b).min(SLIP_LIMIT_RAD);
        (lo.min(hi), hi)
    }

    /// t \[rad\] where atan(g(|By|·t)) = ψ, to 1e-12 rad (the end of the slip range if ψ lies
    /// beyond it).
    ///
    /// The bracket from [`Side::bracket`] is first narrowed by Halley steps on
    /// h(x) = g(x) − tan ψ, x = |By|·t, to a few ulps around their limit. Brent's method ([`crate::numerics::find_root`]) then certifies the root
    /// by the sign change on that narrow bracket, or, should the narrowing have missed,
    /// solves on the full bracket. This keeps argmin's per-iteration overhead (tens of ns)
    /// off the hot path: see docs/performance.md.
    pub fn solve_g(&self, psi: f64) -> f64 {
        let phi = psi.tan();
        let (lo, hi) = self.bracket_of(phi);
        if hi <= 0.0 || phi <= 0.0 {
            return 0.0;
        }
        let h = |t: f64| self.g(self.b * t) - phi;
        let settings = crate::numerics::RootSettings {
            tol: 1e-12,
            max_iters: 100,
        };
        // Halley steps on h(x) = g(x) − φ, x = |By|·t, with h' = 1 − E·x²/(1 + x²) ≥
        // min(1, 1 − E) > 0 and h'' = −2E·x/(1 + x²)². Convergence is cubic, so once a step is
        // below 1e-6·x the remaining error is far below rounding; the narrow bracket is then a
        // few ulps wide. It is a guess that Brent's sign check below certifies (or rejects,
        // falling back to the full bracket), so no extra evaluation is spent on a bound.
        let mut x = 0.5 * (lo + hi) * self.b;
        let mut converged = false;
        if self.e < 1.0 {
            for _ in 0..HALLEY_STEPS {
                let hx = self.g(x) - phi;
                let q = 1.0 / (1.0 + x * x);
                let d1 = 1.0 - self.e * x * x * q;
                let d2 = -2.0 * self.e * x * q * q;
                let step = 2.0 * hx * d1 / (2.0 * d1 * d1 - hx * d2);
                // max/min rather than clamp: no panic whatever the bracket.
                x = (x - step).max(lo * self.b).min(hi * self.b);
                if step.abs() <= 1e-6 * x {
                    converged = true;
                    break;
                }
            }
        }
        let t = x / self.b;
        let width = if converged {
            64.0 * f64::EPSILON * t + f64::MIN_POSITIVE
        } else {
            hi - lo
        };
        let narrow = ((t - width).max(lo), (t + width).min(hi));
        let solved = crate::numerics::find_root(h, narrow.0, narrow.1, &settings)
            .or_else(|_| crate::numerics::find_root(h, lo, hi, &settings));
        match solved {
            Ok(root) => root.x,
            Err(crate::numerics::NumericsFailure::NotConverged { x, .. }) => x,
            // g is continuous and increasing and the bracket comes from bounds on g, so a
            // missing sign change means phi lies beyond the slip range: its end is the answer.
            Err(_) => {
                if h(hi) < 0.0 {
                    hi
                } else {
                    lo
                }
            }
        }
    }
}

/// Most Halley steps that narrow the bracket before Brent's method (cubic convergence from
/// a bracket whose ends differ by a factor 1 − E reaches rounding in about 3).
const HALLEY_STEPS: usize = 8;

/// The simple Magic Formula Fy = D·sin(C·atan(B·α − E·(B·α − atan(B·α)))), D = d·Fz
/// (Pacejka 2006, eq. 4.49), ISO sign. No shifts, no camber dependence.
///
/// `d` is the peak friction coefficient, so the peak grows in proportion to the load, and
/// B·C·D = b·c·d·Fz: the cornering stiffness is proportional to load too. For an ISO-sign
/// tyre of the usual kind b > 0 and d < 0 (Fy opposes α).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleMagicFormula {
    /// Stiffness factor B \[1/rad\].
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak factor per unit normal load: D = d·Fz (so d is the friction coefficient).
    pub d: f64,
    /// Curvature factor E (≤ 1).
    pub e: f64,
}

impl SimpleMagicFormula {
    /// Lateral force Fy \[N\], ISO sign; exactly 0.0 for `fz_n <= 0`. `gamma_rad` is ignored.
    ///
    /// ```
    /// use pushrod::tire::SimpleMagicFormula;
    /// let tire = SimpleMagicFormula { b: 10.0, c: 1.3, d: -1.0, e: 0.0 };
    /// assert_eq!(tire.lateral_force(4000.0, 0.0, 0.0), 0.0);
    /// assert!(tire.lateral_force(4000.0, 0.05, 0.0) < 0.0);
    /// ```
    #[inline]
    pub fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, _gamma_rad: f64) -> f64 {
        if !is_on_ground(fz_n) {
            return 0.0;
        }
        let bx = self.b * alpha_iso_rad;
        self.d * fz_n * (self.c * (bx - self.e * (bx - bx.atan())).atan()).sin()
    }
}

impl LateralTire for SimpleMagicFormula {
    #[inline]
    fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, gamma_rad: f64) -> f64 {
        SimpleMagicFormula::lateral_force(self, fz_n, alpha_iso_rad, gamma_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const fn assert_send_sync<T: Send + Sync>() {}
    const _: () = assert_send_sync::<MagicFormula>();
    const _: () = assert_send_sync::<SimpleMagicFormula>();

    /// The closed-form slope against a central difference of the force, on both sides of the
    /// peak and of αy = 0, at several loads and inclinations.
    #[test]
    fn slope_matches_the_finite_difference() {
        let tire = MagicFormula::pacejka_205_60r15();
        let h = 1e-6;
        for fz in [800.0, 4000.0, 7000.0] {
            for gamma in [-0.05, 0.0, 0.04] {
                let f = tire.at_inclination(gamma).factors(fz);
                assert_eq!(f, tire.factors(fz, gamma));
                for alpha in [-0.6, -0.25, -0.02, 0.01, 0.3, 0.7] {
                    let fd = (f.force(alpha + h) - f.force(alpha - h)) / (2.0 * h);
                    let slope = f.slope(alpha);
                    assert!(
                        (slope - fd).abs() <= 1e-6 * f.cornering_stiffness().abs(),
                        "Fz {fz}, γ {gamma}, α {alpha}: {slope} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn bracket_contains_the_solution() {
        let tire = MagicFormula::pacejka_205_60r15();
        for fz in [500.0, 2000.0, 4000.0, 8000.0] {
            for positive in [true, false] {
                let side = Side::of(&tire.factors(fz, 0.05), positive);
                for psi in [1e-6, 0.1, 0.7, 1.2, FRAC_PI_2 / side.c] {
                    let (lo, hi) = side.bracket(psi);
                    let phi = psi.tan();
                    assert!(side.g(side.b * lo) <= phi && side.g(side.b * hi) >= phi);
                }
            }
        }
    }
}
