//! Writing one run: `timeseries.csv`, `metrics.json` and SVG charts.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::svg::{COLORS, Chart, Series};
use crate::error::{Error, Result};
use crate::vehicle::sim::{Recorder, Row};
use crate::vehicle::{RunOutcome, VehicleModel};

/// Time-series columns, units in their names. Camber uses the automotive sign (negative:
/// the top of the wheel leans toward the car); the tire's ISO inclination γ is −camber on the
/// left and +camber on the right.
pub const COLUMNS: [&str; 36] = [
    "t_s",
    "steer_inside_deg",
    "steer_outside_deg",
    "curvature_per_m",
    "ay_mps2",
    "alpha_left_deg",
    "alpha_right_deg",
    "fn_left_n",
    "fn_right_n",
    "fl_left_n",
    "fl_right_n",
    "strut_length_left_m",
    "strut_length_right_m",
    "strut_rate_left_mps",
    "strut_rate_right_mps",
    "spring_force_left_n",
    "spring_force_right_n",
    "damper_force_left_n",
    "damper_force_right_n",
    "vsa_force_left_n",
    "vsa_force_right_n",
    "stop_force_left_n",
    "stop_force_right_n",
    "roll_deg",
    "roll_rate_deg_s",
    "camber_left_deg",
    "camber_right_deg",
    "track_m",
    "cg_y_m",
    "cg_z_m",
    "vsa_stiffness_n_per_m",
    "lifted_left",
    "lifted_right",
    "least_squares",
    "saturated_left",
    "saturated_right",
];

/// One row's values in [`COLUMNS`] order.
pub fn row_values(row: &Row) -> [f64; 36] {
    let o = &row.outputs;
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    [
        o.t_s,
        o.steer_rad[0].to_degrees(),
        o.steer_rad[1].to_degrees(),
        o.curvature_per_m,
        o.ay_mps2,
        o.alpha_rad[0].to_degrees(),
        o.alpha_rad[1].to_degrees(),
        o.normal_force_n[0],
        o.normal_force_n[1],
        o.lateral_force_n[0],
        o.lateral_force_n[1],
        o.strut_length_m[0],
        o.strut_length_m[1],
        o.strut_rate_mps[0],
        o.strut_rate_mps[1],
        o.spring_force_n[0],
        o.spring_force_n[1],
        o.damper_force_n[0],
        o.damper_force_n[1],
        o.vsa_force_n[0],
        o.vsa_force_n[1],
        o.stop_force_n[0],
        o.stop_force_n[1],
        o.roll_rad.to_degrees(),
        o.roll_rate_rad_s.to_degrees(),
        -o.inclination_rad[0].to_degrees(),
        o.inclination_rad[1].to_degrees(),
        o.track_m,
        o.cg_m[0],
        o.cg_m[1],
        o.vsa_stiffness_n_per_m,
        flag(row.lifted[0]),
        flag(row.lifted[1]),
        flag(o.least_squares),
        flag(row.saturated[0]),
        flag(row.saturated[1]),
    ]
}

/// The time series as CSV text.
pub fn timeseries_csv(rows: &[Row]) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for row in rows {
        let values = row_values(row);
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            if i >= 31 {
                let _ = write!(out, "{}", *v as u8);
            } else {
                let _ = write!(out, "{v}");
            }
        }
        out.push('\n');
    }
    out
}

/// The metrics document of one run.
pub fn metrics_json(model: &VehicleModel, outcome: &RunOutcome) -> serde_json::Value {
    json!({
        "schema_version": 1,
        "tool_version": env!("CARGO_PKG_VERSION"),
        "vehicle": model.name,
        "status": outcome.status.name(),
        "reason": outcome.status.reason(),
        "metrics": outcome.metrics,
    })
}

/// Write a file, naming it on failure.
pub fn write_file(path: &Path, contents: &str) -> Result<()> {
    std::fs::write(path, contents).map_err(|e| Error::io(path, e))
}

