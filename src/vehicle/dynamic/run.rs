//! Time stepping of the dynamic vehicle and its metrics (docs/model-dynamic.md).
//!
//! **Integrator.** The state mixes slow rigid-body motion (v, r, roll and heave) with stiff
//! first-order suspension equations: the massless front corners and rear wheels move through
//! their dampers, ξ̇ = −(K/C)·ξ + …, with K the spring, VSA, stops, ARB and the tire in
//! series (K·dt/C reaches 10² for stiff designs). The default is the two-stage linearly
//! implicit Rosenbrock W-method ROS2 (Verwer, Spee, Blom and Hundsdorfer 1999), with
//! γ = 1 + 1/√2:
//!
//!   (I − γ·h·J)·k₁ = f(x), (I − γ·h·J)·k₂ = f(x + h·k₁) − 2·k₁, x₊ = x + h·(3/2·k₁ + 1/2·k₂).
//!
//! J is the analytic stiff part of the Jacobian: the vertical block (heave, roll, strut
//! lengths and rear travels, 8×8, including the two struts' coupling through a front ARB, the
//! rear wheels' through the axle's anti-roll part, and the tires' vertical stiffness) and the
//! tires' relaxation (−V/σ). ROS2 is second order for any J (a W-method) and L-stable where J
//! is exact, so the stiff elastic part is handled as the quasi-static model's exponential
//! update handles it; the rigid-body rows (J = 0 there) reduce to Heun's explicit trapezoidal
//! rule. `simulation.integrator`: `exponential` (default) selects ROS2, `rk4` classical RK4
//! and `euler` explicit Euler, both explicit (for comparison and order tests).
//!
//! # References
//! - J. G. Verwer, E. J. Spee, J. G. Blom, W. Hundsdorfer, "A second-order Rosenbrock method
//!   applied to photochemical dispersion problems", SIAM J. Sci. Comput. 20 (1999) 1456–1480.
//! - E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed., Springer
//!   1996, §IV.7 (Rosenbrock and W-methods).

use nalgebra::SVector;
use serde::Serialize;

use super::eval::{
    self, ALPHA, BLOCK, BLOCK_LEN, Design, DynEval, DynOutputs, DynState, DynStatics, Inputs, N, P,
    PHI, PSI, R, REAR, STRUT, V, WHEELS, Z,
};
use super::linear::{self, LinearYawRoll};
use super::model::DynamicModel;
use crate::vehicle::corner::{P2, rotate};
use crate::vehicle::driver::{Driver, Perception, SteeringGeometry};
use crate::vehicle::integrate::{self, axpy};
use crate::vehicle::manoeuvre::{TrackManoeuvre, TrackMetrics};
use crate::vehicle::metrics::Metrics;
use crate::vehicle::model::VehicleModel;
use crate::vehicle::run::{
    self, Failure, Observer, RunOutcome, RunStatus, lift_crossing, ride_frequency_hz,
};
use crate::vehicle::spec::Integrator;
use crate::vehicle::track::{Pose, strike};

/// NHTSA's wheel-lift threshold for the two-wheel-lift test: 2 in \[m\].
pub const NHTSA_LIFT_M: f64 = 0.0508;

/// ROS2's γ = 1 + 1/√2.
const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// One row of the dynamic model's time series (its columns: [`super::COLUMNS`]).
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// Everything the evaluation at the start of the step computed.
    pub outputs: DynOutputs,
    /// Front tire past the peak of its curve (left, right).
    pub saturated: [bool; 2],
}

/// Per-wheel metrics (FL, FR, RL, RR).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct WheelMetrics {
    /// Minimum F_N/F_N,static over the run (0 once the wheel is off the ground).
    pub min_normal_ratio: f64,
    /// First time the wheel left the ground \[s\].
    pub lift_time_s: Option<f64>,
    /// Total time off the ground \[s\].
    pub airborne_time_s: f64,
    /// Largest height of the wheel's lowest point above the road \[m\].
    pub max_lift_height_m: f64,
}

