//! The answer of a study with two or more objectives (a sweep or a `pareto` search): the
//! Pareto chart and the front, from `pareto.csv` (every ok case, too many to hold in
//! `report.json`) and the records it draws; and NSGA-II's convergence, from `report.json`.

use std::fmt::Write as _;
use std::path::Path;

use super::context::Context;
use crate::error::Result;
use crate::report::csv::Csv;
use crate::report::html::{Document, Table, caption, command, paragraph};
use crate::report::labels;
use crate::report::svg::{COLORS, Chart, Marker, Series};
use crate::study::sections::GenerationRow;
use crate::study::spec::{Sense, StudySpec};
use crate::study::store::Record;

/// Most rows of the front table; longer fronts are sampled evenly along the front.
const FRONT_TABLE_ROWS: usize = 40;

/// At most this many designs off the front are drawn in a Pareto chart (the front is always
/// drawn in full); more are thinned to every k-th in case order.
pub const MAX_PLOTTED_OFF_FRONT: usize = 3000;

/// Every `k`-th of `n` items (k the smallest stride that keeps at most `max`), in order: a
/// deterministic thinning.
pub fn thinned(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let stride = n.div_ceil(max.max(1));
    (0..n).step_by(stride).collect()
}

/// The rows of `pareto.csv` (columns: case, variables…, objectives…, violation, rank,
/// on_front) a Pareto chart draws, read in one pass: the feasible front in full, the designs
/// off it (with both plotted objectives) by case, and which of those are drawn.
pub(super) struct ParetoRows {
    /// Objective indices of the chart's x and y.
    x_index: usize,
    y_index: usize,
    /// Cases on the feasible front.
    pub(super) front: Vec<u64>,
    /// Cases off it, sorted by case, and whether each violates a constraint.
    pub(super) off_front: Vec<(u64, bool)>,
    /// Positions in `off_front` of the designs drawn ([`thinned`]).
    pub(super) kept: Vec<usize>,
}

/// Read the chart's rows of `pareto.csv` (see [`ParetoRows`]); `None` when the file is
/// absent, the study has fewer than two objectives or a column is missing.
pub(super) fn pareto_rows(path: &Path, spec: &StudySpec) -> Result<Option<ParetoRows>> {
    let objectives = &spec.objectives;
    if objectives.len() < 2 {
        return Ok(None);
    }
    // The wheel-lift margin (y) against the ride frequency (x) when both are objectives;
    // otherwise the first objective against the second.
    let position = |metric: &str| objectives.iter().position(|o| o.metric == metric);
    let (y_index, x_index) = match (position("wheel_lift_margin"), position("ride_frequency_hz")) {
        (Some(y), Some(x)) => (y, x),
        _ => (0, 1),
    };
    let first_objective = 1 + spec.variables.len();
    let (mut front, mut off_front) = (Vec::new(), Vec::new());
    let mut columns = None;
    let header = Csv::scan_optional(path, |header, row| {
        let (case_col, violation, on_front) = *columns.get_or_insert_with(|| {
            let table = Csv {
                header: header.to_vec(),
                rows: Vec::new(),
            };
            (
                table.column("case"),
                table.column("violation"),
                table.column("on_front"),
            )
        });
        let (Some(case_col), Some(violation), Some(on_front)) = (case_col, violation, on_front)
        else {
            return;
        };
        let Some(case) = row.get(case_col).and_then(|c| c.parse::<u64>().ok()) else {
            return;
        };
        let plotted = [x_index, y_index]
            .iter()
            .all(|k| Csv::number(&row, first_objective + k).is_some());
        if !plotted {
            return;
        }
        let infeasible = Csv::number(&row, violation).unwrap_or(0.0) > 0.0;
        let is_front = matches!(row.get(on_front).map(String::as_str), Some("1" | "true"));
        if is_front && !infeasible {
            front.push(case);
        } else {
            off_front.push((case, infeasible));
        }
    })?;
    let Some(header) = header else {
        return Ok(None);
    };
    let table = Csv {
        header,
        rows: Vec::new(),
    };
    if ["case", "violation", "on_front"]
        .iter()
        .any(|c| table.column(c).is_none())
    {
        return Ok(None);
    }
    off_front.sort_by_key(|&(case, _)| case);
    let kept = thinned(off_front.len(), MAX_PLOTTED_OFF_FRONT);
    Ok(Some(ParetoRows {
        x_index,
        y_index,
        front,
        off_front,
        kept,
    }))
}

