//! Writing one run: `timeseries.csv`, `metrics.json` and SVG charts; for a driven track
//! also `track.csv`, the top view `track.svg` and steer and a_y against distance. The CSV
//! files are written as the run goes ([`RunWriter`], an observer of the run); a run already
//! recorded (a named case of a study) goes through the same writer ([`write_run`]).

use std::path::{Path, PathBuf};

use serde_json::json;

use super::svg::{COLORS, Chart, Marker, Series};
use crate::error::{Error, Result};
use crate::fsio::AtomicFile;
use crate::study::store::RunFiles;
use crate::vehicle::columns::ColumnKind;
use crate::vehicle::dynamic::DynOutputs;
use crate::vehicle::manoeuvre::TrackManoeuvre;
use crate::vehicle::run::{Observer, Row, common_column, common_column_names};
use crate::vehicle::track::Pose;
use crate::vehicle::{RunOutcome, VehicleModel};

/// Append one row of the time series to `out` as a CSV line: the cells of the row's model's
/// column table.
fn timeseries_line(out: &mut Vec<u8>, row: &Row) {
    let cells = row.len();
    // Room for the longest cells (24 bytes and a comma), so no cell grows the buffer.
    out.reserve(25 * cells + 1);
    row.for_each_cell(|kind, v| {
        match kind {
            ColumnKind::Flag => out.push(if v as u8 == 0 { b'0' } else { b'1' }),
            ColumnKind::Real => crate::format::push_number_bytes(out, v),
        }
        out.push(b',');
    });
    end_line(out, cells > 0);
}

/// End a CSV line whose cells were each followed by a comma (`cells`: it has some): the
/// last comma becomes the newline.
fn end_line(out: &mut Vec<u8>, cells: bool) {
    if cells {
        out.pop();
    }
    out.push(b'\n');
}

/// The header of `track.csv`.
const TRACK_HEADER: &str =
    "t_s,x_m,y_m,y_ref_m,deviation_m,heading_deg,steer_inside_deg,steer_outside_deg,ay_mps2\n";

