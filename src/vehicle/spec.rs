//! The vehicle file: raw serde structures mirroring the JSON exactly.
//!
//! Every struct denies unknown fields, so a typo fails loudly. Physical parameters have no
//! defaults (a missing one is an error naming its key); numerical settings (`simulation`,
//! steering shape, conventions) have documented defaults. Units are SI unless the key says
//! otherwise (`speed_kph`, `amplitude_deg`). `VehicleModel::from_spec` validates and converts.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::dynamic::spec::{DynamicSpec, ModelKind};
use super::manoeuvre::ManoeuvreSpec;
pub use super::profile::{LaneReturn, ProfileSpec, SineSpec, TableSpec};
use crate::error::InputError;

/// A planar point [y, z] in metres, vehicle frame at the static position (left side).
pub type Point = [f64; 2];

/// The whole vehicle file.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Must be 1.
    pub schema_version: u32,
    /// Which model runs: `quasi_static` (default: the paper's, docs/model.md) or `dynamic`
    /// (docs/model-dynamic.md, with the `dynamic` section).
    #[serde(default, skip_serializing_if = "ModelKind::is_quasi_static")]
    pub model: ModelKind,
    /// Parameters of the dynamic model (read only when `model` is `dynamic`; every key has a
    /// documented default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic: Option<DynamicSpec>,
    /// A label for reports.
    #[serde(default)]
    pub name: String,
    /// Sprung mass of the whole vehicle \[kg\] (paper Table 1: 1400).
    pub sprung_mass_kg: f64,
    /// Front-axle share PT of the sprung mass (paper Table 1: 0.60).
    pub front_share: f64,
    /// Wheelbase L \[m\] (paper Table 1: 2.600).
    pub wheelbase_m: f64,
    /// Vehicle width VW \[m\] (paper Table 1: 1.762); used for the ISO 3888-2 lane widths.
    pub vehicle_width_m: f64,
    /// Centre of gravity of the sprung mass.
    pub cg: CgSpec,
    /// Constant forward speed [km/h] (paper: 70).
    pub speed_kph: f64,
    /// Suspension hardpoints of the left side; the right side is their mirror image.
    pub hardpoints: HardpointsSpec,
    /// The suspension spring.
    pub spring: SpringSpec,
    /// The damper.
    pub damper: DamperSpec,
    /// Bump and rebound stops acting on the strut.
    pub bump_stops: BumpStopsSpec,
    /// The tire.
    pub tire: TireSpec,
    /// The variable stiffness actuator.
    pub vsa: VsaSpec,
    /// Mass reference of the ride frequency (eq. 4): `paper` (m_s·PT) or `per_corner`.
    #[serde(default)]
    pub ride_frequency_mass: RideFrequencyMass,
    /// The steering input of the inside (left) tire.
    pub steering: SteeringSpec,
    /// What the vehicle is asked to do (default: `steering`'s profile; see
    /// [`super::manoeuvre`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manoeuvre: Option<ManoeuvreSpec>,
    /// Numerical settings.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Run a critical-speed search instead of one run (see [`super::critical`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical_speed: Option<CriticalSpeedSpec>,
}

/// The entries of a vehicle document that name files relative to the vehicle file's folder
/// (`tire.file`, `dynamic.rear_tire_file`).
pub const FILE_POINTERS: [&str; 2] = ["/tire/file", "/dynamic/rear_tire_file"];

/// Centre of gravity of the sprung mass, in the vehicle frame at the static position.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CgSpec {
    /// Height above the road \[m\]. The paper's "Y = 0.8; Z = 0.3" is ambiguous: 0.80 is the
    /// default reading, 0.30 the alternative (see the README).
    pub height_m: f64,
    /// Lateral offset from the centreline \[m\], positive to the left.
    pub lateral_m: f64,
}

/// Left-side hardpoints [y, z] in metres (docs/model.md).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct HardpointsSpec {
    pub lca_inner: Point,
    pub lca_outer: Point,
    pub uca_inner: Point,
    pub uca_outer: Point,
    pub contact: Point,
    pub pushrod_lca: Point,
    pub pushrod_rocker: Point,
    pub rocker_pivot: Point,
    pub strut_rocker: Point,
    pub strut_chassis: Point,
    pub vsa_rocker: Point,
    pub vsa_chassis: Point,
}

