//! The explicit integrators both vehicle models offer for comparison and order tests
//! (`simulation.integrator`: `euler`, `rk4`), over a state of `N` reals. Each model's default,
//! stiff method is its own: the quasi-static model's exponential Runge–Kutta ETD2RK
//! (`quasi_static::run`), the dynamic model's Rosenbrock W-method ROS2 (`dynamic::run`); the
//! file's `exponential` selects it (docs/model.md, Integration).

/// x + h·k.
#[inline]
pub fn axpy<const N: usize>(x: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

/// One explicit Euler step of size `h` from `x`, whose rate is `k1`.
#[inline]
pub fn euler<const N: usize>(x: &[f64; N], k1: &[f64; N], h: f64) -> [f64; N] {
    axpy(x, h, k1)
}

/// One classical Runge–Kutta step of size `h` from (t, x), whose rate is `k1`, with the rate
/// function `f`: x + h/6·(k₁ + 2k₂ + 2k₃ + k₄).
pub fn rk4<const N: usize, E>(
    f: impl Fn(f64, &[f64; N]) -> Result<[f64; N], E>,
    t: f64,
    x: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> Result<[f64; N], E> {
    let k2 = f(t + 0.5 * h, &axpy(x, 0.5 * h, k1))?;
    let k3 = f(t + 0.5 * h, &axpy(x, 0.5 * h, &k2))?;
    let k4 = f(t + h, &axpy(x, h, &k3))?;
    Ok(std::array::from_fn(|i| {
        x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = λx from x = 1 over [0, 1] in n steps: the global error of Euler falls as h, that
    /// of RK4 as h⁴ (each halving of h divides it by 2 and 16).
    #[test]
    fn the_orders_are_one_and_four() {
        let lambda = -1.3;
        let f = |_t: f64, x: &[f64; 1]| Ok::<_, ()>([lambda * x[0]]);
        let error = |n: u32, rk: bool| {
            let h = 1.0 / f64::from(n);
            let mut x = [1.0];
            for i in 0..n {
                let k1 = f(0.0, &x).unwrap();
                x = if rk {
                    rk4(f, f64::from(i) * h, &x, &k1, h).unwrap()
                } else {
                    euler(&x, &k1, h)
                };
            }
            (x[0] - lambda.exp()).abs()
        };
        let euler_ratio = error(100, false) / error(200, false);
        let rk4_ratio = error(20, true) / error(40, true);
        assert!((euler_ratio - 2.0).abs() < 0.05, "Euler {euler_ratio}");
        assert!((rk4_ratio - 16.0).abs() < 0.5, "RK4 {rk4_ratio}");
    }
}
