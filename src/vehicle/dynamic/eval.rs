//! One evaluation of the dynamic vehicle (docs/model-dynamic.md): from (t, state) to the state rates,
//! the stiff part of their Jacobian and every output of a time-series row.
//!
//! Coordinates (all in the yaw frame, which moves forward at the constant speed V and turns
//! with the yaw rate r): the reference point P is the chassis point on the road under the
//! whole vehicle's CG at the static position. The chassis pose is P's heave z and the roll φ
//! about P's x axis; lateral velocity v and yaw rate r are P's. Roll-plane vectors are
//! (lateral, vertical) pairs, lateral origin at P, vertical origin on the road.
//!
//! Order of one evaluation:
//! 1. Front corners: exact pose of each push-rod linkage for its strut length (`Corner::pose`),
//!    moved into the yaw frame by the roll and heave; rear wheels: vertical position from the
//!    suspension travel s and the body's motion at the wheel station.
//! 2. Tires: compression δ from the pose, elastic-plus-damping normal force
//!    F* = K_p·δ + c_p·δ̇ (δ̇ without the suspension's own rate), lateral force from the tire law
//!    at load max(0, F*), the wheel's inclination and its slip (or the relaxed slip α′).
//! 3. Suspension rates: each front corner is massless, so virtual power on its one freedom ℓ
//!    gives the strut force the linkage needs, S = q·F_N − F_L·p′_y − F_u·p′_wc − S_VSA·ℓ′_VSA
//!    plus the ARB's term; the damper takes what the spring and stops do not,
//!    ℓ̇ = −(S − S_spring − S_stop)/C (docs/model.md), with F_N = F* + c_p·q·ℓ̇ solved with
//!    it. An airborne wheel (F_N would be ≤ 0) has F_N = 0 and no lateral force. Rear: the
//!    massless wheel's vertical balance F_N = F_s + c_r·ṡ + m_u·g + (roll-centre link share
//!    of the lateral force).
//! 4. Chassis: Newton–Euler of the sprung mass (lateral, vertical, roll about its CG) with the
//!    contact forces at the contact points and the unsprung masses' d'Alembert loads at the
//!    wheel centres, and the whole vehicle's yaw.

// The per-wheel arrays (FL, FR, RL, RR) are read together by wheel index throughout.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix2, SMatrix, Vector2};

use super::model::DynamicModel;
use super::spec::{LateralTireModel, TurnModel, VsaAxles};
use crate::tire::{TireLaw, cornering_stiffness};
use crate::vehicle::corner::{CornerPose, P2, PoseFailure, atan2, cross, perp, rotate, turn_by};
use crate::vehicle::model::{GRAVITY, VehicleModel};
use crate::vehicle::quasi_static::step::solve_slip;
use crate::vehicle::run::Failure;

/// Number of states.
pub const N: usize = 16;
/// Lateral velocity v of P [m/s].
pub const V: usize = 0;
/// Yaw rate r [rad/s].
pub const R: usize = 1;
/// Heading ψ \[rad\].
pub const PSI: usize = 2;
/// Lateral position of P on the road \[m\].
pub const Y: usize = 3;
/// Heave z of P from static \[m\], up positive.
pub const Z: usize = 4;
/// Heave rate [m/s].
pub const W: usize = 5;
/// Roll φ \[rad\], left side up positive.
pub const PHI: usize = 6;
/// Roll rate p [rad/s].
pub const P: usize = 7;
/// Front strut lengths (left, right) \[m\].
pub const STRUT: usize = 8;
/// Rear suspension compression from static (left, right) \[m\].
pub const REAR: usize = 10;
/// Relaxed slip angles α′ (FL, FR, RL, RR) \[rad\].
pub const ALPHA: usize = 12;
/// First state of the stiff vertical block (z, w, φ, p, ℓ_L, ℓ_R, s_L, s_R).
pub const BLOCK: usize = Z;
/// Size of the stiff vertical block.
pub const BLOCK_LEN: usize = 8;

/// The state vector.
pub type DynState = [f64; N];

/// The Jacobian of the vertical block's rates with respect to its states (stiff part).
pub type BlockJacobian = SMatrix<f64, BLOCK_LEN, BLOCK_LEN>;

/// Wheel names, in the order of every per-wheel array.
pub const WHEELS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// Static references of one design.
#[derive(Debug, Clone, Copy)]
pub struct DynStatics {
    /// Static strut length \[m\].
    pub strut_m: f64,
    /// Static VSA length \[m\].
    pub vsa_m: f64,
    /// Front spring preloads (push-apart positive) \[N\].
    pub preload_n: [f64; 2],
    /// Static normal forces (FL, FR, RL, RR) \[N\].
    pub normal_force_n: [f64; 4],
    /// Rear spring preloads (pushing the body up) \[N\].
    pub rear_preload_n: [f64; 2],
    /// Static tire compressions \[m\].
    pub deflection_m: [f64; 4],
    /// Static height of the front wheel centres \[m\].
    pub wheel_centre_z_m: f64,
    /// Static VSA motion ratio |dℓ_VSA/dz| and strut motion ratio |dℓ/dz| at the front.
    pub motion_ratios: [f64; 2],
    /// Cornering stiffness per unit load at the static load C_α(F_N,0)/F_N,0 per wheel
    /// [1/rad], the `linear` tire law's F_L = (C_α/F_N,0)·F_N·α.
    pub cornering_per_load: [f64; 4],
}

/// Everything one evaluation computes (one row of the dynamic time series). Per-wheel arrays
/// are (FL, FR, RL, RR); front-axle pairs are (left, right).
#[derive(Debug, Clone, Copy, Default)]
pub struct DynOutputs {
    /// Time \[s\].
    pub t_s: f64,
    /// Front steer angles (left, right) \[rad\].
    pub steer_rad: [f64; 2],
    /// Lateral velocity of P [m/s].
    pub lateral_velocity_m_per_s: f64,
    /// Yaw rate [rad/s].
    pub yaw_rate_rad_s: f64,
    /// Sideslip β = atan(v/V) at P \[rad\].
    pub sideslip_rad: f64,
    /// Lateral acceleration of the whole vehicle's CG, ΣF_y/m (its momentum balance) [m/s²].
    pub ay_mps2: f64,
    /// Path curvature a_y/V² of the front-axle view [1/m].
    pub curvature_per_m: f64,
    /// Heading \[rad\].
    pub heading_rad: f64,
    /// Lateral position of P on the road \[m\].
    pub path_y_m: f64,
    /// Position of P along the road \[m\] (integrated by the run from V, v and ψ; not a
    /// state: nothing depends on it but the driver).
    pub path_x_m: f64,
    /// Heave of P \[m\] and its rate [m/s].
    pub heave_m: f64,
    /// Heave rate [m/s].
    pub heave_rate_m_per_s: f64,
    /// Roll \[rad\].
    pub roll_rad: f64,
    /// Roll rate [rad/s].
    pub roll_rate_rad_s: f64,
    /// Normal forces (unilateral) \[N\].
    pub normal_force_n: [f64; 4],
    /// Unclipped compliant-tire force K_p·δ + c_p·δ̇ \[N\]: equals F_N on the ground, negative
    /// in proportion to the lift height in the air.
    pub virtual_normal_force_n: [f64; 4],
    /// Lateral forces in the wheel frame, +y (left) for zero steer \[N\].
    pub lateral_force_n: [f64; 4],
    /// Kinematic slip angles, positive toward the turn \[rad\].
    pub alpha_rad: [f64; 4],
    /// Slip angles the tire law uses (relaxed, or kinematic without relaxation) \[rad\].
    pub alpha_used_rad: [f64; 4],
    /// Tire compression δ \[m\] (negative: airborne).
    pub deflection_m: [f64; 4],
    /// Lift height max(0, −δ) \[m\].
    pub lift_height_m: [f64; 4],
    /// Inclination (ISO, as the tire law gets it) \[rad\].
    pub inclination_rad: [f64; 4],
    /// Lateral position of the contacts relative to P \[m\].
    pub contact_y_m: [f64; 4],
    /// Front strut lengths \[m\].
    pub strut_length_m: [f64; 2],
    /// Front strut rates [m/s].
    pub strut_rate_mps: [f64; 2],
    /// Front spring forces \[N\].
    pub spring_force_n: [f64; 2],
    /// Front damper forces \[N\].
    pub damper_force_n: [f64; 2],
    /// Front VSA forces along their lines \[N\].
    pub vsa_force_n: [f64; 2],
    /// Front stop forces \[N\].
    pub stop_force_n: [f64; 2],
    /// Strut force the linkage needs \[N\].
    pub strut_force_n: [f64; 2],
    /// Front ARB torque k_t·(θ_L − θ_R) \[N·m\].
    pub arb_torque_n_m: f64,
    /// Rear suspension compression from static \[m\].
    pub rear_travel_m: [f64; 2],
    /// Rear suspension compression rate [m/s].
    pub rear_travel_rate_mps: [f64; 2],
    /// Rear suspension force on the body (springs and anti-roll part, no damper) \[N\].
    pub rear_spring_force_n: [f64; 2],
    /// VSA output stiffness in use [N/m].
    pub vsa_stiffness_n_per_m: f64,
    /// Front track (distance between the front contacts) \[m\].
    pub track_m: f64,
    /// Sprung CG relative to the front contacts' midpoint (lateral) and above the road \[m\].
    pub cg_m: [f64; 2],
    /// Load-transfer ratio (F_N,R − F_N,L)/(F_N,R + F_N,L), front and rear.
    pub ltr: [f64; 2],
    /// Largest loop-closure error of the front corners \[m\] (with `detail`).
    pub closure_error_m: f64,
    /// Kinetic energy \[J\].
    pub kinetic_energy_j: f64,
    /// Potential energy (gravity and every elastic element) relative to static \[J\].
    pub potential_energy_j: f64,
    /// Power dissipated by the dampers and the tires' vertical damping \[W\].
    pub dissipation_w: f64,
    /// Power of the tires' lateral forces on the contact points' motion \[W\].
    pub tire_power_w: f64,
}

