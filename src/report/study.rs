//! The study report: `report.html` (one self-contained file, inline SVG, no scripts) and
//! `report.md` (the same tables as plain text), rendered from a finished study folder
//! without simulating anything (`pushrod report DIR`).
//!
//! It reads `report.json` and `evaluations.jsonl` (written by every run) and, when present,
//! `pareto.csv`, `generations.csv`, `min_vsa.csv` and `min_vsa_samples.csv`. The page states
//! the question, then the answer (the best design, the front or the thresholds), then how
//! it was found.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::csv::Csv;
use super::html::{Document, Table, caption, command, escape, paragraph};
use super::labels;
use super::run::write_file;
use super::svg::{COLORS, Chart, Marker, Series};
use crate::error::{Error, Result};
use crate::study::CaseResult;
use crate::study::output::StudyReport;
use crate::study::spec::{KindSpec, ObjectiveSpec, Sense, StudySpec};
use crate::study::store::{Layout, Record, read_cases};

/// Most rows of the front table; longer fronts are sampled evenly along the front.
const FRONT_TABLE_ROWS: usize = 40;

/// At most this many designs off the front are drawn in a Pareto chart (the front is always
/// drawn in full); more are thinned to every k-th in case order.
pub const MAX_PLOTTED_OFF_FRONT: usize = 3000;

/// A typed value as JSON, for display.
fn json_of(value: &impl serde::Serialize) -> Value {
    serde_json::to_value(value).unwrap_or(Value::Null)
}

fn text_of(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Null => "–".into(),
        other => other.to_string(),
    }
}

/// What a report needs to name things: the study folder, units and the records by case.
struct Context<'a> {
    dir: &'a Path,
    report: &'a StudyReport,
    spec: &'a StudySpec,
    records: &'a [Record],
    by_case: BTreeMap<u64, &'a Record>,
}

impl<'a> Context<'a> {
    fn new(
        dir: &'a Path,
        report: &'a StudyReport,
        spec: &'a StudySpec,
        records: &'a [Record],
    ) -> Self {
        Self {
            dir,
            report,
            spec,
            records,
            by_case: records.iter().map(|r| (r.case, r)).collect(),
        }
    }

    /// The unit of a study variable.
    fn variable_unit(&self, name: &str) -> String {
        self.spec
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| {
                v.unit
                    .clone()
                    .unwrap_or_else(|| crate::units::of_pointer(&v.path).to_string())
            })
            .unwrap_or_default()
    }

    fn variable_label(&self, name: &str) -> String {
        labels::variable(name, &self.variable_unit(name))
    }

    /// The unit the study recorded for a metric.
    fn metric_unit(&self, name: &str) -> String {
        self.report
            .metrics
            .get(name)
            .map(|m| m.unit.clone())
            .unwrap_or_else(|| crate::units::of_metric(name).to_string())
    }

    fn metric_label(&self, name: &str) -> String {
        labels::metric(name, &self.metric_unit(name))
    }

    /// The stored metric names, in the spec's order (or the records' when it lists none).
    fn metric_names(&self) -> Vec<String> {
        if self.spec.metrics.is_empty() {
            self.report.metrics.keys().cloned().collect()
        } else {
            self.spec.metrics.clone()
        }
    }

    /// Hover text of a stored design.
    fn design_title(&self, record: &Record) -> String {
        let values: Vec<(String, f64, String)> = self
            .spec
            .variables
            .iter()
            .filter_map(|v| {
                Some((
                    v.name.clone(),
                    *record.values.get(&v.name)?,
                    self.variable_unit(&v.name),
                ))
            })
            .collect();
        let metrics = record
            .metrics
            .iter()
            .map(|(m, v)| (m.clone(), (*v, self.metric_unit(m))))
            .collect();
        labels::design(
            record.case,
            record.name.as_deref(),
            record.status.name(),
            &values,
            &metrics,
        )
    }

    /// The command that re-simulates case `n` with its full outputs.
    fn case_command(&self, n: u64) -> String {
        case_command(self.dir, n)
    }

    /// One row per design: case, variables, metrics (numbers to 4 significant digits).
    fn design_table(&self, records: &[&Record], metrics: &[String]) -> Table {
        let mut header = vec!["case".to_string()];
        header.extend(
            self.spec
                .variables
                .iter()
                .map(|v| self.variable_label(&v.name)),
        );
        header.extend(metrics.iter().map(|m| self.metric_label(m)));
        let rows = records
            .iter()
            .map(|r| {
                let mut row = vec![r.case.to_string()];
                row.extend(self.spec.variables.iter().map(|v| {
                    r.values
                        .get(&v.name)
                        .map_or("–".into(), |x| labels::num(*x))
                }));
                row.extend(metrics.iter().map(|m| {
                    r.metrics
                        .get(m)
                        .copied()
                        .flatten()
                        .map_or("–".into(), labels::num)
                }));
                row
            })
            .collect();
        Table { header, rows }
    }
}

