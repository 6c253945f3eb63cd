//! The steering-profile shapes of the vehicle file: the paper's sine and a user table, used by
//! the `steering` section and by the open-loop variants of the `manoeuvre` section (raw serde
//! structures, like `vehicle::spec`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Steering profile shapes (also the open-loop manoeuvres of the `manoeuvre` section).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// The paper's: one full sine for the lane departure, then the return.
    Sine(SineSpec),
    /// A user table of (time \[s\], inside-tire angle \[deg\]), linearly interpolated.
    Table(TableSpec),
}

/// The paper's steering sine: one full sine for the lane departure, then the return.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Peak inside-tire angle \[deg\] (paper: 10.8).
    pub amplitude_deg: f64,
    /// Duration of one full sine \[s\] (paper: 0.7).
    pub period_s: f64,
    /// The lane return: `mirrored` (default) or `repeated`.
    #[serde(default)]
    pub lane_return: LaneReturn,
}

/// A table of (time \[s\], inside-tire angle \[deg\]), linearly interpolated.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Strictly increasing times with their angles.
    pub points: Vec<[f64; 2]>,
}

/// How the lane return follows the lane departure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LaneReturn {
    /// The departure's sine with the opposite sign (returning needs the opposite order).
    #[default]
    Mirrored,
    /// The same sine again, as the paper's words read literally.
    Repeated,
}
