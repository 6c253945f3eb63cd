//! The study spec file as written by the user: plain serde structs that mirror the JSON.
//!
//! Every struct denies unknown fields (a typo must fail loudly). Nothing here is checked
//! beyond what serde checks; `validate` turns a [`StudySpec`] into a resolved `Study`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A study spec (`schema_version: 1`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Must be 1.
    pub schema_version: u32,
    /// Study name: letters, digits, `-`, `_` (it names the output folder).
    pub name: String,
    /// What evaluates a case; absent means the double lane change (`vehicle_dlc`).
    #[serde(default)]
    pub objective: Option<ObjectiveSpec>,
    /// The base document: a path relative to the spec file, or an inline object. Kept
    /// untyped here so a wrong kind gets a clear message from `validate`.
    pub vehicle: Value,
    /// What the study does.
    pub kind: KindSpec,
    /// Design variables (sweeps and searches).
    #[serde(default)]
    pub variables: Vec<VariableSpec>,
    /// How the variables are sampled (sweeps).
    #[serde(default)]
    pub sampling: Option<SamplingSpec>,
    /// Metrics to store; empty means every metric of the objective.
    #[serde(default)]
    pub metrics: Vec<String>,
    /// Metrics to optimise, with their sense (reported; searched by the `min_vsa`, `threshold` and `pareto` kinds).
    #[serde(default)]
    pub objectives: Vec<ObjectiveTermSpec>,
    /// Hypervolume reference point, one value per objective in the objectives' own units
    /// (default: see `study::search`).
    #[serde(default)]
    pub reference: Option<Vec<f64>>,
    /// Bounds on metrics that a feasible case satisfies.
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
    /// Named cases (kind `simulate`).
    #[serde(default)]
    pub cases: Vec<CaseSpec>,
    /// Search settings of kinds `min_vsa`, `threshold` and `pareto`, kept as an object here: each kind
    /// reads it into its typed settings (`threshold::Settings`, the NSGA-II settings), and
    /// `validate` does so before anything runs.
    #[serde(default)]
    pub search: Option<serde_json::Map<String, Value>>,
}

/// The objective choice: `"vehicle_dlc"` or `{"analytic_test": {...}}`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectiveSpec {
    /// The ISO 3888-2 double lane change of the vehicle document (provided by `vehicle`).
    VehicleDlc,
    /// The built-in closed-form test function (see `objective::AnalyticTest`).
    AnalyticTest(AnalyticTestSpec),
}

/// Settings of the analytic test objective.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AnalyticTestSpec {
    /// Sleep this long in each evaluation (ms), to imitate an expensive objective.
    #[serde(default)]
    pub delay_ms: u64,
}

/// Study kinds.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum KindSpec {
    /// Evaluate the named `cases` and write their full outputs.
    Simulate,
    /// Evaluate every sampled point of the variables.
    Sweep,
    /// Least VSA stiffness that keeps the wheels down (`study::threshold`).
    MinVsa,
    /// Least or greatest value of one variable for which a metric meets a target
    /// (`study::threshold`).
    Threshold,
    /// Multi-objective search with NSGA-II (`study::pareto_kind`).
    Pareto,
}

/// One design variable: a number of the base document addressed by a JSON pointer, either a
/// range (`min`, `max`) or a list of `values`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    /// Column name (letters, digits, `-`, `_`), unique in the study.
    pub name: String,
    /// JSON pointer into the base document; must address a number.
    pub path: String,
    /// Lower bound of a range.
    #[serde(default)]
    pub min: Option<f64>,
    /// Upper bound of a range.
    #[serde(default)]
    pub max: Option<f64>,
    /// Explicit values (an axis of their own).
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    /// Unit shown in the CSV header; default: read from the pointer's key suffix
    /// (`_n_per_m` → `N/m`, `_m` → `m`, …).
    #[serde(default)]
    pub unit: Option<String>,
}

/// Sampling plan, tagged by `method`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum SamplingSpec {
    /// Full factorial: each range variable takes `counts[name]` evenly spaced values
    /// (min + i·step), each values-list variable its listed values.
    Grid {
        /// Number of levels of each range variable.
        #[serde(default)]
        counts: BTreeMap<String, u64>,
    },
    /// Explicit design points: every variable lists `values`, all lists have one length,
    /// case i takes the i-th entry of each.
    Values,
    /// Latin hypercube of `samples` points.
    Lhs {
        /// Number of points.
        samples: u64,
        /// Random seed (echoed in the report).
        seed: u64,
    },
    /// Sobol sequence (Joe–Kuo direction numbers) of `samples` points.
    Sobol {
        /// Number of points.
        samples: u64,
        /// Seed of a random digital shift; absent: the plain sequence, skipping its first
        /// point (the origin).
        #[serde(default)]
        seed: Option<u64>,
    },
}

/// One optimisation objective.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveTermSpec {
    /// Metric name.
    pub metric: String,
    /// Direction.
    pub sense: Sense,
}

/// Minimise or maximise.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    /// Smaller is better.
    Minimize,
    /// Larger is better.
    Maximize,
}

/// A bound on a metric.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// Metric name.
    pub metric: String,
    /// Lowest allowed value.
    #[serde(default)]
    pub min: Option<f64>,
    /// Highest allowed value.
    #[serde(default)]
    pub max: Option<f64>,
}

/// One named case of a `simulate` study.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Case name (letters, digits, `-`, `_`): it names the case's output folder.
    pub name: String,
    /// Entries to replace: JSON pointer → new value.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}