/// `pushrod case DIR N --out DIR/case_N`: re-simulate case N of the study in `dir` with its
/// full outputs (time series, metrics, charts).
pub fn case_command(dir: &Path, n: u64) -> String {
    let d = dir.display().to_string();
    let quoted = if d.contains([' ', '\'', '"']) {
        format!("'{}'", d.replace('\'', "'\\''"))
    } else {
        d
    };
    format!("pushrod case {quoted} {n} --out {quoted}/case_{n}")
}

/// A bound in words: `max roll [deg] ≤ 8`.
fn bound_text(label: &str, min: Option<f64>, max: Option<f64>) -> String {
    match (min, max) {
        (Some(lo), Some(hi)) => format!("{} ≤ {label} ≤ {}", labels::num(lo), labels::num(hi)),
        (Some(lo), None) => format!("{label} ≥ {}", labels::num(lo)),
        (None, Some(hi)) => format!("{label} ≤ {}", labels::num(hi)),
        _ => label.to_string(),
    }
}

fn sense_word(sense: Sense) -> &'static str {
    match sense {
        Sense::Minimize => "minimize",
        Sense::Maximize => "maximize",
    }
}

/// The question the study asks, in one sentence.
fn question(ctx: &Context) -> String {
    let spec = ctx.spec;
    let vars: Vec<String> = spec
        .variables
        .iter()
        .map(|v| ctx.variable_label(&v.name))
        .collect();
    let objectives: Vec<String> = spec
        .objectives
        .iter()
        .map(|o| format!("{} {}", sense_word(o.sense), labels::readable(&o.metric)))
        .collect();
    let constraints: Vec<String> = spec
        .constraints
        .iter()
        .map(|c| bound_text(&ctx.metric_label(&c.metric), c.min, c.max))
        .collect();
    let subject = if constraints.is_empty() {
        String::new()
    } else {
        format!(", subject to {}", constraints.join(" and "))
    };
    match spec.kind {
        KindSpec::MinVsa | KindSpec::Threshold => {
            let m = ctx
                .report
                .min_vsa
                .as_ref()
                .or(ctx.report.threshold.as_ref());
            let (find, sym) = threshold_words(m);
            let get = |k: &str| m.and_then(|m| m.get(k)).cloned().unwrap_or(Value::Null);
            let variable = text_of(&get("variable"));
            let metric = text_of(&get("metric"));
            let grid: Vec<String> = spec
                .variables
                .iter()
                .filter(|v| v.name != variable)
                .map(|v| ctx.variable_label(&v.name))
                .collect();
            format!(
                "For each {}: what is the {find} {} in {} … {} that keeps {} {sym} {} (the run \
                 completing)?",
                if grid.is_empty() {
                    "design".to_string()
                } else {
                    grid.join(" × ")
                },
                ctx.variable_label(&variable),
                labels::num(get("min").as_f64().unwrap_or(f64::NAN)),
                labels::num(get("max").as_f64().unwrap_or(f64::NAN)),
                ctx.metric_label(&metric),
                labels::num(get("target").as_f64().unwrap_or(f64::NAN)),
            )
        }
        _ if objectives.len() >= 2 => format!(
            "Over {} ({} designs{}): which designs {}? The answer is the Pareto front, the \
             designs no other design beats in every objective{subject}.",
            vars.join(", "),
            ctx.report.cases,
            if spec.kind == KindSpec::Pareto {
                ", an NSGA-II search"
            } else {
                ""
            },
            objectives.join(" and "),
        ),
        _ if objectives.len() == 1 => format!(
            "Over {} ({} designs): which design does {}{subject}?",
            vars.join(", "),
            ctx.report.cases,
            objectives[0],
        ),
        _ => format!(
            "How do {} vary over {} ({} designs){subject}?",
            ctx.metric_names()
                .iter()
                .map(|m| labels::readable(m))
                .collect::<Vec<_>>()
                .join(", "),
            vars.join(", "),
            ctx.report.cases,
        ),
    }
}

