//! Comparison of several runs (kind `simulate` studies such as `studies/paper_dlc.json`):
//! the paper's Figures 7–12 for every case, a metrics table and a short Markdown report that
//! says whether the paper's finding is reproduced, and if not, why.

use std::fmt::Write as _;
use std::path::Path;

use super::csv::Csv;
use super::files::{
    DYNAMIC_FIGURES as DYNAMIC_FILES, METRICS_CSV, PAPER_FIGURES, REPORT_HTML, REPORT_MD,
    SUMMARY_MD,
};
use super::run::{create_dir, write_file};
use super::svg::{COLORS, Chart, Marker, Series};
use crate::error::Result;
use crate::fsio;
use crate::study::spec::ObjectiveSpec;
use crate::study::store::RunFiles;
use crate::study::{CaseResult, CaseStatus};

/// The time of the paper's lift event (paper §6) \[s\].
pub const PAPER_LIFT_TIME_S: f64 = 0.52;

/// What the comparison needs of one case.
#[derive(Debug, Clone)]
pub struct CaseSummary {
    /// Case name (also its folder).
    pub name: String,
    /// How the case ended.
    pub status: CaseStatus,
    /// Failure reason, if any.
    pub reason: Option<String>,
    /// Metric values by name.
    pub metrics: std::collections::BTreeMap<String, Option<f64>>,
    /// The lifting tire, if any.
    pub lift_tire: Option<String>,
}

impl CaseSummary {
    pub(super) fn metric(&self, name: &str) -> Option<f64> {
        self.metrics.get(name).copied().flatten()
    }

    /// A dynamic-model case (it has the design's roll mode).
    pub(super) fn is_dynamic(&self) -> bool {
        self.metric("roll_frequency_hz").is_some()
    }
}

/// (file, title, column, y label) of the paper's Figures 7–12.
const FIGURES: [(&str, &str, &str, &str); 6] = [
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
        &super::compare_html::analytic_page(cases, out_dir),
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
    let html = super::compare_html::page(
        all,
        out_dir,
        title,
        &super::compare_html::Parts {
            verdict: &report_markdown(all, title),
            dynamic: &dynamic_md,
            paper_figures: &paper_figures,
            dynamic_figures: &dynamic_figures,
        },
    )?;
    write_file(&out_dir.join(REPORT_HTML), &html)?;
    Ok(())
}

/// (file, title, column, y label) of the dynamic cases' figures.
const DYNAMIC_FIGURES: [(&str, &str, &str, &str); 4] = [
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
            let _ = write!(text, "; {label} {}", super::labels::num(v));
        }
    }
    text
}