/// Append one dynamic row of a driven track to `out` as a line of `track.csv`: t, P's
/// position and the reference, heading, the steer angles and a_y.
fn track_line(out: &mut Vec<u8>, tm: &TrackManoeuvre, d: &DynOutputs) {
    let y_ref = tm.track.reference_y(d.path_x_m);
    let cells = [
        d.t_s,
        d.path_x_m,
        d.path_y_m,
        y_ref,
        d.path_y_m - y_ref,
        d.heading_rad.to_degrees(),
        d.steer_rad[0].to_degrees(),
        d.steer_rad[1].to_degrees(),
        d.ay_mps2,
    ];
    for v in cells {
        crate::format::push_number_bytes(out, v);
        out.push(b',');
    }
    end_line(out, true);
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

/// The time-series columns the charts draw against time, in [`ChartRow::values`] order.
const CHARTED: [&str; 13] = [
    "fn_left_n",
    "fn_right_n",
    "fl_left_n",
    "fl_right_n",
    "alpha_left_deg",
    "alpha_right_deg",
    "strut_length_left_m",
    "strut_length_right_m",
    "steer_inside_deg",
    "steer_outside_deg",
    "roll_deg",
    "ay_mps2",
    "vsa_stiffness_n_per_m",
];

/// What the charts draw of one row of the run: 200 bytes where the row has 968, so the rows
/// kept for the charts take a fifth of the memory (and of the page faults and copies).
#[derive(Clone, Copy)]
struct ChartRow {
    t_s: f64,
    /// The values of the [`CHARTED`] columns (their getters in the column table).
    values: [f64; CHARTED.len()],
    /// The dynamic model's part, `None` for a quasi-static row.
    dynamic: Option<DynamicChartRow>,
}

/// What the charts draw of a dynamic row: P's path and heading, the steer angles, a_y and
/// the wheel loads (FL, FR, RL, RR).
#[derive(Clone, Copy)]
struct DynamicChartRow {
    path_x_m: f64,
    path_y_m: f64,
    heading_rad: f64,
    steer_rad: [f64; 2],
    ay_mps2: f64,
    normal_force_n: [f64; 4],
}

/// The indices of the [`CHARTED`] columns, which every model's table has at the same place.
type ChartColumns = [usize; CHARTED.len()];

fn chart_columns() -> ChartColumns {
    CHARTED.map(|name| common_column(name).expect("chart columns are every model's"))
}

impl ChartRow {
    fn of(row: &Row, columns: &ChartColumns) -> Self {
        Self {
            t_s: row.t_s(),
            values: columns.map(|i| row.cell(i).1),
            dynamic: row.dynamic().map(|r| {
                let d = &r.outputs;
                DynamicChartRow {
                    path_x_m: d.path_x_m,
                    path_y_m: d.path_y_m,
                    heading_rad: d.heading_rad,
                    steer_rad: d.steer_rad,
                    ay_mps2: d.ay_mps2,
                    normal_force_n: d.normal_force_n,
                }
            }),
        }
    }
}

/// A [`CHARTED`] column of the kept rows, as (t, value) points.
fn column(rows: &[ChartRow], name: &str) -> Vec<(f64, f64)> {
    let i = CHARTED
        .iter()
        .position(|&c| c == name)
        .expect("a charted column");
    rows.iter().map(|r| (r.t_s, r.values[i])).collect()
}

/// How a chart names its run: the case (or run folder) and the vehicle, and where and why
/// the run ended early (`None` when it completed).
pub struct RunLabel {
    /// The case in words (`without vsa`), or the run folder's name.
    pub case: String,
    /// The vehicle's name from its file.
    pub vehicle: String,
    /// `travel_limit at 0.202 s` for a run that ended early.
    pub ended: Option<String>,
    /// `charts drawn from 1 in 20 of the 1000001 steps` when the charts show a sample of a
    /// long run.
    pub sampled: Option<String>,
}

impl RunLabel {
    /// The label of a run written into `dir` (the case's folder) whose last row is at
    /// `last_t_s`.
    pub fn of(dir: &Path, model: &VehicleModel, outcome: &RunOutcome, last_t_s: f64) -> Self {
        let case = dir
            .file_name()
            .map(|n| super::labels::case(&n.to_string_lossy()))
            .unwrap_or_else(|| "run".into());
        let ended = (outcome.status.name() != "ok").then(|| {
            format!(
                "{} at {} s",
                outcome.status.name(),
                super::labels::num(last_t_s)
            )
        });
        Self {
            case,
            vehicle: model.name.clone(),
            ended,
            sampled: None,
        }
    }

    /// A chart of this run: `quantity: case` as its title, the vehicle (and how the run
    /// ended) under it, and a marker where each series stops when the run ended early.
    pub fn chart(
        &self,
        quantity: &str,
        x_label: &str,
        y_label: &str,
        series: Vec<Series>,
    ) -> Chart {
        self.chart_marking(quantity, x_label, y_label, series, &|_| true)
    }

    /// [`RunLabel::chart`], marking the end only on the series `marked` picks by index (the
    /// run's data, not a track's cones or lanes).
    pub fn chart_marking(
        &self,
        quantity: &str,
        x_label: &str,
        y_label: &str,
        series: Vec<Series>,
        marked: &dyn Fn(usize) -> bool,
    ) -> Chart {
        let mut subtitle = self.vehicle.clone();
        if let Some(sampled) = &self.sampled {
            subtitle = format!("{subtitle} ({sampled})");
        }
        let mut series = series;
        if let Some(ended) = &self.ended {
            subtitle = format!("{subtitle} — run ended early: {ended}");
            let stops: Vec<(f64, f64)> = series
                .iter()
                .enumerate()
                .filter(|(i, _)| marked(*i))
                .filter_map(|(_, s)| s.last_point())
                .collect();
            series.push(Series::scatter(
                format!("run ended: {ended}"),
                stops,
                "#000000",
                Marker::Stop,
            ));
        }
        Chart {
            title: format!("{quantity}: {}", self.case),
            subtitle,
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            ..Chart::default()
        }
    }
}

/// Whether a column of the run changes (a switching VSA's stiffness does, a fixed one not).
fn varies(points: &[(f64, f64)]) -> bool {
    let finite = || points.iter().map(|p| p.1).filter(|v| v.is_finite());
    let (lo, hi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    hi > lo && (hi - lo) > 1e-9 * hi.abs().max(lo.abs())
}

/// The four wheels' normal forces of a dynamic run (FL, FR, RL, RR) against `x` of a row.
fn wheel_loads(rows: &[ChartRow], x: fn(&ChartRow, &DynamicChartRow) -> f64) -> Vec<Series> {
    const WHEELS: [&str; 4] = ["front left", "front right", "rear left", "rear right"];
    WHEELS
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let points = rows
                .iter()
                .filter_map(|r| r.dynamic.as_ref().map(|d| (x(r, d), d.normal_force_n[i])))
                .collect();
            let s = Series::line(*label, points, COLORS[i]);
            if i >= 2 { s.dashed() } else { s }
        })
        .collect()
}

