//! One evaluation of the quasi-static roll-plane model (docs/model.md, steps 1–6): from the
//! time and the strut lengths to the tire forces, the strut force balance and the state rates.
//!
//! The linkage is massless and the chassis carries the axle's share of the sprung mass
//! m = PT·m_s, loaded by gravity and the d'Alembert force −m·a_y at the CG. The statics of the
//! network (Davies cut-set law) separates into three exact parts, which is what makes the step
//! cheap enough for design studies (`tests/vehicle.rs` checks all three against the generic
//! Davies network at random poses):
//!
//! 1. Normal forces. The contacts are on the road (z = 0), so the lateral tire forces have no
//!    moment about a road point: the whole vehicle's vertical and moment balance give
//!    F_N,left = m·(g·(y_G − y_R) − a_y·z_G)/(y_L − y_R) and F_N,right = m·g − F_N,left, with
//!    the current contact positions y_L, y_R and CG (y_G, z_G).
//! 2. Lateral balance. With F_N known as a function of a_y, the slip-angle solve has one
//!    unknown, the inside slip angle α_i: the turn geometry gives κ, a_y = V²·κ and α_o, the
//!    tire law gives F_L on each side, and the residual is F_L,left + F_L,right − m·a_y
//!    (a warm-started secant solve from the neighbouring step's root and slope, with argmin's
//!    Brent root finder on a bracket as its fallback; least squares where no sign change is
//!    found). The tires' camber-dependent coefficients are computed once per evaluation, at
//!    its inclination, the forces at the root are the solver's last evaluation, and a call
//!    of `tan`, `atan` or `sin` near its last argument is answered from its Taylor
//!    polynomial ([`StepMemo`]).
//! 3. Strut forces. With the chassis held, a corner has one freedom (its strut length ℓ);
//!    virtual power on it gives the strut force the linkage needs,
//!    S = −F·(dp/dℓ) − S_VSA·(dℓ_VSA/dℓ), with F the road force on the upright in the
//!    chassis frame and p the contact point. The damper takes what the spring, the VSA and the
//!    stops do not: ℓ̇ = −(S − S_spring − S_VSA − S_stop)/C.

use std::cell::Cell;

use crate::numerics::taylor::Memo;
use crate::numerics::{self, MinimizeSettings, RootSettings, SecantSettings};
use crate::tire::{CurveMemo, SideTire};
use crate::vehicle::corner::{CornerPose, P2, PoseFailure, angle_of, turn_by};
use crate::vehicle::model::{GRAVITY, VehicleModel};
use crate::vehicle::run::Failure;

/// The integrated state: strut lengths and the lateral drift of the left contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Strut lengths (left, right) \[m\].
    pub strut_m: [f64; 2],
    /// Lateral position of the left contact relative to its start \[m\] (it changes no force).
    pub drift_m: f64,
}

impl State {
    /// (ℓ_left, ℓ_right, drift), the order of [`Evaluation::rate`].
    #[inline]
    pub fn to_array(&self) -> [f64; 3] {
        [self.strut_m[0], self.strut_m[1], self.drift_m]
    }

    /// The state of (ℓ_left, ℓ_right, drift).
    #[inline]
    pub fn from_array(x: [f64; 3]) -> Self {
        Self {
            strut_m: [x[0], x[1]],
            drift_m: x[2],
        }
    }
}

/// Strut-force preloads and static references of one design.
#[derive(Debug, Clone, Copy)]
pub struct Statics {
    /// Static strut lengths (left, right) \[m\].
    pub strut_m: [f64; 2],
    /// Static VSA lengths \[m\].
    pub vsa_m: [f64; 2],
    /// Spring preloads that hold the static load (push-apart positive) \[N\].
    pub preload_n: [f64; 2],
    /// Static normal force per tire \[N\].
    pub normal_force_n: [f64; 2],
}