/// The rates and outputs at one (t, state).
#[derive(Debug, Clone, Copy)]
pub struct DynEval {
    /// d/dt of the state.
    pub rate: DynState,
    /// Stiff part of ∂(block rates)/∂(block states).
    pub jacobian: BlockJacobian,
    /// ∂α̇′/∂α′ = −V/σ per wheel (0 without relaxation) [1/s].
    pub relaxation_rate: f64,
    /// The outputs.
    pub outputs: DynOutputs,
}

#[inline]
fn mirror(v: P2) -> P2 {
    P2::new(-v.x, v.y)
}

/// The lateral tire law of wheel `wheel` (FL, FR, RL, RR) at inclination `gamma` \[rad\]:
/// the file's Magic Formula (the rear axle's own file; the right tires mirrored unless told
/// otherwise), or the `linear` law at the wheel's static cornering stiffness per unit load.
#[inline]
pub fn tire_law(
    model: &VehicleModel,
    dm: &DynamicModel,
    statics: &DynStatics,
    wheel: usize,
    gamma: f64,
) -> TireLaw {
    match dm.lateral_tire_model {
        LateralTireModel::Linear => TireLaw::Linear {
            per_load: statics.cornering_per_load[wheel],
        },
        LateralTireModel::MagicFormula => {
            let tire = if wheel < 2 {
                &model.tire
            } else {
                &dm.rear_tire
            };
            TireLaw::MagicFormula52(model.side_tire_of(tire, wheel % 2, gamma))
        }
    }
}

/// Front corner quantities that do not depend on the forces.
struct FrontCorner {
    pose: CornerPose,
    /// Contact point, yaw frame relative to P (lateral) and the road (vertical).
    contact: P2,
    /// R·c: the contact relative to P, rotated.
    rc: P2,
    /// d(contact)/dℓ, yaw frame.
    rc_rate: P2,
    /// Wheel centre, yaw frame.
    wheel_centre: P2,
    /// d(wheel centre)/dℓ, yaw frame.
    wc_rate: P2,
    /// ∂δ/∂ℓ = −(dp/dℓ)_z.
    q: f64,
    /// Rocker rate dθ/dℓ [rad/m].
    rocker_rate: f64,
    deflection: f64,
    /// δ̇ without the strut's own rate.
    deflection_rate_body: f64,
    gamma: f64,
}

/// The front ARB's twist θ_L − θ_R \[rad\]: the angle of the left rocker's rotation relative
/// to the right one's (one `atan2`).
#[inline]
fn arb_twist(front: &[FrontCorner; 2]) -> f64 {
    let (l, r) = (front[0].pose.rocker_rotation, front[1].pose.rocker_rotation);
    atan2(cross(r, l), r.dot(&l))
}

/// Wheel-level results.
#[derive(Clone, Copy, Default)]
struct WheelForces {
    normal: f64,
    virtual_normal: f64,
    lateral: f64,
    airborne: bool,
}

/// The stop force of the progressive stops (and its stiffness) for a strut extension.
#[inline]
fn stop(dm: &DynamicModel, extension: f64) -> (f64, f64) {
    dm.stops.map_or((0.0, 0.0), |s| s.force(extension))
}

/// Rear VSA wheel rate per wheel [N/m] for VSA output stiffness `k_vsa`.
#[inline]
pub fn rear_vsa_rate(dm: &DynamicModel, statics: &DynStatics, k_vsa: f64) -> f64 {
    match dm.vsa_axles {
        VsaAxles::Front => 0.0,
        VsaAxles::FrontAndRear => k_vsa * statics.motion_ratios[0].powi(2),
    }
}

/// The design one evaluation reads: the vehicle, its dynamic parameters and its statics.
#[derive(Clone, Copy)]
pub struct Design<'a> {
    /// The vehicle.
    pub model: &'a VehicleModel,
    /// Its dynamic model's parameters.
    pub dm: &'a DynamicModel,
    /// Its static references.
    pub statics: &'a DynStatics,
}

/// The inputs of one evaluation besides the state.
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    /// Time \[s\].
    pub t: f64,
    /// The inside (left) tire's steer angle \[rad\] (the outside one's from the Ackermann rule).
    pub steer_left: f64,
    /// The VSA output stiffness in use [N/m].
    pub k_vsa: f64,
    /// Whether to compute the outputs only a recorded row needs (closure error, energies,
    /// dissipation, tire power).
    pub detail: bool,
}

/// What every stage of one evaluation reads: the design, the inputs, the state and the
/// chassis pose's rotation and translation (computed once).
struct Ctx<'a> {
    model: &'a VehicleModel,
    dm: &'a DynamicModel,
    statics: &'a DynStatics,
    x: &'a DynState,
    k_vsa: f64,
    /// Front steer angles (left, right) \[rad\].
    steer: [f64; 2],
    /// Steer angles of the four wheels (the rear ones 0) and their (sin, cos).
    steer_all: [f64; 4],
    steer_sin_cos: [(f64, f64); 4],
    /// The heave as a vector (0, z).
    heave: P2,
    /// The roll's rotation (cos φ, sin φ) and its parts.
    roll: P2,
    sin_phi: f64,
    cos_phi: f64,
    /// Longitudinal position of each wheel from P \[m\].
    x_wheel: [f64; 4],
}

/// The rear wheels' stations (docs/model-dynamic.md, the rear axle).
struct RearWheels {
    /// Contact points, yaw frame.
    contact: [P2; 2],
    /// Tire compression and its rate without the suspension's own rate.
    deflection: [f64; 2],
    deflection_rate_body: [f64; 2],
    /// d(station height)/dφ.
    station_dphi: [f64; 2],
}