/// One chart per (file, title, column, y label) of `figures`, every case a series (the first
/// solid, the others dashed), read from the cases' time series; a time marker if given, and
/// a marker where a run that ended early stopped. Returns (file, SVG) of each.
fn write_figures(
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
                    super::labels::case(&case.name),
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
            .map(|c| format!("{}: {}", super::labels::case(&c.name), c.status))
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

/// The dynamic cases in words and a table: where and when a wheel lifts, how high, and the
/// design's roll and heave modes.
fn dynamic_markdown(cases: &[&CaseSummary], quasi_static: &[&CaseSummary]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "\n## The dynamic vehicle\n");
    let _ = writeln!(
        md,
        "The same steering input drives the dynamic vehicle (chassis lateral, yaw, roll and heave \
         with inertia, compliant unilateral tires, a rear axle, progressive bump stops; see \
         docs/model-dynamic.md). A lifted wheel carries no load and its height is recorded; \
         `lift margin` is the smallest unclipped tire force over its static load (negative once a \
         wheel is off the ground, in proportion to how far). Figures: `{}`–`{}`.\n",
        DYNAMIC_FILES[0], DYNAMIC_FILES[3]
    );
    let columns: [(&str, &str, usize); 11] = [
        ("wheel_lift_margin", "lift margin [-]", 3),
        ("lift_time_s", "first lift [s]", 3),
        ("min_normal_ratio_front_left", "min F_N/F_N0 FL", 3),
        ("max_lift_height_front_left_m", "lift FL [m]", 3),
        ("max_lift_height_front_right_m", "lift FR [m]", 3),
        ("max_lift_height_rear_left_m", "lift RL [m]", 3),
        ("max_lift_height_rear_right_m", "lift RR [m]", 3),
        ("two_wheel_lift", "2-wheel lift", 0),
        ("roll_frequency_hz", "roll mode [Hz]", 3),
        ("roll_damping_ratio", "roll ζ [-]", 3),
        ("ride_frequency_hz", "ride freq. [Hz]", 3),
    ];
    let _ = write!(md, "| case | status | first lifting wheel |");
    for (_, label, _) in columns {
        let _ = write!(md, " {label} |");
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len() + 3));
    for case in cases {
        let _ = write!(
            md,
            "| {} | {} | {} |",
            case.name,
            case.status,
            case.lift_tire.as_deref().unwrap_or("none")
        );
        for (name, _, digits) in columns {
            let _ = write!(md, " {} |", cell(case.metric(name), digits));
        }
        let _ = writeln!(md);
    }
    let lifted: Vec<&str> = cases
        .iter()
        .filter(|c| c.metric("lift_time_s").is_some())
        .map(|c| c.name.as_str())
        .collect();
    let _ = writeln!(md);
    if lifted.len() == cases.len() {
        let _ = writeln!(
            md,
            "In the dynamic vehicle a wheel lifts in every case: roll inertia makes the body \
             overshoot, and the yaw and lateral response build a larger lateral acceleration than \
             the quasi-static turn geometry (peak a_y {} m/s² against at most {} m/s² in the \
             quasi-static cases), so the paper's steering input at this speed is beyond the lift \
             limit of every design here. Designs are compared at equal severity by the critical \
             speed or steer amplitude, not by this margin alone.",
            cell(
                cases
                    .iter()
                    .filter_map(|c| c.metric("peak_ay_mps2"))
                    .reduce(f64::max),
                1
            ),
            cell(
                quasi_static
                    .iter()
                    .filter_map(|c| c.metric("max_abs_ay_mps2"))
                    .reduce(f64::max),
                1
            ),
        );
    } else if !lifted.is_empty() {
        let _ = writeln!(md, "A wheel lifts in: {}.", lifted.join(", "));
    } else {
        let _ = writeln!(md, "No wheel lifts in the dynamic vehicle.");
    }
    let margin = |name: &str| {
        cases.iter().find(|c| c.name == name).and_then(|c| {
            Some((
                c.metric("wheel_lift_margin")?,
                c.metric("ride_frequency_hz")?,
            ))
        })
    };
    if let (Some((vsa, f_vsa)), Some((arb, f_arb))) =
        (margin("dynamic_front_vsa"), margin("dynamic_front_arb"))
    {
        let _ = writeln!(
            md,
            "\nA front anti-roll bar of the VSA's roll stiffness gives nearly the same margin \
             ({} against {} with the VSA) at the soft spring's ride frequency ({} Hz against {} \
             Hz): a fixed VSA is a stiffer spring in heave too, the bar only in roll. The VSA's \
             case rests on switching (soft in a straight line, stiff while steering).",
            cell(Some(arb), 3),
            cell(Some(vsa), 3),
            cell(Some(f_arb), 3),
            cell(Some(f_vsa), 3),
        );
    }
    if let (Some((front, _)), Some((both, _))) = (
        margin("dynamic_front_vsa"),
        margin("dynamic_vsa_both_axles"),
    ) {
        let _ = writeln!(
            md,
            "\nWith the VSA on both axles the margin is {} against {} with the front VSA: the \
             front/rear roll-stiffness split decides which axle transfers the load, and a VSA at \
             the rear moves the lift to the rear wheels.",
            cell(Some(both), 3),
            cell(Some(front), 3),
        );
    }
    md
}

