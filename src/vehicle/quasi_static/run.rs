//! Time stepping of the double lane change and the run's metrics (docs/model.md).
//!
//! The state is (ℓ_left, ℓ_right, drift). Positions are exact at every evaluation (the corner
//! position solve is closed form), so only the strut lengths are integrated. The strut
//! equation ℓ̇ = −(S_linkage(t, ℓ) − S_elastic(ℓ))/C is stiff when K·dt/C ≫ 1 (very stiff
//! springs or VSA, light damping), and all of that stiffness sits in the elastic elements,
//! whose derivative is known in closed form; the linkage's part varies with ℓ only through
//! the geometry (a rate of a few 1/s). So the default integrator is the second-order
//! exponential Runge–Kutta method ETD2RK with the elastic elements as its linear part: exact
//! for them at any stiffness, two evaluations per step. `exponential_adaptive` is the same
//! method with error control (its first stage, the exponential Euler solution, is the
//! embedded lower-order estimate; docs/model.md, Integration). Explicit Euler (the paper's
//! scheme) and classical RK4 are available for comparison; both are unstable for stiff
//! designs.

use super::step::{self, Evaluation, Inputs, SlipHint, State, StepOutputs};
use crate::vehicle::integrate;
use crate::vehicle::metrics::Metrics;
use crate::vehicle::model::VehicleModel;
use crate::vehicle::run::{
    self, Failure, Observer, RunOutcome, RunStatus, lift_crossing, ride_frequency_hz,
};
use crate::vehicle::spec::Integrator;

/// One row of the quasi-static model's time series (its columns: [`super::COLUMNS`]).
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// Outputs of the evaluation at the start of the step.
    pub outputs: StepOutputs,
    /// Tire past the peak of its curve (left, right).
    pub saturated: [bool; 2],
}

/// Static motion ratios and the ride frequency of a design.
fn ride(model: &VehicleModel) -> Result<(f64, f64, f64, f64, f64), Failure> {
    let pose = model
        .corner
        .pose(model.corner.static_strut_length())
        .map_err(|e| Failure::TravelLimit(e.to_string()))?;
    let dz = pose.contact_rate.y;
    let motion_ratio = (1.0 / dz).abs();
    let vsa_motion_ratio = (pose.vsa_rate / dz).abs();
    let k_vsa = model.vsa.stiffness(model.vsa.r_soft_m);
    let wheel = model.spring_rate_n_per_m * motion_ratio.powi(2) + k_vsa * vsa_motion_ratio.powi(2);
    let frequency = ride_frequency_hz(model, wheel);
    Ok((motion_ratio, vsa_motion_ratio, wheel, k_vsa, frequency))
}