/// The charts of one run: (file name, SVG).
fn run_charts(rows: &[ChartRow], label: &RunLabel) -> Vec<(&'static str, String)> {
    let pair = |left: &str, right: &str| {
        vec![
            Series::line(
                "left tire (inside of the first turn)",
                column(rows, left),
                COLORS[0],
            ),
            Series::line(
                "right tire (outside of the first turn)",
                column(rows, right),
                COLORS[1],
            ),
        ]
    };
    let time = "time [s]";
    let mut normal = label.chart(
        "Normal force",
        time,
        "normal force [N]",
        pair("fn_left_n", "fn_right_n"),
    );
    normal.horizontal_markers.push((0.0, "lift".into()));
    let mut charts = vec![
        ("normal_force.svg", normal.to_svg()),
        (
            "lateral_force.svg",
            label
                .chart(
                    "Lateral force",
                    time,
                    "lateral force [N]",
                    pair("fl_left_n", "fl_right_n"),
                )
                .to_svg(),
        ),
        (
            "slip_angle.svg",
            label
                .chart(
                    "Slip angle",
                    time,
                    "slip angle [deg]",
                    pair("alpha_left_deg", "alpha_right_deg"),
                )
                .to_svg(),
        ),
        (
            "strut_length.svg",
            label
                .chart(
                    "Strut length",
                    time,
                    "strut length [m]",
                    pair("strut_length_left_m", "strut_length_right_m"),
                )
                .to_svg(),
        ),
        (
            "steer.svg",
            label
                .chart(
                    "Steer angle",
                    time,
                    "steer angle [deg]",
                    vec![
                        Series::line(
                            "left wheel (inside of the first turn)",
                            column(rows, "steer_inside_deg"),
                            COLORS[0],
                        ),
                        Series::line(
                            "right wheel (outside of the first turn)",
                            column(rows, "steer_outside_deg"),
                            COLORS[1],
                        ),
                    ],
                )
                .to_svg(),
        ),
        (
            "roll.svg",
            super::svg::stack(&[
                label.chart(
                    "Roll angle",
                    time,
                    "roll angle [deg]",
                    vec![Series::line(
                        "roll (left side up > 0)",
                        column(rows, "roll_deg"),
                        COLORS[2],
                    )],
                ),
                Chart {
                    subtitle: String::new(),
                    ..label.chart(
                        "Lateral acceleration",
                        time,
                        "lateral acceleration / g [-]",
                        vec![Series::line(
                            "lateral acceleration / g",
                            column(rows, "ay_mps2")
                                .into_iter()
                                .map(|(t, a)| (t, a / crate::vehicle::GRAVITY))
                                .collect(),
                            COLORS[3],
                        )],
                    )
                },
            ]),
        ),
    ];
    let stiffness = column(rows, "vsa_stiffness_n_per_m");
    if varies(&stiffness) {
        charts.push((
            "vsa_stiffness.svg",
            label
                .chart(
                    "VSA stiffness (switching schedule)",
                    time,
                    "VSA output stiffness [N/m]",
                    vec![Series::line("VSA output stiffness", stiffness, COLORS[3])],
                )
                .to_svg(),
        ));
    }
    if rows.iter().any(|r| r.dynamic.is_some()) {
        let mut loads = label.chart(
            "Wheel loads",
            time,
            "normal force [N]",
            wheel_loads(rows, |r, _| r.t_s),
        );
        loads.horizontal_markers.push((0.0, "lift".into()));
        charts.push(("wheel_loads.svg", loads.to_svg()));
    }
    charts
}

