//! The answer of a threshold search (kinds `min_vsa` and `threshold`): its question, the
//! table and chart of the answers, and every simulation at one grid point, rendered from the
//! typed section of `report.json` (`sections::ThresholdSection`) and the stored records.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::context::Context;
use crate::report::html::{Document, Table, caption, command, paragraph};
use crate::report::labels;
use crate::report::svg::{COLORS, Chart, Marker, Series};
use crate::study::kinds::threshold::STRIDE;
use crate::study::sections::{ThresholdRow, ThresholdSection, ThresholdStatus};

/// The question a threshold search asks, in one sentence.
pub(super) fn question(ctx: &Context, section: &ThresholdSection) -> String {
    let grid: Vec<String> = ctx
        .spec
        .variables
        .iter()
        .filter(|v| v.name != section.variable)
        .map(|v| ctx.variable_label(&v.name))
        .collect();
    format!(
        "For each {}: what is the {} {} in {} … {} that keeps {} {} {} (the run completing)?",
        if grid.is_empty() {
            "design".to_string()
        } else {
            grid.join(" × ")
        },
        section.find.word(),
        ctx.variable_label(&section.variable),
        labels::num(section.min),
        labels::num(section.max),
        ctx.metric_label(&section.metric),
        section.meets.symbol(),
        labels::num(section.target),
    )
}