/// The Pareto section from the rows of `pareto.csv` and the records they draw; returns the
/// chart for `pareto.svg`.
pub(super) fn pareto_section(
    doc: &mut Document,
    ctx: &Context,
    rows: &ParetoRows,
) -> Option<String> {
    let spec = ctx.spec;
    let objectives: Vec<(String, Sense)> = spec
        .objectives
        .iter()
        .map(|o| (o.metric.clone(), o.sense))
        .collect();
    let (x_index, y_index) = (rows.x_index, rows.y_index);
    let (x_metric, y_metric) = (&objectives[x_index].0, &objectives[y_index].0);
    let point = |r: &Record| {
        Some((
            r.metrics.get(x_metric).copied().flatten()?,
            r.metrics.get(y_metric).copied().flatten()?,
        ))
    };
    let mut front: Vec<&Record> = rows
        .front
        .iter()
        .filter_map(|c| ctx.by_case.get(c).copied())
        .collect();
    front.sort_by(|a, b| {
        let (pa, pb) = (point(a).unwrap_or_default(), point(b).unwrap_or_default());
        pa.0.total_cmp(&pb.0).then(a.case.cmp(&b.case))
    });
    let (off_front, kept) = (&rows.off_front, &rows.kept);
    let mut dominated = (Vec::new(), Vec::new());
    let mut infeasible = (Vec::new(), Vec::new());
    for &i in kept {
        let (case, bad) = off_front[i];
        let Some(r) = ctx.by_case.get(&case) else {
            continue;
        };
        let target = if bad { &mut infeasible } else { &mut dominated };
        target.0.extend(point(r));
        target.1.push(ctx.design_title(r));
    }
    let (n_dominated, n_infeasible) = (
        off_front.iter().filter(|(_, bad)| !bad).count(),
        off_front.iter().filter(|(_, bad)| *bad).count(),
    );
    let ok = ctx.report.counts_by_status.get("ok").copied().unwrap_or(0);
    let failed = ctx.report.cases - ok;
    let better = |(m, sense): &(String, Sense)| {
        format!(
            "{} {}",
            if *sense == Sense::Maximize {
                "higher"
            } else {
                "lower"
            },
            labels::readable(m)
        )
    };
    let mut series = vec![
        Series::scatter(
            format!("dominated ({n_dominated})"),
            dominated.0,
            "#b0b0b0",
            Marker::Circle,
        )
        .with_point_titles(dominated.1),
    ];
    if !spec.constraints.is_empty() {
        series.push(
            Series::scatter(
                format!("infeasible: violates a constraint ({n_infeasible})"),
                infeasible.0,
                COLORS[4],
                Marker::Cross,
            )
            .with_point_titles(infeasible.1),
        );
    }
    series.push(
        Series::line(
            format!("Pareto front ({})", front.len()),
            front.iter().filter_map(|r| point(r)).collect(),
            COLORS[0],
        )
        .with_markers()
        .with_point_titles(front.iter().map(|r| ctx.design_title(r)).collect()),
    );
    let chart = Chart {
        title: format!(
            "Pareto front: {} against {}",
            labels::readable(y_metric),
            labels::readable(x_metric)
        ),
        subtitle: format!(
            "{}; better: {} and {}",
            ctx.spec.name,
            better(&objectives[y_index]),
            better(&objectives[x_index])
        ),
        x_label: ctx.metric_label(x_metric),
        y_label: ctx.metric_label(y_metric),
        series,
        ..Chart::default()
    };
    let svg = chart.to_svg();
    let mut plotted = format!(
        "Plotted: all {} designs on the front (blue, joined in order of {}), ",
        front.len(),
        labels::readable(x_metric)
    );
    if kept.len() == off_front.len() {
        let _ = write!(plotted, "and all {} designs off it.", off_front.len());
    } else {
        let _ = write!(
            plotted,
            "and {} of the {} designs off it (every {}-th in case order; all are in pareto.csv).",
            kept.len(),
            off_front.len(),
            off_front.len().div_ceil(MAX_PLOTTED_OFF_FRONT)
        );
    }
    if failed > 0 {
        let _ = write!(
            plotted,
            " {failed} failed runs are not plotted: their metrics stop where the run ended, so \
             they can look better than the front (see Cases by status)."
        );
    }
    plotted.push_str(" Hover over a point for its case, variables and metrics.");
    let mut html = svg.clone();
    html.push_str(&caption(&plotted));
    let mut md = format!("![Pareto front](pareto.svg)\n\n{plotted}\n\n");
    if let Some(h) = ctx.report.pareto.as_ref().and_then(|p| p.hypervolume) {
        let line = format!(
            "Hypervolume of the front: {} (reference point ({}), in the objectives' own units; \
             maximised objectives negated).",
            labels::num(h),
            ctx.report
                .pareto
                .as_ref()?
                .reference
                .iter()
                .map(|v| labels::num(*v))
                .collect::<Vec<_>>()
                .join(", ")
        );
        html.push_str(&paragraph(&line));
        let _ = writeln!(md, "{line}\n");
    }
    // A long front is shown by evenly spaced designs along it (both ends included); all of
    // them are in pareto.csv.
    let shown: Vec<&Record> = if front.len() <= FRONT_TABLE_ROWS {
        front.clone()
    } else {
        let last = front.len() - 1;
        let mut picks: Vec<usize> = (0..FRONT_TABLE_ROWS)
            .map(|i| i * last / (FRONT_TABLE_ROWS - 1))
            .collect();
        picks.dedup();
        picks.into_iter().map(|i| front[i]).collect()
    };
    let metrics: Vec<String> = objectives.iter().map(|o| o.0.clone()).collect();
    let table = ctx.design_table(&shown, &metrics);
    let table_caption = if shown.len() == front.len() {
        format!(
            "{} designs on the front, sorted by {}:",
            front.len(),
            ctx.metric_label(x_metric)
        )
    } else {
        format!(
            "{} designs on the front, sorted by {}; {} evenly spaced along it are shown \
             (all are in pareto.csv):",
            front.len(),
            ctx.metric_label(x_metric),
            shown.len()
        )
    };
    html.push_str(&caption(&table_caption));
    html.push_str(&table.html());
    let _ = writeln!(md, "{table_caption}\n\n{}", table.markdown());
    if let Some(first) = front.first() {
        let cmd = ctx.case_command(first.case);
        html.push_str(&caption(
            "Re-run a design of the front with its full outputs (here the first; put its case \
             number in place of the last):",
        ));
        html.push_str(&command(&cmd));
        let _ = writeln!(md, "Re-run a design with its full outputs: `{cmd}`");
    }
    doc.section("Answer: the Pareto front", html, md);
    Some(svg)
}