/// Everything computed in one evaluation (one row of the time series).
#[derive(Debug, Clone, Copy, Default)]
pub struct StepOutputs {
    /// Time \[s\].
    pub t_s: f64,
    /// Steer angle (left = inside, right = outside) \[rad\].
    pub steer_rad: [f64; 2],
    /// Path curvature κ = 1/R_ar [1/m].
    pub curvature_per_m: f64,
    /// Lateral acceleration a_y = V²·κ [m/s²].
    pub ay_mps2: f64,
    /// Slip angles, positive toward the turn \[rad\].
    pub alpha_rad: [f64; 2],
    /// Normal forces \[N\] (negative: the bilateral contact pulls, the tire has lifted).
    pub normal_force_n: [f64; 2],
    /// Lateral forces, +y (left) positive \[N\].
    pub lateral_force_n: [f64; 2],
    /// Strut lengths \[m\].
    pub strut_length_m: [f64; 2],
    /// Strut length rates [m/s].
    pub strut_rate_mps: [f64; 2],
    /// Spring force (push-apart positive) \[N\].
    pub spring_force_n: [f64; 2],
    /// Damper force \[N\].
    pub damper_force_n: [f64; 2],
    /// VSA force along its own line \[N\].
    pub vsa_force_n: [f64; 2],
    /// Bump/rebound stop force \[N\].
    pub stop_force_n: [f64; 2],
    /// Total strut force the linkage needs \[N\].
    pub strut_force_n: [f64; 2],
    /// Chassis roll, positive lifting the left side \[rad\].
    pub roll_rad: f64,
    /// Roll rate [rad/s].
    pub roll_rate_rad_s: f64,
    /// Wheel inclination (ISO, rotation about +x from the static position) \[rad\].
    pub inclination_rad: [f64; 2],
    /// Distance between the contacts \[m\].
    pub track_m: f64,
    /// Road-frame y of the contacts (left, right) \[m\].
    pub contact_y_m: [f64; 2],
    /// CG position \[m\]: y relative to the contacts' midpoint (positive to the left; the road
    /// frame's origin drifts with the integrated slide, so it is not used), z above the road.
    pub cg_m: [f64; 2],
    /// VSA output stiffness in use [N/m].
    pub vsa_stiffness_n_per_m: f64,
    /// Whether the slip solve fell back to least squares.
    pub least_squares: bool,
    /// Largest loop-closure error of the two corners \[m\].
    pub closure_error_m: f64,
}

/// The state rates and the outputs at one (t, state).
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// d/dt of (ℓ_left, ℓ_right, drift).
    pub rate: [f64; 3],
    /// ∂ℓ̇/∂ℓ of the elastic elements alone, −(K_s + K_VSA·(dℓ_VSA/dℓ)² + K_stop)/C, per
    /// side [1/s]: the stiff, linear part of the strut equation (the linkage's own
    /// dependence on ℓ is geometric and slow).
    pub elastic_rate_per_s: [f64; 2],
    /// Slope d(residual)/dα_i of the lateral balance at the root [N/rad], for the next
    /// solve's warm start (`None` when the solve gave none, e.g. least squares).
    pub slip_slope: Option<f64>,
    /// Tire past the peak of its curve (left, right), from the root's own evaluation.
    pub saturated: [bool; 2],
    /// The outputs.
    pub outputs: StepOutputs,
}

/// Mirror a left-corner vector to the right side (y → −y).
#[inline]
fn mirror(v: P2) -> P2 {
    P2::new(-v.x, v.y)
}

/// Chassis pose and geometry for given strut lengths.
struct Geometry {
    left: CornerPose,
    right: CornerPose,
    /// Contact points, chassis frame.
    contact: [P2; 2],
    /// d(contact)/dℓ, chassis frame.
    contact_rate: [P2; 2],
    roll: f64,
    /// (cos, sin) of the roll.
    roll_rotation: P2,
    /// Road-frame contact y and CG (y, z), all relative to the road origin at the left
    /// contact's initial position minus its static y.
    contact_y: [f64; 2],
    cg: P2,
}

/// The failure of a corner's pose solve.
#[cold]
fn travel_limit(side: usize, l: f64, e: PoseFailure) -> Failure {
    let side = ["left", "right"][side];
    Failure::TravelLimit(format!("{side} corner at strut length {l:.4} m: {e}"))
}

/// The angle of the rotation (cos, sin) `r` through `memo`: atan(sin/cos) for cos > 0 (the
/// same angle as `atan2`), else [`angle_of`].
#[inline]
fn angle_near(r: P2, memo: &Memo) -> f64 {
    if r.x > 0.0 {
        memo.atan(r.y / r.x)
    } else {
        angle_of(r)
    }
}

