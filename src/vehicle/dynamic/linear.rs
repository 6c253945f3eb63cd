//! The design's linearised yaw–roll model at the static position (docs/model-dynamic.md, the classical
//! three-degree-of-freedom model of Segel 1956 as written in docs/model-dynamic.md): roll frequency and
//! damping ratio, roll gradient, understeer gradient and yaw gain, and the heave frequency
//! of each axle.
//!
//! Parameters come from the design: axle cornering stiffnesses are the tire law's slope at
//! α = 0, γ = 0 at the static wheel loads; the front roll stiffness is the wheel rate
//! (spring, VSA and front ARB through the exact linkage's motion ratios) times t²/2, the rear
//! one K_φr plus the rear ARB (and rear VSA), each in series with the tires' own roll
//! stiffness K_p·t²/2; the roll axis joins the front roll centre (from the linkage's instant
//! centre) and the rear one; e is the sprung CG's height above it.
//!
//!   m·(v̇ + V·r) − m_s·e·φ̈ = −(C_f + C_r)·v/V − (C_f·a − C_r·b)·r/V + C_f·δ
//!   I_z·ṙ = −(C_f·a − C_r·b)·v/V − (C_f·a² + C_r·b²)·r/V + C_f·a·δ
//!   (I_xx + m_s·e²)·φ̈ − m_s·e·(v̇ + V·r) = (m_s·g·e − K_φ)·φ − C_φ·φ̇
//!
//! # References
//! - L. Segel, "Theoretical prediction and experimental substantiation of the response of the
//!   automobile to steering control", Proc. IMechE Automobile Division, 1956.
//! - T. D. Gillespie, *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 6 and 8.

use nalgebra::{Matrix4, Vector4};

use super::eval::{DynStatics, front_wheel_force, rear_vsa_rate};
use super::model::DynamicModel;
use crate::tire::MagicFormula;
use crate::tire::cornering_stiffness;
use crate::vehicle::corner::perp;
use crate::vehicle::model::{GRAVITY, VehicleModel};

/// The linear yaw–roll model's parameters and results.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearYawRoll {
    /// Front and rear axle cornering stiffness [N/rad].
    pub cornering_stiffness_n_per_rad: [f64; 2],
    /// Front and rear roll stiffness (tires in series) \[N·m/rad\].
    pub roll_stiffness_n_m_per_rad: [f64; 2],
    /// Front and rear roll damping \[N·m·s/rad\].
    pub roll_damping_n_m_s_per_rad: [f64; 2],
    /// Front and rear roll-centre heights \[m\].
    pub roll_centre_m: [f64; 2],
    /// Sprung CG height above the roll axis e \[m\].
    pub e_m: f64,
    /// Understeer gradient K_us \[rad per g\].
    pub understeer_rad_per_g: f64,
    /// Steady yaw-rate gain r/δ [1/s].
    pub yaw_gain_per_s: f64,
    /// Roll gradient φ/a_y \[rad per m/s²\].
    pub roll_gradient_rad_per_mps2: f64,
    /// Roll alone: undamped natural frequency √((K_φ − m_s·g·e)/(I_xx + m_s·e²))/2π \[Hz\] and
    /// damping ratio.
    pub roll_alone: [f64; 2],
    /// The coupled roll mode: damped frequency Im λ/2π \[Hz\] (the frequency of its free
    /// oscillation; the natural frequency is this over √(1 − ζ²)) and damping ratio ζ.
    pub roll_mode: [f64; 2],
    /// The coupled lateral/yaw mode, if oscillatory: damped frequency Im λ/2π \[Hz\] and
    /// damping ratio.
    pub yaw_mode: Option<[f64; 2]>,
    /// Heave (ride) natural frequency of each axle's sprung share on its wheel rates in
    /// series with the tires \[Hz\].
    pub heave_frequency_hz: [f64; 2],
    /// Wheel rate of the front and rear suspension used [N/m].
    pub wheel_rate_n_per_m: [f64; 2],
    /// K_s·MR² + K_VSA·MR_VSA² of the front suspension [N/m].
    pub nominal_front_wheel_rate_n_per_m: f64,
    /// The state matrix M⁻¹·A of (v, r, φ, φ̇), v at the roll axis (row-major).
    pub system: [[f64; 4]; 4],
}

/// Series combination of two stiffnesses.
fn series(a: f64, b: f64) -> f64 {
    if a <= 0.0 || b <= 0.0 {
        0.0
    } else {
        a * b / (a + b)
    }
}

