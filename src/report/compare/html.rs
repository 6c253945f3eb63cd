//! `report.html` of a `simulate` study: the question, the answer (the cases' metrics and
//! whether the paper's finding is reproduced), the paper's figures, the dynamic vehicle,
//! and one section per case with the command that re-runs it and its charts (the track
//! figures of a driven track among them).

use std::fmt::Write as _;
use std::path::Path;

use super::cases::{CaseSummary, TABLE_METRICS};
use crate::error::Result;
use crate::report::html::{Document, Table, caption, command, escape, from_markdown, paragraph};
use crate::report::labels;
use crate::report::run::RUN_CHARTS;
use crate::study::CaseResult;

/// What the comparison already rendered, for the page.
pub struct Parts<'a> {
    /// `report.md`'s comparison text (intro, table, the paper's finding).
    pub verdict: &'a str,
    /// The dynamic vehicle's section of `report.md` (may be empty).
    pub dynamic: &'a str,
    /// (file, SVG) of the paper's figures.
    pub paper_figures: &'a [(String, String)],
    /// (file, SVG) of the dynamic figures.
    pub dynamic_figures: &'a [(String, String)],
}

/// Track figures, shown open in a case's section.
const TRACK_CHARTS: [&str; 4] = [
    "track.svg",
    "track_steer.svg",
    "track_ay.svg",
    "track_wheel_loads.svg",
];

/// The text of `md` after the line `heading` (up to the next `## ` heading), if present.
fn section_of<'a>(md: &'a str, heading: &str) -> Option<&'a str> {
    let start = md.find(heading)? + heading.len();
    let rest = &md[start..];
    Some(match rest.find("\n## ") {
        Some(end) => &rest[..end],
        None => rest,
    })
}

/// What one case does, in one line: whether and when a tire lifts, the smallest margin, and
/// how the run ended.
fn case_line(i: usize, c: &CaseSummary) -> String {
    let num = |m: &str| c.metric(m).map_or("–".into(), labels::num);
    let mut line = match (&c.lift_tire, c.metric("lift_time_s")) {
        (Some(tire), Some(t)) => format!(
            "{i}: {}: the {tire} tire lifts at {} s",
            labels::case(&c.name),
            labels::num(t)
        ),
        _ => format!(
            "{i}: {}: no tire lifts (smallest lift margin {} at {} s)",
            labels::case(&c.name),
            num("wheel_lift_margin"),
            num("min_margin_time_s")
        ),
    };
    let _ = write!(line, "; max roll {} deg", num("max_roll_deg"));
    if !c.status.is_ok() {
        let _ = write!(line, "; the run ended early ({})", c.status);
    }
    line.push('.');
    line
}

/// The metrics of every case, numbers to 4 significant digits.
fn metrics_table(cases: &[CaseSummary]) -> Table {
    let mut header = vec!["case".to_string(), "status".into()];
    header.extend(TABLE_METRICS.iter().map(|(_, label)| label.to_string()));
    Table {
        header,
        rows: cases
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let mut row = vec![
                    format!("{i}: {}", labels::case(&c.name)),
                    c.status.to_string(),
                ];
                row.extend(
                    TABLE_METRICS
                        .iter()
                        .map(|(m, _)| c.metric(m).map_or("–".into(), labels::num)),
                );
                row
            })
            .collect(),
    }
}