pub(super) const TABLE_METRICS: [(&str, &str); 8] = [
    ("vsa_stiffness_n_per_m", "K_VSA [N/m]"),
    ("wheel_lift_margin", "lift margin [-]"),
    ("min_margin_time_s", "at [s]"),
    ("lift_time_s", "lift time [s]"),
    ("min_normal_force_n", "min F_N [N]"),
    ("max_roll_deg", "max roll [deg]"),
    ("max_abs_ay_mps2", "max a_y [m/s²]"),
    ("ride_frequency_hz", "ride freq. [Hz]"),
];

fn metrics_csv(cases: &[CaseSummary]) -> String {
    let mut out = String::from("case,status");
    for (name, _) in TABLE_METRICS {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for case in cases {
        let _ = write!(out, "{},{}", case.name, case.status);
        for (name, _) in TABLE_METRICS {
            match case.metric(name) {
                Some(v) => {
                    let _ = write!(out, ",{v}");
                }
                None => out.push(','),
            }
        }
        out.push('\n');
    }
    out
}

fn cell(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "–".to_string(), |v| format!("{v:.digits$}"))
}

/// The paper's finding for one pair of cases, in words.
fn verdict(without: &CaseSummary, with: &CaseSummary, others: &[&CaseSummary]) -> String {
    let mut text = String::new();
    let lift_without = without.metric("lift_time_s");
    let lift_with = with.metric("lift_time_s");
    let without_ok = without.status.is_ok();
    let with_ok = with.status.is_ok();
    let reproduced = lift_without.is_some_and(|t| (t - PAPER_LIFT_TIME_S).abs() <= 0.05)
        && lift_with.is_none()
        && with_ok;
    let _ = writeln!(
        text,
        "The paper (§6) finds that without the VSA the tire loses contact at 0.52 s and that with \
         the VSA it keeps contact through the manoeuvre."
    );
    let _ = writeln!(text);
    let describe = |c: &CaseSummary| match (c.metric("lift_time_s"), &c.lift_tire) {
        (Some(t), Some(tire)) => format!("the {tire} tire lifts at {t:.3} s"),
        _ => format!(
            "no tire lifts (smallest normal force {:.0} N, margin {:.3} at {:.3} s)",
            c.metric("min_normal_force_n").unwrap_or(f64::NAN),
            c.metric("wheel_lift_margin").unwrap_or(f64::NAN),
            c.metric("min_margin_time_s").unwrap_or(f64::NAN)
        ),
    };
    let _ = writeln!(text, "- `{}`: {}.", without.name, describe(without));
    if let Some(reason) = &without.reason {
        let _ = writeln!(text, "  The run ended early, {}: {reason}.", without.status);
    }
    let _ = writeln!(text, "- `{}`: {}.", with.name, describe(with));
    if let Some(reason) = &with.reason {
        let _ = writeln!(text, "  The run ended early, {}: {reason}.", with.status);
    }
    for other in others {
        let _ = writeln!(
            text,
            "- `{}` ({}): {}.",
            other.name,
            other.status,
            describe(other)
        );
    }
    let _ = writeln!(text);
    if reproduced {
        let _ = writeln!(text, "**The paper's finding is reproduced.**");
        return text;
    }
    let _ = writeln!(
        text,
        "**The paper's finding is not reproduced as stated.** Why:"
    );
    if !without_ok {
        let _ = writeln!(
            text,
            "- Without the VSA the soft suspension (wheel rate {:.0} N/m, no anti-roll bar) rolls \
             {:.1}° and runs out of linkage travel at {:.3} s, before any tire lifts (reason above). \
             The paper's vehicle has no bump stops (docs/model.md, travel limits); with stops enabled the run \
             continues (the `without_vsa_bump_stops` case, where present).",
            without.metric("wheel_rate_n_per_m").unwrap_or(f64::NAN),
            without.metric("max_roll_deg").unwrap_or(f64::NAN),
            without.metric("min_margin_time_s").unwrap_or(f64::NAN),
        );
    } else if lift_without.is_none() {
        let _ = writeln!(
            text,
            "- Without the VSA no tire lifts: in this quasi-static roll-plane model a_y (at most \
             {:.2} m/s²) is set by the front axle's kinematic turn geometry at the given steer (the \
             tires work below the peak of their curves), and the load transfer it causes, a_y·h/t \
             plus the CG's lateral shift, stays below the static wheel load; roll has no inertia, \
             so it never overshoots.",
            without.metric("max_abs_ay_mps2").unwrap_or(f64::NAN),
        );
    } else if let Some(t) = lift_without {
        let _ = writeln!(
            text,
            "- Without the VSA a tire lifts, but at {t:.3} s rather than 0.52 s."
        );
    }
    if lift_with.is_some() {
        let _ = writeln!(text, "- With the VSA a tire still lifts.");
    }
    if with_ok && lift_with.is_none() {
        let _ = writeln!(
            text,
            "- With the VSA the tires keep contact, as in the paper (smallest normal force {:.0} N \
             at {:.3} s).",
            with.metric("min_normal_force_n").unwrap_or(f64::NAN),
            with.metric("min_margin_time_s").unwrap_or(f64::NAN),
        );
    }
    text
}