/// The answer of a study with one objective (or none): the best feasible design of each
/// objective, the constraints, and the metric ranges.
fn best_design_section(doc: &mut Document, ctx: &Context) {
    let report = ctx.report;
    let mut html = String::new();
    let mut md = String::new();
    let metrics = ctx.metric_names();
    let ok = report.counts_by_status.get("ok").copied().unwrap_or(0);
    let _ = writeln!(
        md,
        "{} of {} cases completed (`ok`); {} are feasible (ok and within every constraint).\n",
        ok, report.cases, report.feasible_cases
    );
    html.push_str(&paragraph(md.trim()));
    for o in &report.objectives {
        let label = ctx.metric_label(&o.metric);
        match o.best_feasible_case.and_then(|c| ctx.by_case.get(&c)) {
            Some(best) => {
                let line = format!(
                    "Best feasible design ({} {}): case {}, {} = {}.",
                    sense_word(o.sense),
                    labels::readable(&o.metric),
                    best.case,
                    label,
                    o.best_feasible_value.map_or("–".into(), labels::num)
                );
                let table = ctx.design_table(&[best], &metrics);
                let cmd = ctx.case_command(best.case);
                let _ = write!(
                    html,
                    "<p><strong>{}</strong></p>{}{}{}",
                    escape(&line),
                    table.html(),
                    caption("Re-run this design with its full outputs (time series, charts):"),
                    command(&cmd)
                );
                let _ = writeln!(
                    md,
                    "**{line}**\n\n{}\nRe-run it: `{cmd}`\n",
                    table.markdown()
                );
            }
            None => {
                let line = format!(
                    "No feasible design for {}: no case is ok and within every constraint.",
                    label
                );
                html.push_str(&paragraph(&line));
                let _ = writeln!(md, "{line}\n");
            }
        }
    }
    if !report.constraints.is_empty() {
        let table = Table {
            header: vec!["constraint".into(), "cases meeting it".into(), "of".into()],
            rows: report
                .constraints
                .iter()
                .map(|c| {
                    vec![
                        bound_text(&ctx.metric_label(&c.metric), c.min, c.max),
                        c.satisfied.to_string(),
                        report.cases.to_string(),
                    ]
                })
                .collect(),
        };
        html.push_str(&caption("Constraints:"));
        html.push_str(&table.html());
        let _ = writeln!(md, "Constraints:\n\n{}", table.markdown());
    }
    let ranges = metric_ranges(ctx);
    html.push_str(&caption("Every metric over the cases that have it:"));
    html.push_str(&ranges.html());
    let _ = writeln!(
        md,
        "Every metric over the cases that have it:\n\n{}",
        ranges.markdown()
    );
    let heading = if report.objectives.is_empty() {
        "Answer: the metrics' ranges"
    } else {
        "Answer: the best design"
    };
    doc.section(heading, html, md);
}