/// Metrics of the dynamic model (docs/model-dynamic.md).
#[derive(Debug, Clone, Default, Serialize)]
pub struct DynamicMetrics {
    /// Per wheel, in the order `front_left`, `front_right`, `rear_left`, `rear_right`.
    pub wheels: [WheelMetrics; 4],
    /// Largest |LTR| of the front and rear axle, LTR = (F_N,R − F_N,L)/(F_N,R + F_N,L).
    pub max_abs_ltr: [f64; 2],
    /// 1 − max |LTR| over both axles and the run.
    pub ltr_margin: f64,
    /// Both wheels of one side lifted at least 50.8 mm at the same time (NHTSA).
    pub two_wheel_lift: bool,
    /// Peak |a_y| of the whole vehicle's CG [m/s²].
    pub peak_ay_mps2: f64,
    /// Peak |r| \[deg/s\].
    pub peak_yaw_rate_deg_s: f64,
    /// Peak |β| \[deg\].
    pub peak_sideslip_deg: f64,
    /// The linearised design (static position, straight-line VSA setting).
    #[serde(skip)]
    pub linear: LinearYawRoll,
    /// Coupled roll mode of the linear yaw–roll model: damped frequency Im λ/2π \[Hz\].
    pub roll_frequency_hz: f64,
    /// Coupled roll mode: damping ratio.
    pub roll_damping_ratio: f64,
    /// Roll alone (the body on its roll springs and dampers): undamped natural frequency \[Hz\].
    pub roll_alone_frequency_hz: f64,
    /// Roll alone: damping ratio.
    pub roll_alone_damping_ratio: f64,
    /// Heave (ride) natural frequency of each axle, front and rear \[Hz\].
    pub heave_frequency_hz: [f64; 2],
    /// Largest strut compression from static, left or right \[m\].
    pub max_strut_compression_m: f64,
}

/// The initial state: static, straight running, plus the file's perturbation of the chassis
/// (roll, roll rate, heave, lateral velocity, yaw rate). The wheels stay where they are: the
/// struts and the rear travels take up a perturbed pose so that every tire keeps its static
/// compression (the body is displaced on its springs and released).
pub fn initial_state(model: &VehicleModel, dm: &DynamicModel, statics: &DynStatics) -> DynState {
    let mut x = [0.0; N];
    x[STRUT] = statics.strut_m;
    x[STRUT + 1] = statics.strut_m;
    x[PHI] = dm.initial[0];
    x[P] = dm.initial[1];
    x[Z] = dm.initial[2];
    x[V] = dm.initial[3];
    x[R] = dm.initial[4];
    let (phi, z) = (x[PHI], x[Z]);
    if phi == 0.0 && z == 0.0 {
        return x;
    }
    for side in 0..2 {
        let mirror = if side == 0 { 1.0 } else { -1.0 };
        let mut l = statics.strut_m;
        for _ in 0..30 {
            let Ok(pose) = model.corner.pose(l) else {
                l = statics.strut_m;
                break;
            };
            let c = P2::new(mirror * pose.contact.x, pose.contact.y);
            let c_rate = P2::new(mirror * pose.contact_rate.x, pose.contact_rate.y);
            let height = rotate(c, phi).y + z;
            let slope = rotate(c_rate, phi).y;
            if slope == 0.0 {
                break;
            }
            let step = height / slope;
            l -= step;
            if step.abs() < 1e-13 {
                break;
            }
        }
        x[STRUT + side] = l;
    }
    let h_wc = dm.wheel_centre_height_m;
    for j in 0..2 {
        let ys = if j == 0 { 0.5 } else { -0.5 } * dm.rear_track_m;
        x[REAR + j] = -(z + ys * phi.sin() + h_wc * (phi.cos() - 1.0));
    }
    x
}

/// Solve W·y = b with W = I − γ·h·J: the LU of the vertical block and the relaxation diagonal.
struct WSolver {
    lu: nalgebra::LU<f64, nalgebra::Const<BLOCK_LEN>, nalgebra::Const<BLOCK_LEN>>,
    relax: f64,
}

