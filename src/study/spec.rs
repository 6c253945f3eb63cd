//! The study spec file as written by the user: plain serde structs that mirror the JSON.
//!
//! Every struct denies unknown fields (a typo must fail loudly). Nothing here is checked
//! beyond what serde checks; `validate` turns a [`StudySpec`] into a resolved `Study`.
//! A search kind's settings are here too ([`SearchSpec`]): the schema of a spec names them.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::InputError;
use crate::json::from_value;

/// A study spec (`schema_version: 1`).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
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
    /// Search settings of kinds `min_vsa`, `threshold` ([`ThresholdSearchSpec`]) and `pareto`
    /// ([`Nsga2SearchSpec`]). Which of the two it is depends on `kind`, so the object is kept
    /// as read here and `validate` reads it into the kind's type (every problem at its
    /// `/search/…` pointer); the schema lists both.
    #[serde(default)]
    #[schemars(with = "Option<SearchSpec>")]
    pub search: Option<serde_json::Map<String, Value>>,
}

/// The objective choice: `"vehicle_dlc"` or `{"analytic_test": {...}}`.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectiveSpec {
    /// The ISO 3888-2 double lane change of the vehicle document (provided by `vehicle`).
    VehicleDlc,
    /// The built-in closed-form test function (see `objective::AnalyticTest`).
    AnalyticTest(AnalyticTestSpec),
}

/// Settings of the analytic test objective.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AnalyticTestSpec {
    /// Sleep this long in each evaluation (ms), to imitate an expensive objective.
    #[serde(default)]
    pub delay_ms: u64,
}

/// Study kinds.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum KindSpec {
    /// Evaluate the named `cases` and write their full outputs.
    Simulate,
    /// Evaluate every sampled point of the variables.
    Sweep,
    /// Least VSA stiffness that keeps the wheels down (`study::kinds::threshold`).
    MinVsa,
    /// Least or greatest value of one variable for which a metric meets a target
    /// (`study::kinds::threshold`).
    Threshold,
    /// Multi-objective search with NSGA-II (`study::kinds::pareto`).
    Pareto,
}

impl KindSpec {
    /// Every kind, in the order of the spec's documentation.
    pub const ALL: [KindSpec; 5] = [
        KindSpec::Simulate,
        KindSpec::Sweep,
        KindSpec::MinVsa,
        KindSpec::Threshold,
        KindSpec::Pareto,
    ];

    /// The kind's name in a spec (`min_vsa`).
    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .expect("a unit variant serialises as its name")
    }

    /// Whether the kind is a search, whose cases are made as it runs from its `search`
    /// settings ([`SearchSpec`]).
    pub fn is_search(self) -> bool {
        match self {
            KindSpec::Simulate | KindSpec::Sweep => false,
            KindSpec::MinVsa | KindSpec::Threshold | KindSpec::Pareto => true,
        }
    }
}

/// The search settings of kinds `min_vsa` and `threshold` (see `study::kinds::threshold`).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ThresholdSearchSpec {
    /// The searched variable (a range, min < max); `min_vsa`: default the variable at
    /// `/vsa/spring_rate_n_per_m`, `threshold`: required.
    #[serde(default)]
    pub variable: Option<String>,
    /// Least (default) or greatest value (`threshold` only).
    #[serde(default)]
    pub find: Find,
    /// The metric that must meet the target (a stored metric).
    #[serde(default = "default_threshold_metric")]
    pub metric: String,
    /// How the metric meets the target.
    #[serde(default)]
    pub meets: Meets,
    /// The target (finite).
    #[serde(default)]
    pub target: f64,
    /// Presample points over [min, max], 2 to 1000.
    #[serde(default = "default_presample")]
    pub presample: usize,
    /// Relative tolerance on the answer, in (1e-12, 0.1].
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Iteration cap of each Brent solve, 1 to 1000.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u64,
    /// A second metric reported at each answer (a stored metric when given; the default's
    /// column is empty when it is not stored).
    #[serde(default = "default_report_at_answer")]
    pub report_at_answer: String,
}

