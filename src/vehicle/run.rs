//! What both vehicle models share around their time stepping: how a run ends
//! ([`RunStatus`], from one [`Failure`] type), its rows ([`Row`], each model's own) and who
//! sees them ([`Observer`]), its result ([`RunOutcome`]), the common metrics' start and close,
//! the lift-time interpolation and the paper's ride frequency; and [`simulate`], the one
//! place that picks the model.
//!
//! A model (`quasi_static`, `dynamic`) owns its state, its evaluation, its integrator, its
//! row and its column table, and calls these pieces; a third model adds one arm to
//! [`simulate`] and one [`Row`] variant (with its arm in each of `Row`'s methods).

use serde::Serialize;

use super::columns::{Column, ColumnKind};
use super::metrics::Metrics;
use super::model::VehicleModel;
use super::spec::RideFrequencyMass;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// The manoeuvre was completed.
    Ok,
    /// The linkage could not reach a pose (no closure, a toggle).
    TravelLimit {
        /// Time of the failed step \[s\].
        t_s: f64,
        /// Step index and reason.
        reason: String,
    },
    /// Dynamic model: a strut reached the end of its stroke (past its bump or rebound stop).
    StrokeLimit {
        /// Time of the failed step \[s\].
        t_s: f64,
        /// Step index and reason.
        reason: String,
    },
    /// Dynamic model: the chassis rolled beyond any suspension's travel.
    Rollover {
        /// Time of the failed step \[s\].
        t_s: f64,
        /// Step index and reason.
        reason: String,
    },
    /// A value became non-finite (e.g. an explicit integrator on a stiff design).
    NonFinite {
        /// Time of the failed step \[s\].
        t_s: f64,
        /// Step index and reason.
        reason: String,
    },
}

impl RunStatus {
    /// The status as a short word (`ok`, `travel_limit`, `stroke_limit`, `rollover`,
    /// `non_finite`).
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::TravelLimit { .. } => "travel_limit",
            RunStatus::StrokeLimit { .. } => "stroke_limit",
            RunStatus::Rollover { .. } => "rollover",
            RunStatus::NonFinite { .. } => "non_finite",
        }
    }

    /// The reason, for failures.
    pub fn reason(&self) -> Option<&str> {
        match self {
            RunStatus::Ok => None,
            RunStatus::TravelLimit { reason, .. }
            | RunStatus::StrokeLimit { reason, .. }
            | RunStatus::Rollover { reason, .. }
            | RunStatus::NonFinite { reason, .. } => Some(reason),
        }
    }
}

/// Reason prefix of a run that ended at a stroke limit.
pub const STROKE_LIMIT: &str = "stroke limit";

/// Reason prefix of a run that ended rolling over.
pub const ROLLOVER: &str = "rollover";

/// Why an evaluation or a step of either model could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The linkage cannot reach this pose.
    TravelLimit(String),
    /// A value became non-finite.
    NonFinite(&'static str),
    /// Dynamic model: a strut or a rear wheel past its stroke.
    StrokeLimit(String),
    /// Dynamic model: the chassis rolled past any suspension's travel.
    Rollover(String),
}

impl Failure {
    /// The status of a run that failed this way at time `t_s` in step `step`.
    pub fn status(self, t_s: f64, step: u64) -> RunStatus {
        let at = format!("step {step} (t = {t_s:.4} s)");
        match self {
            Failure::TravelLimit(r) => RunStatus::TravelLimit {
                t_s,
                reason: format!("{at}: {r}"),
            },
            Failure::NonFinite(what) => RunStatus::NonFinite {
                t_s,
                reason: format!("{at}: non-finite {what}"),
            },
            Failure::StrokeLimit(r) => RunStatus::StrokeLimit {
                t_s,
                reason: format!("{STROKE_LIMIT}: {at}: {r}"),
            },
            Failure::Rollover(r) => RunStatus::Rollover {
                t_s,
                reason: format!("{ROLLOVER}: {at}: {r}"),
            },
        }
    }
}

/// One recorded row of a run: the row of the model that ran it. Its cells are its model's
/// column table's (`quasi_static::COLUMNS`, `dynamic::COLUMNS`), whose first
/// [`COMMON_COLUMNS`] columns are the same quantities in the same order (the front axle's,
/// in the quasi-static model's terms), so a chart of those reads every run alike.
// Rows go to observers by reference, one per step: boxing the larger variant would cost an
// allocation a step to save the recorders some bytes.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
pub enum Row {
    /// A row of the quasi-static model.
    QuasiStatic(super::quasi_static::Row),
    /// A row of the dynamic model.
    Dynamic(super::dynamic::Row),
}