/// The four tires' vertical state (FL, FR, RL, RR).
struct TireLoads {
    deflection: [f64; 4],
    /// δ̇ without the suspension's own rate.
    deflection_rate_body: [f64; 4],
    /// K_p·δ + c_p·δ̇_body.
    elastic: [f64; 4],
    /// The load the tire law sees, max(0, elastic).
    load: [f64; 4],
    /// Inclination (ISO) \[rad\].
    gamma: [f64; 4],
    /// Lateral position of the contacts relative to P \[m\].
    contact_y: [f64; 4],
}

/// The suspension's elastic forces, which do not depend on the tire forces.
struct Suspension {
    spring: [f64; 2],
    stop_force: [f64; 2],
    stop_stiffness: [f64; 2],
    vsa_force: [f64; 2],
    arb_torque: f64,
    /// Rear wheel rate with the rear VSA's share [N/m].
    k_rear: f64,
    /// Rear stop force and stiffness per wheel.
    rear_stop: [(f64, f64); 2],
    /// Rear suspension force on the body (springs, anti-roll part, stops) \[N\].
    rear_spring: [f64; 2],
}

/// The wheels' force balance: suspension rates, contact forces and slip angles.
struct Balance {
    strut_rate: [f64; 2],
    rear_rate: [f64; 2],
    forces: [WheelForces; 4],
    /// Strut force the linkage needs \[N\].
    needed: [f64; 2],
    /// Kinematic slip with the final strut rates, and the slip the tire law used.
    alpha: [f64; 4],
    alpha_used: [f64; 4],
}

impl Balance {
    fn new(alpha: [f64; 4]) -> Self {
        Self {
            strut_rate: [0.0; 2],
            rear_rate: [0.0; 2],
            forces: [WheelForces::default(); 4],
            needed: [0.0; 2],
            alpha,
            alpha_used: alpha,
        }
    }
}

/// The chassis' reference points in the yaw frame.
struct ChassisPoints {
    /// Sprung CG, and its offset from P rotated by the roll (y_rel, c1).
    cg: P2,
    y_rel: f64,
    c1: f64,
    /// Contact points and wheel centres (FL, FR, RL, RR).
    contacts: [P2; 4],
    wheel_centres: [P2; 4],
}

/// The chassis' accelerations and the lateral acceleration reported.
struct ChassisRates {
    v_dot: f64,
    r_dot: f64,
    p_dot: f64,
    w_dot: f64,
    /// ψ̇: the yaw rate r, or V·κ of the kinematic turn.
    yaw_rate: f64,
    /// Lateral acceleration of the whole vehicle's CG [m/s²].
    ay: f64,
}

/// Evaluate the dynamic vehicle `design` at state `x`, in the order of the module docs: the
/// corners' poses, the tires' loads, the suspension's elastic forces, the wheels' balance
/// (the dynamic turn, or the kinematic turn of the verification mode, each its own path),
/// the chassis, the stiff Jacobian and the outputs.
pub fn evaluate(design: &Design, inputs: &Inputs, x: &DynState) -> Result<DynEval, Failure> {
    let Design { model, dm, statics } = *design;
    let steer = [
        inputs.steer_left,
        model.steering.outside_angle(inputs.steer_left),
    ];
    let steer_all = [steer[0], steer[1], 0.0, 0.0];
    let (sin_phi, cos_phi) = x[PHI].sin_cos();
    let c = Ctx {
        model,
        dm,
        statics,
        x,
        k_vsa: inputs.k_vsa,
        steer,
        steer_all,
        steer_sin_cos: std::array::from_fn(|i| steer_all[i].sin_cos()),
        heave: P2::new(0.0, x[Z]),
        roll: P2::new(cos_phi, sin_phi),
        sin_phi,
        cos_phi,
        x_wheel: [dm.a_m, dm.a_m, -dm.b_m, -dm.b_m],
    };
    let front = [front_corner(&c, 0)?, front_corner(&c, 1)?];
    let rear = rear_wheels(&c);
    let tires = tire_loads(&c, &front, &rear);
    let suspension = suspension(&c, &front);
    let laws: [TireLaw; 4] =
        std::array::from_fn(|i| tire_law(model, dm, statics, i, tires.gamma[i]));
    let points = chassis_points(&c, &front, &rear);
    let kinematic = dm.turn == TurnModel::Kinematic;
    let (balance, chassis) = if kinematic {
        let turn = kinematic_turn(model, &laws, dm, &front, &tires.load, steer);
        let balance = kinematic_balance(&c, &front, &tires, &suspension, &turn);
        let chassis = kinematic_chassis_rates(&c, &points, &balance.forces, &turn);
        (balance, chassis)
    } else {
        let balance = dynamic_balance(&c, &front, &tires, &suspension, &laws);
        let chassis = chassis_rates(&c, &points, &tires, &balance.forces)?;
        (balance, chassis)
    };
    let (rate, relaxation_rate) = state_rates(&c, &balance, &chassis)?;
    let jacobian = jacobian(
        &c,
        &front,
        &rear,
        &suspension,
        &balance.forces,
        &points,
        kinematic,
    );
    let mut outputs = outputs(
        &c,
        inputs.t,
        &front,
        &tires,
        &suspension,
        &balance,
        &chassis,
        &points,
    );
    if inputs.detail {
        detail_outputs(&c, &front, &tires, &suspension, &balance, &mut outputs);
    }
    Ok(DynEval {
        rate,
        jacobian,
        relaxation_rate,
        outputs,
    })
}

/// Stage 1, front corners: the exact pose of the linkage for its strut length, moved into
/// the yaw frame by the roll and heave.
fn front_corner(c: &Ctx, side: usize) -> Result<FrontCorner, Failure> {
    let corner = &c.model.corner;
    let x = c.x;
    let (phi, p, w) = (x[PHI], x[P], x[W]);
    let h_wc = c.dm.wheel_centre_height_m;
    let l = x[STRUT + side];
    let pose = corner.pose(l).map_err(|e: PoseFailure| {
        let name = ["left", "right"][side];
        Failure::TravelLimit(format!("{name} corner at strut length {l:.4} m: {e}"))
    })?;
    let mir = |q: P2| if side == 1 { mirror(q) } else { q };
    let contact_local = mir(pose.contact);
    let contact_rate_local = mir(pose.contact_rate);
    let arm = turn_by(P2::new(0.0, h_wc), pose.upright_rotation);
    let wc_local = mir(pose.contact + arm);
    let wc_rate_local = mir(pose.contact_rate + perp(arm) * pose.upright_rate);
    let rc = turn_by(contact_local, c.roll);
    let rc_rate = turn_by(contact_rate_local, c.roll);
    let contact = rc + c.heave;
    let rocker_rate = pose.rocker_rate(corner);
    let gamma = if side == 0 {
        phi + pose.upright_angle
    } else {
        phi - pose.upright_angle
    };
    Ok(FrontCorner {
        pose,
        contact,
        rc,
        rc_rate,
        wheel_centre: turn_by(wc_local, c.roll) + c.heave,
        wc_rate: turn_by(wc_rate_local, c.roll),
        q: -rc_rate.y,
        rocker_rate,
        deflection: c.statics.deflection_m[side] - contact.y,
        deflection_rate_body: -(p * rc.x + w),
        gamma,
    })
}

