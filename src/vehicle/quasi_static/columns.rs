//! [`COLUMNS`], the quasi-static model's one table of the time series: name (unit as
//! suffix), kind and getter of every column of its `timeseries.csv` (the front-axle columns
//! every model shares, `vehicle::columns::time_series_table`).
//!
//! Camber uses the automotive sign (negative: the top of the wheel leans toward the car); the
//! tire's ISO inclination γ is −camber on the left and +camber on the right.

use super::run::Row;
use crate::vehicle::columns::{Column, time_series_table};

/// A tire whose normal force is below zero (the bilateral contact pulls).
fn lifted(r: &Row, side: usize) -> bool {
    r.outputs.normal_force_n[side] < 0.0
}

/// The slip solve fell back to least squares.
fn least_squares(r: &Row) -> bool {
    r.outputs.least_squares
}

/// Every column, in file order.
pub const COLUMNS: &[Column<Row>] = time_series_table!(
    alpha: alpha_rad,
    lifted: lifted,
    least_squares: least_squares,
    own: [],
);