/// How many leading columns every model's table shares, name for name.
pub const COMMON_COLUMNS: usize = 36;

impl Row {
    /// Time \[s\].
    #[inline]
    pub fn t_s(&self) -> f64 {
        match self {
            Row::QuasiStatic(r) => r.outputs.t_s,
            Row::Dynamic(r) => r.outputs.t_s,
        }
    }

    /// The names of this row's columns, in file order.
    pub fn column_names(&self) -> Vec<&'static str> {
        match self {
            Row::QuasiStatic(_) => names(super::quasi_static::COLUMNS),
            Row::Dynamic(_) => names(super::dynamic::COLUMNS),
        }
    }

    /// How many columns this row has.
    #[inline]
    pub fn len(&self) -> usize {
        match self {
            Row::QuasiStatic(_) => super::quasi_static::COLUMNS.len(),
            Row::Dynamic(_) => super::dynamic::COLUMNS.len(),
        }
    }

    /// Whether the row has no columns (never: every model has its table).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Column `i`'s kind and value (`i` < [`Row::len`]).
    #[inline]
    pub fn cell(&self, i: usize) -> (ColumnKind, f64) {
        fn of<R>(table: &[Column<R>], i: usize, row: &R) -> (ColumnKind, f64) {
            let c = &table[i];
            (c.kind, (c.get)(row))
        }
        match self {
            Row::QuasiStatic(r) => of(super::quasi_static::COLUMNS, i, r),
            Row::Dynamic(r) => of(super::dynamic::COLUMNS, i, r),
        }
    }

    /// Every cell's kind and value, in file order (one dispatch for the row).
    #[inline]
    pub fn for_each_cell(&self, mut f: impl FnMut(ColumnKind, f64)) {
        fn each<R>(table: &[Column<R>], row: &R, f: &mut impl FnMut(ColumnKind, f64)) {
            for c in table {
                f(c.kind, (c.get)(row));
            }
        }
        match self {
            Row::QuasiStatic(r) => each(super::quasi_static::COLUMNS, r, &mut f),
            Row::Dynamic(r) => each(super::dynamic::COLUMNS, r, &mut f),
        }
    }

    /// The dynamic model's row, if this is one (its four wheels, path and heading).
    #[inline]
    pub fn dynamic(&self) -> Option<&super::dynamic::Row> {
        match self {
            Row::Dynamic(r) => Some(r),
            Row::QuasiStatic(_) => None,
        }
    }

    /// The quasi-static model's row, if this is one.
    #[inline]
    pub fn quasi_static(&self) -> Option<&super::quasi_static::Row> {
        match self {
            Row::QuasiStatic(r) => Some(r),
            Row::Dynamic(_) => None,
        }
    }
}

fn names<R>(table: &[Column<R>]) -> Vec<&'static str> {
    table.iter().map(|c| c.name).collect()
}

/// The names of the columns every model's table begins with.
pub fn common_column_names() -> Vec<&'static str> {
    names(&super::quasi_static::COLUMNS[..COMMON_COLUMNS])
}

/// The index of the shared column `name` in every model's table.
pub fn common_column(name: &str) -> Option<usize> {
    super::quasi_static::COLUMNS[..COMMON_COLUMNS]
        .iter()
        .position(|c| c.name == name)
}

/// Receives every recorded row of a run.
pub trait Observer {
    /// Called once per time step, in time order.
    fn on_row(&mut self, _row: &Row) {}

    /// Whether this observer looks at rows at all (false: the run skips building them).
    fn wants_rows(&self) -> bool {
        true
    }
}

/// An observer that keeps nothing (studies).
pub struct Discard;
impl Observer for Discard {
    fn wants_rows(&self) -> bool {
        false
    }
}

/// An observer that keeps every row (a named case of a `simulate` study; `pushrod simulate`
/// streams its rows to disk instead, `report::run::RunWriter`).
#[derive(Default)]
pub struct Recorder {
    /// The rows.
    pub rows: Vec<Row>,
}