/// The chart files a run may have, in the order a report shows them.
pub const RUN_CHARTS: [&str; 12] = [
    "track.svg",
    "track_steer.svg",
    "track_ay.svg",
    "track_wheel_loads.svg",
    "normal_force.svg",
    "wheel_loads.svg",
    "lateral_force.svg",
    "slip_angle.svg",
    "strut_length.svg",
    "steer.svg",
    "roll.svg",
    "vsa_stiffness.svg",
];

/// Most rows a run's charts are drawn from: a longer run keeps every k-th row for them
/// (the first and last always), k the smallest that keeps at most this many.
pub const MAX_CHART_ROWS: u64 = 50_000;

/// The tag of a run's temporary files (`fsio`'s atomic writes).
const RUN_TAG: &str = "run";

/// Writes a run's files as the run produces its rows (an [`Observer`]): `timeseries.csv`
/// and a driven track's `track.csv` stream through temporary files in the folder, and at
/// most [`MAX_CHART_ROWS`] rows are kept for the charts, so memory does not grow with the
/// duration. [`RunWriter::finish`] renames the streamed files into place, draws the charts
/// and writes `metrics.json` last: a folder without it holds a run that did not finish.
pub struct RunWriter<'a> {
    dir: PathBuf,
    model: &'a VehicleModel,
    timeseries: Lines,
    track: Option<(&'a TrackManoeuvre, Lines)>,
    /// Whether the time series' header (the first row's columns) is written.
    header: bool,
    /// Rows written: every `output_every`-th step (and the last).
    output_every: u64,
    /// The last step, when it was not written (yet).
    unwritten: Option<Row>,
    /// Rows for the charts: every `chart_every`-th written one.
    chart_every: u64,
    /// Steps seen and rows written.
    seen: u64,
    written: u64,
    kept: Vec<ChartRow>,
    last: Option<ChartRow>,
    chart_columns: ChartColumns,
    /// The first write error; later rows are not written.
    error: Option<Error>,
}

impl<'a> RunWriter<'a> {
    /// Start writing the run of `model` into `dir` (created, marked as a run folder and
    /// cleared of an earlier run's outputs), planned for `planned_steps` rows of steps (t = 0
    /// included) of which every `output_every`-th (at least 1) and the last are written
    /// (which sets how many rows the charts keep).
    pub fn create(
        dir: &Path,
        model: &'a VehicleModel,
        planned_steps: u64,
        output_every: u64,
    ) -> Result<Self> {
        let output_every = output_every.max(1);
        // Rows 0, k, 2k, … and the last.
        let planned_rows = planned_steps.saturating_sub(1).div_ceil(output_every) + 1;
        create_dir(dir)?;
        write_file(&dir.join(RunFiles::MARKER), "")?;
        let earlier = [RunFiles::METRICS, RunFiles::TIMESERIES, RunFiles::TRACK];
        for file in earlier.iter().chain(RUN_CHARTS.iter()) {
            crate::fsio::remove(&dir.join(file))?;
        }
        // The temporary files an interrupted run left.
        crate::fsio::remove_temporaries(dir, &earlier, RUN_TAG)?;
        let track = match model.manoeuvre.track() {
            Some(tm) => {
                let mut file = Lines::create(&dir.join(RunFiles::TRACK))?;
                file.pending.extend_from_slice(TRACK_HEADER.as_bytes());
                Some((tm, file))
            }
            None => None,
        };
        let chart_every = planned_rows.div_ceil(MAX_CHART_ROWS).max(1);
        Ok(Self {
            dir: dir.to_path_buf(),
            model,
            timeseries: Lines::create(&dir.join(RunFiles::TIMESERIES))?,
            track,
            header: false,
            output_every,
            unwritten: None,
            chart_every,
            seen: 0,
            written: 0,
            kept: Vec::with_capacity(planned_rows.div_ceil(chart_every) as usize + 1),
            last: None,
            chart_columns: chart_columns(),
            error: None,
        })
    }

