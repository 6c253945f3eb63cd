//! The study report: `report.html` (one self-contained file, inline SVG, no scripts) and
//! `report.md` (the same tables as plain text), rendered from a finished study folder
//! without simulating anything (`pushrod report DIR`).
//!
//! It reads `report.json` (with the search kinds' typed sections) and `evaluations.jsonl`
//! (written by every run) and, with two or more objectives, `pareto.csv`. The page states
//! the question, then the answer (the best design, the front or the thresholds), then how
//! it was found. A `simulate` study gets the comparison of its cases instead
//! (`report::compare`).
//!
//! - `context`: what the sections share (units, labels, the records by case);
//! - `sections`: the question of a sweep or a Pareto search, the best design, the set-up, the
//!   cases by status;
//! - `pareto`: the Pareto front and NSGA-II's convergence;
//! - `threshold`: the answers of a threshold search.

mod context;
mod pareto;
mod sections;
mod threshold;

use std::collections::BTreeSet;
use std::path::Path;

use super::files::{PARETO_SVG, REPORT_HTML, REPORT_MD};
use super::html::Document;
use super::run::write_file;
use crate::error::{Error, Result};
use crate::study::output::StudyReport;
use crate::study::spec::{KindSpec, ObjectiveSpec, StudySpec};
use crate::study::store::{Layout, Record, read_cases};
use context::Context;

pub use context::case_command;
pub use pareto::{MAX_PLOTTED_OFF_FRONT, thinned};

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

/// `pushrod report DIR`: re-render a finished study's reports from its stored results.
pub fn rerender(dir: &Path) -> Result<()> {
    let (report, spec) = read_report(dir)?;
    render(dir, &report, &spec)
}

/// Render the reports of the study in `dir` from its report (not yet committed to
/// `report.json`) and its stored records.
pub fn render_study_report(dir: &Path, report: &StudyReport) -> Result<()> {
    let file = Layout::at(dir).report().display().to_string();
    render(dir, report, &spec_of(report, &file)?)
}

/// The reports of each kind (the report's table of kinds): a `simulate` study's comparison
/// of its cases (figures, `report.md`, from the stored time series), any other study's
/// `report.html` and `report.md`.
fn render(dir: &Path, report: &StudyReport, spec: &StudySpec) -> Result<()> {
    match spec.kind {
        KindSpec::Simulate => {
            let cases: Vec<_> = sorted_records(dir)?
                .iter()
                .map(|r| (r.name.clone().unwrap_or_default(), r.result()))
                .collect();
            let objective = spec.objective.clone().unwrap_or(ObjectiveSpec::VehicleDlc);
            super::compare::write_summary(&objective, &spec.name, &cases, dir)
        }
        KindSpec::Sweep | KindSpec::MinVsa | KindSpec::Threshold | KindSpec::Pareto => {
            render_study(dir, report, spec)
        }
    }
}

/// `report.html` and `report.md` of a sweep or a search: the answer of its kind's section
/// (the thresholds of a threshold search, the front of two or more objectives, else the best
/// design), then how it was found.
fn render_study(dir: &Path, report: &StudyReport, spec: &StudySpec) -> Result<()> {
    let layout = Layout::at(dir);
    let thresholds = report
        .kind
        .min_vsa
        .as_ref()
        .or(report.kind.threshold.as_ref());
    let pareto = pareto::pareto_rows(&layout.file(Layout::PARETO_CSV), spec)?;
    // The records the report names: a search's all (its answers are found among them),
    // otherwise the drawn designs and the best ones, never all the cases of a sweep.
    let records = if thresholds.is_some() {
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
    let question = match thresholds {
        Some(section) => threshold::question(&ctx, section),
        None => sections::question(&ctx),
    };
    let mut doc = Document::new(&question);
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
    if let Some(section) = thresholds {
        threshold::answer_section(&mut doc, &ctx, section);
    } else if let Some(pareto) = &pareto {
        pareto_svg = pareto::pareto_section(&mut doc, &ctx, pareto);
    }
    if thresholds.is_none() && pareto_svg.is_none() {
        sections::best_design_section(&mut doc, &ctx);
    }
    // Then how it was found.
    if let Some(generations) = &report.kind.generations {
        pareto::convergence_section(&mut doc, generations);
    }
    sections::summary_section(&mut doc, &ctx);
    sections::status_section(&mut doc, &ctx);
    if let Some(svg) = pareto_svg {
        write_file(&layout.file(PARETO_SVG), &svg)?;
    }
    let title = format!("Study report: {}", spec.name);
    write_file(&layout.file(REPORT_HTML), &doc.html(&title))?;
    write_file(&layout.file(REPORT_MD), &doc.markdown(&title))
}