fn report_markdown(cases: &[CaseSummary], title: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# {title}\n");
    let _ = writeln!(
        md,
        "Double lane change at constant speed, roll-plane push-rod suspension (Davies statics and \
         kinematics, MF 5.2 tire, argmin slip-angle solve). Inside tire = left (the first turn is \
         to the left). Figures: `fig07`–`fig12` (the paper's Figures 7–12, 0.52 s marked); each \
         case's folder holds its `timeseries.csv`, `metrics.json` and charts. `ride freq.` is \
         eq. (4) of the paper with the vehicle file's mass reading (`paper`: the axle's sprung \
         mass m_s·PT on one wheel's rate, √2 below the axle's heave frequency, where both wheels \
         carry it); the dynamic cases also report the heave frequency per axle.\n"
    );
    let _ = write!(md, "| case | status |");
    for (_, label) in TABLE_METRICS {
        let _ = write!(md, " {label} |");
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "|{}", "---|".repeat(TABLE_METRICS.len() + 2));
    for case in cases {
        let _ = write!(md, "| {} | {} |", case.name, case.status);
        for (name, _) in TABLE_METRICS {
            let digits = match name {
                "vsa_stiffness_n_per_m" | "min_normal_force_n" => 0,
                "wheel_lift_margin" => 4,
                _ => 3,
            };
            let _ = write!(md, " {} |", cell(case.metric(name), digits));
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);
    let find = |name: &str| cases.iter().find(|c| c.name == name);
    if let (Some(without), Some(with)) = (find("without_vsa"), find("with_vsa")) {
        let _ = writeln!(md, "## The paper's finding\n");
        let others: Vec<&CaseSummary> = cases
            .iter()
            .filter(|c| c.name != without.name && c.name != with.name && !c.is_dynamic())
            .collect();
        md.push_str(&verdict(without, with, &others));
        if let (Some(without), Some(with)) = (
            find("paper_reading_without_vsa"),
            find("paper_reading_with_vsa"),
        ) {
            let lift = without.metric("lift_time_s");
            let reproduced = lift.is_some_and(|t| (t - PAPER_LIFT_TIME_S).abs() <= 0.05)
                && with.metric("lift_time_s").is_none()
                && with.status.is_ok();
            let _ = writeln!(
                md,
                "\n**The paper's reading** (`paper_reading_*`: bump stops on and the CG at 0.833 m, \
                 the readings under which this model gives the paper's result): {}",
                if reproduced {
                    format!(
                        "without the VSA the {} tire lifts at {} s, with it no tire lifts \
                         (margin {}). This is how the paper's claim is reproduced; it rests on \
                         readings the paper does not state.",
                        without.lift_tire.as_deref().unwrap_or("–"),
                        cell(lift, 3),
                        cell(with.metric("wheel_lift_margin"), 3)
                    )
                } else {
                    "the paper's result is not reproduced under these readings either.".to_string()
                }
            );
        }
    }
    for case in cases.iter().filter(|c| c.reason.is_some()) {
        let _ = writeln!(
            md,
            "\n`{}` ended early ({}): {}",
            case.name,
            case.status,
            case.reason.as_deref().unwrap_or_default()
        );
    }
    md
}
