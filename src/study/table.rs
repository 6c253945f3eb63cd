//! The columns every CSV table of a study shares: one line with RFC 4180 quoting, and the
//! names of the variable and metric columns (with units, or plain for `eval
//! --plain-headers`), so that `evaluations.csv`, `pareto.csv`, the searches' tables and
//! `eval` name a column alike.

use super::objective::Objective;
use super::validate::Study;

/// A column name: `name [unit]` ([`crate::units::with_unit`]), or the plain name when
/// `units` is false (`eval --plain-headers`).
fn with_unit(name: &str, unit: &str, units: bool) -> String {
    if units {
        crate::units::with_unit(name, unit)
    } else {
        name.to_string()
    }
}

/// The variables' column names, in variable order.
pub fn variable_headers(study: &Study, units: bool) -> Vec<String> {
    study
        .variables()
        .iter()
        .map(|v| with_unit(&v.name, &v.unit, units))
        .collect()
}

/// The column names of `metrics`, with the objective's units.
pub fn metric_headers(metrics: &[String], objective: &dyn Objective, units: bool) -> Vec<String> {
    metrics
        .iter()
        .map(|m| with_unit(m, objective.metric_unit(m), units))
        .collect()
}

/// One CSV line (RFC 4180 quoting where needed).
pub fn csv_line(fields: &[String]) -> String {
    let mut line = fields
        .iter()
        .map(|f| {
            if f.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(",");
    line.push('\n');
    line
}