/// Min, max (with their cases) and mean of every metric.
fn metric_ranges(ctx: &Context) -> Table {
    let cell = |v: Option<f64>| v.map_or("–".into(), labels::num);
    let case = |c: Option<u64>| c.map_or("–".into(), |c| c.to_string());
    Table {
        header: [
            "metric", "cases", "min", "at case", "max", "at case", "mean",
        ]
        .map(String::from)
        .to_vec(),
        rows: ctx
            .report
            .metrics
            .iter()
            .map(|(name, m)| {
                vec![
                    labels::metric(name, &m.unit),
                    m.count.to_string(),
                    cell(m.min),
                    case(m.min_case),
                    cell(m.max),
                    case(m.max_case),
                    cell(m.mean),
                ]
            })
            .collect(),
    }
}

/// How the study was set up: spec summary, vehicle, variables.
fn summary_section(doc: &mut Document, ctx: &Context) {
    let (report, spec) = (ctx.report, ctx.spec);
    let mut facts = Table {
        header: vec!["item".into(), "value".into()],
        rows: Vec::new(),
    };
    let mut fact = |k: &str, v: String| facts.rows.push(vec![k.to_string(), v]);
    fact("kind", text_of(&json_of(&spec.kind)));
    fact(
        "vehicle",
        match &spec.vehicle {
            Value::String(path) => path.clone(),
            Value::Object(_) => "inline document".into(),
            other => text_of(other),
        },
    );
    fact(
        "objective",
        match &spec.objective {
            None => "vehicle_dlc (double lane change)".into(),
            Some(o) => text_of(&json_of(o)),
        },
    );
    fact("cases", report.cases.to_string());
    if let Some(sampling) = &spec.sampling {
        fact("sampling", text_of(&json_of(sampling)));
    }
    if let Some(seed) = report.seed {
        fact("seed", seed.to_string());
    }
    if let Some(search) = &spec.search {
        fact("search", text_of(&json_of(search)));
    }
    for o in &spec.objectives {
        fact(
            "objective term",
            format!("{} {}", sense_word(o.sense), ctx.metric_label(&o.metric)),
        );
    }
    for c in &spec.constraints {
        fact(
            "constraint",
            bound_text(&ctx.metric_label(&c.metric), c.min, c.max),
        );
    }
    let variables = Table {
        header: vec![
            "variable".into(),
            "JSON pointer".into(),
            "range or values".into(),
        ],
        rows: spec
            .variables
            .iter()
            .map(|v| {
                let range = match (v.min, v.max, &v.values) {
                    (Some(lo), Some(hi), _) => format!("{} … {}", labels::num(lo), labels::num(hi)),
                    (_, _, Some(values)) => values
                        .iter()
                        .map(|x| labels::num(*x))
                        .collect::<Vec<_>>()
                        .join(", "),
                    _ => "–".into(),
                };
                vec![ctx.variable_label(&v.name), v.path.clone(), range]
            })
            .collect(),
    };
    let mut html = facts.html();
    let mut md = facts.markdown();
    if !variables.rows.is_empty() {
        html.push_str(&variables.html());
        md.push('\n');
        md.push_str(&variables.markdown());
    }
    doc.section("How it was found: the study", html, md);
}

fn status_section(doc: &mut Document, ctx: &Context) {
    let counts = Table {
        header: vec!["status".into(), "cases".into()],
        rows: ctx
            .report
            .counts_by_status
            .iter()
            .map(|(k, v)| vec![k.clone(), v.to_string()])
            .collect(),
    };
    let mut html = counts.html();
    let mut md = counts.markdown();
    let failed = &ctx.report.failures_listed[..ctx.report.failures_listed.len().min(20)];
    if !failed.is_empty() {
        let table = Table {
            header: vec!["case".into(), "status".into(), "reason".into()],
            rows: failed
                .iter()
                .map(|f| {
                    vec![
                        f.case.to_string(),
                        f.status.to_string(),
                        f.reason.clone().unwrap_or_default(),
                    ]
                })
                .collect(),
        };
        html.push_str(&caption(
            "Failed cases (first 20): recorded with their reason; they never enter a front.",
        ));
        html.push_str(&table.html());
        md.push_str("\nFailed cases (first 20):\n\n");
        md.push_str(&table.markdown());
    }
    doc.section("Cases by status", html, md);
}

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
struct ParetoRows {
    /// Objective indices of the chart's x and y.
    x_index: usize,
    y_index: usize,
    /// Cases on the feasible front.
    front: Vec<u64>,
    /// Cases off it, sorted by case, and whether each violates a constraint.
    off_front: Vec<(u64, bool)>,
    /// Positions in `off_front` of the designs drawn ([`thinned`]).
    kept: Vec<usize>,
}

