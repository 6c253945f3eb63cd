//! [`COLUMNS`], the one table of the time series: name (unit as suffix), kind and getter of
//! every column of `timeseries.csv`. The CSV writer and the charts read it; adding a column
//! is one entry here.
//!
//! Camber uses the automotive sign (negative: the top of the wheel leans toward the car); the
//! tire's ISO inclination γ is −camber on the left and +camber on the right.

use super::dynamic::DynOutputs;
use super::run::Row;

/// How a column's values are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A real number.
    Real,
    /// A 0/1 flag.
    Flag,
}

/// One time-series column.
#[derive(Clone, Copy)]
pub struct Column {
    /// Header name, unit as suffix.
    pub name: &'static str,
    /// Real or flag.
    pub kind: ColumnKind,
    /// The value of a row (a flag is 0 or 1).
    pub get: fn(&Row) -> f64,
}

impl std::fmt::Debug for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Column")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .finish()
    }
}

const fn real(name: &'static str, get: fn(&Row) -> f64) -> Column {
    Column {
        name,
        kind: ColumnKind::Real,
        get,
    }
}

const fn flag(name: &'static str, get: fn(&Row) -> f64) -> Column {
    Column {
        name,
        kind: ColumnKind::Flag,
        get,
    }
}

fn bit(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// Every column, in file order.
pub const COLUMNS: &[Column] = &[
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

/// The dynamic model's value of a row (NaN for a quasi-static row, which has none).
fn dynamic(r: &Row, get: fn(&DynOutputs) -> f64) -> f64 {
    r.dynamic.as_ref().map_or(f64::NAN, get)
}

macro_rules! dynamic_column {
    ($name:expr, $get:expr) => {
        real($name, |r| dynamic(r, $get))
    };
}

/// The dynamic model's extra columns (docs/model-dynamic.md), after [`COLUMNS`] in a dynamic run's
/// time series: chassis states, every wheel's forces, slip and lift, the rear suspension,
/// the ARB and the energy terms. Wheels FL, FR, RL, RR.
pub const DYNAMIC_COLUMNS: &[Column] = &[
    dynamic_column!("lateral_velocity_m_per_s", |d| d.lateral_velocity_m_per_s),
    dynamic_column!("yaw_rate_deg_s", |d| d.yaw_rate_rad_s.to_degrees()),
    dynamic_column!("sideslip_deg", |d| d.sideslip_rad.to_degrees()),
    dynamic_column!("heading_deg", |d| d.heading_rad.to_degrees()),
    dynamic_column!("path_y_m", |d| d.path_y_m),
    dynamic_column!("heave_m", |d| d.heave_m),
    dynamic_column!("heave_rate_m_per_s", |d| d.heave_rate_m_per_s),
    dynamic_column!("fn_front_left_n", |d| d.normal_force_n[0]),
    dynamic_column!("fn_front_right_n", |d| d.normal_force_n[1]),
    dynamic_column!("fn_rear_left_n", |d| d.normal_force_n[2]),
    dynamic_column!("fn_rear_right_n", |d| d.normal_force_n[3]),
    dynamic_column!("fn_virtual_front_left_n", |d| d.virtual_normal_force_n[0]),
    dynamic_column!("fn_virtual_front_right_n", |d| d.virtual_normal_force_n[1]),
    dynamic_column!("fn_virtual_rear_left_n", |d| d.virtual_normal_force_n[2]),
    dynamic_column!("fn_virtual_rear_right_n", |d| d.virtual_normal_force_n[3]),
    dynamic_column!("fl_front_left_n", |d| d.lateral_force_n[0]),
    dynamic_column!("fl_front_right_n", |d| d.lateral_force_n[1]),
    dynamic_column!("fl_rear_left_n", |d| d.lateral_force_n[2]),
    dynamic_column!("fl_rear_right_n", |d| d.lateral_force_n[3]),
    dynamic_column!("alpha_front_left_deg", |d| d.alpha_used_rad[0].to_degrees()),
    dynamic_column!("alpha_front_right_deg", |d| d.alpha_used_rad[1]
        .to_degrees()),
    dynamic_column!("alpha_rear_left_deg", |d| d.alpha_used_rad[2].to_degrees()),
    dynamic_column!("alpha_rear_right_deg", |d| d.alpha_used_rad[3].to_degrees()),
    dynamic_column!("alpha_kinematic_front_left_deg", |d| d.alpha_rad[0]
        .to_degrees()),
    dynamic_column!("alpha_kinematic_front_right_deg", |d| d.alpha_rad[1]
        .to_degrees()),
    dynamic_column!("alpha_kinematic_rear_left_deg", |d| d.alpha_rad[2]
        .to_degrees()),
    dynamic_column!("alpha_kinematic_rear_right_deg", |d| d.alpha_rad[3]
        .to_degrees()),
    dynamic_column!("lift_front_left_m", |d| d.lift_height_m[0]),
    dynamic_column!("lift_front_right_m", |d| d.lift_height_m[1]),
    dynamic_column!("lift_rear_left_m", |d| d.lift_height_m[2]),
    dynamic_column!("lift_rear_right_m", |d| d.lift_height_m[3]),
    dynamic_column!("tire_deflection_front_left_m", |d| d.deflection_m[0]),
    dynamic_column!("tire_deflection_front_right_m", |d| d.deflection_m[1]),
    dynamic_column!("tire_deflection_rear_left_m", |d| d.deflection_m[2]),
    dynamic_column!("tire_deflection_rear_right_m", |d| d.deflection_m[3]),
    dynamic_column!("rear_travel_left_m", |d| d.rear_travel_m[0]),
    dynamic_column!("rear_travel_right_m", |d| d.rear_travel_m[1]),
    dynamic_column!("rear_spring_force_left_n", |d| d.rear_spring_force_n[0]),
    dynamic_column!("rear_spring_force_right_n", |d| d.rear_spring_force_n[1]),
    dynamic_column!("arb_torque_nm", |d| d.arb_torque_n_m),
    dynamic_column!("ltr_front", |d| d.ltr[0]),
    dynamic_column!("ltr_rear", |d| d.ltr[1]),
    dynamic_column!("kinetic_energy_j", |d| d.kinetic_energy_j),
    dynamic_column!("potential_energy_j", |d| d.potential_energy_j),
    dynamic_column!("dissipation_w", |d| d.dissipation_w),
    dynamic_column!("tire_power_w", |d| d.tire_power_w),
];

/// The columns of a run's rows: [`COLUMNS`], and [`DYNAMIC_COLUMNS`] after them when the
/// rows are the dynamic model's (a quasi-static time series is unchanged).
pub fn columns_for(rows: &[Row]) -> impl Iterator<Item = &'static Column> {
    let dynamic = rows.first().is_some_and(|r| r.dynamic.is_some());
    COLUMNS
        .iter()
        .chain(DYNAMIC_COLUMNS.iter().filter(move |_| dynamic))
}

/// The column of a name.
pub fn column(name: &str) -> Option<&'static Column> {
    COLUMNS
        .iter()
        .chain(DYNAMIC_COLUMNS.iter())
        .find(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique() {
        let mut names: Vec<_> = COLUMNS
            .iter()
            .chain(DYNAMIC_COLUMNS.iter())
            .map(|c| c.name)
            .collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), COLUMNS.len() + DYNAMIC_COLUMNS.len());
        assert_eq!(column("t_s").unwrap().kind, ColumnKind::Real);
        assert_eq!(column("lifted_left").unwrap().kind, ColumnKind::Flag);
    }
}