impl WSolver {
    fn new(e: &DynEval, h: f64) -> Self {
        let w =
            nalgebra::SMatrix::<f64, BLOCK_LEN, BLOCK_LEN>::identity() - e.jacobian * (GAMMA * h);
        Self {
            lu: w.lu(),
            relax: 1.0 - GAMMA * h * e.relaxation_rate,
        }
    }

    fn solve(&self, b: &DynState) -> Option<DynState> {
        let mut y = *b;
        let block = SVector::<f64, BLOCK_LEN>::from_fn(|i, _| b[BLOCK + i]);
        let sol = self.lu.solve(&block)?;
        for i in 0..BLOCK_LEN {
            y[BLOCK + i] = sol[i];
        }
        for v in y.iter_mut().skip(ALPHA).take(4) {
            *v /= self.relax;
        }
        Some(y)
    }
}

/// Advance one step of size `h` from (t, x) whose evaluation is `e0`. `steer` gives the inside
/// tire's angle at any time in the step.
#[allow(clippy::too_many_arguments)]
fn advance(
    model: &VehicleModel,
    dm: &DynamicModel,
    statics: &DynStatics,
    k_vsa: f64,
    t: f64,
    x: &DynState,
    e0: &DynEval,
    h: f64,
    steer: &dyn Fn(f64) -> f64,
) -> Result<DynState, Failure> {
    let design = Design { model, dm, statics };
    let f = |t: f64, x: &DynState| {
        let inputs = Inputs {
            t,
            steer_left: steer(t),
            k_vsa,
            detail: false,
        };
        eval::evaluate(&design, &inputs, x)
    };
    match model.simulation.integrator {
        Integrator::Euler => Ok(integrate::euler(x, &e0.rate, h)),
        Integrator::Rk4 => integrate::rk4(|t, x| f(t, x).map(|e| e.rate), t, x, &e0.rate, h),
        // `exponential_adaptive` is refused for the dynamic model when the file is read.
        Integrator::Exponential | Integrator::ExponentialAdaptive => {
            let w = WSolver::new(e0, h);
            let singular = Failure::NonFinite("Rosenbrock matrix");
            let k1 = w.solve(&e0.rate).ok_or(singular.clone())?;
            let f1 = f(t + h, &axpy(x, h, &k1))?.rate;
            let b: DynState = std::array::from_fn(|i| f1[i] - 2.0 * k1[i]);
            let k2 = w.solve(&b).ok_or(singular)?;
            Ok(std::array::from_fn(|i| {
                x[i] + h * (1.5 * k1[i] + 0.5 * k2[i])
            }))
        }
    }
}

/// Stroke and rollover checks of an accepted state.
fn check_state(dm: &DynamicModel, statics: &DynStatics, x: &DynState) -> Result<(), Failure> {
    for s in 0..2 {
        let ext = x[STRUT + s] - statics.strut_m;
        let side = ["left", "right"][s];
        if -ext > dm.stroke_m[0] {
            return Err(Failure::StrokeLimit(format!(
                "front {side} strut compressed {:.4} m, beyond its stroke of {} m",
                -ext, dm.stroke_m[0]
            )));
        }
        if ext > dm.stroke_m[1] {
            return Err(Failure::StrokeLimit(format!(
                "front {side} strut extended {ext:.4} m, beyond its stroke of {} m",
                dm.stroke_m[1]
            )));
        }
        if x[REAR + s].abs() > dm.stroke_m[2] {
            return Err(Failure::StrokeLimit(format!(
                "rear {side} suspension travel {:.4} m beyond ±{} m",
                x[REAR + s],
                dm.stroke_m[2]
            )));
        }
    }
    if x[PHI].abs() > ROLLOVER_RAD {
        return Err(Failure::Rollover(format!(
            "roll {:.1}° beyond {:.0}°",
            x[PHI].to_degrees(),
            ROLLOVER_RAD.to_degrees()
        )));
    }
    Ok(())
}

/// Roll beyond which the run ends as `rollover` \[rad\] (30°: far past any suspension's travel,
/// the vehicle is tipping over).
const ROLLOVER_RAD: f64 = std::f64::consts::FRAC_PI_6;