fn geometry(model: &VehicleModel, state: &State, memo: &StepMemo) -> Result<Geometry, Failure> {
    let pose = |side: usize| {
        let l = state.strut_m[side];
        let upright = &memo.upright[side];
        match model.corner.pose_by(l, |r| angle_near(r, upright)) {
            Ok(pose) => Ok(pose),
            Err(e) => Err(travel_limit(side, l, e)),
        }
    };
    let left = pose(0)?;
    let right = pose(1)?;
    let contact = [left.contact, mirror(right.contact)];
    let contact_rate = [left.contact_rate, mirror(right.contact_rate)];
    let d = contact[0] - contact[1];
    let roll = angle_near(P2::new(d.x, -d.y), &memo.roll);
    // The roll's rotation from the contacts themselves: no sine or cosine of the angle.
    let roll_rotation = P2::new(d.x, -d.y) / d.norm();
    let left_ground = turn_by(contact[0], roll_rotation);
    let offset = P2::new(
        model.corner.contact.x + state.drift_m - left_ground.x,
        -left_ground.y,
    );
    let right_ground = turn_by(contact[1], roll_rotation) + offset;
    let cg = turn_by(P2::new(model.cg[0], model.cg[1]), roll_rotation) + offset;
    Ok(Geometry {
        left,
        right,
        contact,
        contact_rate,
        roll,
        roll_rotation,
        contact_y: [model.corner.contact.x + state.drift_m, right_ground.x],
        cg,
    })
}

/// Slip angles, curvature and tire forces at inside slip `alpha_left`.
#[derive(Debug, Clone, Copy)]
struct Turn {
    curvature: f64,
    ay: f64,
    alpha: [f64; 2],
    normal: [f64; 2],
    lateral: [f64; 2],
    /// The tire curves' sine arguments θ, for the saturation flags.
    theta: [f64; 2],
}

/// The transcendental calls of the last evaluation, which the next one reuses from their
/// Taylor polynomials when its arguments are close ([`crate::numerics::taylor`]): the slip
/// residual's within a warm-started slip solve (a few 1e-7 rad apart), and all of them from a
/// step's last stage to the next step's first evaluation (the same time, states O(h²)
/// apart). A run keeps one.
#[derive(Debug, Default)]
pub struct StepMemo {
    /// The chassis roll.
    roll: Memo,
    /// The uprights' angles (left, right corner).
    upright: [Memo; 2],
    /// tan(δ_i − α_i).
    inside: Memo,
    /// atan of the outside wheel's turn.
    outside: Memo,
    curves: [CurveMemo; 2],
}

/// One evaluation's slip-independent parts of the lateral balance.
struct TurnSetup<'a> {
    model: &'a VehicleModel,
    steer: [f64; 2],
    track: f64,
    /// F_N,left = a + b·a_y.
    normal_a: f64,
    normal_b: f64,
    /// The tires at this evaluation's inclinations.
    tires: [SideTire; 2],
    memo: &'a StepMemo,
}

impl TurnSetup<'_> {
    /// The turn at inside slip `alpha_left` and the residual of the lateral balance,
    /// F_L,left + F_L,right − m·a_y \[N\].
    #[inline]
    fn turn(&self, alpha_left: f64) -> (f64, Turn) {
        let m = self.model;
        let l = m.wheelbase_m;
        // tan(δ_i − α_i) = L·κ/(1 − κ·t/2)  ⇒  κ = T/(L + T·t/2)
        let tan_i = self.memo.inside.tan(self.steer[0] - alpha_left);
        let curvature = tan_i / (l + 0.5 * tan_i * self.track);
        // tan(δ_o − α_o) = L·κ/(1 + κ·t/2)
        let alpha_right = self.steer[1]
            - self
                .memo
                .outside
                .atan(l * curvature / (1.0 + 0.5 * curvature * self.track));
        let ay = m.speed_m_per_s * m.speed_m_per_s * curvature;
        let fn_left = self.normal_a + self.normal_b * ay;
        let fn_right = m.axle_mass_kg * GRAVITY - fn_left;
        let (left, theta_left) =
            self.tires[0].force_near(fn_left, alpha_left, &self.memo.curves[0]);
        let (right, theta_right) =
            self.tires[1].force_near(fn_right, alpha_right, &self.memo.curves[1]);
        let lateral = [left, right];
        let turn = Turn {
            curvature,
            ay,
            alpha: [alpha_left, alpha_right],
            normal: [fn_left, fn_right],
            lateral,
            theta: [theta_left, theta_right],
        };
        (lateral[0] + lateral[1] - m.axle_mass_kg * ay, turn)
    }
}