/// Stage 1, rear wheels: the vertical position from the suspension travel and the body's
/// motion at the wheel station; the contact moves laterally about the roll centre.
fn rear_wheels(c: &Ctx) -> RearWheels {
    let x = c.x;
    let (z, w, p) = (x[Z], x[W], x[P]);
    let h_wc = c.dm.wheel_centre_height_m;
    let t_r = c.dm.rear_track_m;
    let h_rc = c.dm.rear_roll_centre_m;
    let mut rear = RearWheels {
        contact: [P2::zeros(); 2],
        deflection: [0.0; 2],
        deflection_rate_body: [0.0; 2],
        station_dphi: [0.0; 2],
    };
    for j in 0..2 {
        let ys = if j == 0 { 0.5 * t_r } else { -0.5 * t_r };
        let dz_body = z + ys * c.sin_phi + h_wc * (c.cos_phi - 1.0);
        rear.station_dphi[j] = ys * c.cos_phi - h_wc * c.sin_phi;
        let dz_body_rate = w + rear.station_dphi[j] * p;
        let wheel = x[REAR + j] + dz_body;
        rear.contact[j] = P2::new(ys - h_rc * c.sin_phi, wheel);
        rear.deflection[j] = c.statics.deflection_m[2 + j] - wheel;
        rear.deflection_rate_body[j] = -dz_body_rate;
    }
    rear
}

/// Stage 2, tires: compression, the elastic-plus-damping normal force and the load the tire
/// law sees.
fn tire_loads(c: &Ctx, front: &[FrontCorner; 2], rear: &RearWheels) -> TireLoads {
    let kp = c.model.tire_vertical_stiffness_n_per_m;
    let cp = c.dm.tire_damping;
    let deflection = [
        front[0].deflection,
        front[1].deflection,
        rear.deflection[0],
        rear.deflection[1],
    ];
    let deflection_rate_body = [
        front[0].deflection_rate_body,
        front[1].deflection_rate_body,
        rear.deflection_rate_body[0],
        rear.deflection_rate_body[1],
    ];
    let elastic: [f64; 4] =
        std::array::from_fn(|i| kp * deflection[i] + cp * deflection_rate_body[i]);
    TireLoads {
        deflection,
        deflection_rate_body,
        elastic,
        load: std::array::from_fn(|i| elastic[i].max(0.0)),
        gamma: [front[0].gamma, front[1].gamma, 0.0, 0.0],
        contact_y: [
            front[0].contact.x,
            front[1].contact.x,
            rear.contact[0].x,
            rear.contact[1].x,
        ],
    }
}

/// Stage 3, the suspension's elastic forces: springs, stops, VSA, anti-roll bars, front and
/// rear.
fn suspension(c: &Ctx, front: &[FrontCorner; 2]) -> Suspension {
    let (model, dm, statics, x) = (c.model, c.dm, c.statics, c.x);
    let k_s = model.spring_rate_n_per_m;
    let arb_torque = if dm.front_arb == 0.0 {
        0.0
    } else {
        dm.front_arb * arb_twist(front)
    };
    let mut spring = [0.0; 2];
    let mut stop_force = [0.0; 2];
    let mut stop_stiffness = [0.0; 2];
    let mut vsa_force = [0.0; 2];
    for s in 0..2 {
        let l = x[STRUT + s];
        spring[s] = statics.preload_n[s] + k_s * (statics.strut_m - l);
        (stop_force[s], stop_stiffness[s]) = stop(dm, l - statics.strut_m);
        vsa_force[s] = c.k_vsa * (statics.vsa_m - front[s].pose.vsa_length);
    }
    let t_r = dm.rear_track_m;
    let k_rear = dm.rear_wheel_rate + rear_vsa_rate(dm, statics, c.k_vsa);
    let rear_roll_travel = (x[REAR + 1] - x[REAR]) / (t_r * t_r);
    // The progressive stops act on the rear wheel travel too (same gaps and rates, at the
    // wheel).
    let rear_stop = [stop(dm, -x[REAR]), stop(dm, -x[REAR + 1])];
    let rear_spring = [
        statics.rear_preload_n[0] + k_rear * x[REAR] - dm.rear_anti_roll * rear_roll_travel
            + rear_stop[0].0,
        statics.rear_preload_n[1]
            + k_rear * x[REAR + 1]
            + dm.rear_anti_roll * rear_roll_travel
            + rear_stop[1].0,
    ];
    Suspension {
        spring,
        stop_force,
        stop_stiffness,
        vsa_force,
        arb_torque,
        k_rear,
        rear_stop,
        rear_spring,
    }
}

/// The lateral velocity of each contact point in the yaw frame, (u_y, u_x), at strut rates
/// `strut_rate`: the rigid-body motion plus the point's own motion (roll and strut for the
/// front, roll about the roll centre for the rear).
fn contact_velocity(
    c: &Ctx,
    front: &[FrontCorner; 2],
    contact_y: &[f64; 4],
    strut_rate: &[f64; 2],
    i: usize,
) -> (f64, f64) {
    let (v, r, p) = (c.x[V], c.x[R], c.x[P]);
    let relative = if i < 2 {
        p * -front[i].rc.y + strut_rate[i] * front[i].rc_rate.x
    } else {
        -c.dm.rear_roll_centre_m * c.cos_phi * p
    };
    let uy = v + c.x_wheel[i] * r + relative;
    let ux = c.model.speed_m_per_s - contact_y[i] * r;
    (uy, ux)
}

/// Kinematic slip angles from the planar motion of the contact points, at strut rates
/// `strut_rate`.
fn slip(
    c: &Ctx,
    front: &[FrontCorner; 2],
    contact_y: &[f64; 4],
    strut_rate: &[f64; 2],
) -> [f64; 4] {
    std::array::from_fn(|i| {
        let (uy, ux) = contact_velocity(c, front, contact_y, strut_rate, i);
        c.steer_all[i] - atan2(uy, ux)
    })
}

/// Stage 4, one front corner's balance: virtual power on its freedom ℓ gives the strut force
/// the linkage needs, and the damper takes what the spring and stops do not, with
/// F_N = F* + c_p·q·ℓ̇ solved with it; an airborne wheel has F_N = 0 and no lateral force.
/// `lateral` is the tire's lateral force and `f_lat` its part in the roll plane; `a_y` the
/// lateral acceleration of the unsprung mass's d'Alembert load. (strut rate, strut force
/// needed, wheel forces).
#[allow(clippy::too_many_arguments)]
fn front_balance(
    c: &Ctx,
    fc: &FrontCorner,
    s: usize,
    elastic: f64,
    lateral: f64,
    f_lat: f64,
    a_y: f64,
    susp: &Suspension,
) -> (f64, f64, WheelForces) {
    let m_uf = c.dm.front_unsprung_kg;
    let cp = c.dm.tire_damping;
    let c_front = c.model.damping_n_s_per_m;
    let arb_sign = [1.0, -1.0];
    let rest_without_lateral = m_uf * a_y * fc.wc_rate.x + m_uf * GRAVITY * fc.wc_rate.y
        - susp.vsa_force[s] * fc.pose.vsa_rate
        + arb_sign[s] * susp.arb_torque * fc.rocker_rate;
    let rest = rest_without_lateral - f_lat * fc.rc_rate.x;
    let s_el = susp.spring[s] + susp.stop_force[s];
    let c_eff = c_front + cp * fc.q * fc.q;
    let rate = -(fc.q * elastic + rest - s_el) / c_eff;
    let normal = elastic + cp * fc.q * rate;
    if elastic > 0.0 && normal > 0.0 {
        let forces = WheelForces {
            normal,
            virtual_normal: normal,
            lateral,
            airborne: false,
        };
        (rate, fc.q * normal + rest, forces)
    } else {
        let rate = -(rest_without_lateral - s_el) / c_front;
        let forces = WheelForces {
            normal: 0.0,
            virtual_normal: elastic + cp * fc.q * rate,
            lateral: 0.0,
            airborne: true,
        };
        (rate, rest_without_lateral, forces)
    }
}