/// Whether each front tire works past the peak of its curve (never for the linear law).
fn saturation(design: &Design, out: &DynOutputs) -> [bool; 2] {
    let Design { model, dm, statics } = *design;
    std::array::from_fn(|side| {
        eval::tire_law(model, dm, statics, side, out.inclination_rad[side])
            .past_peak(out.normal_force_n[side], out.alpha_used_rad[side])
    })
}

/// Running metric state.
struct Tracker {
    metrics: Metrics,
    dynamic: DynamicMetrics,
    /// The previous row's time and virtual normal forces (the lift-time interpolation).
    previous: Option<(f64, [f64; 4])>,
    track: Option<TrackTracker>,
}

impl Tracker {
    fn record(&mut self, design: &Design, out: &DynOutputs, dt: f64, observer: &mut impl Observer) {
        let statics = design.statics;
        let m = &mut self.metrics;
        let d = &mut self.dynamic;
        for (i, wheel) in WHEELS.iter().enumerate() {
            let f0 = statics.normal_force_n[i];
            let virtual_ratio = out.virtual_normal_force_n[i] / f0;
            if virtual_ratio < m.wheel_lift_margin {
                m.wheel_lift_margin = virtual_ratio;
                m.min_margin_time_s = out.t_s;
            }
            m.min_normal_force_n = m.min_normal_force_n.min(out.normal_force_n[i]);
            let w = &mut d.wheels[i];
            w.min_normal_ratio = w.min_normal_ratio.min(out.normal_force_n[i] / f0);
            w.max_lift_height_m = w.max_lift_height_m.max(out.lift_height_m[i]);
            let airborne = out.normal_force_n[i] <= 0.0;
            if airborne {
                w.airborne_time_s += dt;
            }
            if w.lift_time_s.is_none()
                && airborne
                && let Some((prev_t, prev_virtual)) = self.previous
            {
                let t = lift_crossing(
                    prev_t,
                    prev_virtual[i],
                    out.t_s,
                    out.virtual_normal_force_n[i],
                );
                w.lift_time_s = Some(t);
                if m.lift_time_s.is_none_or(|t0| t < t0) {
                    m.lift_time_s = Some(t);
                    m.lift_tire = Some(wheel);
                }
            }
        }
        for s in 0..2 {
            m.max_abs_alpha_deg = m
                .max_abs_alpha_deg
                .max(out.alpha_used_rad[s].abs().to_degrees());
            d.max_strut_compression_m = d
                .max_strut_compression_m
                .max(statics.strut_m - out.strut_length_m[s]);
        }
        for axle in 0..2 {
            d.max_abs_ltr[axle] = d.max_abs_ltr[axle].max(out.ltr[axle].abs());
        }
        let lifted = |i: usize| out.lift_height_m[i] >= NHTSA_LIFT_M;
        if (lifted(0) && lifted(2)) || (lifted(1) && lifted(3)) {
            d.two_wheel_lift = true;
        }
        d.peak_ay_mps2 = d.peak_ay_mps2.max(out.ay_mps2.abs());
        d.peak_yaw_rate_deg_s = d
            .peak_yaw_rate_deg_s
            .max(out.yaw_rate_rad_s.abs().to_degrees());
        d.peak_sideslip_deg = d.peak_sideslip_deg.max(out.sideslip_rad.abs().to_degrees());
        m.max_roll_deg = m.max_roll_deg.max(out.roll_rad.abs().to_degrees());
        m.max_abs_ay_mps2 = m.max_abs_ay_mps2.max(out.ay_mps2.abs());
        m.max_closure_error_m = m.max_closure_error_m.max(out.closure_error_m);
        let saturated = saturation(design, out);
        m.saturated_steps += u64::from(saturated[0] || saturated[1]);
        if observer.wants_rows() {
            observer.on_row(&run::Row::Dynamic(Row {
                outputs: *out,
                saturated,
            }));
        }
        self.previous = Some((out.t_s, out.virtual_normal_force_n));
    }