/// Create a folder (and parents), naming it on failure.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Column of the time series, as (t, value) points.
fn column(rows: &[Row], index: usize) -> Vec<(f64, f64)> {
    rows.iter()
        .map(|r| {
            let v = row_values(r);
            (v[0], v[index])
        })
        .collect()
}

fn column_index(name: &str) -> usize {
    COLUMNS
        .iter()
        .position(|c| *c == name)
        .expect("chart columns are in COLUMNS")
}

/// The charts of one run: (file name, chart).
fn run_charts(rows: &[Row], title: &str) -> Vec<(&'static str, Chart)> {
    let pair = |left: &str, right: &str| {
        vec![
            Series::line("left (inside)", column(rows, column_index(left)), COLORS[0]),
            Series::line(
                "right (outside)",
                column(rows, column_index(right)),
                COLORS[1],
            ),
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
                    Series::line("inside (left)", column(rows, 1), COLORS[0]),
                    Series::line("outside (right)", column(rows, 2), COLORS[1]),
                ],
            ),
        ),
        (
            "roll.svg",
            chart(
                "Roll and lateral acceleration",
                "roll [deg], a_y/g [-]",
                vec![
                    Series::line(
                        "roll [deg]",
                        column(rows, column_index("roll_deg")),
                        COLORS[2],
                    ),
                    Series::line(
                        "a_y / g",
                        column(rows, column_index("ay_mps2"))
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
    recorder: &Recorder,
) -> Result<()> {
    create_dir(dir)?;
    write_file(&dir.join("timeseries.csv"), &timeseries_csv(&recorder.rows))?;
    let metrics =
        serde_json::to_string_pretty(&metrics_json(model, outcome)).expect("metrics serialise");
    write_file(&dir.join("metrics.json"), &(metrics + "\n"))?;
    let title = if model.name.is_empty() {
        "run"
    } else {
        &model.name
    };
    for (file, chart) in run_charts(&recorder.rows, short(title)) {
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

/// The `simulate` command: load a vehicle, apply `--set` patches, run, write the outputs.
/// Returns the one-line summary to print.
pub fn simulate_command(vehicle: &Path, out: Option<&Path>, sets: &[String]) -> Result<String> {
    let mut document = crate::json::read_value(vehicle)?;
    for assignment in sets {
        let (pointer, value) = crate::json::parse_assignment(assignment)
            .map_err(|m| Error::input("<command line>", format!("--set {assignment}"), m))?;
        crate::json::set_pointer(&mut document, &pointer, value)
            .map_err(|m| Error::input("<command line>", format!("--set {assignment}"), m))?;
    }
    let file = vehicle.display().to_string();
    let base = vehicle.parent().unwrap_or(Path::new("."));
    let model = VehicleModel::from_document(&document, &file, base)?;
    let dir = match out {
        Some(dir) => dir.to_path_buf(),
        None => {
            let stem = vehicle
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "vehicle".into());
            Path::new("results").join(stem)
        }
    };
    let mut recorder = Recorder::default();
    let outcome = crate::vehicle::simulate(&model, &mut recorder);
    write_run(&dir, &model, &outcome, &recorder)?;
    Ok(summary_line(&outcome, &dir))
}

/// One line saying how a run went and where its outputs are.
pub fn summary_line(outcome: &RunOutcome, dir: &Path) -> String {
    let m = &outcome.metrics;
    let lift = match (m.lift_time_s, m.lift_tire) {
        (Some(t), Some(tire)) => format!("{tire} tire lifts at {t:.3} s"),
        _ => "no wheel lift".to_string(),
    };
    let status = match outcome.status.reason() {
        Some(reason) => format!("{} ({reason})", outcome.status.name()),
        None => outcome.status.name().to_string(),
    };
    format!(
        "{status}: wheel-lift margin {:.4}, {lift}, max roll {:.2}°, ride frequency {:.3} Hz; outputs in {}",
        m.wheel_lift_margin,
        m.max_roll_deg,
        m.ride_frequency_hz,
        dir.display()
    )
}