    /// Write the time series' header: the columns of `first` (the first row), or without a
    /// row the columns every model has.
    fn write_header(&mut self, first: Option<&Row>) -> Result<()> {
        let names = first.map_or_else(common_column_names, Row::column_names);
        push_header(&mut self.timeseries.pending, &names);
        self.header = true;
        self.timeseries.after_line()
    }

    /// Write `row` and keep it for the charts if it is one of theirs.
    fn write_kept(&mut self, row: &Row) {
        if self.error.is_none()
            && let Err(e) = self.write_row(row)
        {
            self.error = Some(e);
        }
        let kept = ChartRow::of(row, &self.chart_columns);
        if self.written.is_multiple_of(self.chart_every) {
            self.kept.push(kept);
            self.last = None;
        } else {
            self.last = Some(kept);
        }
        self.written += 1;
    }

    fn write_row(&mut self, row: &Row) -> Result<()> {
        if !self.header {
            self.write_header(Some(row))?;
        }
        timeseries_line(&mut self.timeseries.pending, row);
        self.timeseries.after_line()?;
        if let (Some((tm, file)), Some(d)) = (&mut self.track, row.dynamic()) {
            track_line(&mut file.pending, tm, &d.outputs);
            file.after_line()?;
        }
        Ok(())
    }

    /// Finish the files of the run that ended with `outcome` (`overrides`: the `--set`
    /// arguments, recorded in `metrics.json`); the first write error of the run, if any.
    pub fn finish(mut self, outcome: &RunOutcome, overrides: &[String]) -> Result<()> {
        if let Some(row) = self.unwritten.take() {
            self.write_kept(&row);
        }
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if !self.header {
            self.write_header(None)?;
        }
        if let Some(last) = self.last.take() {
            self.kept.push(last);
        }
        let (dir, model, rows) = (self.dir, self.model, self.kept);
        self.timeseries.commit()?;
        if let Some((_, file)) = self.track {
            file.commit()?;
        }
        let last_t_s = rows.last().map_or(0.0, |r| r.t_s);
        let mut label = RunLabel::of(&dir, model, outcome, last_t_s);
        let one_in = self.chart_every * self.output_every;
        if one_in > 1 {
            label.sampled = Some(format!(
                "charts drawn from 1 in {one_in} of the {} steps",
                self.seen
            ));
        }
        for (file, svg) in run_charts(&rows, &label) {
            write_file(&dir.join(file), &svg)?;
        }
        if let Some(tm) = model.manoeuvre.track() {
            let struck = outcome
                .metrics
                .track
                .as_ref()
                .map_or(&[][..], |t| &t.struck_cones[..]);
            write_file(
                &dir.join(RunFiles::TRACK_SVG),
                &track_chart(tm, &rows, struck, &label).to_svg(),
            )?;
            for (file, chart) in track_charts(tm, &rows, &label) {
                write_file(&dir.join(file), &chart.to_svg())?;
            }
        }
        let metrics = serde_json::to_string_pretty(&metrics_json(model, outcome, overrides))
            .expect("metrics serialise");
        write_file(&dir.join(RunFiles::METRICS), &(metrics + "\n"))
    }
}

impl Observer for RunWriter<'_> {
    fn on_row(&mut self, row: &Row) {
        if self.seen.is_multiple_of(self.output_every) {
            self.unwritten = None;
            self.write_kept(row);
        } else {
            self.unwritten = Some(*row);
        }
        self.seen += 1;
    }

    /// After a write error the rest of the run is computed without rows (its outcome is
    /// still returned; `finish` reports the error): a long run on a full disk does not
    /// format the rows it can no longer write.
    fn wants_rows(&self) -> bool {
        self.error.is_none()
    }
}

/// The header line of the time series.
fn push_header(out: &mut Vec<u8>, names: &[&str]) {
    for name in names {
        out.extend_from_slice(name.as_bytes());
        out.push(b',');
    }
    end_line(out, !names.is_empty());
}

/// A streamed CSV file: lines are built in `pending` and written in chunks of at least
/// [`Lines::CHUNK`] bytes, which the file's own buffer passes straight to the system (one
/// copy of the text, one write call per chunk, instead of a copy and a call per line).
struct Lines {
    file: AtomicFile,
    pending: Vec<u8>,
}

