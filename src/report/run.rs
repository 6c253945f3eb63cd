//! Writing one run: `timeseries.csv`, `metrics.json` and SVG charts; for a driven track
//! also `track.csv`, the top view `track.svg` and steer and a_y against distance.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::svg::{COLORS, Chart, Marker, Series};
use crate::error::Result;
use crate::study::store::RunFiles;
use crate::vehicle::columns::{self, Column, ColumnKind};
use crate::vehicle::dynamic::DynOutputs;
use crate::vehicle::manoeuvre::TrackManoeuvre;
use crate::vehicle::sim::Row;
use crate::vehicle::track::Pose;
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
                ColumnKind::Real => crate::format::push_number(&mut out, v),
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
    if let Some(tm) = model.manoeuvre.track() {
        write_file(&dir.join(RunFiles::TRACK), &track_csv(tm, rows))?;
        let struck = outcome
            .metrics
            .track
            .as_ref()
            .map_or(&[][..], |t| &t.struck_cones[..]);
        write_file(
            &dir.join(RunFiles::TRACK_SVG),
            &track_chart(tm, rows, struck, short(title)).to_svg(),
        )?;
        for (file, chart) in track_charts(tm, rows, short(title)) {
            write_file(&dir.join(file), &chart.to_svg())?;
        }
    }
    Ok(())
}

/// The dynamic rows of a run, with the path position of P.
fn dynamic_rows(rows: &[Row]) -> impl Iterator<Item = &DynOutputs> {
    rows.iter().filter_map(|r| r.dynamic.as_ref())
}

/// `track.csv`: per step, t, P's position and the reference, heading, the steer angles and
/// a_y.
pub fn track_csv(tm: &TrackManoeuvre, rows: &[Row]) -> String {
    let mut out = String::from(
        "t_s,x_m,y_m,y_ref_m,deviation_m,heading_deg,steer_inside_deg,steer_outside_deg,ay_mps2\n",
    );
    for d in dynamic_rows(rows) {
        let y_ref = tm.track.reference_y(d.path_x_m);
        let n = crate::format::number;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            n(d.t_s),
            n(d.path_x_m),
            n(d.path_y_m),
            n(y_ref),
            n(d.path_y_m - y_ref),
            n(d.heading_rad.to_degrees()),
            n(d.steer_rad[0].to_degrees()),
            n(d.steer_rad[1].to_degrees()),
            n(d.ay_mps2)
        );
    }
    out
}

/// The top view: lane boundaries, cones (struck ones marked), the reference path, the path
/// of P and the body outline at the struck cones' first touch.
pub fn track_chart(tm: &TrackManoeuvre, rows: &[Row], struck: &[usize], title: &str) -> Chart {
    let track = &tm.track;
    let mut series = Vec::new();
    let mut boundaries = Vec::new();
    for lane in &track.lanes {
        for side in [0.5, -0.5] {
            let y = lane.centre_y_m + side * lane.width_m;
            boundaries.extend([
                (lane.x_start_m, y),
                (lane.x_end_m(), y),
                (f64::NAN, f64::NAN),
            ]);
        }
    }
    if !boundaries.is_empty() {
        series.push(Series::line("lane boundaries", boundaries, "#999999").dashed());
    }
    let x0 = tm.start_x_m;
    let x1 = tm.end_x_m;
    let n = 400;
    let reference = (0..=n)
        .map(|i| {
            let x = x0 + (x1 - x0) * i as f64 / n as f64;
            (x, track.reference_y(x))
        })
        .collect();
    series.push(Series::line("reference path", reference, COLORS[2]).dashed());
    let path: Vec<(f64, f64)> = dynamic_rows(rows)
        .map(|d| (d.path_x_m, d.path_y_m))
        .collect();
    series.push(Series::line("path of P (driven)", path, COLORS[0]));
    // The body's outline every 0.25 s.
    let every = rows.first().zip(rows.get(1)).map_or(1, |(a, b)| {
        ((0.25 / (b.outputs.t_s - a.outputs.t_s)).round() as usize).max(1)
    });
    let mut outline = Vec::new();
    for d in dynamic_rows(rows).step_by(every) {
        let pose = Pose {
            x_m: d.path_x_m,
            y_m: d.path_y_m,
            heading_rad: d.heading_rad,
        };
        let c = tm.body.corners(&pose);
        for p in c.iter().chain(std::iter::once(&c[0])) {
            outline.push((p[0], p[1]));
        }
        outline.push((f64::NAN, f64::NAN));
    }
    series.push(Series::line("body every 0.25 s", outline, "#bbbbdd"));
    let (hit, clear): (Vec<_>, Vec<_>) = track
        .cones
        .iter()
        .enumerate()
        .partition(|(i, _)| struck.contains(i));
    let points = |v: Vec<(usize, &crate::vehicle::track::Cone)>| {
        v.into_iter()
            .map(|(_, c)| (c.position_m[0], c.position_m[1]))
            .collect::<Vec<_>>()
    };
    if !track.cones.is_empty() {
        series.push(Series::scatter(
            "cones",
            points(clear),
            COLORS[4],
            Marker::Triangle,
        ));
    }
    if !struck.is_empty() {
        series.push(Series::scatter(
            format!("struck cones ({})", struck.len()),
            points(hit),
            COLORS[1],
            Marker::Cross,
        ));
    }
    Chart {
        title: format!("Top view: {title}"),
        x_label: "x along the track [m]".into(),
        y_label: "y [m] (left positive)".into(),
        series,
        ..Chart::default()
    }
}

/// Steer and lateral acceleration against the distance along the track.
fn track_charts(tm: &TrackManoeuvre, rows: &[Row], title: &str) -> Vec<(&'static str, Chart)> {
    let lanes: Vec<(f64, String)> = tm
        .track
        .lanes
        .iter()
        .enumerate()
        .flat_map(|(i, l)| {
            [
                (l.x_start_m, format!("lane {} in", 2 * i + 1)),
                (l.x_end_m(), String::new()),
            ]
        })
        .collect();
    let along = |f: fn(&DynOutputs) -> f64| -> Vec<(f64, f64)> {
        dynamic_rows(rows).map(|d| (d.path_x_m, f(d))).collect()
    };
    vec![
        (
            "track_steer.svg",
            Chart {
                title: format!("Steer along the track: {title}"),
                x_label: "x along the track [m]".into(),
                y_label: "δ [deg]".into(),
                series: vec![
                    Series::line(
                        "inside (left)",
                        along(|d| d.steer_rad[0].to_degrees()),
                        COLORS[0],
                    ),
                    Series::line(
                        "outside (right)",
                        along(|d| d.steer_rad[1].to_degrees()),
                        COLORS[1],
                    ),
                ],
                vertical_markers: lanes.clone(),
                ..Chart::default()
            },
        ),
        (
            "track_ay.svg",
            Chart {
                title: format!("a_y along the track: {title}"),
                x_label: "x along the track [m]".into(),
                y_label: "a_y [m/s²]".into(),
                series: vec![Series::line("a_y of P", along(|d| d.ay_mps2), COLORS[3])],
                vertical_markers: lanes,
                ..Chart::default()
            },
        ),
    ]
}

/// A title short enough for a chart heading.
fn short(title: &str) -> &str {
    match title.char_indices().nth(48) {
        Some((i, _)) => &title[..i],
        None => title,
    }
}
