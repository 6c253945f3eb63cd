//! The study report: `report.html` (one self-contained file, inline SVG, no scripts) and
//! `report.md` (the same tables as plain text), rendered from a finished study folder
//! without simulating anything (`pushrod report DIR`).
//!
//! It reads `report.json` and `evaluations.jsonl` (written by every run) and, when present,
//! `pareto.csv`, `generations.csv`, `min_vsa.csv` and `min_vsa_samples.csv`.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::csv::Csv;
use super::run::write_file;
use super::svg::{COLORS, Chart, Marker, Series};
use crate::error::{Error, Result};
use crate::study::CaseResult;
use crate::study::output::StudyReport;
use crate::study::spec::{KindSpec, ObjectiveSpec, StudySpec};
use crate::study::store::{Layout, Record, read_records};

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Most rows of the front table; longer fronts are sampled evenly along the front.
const FRONT_TABLE_ROWS: usize = 40;

/// A simple table: header and rows, rendered to HTML and Markdown alike.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn html(&self) -> String {
        let mut out = String::from("<table><thead><tr>");
        for h in &self.header {
            let _ = write!(out, "<th>{}</th>", html_escape(h));
        }
        out.push_str("</tr></thead><tbody>");
        for row in &self.rows {
            out.push_str("<tr>");
            for c in row {
                let _ = write!(out, "<td>{}</td>", html_escape(c));
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table>\n");
        out
    }

    fn markdown(&self) -> String {
        let mut out = format!("| {} |\n", self.header.join(" | "));
        out.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for row in &self.rows {
            out.push_str(&format!("| {} |\n", row.join(" | ")));
        }
        out
    }
}

/// The report being assembled: sections of (heading, HTML body, Markdown body).
#[derive(Default)]
struct Document {
    sections: Vec<(String, String, String)>,
}

impl Document {
    fn section(&mut self, heading: &str, html: String, markdown: String) {
        self.sections.push((heading.to_string(), html, markdown));
    }

    fn html(&self, title: &str) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
             <style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}}\
             table{{border-collapse:collapse;margin:0.5em 0 1.5em}}td,th{{border:1px solid #ccc;\
             padding:3px 8px;text-align:right}}th{{background:#f3f3f3}}code{{background:#f5f5f5}}\
             h2{{border-bottom:1px solid #ddd;padding-bottom:3px}}</style></head><body>\n<h1>{}</h1>\n",
            html_escape(title),
            html_escape(title)
        );
        for (heading, html, _) in &self.sections {
            let _ = write!(out, "<h2>{}</h2>\n{html}\n", html_escape(heading));
        }
        out.push_str("</body></html>\n");
        out
    }

    fn markdown(&self, title: &str) -> String {
        let mut out = format!("# {title}\n\n");
        for (heading, _, md) in &self.sections {
            let _ = write!(out, "## {heading}\n\n{md}\n");
        }
        out
    }
}

fn fmt(value: f64) -> String {
    if value == 0.0 {
        "0".into()
    } else if value.abs() >= 1e4 || value.abs() < 1e-3 {
        format!("{value:.4e}")
    } else {
        format!("{value:.4}")
    }
}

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

/// What was studied: spec summary, vehicle, variables.
fn summary_section(doc: &mut Document, report: &StudyReport, spec: &StudySpec) {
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
            format!("{} {}", text_of(&json_of(&o.sense)), o.metric),
        );
    }
    for c in &spec.constraints {
        let bound = match (c.min, c.max) {
            (Some(lo), Some(hi)) => format!("{lo} ≤ {} ≤ {hi}", c.metric),
            (Some(lo), None) => format!("{} ≥ {lo}", c.metric),
            (None, Some(hi)) => format!("{} ≤ {hi}", c.metric),
            _ => c.metric.clone(),
        };
        fact("constraint", bound);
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
                    (Some(lo), Some(hi), _) => format!("{lo} … {hi}"),
                    (_, _, Some(values)) => values
                        .iter()
                        .map(f64::to_string)
                        .collect::<Vec<_>>()
                        .join(", "),
                    _ => "–".into(),
                };
                vec![v.name.clone(), v.path.clone(), range]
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
    doc.section("What was studied", html, md);
}

fn status_section(doc: &mut Document, report: &StudyReport, records: &[Record]) {
    let counts = Table {
        header: vec!["status".into(), "cases".into()],
        rows: report
            .counts_by_status
            .iter()
            .map(|(k, v)| vec![k.clone(), v.to_string()])
            .collect(),
    };
    let mut html = counts.html();
    let mut md = counts.markdown();
    let failed: Vec<&Record> = records
        .iter()
        .filter(|r| !r.status.is_ok())
        .take(20)
        .collect();
    if !failed.is_empty() {
        let table = Table {
            header: vec!["case".into(), "status".into(), "reason".into()],
            rows: failed
                .iter()
                .map(|r| {
                    vec![
                        r.case.to_string(),
                        r.status.to_string(),
                        r.reason.clone().unwrap_or_default(),
                    ]
                })
                .collect(),
        };
        html.push_str(
            "<p>Failed cases (first 20): recorded with their reason; they never enter a front.</p>",
        );
        html.push_str(&table.html());
        md.push_str("\nFailed cases (first 20):\n\n");
        md.push_str(&table.markdown());
    }
    doc.section("Cases by status", html, md);
}

