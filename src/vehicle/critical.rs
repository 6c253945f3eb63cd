//! Critical severity of a driven track: the greatest entry speed at which the vehicle runs
//! the track with no wheel lift, by bisection on the speed.
//!
//! "No wheel lift" is a pass/fail outcome of one run: the run completes (status `ok`: no
//! stroke limit, rollover or failed step) and no wheel's normal force reaches zero
//! (`lift_time_s` is none). It is monotone in speed for the designs tried (more speed, more
//! lateral acceleration through the same cones) only up to a point: a driver with a fixed
//! preview time steers less at high speed and may run straight over the cones without a
//! lift. The search therefore wants the *first* pass/fail boundary above the bracket's lower
//! end (see [`critical_entry_speed`]).
//!
//! ## As a metric (the vehicle file's `critical_speed` section)
//! `"critical_speed": {"min_kph": 20, "max_kph": 100, "resolution_kph": 0.1}` (every field
//! optional, these are the defaults) makes every run of the file a critical-speed search
//! ([`run`]): the search runs at most 9 + ⌈log₂((max − min)/(8·resolution))⌉ simulations
//! (16 for the defaults), then the vehicle is run once more at the answer (or at `min_kph`
//! when no speed passes) and that run's outputs and metrics are the case's, with
//! `critical_speed_kph` (empty when no speed passes), `critical_speed_simulations` (every
//! simulation, the final run included) and `critical_speed_saturated` (1 when `max_kph`
//! passed, so the critical speed is above the range). The file's own `speed_kph` and
//! `entry_speed_kph` are not used. The metrics of the run at the critical speed compare
//! designs at equal severity: each at its own limit.

use super::metrics::CriticalMetrics;
use super::model::VehicleModel;
use super::run::{Discard, Observer, RunOutcome, RunStatus, simulate};
use super::spec::SCAN_STEPS;

/// Run the vehicle: one simulation, or with a `critical_speed` section the critical-speed
/// search and the run at its answer (see the module docs). What `simulate` and studies run.
pub fn run(model: &VehicleModel, observer: &mut impl Observer) -> RunOutcome {
    let Some(spec) = model.critical_speed else {
        return simulate(model, observer);
    };
    let found = critical_entry_speed(model, spec.min_kph, spec.max_kph, spec.resolution_kph);
    let speed = found.speed_kph.unwrap_or(spec.min_kph);
    let mut outcome = simulate(&at_entry_speed(model, speed), observer);
    outcome.metrics.critical = Some(CriticalMetrics {
        speed_kph: found.speed_kph,
        simulations: found.evaluations + 1,
        saturated: found.saturated,
    });
    outcome
}

/// The result of a critical-speed search.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalSpeed {
    /// Greatest passing entry speed found [km/h]: `None` when even the bracket's lower end
    /// fails; the upper end when every speed tried passes (then `saturated`).
    pub speed_kph: Option<f64>,
    /// The final bracket \[pass, fail\] [km/h].
    pub bracket_kph: [f64; 2],
    /// The upper end of the bracket passed: the critical speed is above it.
    pub saturated: bool,
    /// Simulations run.
    pub evaluations: u32,
}

/// Whether a run passes: completed, no wheel lifted.
pub fn passes_without_lift(outcome: &RunOutcome) -> bool {
    outcome.status == RunStatus::Ok && outcome.metrics.lift_time_s.is_none()
}

/// The model driven at entry speed `speed_kph` (the run's duration follows the speed unless
/// the file fixes it).
pub fn at_entry_speed(model: &VehicleModel, speed_kph: f64) -> VehicleModel {
    let mut m = model.clone();
    m.speed_m_per_s = speed_kph / 3.6;
    if let Some(t) = m.manoeuvre.track()
        && m.simulation.duration_s.is_none()
    {
        m.duration_s = t.duration_at(m.speed_m_per_s);
    }
    m
}

/// The greatest entry speed in \[`low_kph`, `high_kph`\] below which the vehicle runs the
/// track with no wheel lift, to `resolution_kph`: an ascending scan in eight equal steps
/// finds the first failing speed (at high speeds a driver with a fixed preview may steer too
/// little to lift a wheel, so "no lift" is not monotone over a wide bracket: the search
/// wants the first boundary), then bisection between it and the last passing speed. Takes
/// at most 9 + ⌈log₂((high − low)/(8·resolution))⌉ simulations (16 for 20–100 km/h at
/// 0.1 km/h).
pub fn critical_entry_speed(
    model: &VehicleModel,
    low_kph: f64,
    high_kph: f64,
    resolution_kph: f64,
) -> CriticalSpeed {
    let mut evaluations = 0;
    let mut passes = |v: f64| {
        evaluations += 1;
        passes_without_lift(&simulate(&at_entry_speed(model, v), &mut Discard))
    };
    let steps = SCAN_STEPS;
    let speed = |i: u32| low_kph + (high_kph - low_kph) * f64::from(i) / f64::from(steps);
    let mut last_pass = None;
    let mut first_fail = None;
    for i in 0..=steps {
        let v = speed(i);
        if passes(v) {
            last_pass = Some(v);
        } else {
            first_fail = Some(v);
            break;
        }
    }
    let (Some(mut lo), Some(mut hi)) = (last_pass, first_fail) else {
        let saturated = last_pass.is_some();
        return CriticalSpeed {
            speed_kph: last_pass,
            bracket_kph: [last_pass.unwrap_or(low_kph), first_fail.unwrap_or(high_kph)],
            saturated,
            evaluations,
        };
    };
    while hi - lo > resolution_kph {
        let mid = 0.5 * (lo + hi);
        if passes(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    CriticalSpeed {
        speed_kph: Some(lo),
        bracket_kph: [lo, hi],
        saturated: false,
        evaluations,
    }
}
