//! The sections of every study report but the answers of the kinds: the question of a sweep
//! or a Pareto search, the best design of a study with one objective (or none), how the
//! study was set up, and its cases by status.

use std::fmt::Write as _;

use serde_json::Value;

use super::context::{Context, bound_text, json_of, sense_word, text_of};
use crate::report::html::{Document, Table, caption, command, escape, paragraph};
use crate::report::labels;

/// The question a sweep or a Pareto search asks, in one sentence (a threshold search asks
/// its own, `threshold::question`).
pub(super) fn question(ctx: &Context) -> String {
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
    match objectives.len() {
        2.. => format!(
            "Over {} ({} designs{}): which designs {}? The answer is the Pareto front, the \
             designs no other design beats in every objective{subject}.",
            vars.join(", "),
            ctx.report.cases,
            if ctx.report.kind.nsga2.is_some() {
                ", an NSGA-II search"
            } else {
                ""
            },
            objectives.join(" and "),
        ),
        1 => format!(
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
pub(super) fn best_design_section(doc: &mut Document, ctx: &Context) {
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
pub(super) fn summary_section(doc: &mut Document, ctx: &Context) {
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

/// The cases by status, and the first failed ones with their reason.
pub(super) fn status_section(doc: &mut Document, ctx: &Context) {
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
