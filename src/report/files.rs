//! The files the reports write into a study's folder: the report's own table of names (the
//! study's are `study::store::Layout` and its kinds'). `pushrod run --force` removes every
//! one of them with the run's own outputs ([`FILES`]).

/// The rendered report (HTML).
pub const REPORT_HTML: &str = "report.html";
/// The rendered report (Markdown).
pub const REPORT_MD: &str = "report.md";
/// The Pareto chart.
pub const PARETO_SVG: &str = "pareto.svg";
/// Summary of an analytic `simulate` study.
pub const SUMMARY_MD: &str = "summary.md";
/// Metrics of the cases of a `simulate` study, one row per case.
pub const METRICS_CSV: &str = "metrics.csv";
/// The paper's Figures 7–12 of a `simulate` study.
pub const PAPER_FIGURES: [&str; 6] = [
    "fig07_normal_force_inside.svg",
    "fig08_lateral_force_inside.svg",
    "fig09_slip_angle_inside.svg",
    "fig10_normal_force_outside.svg",
    "fig11_lateral_force_outside.svg",
    "fig12_slip_angle_outside.svg",
];
/// The dynamic cases' figures of a `simulate` study.
pub const DYNAMIC_FIGURES: [&str; 4] = [
    "fig13_dynamic_normal_force_front_left.svg",
    "fig14_dynamic_normal_force_front_right.svg",
    "fig15_dynamic_normal_force_rear_left.svg",
    "fig16_dynamic_roll.svg",
];

/// Every file above.
pub const FILES: [&str; 15] = [
    REPORT_HTML,
    REPORT_MD,
    PARETO_SVG,
    SUMMARY_MD,
    METRICS_CSV,
    PAPER_FIGURES[0],
    PAPER_FIGURES[1],
    PAPER_FIGURES[2],
    PAPER_FIGURES[3],
    PAPER_FIGURES[4],
    PAPER_FIGURES[5],
    DYNAMIC_FIGURES[0],
    DYNAMIC_FIGURES[1],
    DYNAMIC_FIGURES[2],
    DYNAMIC_FIGURES[3],
];