    fn finish(mut self, status: RunStatus) -> RunOutcome {
        self.metrics = self.metrics.close();
        self.dynamic.ltr_margin =
            1.0 - self.dynamic.max_abs_ltr[0].max(self.dynamic.max_abs_ltr[1]);
        self.metrics.dynamic = Some(Box::new(self.dynamic));
        self.metrics.track = self.track.map(|t| Box::new(t.finish()));
        RunOutcome {
            status,
            metrics: self.metrics,
        }
    }
}

/// Run the manoeuvre with the dynamic vehicle. Never panics: failures end the run with a
/// status, keeping the metrics of the steps taken.
pub fn simulate(
    model: &VehicleModel,
    dm: &DynamicModel,
    observer: &mut impl Observer,
) -> RunOutcome {
    let mut tracker = Tracker {
        metrics: Metrics::open(),
        dynamic: DynamicMetrics {
            wheels: [WheelMetrics {
                min_normal_ratio: f64::INFINITY,
                ..WheelMetrics::default()
            }; 4],
            ..DynamicMetrics::default()
        },
        previous: None,
        track: None,
    };
    let fail = |tracker: Tracker, t: f64, step: u64, e: Failure| tracker.finish(e.status(t, step));
    let statics = match eval::statics(model, dm) {
        Ok(s) => s,
        Err(e) => return fail(tracker, 0.0, 0, e),
    };
    let design = Design {
        model,
        dm,
        statics: &statics,
    };
    let mut r_lever = model.vsa.target_position(model.steering.inside_angle(0.0));
    let k_soft = model.vsa.stiffness(r_lever);
    fill_design_metrics(model, dm, &statics, k_soft, &mut tracker);
    let dt = model.simulation.dt_s;
    let steps = (model.duration_s / dt).round().max(1.0) as u64;
    let mut x = initial_state(model, dm, &statics);
    let track = model.manoeuvre.track();
    let mut driver = track.map(|t| {
        let geometry = SteeringGeometry {
            wheelbase_m: model.wheelbase_m,
            track_m: 2.0 * model.corner.contact.x,
        };
        Driver::new(t.driver, geometry, dt)
    });
    tracker.track = track.map(TrackTracker::new);
    let speed = model.speed_m_per_s;
    let x_rate = |x: &DynState| speed * x[PSI].cos() - x[V] * x[PSI].sin();
    let mut path_x = track.map_or(0.0, |t| t.start_x_m);
    for n in 0..=steps {
        let t = n as f64 * dt;
        let k_vsa = model.vsa.stiffness(r_lever);
        let steer_now = match &driver {
            Some(d) => d.applied(),
            None => model.steering.inside_angle(t),
        };
        let inputs = Inputs {
            t,
            steer_left: steer_now,
            k_vsa,
            detail: true,
        };
        let mut e0 = match eval::evaluate(&design, &inputs, &x) {
            Ok(e) => e,
            Err(e) => return fail(tracker, t, n, e),
        };
        e0.outputs.path_x_m = path_x;
        let pose = Pose {
            x_m: path_x,
            y_m: x[eval::Y],
            heading_rad: x[PSI],
        };
        let step_time = if n == steps { 0.0 } else { dt };
        tracker.record(&design, &e0.outputs, step_time, observer);
        if n == steps {
            break;
        }
        let steer_next = match (&mut driver, track) {
            (Some(d), Some(tm)) => {
                let seen = Perception {
                    pose,
                    speed_m_per_s: speed,
                    lateral_velocity_m_per_s: x[V],
                    yaw_rate_rad_s: x[R],
                };
                d.plan(n, &tm.track, &seen)
            }
            _ => model.steering.inside_angle(t + dt),
        };
        if let (Some(tt), Some(tm)) = (&mut tracker.track, track) {
            tt.record(tm, &pose, steer_now, (steer_next - steer_now) / dt);
        }
        let ramp = |s: f64| steer_now + (s - t) / dt * (steer_next - steer_now);
        let profile = |s: f64| model.steering.inside_angle(s);
        let steer: &dyn Fn(f64) -> f64 = if driver.is_some() { &ramp } else { &profile };
        let next = match advance(model, dm, &statics, k_vsa, t, &x, &e0, dt, steer) {
            Ok(next) if next.iter().all(|q| q.is_finite()) => next,
            Ok(_) => {
                return fail(tracker, t + dt, n + 1, Failure::NonFinite("state"));
            }
            Err(e) => return fail(tracker, t, n, e),
        };
        path_x += 0.5 * dt * (x_rate(&x) + x_rate(&next));
        x = next;
        if let Some(d) = &mut driver {
            d.advance(steer_next);
        }
        if let Err(e) = check_state(dm, &statics, &x) {
            return fail(tracker, t + dt, n + 1, e);
        }
        r_lever = model.vsa.next_position(r_lever, steer_next, dt);
        tracker.metrics.steps = n + 1;
    }
    tracker.finish(RunStatus::Ok)
}

