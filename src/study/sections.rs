//! The search kinds' own sections of `report.json`, typed: written by `study::kinds`, read
//! back by `report` (which renders its tables and charts from these rows, never from the CSV
//! files the run wrote alongside).
//!
//! A new kind with a section of its own adds its type here and one field to
//! [`KindSections`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::spec::{DEFAULT_REPORT_AT_ANSWER, Find, Meets};
use crate::nsga2::Nsga2Settings;

/// The sections a search kind adds to `report.json` (flattened into it: each is a top-level
/// key, absent when `None`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KindSections {
    /// Kind `min_vsa`: its settings and one row per grid point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_vsa: Option<ThresholdSection>,
    /// Kind `threshold`: its settings and one row per grid point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<ThresholdSection>,
    /// Kind `pareto`: the NSGA-II settings in use.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nsga2: Option<Nsga2Settings>,
    /// Kind `pareto`: the convergence, one entry per generation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generations: Option<Vec<GenerationRow>>,
}

/// A threshold search (kinds `min_vsa` and `threshold`): the settings in use and the answer
/// at each grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdSection {
    /// Name of the searched variable.
    pub variable: String,
    /// Least or greatest.
    pub find: Find,
    /// The searched range.
    pub min: f64,
    /// The searched range.
    pub max: f64,
    /// The metric that must meet the target.
    pub metric: String,
    /// At least or at most.
    pub meets: Meets,
    /// The target.
    pub target: f64,
    /// Presample points.
    pub presample: usize,
    /// Relative tolerance on the answer.
    pub tolerance: f64,
    /// Iteration cap of each Brent solve.
    pub max_iterations: u64,
    /// Names of the grid variables, in grid order (the last fastest).
    pub grid_variables: Vec<String>,
    /// The second metric reported at each answer (written only when the spec chose another
    /// than the default, `ride_frequency_hz`).
    #[serde(
        default = "default_report_at_answer",
        skip_serializing_if = "is_default_report_at_answer"
    )]
    pub report_at_answer: String,
    /// One row per grid point, in grid order.
    pub rows: Vec<ThresholdRow>,
}

fn default_report_at_answer() -> String {
    DEFAULT_REPORT_AT_ANSWER.into()
}

fn is_default_report_at_answer(name: &String) -> bool {
    name == DEFAULT_REPORT_AT_ANSWER
}

/// The answer of a threshold search at one grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdRow {
    /// Grid point index.
    pub grid_point: u64,
    /// Grid variable values by name.
    pub grid: BTreeMap<String, f64>,
    /// The least (greatest) value meeting the target (None when there is none).
    pub answer: Option<f64>,
    /// How the met region lies in the range.
    pub status: ThresholdStatus,
    /// Every refined crossing in increasing x.
    pub crossings: Vec<f64>,
    /// The metric at the answer.
    pub metric_at_answer: Option<f64>,
    /// The `report_at_answer` metric at the answer, by its name (one entry).
    #[serde(flatten)]
    pub at_answer: BTreeMap<String, Option<f64>>,
    /// Simulations used at this grid point.
    pub simulations: u64,
    /// Simulations of a uniform grid of the same precision.
    pub grid_equivalent: Option<u64>,
    /// What the nearest evaluated design beyond the answer (below it for `least`, above it
    /// for `greatest`) ran into: `lift front_left` (a wheel lifted: the answer is a lift
    /// threshold), `below target` / `above target` (the metric missed the target without a
    /// lift), or a status (`travel_limit`: the linkage toggled; `stroke_limit`, `rollover`).
    /// Empty without an answer inside the range.
    pub limited_by: String,
}

/// Where a threshold search met the target, in the search direction (increasing x for
/// `least`, decreasing for `greatest`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdStatus {
    /// Exactly one crossing, from not met to met.
    Found,
    /// Met nowhere: no answer.
    NoneInRange,
    /// Met at every presample point of a `least` search: the answer is the minimum.
    MetAtMin,
    /// Met at every presample point of a `greatest` search: the answer is the maximum.
    MetAtMax,
    /// Any other pattern: the answer is the starting end when met there, else the first
    /// not-met-to-met crossing.
    NotMonotone,
}

impl ThresholdStatus {
    /// The status as `min_vsa.csv` and `report.json` write it.
    pub fn name(self) -> &'static str {
        match self {
            ThresholdStatus::Found => "found",
            ThresholdStatus::NoneInRange => "none_in_range",
            ThresholdStatus::MetAtMin => "met_at_min",
            ThresholdStatus::MetAtMax => "met_at_max",
            ThresholdStatus::NotMonotone => "not_monotone",
        }
    }

    /// The status in words (`met at min`).
    pub fn words(self) -> String {
        self.name().replace('_', " ")
    }
}

impl std::fmt::Display for ThresholdStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One generation of an NSGA-II search (a line of `generations.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerationRow {
    /// Generation, from 0.
    pub generation: u64,
    /// Cases evaluated up to and including it.
    pub evaluations: u64,
    /// Hypervolume of their front with the final reference point (null beyond 3 objectives).
    pub hypervolume: Option<f64>,
    /// Size of their front.
    pub front_size: u64,
}