/// Read the chart's rows of `pareto.csv` (see [`ParetoRows`]); `None` when the file is
/// absent, the study has fewer than two objectives or a column is missing.
fn pareto_rows(path: &Path, spec: &StudySpec) -> Result<Option<ParetoRows>> {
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
fn pareto_section(doc: &mut Document, ctx: &Context, rows: &ParetoRows) -> Option<String> {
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

fn convergence_section(doc: &mut Document, generations: &Csv) -> Option<()> {
    let g = generations.column("generation")?;
    let h = generations.column("hypervolume")?;
    let points: Vec<(f64, f64)> = generations
        .rows
        .iter()
        .filter_map(|r| Some((Csv::number(r, g)?, Csv::number(r, h)?)))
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
    let table = Table {
        header: generations
            .header
            .iter()
            .map(|h| h.replace('_', " "))
            .collect(),
        rows: generations
            .rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| c.parse::<f64>().map_or(c.clone(), labels::num))
                    .collect()
            })
            .collect(),
    };
    doc.section(
        "How it was found: NSGA-II convergence",
        format!("{}{}", chart.to_svg(), table.html()),
        table.markdown(),
    );
    Some(())
}

/// `least`/`greatest` and `≥`/`≤` of a threshold study's report section.
fn threshold_words(section: Option<&Value>) -> (&'static str, &'static str) {
    let get = |k: &str| section.and_then(|s| s.get(k)).and_then(Value::as_str);
    (
        if get("find") == Some("greatest") {
            "greatest"
        } else {
            "least"
        },
        if get("meets") == Some("at_most") {
            "≤"
        } else {
            "≥"
        },
    )
}