/// Run the manoeuvre. Never panics: failures end the run with a status, keeping the metrics
/// of the steps taken.
pub fn simulate(model: &VehicleModel, observer: &mut impl Observer) -> RunOutcome {
    let mut metrics = Metrics::open();
    let fail = |metrics: Metrics, t: f64, step: u64, e: Failure| RunOutcome {
        status: e.status(t, step),
        metrics: metrics.close(),
    };
    let statics = match step::statics(model) {
        Ok(s) => s,
        Err(e) => return fail(metrics, 0.0, 0, e),
    };
    match ride(model) {
        Ok((mr, mr_vsa, wheel, k_vsa, frequency)) => {
            metrics.motion_ratio = mr;
            metrics.vsa_motion_ratio = mr_vsa;
            metrics.wheel_rate_n_per_m = wheel;
            metrics.vsa_stiffness_n_per_m = k_vsa;
            metrics.ride_frequency_hz = frequency;
        }
        Err(e) => return fail(metrics, 0.0, 0, e),
    }
    let dt = model.simulation.dt_s;
    let steps = (model.duration_s / dt).round().max(1.0) as u64;
    let integrator = model.simulation.integrator;
    let adaptive = integrator == Integrator::ExponentialAdaptive;
    let tolerance = model.simulation.tolerance_m.unwrap_or(DEFAULT_TOLERANCE_M);
    // Fixed steps end at steps·dt (as they always have); adaptive ones at the duration, with
    // the smallest step bounded so that a run takes at most about 1000 times its fixed-step
    // count.
    let end = if adaptive {
        model.duration_s
    } else {
        steps as f64 * dt
    };
    let h_min = dt * 1e-3;
    let mut state = State {
        strut_m: statics.strut_m,
        drift_m: 0.0,
    };
    let mut r = initial_lever_position(model);
    let mut previous: [Option<StepOutputs>; 3] = [None, None, None];
    // (t, α_i) of the last three steps' first evaluations, for the warm start of the stages'
    // slip solves; the last stage's root and slope start the next step's.
    let mut slip_history: [Option<(f64, f64)>; 3] = [None; 3];
    // (t, slope) of the same solves: a stage's slope is extrapolated from them. The residual's
    // slope changes by about 1.5e-3 of itself per millisecond in the paper's manoeuvre, so the
    // last step's slope would leave the stage's first secant step an error of 1.5e-3 of the
    // start's, and the solve a third residual; the quadratic extrapolation is within about
    // 1e-6. (The next step's first evaluation starts from its last stage, at the same time.)
    let mut slope_history: [Option<(f64, f64)>; 3] = [None; 3];
    let mut last_stage: Option<(f64, Option<f64>)> = None;
    let memo = step::StepMemo::default();
    let mut t = 0.0;
    let mut h = dt;
    let mut n: u64 = 0;
    loop {
        let k_vsa = model.vsa.stiffness(r);
        let first_hint = extrapolate(slip_history, t).map(|h| match last_stage {
            Some((alpha, slope)) => SlipHint {
                center: alpha,
                slope,
                ..h
            },
            // Explicit Euler has no stage: the extrapolation and the last step's slope.
            None => SlipHint {
                slope: slope_history[0].map(|(_, s)| s),
                ..h
            },
        });
        let first_inputs = Inputs {
            detail: true,
            ..Inputs::at(model, t, k_vsa, first_hint)
        };
        let first = match step::evaluate_near(model, &statics, &first_inputs, &state, &memo) {
            Ok(e) => e,
            Err(e) => return fail(metrics, t, n, e),
        };
        slip_history = [
            Some((t, first.outputs.alpha_rad[0])),
            slip_history[0],
            slip_history[1],
        ];
        slope_history = [
            first.slip_slope.map(|s| (t, s)),
            slope_history[0],
            slope_history[1],
        ];
        let stage = std::cell::Cell::new(None);
        let f = |t: f64, x: &State| {
            let hint = extrapolate(slip_history, t).map(|h| SlipHint {
                slope: lagrange(slope_history, t),
                ..h
            });
            let inputs = Inputs::at(model, t, k_vsa, hint);
            let e = step::evaluate_near(model, &statics, &inputs, x, &memo)?;
            stage.set(Some((e.outputs.alpha_rad[0], e.slip_slope)));
            Ok(e)
        };
        record(
            &statics,
            &first.outputs,
            first.saturated,
            previous,
            adaptive,
            &mut metrics,
            observer,
        );
        previous = [Some(first.outputs), previous[0], previous[1]];
        let done = if adaptive {
            t >= end * (1.0 - 1e-12)
        } else {
            n == steps
        };
        if done {
            break;
        }
        // The step taken: dt, or for the adaptive integrator the largest h ≤ dt (and ≤ the
        // time left) whose error estimate meets the tolerance; `h` is then the next step's
        // first try.
        let mut taken = dt;
        let next = match integrator {
            Integrator::Euler => Ok(State::from_array(integrate::euler(
                &state.to_array(),
                &first.rate,
                dt,
            ))),
            Integrator::Rk4 => integrate::rk4(
                |t, x: &[f64; 3]| f(t, &State::from_array(*x)).map(|e| e.rate),
                t,
                &state.to_array(),
                &first.rate,
                dt,
            )
            .map(State::from_array),
            Integrator::Exponential => exponential(&f, t, &state, &first, dt).map(|(x, _)| x),
            Integrator::ExponentialAdaptive => loop {
                taken = h.min(end - t);
                let (next, error) = match exponential(&f, t, &state, &first, taken) {
                    Ok(step) => step,
                    Err(e) => break Err(e),
                };
                let factor = step_factor(error / tolerance);
                if error <= tolerance || taken <= h_min {
                    h = (taken * factor).clamp(h_min, dt);
                    break Ok(next);
                }
                h = (taken * factor).max(h_min);
            },
        };
        state = match next {
            Ok(s) if s.strut_m.iter().all(|l| l.is_finite()) && s.drift_m.is_finite() => s,
            Ok(_) => return fail(metrics, t + taken, n + 1, Failure::NonFinite("state")),
            Err(e) => return fail(metrics, t, n, e),
        };
        last_stage = stage.get();
        r = model
            .vsa
            .next_position(r, model.steering.inside_angle(t + taken), taken);
        n += 1;
        t = if adaptive {
            (t + taken).min(end)
        } else {
            n as f64 * dt
        };
        metrics.steps = n;
    }
    RunOutcome {
        status: RunStatus::Ok,
        metrics: metrics.close(),
    }
}