/// What limited the `found` answers of a `min_vsa` study, in words for a chart title.
fn finding(limits: &[&str], statuses: &[ThresholdStatus]) -> String {
    let mut distinct: Vec<&str> = limits.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    match distinct.as_slice() {
        [] if statuses.iter().all(|s| *s == ThresholdStatus::MetAtMin) => {
            "met at the range's minimum everywhere".into()
        }
        [] => "no threshold found in the range".into(),
        ["travel_limit"] => {
            "the edge of the linkage-toggle (travel_limit) region, not a lift threshold".into()
        }
        [one] if one.starts_with("lift") => {
            format!("wheel-lift thresholds ({})", labels::limited_by(one))
        }
        many => format!(
            "limited by {}",
            many.iter()
                .map(|l| labels::limited_by(l))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    }
}

/// Points of a chart series with their hover texts.
type Points = (Vec<(f64, f64)>, Vec<String>);

/// What the "limited by" column says of a row whose nearest design beyond the answer ran
/// into nothing recorded.
fn no_limit(row: &ThresholdRow) -> String {
    match row.status {
        ThresholdStatus::MetAtMin => "nothing (met at the minimum)".into(),
        ThresholdStatus::MetAtMax => "nothing (met at the maximum)".into(),
        ThresholdStatus::NoneInRange => "not met anywhere in the range".into(),
        ThresholdStatus::NotMonotone if !row.crossings.is_empty() => format!(
            "met at the minimum, lost again above {}",
            row.crossings
                .iter()
                .map(|&x| labels::num(x))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        ThresholdStatus::Found | ThresholdStatus::NotMonotone => "–".into(),
    }
}

/// The answer section: one row per grid point, a chart of the answers over the first grid
/// variable, the command that re-runs an answer; then [`samples_section`].
pub(super) fn answer_section(doc: &mut Document, ctx: &Context, section: &ThresholdSection) {
    let (find, sym) = (section.find.word(), section.meets.symbol());
    let (searched, metric, target) = (&section.variable, &section.metric, section.target);
    let grid_names = &section.grid_variables;
    let searched_label = ctx.variable_label(searched);
    let searched_unit = ctx.variable_unit(searched);
    let metric_label = ctx.metric_label(metric);
    // The record at a row's answer, for its case number.
    let answer_case = |r: &ThresholdRow| -> Option<u64> {
        let answer = r.answer?;
        ctx.records
            .iter()
            .find(|rec| {
                rec.values.get(searched) == Some(&answer)
                    && grid_names
                        .iter()
                        .all(|g| rec.values.get(g) == r.grid.get(g))
            })
            .map(|rec| rec.case)
    };
    let mut header: Vec<String> = grid_names.iter().map(|g| ctx.variable_label(g)).collect();
    header.extend([
        format!("{find} {searched_label}"),
        "status".into(),
        "limited by".into(),
        format!("{metric_label} at the answer"),
        ctx.metric_label(&section.report_at_answer),
        "simulations".into(),
        "case".into(),
    ]);
    let mut table = Table {
        header,
        rows: Vec::new(),
    };
    let mut found_limits = Vec::new();
    let mut statuses = Vec::new();
    let mut by_status: BTreeMap<&str, Points> = BTreeMap::new();
    for r in &section.rows {
        let limited = r.limited_by.as_str();
        if r.status == ThresholdStatus::Found && !limited.is_empty() {
            found_limits.push(limited);
        }
        statuses.push(r.status);
        let case = answer_case(r);
        let mut row: Vec<String> = grid_names.iter().map(|g| labels::num(r.grid[g])).collect();
        row.extend([
            r.answer.map_or("–".into(), labels::num),
            r.status.words(),
            if limited.is_empty() {
                no_limit(r)
            } else {
                labels::limited_by(limited)
            },
            r.metric_at_answer.map_or("–".into(), labels::num),
            r.at_answer
                .get(&section.report_at_answer)
                .copied()
                .flatten()
                .map_or("–".into(), labels::num),
            r.simulations.to_string(),
            case.map_or("–".into(), |c| c.to_string()),
        ]);
        table.rows.push(row);
        if let (Some(first), Some(a)) = (grid_names.first(), r.answer) {
            let x = r.grid[first];
            let title = format!(
                "{} = {}: {find} {} = {} ({}){}; {} at the answer {}{}",
                ctx.variable_label(first),
                labels::num(x),
                searched_label,
                labels::num_unit(a, &searched_unit),
                r.status.words(),
                if limited.is_empty() {
                    String::new()
                } else {
                    format!(", limited by {}", labels::limited_by(limited))
                },
                labels::readable(metric),
                r.metric_at_answer.map_or("–".into(), labels::num),
                case.map_or(String::new(), |c| format!("; case {c}")),
            );
            let entry = by_status.entry(r.status.name()).or_default();
            entry.0.push((x, a));
            entry.1.push(title);
        }
    }
    let finding = finding(&found_limits, &statuses);
    let mut html = String::new();
    let mut md = String::new();
    let summary = format!(
        "Each row is one grid point: the {find} {searched_label} that keeps {metric_label} \
         {sym} {} with the run completing, what the nearest design beyond the answer ran into \
         (limited by: a wheel lift, the linkage toggle travel_limit where the strut–rocker \
         loop stops closing, the strut's stroke_limit, a rollover, or the metric missing the \
         target without any of these), and the metric at the answer, whose distance from the \
         target is the margin left there. Found: {finding}.",
        labels::num(target)
    );
    html.push_str(&paragraph(&summary));
    let _ = writeln!(md, "{summary}\n");
    html.push_str(&table.html());
    md.push_str(&table.markdown());
    if let (Some(first), false) = (grid_names.first(), by_status.is_empty()) {
        let markers = [
            (ThresholdStatus::Found, Marker::Circle, COLORS[0]),
            (ThresholdStatus::MetAtMin, Marker::Triangle, COLORS[2]),
            (ThresholdStatus::MetAtMax, Marker::Triangle, COLORS[2]),
            (ThresholdStatus::NotMonotone, Marker::Cross, COLORS[1]),
        ];
        let mut series = Vec::new();
        for (status, (points, titles)) in &by_status {
            let (marker, color) = markers
                .iter()
                .find(|m| m.0.name() == *status)
                .map_or((Marker::Cross, COLORS[3]), |m| (m.1, m.2));
            series.push(
                Series::scatter(status.replace('_', " "), points.clone(), color, marker)
                    .with_point_titles(titles.clone()),
            );
        }
        let chart = Chart {
            title: format!(
                "{} {} for {} {sym} {}: {finding}",
                if find == "greatest" {
                    "Greatest"
                } else {
                    "Least"
                },
                labels::readable(searched),
                labels::readable(metric),
                labels::num(target)
            ),
            subtitle: ctx.spec.name.clone(),
            x_label: ctx.variable_label(first),
            y_label: format!("{find} {searched_label}"),
            series,
            ..Chart::default()
        };
        html.push_str(&chart.to_svg());
        html.push_str(&caption(
            "Hover over a point for its answer, status, limit and case.",
        ));
    }
    if let Some(case) = section.rows.iter().find_map(answer_case) {
        let cmd = ctx.case_command(case);
        html.push_str(&caption(
            "Re-run an answer's design with its full outputs (case numbers in the table):",
        ));
        html.push_str(&command(&cmd));
        let _ = writeln!(md, "\nRe-run an answer's design: `{cmd}`");
    }
    doc.section(
        &format!("Answer: the {find} {}", labels::readable(searched)),
        html,
        md,
    );
    samples_section(doc, ctx, section);
}

/// Every simulation of the first grid point that has an answer (else the first): the metric
/// against the searched variable, from the stored records (case g·`STRIDE` + n is the n-th
/// simulation of grid point g).
fn samples_section(doc: &mut Document, ctx: &Context, section: &ThresholdSection) {
    let (searched, metric, target) = (&section.variable, &section.metric, section.target);
    let found = section
        .rows
        .iter()
        .position(|r| r.status == ThresholdStatus::Found)
        .unwrap_or(0) as u64;
    let points = |ok: bool| {
        let mut p: Vec<(f64, f64, String)> = ctx
            .records
            .iter()
            .filter(|r| r.case / STRIDE == found && r.status.is_ok() == ok)
            .filter_map(|r| {
                Some((
                    *r.values.get(searched)?,
                    r.metrics.get(metric).copied().flatten()?,
                    r.status.to_string(),
                ))
            })
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        let titles = p
            .iter()
            .map(|(x, m, s)| {
                format!(
                    "{} = {}: {} = {} ({s})",
                    ctx.variable_label(searched),
                    labels::num(*x),
                    labels::readable(metric),
                    labels::num(*m)
                )
            })
            .collect();
        (p.into_iter().map(|(x, m, _)| (x, m)).collect(), titles)
    };
    let at = match (
        section.grid_variables.first(),
        section.rows.get(found as usize),
    ) {
        (Some(first), Some(row)) => format!(
            " at {} = {}",
            ctx.variable_label(first),
            labels::num(row.grid[first])
        ),
        _ => String::new(),
    };
    let (ok_points, ok_titles) = points(true);
    let (bad_points, bad_titles) = points(false);
    let chart = Chart {
        title: format!(
            "{} against {}{at}",
            labels::readable(metric),
            labels::readable(searched)
        ),
        subtitle: "every simulation of the search at this grid point".into(),
        x_label: ctx.variable_label(searched),
        y_label: ctx.metric_label(metric),
        series: vec![
            Series::line("completed runs", ok_points, COLORS[2])
                .with_markers()
                .with_point_titles(ok_titles),
            Series::scatter(
                "ended early (counts as below target; metric up to the end)",
                bad_points,
                COLORS[1],
                Marker::Stop,
            )
            .with_point_titles(bad_titles),
        ],
        horizontal_markers: vec![(target, format!("target {}", labels::num(target)))],
        ..Chart::default()
    };
    doc.section(
        "How it was found: the search at one grid point",
        format!(
            "{}{}",
            chart.to_svg(),
            caption(
                "Presampled points bracket the crossing; Brent's method refines it. A run that \
                 ended early counts as not meeting the target, whatever its metric."
            )
        ),
        format!("Search{at}: see report.html for the chart.\n"),
    );
}