/// The Pareto section from `pareto.csv` (columns: case, variables…, objectives…, violation,
/// rank, on_front) and the evaluations.
fn pareto_section(
    doc: &mut Document,
    report: &StudyReport,
    spec: &StudySpec,
    records: &[Record],
    pareto: &Csv,
) -> Option<String> {
    let objectives: Vec<(String, String)> = spec
        .objectives
        .iter()
        .map(|o| (o.metric.clone(), text_of(&json_of(&o.sense))))
        .collect();
    if objectives.len() < 2 {
        return None;
    }
    let violation = pareto.column("violation")?;
    let on_front = pareto.column("on_front")?;
    let first_objective = violation - objectives.len();
    // The wheel-lift margin (y) against the ride frequency (x) when both are objectives;
    // otherwise the first objective against the second.
    let position = |metric: &str| objectives.iter().position(|(m, _)| m == metric);
    let (y_index, x_index) = match (position("wheel_lift_margin"), position("ride_frequency_hz")) {
        (Some(y), Some(x)) => (y, x),
        _ => (0, 1),
    };
    let (y_col, x_col) = (first_objective + y_index, first_objective + x_index);
    let point = |row: &Vec<String>| Some((Csv::number(row, x_col)?, Csv::number(row, y_col)?));
    let mut front = Vec::new();
    let mut dominated = Vec::new();
    let mut infeasible = Vec::new();
    for row in &pareto.rows {
        let Some(p) = point(row) else { continue };
        if Csv::number(row, violation).unwrap_or(0.0) > 0.0 {
            infeasible.push(p);
        } else if row.get(on_front).map(String::as_str) == Some("1")
            || row.get(on_front).map(String::as_str) == Some("true")
        {
            front.push((p, row));
        } else {
            dominated.push(p);
        }
    }
    front.sort_by(|a, b| a.0.0.total_cmp(&b.0.0));
    let failed: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| !r.status.is_ok())
        .filter_map(|r| {
            Some((
                r.metrics.get(&objectives[x_index].0).copied().flatten()?,
                r.metrics.get(&objectives[y_index].0).copied().flatten()?,
            ))
        })
        .collect();
    let chart = Chart {
        title: format!(
            "Pareto set: {} vs {}",
            objectives[y_index].0, objectives[x_index].0
        ),
        x_label: format!("{} ({})", pareto.header[x_col], objectives[x_index].1),
        y_label: format!("{} ({})", pareto.header[y_col], objectives[y_index].1),
        series: vec![
            Series::scatter("dominated", dominated, "#b0b0b0", Marker::Circle),
            Series::scatter(
                "infeasible (constraint)",
                infeasible,
                COLORS[4],
                Marker::Cross,
            ),
            Series::scatter(
                "failed run (up to its end)",
                failed,
                COLORS[1],
                Marker::Triangle,
            ),
            Series::line(
                "Pareto front",
                front.iter().map(|f| f.0).collect(),
                COLORS[0],
            )
            .with_markers(),
        ],
        ..Chart::default()
    };
    let section = report.pareto.as_ref()?;
    let mut html = chart.to_svg();
    let mut md = "![Pareto set](pareto.svg)\n\n".to_string();
    if let Some(h) = section.hypervolume {
        let line = format!(
            "Hypervolume of the front: {} (reference point {}, in the objectives' own units; \
             maximised objectives negated).",
            fmt(h),
            text_of(&json_of(&section.reference))
        );
        let _ = write!(html, "<p>{}</p>", html_escape(&line));
        let _ = writeln!(md, "{line}\n");
    }
    // A long front is shown by evenly spaced designs along it (both ends included); all of
    // them are in pareto.csv.
    let shown: Vec<usize> = if front.len() <= FRONT_TABLE_ROWS {
        (0..front.len()).collect()
    } else {
        let last = front.len() - 1;
        let mut picks: Vec<usize> = (0..FRONT_TABLE_ROWS)
            .map(|i| i * last / (FRONT_TABLE_ROWS - 1))
            .collect();
        picks.dedup();
        picks
    };
    let table = Table {
        header: pareto.header.clone(),
        rows: shown.iter().map(|&i| front[i].1.clone()).collect(),
    };
    let caption = if shown.len() == front.len() {
        format!(
            "{} designs on the front, sorted by {} (rank column: 0 = front):",
            front.len(),
            pareto.header[x_col]
        )
    } else {
        format!(
            "{} designs on the front, sorted by {}; {} evenly spaced along it are shown \
             (all are in pareto.csv):",
            front.len(),
            pareto.header[x_col],
            shown.len()
        )
    };
    let _ = write!(html, "<p>{}</p>{}", html_escape(&caption), table.html());
    let _ = writeln!(md, "{caption}\n\n{}", table.markdown());
    doc.section("Pareto set", html, md);
    Some(chart.to_svg())
}