/// Default local-error tolerance of `exponential_adaptive` on the strut lengths \[m\].
pub const DEFAULT_TOLERANCE_M: f64 = 1e-4;

/// Step-size control of `exponential_adaptive` (Hairer, Nørsett and Wanner, *Solving Ordinary
/// Differential Equations I*, 2nd ed., Springer 1993, §II.4): the error estimate is that of
/// the embedded first-order solution, local error ∝ h², so the step that meets the tolerance
/// is h·(tol/err)^(1/2), taken with a safety factor and limited growth and shrinkage.
const SAFETY: f64 = 0.9;
const GROW_MAX: f64 = 2.0;
const SHRINK_MIN: f64 = 0.2;

/// The factor on the step for an error of `ratio` tolerances.
#[inline]
fn step_factor(ratio: f64) -> f64 {
    if ratio > 0.0 {
        (SAFETY / ratio.sqrt()).clamp(SHRINK_MIN, GROW_MAX)
    } else {
        GROW_MAX
    }
}

/// Extrapolation of the inside slip angle to time `t` from the last steps' (t, α_i)
/// ([`lagrange`]), with a bracket half-width that covers the curvature of its history; no
/// slope (the caller adds one).
fn extrapolate(history: [Option<(f64, f64)>; 3], t: f64) -> Option<SlipHint> {
    let center = lagrange(history, t)?;
    let half_width = match history {
        [Some((_, a2)), Some((_, a1)), _] => 2e-5 + 0.25 * (a2 - a1).abs(),
        _ => 1e-3,
    };
    Some(SlipHint {
        center,
        half_width,
        slope: None,
    })
}

/// The value at `t` of the polynomial through the last samples (t, y), newest first:
/// quadratic through three, linear through two, constant with one (Lagrange's form, so the
/// steps may differ in size); `None` without a sample.
fn lagrange(history: [Option<(f64, f64)>; 3], t: f64) -> Option<f64> {
    match history {
        [Some((t2, y2)), Some((t1, y1)), Some((t0, y0))] => {
            let w2 = (t - t1) * (t - t0) / ((t2 - t1) * (t2 - t0));
            let w1 = (t - t2) * (t - t0) / ((t1 - t2) * (t1 - t0));
            let w0 = (t - t2) * (t - t1) / ((t0 - t2) * (t0 - t1));
            Some(w2 * y2 + w1 * y1 + w0 * y0)
        }
        [Some((t1, y1)), Some((t0, y0)), _] => Some(y1 + (y1 - y0) * (t - t1) / (t1 - t0)),
        [Some((_, y)), ..] => Some(y),
        _ => None,
    }
}

/// Initial lever position: the schedule's setting for straight running.
fn initial_lever_position(model: &VehicleModel) -> f64 {
    model.vsa.target_position(model.steering.inside_angle(0.0))
}

/// The minimum of the parabola through three samples (t, y) around a sampled minimum (the
/// middle one no higher than its neighbours): (t*, y*), t* within the samples. `None` when
/// the middle sample is not a minimum or the parabola does not open upward.
fn parabolic_minimum(samples: [(f64, f64); 3]) -> Option<(f64, f64)> {
    let [(t0, y0), (t1, y1), (t2, y2)] = samples;
    if !(y1 <= y0 && y1 <= y2) {
        return None;
    }
    // y = y1 + b·u + a·u², u = t − t1.
    let (u0, u2) = (t0 - t1, t2 - t1);
    let (s0, s2) = ((y0 - y1) / u0, (y2 - y1) / u2);
    let a = (s2 - s0) / (u2 - u0);
    if a.is_nan() || a <= 0.0 {
        return None;
    }
    let b = s2 - a * u2;
    let u = (-b / (2.0 * a)).clamp(u0, u2);
    Some((t1 + u, y1 + u * (b + a * u)))
}