/// Widths by which the slip bracket [min(0, δ), max(0, δ)] is widened until the residual
/// changes sign (tire offsets or a lateral CG put the root just outside it).
const BRACKET_WIDENING_RAD: [f64; 4] = [0.0, 0.02, 0.1, 0.5];

/// A predicted inside slip angle and the half-width of the bracket to try around it \[rad\].
#[derive(Debug, Clone, Copy)]
pub struct SlipHint {
    /// Predicted α_i (e.g. extrapolated from the previous steps).
    pub center: f64,
    /// Half-width of the first bracket tried when the secant start fails (or without a
    /// slope).
    pub half_width: f64,
    /// The residual's slope d(residual)/dα_i near the root [N/rad] (from the neighbouring
    /// solve): with it the solve starts with the secant method at `center`.
    pub slope: Option<f64>,
}

/// The secant solve's stopping tolerance as a share of the slip tolerance.
const SECANT_TOLERANCE_SHARE: f64 = 1e-2;

/// Half-width of the second, wider warm-start bracket [rad].
const HINT_FALLBACK_RAD: f64 = 2e-3;

/// The answer of [`solve_slip`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SlipSolution<T> {
    /// Inside slip angle α_i \[rad\] (NaN when even least squares failed).
    pub alpha: f64,
    /// Whether it is a least-squares answer (no sign change found).
    pub least_squares: bool,
    /// The residual's slope near the root, for the next warm start.
    pub slope: Option<f64>,
    /// What the residual function computed at `alpha` (its last evaluation there, reused).
    pub at: T,
}

/// The last two evaluations of a slip solve's residual, with what the residual function
/// computed besides the residual: the solve's answer is almost always one of them (so its
/// outputs are not computed again) and their secant is the next solve's slope.
struct Evaluated<T: Copy> {
    /// Two slots, written in turn (one copy per evaluation).
    points: [Cell<Option<(f64, f64, T)>>; 2],
    /// The slot of the newest evaluation.
    newest: Cell<usize>,
}

impl<T: Copy> Evaluated<T> {
    fn new() -> Self {
        Self {
            points: [Cell::new(None), Cell::new(None)],
            newest: Cell::new(1),
        }
    }

    #[inline]
    fn record(&self, x: f64, r: f64, payload: T) {
        let slot = 1 - self.newest.get();
        self.points[slot].set(Some((x, r, payload)));
        self.newest.set(slot);
    }

    fn at(&self, x: f64) -> Option<T> {
        let newest = self.newest.get();
        [newest, 1 - newest]
            .into_iter()
            .filter_map(|i| self.points[i].get())
            .find(|p| p.0 == x)
            .map(|p| p.2)
    }

    /// The secant slope of the last two evaluations, if finite and nonzero.
    fn slope(&self) -> Option<f64> {
        match (self.points[0].get(), self.points[1].get()) {
            (Some((x1, r1, _)), Some((x0, r0, _))) if x1 != x0 => {
                let s = (r1 - r0) / (x1 - x0);
                (s.is_finite() && s != 0.0).then_some(s)
            }
            _ => None,
        }
    }
}