impl Lines {
    /// At least the capacity of [`AtomicFile`]'s buffer (64 KiB), so a chunk bypasses it.
    const CHUNK: usize = 1 << 16;

    fn create(path: &Path) -> Result<Self> {
        Ok(Self {
            file: AtomicFile::create(path, RUN_TAG)?,
            pending: Vec::with_capacity(Self::CHUNK + 4096),
        })
    }

    /// After a line was appended to `pending`: write the chunk when it is full.
    fn after_line(&mut self) -> Result<()> {
        if self.pending.len() >= Self::CHUNK {
            self.file.write(&self.pending)?;
            self.pending.clear();
        }
        Ok(())
    }

    /// Write what is pending and rename the file into place.
    fn commit(mut self) -> Result<()> {
        self.file.write(&self.pending)?;
        self.file.commit()
    }
}

/// Write everything `simulate` writes for one run into `dir`, from its rows (a named case
/// of a study): the same files as [`RunWriter`] writes as the run goes.
pub fn write_run(
    dir: &Path,
    model: &VehicleModel,
    outcome: &RunOutcome,
    rows: &[Row],
) -> Result<()> {
    let mut writer = RunWriter::create(dir, model, rows.len() as u64, 1)?;
    for row in rows {
        writer.on_row(row);
    }
    writer.finish(outcome, &[])
}

/// The dynamic rows of a run, with the path position of P.
fn dynamic_rows(rows: &[ChartRow]) -> impl Iterator<Item = &DynamicChartRow> {
    rows.iter().filter_map(|r| r.dynamic.as_ref())
}

/// The top view: lane boundaries, cones (struck ones marked), the reference path, the path
/// of P and the body outline at the struck cones' first touch.
fn track_chart(
    tm: &TrackManoeuvre,
    rows: &[ChartRow],
    struck: &[usize],
    label: &RunLabel,
) -> Chart {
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
    let path_index = series.len();
    series.push(Series::line("path of P (driven)", path, COLORS[0]));
    // The body's outline every 0.25 s.
    let every = rows.first().zip(rows.get(1)).map_or(1, |(a, b)| {
        ((0.25 / (b.t_s - a.t_s)).round() as usize).max(1)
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
    label.chart_marking(
        "Top view of the track",
        "x along the track [m]",
        "y, left positive [m]",
        series,
        &|i| i == path_index,
    )
}

/// Steer, lateral acceleration and wheel loads against the distance along the track.
fn track_charts(
    tm: &TrackManoeuvre,
    rows: &[ChartRow],
    label: &RunLabel,
) -> Vec<(&'static str, Chart)> {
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
    let along = |f: fn(&DynamicChartRow) -> f64| -> Vec<(f64, f64)> {
        dynamic_rows(rows).map(|d| (d.path_x_m, f(d))).collect()
    };
    let x_label = "x along the track [m]";
    let with_lanes = |chart: Chart| Chart {
        vertical_markers: lanes.clone(),
        ..chart
    };
    let mut loads = with_lanes(label.chart(
        "Wheel loads along the track",
        x_label,
        "normal force [N]",
        wheel_loads(rows, |_, d| d.path_x_m),
    ));
    loads.horizontal_markers.push((0.0, "lift".into()));
    vec![
        (
            "track_steer.svg",
            with_lanes(label.chart(
                "Steer along the track",
                x_label,
                "steer angle [deg]",
                vec![
                    Series::line(
                        "left wheel",
                        along(|d| d.steer_rad[0].to_degrees()),
                        COLORS[0],
                    ),
                    Series::line(
                        "right wheel",
                        along(|d| d.steer_rad[1].to_degrees()),
                        COLORS[1],
                    ),
                ],
            )),
        ),
        (
            "track_ay.svg",
            with_lanes(label.chart(
                "Lateral acceleration along the track",
                x_label,
                "lateral acceleration [m/s²]",
                vec![Series::line(
                    "lateral acceleration of P",
                    along(|d| d.ay_mps2),
                    COLORS[3],
                )],
            )),
        ),
        ("track_wheel_loads.svg", loads),
    ]
}