/// Where the parabola through three samples (t, y), all y > 0, first crosses zero after the
/// last of them and no later than `t_end`; `None` if it does not.
fn parabolic_crossing(samples: [(f64, f64); 3], t_end: f64) -> Option<f64> {
    let [(t0, y0), (ta, ya), (t1, y1)] = samples;
    if !(y0 > 0.0 && ya > 0.0 && y1 > 0.0) {
        return None;
    }
    // y = y1 + b·u + a·u², u = t − t1, through (t0, y0) and (ta, ya); the root in (0, u2].
    let (u0, ua, u2) = (t0 - t1, ta - t1, t_end - t1);
    let (s0, sa) = ((y0 - y1) / u0, (ya - y1) / ua);
    let a = (s0 - sa) / (u0 - ua);
    let b = sa - a * ua;
    let u = if a.abs() * u2 < 1e-12 * b.abs() {
        -y1 / b
    } else {
        // The root nearest u = 0 in the stable form 2c/(−b ∓ √(b² − 4ac)).
        let disc = b * b - 4.0 * a * y1;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        [q / a, y1 / q]
            .into_iter()
            .filter(|u| *u > 0.0 && *u <= u2)
            .fold(None, |best: Option<f64>, u| {
                Some(best.map_or(u, |b| b.min(u)))
            })?
    };
    (u > 0.0 && u <= u2).then_some(t1 + u)
}

/// Add one row to the metrics and pass it to the observer. `previous` are the three rows
/// before it (newest first), `saturated` its tires' saturation flags; with `refine`
/// (variable steps, which may be long) the wheel-lift margin between samples is the minimum
/// of the parabola through the three samples around a sampled minimum, rather than the
/// sample itself, and the lift time the parabola's zero rather than the chord's.
fn record(
    statics: &step::Statics,
    out: &StepOutputs,
    saturated: [bool; 2],
    previous: [Option<StepOutputs>; 3],
    refine: bool,
    metrics: &mut Metrics,
    observer: &mut impl Observer,
) {
    for side in 0..2 {
        let fz = out.normal_force_n[side];
        let static_fz = statics.normal_force_n[side];
        let ratio = fz / static_fz;
        if ratio < metrics.wheel_lift_margin {
            metrics.wheel_lift_margin = ratio;
            metrics.min_margin_time_s = out.t_s;
        }
        metrics.min_normal_force_n = metrics.min_normal_force_n.min(fz);
        if refine
            && let [Some(p1), Some(p0), _] = previous
            && let Some((t_min, ratio_min)) = parabolic_minimum([
                (p0.t_s, p0.normal_force_n[side] / static_fz),
                (p1.t_s, p1.normal_force_n[side] / static_fz),
                (out.t_s, ratio),
            ])
            && ratio_min < metrics.wheel_lift_margin
        {
            metrics.wheel_lift_margin = ratio_min;
            metrics.min_margin_time_s = t_min;
            metrics.min_normal_force_n = metrics.min_normal_force_n.min(ratio_min * static_fz);
        }
        if metrics.lift_time_s.is_none()
            && fz < 0.0
            && let Some(prev) = &previous[0]
        {
            let f0 = prev.normal_force_n[side];
            let linear = lift_crossing(prev.t_s, f0, out.t_s, fz);
            // The normal force has a kink where the wheel lifts (its lateral force drops out),
            // so the crossing is extrapolated from the three rows before it.
            let quadratic = match (&previous[1], &previous[2]) {
                (Some(p1), Some(p2)) if refine => parabolic_crossing(
                    [
                        (p2.t_s, p2.normal_force_n[side]),
                        (p1.t_s, p1.normal_force_n[side]),
                        (prev.t_s, f0),
                    ],
                    out.t_s,
                ),
                _ => None,
            };
            metrics.lift_time_s = Some(quadratic.unwrap_or(linear));
            metrics.lift_tire = Some(if side == 0 { "left" } else { "right" });
        }
        metrics.max_abs_alpha_deg = metrics
            .max_abs_alpha_deg
            .max(out.alpha_rad[side].abs().to_degrees());
    }
    metrics.max_roll_deg = metrics.max_roll_deg.max(out.roll_rad.abs().to_degrees());
    metrics.max_abs_ay_mps2 = metrics.max_abs_ay_mps2.max(out.ay_mps2.abs());
    metrics.least_squares_steps += u64::from(out.least_squares);
    metrics.saturated_steps += u64::from(saturated[0] || saturated[1]);
    metrics.max_closure_error_m = metrics.max_closure_error_m.max(out.closure_error_m);
    if !observer.wants_rows() {
        return;
    }
    observer.on_row(&run::Row::QuasiStatic(Row {
        outputs: *out,
        saturated,
    }));
}

/// φ₁(z) = (eᶻ − 1)/z, regular at 0.
#[inline]
fn phi1(z: f64) -> f64 {
    if z.abs() < 1e-5 {
        1.0 + z * (0.5 + z / 6.0)
    } else {
        z.exp_m1() / z
    }
}