/// Solve the lateral balance for the inside slip angle. `turn(α)` returns the residual and
/// whatever else it computed (the forces), which the answer reuses.
///
/// With a `hint` that carries a slope, the secant method starts at its centre
/// ([`numerics::find_root_near`]: usually two or three residuals from the previous step's
/// root, stopping at a hundredth of the tolerance); if it fails, Brent's method certifies the root on the sign change the secant
/// steps met, else on [center ± half-width], then [center ± 2 mrad]. Without a sign change
/// there the full bracket [min(0, δ_i), max(0, δ_i)] is used, widened if needed. The root is
/// unique there (the demand m·a_y falls with α_i much faster than any tire curve past its
/// peak), so the hint changes the answer only within the solver tolerance.
pub(crate) fn solve_slip<T: Copy>(
    turn: impl Fn(f64) -> (f64, T),
    steer_inside: f64,
    tolerance: f64,
    hint: Option<SlipHint>,
) -> SlipSolution<T> {
    let settings = RootSettings {
        tol: tolerance,
        max_iters: 200,
    };
    let seen = Evaluated::new();
    let residual = |a: f64| {
        let (r, payload) = turn(a);
        seen.record(a, r, payload);
        r
    };
    let answer = |alpha: f64, least_squares: bool, slope: Option<f64>| SlipSolution {
        alpha,
        least_squares,
        slope,
        at: seen.at(alpha).unwrap_or_else(|| turn(alpha).1),
    };
    let residual = &residual;
    if let Some(h) = hint {
        if let Some(slope) = h.slope {
            // The secant stops at an evaluated point whose correction is below its tol, so
            // the error is up to that correction, and always on the side the iterates come
            // from: over a run such a bias accumulates in the integrated strut lengths (a
            // 1e-10 rad bias moved a sweep case's peak roll by 4e-8 relative). One more
            // residual usually takes the correction far below the tolerance, so the secant
            // is asked for a hundredth of it (Brent's answers are well inside theirs too).
            let secant = SecantSettings {
                tol: SECANT_TOLERANCE_SHARE * tolerance,
                ..SecantSettings::default()
            };
            match numerics::find_root_near(residual, h.center, slope, &secant) {
                Ok(root) => return answer(root.x, false, Some(root.slope)),
                Err(miss) => {
                    if let Some([lo, hi]) = miss.bracket
                        && let Ok(root) = numerics::find_root_between(residual, lo, hi, &settings)
                    {
                        return answer(root.x, false, seen.slope());
                    }
                }
            }
        }
        for width in [h.half_width, HINT_FALLBACK_RAD] {
            if let Ok(root) =
                numerics::find_root(residual, h.center - width, h.center + width, &settings)
            {
                return answer(root.x, false, seen.slope());
            }
        }
    }
    let (lo0, hi0) = (steer_inside.min(0.0), steer_inside.max(0.0));
    for widen in BRACKET_WIDENING_RAD {
        if let Ok(root) = numerics::find_root(residual, lo0 - widen, hi0 + widen, &settings) {
            return answer(root.x, false, seen.slope());
        }
    }
    // No sign change: least squares over the widest bracket (argmin's Brent minimiser). A
    // failed minimisation (non-finite residuals) gives NaN, which ends the run as
    // `non_finite`.
    let (lo, hi) = (lo0 - 0.5, hi0 + 0.5);
    let squared = |a: f64| residual(a).powi(2);
    let best = numerics::minimize_bounded(squared, lo, hi, &MinimizeSettings::default())
        .map_or(f64::NAN, |m| m.x);
    answer(best, true, None)
}

/// What one evaluation needs besides the state.
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    /// Time \[s\].
    pub t: f64,
    /// Steer angles (left, right) \[rad\].
    pub steer: [f64; 2],
    /// VSA output stiffness [N/m].
    pub vsa_stiffness: f64,
    /// A predicted inside slip angle, to warm-start the solve.
    pub slip_hint: Option<SlipHint>,
    /// Whether to compute output-only quantities (loop-closure error).
    pub detail: bool,
}

impl Inputs {
    /// Inputs at time `t` with the steering of `model`.
    pub fn at(
        model: &VehicleModel,
        t: f64,
        vsa_stiffness: f64,
        slip_hint: Option<SlipHint>,
    ) -> Self {
        let steer_left = model.steering.inside_angle(t);
        Self {
            t,
            steer: [steer_left, model.steering.outside_angle(steer_left)],
            vsa_stiffness,
            slip_hint,
            detail: false,
        }
    }
}

/// Evaluate the model at `state`: tire forces, strut force balance and state rates.
pub fn evaluate(
    model: &VehicleModel,
    statics: &Statics,
    inputs: &Inputs,
    state: &State,
) -> Result<Evaluation, Failure> {
    evaluate_near(model, statics, inputs, state, &StepMemo::default())
}