fn convergence_section(doc: &mut Document, generations: &Csv) -> Option<()> {
    let g = generations.column("generation")?;
    let h = generations.column("hypervolume")?;
    let points: Vec<(f64, f64)> = generations
        .rows
        .iter()
        .filter_map(|r| Some((Csv::number(r, g)?, Csv::number(r, h)?)))
        .collect();
    let chart = Chart {
        title: "NSGA-II convergence".into(),
        x_label: "generation".into(),
        y_label: "hypervolume of the front".into(),
        series: vec![Series::line("hypervolume", points, COLORS[0]).with_markers()],
        ..Chart::default()
    };
    let table = Table {
        header: generations.header.clone(),
        rows: generations.rows.clone(),
    };
    doc.section(
        "NSGA-II convergence",
        format!("{}{}", chart.to_svg(), table.html()),
        table.markdown(),
    );
    Some(())
}

fn min_vsa_section(
    doc: &mut Document,
    report: &StudyReport,
    rows: &Csv,
    samples: Option<&Csv>,
) -> Option<()> {
    let answer = rows.column("answer")?;
    let mut html = String::new();
    let mut md = String::new();
    let section = report.min_vsa.as_ref()?;
    let searched = section["variable"]
        .as_str()
        .unwrap_or("searched variable")
        .to_string();
    let metric = section["metric"].as_str().unwrap_or("metric").to_string();
    let target = section["target"].as_f64().unwrap_or(0.0);
    if answer > 0 {
        // The first grid variable on the x axis.
        let points: Vec<(f64, f64)> = rows
            .rows
            .iter()
            .filter_map(|r| Some((Csv::number(r, 0)?, Csv::number(r, answer)?)))
            .collect();
        let chart = Chart {
            title: format!("Minimum {searched} for {metric} ≥ {target}"),
            x_label: rows.header[0].clone(),
            y_label: format!("minimum {searched}"),
            series: vec![Series::line("minimum", points, COLORS[0]).with_markers()],
            ..Chart::default()
        };
        html.push_str(&chart.to_svg());
    }
    if let Some(samples) = samples {
        // Every simulation of the first grid point that has an answer (else the first).
        let found = rows
            .column("status")
            .and_then(|c| rows.rows.iter().position(|r| r[c] == "found"))
            .unwrap_or(0)
            .to_string();
        let of_point: Vec<&Vec<String>> = samples
            .rows
            .iter()
            .filter(|r| r.first() == Some(&found))
            .collect();
        let points = |ok: bool| {
            let mut p: Vec<(f64, f64)> = of_point
                .iter()
                .filter(|r| (r.get(3).map(String::as_str) == Some("ok")) == ok)
                .filter_map(|r| Some((Csv::number(r, 1)?, Csv::number(r, 2)?)))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            p
        };
        let grid = rows.rows.get(found.parse::<usize>().unwrap_or(0));
        let label = grid
            .map(|r| format!("{} = {}", rows.header[0], r[0]))
            .unwrap_or_default();
        let chart = Chart {
            title: format!("{metric} against {searched} ({label})"),
            x_label: searched.clone(),
            y_label: metric.clone(),
            series: vec![
                Series::line("completed runs", points(true), COLORS[2]).with_markers(),
                Series::scatter(
                    "ended early (counts as below target)",
                    points(false),
                    COLORS[1],
                    Marker::Triangle,
                ),
            ],
            horizontal_markers: vec![(target, format!("target {target}"))],
            ..Chart::default()
        };
        html.push_str(&chart.to_svg());
    }
    let table = Table {
        header: rows.header.clone(),
        rows: rows.rows.clone(),
    };
    html.push_str(&table.html());
    md.push_str(&table.markdown());
    doc.section("Minimum VSA stiffness", html, md);
    Some(())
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

/// The stored records of the study in `dir`, sorted by case.
fn sorted_records(dir: &Path) -> Result<Vec<Record>> {
    let layout = Layout::at(dir);
    let (mut records, _) = read_records(&layout.evaluations())?;
    records.sort_by_key(|r| r.case);
    Ok(records)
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
    let records = sorted_records(dir)?;
    let mut doc = Document::default();
    summary_section(&mut doc, report, spec);
    status_section(&mut doc, report, &records);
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
    if let Some(pareto) = Csv::read_optional(&layout.file(Layout::PARETO_CSV))?
        && let Some(svg) = pareto_section(&mut doc, report, spec, &records, &pareto)
    {
        write_file(&layout.file(Layout::PARETO_SVG), &svg)?;
    }
    if let Some(generations) = Csv::read_optional(&layout.file(Layout::GENERATIONS_CSV))? {
        convergence_section(&mut doc, &generations);
    }
    if let Some(rows) = Csv::read_optional(&layout.file(Layout::MIN_VSA_CSV))? {
        let samples = Csv::read_optional(&layout.file(Layout::MIN_VSA_SAMPLES_CSV))?;
        min_vsa_section(&mut doc, report, &rows, samples.as_ref());
    }
    let title = format!("Study report: {}", spec.name);
    write_file(&layout.file(Layout::REPORT_HTML), &doc.html(&title))?;
    write_file(&layout.file(Layout::REPORT_MD), &doc.markdown(&title))
}
