//! Writing one run: `timeseries.csv`, `metrics.json` and SVG charts.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::svg::{COLORS, Chart, Series};
use crate::error::Result;
use crate::study::store::RunFiles;
use crate::vehicle::columns::{self, Column, ColumnKind};
use crate::vehicle::sim::Row;
use crate::vehicle::{RunOutcome, VehicleModel};

/// The time series as CSV text: the columns of the run's model ([`columns::columns_for`]).
pub fn timeseries_csv(rows: &[Row]) -> String {
    let columns: Vec<&Column> = columns::columns_for(rows).collect();
    let mut out = columns.iter().map(|c| c.name).collect::<Vec<_>>().join(",");
    out.push('\n');
    for row in rows {
        for (i, c) in columns.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let v = (c.get)(row);
            match c.kind {
                ColumnKind::Flag => {
                    let _ = write!(out, "{}", v as u8);
                }
                ColumnKind::Real => {
                    let _ = write!(out, "{v}");
                }
            }
        }
        out.push('\n');
    }
    out
}

/// The metrics document of one run.
pub fn metrics_json(
    model: &VehicleModel,
    outcome: &RunOutcome,
    overrides: &[String],
) -> serde_json::Value {
    json!({
        "schema_version": 1,
        "tool_version": env!("CARGO_PKG_VERSION"),
        "overrides": overrides,
        "vehicle": model.name,
        "status": outcome.status.name(),
        "reason": outcome.status.reason(),
        "metrics": outcome.metrics,
    })
}

pub use crate::fsio::{create_dir, write_text as write_file};

/// Column of the time series, as (t, value) points.
fn column(rows: &[Row], name: &str) -> Vec<(f64, f64)> {
    let c = columns::column(name).expect("chart columns are in the column tables");
    rows.iter().map(|r| (r.outputs.t_s, (c.get)(r))).collect()
}

/// The charts of one run: (file name, chart).
fn run_charts(rows: &[Row], title: &str) -> Vec<(&'static str, Chart)> {
    let pair = |left: &str, right: &str| {
        vec![
            Series::line("left (inside)", column(rows, left), COLORS[0]),
            Series::line("right (outside)", column(rows, right), COLORS[1]),
        ]
    };
    let chart = |name: &str, y_label: &str, series: Vec<Series>| Chart {
        title: format!("{name}: {title}"),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        series,
        ..Chart::default()
    };
    vec![
        (
            "normal_force.svg",
            Chart {
                horizontal_markers: vec![(0.0, "lift".into())],
                ..chart("Normal force", "F_N [N]", pair("fn_left_n", "fn_right_n"))
            },
        ),
        (
            "lateral_force.svg",
            chart("Lateral force", "F_L [N]", pair("fl_left_n", "fl_right_n")),
        ),
        (
            "slip_angle.svg",
            chart(
                "Slip angle",
                "α [deg]",
                pair("alpha_left_deg", "alpha_right_deg"),
            ),
        ),
        (
            "strut_length.svg",
            chart(
                "Strut length",
                "ℓ [m]",
                pair("strut_length_left_m", "strut_length_right_m"),
            ),
        ),
        (
            "steer.svg",
            chart(
                "Steer angle",
                "δ [deg]",
                vec![
                    Series::line("inside (left)", column(rows, "steer_inside_deg"), COLORS[0]),
                    Series::line(
                        "outside (right)",
                        column(rows, "steer_outside_deg"),
                        COLORS[1],
                    ),
                ],
            ),
        ),
        (
            "roll.svg",
            chart(
                "Roll and lateral acceleration",
                "roll [deg], a_y/g [-]",
                vec![
                    Series::line("roll [deg]", column(rows, "roll_deg"), COLORS[2]),
                    Series::line(
                        "a_y / g",
                        column(rows, "ay_mps2")
                            .into_iter()
                            .map(|(t, a)| (t, a / crate::vehicle::GRAVITY))
                            .collect(),
                        COLORS[3],
                    ),
                ],
            ),
        ),
    ]
}

/// Write everything `simulate` writes for one run into `dir`.
pub fn write_run(
    dir: &Path,
    model: &VehicleModel,
    outcome: &RunOutcome,
    rows: &[Row],
) -> Result<()> {
    write_run_with(dir, model, outcome, rows, &[])
}

/// [`write_run`], recording the `--set` overrides the vehicle document was run with in
/// `metrics.json`.
pub fn write_run_with(
    dir: &Path,
    model: &VehicleModel,
    outcome: &RunOutcome,
    rows: &[Row],
    overrides: &[String],
) -> Result<()> {
    create_dir(dir)?;
    write_file(&dir.join(RunFiles::MARKER), "")?;
    write_file(&dir.join(RunFiles::TIMESERIES), &timeseries_csv(rows))?;
    let metrics = serde_json::to_string_pretty(&metrics_json(model, outcome, overrides))
        .expect("metrics serialise");
    write_file(&dir.join(RunFiles::METRICS), &(metrics + "\n"))?;
    let title = if model.name.is_empty() {
        "run"
    } else {
        &model.name
    };
    for (file, chart) in run_charts(rows, short(title)) {
        write_file(&dir.join(file), &chart.to_svg())?;
    }
    Ok(())
}

/// A title short enough for a chart heading.
fn short(title: &str) -> &str {
    match title.char_indices().nth(48) {
        Some((i, _)) => &title[..i],
        None => title,
    }
}