/// The suspension spring.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Rate of the spring itself, along the strut [N/m]; the wheel rate is rate·MR².
    pub rate_n_per_m: f64,
}

/// The damper, on the strut line.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DamperSpec {
    /// Linear damping coefficient along the strut [N·s/m].
    pub coefficient_n_s_per_m: f64,
}

/// Bump (compression) and rebound (extension) stops on the strut.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BumpStopsSpec {
    /// Whether the stops act (the paper's vehicle: off).
    pub enabled: bool,
    /// Strut compression from static at which the bump stop engages \[m\].
    pub compression_gap_m: f64,
    /// Strut extension from static at which the rebound stop engages \[m\].
    pub extension_gap_m: f64,
    /// Linear rate of either stop [N/m].
    pub rate_n_per_m: f64,
}

/// The tire.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Magic Formula property file (.tir), relative to the vehicle file.
    pub file: String,
    /// Radial stiffness K_p [N/m], used in eqs. (3)–(4); the roll-plane linkage treats the
    /// tire as vertically rigid.
    pub vertical_stiffness_n_per_m: f64,
    /// How the right tire uses the file: `mirrored` (default: the right tire is the mirror
    /// image of the left, so conicity-like offsets cancel on a straight run) or `same`.
    #[serde(default)]
    pub right_side: RightTire,
}

/// How the right-side tire relates to the property file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RightTire {
    /// F_right(α, γ) = −F_file(−α, −γ): mounted as the mirror image.
    #[default]
    Mirrored,
    /// The file's characteristic on both sides.
    Same,
}

/// The variable stiffness actuator, "variation of lever length" (paper §5.1).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VsaSpec {
    /// Rate k_v of each VSA spring [N/m].
    pub spring_rate_n_per_m: f64,
    /// Number n of VSA springs (0: no VSA).
    pub springs: f64,
    /// Spring position r on the lever \[m\]: one number for `fixed`, \[r_min, r_max\] for
    /// `switching`.
    pub lever_position_m: LeverPosition,
    /// Output arm ℓ_out \[m\]; K_VSA(r) = n·k_v·(r/ℓ_out)².
    pub lever_length_m: f64,
    /// Speed limit of the linear motor moving the springs [m/s].
    pub motor_speed_m_per_s: f64,
    /// `fixed` or `switching`.
    pub schedule: VsaSchedule,
    /// `switching`: steer magnitude above which the VSA goes stiff \[deg\] (default 0.5).
    #[serde(default = "default_steer_threshold_deg")]
    pub steer_threshold_deg: f64,
}

fn default_steer_threshold_deg() -> f64 {
    0.5
}

/// The lever position: fixed, or a range for switching.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(untagged)]
pub enum LeverPosition {
    /// One position.
    Fixed(f64),
    /// [r_min, r_max].
    Range([f64; 2]),
}

/// VSA settings schedule (docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VsaSchedule {
    /// One lever position for the whole run.
    Fixed,
    /// r_min in a straight line, r_max while steering, moved at the motor speed.
    Switching,
}

/// Mass reference of the ride frequency.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RideFrequencyMass {
    /// m_s·PT, as eq. (4) reads (default).
    #[default]
    Paper,
    /// m_s·PT/2, the sprung mass over one front wheel.
    PerCorner,
}

/// Steering of the inside (left) tire.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringSpec {
    /// The profile.
    pub profile: ProfileSpec,
    /// Straight running before the profile \[s\] (default 0).
    #[serde(default)]
    pub lead_in_s: f64,
    /// Straight running after the profile \[s\] (default 0).
    #[serde(default)]
    pub lead_out_s: f64,
    /// Outside-tire angle rule (default `geometric`).
    #[serde(default)]
    pub ackermann: Ackermann,
}

