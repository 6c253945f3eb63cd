//! Words for what the reports show: readable names with units for metrics, variables and
//! cases (`ride_frequency_hz` → `ride frequency [Hz]`), numbers to about four significant
//! digits, what limited a `min_vsa` answer, and hover text for a plotted design.

use std::collections::BTreeMap;

use crate::units;

/// A metric or column name without its unit suffix, underscores as spaces
/// (`ride_frequency_hz` → `ride frequency`; a name without a suffix keeps every word).
pub fn readable(name: &str) -> String {
    let unit = units::of_name(name);
    // The shortest `_…` suffix that gives the name its unit is the unit suffix.
    let stem = match unit {
        Some(unit) => name
            .char_indices()
            .rev()
            .filter(|&(i, c)| c == '_' && i > 0)
            .map(|(i, _)| i)
            .find(|&i| units::of_name(&name[i..]) == Some(unit))
            .map_or(name, |i| &name[..i]),
        None => name,
    };
    stem.replace('_', " ")
}

/// `name [unit]` for an axis or a table header; a dimensionless unit (`1` or empty) is
/// written `[-]`.
pub fn with_unit(name: &str, unit: &str) -> String {
    let unit = if unit.is_empty() || unit == "1" {
        "-"
    } else {
        unit
    };
    format!("{name} [{unit}]")
}

/// A metric's label with its unit (`ride_frequency_hz` with `Hz` → `ride frequency [Hz]`);
/// `unit` is the one the study recorded (`report.json`), or the name's suffix when empty.
pub fn metric(name: &str, unit: &str) -> String {
    let unit = if unit.is_empty() {
        units::of_metric(name)
    } else {
        unit
    };
    with_unit(&readable(name), unit)
}

/// A study variable's label: its name in words and the unit of the number it addresses.
pub fn variable(name: &str, unit: &str) -> String {
    with_unit(&name.replace('_', " "), unit)
}

/// A case name as a legend label (`without_vsa_bump_stops` → `without vsa bump stops`).
pub fn case(name: &str) -> String {
    name.replace('_', " ")
}

/// A number to about four significant digits (integers up to 10⁶ in full, very small or
/// large values in scientific notation).
pub fn num(value: f64) -> String {
    if !value.is_finite() {
        return "–".into();
    }
    if value == 0.0 {
        return "0".into();
    }
    let a = value.abs();
    if !(1e-3..1e7).contains(&a) {
        let s = format!("{value:.3e}");
        return s;
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{value:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A number with its unit (`13760 N/m`), or the bare number when dimensionless.
pub fn num_unit(value: f64, unit: &str) -> String {
    if unit.is_empty() || unit == "1" {
        num(value)
    } else {
        format!("{} {unit}", num(value))
    }
}

/// What the nearest design beyond a threshold answer ran into (`Row::limited_by` in
/// `study::threshold`), in words.
pub fn limited_by(code: &str) -> String {
    match code {
        "" => String::new(),
        "travel_limit" => "linkage toggle (travel_limit)".into(),
        "stroke_limit" => "strut stroke limit (stroke_limit)".into(),
        "rollover" => "rollover".into(),
        "below target" => "below target, no lift".into(),
        "above target" => "above target, no lift".into(),
        "lift" => "tire lift".into(),
        other => match other.strip_prefix("lift ") {
            Some(wheel) => format!("lift of the {} wheel", wheel.replace('_', " ")),
            None => format!("status {other}"),
        },
    }
}

/// Hover text of one design: `case N (name): status; variables; metrics`, each value with
/// its unit.
pub fn design(
    case: u64,
    name: Option<&str>,
    status: &str,
    values: &[(String, f64, String)],
    metrics: &BTreeMap<String, (Option<f64>, String)>,
) -> String {
    let mut text = format!("case {case}");
    if let Some(name) = name {
        text.push_str(&format!(" ({})", self::case(name)));
    }
    text.push_str(&format!(": {status}"));
    let vars: Vec<String> = values
        .iter()
        .map(|(n, v, u)| format!("{} = {}", n.replace('_', " "), num_unit(*v, u)))
        .collect();
    if !vars.is_empty() {
        text.push_str("; ");
        text.push_str(&vars.join(", "));
    }
    let ms: Vec<String> = metrics
        .iter()
        .filter_map(|(m, (v, u))| Some(format!("{} = {}", readable(m), num_unit((*v)?, u))))
        .collect();
    if !ms.is_empty() {
        text.push_str("; ");
        text.push_str(&ms.join(", "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_lose_their_unit_suffix() {
        assert_eq!(metric("ride_frequency_hz", "Hz"), "ride frequency [Hz]");
        assert_eq!(metric("wheel_lift_margin", "1"), "wheel lift margin [-]");
        assert_eq!(metric("vsa_stiffness_n_per_m", ""), "vsa stiffness [N/m]");
        assert_eq!(readable("damping_n_s_per_m"), "damping");
        assert_eq!(readable("max_abs_ay_mps2"), "max abs ay");
        assert_eq!(readable("lift_time_s"), "lift time");
    }

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(0.037337832), "0.03734");
        assert_eq!(num(1.0246388), "1.025");
        assert_eq!(num(13763.43), "13763");
        assert_eq!(num(2.75e-6), "2.750e-6");
        assert_eq!(num(-7.55), "-7.55");
        assert_eq!(num(0.0), "0");
    }

    #[test]
    fn limits_in_words() {
        assert_eq!(
            limited_by("lift rear_right"),
            "lift of the rear right wheel"
        );
        assert!(limited_by("travel_limit").contains("linkage toggle"));
    }
}