/// [`evaluate`] with its transcendental calls (the slip residual's, the roll's and the
/// uprights' angles) through `memo`, the run's record of the last evaluation: the same answer
/// to rounding, cheaper for a nearby one.
pub fn evaluate_near(
    model: &VehicleModel,
    statics: &Statics,
    inputs: &Inputs,
    state: &State,
    memo: &StepMemo,
) -> Result<Evaluation, Failure> {
    let Inputs {
        t,
        steer,
        vsa_stiffness,
        slip_hint,
        detail,
    } = *inputs;
    let g = geometry(model, state, memo)?;
    let m = model.axle_mass_kg;
    let track = g.contact_y[0] - g.contact_y[1];
    let inclination = [
        g.roll + g.left.upright_angle,
        g.roll - g.right.upright_angle,
    ];
    let setup = TurnSetup {
        model,
        steer,
        track,
        normal_a: m * GRAVITY * (g.cg.x - g.contact_y[1]) / track,
        normal_b: -m * g.cg.y / track,
        tires: [
            model.side_tire(0, inclination[0]),
            model.side_tire(1, inclination[1]),
        ],
        memo,
    };
    let slip = solve_slip(
        |a| setup.turn(a),
        steer[0],
        model.simulation.slip_tolerance_rad,
        slip_hint,
    );
    let (alpha_left, least_squares, turn) = (slip.alpha, slip.least_squares, slip.at);

    // Strut forces by virtual power on each corner (chassis frame).
    let poses = [&g.left, &g.right];
    let mut out = StepOutputs {
        t_s: t,
        steer_rad: steer,
        curvature_per_m: turn.curvature,
        ay_mps2: turn.ay,
        alpha_rad: turn.alpha,
        normal_force_n: turn.normal,
        lateral_force_n: turn.lateral,
        roll_rad: g.roll,
        inclination_rad: inclination,
        track_m: track,
        contact_y_m: g.contact_y,
        cg_m: [g.cg.x - 0.5 * (g.contact_y[0] + g.contact_y[1]), g.cg.y],
        vsa_stiffness_n_per_m: vsa_stiffness,
        least_squares,
        ..StepOutputs::default()
    };
    let mut rate = [0.0; 3];
    let mut elastic_rate_per_s = [0.0; 2];
    for side in 0..2 {
        let pose = poses[side];
        let road_force = P2::new(turn.lateral[side], turn.normal[side]);
        let unroll = P2::new(g.roll_rotation.x, -g.roll_rotation.y);
        let force = turn_by(road_force, unroll);
        let length = state.strut_m[side];
        let vsa_force = vsa_stiffness * (statics.vsa_m[side] - pose.vsa_length);
        let needed = -force.dot(&g.contact_rate[side]) - vsa_force * pose.vsa_rate;
        let spring =
            statics.preload_n[side] + model.spring_rate_n_per_m * (statics.strut_m[side] - length);
        let (stop, stop_rate) = stop_force(model, length - statics.strut_m[side]);
        elastic_rate_per_s[side] = -(model.spring_rate_n_per_m
            + vsa_stiffness * pose.vsa_rate * pose.vsa_rate
            + stop_rate)
            / model.damping_n_s_per_m;
        let damper = needed - spring - stop;
        let strut_rate = -damper / model.damping_n_s_per_m;
        rate[side] = strut_rate;
        out.strut_length_m[side] = length;
        out.strut_rate_mps[side] = strut_rate;
        out.spring_force_n[side] = spring;
        out.damper_force_n[side] = damper;
        out.vsa_force_n[side] = vsa_force;
        out.stop_force_n[side] = stop;
        out.strut_force_n[side] = needed;
        if detail {
            out.closure_error_m = out.closure_error_m.max(model.corner.closure_error(pose));
        }
    }
    // Lateral speed of the inside contact, paper eq. (2): it slides outward of the turn.
    rate[2] = -model.speed_m_per_s * alpha_left.tan();
    // Roll rate from the contact rates: φ = atan2(−Δz, Δy), Δ = p_left − p_right.
    let d = g.contact[0] - g.contact[1];
    let d_rate = g.contact_rate[0] * rate[0] - g.contact_rate[1] * rate[1];
    out.roll_rate_rad_s = (d.y * d_rate.x - d.x * d_rate.y) / d.norm_squared();
    if !rate.iter().all(|r| r.is_finite()) {
        return Err(Failure::NonFinite("strut rates"));
    }
    let saturated = std::array::from_fn(|s| {
        setup.tires[s].past_peak_at(turn.normal[s], turn.alpha[s], turn.theta[s])
    });
    Ok(Evaluation {
        rate,
        elastic_rate_per_s,
        slip_slope: slip.slope,
        saturated,
        outputs: out,
    })
}

