//! The `dynamic` section of a vehicle file (docs/model-dynamic.md): raw serde structures.
//!
//! Every key has a default, documented with its unit and its source. The paper (Bernardi,
//! Simas and Vieira, COBEM 2023) gives none of these values; the defaults are typical
//! C-segment values (docs/model-dynamic.md), so every one is marked `[recon]`. The section is
//! read only when the file says `"model": "dynamic"`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which vehicle model a file runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The paper's quasi-static roll-plane model of the front axle (docs/model.md; default).
    #[default]
    QuasiStatic,
    /// The dynamic vehicle of docs/model-dynamic.md: chassis with inertia, four compliant tires.
    Dynamic,
}

impl ModelKind {
    /// Whether this is the default (`quasi_static`), so files without the key stay as they are.
    pub fn is_quasi_static(&self) -> bool {
        *self == ModelKind::QuasiStatic
    }
}

/// Which axles carry the VSA.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VsaAxles {
    /// The push-rod front suspension only (the paper's Figure 6; default).
    #[default]
    Front,
    /// Both axles ("in both suspension systems", paper §1): the rear gets the same wheel rate
    /// K_VSA·MR_VSA² per wheel as the front.
    FrontAndRear,
}

/// The lateral tire law of the dynamic model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralTireModel {
    /// The Magic Formula of the `.tir` file at each wheel's slip, load and inclination
    /// (default).
    #[default]
    MagicFormula,
    /// Linear in slip and load: F_y = (C_α,0/F_N,0)·F_N·α with C_α,0 the Magic Formula's slope
    /// at α = 0, γ = 0 at the static load F_N,0 (an axle's cornering stiffness then does not
    /// change with load transfer); no camber thrust. For tests against the linear yaw–roll
    /// model.
    Linear,
}

/// How the dynamic vehicle gets its lateral acceleration and slip angles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnModel {
    /// Lateral and yaw dynamics from the tire forces (default).
    #[default]
    Dynamic,
    /// Verification mode (`docs/model-dynamic.md` §11): the quasi-static model's kinematic
    /// turn geometry (docs/model.md) imposed on the chassis. a_y = V²·κ with κ
    /// from the front axle's geometric model in turn, the inside slip angle solved so that the
    /// front lateral forces balance the front share of the d'Alembert load, no lateral or yaw
    /// dynamics, lateral forces in the roll plane (no steer projection), and the rear axle
    /// replaced by the front's image (its wrench on the chassis (1 − PT)/PT times the
    /// front's, so the front carries the share PT of every load, as the roll-plane model
    /// implies). With the inertias, the unsprung masses and the relaxation taken to zero and
    /// stiff tires it returns the quasi-static model's run.
    Kinematic,
}