impl Observer for Recorder {
    fn on_row(&mut self, row: &Row) {
        self.rows.push(*row);
    }
}

/// The result of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunOutcome {
    /// How it ended.
    pub status: RunStatus,
    /// Metrics over the steps taken.
    pub metrics: Metrics,
}

/// Run the manoeuvre with the vehicle's model. Never panics: failures end the run with a
/// status, keeping the metrics of the steps taken.
pub fn simulate(model: &VehicleModel, observer: &mut impl Observer) -> RunOutcome {
    match &model.dynamic {
        Some(dynamic) => super::dynamic::simulate(model, dynamic, observer),
        None => super::quasi_static::simulate(model, observer),
    }
}

impl Metrics {
    /// The metrics before a run's first row: the minima at +∞, everything else zero or
    /// absent.
    pub(crate) fn open() -> Self {
        Metrics {
            wheel_lift_margin: f64::INFINITY,
            min_normal_force_n: f64::INFINITY,
            ..Metrics::default()
        }
    }

    /// Close the metrics: a run that failed before its first row has no normal-force
    /// metrics, which study outputs show as null (NaN), never as a made-up value.
    pub(crate) fn close(mut self) -> Self {
        if self.wheel_lift_margin == f64::INFINITY {
            self.wheel_lift_margin = f64::NAN;
            self.min_normal_force_n = f64::NAN;
            self.min_margin_time_s = f64::NAN;
        }
        self
    }
}

/// Where a normal force crossed zero between two rows, (t0, f0) on the ground and (t1, f1)
/// lifted: the chord's zero, clamped to the interval (t1 when the force did not fall).
#[inline]
pub(crate) fn lift_crossing(t0: f64, f0: f64, t1: f64, f1: f64) -> f64 {
    let w = if f0 > f1 {
        (f0 / (f0 - f1)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    t0 + w * (t1 - t0)
}

/// The paper's ride natural frequency, eqs. (3)–(4) \[Hz\]: the wheel rate `wheel_rate` [N/m]
/// in series with the tire's vertical stiffness, carrying the axle mass (or half of it, as
/// the file's `ride_frequency_mass` reads it).
pub(crate) fn ride_frequency_hz(model: &VehicleModel, wheel_rate: f64) -> f64 {
    let kp = model.tire_vertical_stiffness_n_per_m;
    let k_eq = kp * wheel_rate / (kp + wheel_rate);
    let mass = match model.ride_frequency_mass {
        RideFrequencyMass::Paper => model.axle_mass_kg,
        RideFrequencyMass::PerCorner => 0.5 * model.axle_mass_kg,
    };
    (k_eq / mass).sqrt() / std::f64::consts::TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lift_crossing_is_the_chords_zero_within_the_interval() {
        assert_eq!(lift_crossing(1.0, 30.0, 2.0, -10.0), 1.75);
        // A force that did not fall (it was already below zero, or rose): the later row.
        assert_eq!(lift_crossing(1.0, -5.0, 2.0, -1.0), 2.0);
        // A chord whose zero lies before the interval: its start.
        assert_eq!(lift_crossing(1.0, -1.0, 2.0, -5.0), 1.0);
    }

    /// Every model's table begins with the same columns, name for name and kind for kind.
    #[test]
    fn the_models_share_their_leading_columns() {
        let (qs, dynamic) = (
            super::super::quasi_static::COLUMNS,
            super::super::dynamic::COLUMNS,
        );
        assert_eq!(qs.len(), COMMON_COLUMNS);
        for (a, b) in qs.iter().zip(&dynamic[..COMMON_COLUMNS]) {
            assert_eq!((a.name, a.kind), (b.name, b.kind));
        }
        let mut all: Vec<_> = names(dynamic);
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), dynamic.len(), "dynamic column names are unique");
        assert_eq!(common_column("fn_left_n"), Some(7));
    }

    #[test]
    fn failures_name_their_step_and_time() {
        let s = Failure::StrokeLimit("front left".into()).status(0.25, 250);
        assert_eq!(s.name(), "stroke_limit");
        assert_eq!(
            s.reason(),
            Some("stroke limit: step 250 (t = 0.2500 s): front left")
        );
        let s = Failure::NonFinite("state").status(0.0, 0);
        assert_eq!(s.reason(), Some("step 0 (t = 0.0000 s): non-finite state"));
    }
}
