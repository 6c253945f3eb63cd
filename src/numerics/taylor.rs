//! Transcendental functions re-evaluated near their last argument from its Taylor polynomial.
//!
//! A slip solve evaluates its residual at a warm start and then at the corrected point, a few
//! 1e-7 rad away (docs/performance.md). Each residual is a chain of `tan`, `atan` and `sin`
//! calls, and the second one's arguments all lie within about 1e-5 of the first one's. A
//! [`Memo`] keeps the value and the first three derivatives at its last full evaluation
//! (algebraic in the value: no further transcendental call) and answers an argument within
//! [`RADIUS`] of it from the cubic Taylor polynomial. The remainder is at most
//! |f⁗|·h⁴/24 ≤ 3.4e-20·max|f⁗| for |h| ≤ RADIUS, far below the rounding of the full
//! evaluation (≈ 1.1e-16 relative): for these functions and arguments (|f⁗| ≤ 24 for `atan`
//! and `sin`, and for `tan` at |u| ≤ 1) the polynomial is as exact as the library call.

use std::cell::Cell;

/// Largest distance |u − u₀| from the last full evaluation at which a [`Memo`] answers from
/// the expansion.
pub const RADIUS: f64 = 3e-5;

/// f(u₀) and the Taylor coefficients f′(u₀), f″(u₀)/2, f‴(u₀)/6.
#[derive(Debug, Clone, Copy)]
struct Expansion {
    at: f64,
    coefficients: [f64; 4],
}

impl Expansion {
    /// The cubic at `u`, if `u` is within [`RADIUS`] of the expansion point.
    #[inline]
    fn near(&self, u: f64) -> Option<f64> {
        let h = u - self.at;
        let [c0, c1, c2, c3] = self.coefficients;
        if h.abs() <= RADIUS {
            Some(c0 + h * (c1 + h * (c2 + h * c3)))
        } else {
            None
        }
    }
}

/// The last full evaluation of one function of one call site, reused near its argument.
/// Each `Memo` serves one function: calling [`Memo::atan`] and [`Memo::sin`] on the same one
/// would answer one with the other's expansion.
#[derive(Debug, Default)]
pub struct Memo(Cell<Option<Expansion>>);

impl Memo {
    /// An empty memo (the first call evaluates in full).
    pub const fn new() -> Self {
        Self(Cell::new(None))
    }

    #[inline]
    fn answer(&self, u: f64, expand: impl FnOnce(f64) -> [f64; 4]) -> f64 {
        if let Some(e) = self.0.get()
            && let Some(value) = e.near(u)
        {
            return value;
        }
        let coefficients = expand(u);
        self.0.set(Some(Expansion {
            at: u,
            coefficients,
        }));
        coefficients[0]
    }

    /// atan u: f′ = q, f″/2 = −u·q², f‴/6 = (3u² − 1)·q³/3 with q = 1/(1 + u²).
    #[inline]
    pub fn atan(&self, u: f64) -> f64 {
        self.answer(u, |u| {
            let q = 1.0 / (1.0 + u * u);
            [u.atan(), q, -u * q * q, (u * u - 1.0 / 3.0) * q * q * q]
        })
    }

    /// tan u: with t = tan u and s = 1 + t², f′ = s, f″/2 = t·s, f‴/6 = s·(1 + 3t²)/3.
    #[inline]
    pub fn tan(&self, u: f64) -> f64 {
        self.answer(u, |u| {
            let t = u.tan();
            let s = 1.0 + t * t;
            [t, s, t * s, s * (1.0 / 3.0 + t * t)]
        })
    }

    /// sin u: f′ = cos u, f″/2 = −sin u/2, f‴/6 = −cos u/6. The cosine is √((1 − s)(1 + s))
    /// with its sign from the quadrant where that is exact to a few ulps (|sin u| ≤ 0.9); near
    /// the extremes of the sine, and beyond |u| ≤ 3π/2, it is `cos` itself.
    #[inline]
    pub fn sin(&self, u: f64) -> f64 {
        self.answer(u, |u| {
            let s = u.sin();
            let c = if s.abs() <= 0.9 && u.abs() <= 1.5 * std::f64::consts::PI {
                let c = ((1.0 - s) * (1.0 + s)).sqrt();
                if u.abs() <= std::f64::consts::FRAC_PI_2 {
                    c
                } else {
                    -c
                }
            } else {
                u.cos()
            };
            [s, c, -0.5 * s, -c / 6.0]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo's answer at u₀ + h after a full evaluation at u₀, against the library call.
    fn check(f: fn(f64) -> f64, memoized: fn(&Memo, f64) -> f64, u0: f64) {
        for h in [0.0, 1e-9, -3e-7, 1e-5, -0.999 * RADIUS, 0.999 * RADIUS] {
            let memo = Memo::new();
            assert_eq!(memoized(&memo, u0), f(u0));
            let (got, want) = (memoized(&memo, u0 + h), f(u0 + h));
            // Answered from the expansion at u0, not evaluated again.
            assert_eq!(memo.0.get().map(|e| e.at), Some(u0));
            let scale = want.abs().max(1e-3);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * scale,
                "u0 = {u0}, h = {h}: {got} vs {want}"
            );
        }
        // Beyond the radius it evaluates in full, and the new expansion serves from there.
        let memo = Memo::new();
        memoized(&memo, u0);
        let far = u0 + 2.0 * RADIUS;
        assert_eq!(memoized(&memo, far), f(far));
        assert_eq!(memo.0.get().map(|e| e.at), Some(far));
        let (got, want) = (memoized(&memo, far + 1e-6), f(far + 1e-6));
        assert!((got - want).abs() <= 4.0 * f64::EPSILON * want.abs().max(1e-3));
    }

    #[test]
    fn expansions_agree_with_the_library_within_rounding() {
        for u in [-2.0, -0.7, -0.05, 0.0, 1e-4, 0.3, 1.2, 40.0] {
            check(f64::atan, Memo::atan, u);
        }
        for u in [-1.0, -0.2, 0.0, 0.003, 0.6, 1.0] {
            check(f64::tan, Memo::tan, u);
        }
        // Both quadrants of the sine's argument, near its peak and past it.
        let peak = std::f64::consts::FRAC_PI_2;
        for u in [
            -4.0,
            -1.9,
            -peak + 1e-4,
            -0.4,
            0.0,
            0.2,
            1.1,
            peak - 3e-8,
            1.6,
            2.5,
            4.5,
        ] {
            check(f64::sin, Memo::sin, u);
        }
    }
}