impl TurnModel {
    /// Whether this is the default (`dynamic`), so files without the key stay as they are.
    pub fn is_dynamic(&self) -> bool {
        *self == TurnModel::Dynamic
    }
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// The `dynamic` section: everything the dynamic model needs beyond the paper's vehicle.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicSpec {
    /// Unsprung mass of each front corner (upright, wheel, brake) \[kg\]. Default 40 [recon:
    /// docs/model-dynamic.md].
    pub front_unsprung_mass_kg: f64,
    /// Unsprung mass of each rear wheel \[kg\]. Default 40 [recon: docs/model-dynamic.md].
    pub rear_unsprung_mass_kg: f64,
    /// Height of the wheel centres above the road, where the unsprung d'Alembert loads act
    /// \[m\]. Default 0.30 [recon: docs/model-dynamic.md; 195/65R15 loaded radius ≈ 0.30 m].
    pub wheel_centre_height_m: f64,
    /// Roll inertia of the sprung mass about its CG's x axis \[kg·m²\]. Default 450 [recon:
    /// docs/model-dynamic.md].
    pub roll_inertia_kg_m2: f64,
    /// Yaw inertia of the whole vehicle about its CG \[kg·m²\]. Default 2200 [recon: docs/model-dynamic.md].
    pub yaw_inertia_kg_m2: f64,
    /// Rear track \[m\]. Default 1.45 [recon: docs/model-dynamic.md; Peugeot 307 rear track ≈ 1.45 m].
    pub rear_track_m: f64,
    /// Rear roll centre height above the road \[m\]. Default 0.10 [recon: docs/model-dynamic.md,
    /// twist-beam axle].
    pub rear_roll_centre_height_m: f64,
    /// Roll stiffness of the rear axle's suspension (springs and twist beam, at the body)
    /// \[N·m/rad\]. Default 25 000 [recon: docs/model-dynamic.md]. The part not given by the wheel rate,
    /// K_φr − k_r·t_r²/2, acts as an anti-roll element between the two rear wheels.
    pub rear_roll_stiffness_nm_per_rad: f64,
    /// Roll damping of the rear axle \[N·m·s/rad\]. Default 1200 [recon: docs/model-dynamic.md]. It is
    /// carried by one damper per wheel of c_r = 2·C_φr/t_r² (which is also the rear heave
    /// damping per wheel).
    pub rear_roll_damping_nm_s_per_rad: f64,
    /// Vertical (heave) rate of each rear wheel's suspension [N/m]. Default 25 000 [recon:
    /// docs/model-dynamic.md].
    pub rear_wheel_rate_n_per_m: f64,
    /// Front anti-roll bar: torsion rate k_t of the bar between the two rockers \[N·m/rad\]; its
    /// torque is k_t·(θ_L − θ_R) on the rocker angles. Default 0 (no bar; the paper's vehicle
    /// has none).
    pub front_anti_roll_bar_nm_per_rad: f64,
    /// Rear anti-roll bar: roll stiffness added to the rear axle \[N·m/rad\]. Default 0.
    pub rear_anti_roll_bar_nm_per_rad: f64,
    /// Vertical damping c_p of each tire \[N·s/m\], F_N = max(0, K_p·δ + c_p·δ̇). Default 0
    /// [recon: docs/model-dynamic.md gives 0–200; small against the dampers].
    pub tire_vertical_damping_n_s_per_m: f64,
    /// Lateral relaxation length σ of the tires, σ·α̇′/V + α′ = α \[m\]; 0 turns relaxation off.
    /// Default 0.45 [recon: docs/model-dynamic.md; about 2–3 × the contact half-length of a 205/60R15].
    pub relaxation_length_m: f64,
    /// Magic Formula file of the rear tires, relative to the vehicle file; default: the front
    /// tire's file (`/tire/file`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_tire_file: Option<String>,
    /// The lateral tire law (default `magic_formula`).
    pub lateral_tire_model: LateralTireModel,
    /// Which axles carry the VSA (default `front`).
    pub vsa_axles: VsaAxles,
    /// Progressive bump and rebound stops of the front struts (on by default).
    pub stops: ProgressiveStopsSpec,
    /// Stroke limits of the front struts and the rear suspension travel.
    pub stroke: StrokeSpec,
    /// Initial perturbation of the static state (default none), for free-decay studies.
    pub initial: InitialSpec,
    /// Lateral and yaw dynamics (`dynamic`, default) or the kinematic turn geometry imposed
    /// (`kinematic`, a verification mode; needs `relaxation_length_m` = 0).
    #[serde(skip_serializing_if = "TurnModel::is_dynamic")]
    pub turn: TurnModel,
    /// Share of the sprung mass's inertia in heave, in (0, 1] (its weight is unchanged).
    /// Default 1; another value only with `turn` = `kinematic`, to take the heave inertia to
    /// zero in the quasi-static limit (the quasi-static model has none).
    #[serde(skip_serializing_if = "is_one")]
    pub heave_inertia_scale: f64,
}