/// What limited the `found` answers of a `min_vsa` study, in words for a chart title.
fn min_vsa_finding(limits: &[String], statuses: &[String]) -> String {
    let mut distinct: Vec<&str> = limits.iter().map(String::as_str).collect();
    distinct.sort_unstable();
    distinct.dedup();
    match distinct.as_slice() {
        [] if statuses.iter().all(|s| s == "met_at_min") => {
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

fn min_vsa_section(
    doc: &mut Document,
    ctx: &Context,
    rows: &Csv,
    samples: Option<&Csv>,
) -> Option<()> {
    let answer_col = rows.column("answer")?;
    let status_col = rows.column("status")?;
    let limited_col = rows.column("limited_by");
    let at_col = rows.column("metric_at_answer");
    let ride_col = rows.column("ride_frequency_hz");
    let sims_col = rows.column("simulations");
    let section = ctx
        .report
        .min_vsa
        .as_ref()
        .or(ctx.report.threshold.as_ref())?;
    let (find, sym) = threshold_words(Some(section));
    let searched = section["variable"]
        .as_str()
        .unwrap_or("searched variable")
        .to_string();
    let metric = section["metric"].as_str().unwrap_or("metric").to_string();
    let target = section["target"].as_f64().unwrap_or(0.0);
    let grid_names: Vec<String> = rows.header[..answer_col].to_vec();
    let searched_label = ctx.variable_label(&searched);
    let searched_unit = ctx.variable_unit(&searched);
    let metric_label = ctx.metric_label(&metric);
    let cell =
        |r: &Vec<String>, c: Option<usize>| c.and_then(|c| r.get(c)).cloned().unwrap_or_default();
    // The record at a row's answer, for its case number.
    let answer_case = |r: &Vec<String>| -> Option<u64> {
        let answer = Csv::number(r, answer_col)?;
        ctx.records
            .iter()
            .find(|rec| {
                rec.values.get(&searched) == Some(&answer)
                    && grid_names
                        .iter()
                        .enumerate()
                        .all(|(j, g)| rec.values.get(g).copied() == Csv::number(r, j))
            })
            .map(|rec| rec.case)
    };
    let status_words = |s: &str| {
        match s {
            "found" => "found",
            "met_at_min" => "met at min",
            "met_at_max" => "met at max",
            "none_in_range" => "none in range",
            "not_monotone" => "not monotone",
            other => other,
        }
        .to_string()
    };
    let mut header: Vec<String> = grid_names.iter().map(|g| ctx.variable_label(g)).collect();
    header.extend([
        format!("{find} {searched_label}"),
        "status".into(),
        "limited by".into(),
        format!("{metric_label} at the answer"),
        "ride frequency [Hz]".into(),
        "simulations".into(),
        "case".into(),
    ]);
    let mut table = Table {
        header,
        rows: Vec::new(),
    };
    let mut found_limits = Vec::new();
    let mut statuses = Vec::new();
    let mut by_status: BTreeMap<String, Points> = BTreeMap::new();
    for r in &rows.rows {
        let status = cell(r, Some(status_col));
        let limited = cell(r, limited_col);
        if status == "found" && !limited.is_empty() {
            found_limits.push(limited.clone());
        }
        statuses.push(status.clone());
        let at = at_col.and_then(|c| Csv::number(r, c));
        let answer = Csv::number(r, answer_col);
        let case = answer_case(r);
        let mut row: Vec<String> = (0..answer_col)
            .map(|j| Csv::number(r, j).map_or(r[j].clone(), labels::num))
            .collect();
        row.extend([
            answer.map_or("–".into(), labels::num),
            status_words(&status),
            if limited.is_empty() {
                let crossings = cell(r, rows.column("crossings"));
                match status.as_str() {
                    "met_at_min" => "nothing (met at the minimum)".into(),
                    "met_at_max" => "nothing (met at the maximum)".into(),
                    "none_in_range" => "not met anywhere in the range".into(),
                    "not_monotone" if !crossings.is_empty() => format!(
                        "met at the minimum, lost again above {}",
                        crossings
                            .split(';')
                            .filter_map(|c| c.parse::<f64>().ok())
                            .map(labels::num)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    _ => "–".into(),
                }
            } else {
                labels::limited_by(&limited)
            },
            at.map_or("–".into(), labels::num),
            ride_col
                .and_then(|c| Csv::number(r, c))
                .map_or("–".into(), labels::num),
            cell(r, sims_col),
            case.map_or("–".into(), |c| c.to_string()),
        ]);
        table.rows.push(row);
        if let (Some(x), Some(a)) = (Csv::number(r, 0), answer) {
            let title = format!(
                "{} = {}: {find} {} = {} ({}){}; {} at the answer {}{}",
                ctx.variable_label(&grid_names[0]),
                labels::num(x),
                searched_label,
                labels::num_unit(a, &searched_unit),
                status_words(&status),
                if limited.is_empty() {
                    String::new()
                } else {
                    format!(", limited by {}", labels::limited_by(&limited))
                },
                labels::readable(&metric),
                at.map_or("–".into(), labels::num),
                case.map_or(String::new(), |c| format!("; case {c}")),
            );
            let entry = by_status.entry(status.clone()).or_default();
            entry.0.push((x, a));
            entry.1.push(title);
        }
    }
    let finding = min_vsa_finding(&found_limits, &statuses);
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
    if answer_col > 0 && !by_status.is_empty() {
        let markers = [
            ("found", Marker::Circle, COLORS[0]),
            ("met_at_min", Marker::Triangle, COLORS[2]),
            ("met_at_max", Marker::Triangle, COLORS[2]),
            ("not_monotone", Marker::Cross, COLORS[1]),
        ];
        let mut series = Vec::new();
        for (status, (points, titles)) in &by_status {
            let (marker, color) = markers
                .iter()
                .find(|m| m.0 == status)
                .map_or((Marker::Cross, COLORS[3]), |m| (m.1, m.2));
            series.push(
                Series::scatter(status_words(status), points.clone(), color, marker)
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
                labels::readable(&searched),
                labels::readable(&metric),
                labels::num(target)
            ),
            subtitle: ctx.spec.name.clone(),
            x_label: ctx.variable_label(&grid_names[0]),
            y_label: format!("{find} {searched_label}"),
            series,
            ..Chart::default()
        };
        html.push_str(&chart.to_svg());
        html.push_str(&caption(
            "Hover over a point for its answer, status, limit and case.",
        ));
    }
    if let Some(case) = rows.rows.iter().find_map(answer_case) {
        let cmd = ctx.case_command(case);
        html.push_str(&caption(
            "Re-run an answer's design with its full outputs (case numbers in the table):",
        ));
        html.push_str(&command(&cmd));
        let _ = writeln!(md, "\nRe-run an answer's design: `{cmd}`");
    }
    doc.section(
        &format!("Answer: the {find} {}", labels::readable(&searched)),
        html,
        md,
    );
    if let Some(samples) = samples {
        samples_section(doc, ctx, rows, samples, &searched, &metric, target);
    }
    Some(())
}

/// Every simulation of the first grid point that has an answer (else the first): the metric
/// against the searched variable.
fn samples_section(
    doc: &mut Document,
    ctx: &Context,
    rows: &Csv,
    samples: &Csv,
    searched: &str,
    metric: &str,
    target: f64,
) {
    let found = rows
        .column("status")
        .and_then(|c| rows.rows.iter().position(|r| r[c] == "found"))
        .unwrap_or(0);
    let of_point: Vec<&Vec<String>> = samples
        .rows
        .iter()
        .filter(|r| r.first() == Some(&found.to_string()))
        .collect();
    let points = |ok: bool| {
        let mut p: Vec<(f64, f64, String)> = of_point
            .iter()
            .filter(|r| (r.get(3).map(String::as_str) == Some("ok")) == ok)
            .filter_map(|r| {
                Some((
                    Csv::number(r, 1)?,
                    Csv::number(r, 2)?,
                    r.get(3).cloned().unwrap_or_default(),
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
    let grid = rows.rows.get(found);
    let label = grid
        .map(|r| {
            format!(
                "{} = {}",
                ctx.variable_label(&rows.header[0]),
                Csv::number(r, 0).map_or(r[0].clone(), labels::num)
            )
        })
        .unwrap_or_default();
    let (ok_points, ok_titles) = points(true);
    let (bad_points, bad_titles) = points(false);
    let chart = Chart {
        title: format!(
            "{} against {} at {label}",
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
        format!("Search at {label}: see report.html for the chart.\n"),
    );
}

/// Read a finished study's `report.json` and its embedded spec.
fn read_report(dir: &Path) -> Result<(StudyReport, StudySpec)> {
    let layout = Layout::at(dir);
    let path = layout.report();
    let file = path.display().to_string();
    let value = crate::json::read_value(&path).map_err(|_| {
        Error::input(
            dir.display().to_string(),
            "",
            "not a finished study folder: report.json is missing or unreadable",
        )
    })?;
    let report: StudyReport = crate::json::from_value(&value, &file)?;
    let spec = spec_of(&report, &file)?;
    Ok((report, spec))
}

/// The typed spec embedded in a study report read from `file`.
fn spec_of(report: &StudyReport, file: &str) -> Result<StudySpec> {
    crate::json::from_value(&report.spec, file)
        .map_err(|e| Error::input(file, format!("/spec{}", e.location), e.message))
}

/// The stored records of the study in `dir` (a search, a `simulate` study), sorted by case,
/// the first of each case.
fn sorted_records(dir: &Path) -> Result<Vec<Record>> {
    read_cases(&Layout::at(dir).evaluations(), |_| true)
}

/// `pushrod report DIR`: re-render a finished study's reports from its stored results. A
/// `simulate` study gets its comparison (figures, `report.md`) again from the stored time
/// series; every other kind gets `report.html` and `report.md`.
pub fn rerender(dir: &Path) -> Result<()> {
    let (_, spec) = read_report(dir)?;
    if spec.kind == KindSpec::Simulate {
        let cases: Vec<(String, CaseResult)> = sorted_records(dir)?
            .iter()
            .map(|r| (r.name.clone().unwrap_or_default(), r.result()))
            .collect();
        let objective = spec.objective.clone().unwrap_or(ObjectiveSpec::VehicleDlc);
        super::compare::write_summary(&objective, &spec.name, &cases, dir)
    } else {
        write_study_report(dir)
    }
}

/// Render `report.html` and `report.md` for the finished study in `dir`.
pub fn write_study_report(dir: &Path) -> Result<()> {
    let (report, spec) = read_report(dir)?;
    render(dir, &report, &spec)
}

/// Render `report.html` and `report.md` of the study in `dir` from its report (not yet
/// committed to `report.json`) and its stored records.
pub fn render_study_report(dir: &Path, report: &StudyReport) -> Result<()> {
    let file = Layout::at(dir).report().display().to_string();
    render(dir, report, &spec_of(report, &file)?)
}

fn render(dir: &Path, report: &StudyReport, spec: &StudySpec) -> Result<()> {
    let layout = Layout::at(dir);
    let (table_file, samples_file) = crate::study::threshold::outputs(spec.kind);
    let min_vsa = Csv::read_optional(&layout.file(table_file))?;
    let pareto = pareto_rows(&layout.file(Layout::PARETO_CSV), spec)?;
    // The records the report names: a search's all (its answers are found among them),
    // otherwise the drawn designs and the best ones, never all the cases of a sweep.
    let records = if min_vsa.is_some() {
        sorted_records(dir)?
    } else {
        let mut wanted: BTreeSet<u64> = report
            .objectives
            .iter()
            .filter_map(|o| o.best_feasible_case)
            .collect();
        if let Some(rows) = &pareto {
            wanted.extend(&rows.front);
            wanted.extend(rows.kept.iter().map(|&i| rows.off_front[i].0));
        }
        read_cases(&layout.evaluations(), |c| wanted.contains(&c))?
    };
    let ctx = Context::new(dir, report, spec, &records);
    let mut doc = Document::new(&question(&ctx));
    if spec.objectives.len() >= 2 && !layout.file(Layout::PARETO_CSV).is_file() {
        return Err(Error::input(
            dir.display().to_string(),
            "",
            format!(
                "expected {} (the study has {} objectives), found none",
                Layout::PARETO_CSV,
                spec.objectives.len()
            ),
        ));
    }
    // The answer first.
    let mut pareto_svg = None;
    if let Some(rows) = &min_vsa {
        let samples = Csv::read_optional(&layout.file(samples_file))?;
        min_vsa_section(&mut doc, &ctx, rows, samples.as_ref());
    } else if let Some(pareto) = &pareto {
        pareto_svg = pareto_section(&mut doc, &ctx, pareto);
    }
    if min_vsa.is_none() && pareto_svg.is_none() {
        best_design_section(&mut doc, &ctx);
    }
    // Then how it was found.
    if let Some(generations) = Csv::read_optional(&layout.file(Layout::GENERATIONS_CSV))? {
        convergence_section(&mut doc, &generations);
    }
    summary_section(&mut doc, &ctx);
    status_section(&mut doc, &ctx);
    if let Some(svg) = pareto_svg {
        write_file(&layout.file(Layout::PARETO_SVG), &svg)?;
    }
    let title = format!("Study report: {}", spec.name);
    write_file(&layout.file(Layout::REPORT_HTML), &doc.html(&title))?;
    write_file(&layout.file(Layout::REPORT_MD), &doc.markdown(&title))
}