/// Stage 4, one rear wheel's balance: the massless wheel's vertical balance
/// F_N = F_s + c_r·ṡ + m_u·g + the roll-centre links' share F_y,rear·h_rc/t_r of the axle's
/// lateral force `rear_lateral`. (travel rate, wheel forces).
fn rear_balance(
    c: &Ctx,
    j: usize,
    elastic: f64,
    lateral: f64,
    rear_lateral: f64,
    susp: &Suspension,
) -> (f64, WheelForces) {
    let dm = c.dm;
    let cp = dm.tire_damping;
    let c_rear = dm.rear_damping_per_wheel;
    let side = if j == 0 { -1.0 } else { 1.0 };
    let link = side * rear_lateral * dm.rear_roll_centre_m / dm.rear_track_m;
    let rest = dm.rear_unsprung_kg * GRAVITY + susp.rear_spring[j] + link;
    let rate = (elastic - rest) / (c_rear + cp);
    let normal = elastic - cp * rate;
    if elastic > 0.0 && normal > 0.0 {
        let forces = WheelForces {
            normal,
            virtual_normal: normal,
            lateral,
            airborne: false,
        };
        (rate, forces)
    } else {
        let rate = -rest / c_rear;
        let forces = WheelForces {
            normal: 0.0,
            virtual_normal: elastic - cp * rate,
            lateral: 0.0,
            airborne: true,
        };
        (rate, forces)
    }
}

/// Stage 4 of the dynamic turn: the tire law at each wheel's slip (relaxed, or kinematic
/// with the strut rates of a first pass: two passes without relaxation), the wheels'
/// balance, and the final kinematic slip.
fn dynamic_balance(
    c: &Ctx,
    front: &[FrontCorner; 2],
    tires: &TireLoads,
    susp: &Suspension,
    laws: &[TireLaw; 4],
) -> Balance {
    let relaxed = c.dm.relaxation_length_m.is_some();
    let passes = if relaxed { 1 } else { 2 };
    let mut b = Balance::new([0.0; 4]);
    for _ in 0..passes {
        let alpha = slip(c, front, &tires.contact_y, &b.strut_rate);
        b.alpha_used = if relaxed {
            std::array::from_fn(|i| c.x[ALPHA + i])
        } else {
            alpha
        };
        let lateral: [f64; 4] =
            std::array::from_fn(|i| laws[i].force(tires.load[i], b.alpha_used[i]));
        let lateral_yaw: f64 = (0..4).map(|i| lateral[i] * c.steer_sin_cos[i].1).sum();
        let a_estimate = lateral_yaw / c.dm.total_mass_kg;
        for s in 0..2 {
            let f_lat = lateral[s] * c.steer_sin_cos[s].1;
            let elastic = tires.elastic[s];
            (b.strut_rate[s], b.needed[s], b.forces[s]) = front_balance(
                c, &front[s], s, elastic, lateral[s], f_lat, a_estimate, susp,
            );
        }
        let rear_lateral = lateral[2] + lateral[3];
        for j in 0..2 {
            let elastic = tires.elastic[2 + j];
            (b.rear_rate[j], b.forces[2 + j]) =
                rear_balance(c, j, elastic, lateral[2 + j], rear_lateral, susp);
        }
    }
    b.alpha = slip(c, front, &tires.contact_y, &b.strut_rate);
    b
}

/// Stage 4 of the kinematic turn (verification mode, `turn = "kinematic"`): the quasi-static
/// model's turn and slip solve at the current loads gives the front lateral forces (in the
/// roll plane, no steer projection) and a_y; the rear axle is the front's image,
/// (1 − PT)/PT times its forces.
fn kinematic_balance(
    c: &Ctx,
    front: &[FrontCorner; 2],
    tires: &TireLoads,
    susp: &Suspension,
    turn: &KinematicTurn,
) -> Balance {
    let mut b = Balance::new(turn.alpha);
    for s in 0..2 {
        let lateral = turn.lateral[s];
        let elastic = tires.elastic[s];
        (b.strut_rate[s], b.needed[s], b.forces[s]) =
            front_balance(c, &front[s], s, elastic, lateral, lateral, turn.ay, susp);
    }
    let rho = (1.0 - c.model.front_share) / c.model.front_share;
    for j in 0..2 {
        let f = b.forces[j];
        b.forces[2 + j] = WheelForces {
            normal: rho * f.normal,
            virtual_normal: rho * f.virtual_normal,
            lateral: rho * f.lateral,
            airborne: f.airborne,
        };
    }
    b
}

/// The sprung CG, contact points and wheel centres in the yaw frame.
fn chassis_points(c: &Ctx, front: &[FrontCorner; 2], rear: &RearWheels) -> ChassisPoints {
    let rg = turn_by(P2::new(c.model.cg[0], c.model.cg[1]), c.roll);
    let h_wc = P2::new(0.0, c.dm.wheel_centre_height_m);
    ChassisPoints {
        cg: rg + c.heave,
        y_rel: rg.x,
        c1: rg.y,
        contacts: [
            front[0].contact,
            front[1].contact,
            rear.contact[0],
            rear.contact[1],
        ],
        wheel_centres: [
            front[0].wheel_centre,
            front[1].wheel_centre,
            rear.contact[0] + h_wc,
            rear.contact[1] + h_wc,
        ],
    }
}

/// Stage 5 of the dynamic turn: Newton–Euler of the sprung mass (lateral, vertical, roll
/// about its CG) with the contact forces at the contact points and the unsprung masses'
/// d'Alembert loads at the wheel centres, and the whole vehicle's yaw.
fn chassis_rates(
    c: &Ctx,
    pts: &ChassisPoints,
    tires: &TireLoads,
    forces: &[WheelForces; 4],
) -> Result<ChassisRates, Failure> {
    let (model, dm, x) = (c.model, c.dm, c.x);
    let (r, p) = (x[R], x[P]);
    let speed = model.speed_m_per_s;
    let m_s = model.sprung_mass_kg;
    let m = dm.total_mass_kg;
    let (m_uf, m_ur) = (dm.front_unsprung_kg, dm.rear_unsprung_kg);
    let m_u = [m_uf, m_uf, m_ur, m_ur];
    let cg = pts.cg;
    let mut sum_fy = 0.0;
    let mut sum_fn = 0.0;
    let mut roll_moment = 0.0;
    let mut yaw_moment = 0.0;
    let mut unsprung_arm = 0.0;
    let mut unsprung_known = 0.0;
    let mut sum_mu_x = 0.0;
    for i in 0..4 {
        let (sd, cd) = c.steer_sin_cos[i];
        let fy = forces[i].lateral * cd;
        let fz = forces[i].normal;
        let d = pts.contacts[i] - cg;
        sum_fy += fy;
        sum_fn += fz;
        roll_moment += d.x * fz - d.y * fy;
        yaw_moment += c.x_wheel[i] * fy + tires.contact_y[i] * forces[i].lateral * sd;
        let du = pts.wheel_centres[i] - cg;
        roll_moment -= du.x * m_u[i] * GRAVITY;
        unsprung_arm += m_u[i] * du.y;
        sum_mu_x += m_u[i] * c.x_wheel[i];
        unsprung_known += m_u[i] * du.y * (speed * r);
    }
    let r_dot = yaw_moment / dm.yaw_inertia;
    for i in 0..4 {
        unsprung_known += m_u[i] * (pts.wheel_centres[i] - cg).y * c.x_wheel[i] * r_dot;
    }
    let rhs1 = sum_fy - m * speed * r - (m_s * dm.sprung_cg_x_m + sum_mu_x) * r_dot
        + m_s * pts.y_rel * (p * p + r * r);
    let rhs2 = roll_moment + unsprung_known;
    let mass = Matrix2::new(m, -m_s * pts.c1, -unsprung_arm, dm.roll_inertia);
    let acc = mass
        .lu()
        .solve(&Vector2::new(rhs1, rhs2))
        .ok_or(Failure::NonFinite("chassis mass matrix"))?;
    let (v_dot, p_dot) = (acc[0], acc[1]);
    let weight = (m_s + 2.0 * m_uf + 2.0 * m_ur) * GRAVITY;
    let w_dot = (sum_fn - weight) / m_s - pts.y_rel * p_dot + pts.c1 * p * p;
    Ok(ChassisRates {
        v_dot,
        r_dot,
        p_dot,
        w_dot,
        yaw_rate: r,
        ay: sum_fy / m,
    })
}

