//! The comparison's figures: the paper's Figures 7–12 (quasi-static cases) and the dynamic
//! cases' figures, each case a line read from its `timeseries.csv`. The file names are the
//! report's (`report::files`).

use std::fmt::Write as _;
use std::path::Path;

use super::cases::{CaseSummary, TABLE_METRICS};
use crate::error::Result;
use crate::report::csv::Csv;
use crate::report::files::{DYNAMIC_FIGURES as DYNAMIC_FILES, PAPER_FIGURES};
use crate::report::run::write_file;
use crate::report::svg::{COLORS, Chart, Marker, Series};
use crate::study::store::RunFiles;

/// (file, title, column, y label) of the paper's Figures 7–12.
pub(super) const FIGURES: [(&str, &str, &str, &str); 6] = [
    (
        PAPER_FIGURES[0],
        "Fig. 7: normal force, inside (left) tire",
        "fn_left_n",
        "normal force [N]",
    ),
    (
        PAPER_FIGURES[1],
        "Fig. 8: lateral force, inside (left) tire",
        "fl_left_n",
        "lateral force [N]",
    ),
    (
        PAPER_FIGURES[2],
        "Fig. 9: slip angle, inside (left) tire",
        "alpha_left_deg",
        "slip angle [deg]",
    ),
    (
        PAPER_FIGURES[3],
        "Fig. 10: normal force, outside (right) tire",
        "fn_right_n",
        "normal force [N]",
    ),
    (
        PAPER_FIGURES[4],
        "Fig. 11: lateral force, outside (right) tire",
        "fl_right_n",
        "lateral force [N]",
    ),
    (
        PAPER_FIGURES[5],
        "Fig. 12: slip angle, outside (right) tire",
        "alpha_right_deg",
        "slip angle [deg]",
    ),
];

/// (file, title, column, y label) of the dynamic cases' figures.
pub(super) const DYNAMIC_FIGURES: [(&str, &str, &str, &str); 4] = [
    (
        DYNAMIC_FILES[0],
        "Dynamic vehicle: normal force, front left (inside of the first turn)",
        "fn_front_left_n",
        "normal force [N]",
    ),
    (
        DYNAMIC_FILES[1],
        "Dynamic vehicle: normal force, front right",
        "fn_front_right_n",
        "normal force [N]",
    ),
    (
        DYNAMIC_FILES[2],
        "Dynamic vehicle: normal force, rear left",
        "fn_rear_left_n",
        "normal force [N]",
    ),
    (
        DYNAMIC_FILES[3],
        "Dynamic vehicle: roll angle",
        "roll_deg",
        "roll angle [deg]",
    ),
];

/// Under a figure of one tire: which tire it is and where the paper's lift is.
fn figure_note(column: &str) -> &'static str {
    if ["fn_left_n", "fl_left_n", "alpha_left_deg"].contains(&column) {
        "left tire: inside of the first turn (outside of the second). The paper's lift at \
         0.52 s is on the right tire (its Fig. 10): this tire is then near its largest load."
    } else if ["fn_right_n", "fl_right_n", "alpha_right_deg"].contains(&column) {
        "right tire: outside of the first turn, inside of the second from about 0.5 s. The \
         paper's lift at 0.52 s (its Fig. 10) is on this tire."
    } else {
        ""
    }
}

/// Hover text of a case's line: index, name, status and its main metrics.
fn case_title(i: usize, case: &CaseSummary) -> String {
    let mut text = format!("case {i}: {} ({})", case.name, case.status);
    for (name, label) in TABLE_METRICS {
        if let Some(v) = case.metric(name) {
            let _ = write!(text, "; {label} {}", crate::report::labels::num(v));
        }
    }
    text
}

/// One chart per (file, title, column, y label) of `figures`, every case a series (the first
/// solid, the others dashed), read from the cases' time series; a time marker if given, and
/// a marker where a run that ended early stopped. Returns (file, SVG) of each.
pub(super) fn write_figures(
    cases: &[&CaseSummary],
    figures: &[(&str, &str, &str, &str)],
    time_marker: Option<(f64, String)>,
    out_dir: &Path,
    index: &dyn Fn(&CaseSummary) -> usize,
) -> Result<Vec<(String, String)>> {
    let columns: Vec<&str> = figures.iter().map(|f| f.2).collect();
    let tables = cases
        .iter()
        .map(|c| Csv::read_numbers(&out_dir.join(&c.name).join(RunFiles::TIMESERIES), &columns))
        .collect::<Result<Vec<_>>>()?;
    let mut written = Vec::new();
    for &(file, fig_title, column, y_label) in figures {
        let mut series: Vec<Series> = cases
            .iter()
            .zip(&tables)
            .enumerate()
            .map(|(i, (case, table))| {
                let s = Series::line(
                    crate::report::labels::case(&case.name),
                    table.series(column),
                    COLORS[i % COLORS.len()],
                )
                .with_title(case_title(index(case), case));
                if i == 0 { s } else { s.dashed() }
            })
            .collect();
        let stops: Vec<(f64, f64)> = cases
            .iter()
            .zip(&series)
            .filter(|(case, _)| !case.status.is_ok())
            .filter_map(|(_, s)| s.last_point())
            .collect();
        let stopped: Vec<String> = cases
            .iter()
            .filter(|c| !c.status.is_ok())
            .map(|c| format!("{}: {}", crate::report::labels::case(&c.name), c.status))
            .collect();
        let titles = stopped.clone();
        series.push(
            Series::scatter(
                format!("run ended early ({})", stopped.join(", ")),
                stops,
                "#000000",
                Marker::Stop,
            )
            .with_point_titles(titles),
        );
        let mut chart = Chart {
            title: fig_title.to_string(),
            subtitle: figure_note(column).to_string(),
            x_label: "time [s]".into(),
            y_label: y_label.into(),
            series,
            vertical_markers: time_marker.iter().cloned().collect(),
            ..Chart::default()
        };
        if column.starts_with("fn_") {
            chart.horizontal_markers.push((0.0, "lift".into()));
        }
        let svg = chart.to_svg();
        write_file(&out_dir.join(file), &svg)?;
        written.push((file.to_string(), svg));
    }
    Ok(written)
}