/// The linear model of the design at VSA output stiffness `k_vsa` [N/m]. With `geometric`,
/// the front wheel rate is the linkage's dF_N/dz at the static load (it includes the motion
/// ratio's change with travel); without, the textbook K_s·MR² + K_VSA·MR_VSA².
pub fn yaw_roll(
    model: &VehicleModel,
    dm: &DynamicModel,
    statics: &DynStatics,
    k_vsa: f64,
    geometric: bool,
) -> LinearYawRoll {
    let corner = &model.corner;
    let Ok(pose) = corner.pose(statics.strut_m) else {
        return LinearYawRoll::default();
    };
    let dz = pose.contact_rate.y;
    let mr = 1.0 / dz.abs();
    let mr_vsa = (pose.vsa_rate / dz).abs();
    let sr = pose.joints.strut_rocker;
    let strut_dir = (sr - corner.strut_chassis) / statics.strut_m;
    let rocker_per_z = (1.0 / strut_dir.dot(&perp(sr - corner.rocker_pivot))) / dz;
    let t_f = 2.0 * corner.contact.x;
    let t_r = dm.rear_track_m;
    let kp = model.tire_vertical_stiffness_n_per_m;
    let nominal_f = model.spring_rate_n_per_m * mr * mr + k_vsa * mr_vsa * mr_vsa;
    let wheel_f = if geometric {
        // dF_N/dz of the linkage at the static load, by central difference over ±0.1 mm of
        // strut travel.
        let h = 1e-4;
        match (
            front_wheel_force(model, dm, statics, k_vsa, statics.strut_m + h),
            front_wheel_force(model, dm, statics, k_vsa, statics.strut_m - h),
        ) {
            (Some((f1, z1)), Some((f0, z0))) => (f1 - f0) / (z1 - z0),
            _ => nominal_f,
        }
    } else {
        nominal_f
    };
    let wheel_r = dm.rear_wheel_rate + rear_vsa_rate(dm, statics, k_vsa);
    let k_front = wheel_f * t_f * t_f / 2.0 + dm.front_arb * (rocker_per_z * t_f).powi(2);
    let k_rear =
        dm.rear_roll_stiffness + dm.rear_arb + rear_vsa_rate(dm, statics, k_vsa) * t_r * t_r / 2.0;
    let roll_stiffness = [
        series(k_front, kp * t_f * t_f / 2.0),
        series(k_rear, kp * t_r * t_r / 2.0),
    ];
    let roll_damping = [
        model.damping_n_s_per_m * mr * mr * t_f * t_f / 2.0,
        dm.rear_roll_damping,
    ];
    // Front roll centre: the contact's path normal through the contact meets the centreline.
    let c = pose.contact;
    let rc_front = c.y + c.x * pose.contact_rate.x / pose.contact_rate.y;
    let rc_rear = dm.rear_roll_centre_m;
    let axis = rc_front + (rc_rear - rc_front) * (1.0 - model.front_share);
    let e = model.cg[1] - axis;
    let stiffness = |tire: &MagicFormula, fz: f64| cornering_stiffness(tire, fz);
    let c_f = stiffness(&model.tire, statics.normal_force_n[0])
        + stiffness(&model.tire, statics.normal_force_n[1]);
    let c_r = stiffness(&dm.rear_tire, statics.normal_force_n[2])
        + stiffness(&dm.rear_tire, statics.normal_force_n[3]);
    let m = dm.total_mass_kg;
    let m_s = model.sprung_mass_kg;
    let (a, b) = (dm.a_m, dm.b_m);
    let speed = model.speed_m_per_s;
    let l = model.wheelbase_m;
    let w_f = (statics.normal_force_n[0] + statics.normal_force_n[1]) / GRAVITY;
    let w_r = (statics.normal_force_n[2] + statics.normal_force_n[3]) / GRAVITY;
    // K_us = W_f/C_f − W_r/C_r with W the axle weights in newtons: rad per g.
    let understeer = (w_f * GRAVITY) / c_f - (w_r * GRAVITY) / c_r;
    let yaw_gain = (speed / l) / (1.0 + understeer * speed * speed / (GRAVITY * l));
    let k_phi = roll_stiffness[0] + roll_stiffness[1];
    let c_phi = roll_damping[0] + roll_damping[1];
    let i_roll = dm.roll_inertia + m_s * e * e;
    let net = k_phi - m_s * GRAVITY * e;
    let roll_alone = if net > 0.0 {
        let omega = (net / i_roll).sqrt();
        [
            omega / std::f64::consts::TAU,
            c_phi / (2.0 * (net * i_roll).sqrt()),
        ]
    } else {
        [0.0, 0.0]
    };
    // States (v, r, φ, φ̇): M·ẋ = A·x, with the roll–lateral coupling m_s·e scaled by `s`.
    let cs = c_f + c_r;
    let cm = c_f * a - c_r * b;
    let cq = c_f * a * a + c_r * b * b;
    let eigenvalues_system = |s: f64| -> Option<Matrix4<f64>> {
        let k = s * m_s * e;
        let mass = Matrix4::new(
            m,
            0.0,
            0.0,
            -k, //
            0.0,
            dm.yaw_inertia,
            0.0,
            0.0, //
            0.0,
            0.0,
            1.0,
            0.0, //
            -k,
            0.0,
            0.0,
            i_roll,
        );
        let a_mat = Matrix4::new(
            -cs / speed,
            -cm / speed - m * speed,
            0.0,
            0.0, //
            -cm / speed,
            -cq / speed,
            0.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            0.0,
            k * speed,
            m_s * GRAVITY * e - k_phi,
            -c_phi,
        );
        Some(mass.try_inverse()? * a_mat)
    };
    let eigenvalues = |s: f64| -> Option<Vec<nalgebra::Complex<f64>>> {
        let eig: Vector4<nalgebra::Complex<f64>> = eigenvalues_system(s)?.complex_eigenvalues();
        Some(eig.iter().copied().collect())
    };
    let mode = |z: nalgebra::Complex<f64>| [z.im.abs() / std::f64::consts::TAU, -z.re / z.norm()];
    let mut roll_mode = [0.0, 0.0];
    let mut yaw_mode = None;
    // Follow the roll eigenvalue from the decoupled model (s = 0: roll alone exactly) to the
    // coupled one (s = 1) by continuation, so the roll mode is identified by what it is.
    let mut system = [[0.0; 4]; 4];
    if let Some(full) = eigenvalues_system(1.0) {
        for (i, row) in system.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = full[(i, j)];
            }
        }
    }
    if net > 0.0 && c_phi * c_phi < 4.0 * net * i_roll {
        let omega = (net / i_roll).sqrt();
        let zeta = roll_alone[1];
        let mut tracked = nalgebra::Complex::new(-zeta * omega, omega * (1.0 - zeta * zeta).sqrt());
        let steps = 50;
        let mut last = None;
        for n in 1..=steps {
            let Some(eig) = eigenvalues(n as f64 / steps as f64) else {
                break;
            };
            if let Some(next) = eig
                .iter()
                .copied()
                .filter(|z| z.im >= 0.0)
                .min_by(|p, q| (p - tracked).norm().total_cmp(&(q - tracked).norm()))
            {
                tracked = next;
            }
            last = Some(eig);
        }
        if let Some(eig) = last {
            roll_mode = mode(tracked);
            yaw_mode = eig
                .iter()
                .copied()
                .filter(|z| z.im > 0.0 && (z - tracked).norm() > 1e-9 * tracked.norm())
                .map(mode)
                .next();
        }
    }
    let heave = |k_wheel: f64, mass: f64| {
        let k = 2.0 * series(k_wheel, kp);
        (k / mass).sqrt() / std::f64::consts::TAU
    };
    LinearYawRoll {
        cornering_stiffness_n_per_rad: [c_f, c_r],
        roll_stiffness_n_m_per_rad: roll_stiffness,
        roll_damping_n_m_s_per_rad: roll_damping,
        roll_centre_m: [rc_front, rc_rear],
        e_m: e,
        understeer_rad_per_g: understeer,
        yaw_gain_per_s: yaw_gain,
        roll_gradient_rad_per_mps2: if net > 0.0 {
            m_s * e / net
        } else {
            f64::INFINITY
        },
        roll_alone,
        roll_mode,
        yaw_mode,
        heave_frequency_hz: [
            heave(wheel_f, m_s * model.front_share),
            heave(wheel_r, m_s * (1.0 - model.front_share)),
        ],
        wheel_rate_n_per_m: [wheel_f, wheel_r],
        nominal_front_wheel_rate_n_per_m: nominal_f,
        system,
    }
}