/// The heave inertia of the chassis: the sprung mass, scaled in the kinematic turn.
fn heave_mass(c: &Ctx, kinematic: bool) -> f64 {
    if kinematic {
        c.dm.heave_inertia_scale * c.model.sprung_mass_kg
    } else {
        c.model.sprung_mass_kg
    }
}

/// Stage 5 of the kinematic turn: the sprung CG follows the path (a_y imposed, no lateral or
/// yaw dynamics); the front wrench on the chassis (road forces and unsprung loads) over PT is
/// the whole vehicle's (the rear is its image). Roll about the CG, whose lateral acceleration
/// is the imposed a_y, so only I_xx resists it; heave with the scaled inertia.
fn kinematic_chassis_rates(
    c: &Ctx,
    pts: &ChassisPoints,
    forces: &[WheelForces; 4],
    turn: &KinematicTurn,
) -> ChassisRates {
    let p = c.x[P];
    let m_uf = c.dm.front_unsprung_kg;
    let pt = c.model.front_share;
    let mut roll = 0.0;
    let mut vertical = 0.0;
    for i in 0..2 {
        let (fy, fz) = (forces[i].lateral, forces[i].normal);
        let d = pts.contacts[i] - pts.cg;
        let du = pts.wheel_centres[i] - pts.cg;
        roll += d.x * fz - d.y * fy - du.x * m_uf * GRAVITY + du.y * m_uf * turn.ay;
        vertical += fz - m_uf * GRAVITY;
    }
    let p_dot = roll / (pt * c.dm.roll_inertia);
    let m_s = c.model.sprung_mass_kg;
    let w_dot =
        (vertical / pt - m_s * GRAVITY) / heave_mass(c, true) - pts.y_rel * p_dot + pts.c1 * p * p;
    ChassisRates {
        v_dot: 0.0,
        r_dot: 0.0,
        p_dot,
        w_dot,
        yaw_rate: c.model.speed_m_per_s * turn.curvature,
        ay: turn.ay,
    }
}

/// The state rates, and ∂α̇′/∂α′ of the relaxation (0 without it).
fn state_rates(c: &Ctx, b: &Balance, ch: &ChassisRates) -> Result<(DynState, f64), Failure> {
    let x = c.x;
    let speed = c.model.speed_m_per_s;
    let mut rate = [0.0; N];
    rate[V] = ch.v_dot;
    rate[R] = ch.r_dot;
    rate[PSI] = ch.yaw_rate;
    let (sin_psi, cos_psi) = x[PSI].sin_cos();
    rate[Y] = speed * sin_psi + x[V] * cos_psi;
    rate[Z] = x[W];
    rate[W] = ch.w_dot;
    rate[PHI] = x[P];
    rate[P] = ch.p_dot;
    rate[STRUT] = b.strut_rate[0];
    rate[STRUT + 1] = b.strut_rate[1];
    rate[REAR] = b.rear_rate[0];
    rate[REAR + 1] = b.rear_rate[1];
    let relaxation_rate = match c.dm.relaxation_length_m {
        Some(sigma) => {
            let k = speed / sigma;
            // An airborne tire's carcass relaxes toward zero deflection: it lands with no
            // lateral force and builds it up over its relaxation length.
            for i in 0..4 {
                let target = if b.forces[i].airborne {
                    0.0
                } else {
                    b.alpha[i]
                };
                rate[ALPHA + i] = k * (target - x[ALPHA + i]);
            }
            -k
        }
        None => 0.0,
    };
    if !rate.iter().all(|q| q.is_finite()) {
        return Err(Failure::NonFinite("state rates"));
    }
    Ok((rate, relaxation_rate))
}

/// Stage 6, the stiff part of the vertical block's Jacobian (block order z, w, φ, p, ℓ_L,
/// ℓ_R, s_L, s_R): the tires' vertical stiffness through heave, roll and the suspension
/// rates, and the suspension's own elastic rates (springs, VSA, stops, anti-roll bars).
fn jacobian(
    c: &Ctx,
    front: &[FrontCorner; 2],
    rear: &RearWheels,
    susp: &Suspension,
    forces: &[WheelForces; 4],
    pts: &ChassisPoints,
    kinematic: bool,
) -> BlockJacobian {
    let (model, dm) = (c.model, c.dm);
    let kp = model.tire_vertical_stiffness_n_per_m;
    let cp = dm.tire_damping;
    let c_front = model.damping_n_s_per_m;
    let c_rear = dm.rear_damping_per_wheel;
    let heave_mass = heave_mass(c, kinematic);
    let mut jac = BlockJacobian::zeros();
    let chassis_share = if kinematic { model.front_share } else { 1.0 };
    jac[(0, 1)] = 1.0;
    jac[(2, 3)] = 1.0;
    for i in 0..4 {
        if forces[i].airborne {
            continue;
        }
        let mut grad = [0.0; BLOCK_LEN];
        grad[0] = -1.0;
        if i < 2 {
            grad[2] = -front[i].rc.x;
            grad[4 + i] = front[i].q;
        } else {
            grad[2] = -rear.station_dphi[i - 2];
            grad[6 + i - 2] = -1.0;
        }
        if kinematic && i >= 2 {
            // The rear image's stiffness is in the front's rows, scaled by 1/PT.
            continue;
        }
        let arm = (pts.contacts[i] - pts.cg).x;
        let row_self = if i < 2 { 4 + i } else { 6 + i - 2 };
        let self_gain = if i < 2 {
            -front[i].q * kp / (c_front + cp * front[i].q * front[i].q)
        } else {
            kp / (c_rear + cp)
        };
        for (k, g) in grad.iter().enumerate() {
            if *g == 0.0 {
                continue;
            }
            jac[(1, k)] += kp * g / (heave_mass * chassis_share);
            jac[(3, k)] += arm * kp * g / (dm.roll_inertia * chassis_share);
            jac[(row_self, k)] += self_gain * g;
        }
    }
    if kinematic {
        // ẇ carries −y_rel·ṗ: with the small inertias of the quasi-static limit the roll row
        // is stiff, so its coupling into heave is kept.
        for k in 0..BLOCK_LEN {
            let roll_row = jac[(3, k)];
            jac[(1, k)] -= pts.y_rel * roll_row;
        }
    }
    let mut c_eff = [c_front; 2];
    for s in 0..2 {
        if !forces[s].airborne {
            c_eff[s] += cp * front[s].q * front[s].q;
        }
        let fc = &front[s];
        jac[(4 + s, 4 + s)] -= (model.spring_rate_n_per_m
            + c.k_vsa * fc.pose.vsa_rate * fc.pose.vsa_rate
            + susp.stop_stiffness[s]
            + dm.front_arb * fc.rocker_rate * fc.rocker_rate)
            / c_eff[s];
    }
    let coupling = dm.front_arb * front[0].rocker_rate * front[1].rocker_rate;
    jac[(4, 5)] += coupling / c_eff[0];
    jac[(5, 4)] += coupling / c_eff[1];
    let t_r = dm.rear_track_m;
    let anti = dm.rear_anti_roll / (t_r * t_r);
    for j in 0..2 {
        let damping = if forces[2 + j].airborne {
            c_rear
        } else {
            c_rear + cp
        };
        jac[(6 + j, 6 + j)] -= (susp.k_rear + anti + susp.rear_stop[j].1) / damping;
        jac[(6 + j, 6 + 1 - j)] += anti / damping;
    }
    jac
}

