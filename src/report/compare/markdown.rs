//! The comparison in words (`report.md`): the metrics table, whether the paper's finding is
//! reproduced and why, the dynamic vehicle; and `metrics.csv`.

use std::fmt::Write as _;

use super::cases::{CaseSummary, PAPER_LIFT_TIME_S, TABLE_METRICS};
use crate::report::files::DYNAMIC_FIGURES;

/// The dynamic cases in words and a table: where and when a wheel lifts, how high, and the
/// design's roll and heave modes.
pub(super) fn dynamic_markdown(cases: &[&CaseSummary], quasi_static: &[&CaseSummary]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "\n## The dynamic vehicle\n");
    let _ = writeln!(
        md,
        "The same steering input drives the dynamic vehicle (chassis lateral, yaw, roll and heave \
         with inertia, compliant unilateral tires, a rear axle, progressive bump stops; see \
         docs/model-dynamic.md). A lifted wheel carries no load and its height is recorded; \
         `lift margin` is the smallest unclipped tire force over its static load (negative once a \
         wheel is off the ground, in proportion to how far). Figures: `{}`–`{}`.\n",
        DYNAMIC_FIGURES[0], DYNAMIC_FIGURES[3]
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

/// `metrics.csv`: one row per case, the table metrics.
pub(super) fn metrics_csv(cases: &[CaseSummary]) -> String {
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

/// `report.md` of the comparison (without the dynamic vehicle's section).
pub(super) fn report_markdown(cases: &[CaseSummary], title: &str) -> String {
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