/// The page.
pub fn page(cases: &[CaseSummary], out_dir: &Path, title: &str, parts: &Parts) -> Result<String> {
    let question = format!(
        "What does each of the {} cases do in the double lane change: does a tire lift, when, \
         and how far does the body roll? The paper's finding to check: without the VSA a tire \
         loses contact at 0.52 s, with the VSA the tires keep contact.",
        cases.len()
    );
    let mut doc = Document::new(&question);
    // The answer: metrics and the verdict.
    let table = metrics_table(cases);
    let mut html = match section_of(parts.verdict, "## The paper's finding\n") {
        Some(verdict) => from_markdown(verdict),
        None => {
            let mut html = String::from("<ul>");
            for (i, c) in cases.iter().enumerate() {
                let _ = write!(html, "<li>{}</li>", escape(&case_line(i, c)));
            }
            html.push_str("</ul>");
            html.push_str(&paragraph(
                "(The cases do not include the pair without_vsa and with_vsa, so the paper's \
                 finding is not judged here.)",
            ));
            html
        }
    };
    html.push_str(&caption("Every case (numbers to 4 significant digits):"));
    html.push_str(&table.html());
    doc.section(
        "Answer: the cases and the paper's finding",
        html,
        table.markdown(),
    );
    if !parts.paper_figures.is_empty() {
        let mut html = caption(
            "The quasi-static cases: the paper's Figures 7–12, 0.52 s marked. Figures 7–9 show \
             the left tire (the inside of the first turn), Figures 10–12 the right tire, on \
             which the paper's lift at 0.52 s occurs. A square marks where a run that ended \
             early stopped. Hover over a line for its case and metrics.",
        );
        for (_, svg) in parts.paper_figures {
            html.push_str(svg);
        }
        doc.section("The paper's figures 7–12", html, String::new());
    }
    if !parts.dynamic.trim().is_empty() || !parts.dynamic_figures.is_empty() {
        let body = parts
            .dynamic
            .trim_start()
            .strip_prefix("## The dynamic vehicle")
            .unwrap_or(parts.dynamic);
        let mut html = from_markdown(body);
        for (_, svg) in parts.dynamic_figures {
            html.push_str(svg);
        }
        doc.section("The dynamic vehicle", html, String::new());
    }
    // How it was found: the model in words, then every case.
    let intro: String = parts
        .verdict
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with('|'))
        .collect::<Vec<_>>()
        .join("\n");
    doc.section(
        "How it was found: the model",
        from_markdown(&intro),
        String::new(),
    );
    for (i, case) in cases.iter().enumerate() {
        doc.section(
            &format!("Case {i}: {}", labels::case(&case.name)),
            case_html(i, case, out_dir)?,
            String::new(),
        );
    }
    Ok(doc.html(&format!("Study report: {title}")))
}

/// `report.html` of an analytic `simulate` study (the closed-form test objective): every
/// case's status and metrics, and the command that re-runs one.
pub fn analytic_page(cases: &[(String, CaseResult)], out_dir: &Path) -> String {
    let names: Vec<String> = cases
        .first()
        .map(|(_, r)| r.metrics.keys().cloned().collect())
        .unwrap_or_default();
    let mut header = vec!["case".to_string(), "status".into()];
    header.extend(names.iter().map(|n| labels::metric(n, "1")));
    let table = Table {
        header,
        rows: cases
            .iter()
            .enumerate()
            .map(|(i, (name, r))| {
                let mut row = vec![format!("{i}: {}", labels::case(name)), r.status.to_string()];
                row.extend(names.iter().map(|n| {
                    r.metrics
                        .get(n)
                        .copied()
                        .flatten()
                        .map_or("–".into(), labels::num)
                }));
                row
            })
            .collect(),
    };
    let mut doc = Document::new(&format!(
        "What does the closed-form test objective give for each of the {} named cases?",
        cases.len()
    ));
    let mut html = table.html();
    html.push_str(&caption(
        "Re-run a case (here the first) with its full outputs:",
    ));
    let dir = out_dir.display();
    html.push_str(&command(&format!(
        "pushrod case {dir} 0 --out {dir}/case_0"
    )));
    doc.section("Answer: the cases", html, table.markdown());
    doc.html("Study report: analytic_test cases")
}

/// One case: status, where its files are, the commands, its charts.
fn case_html(i: usize, case: &CaseSummary, out_dir: &Path) -> Result<String> {
    let mut html = String::new();
    let mut line = format!("Folder {}/, status {}", case.name, case.status);
    if let Some(reason) = &case.reason {
        let _ = write!(line, ": {reason}");
    }
    if let Some(tire) = &case.lift_tire {
        let _ = write!(
            line,
            "; the {tire} tire lifts at {} s",
            case.metric("lift_time_s").map_or("–".into(), labels::num)
        );
    }
    line.push('.');
    html.push_str(&paragraph(&line));
    let dir = out_dir.display().to_string();
    html.push_str(&caption(
        "Re-run this case with its full outputs, or write its vehicle document:",
    ));
    html.push_str(&command(&format!(
        "pushrod case {dir} {i} --out {dir}/case_{i}\npushrod case {dir} {i} --export {}.json",
        case.name
    )));
    let folder = out_dir.join(&case.name);
    let read = |file: &str| -> Result<Option<String>> {
        let path = folder.join(file);
        if path.is_file() {
            crate::json::read_text(&path).map(Some)
        } else {
            Ok(None)
        }
    };
    for file in TRACK_CHARTS {
        if let Some(svg) = read(file)? {
            html.push_str(&svg);
        }
    }
    let mut others = String::new();
    let mut count = 0;
    for file in RUN_CHARTS.iter().filter(|f| !TRACK_CHARTS.contains(f)) {
        if let Some(svg) = read(file)? {
            others.push_str(&svg);
            count += 1;
        }
    }
    if count > 0 {
        let _ = write!(
            html,
            "<details><summary>The case's {count} charts ({})</summary>{others}</details>",
            escape(&format!("{}/*.svg", case.name))
        );
    }
    Ok(html)
}
