//! The path-following driver: a single-point preview (look-ahead) steering law with a
//! transport delay and a steering-rate limit, at constant speed.
//!
//! **Law** (single-point preview, after MacAdam 1980/1981, with the kinematic vehicle as
//! the driver's internal model). At each step the driver looks T_p ahead: P, moving on at
//! its current velocity along its current path curvature κ₀ = r/V, would reach (arc to
//! second order in the preview distance D = V·T_p)
//!
//!   x_p = x + T_p·(V·cos ψ − v·sin ψ) − ½·κ₀·D²·sin ψ,
//!   y_p = y + T_p·(V·sin ψ + v·cos ψ) + ½·κ₀·D²·cos ψ,
//!
//! and its lateral error to the reference path, across the heading, is
//! e = (y_ref(x_p) − y_p)·cos ψ. The driver asks for the curvature that closes it over D on
//! a circular arc, κ = κ₀ + G·2·e/D² (gain G, default 1), and turns it into the inside
//! (left) tire's angle through the kinematic (Ackermann) geometry,
//! tan δ_left = L·κ/(1 − κ·t/2). On a circle of radius R followed exactly, e = 0 and κ = 1/R:
//! the command is the kinematic steer L/R, and the vehicle's understeer K_us·a_y is taken
//! up by a small steady path offset e = K_us·a_y·D²/(2·G·L·g) (K_us in rad per g).
//!
//! **Delay and rate limit.** The command the driver forms at time t reaches the road wheels
//! at t + τ (transport delay: perception and neuromuscular lag); the applied angle follows it
//! at no more than the steering-rate limit and within ± the steer limit. Within one time step
//! the applied angle is linear in time, from the step's start to its end value (the delayed
//! command at the step's end is already known when τ ≥ dt).
//!
//! # References
//! - C. C. MacAdam, "An optimal preview control for linear systems", J. Dyn. Sys., Meas.,
//!   Control 102 (1980) 188–190; "Application of an optimal preview control for simulation of
//!   closed-loop automobile driving", IEEE Trans. SMC 11 (1981) 393–399.
//! - Project Chrono `ChPathSteeringController` (look-ahead point on the path, PID on its
//!   lateral error): the same single-point preview idea, used by its ISO 3888 demo.

use std::collections::VecDeque;

use super::track::{Pose, Track};

/// The driver's parameters, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverParams {
    /// Preview time T_p \[s\].
    pub preview_time_s: f64,
    /// Transport delay τ \[s\].
    pub delay_s: f64,
    /// Gain G on the preview curvature (1: the kinematic preview law).
    pub gain: f64,
    /// Largest rate of the inside tire's steer angle [rad/s].
    pub max_steer_rate_rad_s: f64,
    /// Largest |inside tire steer angle| \[rad\].
    pub max_steer_rad: f64,
}

/// What the driver sees of the vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Perception {
    /// Pose of the reference point P.
    pub pose: Pose,
    /// Forward speed V [m/s].
    pub speed_m_per_s: f64,
    /// Lateral velocity v of P (body frame) [m/s].
    pub lateral_velocity_m_per_s: f64,
    /// Yaw rate r [rad/s].
    pub yaw_rate_rad_s: f64,
}

/// Geometry the law needs: wheelbase L and front track t \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteeringGeometry {
    /// Wheelbase L \[m\].
    pub wheelbase_m: f64,
    /// Front track t \[m\].
    pub track_m: f64,
}

/// The preview law's command: the inside (left) tire angle \[rad\] (before delay and limits),
/// and the preview error e \[m\].
pub fn preview_command(
    params: &DriverParams,
    geometry: &SteeringGeometry,
    track: &Track,
    seen: &Perception,
) -> (f64, f64) {
    let p = &seen.pose;
    let (s, c) = p.heading_rad.sin_cos();
    let (u, v) = (seen.speed_m_per_s, seen.lateral_velocity_m_per_s);
    let tp = params.preview_time_s;
    let d = (u * tp).max(1e-3);
    let kappa_now = seen.yaw_rate_rad_s / u.max(1e-3);
    let bend = 0.5 * kappa_now * d * d;
    let xp = p.x_m + tp * (u * c - v * s) - bend * s;
    let yp = p.y_m + tp * (u * s + v * c) + bend * c;
    let error = (track.reference_y(xp) - yp) * c;
    let kappa = kappa_now + params.gain * 2.0 * error / (d * d);
    let l = geometry.wheelbase_m;
    let denominator = 1.0 - kappa * 0.5 * geometry.track_m;
    // A curvature beyond 2/t (turning about the inside wheel) saturates at the steer limit.
    let angle = if denominator > 0.0 {
        (l * kappa / denominator).atan()
    } else {
        kappa.signum() * params.max_steer_rad
    };
    (angle, error)
}

/// The driver's running state: the delay line of commands and the applied angle.
#[derive(Debug, Clone)]
pub struct Driver {
    params: DriverParams,
    geometry: SteeringGeometry,
    dt: f64,
    /// Commands formed at t = 0, dt, 2·dt, … (only the last ⌈τ/dt⌉ + 2 are kept).
    commands: VecDeque<f64>,
    /// Index (step) of `commands[0]`.
    first: u64,
    /// Applied inside-tire angle at the current step \[rad\].
    applied: f64,
}

impl Driver {
    /// A driver for time step `dt`, starting with the wheels straight.
    pub fn new(params: DriverParams, geometry: SteeringGeometry, dt: f64) -> Self {
        Self {
            params,
            geometry,
            dt,
            commands: VecDeque::new(),
            first: 0,
            applied: 0.0,
        }
    }

    /// The applied inside-tire angle at the current step \[rad\].
    pub fn applied(&self) -> f64 {
        self.applied
    }

    /// The command formed at time `t` (linear between steps; the first command before
    /// t = 0, the last after the latest step).
    fn command_at(&self, t: f64) -> f64 {
        let Some(&last) = self.commands.back() else {
            return 0.0;
        };
        let k = t / self.dt - self.first as f64;
        if k <= 0.0 {
            return self.commands[0];
        }
        let i = k.floor() as usize;
        if i + 1 >= self.commands.len() {
            return last;
        }
        let w = k - i as f64;
        self.commands[i] + w * (self.commands[i + 1] - self.commands[i])
    }

    /// Form the command of step `n` (time n·dt) from what the driver sees now, and return
    /// the applied angle at the end of the step, (n + 1)·dt: the command delayed by τ, rate
    /// limited and clipped. Call [`Driver::advance`] with it once the step is accepted.
    pub fn plan(&mut self, n: u64, track: &Track, seen: &Perception) -> f64 {
        let (command, _) = preview_command(&self.params, &self.geometry, track, seen);
        self.commands.push_back(command);
        let keep = (self.params.delay_s / self.dt).ceil() as usize + 2;
        while self.commands.len() > keep {
            self.commands.pop_front();
            self.first += 1;
        }
        debug_assert_eq!(self.first + self.commands.len() as u64, n + 1);
        let target = self.command_at((n + 1) as f64 * self.dt - self.params.delay_s);
        let max_move = self.params.max_steer_rate_rad_s * self.dt;
        let next = self.applied + (target - self.applied).clamp(-max_move, max_move);
        next.clamp(-self.params.max_steer_rad, self.params.max_steer_rad)
    }

    /// Accept the step: the applied angle becomes `next`.
    pub fn advance(&mut self, next: f64) {
        self.applied = next;
    }
}