impl Default for DynamicSpec {
    fn default() -> Self {
        Self {
            front_unsprung_mass_kg: 40.0,
            rear_unsprung_mass_kg: 40.0,
            wheel_centre_height_m: 0.30,
            roll_inertia_kg_m2: 450.0,
            yaw_inertia_kg_m2: 2200.0,
            rear_track_m: 1.45,
            rear_roll_centre_height_m: 0.10,
            rear_roll_stiffness_nm_per_rad: 25_000.0,
            rear_roll_damping_nm_s_per_rad: 1200.0,
            rear_wheel_rate_n_per_m: 25_000.0,
            front_anti_roll_bar_nm_per_rad: 0.0,
            rear_anti_roll_bar_nm_per_rad: 0.0,
            tire_vertical_damping_n_s_per_m: 0.0,
            relaxation_length_m: 0.45,
            rear_tire_file: None,
            lateral_tire_model: LateralTireModel::MagicFormula,
            vsa_axles: VsaAxles::Front,
            stops: ProgressiveStopsSpec::default(),
            stroke: StrokeSpec::default(),
            initial: InitialSpec::default(),
            turn: TurnModel::Dynamic,
            heave_inertia_scale: 1.0,
        }
    }
}

/// Progressive bump and rebound stops: beyond the gap x > 0, S_stop = k1·x + k3·x³, along
/// each front strut and, with the same gaps and rates, at each rear wheel's travel.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProgressiveStopsSpec {
    /// Whether the stops act. Default true (docs/model-dynamic.md: on in the dynamic vehicle).
    pub enabled: bool,
    /// Strut compression from static at which the bump stop engages \[m\]. Default 0.065
    /// [recon: docs/model-dynamic.md].
    pub bump_gap_m: f64,
    /// Strut extension from static at which the rebound stop engages \[m\]. Default 0.090
    /// [recon: docs/model-dynamic.md].
    pub rebound_gap_m: f64,
    /// Linear rate k1 of either stop [N/m]. Default 60 000 [recon: docs/model-dynamic.md; polyurethane
    /// bump stop].
    pub linear_rate_n_per_m: f64,
    /// Cubic rate k3 of either stop [N/m³]. Default 4e8 [recon: docs/model-dynamic.md].
    pub cubic_rate_n_per_m3: f64,
}

impl Default for ProgressiveStopsSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            bump_gap_m: 0.065,
            rebound_gap_m: 0.090,
            linear_rate_n_per_m: 60_000.0,
            cubic_rate_n_per_m3: 4e8,
        }
    }
}

/// Stroke limits: the strut's own end of travel, distinct from the linkage's geometric
/// toggle. Reaching one ends the run with the status `travel_limit`, reason `stroke limit: …`.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct StrokeSpec {
    /// Largest strut compression from static \[m\]. Default 0.100 [recon: bump gap + 35 mm of
    /// stop compression, below the default linkage's toggle at about 0.12 m].
    pub compression_m: f64,
    /// Largest strut extension from static \[m\]. Default 0.120 [recon: rebound gap + 30 mm].
    pub extension_m: f64,
    /// Largest rear suspension travel from static, either way \[m\]. Default 0.15 [recon: the
    /// stops engage at 65/90 mm].
    pub rear_travel_m: f64,
}

impl Default for StrokeSpec {
    fn default() -> Self {
        Self {
            compression_m: 0.100,
            extension_m: 0.120,
            rear_travel_m: 0.15,
        }
    }
}

/// Initial perturbation of the static, straight-running state.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSpec {
    /// Initial roll angle \[deg\], positive lifting the left side (default 0).
    pub roll_deg: f64,
    /// Initial roll rate \[deg/s\] (default 0).
    pub roll_rate_deg_s: f64,
    /// Initial heave of the chassis from static \[m\], positive up (default 0).
    pub heave_m: f64,
    /// Initial lateral velocity \[m/s\] (default 0).
    pub lateral_velocity_m_per_s: f64,
    /// Initial yaw rate \[rad/s\] (default 0).
    pub yaw_rate_rad_s: f64,
}
