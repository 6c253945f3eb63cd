//! What the comparison of a `simulate` study knows of each case, and the metrics its
//! tables show.

use crate::study::CaseStatus;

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
    pub(crate) fn metric(&self, name: &str) -> Option<f64> {
        self.metrics.get(name).copied().flatten()
    }

    /// A dynamic-model case (it has the design's roll mode).
    pub(crate) fn is_dynamic(&self) -> bool {
        self.metric("roll_frequency_hz").is_some()
    }
}

/// The metrics of the comparison's tables: (metric, column label).
pub(crate) const TABLE_METRICS: [(&str, &str); 8] = [
    ("vsa_stiffness_n_per_m", "K_VSA [N/m]"),
    ("wheel_lift_margin", "lift margin [-]"),
    ("min_margin_time_s", "at [s]"),
    ("lift_time_s", "lift time [s]"),
    ("min_normal_force_n", "min F_N [N]"),
    ("max_roll_deg", "max roll [deg]"),
    ("max_abs_ay_mps2", "max a_y [m/s²]"),
    ("ride_frequency_hz", "ride freq. [Hz]"),
];