/// φ₂(z) = (eᶻ − 1 − z)/z², regular at 0.
#[inline]
fn phi2(z: f64) -> f64 {
    if z.abs() < 1e-3 {
        0.5 + z * (1.0 / 6.0 + z / 24.0)
    } else {
        (z.exp_m1() - z) / (z * z)
    }
}

/// Second-order exponential Runge–Kutta step (ETD2RK, Cox and Matthews 2002) with the
/// elastic elements as the linear part L (diagonal, per strut; zero for the drift):
/// a = x + h·φ₁(hL)·f(x), x₊ = a + h·φ₂(hL)·(f(a) − f(x) − L·(a − x)).
/// Exact for the elastic elements at any stiffness; two evaluations per step.
///
/// Also returns the error estimate of the embedded pair: the first stage a is the
/// exponential Euler solution (first order), so max |x₊ − a| over the strut lengths \[m\]
/// estimates that method's local error (Hochbruck and Ostermann, "Exponential integrators",
/// Acta Numerica 19 (2010), §2.3); the step advances with the second-order x₊.
fn exponential(
    f: &impl Fn(f64, &State) -> Result<Evaluation, Failure>,
    t: f64,
    state: &State,
    first: &Evaluation,
    h: f64,
) -> Result<(State, f64), Failure> {
    let l = [
        first.elastic_rate_per_s[0],
        first.elastic_rate_per_s[1],
        0.0,
    ];
    let x = [state.strut_m[0], state.strut_m[1], state.drift_m];
    let mut a = [0.0; 3];
    for i in 0..3 {
        a[i] = x[i] + h * phi1(h * l[i]) * first.rate[i];
    }
    let a_state = State {
        strut_m: [a[0], a[1]],
        drift_m: a[2],
    };
    let fa = f(t + h, &a_state)?.rate;
    let mut next = [0.0; 3];
    for i in 0..3 {
        let nonlinear_change = fa[i] - first.rate[i] - l[i] * (a[i] - x[i]);
        next[i] = a[i] + h * phi2(h * l[i]) * nonlinear_change;
    }
    let error = (next[0] - a[0]).abs().max((next[1] - a[1]).abs());
    Ok((
        State {
            strut_m: [next[0], next[1]],
            drift_m: next[2],
        },
        error,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> VehicleModel {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("studies/base/peugeot307_paper.json");
        VehicleModel::load(&path).expect("paper vehicle")
    }

    /// Issue 10: the saturation flag is set past the curve's peak and only there, on both
    /// signs of the slip (the peak of this tire is at 15–18°).
    #[test]
    fn issue_10_saturation_flag_on_both_signs() {
        let model = paper();
        for (alpha_deg, past_peak) in [(8.0, false), (-8.0, false), (30.0, true), (-30.0, true)] {
            let alpha = f64::to_radians(alpha_deg);
            let flags = [0, 1].map(|side| model.side_tire(side, 0.0).past_peak(4000.0, alpha));
            assert_eq!(flags, [past_peak, past_peak], "α = {alpha_deg}°");
        }
    }

    /// The step's saturation flags, taken from its own tire evaluations at the root, are those
    /// of `past_peak` at its outputs, before and past the peak.
    #[test]
    fn step_saturation_flags_match_past_peak_at_the_outputs() {
        let model = paper();
        let statics = step::statics(&model).unwrap();
        let state = State {
            strut_m: statics.strut_m,
            drift_m: 0.0,
        };
        let mut seen = [false, false];
        for steer_deg in [0.5, 3.0, 8.0, 14.0, 20.0, 30.0] {
            let inside = f64::to_radians(steer_deg);
            let inputs = Inputs {
                t: 0.0,
                steer: [inside, model.steering.outside_angle(inside)],
                vsa_stiffness: 0.0,
                slip_hint: None,
                detail: false,
            };
            let e = step::evaluate(&model, &statics, &inputs, &state).unwrap();
            let o = &e.outputs;
            let expected: [bool; 2] = std::array::from_fn(|side| {
                let (fz, alpha, gamma) = (
                    o.normal_force_n[side],
                    o.alpha_rad[side],
                    o.inclination_rad[side],
                );
                model.side_tire(side, gamma).past_peak(fz, alpha)
            });
            assert_eq!(e.saturated, expected, "steer {steer_deg}°");
            seen[usize::from(expected[0] || expected[1])] = true;
        }
        assert_eq!(seen, [true, true], "both regimes are exercised");
    }
}