/// Stage 7, the row's outputs (those every evaluation has).
#[allow(clippy::too_many_arguments)]
fn outputs(
    c: &Ctx,
    t: f64,
    front: &[FrontCorner; 2],
    tires: &TireLoads,
    susp: &Suspension,
    b: &Balance,
    ch: &ChassisRates,
    pts: &ChassisPoints,
) -> DynOutputs {
    let x = c.x;
    let cg = pts.cg;
    let mut out = DynOutputs {
        t_s: t,
        steer_rad: c.steer,
        lateral_velocity_m_per_s: x[V],
        yaw_rate_rad_s: ch.yaw_rate,
        sideslip_rad: atan2(x[V], c.model.speed_m_per_s),
        ay_mps2: ch.ay,
        curvature_per_m: ch.ay / (c.model.speed_m_per_s * c.model.speed_m_per_s),
        heading_rad: x[PSI],
        path_y_m: x[Y],
        heave_m: x[Z],
        heave_rate_m_per_s: x[W],
        roll_rad: x[PHI],
        roll_rate_rad_s: x[P],
        alpha_rad: b.alpha,
        alpha_used_rad: b.alpha_used,
        deflection_m: tires.deflection,
        inclination_rad: tires.gamma,
        contact_y_m: tires.contact_y,
        arb_torque_n_m: susp.arb_torque,
        vsa_stiffness_n_per_m: c.k_vsa,
        track_m: front[0].contact.x - front[1].contact.x,
        cg_m: [cg.x - 0.5 * (front[0].contact.x + front[1].contact.x), cg.y],
        ..DynOutputs::default()
    };
    for i in 0..4 {
        out.normal_force_n[i] = b.forces[i].normal;
        out.virtual_normal_force_n[i] = b.forces[i].virtual_normal;
        out.lateral_force_n[i] = b.forces[i].lateral;
        out.lift_height_m[i] = (-tires.deflection[i]).max(0.0);
    }
    for s in 0..2 {
        out.strut_length_m[s] = x[STRUT + s];
        out.strut_rate_mps[s] = b.strut_rate[s];
        out.spring_force_n[s] = susp.spring[s];
        out.stop_force_n[s] = susp.stop_force[s];
        out.vsa_force_n[s] = susp.vsa_force[s];
        out.strut_force_n[s] = b.needed[s];
        out.damper_force_n[s] = b.needed[s] - susp.spring[s] - susp.stop_force[s];
        out.rear_travel_m[s] = x[REAR + s];
        out.rear_travel_rate_mps[s] = b.rear_rate[s];
        out.rear_spring_force_n[s] = susp.rear_spring[s];
    }
    for (axle, k) in [(0, 0), (1, 2)] {
        let sum = out.normal_force_n[k] + out.normal_force_n[k + 1];
        out.ltr[axle] = if sum > 0.0 {
            (out.normal_force_n[k + 1] - out.normal_force_n[k]) / sum
        } else {
            0.0
        };
    }
    out
}

/// Stage 7 with `detail`: the corners' loop-closure error, the energies, the power the
/// dampers and the tires' vertical damping dissipate, and the lateral tire forces' power.
fn detail_outputs(
    c: &Ctx,
    front: &[FrontCorner; 2],
    tires: &TireLoads,
    susp: &Suspension,
    b: &Balance,
    out: &mut DynOutputs,
) {
    let cp = c.dm.tire_damping;
    let c_front = c.model.damping_n_s_per_m;
    let c_rear = c.dm.rear_damping_per_wheel;
    for fc in front {
        out.closure_error_m = out
            .closure_error_m
            .max(c.model.corner.closure_error(&fc.pose));
    }
    energy(c, front, &tires.deflection, susp.k_rear, out);
    let mut dissipation = 0.0;
    for s in 0..2 {
        dissipation += c_front * b.strut_rate[s] * b.strut_rate[s];
        dissipation += c_rear * b.rear_rate[s] * b.rear_rate[s];
    }
    let delta_rate: [f64; 4] = std::array::from_fn(|i| {
        if i < 2 {
            tires.deflection_rate_body[i] + front[i].q * b.strut_rate[i]
        } else {
            tires.deflection_rate_body[i] - b.rear_rate[i - 2]
        }
    });
    for i in 0..4 {
        if !b.forces[i].airborne {
            dissipation += cp * delta_rate[i] * delta_rate[i];
        }
    }
    out.dissipation_w = dissipation;
    let mut tire_power = 0.0;
    for i in 0..4 {
        let (uy, ux) = contact_velocity(c, front, &tires.contact_y, &b.strut_rate, i);
        let (sd, cd) = c.steer_all[i].sin_cos();
        tire_power += b.forces[i].lateral * (cd * uy - sd * ux);
    }
    out.tire_power_w = tire_power;
}

/// Kinetic and potential energy of the state (potential relative to static).
fn energy(
    c: &Ctx,
    front: &[FrontCorner; 2],
    deflection: &[f64; 4],
    k_rear: f64,
    out: &mut DynOutputs,
) {
    let (model, dm, statics, x, k_vsa) = (c.model, c.dm, c.statics, c.x, c.k_vsa);
    let m_s = model.sprung_mass_kg;
    let (v, r, phi, p, z, w) = (x[V], x[R], x[PHI], x[P], x[Z], x[W]);
    let rg = rotate(P2::new(model.cg[0], model.cg[1]), phi);
    let vgy = v + dm.sprung_cg_x_m * r - rg.y * p;
    let vgz = w + rg.x * p;
    let x_wheel = [dm.a_m, dm.a_m, -dm.b_m, -dm.b_m];
    let m_u = [
        dm.front_unsprung_kg,
        dm.front_unsprung_kg,
        dm.rear_unsprung_kg,
        dm.rear_unsprung_kg,
    ];
    let mut kinetic = 0.5 * m_s * (vgy * vgy + vgz * vgz)
        + 0.5 * dm.roll_inertia * p * p
        + 0.5 * dm.yaw_inertia * r * r;
    for i in 0..4 {
        let u = v + x_wheel[i] * r;
        kinetic += 0.5 * m_u[i] * u * u;
    }
    let mut potential = m_s * GRAVITY * (z + rg.y - model.cg[1]);
    let kp = model.tire_vertical_stiffness_n_per_m;
    for (d, d0) in deflection.iter().zip(statics.deflection_m) {
        let d = d.max(0.0);
        potential += 0.5 * kp * (d * d - d0 * d0);
    }
    for s in 0..2 {
        let dl = x[STRUT + s] - statics.strut_m;
        potential += -statics.preload_n[s] * dl + 0.5 * model.spring_rate_n_per_m * dl * dl;
        if let Some(st) = dm.stops {
            let bump = -dl - st.bump_gap_m;
            let rebound = dl - st.rebound_gap_m;
            for e in [bump, rebound] {
                if e > 0.0 {
                    potential += 0.5 * st.k1 * e * e + 0.25 * st.k3 * e.powi(4);
                }
            }
        }
        let dv = front[s].pose.vsa_length - statics.vsa_m;
        potential += 0.5 * k_vsa * dv * dv;
        potential +=
            dm.front_unsprung_kg * GRAVITY * (front[s].wheel_centre.y - statics.wheel_centre_z_m);
        let sj = x[REAR + s];
        potential += statics.rear_preload_n[s] * sj + 0.5 * k_rear * sj * sj;
        if let Some(st) = dm.stops {
            for e in [sj - st.bump_gap_m, -sj - st.rebound_gap_m] {
                if e > 0.0 {
                    potential += 0.5 * st.k1 * e * e + 0.25 * st.k3 * e.powi(4);
                }
            }
        }
        // Rear unsprung masses rise with the wheel.
        let wheel = statics.deflection_m[2 + s] - deflection[2 + s];
        potential += dm.rear_unsprung_kg * GRAVITY * wheel;
    }
    let twist = arb_twist(front);
    potential += 0.5 * dm.front_arb * twist * twist;
    let roll_travel = (x[REAR + 1] - x[REAR]) / dm.rear_track_m;
    potential += 0.5 * dm.rear_anti_roll * roll_travel * roll_travel;
    out.kinetic_energy_j = kinetic;
    out.potential_energy_j = potential;
}

