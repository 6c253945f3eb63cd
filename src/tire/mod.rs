//! Stand-in Magic Formula (replaced by the tire branch).

/// A lateral tire law in ISO slip and sign.
pub trait LateralTire: Send + Sync {
    /// Lateral force [N] at load `fz_n`, ISO slip `alpha_iso_rad`, inclination `gamma_rad`.
    fn lateral_force(&self, fz_n: f64, alpha_iso_rad: f64, gamma_rad: f64) -> f64;
}

/// MF 5.2 lateral pure slip coefficients.
#[derive(Debug, Clone)]
#[allow(missing_docs)]
pub struct MagicFormula {
    pub fnomin: f64,
    pub pcy1: f64,
    pub pdy1: f64,
    pub pdy2: f64,
    pub pdy3: f64,
    pub pey1: f64,
    pub pey2: f64,
    pub pey3: f64,
    pub pey4: f64,
    pub pky1: f64,
    pub pky2: f64,
    pub pky3: f64,
    pub phy1: f64,
    pub phy2: f64,
    pub phy3: f64,
    pub pvy1: f64,
    pub pvy2: f64,
    pub pvy3: f64,
    pub pvy4: f64,
}

impl MagicFormula {
    /// The 205/60R15 set of the oracle.
    pub fn oracle_205_60r15() -> Self {
        Self {
            fnomin: 4000.0,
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
            phy1: 0.003,
            phy2: -0.001,
            phy3: 0.0,
            pvy1: 0.045,
            pvy2: -0.024,
            pvy3: -0.532,
            pvy4: 0.039,
        }
    }
}

impl LateralTire for MagicFormula {
    fn lateral_force(&self, fz: f64, alpha: f64, gamma: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        let dfz = (fz - self.fnomin) / self.fnomin;
        let shy = self.phy1 + self.phy2 * dfz + self.phy3 * gamma;
        let ay = alpha + shy;
        let cy = self.pcy1;
        let mu = (self.pdy1 + self.pdy2 * dfz) * (1.0 - self.pdy3 * gamma * gamma);
        let dy = mu * fz;
        let ey = ((self.pey1 + self.pey2 * dfz)
            * (1.0 - (self.pey3 + self.pey4 * gamma) * ay.signum()))
        .min(1.0);
        let kya = self.pky1
            * self.fnomin
            * (2.0 * (fz / (self.pky2 * self.fnomin)).atan()).sin()
            * (1.0 - self.pky3 * gamma.abs());
        let by = kya / (cy * dy);
        let svy = fz * ((self.pvy1 + self.pvy2 * dfz) + (self.pvy3 + self.pvy4 * dfz) * gamma);
        let bx = by * ay;
        dy * (cy * (bx - ey * (bx - bx.atan())).atan()).sin() + svy
    }
}