/// NSGA-II's convergence: the hypervolume of the front per generation, from the
/// `generations` section of `report.json`.
pub(super) fn convergence_section(doc: &mut Document, generations: &[GenerationRow]) {
    let points: Vec<(f64, f64)> = generations
        .iter()
        .filter_map(|r| Some((r.generation as f64, r.hypervolume?)))
        .collect();
    let titles = points
        .iter()
        .map(|(g, h)| format!("generation {g}: hypervolume {}", labels::num(*h)))
        .collect();
    let chart = Chart {
        title: "NSGA-II convergence: hypervolume of the front per generation".into(),
        x_label: "generation [-]".into(),
        y_label: "hypervolume of the front [objective units]".into(),
        series: vec![
            Series::line("hypervolume", points, COLORS[0])
                .with_markers()
                .with_point_titles(titles),
        ],
        ..Chart::default()
    };
    let count = |n: u64| labels::num(n as f64);
    let table = Table {
        header: ["generation", "evaluations", "hypervolume", "front size"]
            .map(String::from)
            .to_vec(),
        rows: generations
            .iter()
            .map(|r| {
                vec![
                    count(r.generation),
                    count(r.evaluations),
                    r.hypervolume.map_or(String::new(), labels::num),
                    count(r.front_size),
                ]
            })
            .collect(),
    };
    doc.section(
        "How it was found: NSGA-II convergence",
        format!("{}{}", chart.to_svg(), table.html()),
        table.markdown(),
    );
}