/// The metric a threshold search checks when the spec names none.
const DEFAULT_THRESHOLD_METRIC: &str = "wheel_lift_margin";
/// The metric reported at each answer of a threshold search when the spec names none: the
/// ride frequency of the design at the answer, the comfort side of a lift threshold.
pub const DEFAULT_REPORT_AT_ANSWER: &str = "ride_frequency_hz";

fn default_threshold_metric() -> String {
    DEFAULT_THRESHOLD_METRIC.into()
}
fn default_presample() -> usize {
    9
}
fn default_tolerance() -> f64 {
    1e-4
}
fn default_max_iterations() -> u64 {
    100
}
fn default_report_at_answer() -> String {
    DEFAULT_REPORT_AT_ANSWER.into()
}

/// Which end of the met region a threshold search reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Find {
    /// The least value of the variable that meets the target.
    #[default]
    Least,
    /// The greatest value of the variable that meets the target.
    Greatest,
}

impl Find {
    /// `least` or `greatest`.
    pub fn word(self) -> &'static str {
        match self {
            Find::Least => "least",
            Find::Greatest => "greatest",
        }
    }
}

/// How a metric meets the target.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Meets {
    /// metric ≥ target.
    #[default]
    AtLeast,
    /// metric ≤ target.
    AtMost,
}

impl Meets {
    /// `≥` or `≤`.
    pub fn symbol(self) -> &'static str {
        match self {
            Meets::AtLeast => "≥",
            Meets::AtMost => "≤",
        }
    }
}

/// The search settings of kind `pareto` (see `study::kinds::pareto`); an absent setting
/// takes its `Nsga2Settings` default.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Nsga2SearchSpec {
    /// The search method; required.
    #[serde(default)]
    #[schemars(required)]
    pub method: Option<SearchMethod>,
    /// Population size, at least 2.
    #[serde(default)]
    pub population: Option<usize>,
    /// Batches including the initial sample, at least 1.
    #[serde(default)]
    pub generations: Option<usize>,
    /// Seed of every random choice.
    #[serde(default)]
    pub seed: Option<u64>,
    /// SBX crossover probability, in [0, 1].
    #[serde(default)]
    pub crossover_probability: Option<f64>,
    /// SBX distribution index, at least 0.
    #[serde(default)]
    pub crossover_eta: Option<f64>,
    /// Mutation probability of each gene, in [0, 1] (default 1/genes).
    #[serde(default)]
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index, at least 0.
    #[serde(default)]
    pub mutation_eta: Option<f64>,
}

/// The methods of kind `pareto`.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SearchMethod {
    /// NSGA-II (`crate::nsga2`).
    Nsga2,
}

/// The search settings of a search kind, tagged by the spec's `kind` (the `search` object
/// itself names no kind, so [`SearchSpec::read`] reads it as the kind's type; the schema
/// lists the types).
#[derive(Debug, Clone, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum SearchSpec {
    /// Kind `min_vsa`.
    MinVsa(ThresholdSearchSpec),
    /// Kind `threshold`.
    Threshold(ThresholdSearchSpec),
    /// Kind `pareto`.
    Pareto(Nsga2SearchSpec),
}

impl SearchSpec {
    /// The `search` object read as the settings of `kind`; `None` for a kind that plans its
    /// cases and takes no search settings. A problem's location is inside the object.
    pub fn read(
        kind: KindSpec,
        search: &Value,
        file: &str,
    ) -> Option<Result<SearchSpec, InputError>> {
        Some(match kind {
            KindSpec::Simulate | KindSpec::Sweep => return None,
            KindSpec::MinVsa => from_value(search, file).map(SearchSpec::MinVsa),
            KindSpec::Threshold => from_value(search, file).map(SearchSpec::Threshold),
            KindSpec::Pareto => from_value(search, file).map(SearchSpec::Pareto),
        })
    }
}

/// One design variable: a number of the base document addressed by a JSON pointer, either a
/// range (`min`, `max`) or a list of `values`.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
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
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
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
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveTermSpec {
    /// Metric name.
    pub metric: String,
    /// Direction.
    pub sense: Sense,
}

/// Minimise or maximise.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    /// Smaller is better.
    Minimize,
    /// Larger is better.
    Maximize,
}

/// A bound on a metric.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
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
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Case name (letters, digits, `-`, `_`): it names the case's output folder.
    pub name: String,
    /// Entries to replace: JSON pointer → new value.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}
