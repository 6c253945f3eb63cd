//! [`COLUMNS`], the quasi-static model's one table of the time series: name (unit as
//! suffix), kind and getter of every column of its `timeseries.csv`.
//!
//! Camber uses the automotive sign (negative: the top of the wheel leans toward the car); the
//! tire's ISO inclination γ is −camber on the left and +camber on the right.

use super::run::Row;
use crate::vehicle::columns::{Column, bit, flag, real};

/// Every column, in file order.
pub const COLUMNS: &[Column<Row>] = &[
    real("t_s", |r| r.outputs.t_s),
    real("steer_inside_deg", |r| r.outputs.steer_rad[0].to_degrees()),
    real("steer_outside_deg", |r| r.outputs.steer_rad[1].to_degrees()),
    real("curvature_per_m", |r| r.outputs.curvature_per_m),
    real("ay_mps2", |r| r.outputs.ay_mps2),
    real("alpha_left_deg", |r| r.outputs.alpha_rad[0].to_degrees()),
    real("alpha_right_deg", |r| r.outputs.alpha_rad[1].to_degrees()),
    real("fn_left_n", |r| r.outputs.normal_force_n[0]),
    real("fn_right_n", |r| r.outputs.normal_force_n[1]),
    real("fl_left_n", |r| r.outputs.lateral_force_n[0]),
    real("fl_right_n", |r| r.outputs.lateral_force_n[1]),
    real("strut_length_left_m", |r| r.outputs.strut_length_m[0]),
    real("strut_length_right_m", |r| r.outputs.strut_length_m[1]),
    real("strut_rate_left_mps", |r| r.outputs.strut_rate_mps[0]),
    real("strut_rate_right_mps", |r| r.outputs.strut_rate_mps[1]),
    real("spring_force_left_n", |r| r.outputs.spring_force_n[0]),
    real("spring_force_right_n", |r| r.outputs.spring_force_n[1]),
    real("damper_force_left_n", |r| r.outputs.damper_force_n[0]),
    real("damper_force_right_n", |r| r.outputs.damper_force_n[1]),
    real("vsa_force_left_n", |r| r.outputs.vsa_force_n[0]),
    real("vsa_force_right_n", |r| r.outputs.vsa_force_n[1]),
    real("stop_force_left_n", |r| r.outputs.stop_force_n[0]),
    real("stop_force_right_n", |r| r.outputs.stop_force_n[1]),
    real("roll_deg", |r| r.outputs.roll_rad.to_degrees()),
    real("roll_rate_deg_s", |r| {
        r.outputs.roll_rate_rad_s.to_degrees()
    }),
    real("camber_left_deg", |r| {
        -r.outputs.inclination_rad[0].to_degrees()
    }),
    real("camber_right_deg", |r| {
        r.outputs.inclination_rad[1].to_degrees()
    }),
    real("track_m", |r| r.outputs.track_m),
    real("cg_y_m", |r| r.outputs.cg_m[0]),
    real("cg_z_m", |r| r.outputs.cg_m[1]),
    real("vsa_stiffness_n_per_m", |r| r.outputs.vsa_stiffness_n_per_m),
    flag("lifted_left", |r| bit(r.lifted[0])),
    flag("lifted_right", |r| bit(r.lifted[1])),
    flag("least_squares", |r| bit(r.outputs.least_squares)),
    flag("saturated_left", |r| bit(r.saturated[0])),
    flag("saturated_right", |r| bit(r.saturated[1])),
];
