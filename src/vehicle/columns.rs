//! A time-series column of a model's rows ([`Column`]): name (unit as suffix), kind and
//! getter. Each model has its one table of them (`quasi_static::COLUMNS`,
//! `dynamic::COLUMNS`), which the CSV writer and the charts read; adding a column is one
//! entry there.

/// How a column's values are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A real number.
    Real,
    /// A 0/1 flag.
    Flag,
}

/// One time-series column of rows `R`.
pub struct Column<R> {
    /// Header name, unit as suffix.
    pub name: &'static str,
    /// Real or flag.
    pub kind: ColumnKind,
    /// The value of a row (a flag is 0 or 1).
    pub get: fn(&R) -> f64,
}

impl<R> Clone for Column<R> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<R> Copy for Column<R> {}

impl<R> std::fmt::Debug for Column<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Column")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .finish()
    }
}

/// A real-valued column.
pub const fn real<R>(name: &'static str, get: fn(&R) -> f64) -> Column<R> {
    Column {
        name,
        kind: ColumnKind::Real,
        get,
    }
}

/// A 0/1 column.
pub const fn flag<R>(name: &'static str, get: fn(&R) -> f64) -> Column<R> {
    Column {
        name,
        kind: ColumnKind::Flag,
        get,
    }
}

/// A flag's value.
pub fn bit(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// The column of `table` named `name`.
pub fn find<R>(table: &'static [Column<R>], name: &str) -> Option<&'static Column<R>> {
    table.iter().find(|c| c.name == name)
}

/// A model's table of columns: the front axle's in the quasi-static model's terms, the same
/// names in the same order for every model (`vehicle::run::COMMON_COLUMNS` of them), then
/// the model's own. The row type's `outputs` name the front-axle quantities alike; the model
/// gives the field of the slip angles its tire law used (`alpha`), whether a tire is off the
/// ground (`lifted`, a `fn(&Row, side) -> bool`) and whether the slip solve fell back to
/// least squares (`least_squares`, a `fn(&Row) -> bool`).
macro_rules! time_series_table {
    (
        alpha: $alpha:ident,
        lifted: $lifted:path,
        least_squares: $least_squares:path,
        own: [$($own:expr),* $(,)?] $(,)?
    ) => {
        &[
            $crate::vehicle::columns::real("t_s", |r| r.outputs.t_s),
            $crate::vehicle::columns::real("steer_inside_deg", |r| {
                r.outputs.steer_rad[0].to_degrees()
            }),
            $crate::vehicle::columns::real("steer_outside_deg", |r| {
                r.outputs.steer_rad[1].to_degrees()
            }),
            $crate::vehicle::columns::real("curvature_per_m", |r| r.outputs.curvature_per_m),
            $crate::vehicle::columns::real("ay_mps2", |r| r.outputs.ay_mps2),
            $crate::vehicle::columns::real("alpha_left_deg", |r| {
                r.outputs.$alpha[0].to_degrees()
            }),
            $crate::vehicle::columns::real("alpha_right_deg", |r| {
                r.outputs.$alpha[1].to_degrees()
            }),
            $crate::vehicle::columns::real("fn_left_n", |r| r.outputs.normal_force_n[0]),
            $crate::vehicle::columns::real("fn_right_n", |r| r.outputs.normal_force_n[1]),
            $crate::vehicle::columns::real("fl_left_n", |r| r.outputs.lateral_force_n[0]),
            $crate::vehicle::columns::real("fl_right_n", |r| r.outputs.lateral_force_n[1]),
            $crate::vehicle::columns::real("strut_length_left_m", |r| {
                r.outputs.strut_length_m[0]
            }),
            $crate::vehicle::columns::real("strut_length_right_m", |r| {
                r.outputs.strut_length_m[1]
            }),
            $crate::vehicle::columns::real("strut_rate_left_mps", |r| {
                r.outputs.strut_rate_mps[0]
            }),
            $crate::vehicle::columns::real("strut_rate_right_mps", |r| {
                r.outputs.strut_rate_mps[1]
            }),
            $crate::vehicle::columns::real("spring_force_left_n", |r| {
                r.outputs.spring_force_n[0]
            }),
            $crate::vehicle::columns::real("spring_force_right_n", |r| {
                r.outputs.spring_force_n[1]
            }),
            $crate::vehicle::columns::real("damper_force_left_n", |r| {
                r.outputs.damper_force_n[0]
            }),
            $crate::vehicle::columns::real("damper_force_right_n", |r| {
                r.outputs.damper_force_n[1]
            }),
            $crate::vehicle::columns::real("vsa_force_left_n", |r| r.outputs.vsa_force_n[0]),
            $crate::vehicle::columns::real("vsa_force_right_n", |r| r.outputs.vsa_force_n[1]),
            $crate::vehicle::columns::real("stop_force_left_n", |r| r.outputs.stop_force_n[0]),
            $crate::vehicle::columns::real("stop_force_right_n", |r| r.outputs.stop_force_n[1]),
            $crate::vehicle::columns::real("roll_deg", |r| r.outputs.roll_rad.to_degrees()),
            $crate::vehicle::columns::real("roll_rate_deg_s", |r| {
                r.outputs.roll_rate_rad_s.to_degrees()
            }),
            $crate::vehicle::columns::real("camber_left_deg", |r| {
                -r.outputs.inclination_rad[0].to_degrees()
            }),
            $crate::vehicle::columns::real("camber_right_deg", |r| {
                r.outputs.inclination_rad[1].to_degrees()
            }),
            $crate::vehicle::columns::real("track_m", |r| r.outputs.track_m),
            $crate::vehicle::columns::real("cg_y_m", |r| r.outputs.cg_m[0]),
            $crate::vehicle::columns::real("cg_z_m", |r| r.outputs.cg_m[1]),
            $crate::vehicle::columns::real("vsa_stiffness_n_per_m", |r| {
                r.outputs.vsa_stiffness_n_per_m
            }),
            $crate::vehicle::columns::flag("lifted_left", |r| {
                $crate::vehicle::columns::bit($lifted(r, 0))
            }),
            $crate::vehicle::columns::flag("lifted_right", |r| {
                $crate::vehicle::columns::bit($lifted(r, 1))
            }),
            $crate::vehicle::columns::flag("least_squares", |r| {
                $crate::vehicle::columns::bit($least_squares(r))
            }),
            $crate::vehicle::columns::flag("saturated_left", |r| {
                $crate::vehicle::columns::bit(r.saturated[0])
            }),
            $crate::vehicle::columns::flag("saturated_right", |r| {
                $crate::vehicle::columns::bit(r.saturated[1])
            }),
            $($own),*
        ]
    };
}

pub(crate) use time_series_table;