/// Outside-tire steering rule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ackermann {
    /// cot δ_right = cot δ_left + t/L for both turn directions: the wheel on the inside of
    /// the current turn always steers more (default; consistent with step 2's geometry).
    #[default]
    Geometric,
    /// The brief's literal reading: the formula for δ_i > 0, mirrored as an odd function.
    Odd,
    /// Parallel steer: both tires at the inside tire's angle.
    Parallel,
}

/// Numerical settings, all with documented defaults.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSpec {
    /// Time step \[s\] (default 1 ms); with `exponential_adaptive`, the first and largest step.
    pub dt_s: f64,
    /// Integrator (default `exponential`).
    pub integrator: Integrator,
    /// Simulated time \[s\]; default: lead-in + profile + lead-out.
    pub duration_s: Option<f64>,
    /// Tolerance of the slip-angle root solve \[rad\] (default 1e-10).
    pub slip_tolerance_rad: f64,
    /// `exponential_adaptive` only: the largest local error of a step in the strut lengths
    /// \[m\] (default 1e-4).
    pub tolerance_m: Option<f64>,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            integrator: Integrator::Exponential,
            duration_s: None,
            slip_tolerance_rad: 1e-10,
            tolerance_m: None,
        }
    }
}

/// Time integration of the strut lengths.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Explicit Euler, the paper's scheme (unstable for stiff designs).
    Euler,
    /// Classical fourth-order Runge–Kutta (explicit; unstable for stiff designs).
    Rk4,
    /// Second-order exponential Runge–Kutta (ETD2RK) with the springs, VSA and stops as its
    /// linear part: exact for them, stable at any stiffness (default).
    #[default]
    Exponential,
    /// ETD2RK with error control (quasi-static model): the embedded exponential Euler
    /// solution estimates each step's error in the strut lengths, and the step is the largest
    /// (up to `dt_s`) that keeps it within `tolerance_m`.
    ExponentialAdaptive,
}

/// The vehicle file's `critical_speed` section (the search: `vehicle::critical`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalSpeedSpec {
    /// Lower end of the searched speeds \[km/h\].
    #[serde(default = "default_min_kph")]
    pub min_kph: f64,
    /// Upper end of the searched speeds \[km/h\].
    #[serde(default = "default_max_kph")]
    pub max_kph: f64,
    /// Width of the final bracket \[km/h\].
    #[serde(default = "default_resolution_kph")]
    pub resolution_kph: f64,
}

fn default_min_kph() -> f64 {
    20.0
}
fn default_max_kph() -> f64 {
    100.0
}
fn default_resolution_kph() -> f64 {
    0.1
}

/// Highest searched speed accepted \[km/h\].
const MAX_SPEED_KPH: f64 = 300.0;
/// Equal steps of the critical-speed search's ascending scan (`vehicle::critical`), which
/// bound the resolution.
pub(crate) const SCAN_STEPS: u32 = 8;

impl CriticalSpeedSpec {
    /// The problems of the section, each at its pointer under `/critical_speed`.
    pub fn check(&self, file: &str) -> Vec<InputError> {
        let mut errors = Vec::new();
        let mut fail = |key: &str, message: String| {
            errors.push(InputError::new(
                file,
                format!("/critical_speed/{key}"),
                message,
            ));
        };
        if !(self.min_kph.is_finite() && self.min_kph > 0.0) {
            fail(
                "min_kph",
                format!("expected a speed > 0, found {}", self.min_kph),
            );
        }
        if !(self.max_kph.is_finite()
            && self.max_kph > self.min_kph
            && self.max_kph <= MAX_SPEED_KPH)
        {
            fail(
                "max_kph",
                format!(
                    "expected a speed above min_kph ({}) and at most {MAX_SPEED_KPH}, found {}",
                    self.min_kph, self.max_kph
                ),
            );
        }
        let widest = (self.max_kph - self.min_kph) / f64::from(SCAN_STEPS);
        if !(self.resolution_kph > 0.0 && self.resolution_kph <= widest) {
            fail(
                "resolution_kph",
                format!(
                    "expected a width > 0 and at most (max_kph − min_kph)/{SCAN_STEPS} = \
                     {widest}, found {}",
                    self.resolution_kph
                ),
            );
        }
        errors
    }
}
