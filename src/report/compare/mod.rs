//! Comparison of several runs (kind `simulate` studies such as `studies/paper_dlc.json`):
//! the paper's Figures 7–12 for every case, a metrics table and a short Markdown report that
//! says whether the paper's finding is reproduced, and if not, why.

//!
//! - `cases`: what the comparison knows of each case;
//! - `figures`: the paper's figures and the dynamic figures;
//! - `markdown`: `report.md` and `metrics.csv`;
//! - `html`: `report.html`.

mod cases;
mod figures;
mod html;
mod markdown;

use std::path::Path;

use crate::error::Result;
use crate::fsio;
use crate::report::files::{METRICS_CSV, REPORT_HTML, REPORT_MD, SUMMARY_MD};
use crate::report::run::{create_dir, write_file};
use crate::study::CaseResult;
use crate::study::spec::ObjectiveSpec;
use crate::study::store::RunFiles;
use figures::{DYNAMIC_FIGURES, FIGURES, write_figures};
use markdown::{dynamic_markdown, metrics_csv, report_markdown};

pub use cases::{CaseSummary, PAPER_LIFT_TIME_S};

/// The comparison outputs of a finished `simulate` study in `out_dir`, from its case
/// results and the case folders: for the lane-change objective the paper's figures,
/// `metrics.csv` and `report.md`; for the analytic objective `summary.md`.
pub fn write_summary(
    objective: &ObjectiveSpec,
    title: &str,
    cases: &[(String, CaseResult)],
    out_dir: &Path,
) -> Result<()> {
    match objective {
        ObjectiveSpec::VehicleDlc => {
            let summaries: Vec<CaseSummary> = cases
                .iter()
                .map(|(name, result)| {
                    let metrics_file = out_dir.join(name).join(RunFiles::METRICS);
                    let lift_tire = crate::json::read_value(&metrics_file)
                        .ok()
                        .and_then(|v| v.pointer("/metrics/lift_tire").cloned())
                        .and_then(|v| v.as_str().map(str::to_string));
                    CaseSummary {
                        name: name.clone(),
                        status: result.status,
                        reason: result.reason.clone(),
                        metrics: result.metrics.clone(),
                        lift_tire,
                    }
                })
                .collect();
            write_comparison(&summaries, out_dir, title)
        }
        ObjectiveSpec::AnalyticTest(_) => write_analytic_summary(cases, out_dir),
    }
}

/// `summary.md` and `report.html` of an analytic `simulate` study: one row per case.
fn write_analytic_summary(cases: &[(String, CaseResult)], out_dir: &Path) -> Result<()> {
    let names: Vec<&str> = cases
        .first()
        .map(|(_, r)| r.metrics.keys().map(String::as_str).collect())
        .unwrap_or_default();
    let mut text = String::from("# analytic_test summary\n\n| case | status |");
    for n in &names {
        text.push_str(&format!(" {n} |"));
    }
    text.push_str("\n|---|---|");
    text.push_str(&"---|".repeat(names.len()));
    text.push('\n');
    for (name, result) in cases {
        text.push_str(&format!("| {name} | {} |", result.status));
        for n in &names {
            match result.metrics.get(*n).copied().flatten() {
                Some(v) => text.push_str(&format!(" {v} |")),
                None => text.push_str(" - |"),
            }
        }
        text.push('\n');
    }
    fsio::write_text(&out_dir.join(SUMMARY_MD), &text)?;
    fsio::write_text(
        &out_dir.join(REPORT_HTML),
        &html::analytic_page(cases, out_dir),
    )
}

/// Write the comparison figures, `metrics.csv`, `report.md` and `report.html` into
/// `out_dir`, reading each case's `timeseries.csv` from `out_dir/<case name>/`.
pub fn write_comparison(cases: &[CaseSummary], out_dir: &Path, title: &str) -> Result<()> {
    create_dir(out_dir)?;
    let all = cases;
    let (dynamic, quasi_static): (Vec<&CaseSummary>, Vec<&CaseSummary>) =
        all.iter().partition(|c| c.is_dynamic());
    let index = |c: &CaseSummary| all.iter().position(|a| a.name == c.name).unwrap_or(0);
    let dynamic_figures = if dynamic.is_empty() {
        Vec::new()
    } else {
        write_figures(&dynamic, &DYNAMIC_FIGURES, None, out_dir, &index)?
    };
    let cases = quasi_static;
    let paper = (PAPER_LIFT_TIME_S, "0.52 s (paper)".to_string());
    let paper_figures = if cases.is_empty() {
        Vec::new()
    } else {
        write_figures(&cases, &FIGURES, Some(paper), out_dir, &index)?
    };
    write_file(&out_dir.join(METRICS_CSV), &metrics_csv(all))?;
    let mut md = report_markdown(all, title);
    let dynamic_md = if dynamic.is_empty() {
        String::new()
    } else {
        dynamic_markdown(&dynamic, &cases)
    };
    md.push_str(&dynamic_md);
    write_file(&out_dir.join(REPORT_MD), &md)?;
    let html = html::page(
        all,
        out_dir,
        title,
        &html::Parts {
            verdict: &report_markdown(all, title),
            dynamic: &dynamic_md,
            paper_figures: &paper_figures,
            dynamic_figures: &dynamic_figures,
        },
    )?;
    write_file(&out_dir.join(REPORT_HTML), &html)?;
    Ok(())
}
