//! The JSON mechanism file (issue 2): plain serde structs that mirror the file exactly.
//!
//! File (plane coordinates x, y; rotation axis z; SI units; the first body is the ground; the
//! pose in the file is the current pose):
//! - `bodies`: names; `couplings`: `{name, tail, head, type, at, direction, freedoms}` with
//!   `type` one of `revolute` (`at`), `prismatic` (`at`, `direction`), `composite`
//!   (`freedoms`: list of `{type, at, direction}` in series from the tail);
//! - `inputs`: primary freedom magnitudes by coupling name (rad/s or m/s; a list for a
//!   composite, `null` where a freedom is not primary);
//! - `actuators`: couplings whose freedom carries an unknown effort (`"name"`, or
//!   `"name/k"` for freedom k of a composite); `known`: given active efforts by the same keys;
//! - `loads`: `{name, body, moment}` or `{name, body, force, at}`; `points`: `{name, body, at}`;
//! - `redundancy`: `min_actuator_effort` (default), `min_all_actions`, `constrained_qp`;
//!   `actuator_bounds`: key → `[lower, upper]`, `unilateral`: constraint keys (`"name/k"`,
//!   constraint k of a coupling) that must be ≥ 0, `friction`: `{freedom, normal, mu}`
//!   (an unknown tangential action on `freedom` with |F_T| ≤ μ·F_normal), all for
//!   `constrained_qp`; `tree`: optional branch names.
//!
//! The type names appear in serde's messages ("expected struct CouplingEntry"), so renaming
//! one changes the error text of a broken file.

use std::collections::BTreeMap;

use serde::Deserialize;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileSpec {
    pub(crate) bodies: Vec<String>,
    pub(crate) couplings: Vec<CouplingEntry>,
    #[serde(default)]
    pub(crate) inputs: BTreeMap<String, InputEntry>,
    #[serde(default)]
    pub(crate) actuators: Vec<String>,
    #[serde(default)]
    pub(crate) known: BTreeMap<String, f64>,
    #[serde(default)]
    pub(crate) loads: Vec<LoadEntry>,
    #[serde(default)]
    pub(crate) points: Vec<PointEntry>,
    #[serde(default)]
    pub(crate) redundancy: RedundancyEntry,
    #[serde(default)]
    pub(crate) actuator_bounds: BTreeMap<String, [f64; 2]>,
    #[serde(default)]
    pub(crate) unilateral: Vec<String>,
    #[serde(default)]
    pub(crate) friction: Vec<FrictionEntry>,
    #[serde(default)]
    pub(crate) tree: Option<Vec<String>>,
}

/// A friction contact: `freedom` carries the tangential action, `normal` names the passive
/// constraint carrying the normal force, `mu` is the friction coefficient (–).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FrictionEntry {
    pub(crate) freedom: String,
    pub(crate) normal: String,
    pub(crate) mu: f64,
}

/// Coupling or freedom type.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Kind {
    Revolute,
    Prismatic,
    Composite,
}

/// A coupling: `at` (m) and `direction` for a revolute or prismatic, `freedoms` for a
/// composite.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CouplingEntry {
    pub(crate) name: String,
    pub(crate) tail: String,
    pub(crate) head: String,
    #[serde(rename = "type")]
    pub(crate) kind: Kind,
    pub(crate) at: Option<[f64; 2]>,
    pub(crate) direction: Option<[f64; 2]>,
    pub(crate) freedoms: Option<Vec<FreedomEntry>>,
}

/// One freedom of a composite coupling, in series from the tail.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FreedomEntry {
    #[serde(rename = "type")]
    pub(crate) kind: Kind,
    pub(crate) at: [f64; 2],
    pub(crate) direction: Option<[f64; 2]>,
}

/// Input magnitudes of one coupling (rad/s or m/s): a number, or a list for a composite with
/// `null` where a freedom is not primary.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum InputEntry {
    One(f64),
    Many(Vec<Option<f64>>),
}

/// An external load: a `moment` (N·m) alone, or a `force` (N) with its point `at` (m).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LoadEntry {
    pub(crate) name: String,
    pub(crate) body: String,
    pub(crate) moment: Option<f64>,
    pub(crate) force: Option<[f64; 2]>,
    pub(crate) at: Option<[f64; 2]>,
}

/// A named point of a body (m) whose velocity is reported.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PointEntry {
    pub(crate) name: String,
    pub(crate) body: String,
    pub(crate) at: [f64; 2],
}

/// The resolution rule of a statically indeterminate system.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub(crate) enum RedundancyEntry {
    #[default]
    MinActuatorEffort,
    MinAllActions,
    ConstrainedQp,
}