/// Bump/rebound stop force for strut extension `extension` from static (push-apart
/// positive) and its stiffness −dS/dℓ [N/m].
fn stop_force(model: &VehicleModel, extension: f64) -> (f64, f64) {
    match model.stops {
        None => (0.0, 0.0),
        Some(stops) => {
            if -extension > stops.compression_gap_m {
                (
                    stops.rate_n_per_m * (-extension - stops.compression_gap_m),
                    stops.rate_n_per_m,
                )
            } else if extension > stops.extension_gap_m {
                (
                    -stops.rate_n_per_m * (extension - stops.extension_gap_m),
                    stops.rate_n_per_m,
                )
            } else {
                (0.0, 0.0)
            }
        }
    }
}

/// The static references of a design: strut and VSA lengths at the hardpoints, and the
/// spring preloads that hold the straight-running load there (so ride height does not depend
/// on the spring rate; the VSA is unloaded at the static position).
pub fn statics(model: &VehicleModel) -> Result<Statics, Failure> {
    let l0 = model.corner.static_strut_length();
    let v0 = model.corner.static_vsa_length();
    let state = State {
        strut_m: [l0, l0],
        drift_m: 0.0,
    };
    let zero = Statics {
        strut_m: [l0, l0],
        vsa_m: [v0, v0],
        preload_n: [0.0, 0.0],
        normal_force_n: [0.0, 0.0],
    };
    let inputs = Inputs {
        t: 0.0,
        steer: [0.0, 0.0],
        vsa_stiffness: 0.0,
        slip_hint: None,
        detail: false,
    };
    let straight = evaluate(model, &zero, &inputs, &state)?;
    Ok(Statics {
        preload_n: straight.outputs.strut_force_n,
        normal_force_n: straight.outputs.normal_force_n,
        ..zero
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `solve_slip` on a plain residual: (α, least squares, slope).
    fn solve(residual: impl Fn(f64) -> f64, hint: Option<SlipHint>) -> (f64, bool, Option<f64>) {
        let s = solve_slip(|a| (residual(a), a), 0.15, 1e-12, hint);
        assert!(s.at == s.alpha || s.alpha.is_nan());
        (s.alpha, s.least_squares, s.slope)
    }

    #[test]
    fn slip_solve_finds_the_root_with_or_without_a_hint() {
        let residual = |a: f64| 1e5 * (0.07 - a);
        let (a, ls, slope) = solve(residual, None);
        assert!((a - 0.07).abs() < 1e-11 && !ls);
        assert!((slope.unwrap() + 1e5).abs() < 1e-3);
        // A hint that misses the root falls back to the wider brackets.
        let hint = SlipHint {
            center: 0.2,
            half_width: 1e-4,
            slope: None,
        };
        let (a, ls, _) = solve(residual, Some(hint));
        assert!((a - 0.07).abs() < 1e-11 && !ls);
        // A root just outside [0, δ] (tire offsets, lateral CG) is found by widening.
        let (a, ls, _) = solve(|a: f64| 1e5 * (-0.01 - a), None);
        assert!((a + 0.01).abs() < 1e-11 && !ls);
    }

    #[test]
    fn slip_solve_warm_starts_with_the_secant_and_falls_back_to_brent() {
        let residual = |a: f64| 1e5 * (0.07 - a) - 2e5 * (a - 0.07).powi(3);
        let hint = |center: f64, slope: f64| SlipHint {
            center,
            half_width: 1e-4,
            slope: Some(slope),
        };
        // A close start with a rough slope: the secant method.
        let (a, ls, slope) = solve(residual, Some(hint(0.0701, -0.8e5)));
        assert!((a - 0.07).abs() < 1e-12 && !ls, "{a}");
        assert!((slope.unwrap() + 1e5).abs() < 1e2);
        // A slope of the wrong sign walks away from the root: Brent takes over.
        let (a, ls, _) = solve(residual, Some(hint(0.0701, 1e5)));
        assert!((a - 0.07).abs() < 1e-11 && !ls, "{a}");
    }

    #[test]
    fn slip_solve_falls_back_to_least_squares_without_a_sign_change() {
        // (a − 0.1)² + 1 never vanishes: the least-squares answer is its minimum, flagged.
        let (a, ls, _) = solve(|a: f64| (a - 0.1).powi(2) + 1.0, None);
        assert!(ls);
        assert!((a - 0.1).abs() < 1e-6, "{a}");
        // Non-finite residuals give NaN (the run then ends as non_finite).
        let (a, ls, _) = solve(|_| f64::NAN, None);
        assert!(ls && a.is_nan());
    }
}