/// Running metrics of a driven track.
struct TrackTracker {
    metrics: TrackMetrics,
    struck: Vec<bool>,
}

impl TrackTracker {
    fn new(tm: &TrackManoeuvre) -> Self {
        Self {
            metrics: TrackMetrics::default(),
            struck: vec![false; tm.track.cones.len()],
        }
    }

    /// One step: the pose of P, the applied inside-tire angle \[rad\] and its rate over the
    /// coming step [rad/s].
    fn record(&mut self, tm: &TrackManoeuvre, pose: &Pose, steer: f64, steer_rate: f64) {
        let m = &mut self.metrics;
        strike(&tm.track, &tm.body, pose, &mut self.struck);
        let start = tm.track.centreline.first().map_or(0.0, |p| p[0]);
        if pose.x_m >= start && pose.x_m <= tm.track.end_x_m() {
            let deviation = (pose.y_m - tm.track.reference_y(pose.x_m)).abs();
            m.max_path_deviation_m = m.max_path_deviation_m.max(deviation);
        }
        m.peak_steer_deg = m.peak_steer_deg.max(steer.abs().to_degrees());
        m.peak_steer_rate_deg_s = m.peak_steer_rate_deg_s.max(steer_rate.abs().to_degrees());
    }

    fn finish(mut self) -> TrackMetrics {
        self.metrics.struck_cones = (0..self.struck.len()).filter(|&i| self.struck[i]).collect();
        self.metrics.cones_struck = self.metrics.struck_cones.len() as u64;
        self.metrics.passed = self.metrics.cones_struck == 0;
        self.metrics
    }
}

/// Design metrics that do not need the run: motion ratios, rates, ride and roll frequencies.
fn fill_design_metrics(
    model: &VehicleModel,
    dm: &DynamicModel,
    statics: &DynStatics,
    k_soft: f64,
    tracker: &mut Tracker,
) {
    let lin = linear::yaw_roll(model, dm, statics, k_soft, true);
    let m = &mut tracker.metrics;
    m.motion_ratio = statics.motion_ratios[1];
    m.vsa_motion_ratio = statics.motion_ratios[0];
    m.wheel_rate_n_per_m = lin.nominal_front_wheel_rate_n_per_m;
    m.vsa_stiffness_n_per_m = k_soft;
    m.ride_frequency_hz = ride_frequency_hz(model, lin.nominal_front_wheel_rate_n_per_m);
    let d = &mut tracker.dynamic;
    d.roll_frequency_hz = lin.roll_mode[0];
    d.roll_damping_ratio = lin.roll_mode[1];
    d.roll_alone_frequency_hz = lin.roll_alone[0];
    d.roll_alone_damping_ratio = lin.roll_alone[1];
    d.heave_frequency_hz = lin.heave_frequency_hz;
    d.linear = lin;
}

/// The state rates at (t, x) at VSA stiffness `k_vsa` (for linearisation in tests).
pub fn rates(
    model: &VehicleModel,
    dm: &DynamicModel,
    t: f64,
    k_vsa: f64,
    x: &DynState,
) -> Option<DynState> {
    let statics = eval::statics(model, dm).ok()?;
    let inputs = Inputs {
        t,
        steer_left: model.steering.inside_angle(t),
        k_vsa,
        detail: false,
    };
    let design = Design {
        model,
        dm,
        statics: &statics,
    };
    eval::evaluate(&design, &inputs, x).ok().map(|e| e.rate)
}
