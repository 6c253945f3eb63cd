//! Units read from names: every file key, metric and time-series column carries its unit as
//! a suffix (`rate_n_per_m`, `ride_frequency_hz`, `ay_mps2`). This table is the one place that
//! maps a suffix to the unit printed in CSV headers and charts.
//!
//! The first matching suffix wins, so longer suffixes come before the shorter ones they end
//! with (`_n_s_per_m` before `_n_per_m` before `_m`).

/// (suffix, unit), most specific first.
const SUFFIXES: &[(&str, &str)] = &[
    ("_n_s_per_m", "N·s/m"),
    ("_ns_per_m", "N·s/m"),
    ("_nm_s_per_rad", "N·m·s/rad"),
    ("_nm_per_rad", "N·m/rad"),
    ("_n_per_m3", "N/m³"),
    ("_n_per_m", "N/m"),
    ("_m_per_s", "m/s"),
    ("_kg_m2", "kg·m²"),
    ("_mps2", "m/s^2"),
    ("_mps", "m/s"),
    ("_deg_s", "deg/s"),
    ("_rad_s", "rad/s"),
    ("_per_m", "1/m"),
    ("_kph", "km/h"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_hz", "Hz"),
    ("_kg", "kg"),
    ("_mm", "mm"),
    ("_steps", "1"),
    ("_n", "N"),
    ("_m", "m"),
    ("_s", "s"),
];

/// The unit of a name from its suffix (`rate_n_per_m` → `N/m`), or `None` when the name has
/// no unit suffix (ratios, counts and flags are dimensionless).
pub fn of_name(name: &str) -> Option<&'static str> {
    SUFFIXES
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|&(_, unit)| unit)
}

/// The unit of a metric: its suffix's, or `1` (dimensionless) without one.
pub fn of_metric(name: &str) -> &'static str {
    of_name(name).unwrap_or("1")
}

/// The unit of the number a JSON pointer addresses in a vehicle document: from its last named
/// key (`/spring/rate_n_per_m` → `N/m`); hardpoint coordinates are metres; empty when unknown.
pub fn of_pointer(pointer: &str) -> &'static str {
    let key = pointer
        .rsplit('/')
        .find(|t| !t.is_empty() && !t.chars().all(|c| c.is_ascii_digit()))
        .unwrap_or("");
    match of_name(key) {
        Some(unit) => unit,
        None if pointer.starts_with("/hardpoints/") => "m",
        None => "",
    }
}

/// `name [unit]`, or the bare name when the unit is empty.
pub fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointers() {
        assert_eq!(of_pointer("/spring/rate_n_per_m"), "N/m");
        assert_eq!(of_pointer("/damper/coefficient_n_s_per_m"), "N·s/m");
        assert_eq!(of_pointer("/hardpoints/pushrod_rocker/0"), "m");
        assert_eq!(of_pointer("/speed_kph"), "km/h");
        assert_eq!(of_pointer("/vsa/springs"), "");
    }

    #[test]
    fn metrics() {
        assert_eq!(of_metric("ride_frequency_hz"), "Hz");
        assert_eq!(of_metric("max_abs_ay_mps2"), "m/s^2");
        assert_eq!(of_metric("least_squares_steps"), "1");
        assert_eq!(of_metric("wheel_lift_margin"), "1");
        assert_eq!(of_metric("min_normal_force_n"), "N");
        assert_eq!(of_metric("lift_time_s"), "s");
        assert_eq!(of_metric("max_closure_error_m"), "m");
        assert_eq!(of_metric("wheel_rate_n_per_m"), "N/m");
    }

    #[test]
    fn columns() {
        assert_eq!(of_name("roll_rate_deg_s"), Some("deg/s"));
        assert_eq!(of_name("strut_rate_left_mps"), Some("m/s"));
        assert_eq!(of_name("curvature_per_m"), Some("1/m"));
        assert_eq!(of_name("lifted_left"), None);
    }
}