/// The kinematic turn of the verification mode (`turn = "kinematic"`).
struct KinematicTurn {
    /// Path curvature κ [1/m].
    curvature: f64,
    /// a_y = V²·κ [m/s²].
    ay: f64,
    /// Slip angles (FL, FR; the rear's are not modelled) \[rad\].
    alpha: [f64; 4],
    /// Lateral forces (FL, FR; the rear's are set as the front's image) \[N\].
    lateral: [f64; 4],
}

/// The quasi-static model's geometric model in turn and slip solve (docs/model.md and
/// 4; `step::evaluate` does the same with its algebraic normal forces) at the compliant tires'
/// current loads: the inside slip α_i such that the front lateral forces balance the front
/// share of the d'Alembert load, F_L,FL + F_L,FR = (PT·m_s + 2·m_uf)·V²·κ, with κ and α_o from
/// tan(δ_i − α_i) = L·κ/(1 − κ·t/2) and tan(δ_o − α_o) = L·κ/(1 + κ·t/2), t the current front
/// track.
fn kinematic_turn(
    model: &VehicleModel,
    tires: &[TireLaw; 4],
    dm: &DynamicModel,
    front: &[FrontCorner; 2],
    load: &[f64; 4],
    steer: [f64; 2],
) -> KinematicTurn {
    let l = model.wheelbase_m;
    let track = front[0].contact.x - front[1].contact.x;
    let speed2 = model.speed_m_per_s * model.speed_m_per_s;
    let mass = model.sprung_mass_kg * model.front_share + 2.0 * dm.front_unsprung_kg;
    let turn = |alpha_left: f64| {
        let tan_i = (steer[0] - alpha_left).tan();
        let curvature = tan_i / (l + 0.5 * tan_i * track);
        let alpha_right = steer[1] - (l * curvature / (1.0 + 0.5 * curvature * track)).atan();
        let alpha = [alpha_left, alpha_right];
        let lateral: [f64; 2] = std::array::from_fn(|s| tires[s].force(load[s], alpha[s]));
        (curvature, alpha, lateral)
    };
    let residual = |a: f64| {
        let (curvature, alpha, lateral) = turn(a);
        (
            lateral[0] + lateral[1] - mass * speed2 * curvature,
            (curvature, alpha, lateral),
        )
    };
    let slip = solve_slip(
        residual,
        steer[0],
        model.simulation.slip_tolerance_rad,
        None,
    );
    let (curvature, alpha, lateral) = slip.at;
    KinematicTurn {
        curvature,
        ay: speed2 * curvature,
        alpha: [alpha[0], alpha[1], 0.0, 0.0],
        lateral: [lateral[0], lateral[1], 0.0, 0.0],
    }
}

/// Quasi-static vertical force of a front wheel held at strut length `l` by the spring, the
/// stops and the VSA (no lateral force, straight running), and the contact's height in the
/// chassis frame: (F_N \[N\], z \[m\]). Its slope dF_N/dz at the static length is the wheel
/// rate including the linkage's geometric stiffness (the motion ratio's change with travel
/// under the static load), which K_s·MR² alone leaves out.
pub fn front_wheel_force(
    model: &VehicleModel,
    dm: &DynamicModel,
    statics: &DynStatics,
    k_vsa: f64,
    l: f64,
) -> Option<(f64, f64)> {
    let pose = model.corner.pose(l).ok()?;
    let arm = turn_by(
        P2::new(0.0, dm.wheel_centre_height_m),
        pose.upright_rotation,
    );
    let wc_rate = pose.contact_rate + perp(arm) * pose.upright_rate;
    let spring = statics.preload_n[0] + model.spring_rate_n_per_m * (statics.strut_m - l);
    let (stop_force, _) = stop(dm, l - statics.strut_m);
    let vsa = k_vsa * (statics.vsa_m - pose.vsa_length) * pose.vsa_rate;
    // q·F_N + m_u·g·(dp_wc/dℓ)_z − S_VSA·ℓ′_VSA = S_spring + S_stop, q = −(dp/dℓ)_z.
    let rest = dm.front_unsprung_kg * GRAVITY * wc_rate.y - vsa;
    let q = -pose.contact_rate.y;
    Some(((spring + stop_force - rest) / q, pose.contact.y))
}

/// The static references: front strut preloads from the corner's virtual power at the static
/// loads, rear preloads, static tire compressions. Static wheel loads split each axle's share
/// of the sprung weight by the lever rule about its contacts (the sprung CG's lateral offset)
/// and add the unsprung weight.
pub fn statics(model: &VehicleModel, dm: &DynamicModel) -> Result<DynStatics, Failure> {
    let corner = &model.corner;
    let l0 = corner.static_strut_length();
    let pose = corner
        .pose(l0)
        .map_err(|e| Failure::TravelLimit(format!("static pose: {e}")))?;
    let half_track = corner.contact.x;
    let y_g = model.cg[0];
    let front_sprung = model.sprung_mass_kg * model.front_share * GRAVITY;
    let rear_sprung = model.sprung_mass_kg * (1.0 - model.front_share) * GRAVITY;
    let half_rear = 0.5 * dm.rear_track_m;
    let uf = dm.front_unsprung_kg * GRAVITY;
    let ur = dm.rear_unsprung_kg * GRAVITY;
    let normal = [
        front_sprung * (y_g + half_track) / (2.0 * half_track) + uf,
        front_sprung * (half_track - y_g) / (2.0 * half_track) + uf,
        rear_sprung * (y_g + half_rear) / (2.0 * half_rear) + ur,
        rear_sprung * (half_rear - y_g) / (2.0 * half_rear) + ur,
    ];
    let kp = model.tire_vertical_stiffness_n_per_m;
    let h_wc = dm.wheel_centre_height_m;
    let arm = P2::new(0.0, h_wc);
    let wc_rate = pose.contact_rate + perp(arm) * pose.upright_rate;
    // S = q·F_N − F_L·(dp/dℓ)_y + m_u·g·(dp_wc/dℓ)_z with q = −(dp/dℓ)_z, at zero slip and
    // inclination (a tire with offsets pushes sideways even there), no VSA load.
    let preload = |side: usize, fz: f64| {
        // (`cornering_per_load` is not known yet; the linear law gives 0 at zero slip anyway.)
        let lateral = match dm.lateral_tire_model {
            LateralTireModel::Linear => 0.0,
            LateralTireModel::MagicFormula => model.side_tire(side, 0.0).force(fz, 0.0),
        };
        let rate_y = if side == 0 {
            pose.contact_rate.x
        } else {
            -pose.contact_rate.x
        };
        -pose.contact_rate.y * fz - lateral * rate_y + dm.front_unsprung_kg * GRAVITY * wc_rate.y
    };
    let dz = pose.contact_rate.y;
    Ok(DynStatics {
        strut_m: l0,
        vsa_m: corner.static_vsa_length(),
        preload_n: [preload(0, normal[0]), preload(1, normal[1])],
        normal_force_n: normal,
        rear_preload_n: [normal[2] - ur, normal[3] - ur],
        deflection_m: std::array::from_fn(|i| normal[i] / kp),
        wheel_centre_z_m: (pose.contact + arm).y,
        motion_ratios: [(pose.vsa_rate / dz).abs(), (1.0 / dz).abs()],
        cornering_per_load: std::array::from_fn(|i| {
            let tire = if i < 2 { &model.tire } else { &dm.rear_tire };
            cornering_stiffness(tire, normal[i]) / normal[i]
        }),
    })
}
