//! [`COLUMNS`], the dynamic model's one table of the time series.
//!
//! Camber uses the automotive sign, as in the quasi-static model's table.

use super::run::Row;
use crate::vehicle::columns::{Column, real, time_series_table};

/// A wheel off the ground: its normal force is zero.
fn airborne(r: &Row, side: usize) -> bool {
    r.outputs.normal_force_n[side] <= 0.0
}

/// The dynamic model has no slip solve to fall back.
fn no_least_squares(_: &Row) -> bool {
    false
}

/// Every column, in file order: the front axle's (the columns every model shares), then the
/// chassis states, every wheel's forces, slip and lift, the rear suspension, the ARB and the
/// energy terms (docs/model-dynamic.md). Wheels FL, FR, RL, RR.
pub const COLUMNS: &[Column<Row>] = time_series_table!(
    alpha: alpha_used_rad,
    lifted: airborne,
    least_squares: no_least_squares,
    own: [
    // The whole vehicle.
    real("lateral_velocity_m_per_s", |r| {
        r.outputs.lateral_velocity_m_per_s
    }),
    real("yaw_rate_deg_s", |r| r.outputs.yaw_rate_rad_s.to_degrees()),
    real("sideslip_deg", |r| r.outputs.sideslip_rad.to_degrees()),
    real("heading_deg", |r| r.outputs.heading_rad.to_degrees()),
    real("path_y_m", |r| r.outputs.path_y_m),
    real("heave_m", |r| r.outputs.heave_m),
    real("heave_rate_m_per_s", |r| r.outputs.heave_rate_m_per_s),
    real("fn_front_left_n", |r| r.outputs.normal_force_n[0]),
    real("fn_front_right_n", |r| r.outputs.normal_force_n[1]),
    real("fn_rear_left_n", |r| r.outputs.normal_force_n[2]),
    real("fn_rear_right_n", |r| r.outputs.normal_force_n[3]),
    real("fn_virtual_front_left_n", |r| {
        r.outputs.virtual_normal_force_n[0]
    }),
    real("fn_virtual_front_right_n", |r| {
        r.outputs.virtual_normal_force_n[1]
    }),
    real("fn_virtual_rear_left_n", |r| {
        r.outputs.virtual_normal_force_n[2]
    }),
    real("fn_virtual_rear_right_n", |r| {
        r.outputs.virtual_normal_force_n[3]
    }),
    real("fl_front_left_n", |r| r.outputs.lateral_force_n[0]),
    real("fl_front_right_n", |r| r.outputs.lateral_force_n[1]),
    real("fl_rear_left_n", |r| r.outputs.lateral_force_n[2]),
    real("fl_rear_right_n", |r| r.outputs.lateral_force_n[3]),
    real("alpha_front_left_deg", |r| {
        r.outputs.alpha_used_rad[0].to_degrees()
    }),
    real("alpha_front_right_deg", |r| {
        r.outputs.alpha_used_rad[1].to_degrees()
    }),
    real("alpha_rear_left_deg", |r| {
        r.outputs.alpha_used_rad[2].to_degrees()
    }),
    real("alpha_rear_right_deg", |r| {
        r.outputs.alpha_used_rad[3].to_degrees()
    }),
    real("alpha_kinematic_front_left_deg", |r| {
        r.outputs.alpha_rad[0].to_degrees()
    }),
    real("alpha_kinematic_front_right_deg", |r| {
        r.outputs.alpha_rad[1].to_degrees()
    }),
    real("alpha_kinematic_rear_left_deg", |r| {
        r.outputs.alpha_rad[2].to_degrees()
    }),
    real("alpha_kinematic_rear_right_deg", |r| {
        r.outputs.alpha_rad[3].to_degrees()
    }),
    real("lift_front_left_m", |r| r.outputs.lift_height_m[0]),
    real("lift_front_right_m", |r| r.outputs.lift_height_m[1]),
    real("lift_rear_left_m", |r| r.outputs.lift_height_m[2]),
    real("lift_rear_right_m", |r| r.outputs.lift_height_m[3]),
    real("tire_deflection_front_left_m", |r| {
        r.outputs.deflection_m[0]
    }),
    real("tire_deflection_front_right_m", |r| {
        r.outputs.deflection_m[1]
    }),
    real("tire_deflection_rear_left_m", |r| r.outputs.deflection_m[2]),
    real("tire_deflection_rear_right_m", |r| {
        r.outputs.deflection_m[3]
    }),
    real("rear_travel_left_m", |r| r.outputs.rear_travel_m[0]),
    real("rear_travel_right_m", |r| r.outputs.rear_travel_m[1]),
    real("rear_spring_force_left_n", |r| {
        r.outputs.rear_spring_force_n[0]
    }),
    real("rear_spring_force_right_n", |r| {
        r.outputs.rear_spring_force_n[1]
    }),
    real("arb_torque_nm", |r| r.outputs.arb_torque_n_m),
    real("ltr_front", |r| r.outputs.ltr[0]),
    real("ltr_rear", |r| r.outputs.ltr[1]),
    real("kinetic_energy_j", |r| r.outputs.kinetic_energy_j),
    real("potential_energy_j", |r| r.outputs.potential_energy_j),
    real("dissipation_w", |r| r.outputs.dissipation_w),
    real("tire_power_w", |r| r.outputs.tire_power_w),
    ],
);
