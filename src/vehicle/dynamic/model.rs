//! The resolved, immutable parameters of the dynamic vehicle (SI units), built once from the
//! `dynamic` section of a vehicle file next to the shared [`VehicleModel`].
//!
//! Geometry: the reference point P is on the road under the whole vehicle's CG (sprung plus
//! unsprung masses) at the static position; x forward, y left, z up (ISO 8855). The front
//! axle is a = (m_s·(1 − PT)·L + 2·m_ur·L)/m ahead of P, the rear axle b = L − a behind it,
//! the sprung CG d_x = a − (1 − PT)·L ahead of it.
//!
//! [`VehicleModel`]: crate::vehicle::VehicleModel

use super::spec::{DynamicSpec, LateralTireModel, TurnModel, VsaAxles};
use crate::error::InputError;
use crate::tire::MagicFormula;

/// Progressive stops, resolved.
#[derive(Debug, Clone, Copy)]
pub struct ProgressiveStops {
    /// Compression gap \[m\].
    pub bump_gap_m: f64,
    /// Extension gap \[m\].
    pub rebound_gap_m: f64,
    /// k1 [N/m].
    pub k1: f64,
    /// k3 [N/m³].
    pub k3: f64,
}

impl ProgressiveStops {
    /// Stop force (push-apart positive) for strut extension `x` from static, and its
    /// stiffness −dS/dℓ [N/m].
    #[inline]
    pub fn force(&self, extension: f64) -> (f64, f64) {
        let bump = -extension - self.bump_gap_m;
        if bump > 0.0 {
            return (
                self.k1 * bump + self.k3 * bump.powi(3),
                self.k1 + 3.0 * self.k3 * bump * bump,
            );
        }
        let rebound = extension - self.rebound_gap_m;
        if rebound > 0.0 {
            return (
                -(self.k1 * rebound + self.k3 * rebound.powi(3)),
                self.k1 + 3.0 * self.k3 * rebound * rebound,
            );
        }
        (0.0, 0.0)
    }
}

/// The dynamic vehicle's own parameters (docs/model-dynamic.md), SI.
#[derive(Debug, Clone)]
pub struct DynamicModel {
    /// Unsprung mass per front corner \[kg\].
    pub front_unsprung_kg: f64,
    /// Unsprung mass per rear wheel \[kg\].
    pub rear_unsprung_kg: f64,
    /// Total mass m = m_s + Σ m_u \[kg\].
    pub total_mass_kg: f64,
    /// Front axle ahead of P, a \[m\].
    pub a_m: f64,
    /// Rear axle behind P, b \[m\].
    pub b_m: f64,
    /// Sprung CG ahead of P, d_x \[m\].
    pub sprung_cg_x_m: f64,
    /// Wheel-centre height \[m\].
    pub wheel_centre_height_m: f64,
    /// I_xx of the sprung mass about its CG \[kg·m²\].
    pub roll_inertia: f64,
    /// I_z of the whole vehicle \[kg·m²\].
    pub yaw_inertia: f64,
    /// Rear track t_r \[m\].
    pub rear_track_m: f64,
    /// Rear roll centre height \[m\].
    pub rear_roll_centre_m: f64,
    /// Rear axle roll stiffness K_φr, suspension only \[N·m/rad\].
    pub rear_roll_stiffness: f64,
    /// Rear roll damping C_φr \[N·m·s/rad\].
    pub rear_roll_damping: f64,
    /// Rear wheel rate k_r [N/m].
    pub rear_wheel_rate: f64,
    /// Rear damper per wheel c_r = 2·C_φr/t_r² [N·s/m].
    pub rear_damping_per_wheel: f64,
    /// Rear anti-roll element between the wheels: K_φr − k_r·t_r²/2 + rear ARB \[N·m/rad\].
    pub rear_anti_roll: f64,
    /// Rear ARB alone \[N·m/rad\].
    pub rear_arb: f64,
    /// Front ARB torsion rate k_t \[N·m/rad\].
    pub front_arb: f64,
    /// Tire vertical damping c_p [N·s/m].
    pub tire_damping: f64,
    /// Relaxation length σ \[m\] (None: off).
    pub relaxation_length_m: Option<f64>,
    /// The rear tires' lateral law (ISO).
    pub rear_tire: MagicFormula,
    /// The lateral tire law.
    pub lateral_tire_model: LateralTireModel,
    /// VSA axles.
    pub vsa_axles: VsaAxles,
    /// Progressive stops (None: off).
    pub stops: Option<ProgressiveStops>,
    /// Stroke limits: compression, extension of the strut, rear travel \[m\].
    pub stroke_m: [f64; 3],
    /// Lateral/yaw dynamics or the kinematic turn geometry imposed.
    pub turn: TurnModel,
    /// Share of the sprung mass's inertia in heave (its weight is unchanged).
    pub heave_inertia_scale: f64,
    /// Initial roll \[rad\], roll rate \[rad/s\], heave \[m\], lateral velocity \[m/s\] and yaw
    /// rate \[rad/s\].
    pub initial: [f64; 5],
}

impl DynamicModel {
    /// Validate the `dynamic` section (`prefix` is its JSON pointer) given the shared sprung
    /// mass, front share and wheelbase. Problems are pushed onto `errors`.
    pub fn from_spec(
        spec: &DynamicSpec,
        rear_tire: MagicFormula,
        sprung_mass_kg: f64,
        front_share: f64,
        wheelbase_m: f64,
        file: &str,
        errors: &mut Vec<InputError>,
    ) -> Option<Self> {
        let start = errors.len();
        let mut check = |key: &str, value: f64, positive: bool| {
            let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if !ok {
                let want = if positive { "> 0" } else { "≥ 0" };
                errors.push(InputError::new(
                    file,
                    format!("/dynamic/{key}"),
                    format!("expected a finite value {want}, found {value}"),
                ));
            }
        };
        check("front_unsprung_mass_kg", spec.front_unsprung_mass_kg, false);
        check("rear_unsprung_mass_kg", spec.rear_unsprung_mass_kg, false);
        check("wheel_centre_height_m", spec.wheel_centre_height_m, true);
        check("roll_inertia_kg_m2", spec.roll_inertia_kg_m2, true);
        check("yaw_inertia_kg_m2", spec.yaw_inertia_kg_m2, true);
        check("rear_track_m", spec.rear_track_m, true);
        check(
            "rear_roll_centre_height_m",
            spec.rear_roll_centre_height_m.abs(),
            false,
        );
        check(
            "rear_roll_stiffness_nm_per_rad",
            spec.rear_roll_stiffness_nm_per_rad,
            false,
        );
        check(
            "rear_roll_damping_nm_s_per_rad",
            spec.rear_roll_damping_nm_s_per_rad,
            true,
        );
        check(
            "rear_wheel_rate_n_per_m",
            spec.rear_wheel_rate_n_per_m,
            true,
        );
        check(
            "front_anti_roll_bar_nm_per_rad",
            spec.front_anti_roll_bar_nm_per_rad,
            false,
        );
        check(
            "rear_anti_roll_bar_nm_per_rad",
            spec.rear_anti_roll_bar_nm_per_rad,
            false,
        );
        check(
            "tire_vertical_damping_n_s_per_m",
            spec.tire_vertical_damping_n_s_per_m,
            false,
        );
        check("relaxation_length_m", spec.relaxation_length_m, false);
        let s = &spec.stops;
        if s.enabled {
            check("stops/bump_gap_m", s.bump_gap_m, false);
            check("stops/rebound_gap_m", s.rebound_gap_m, false);
            check("stops/linear_rate_n_per_m", s.linear_rate_n_per_m, false);
            check("stops/cubic_rate_n_per_m3", s.cubic_rate_n_per_m3, false);
        }
        check("stroke/compression_m", spec.stroke.compression_m, true);
        check("stroke/extension_m", spec.stroke.extension_m, true);
        check("stroke/rear_travel_m", spec.stroke.rear_travel_m, true);
        let i = &spec.initial;
        for (key, value) in [
            ("initial/roll_deg", i.roll_deg),
            ("initial/roll_rate_deg_s", i.roll_rate_deg_s),
            ("initial/heave_m", i.heave_m),
            (
                "initial/lateral_velocity_m_per_s",
                i.lateral_velocity_m_per_s,
            ),
            ("initial/yaw_rate_rad_s", i.yaw_rate_rad_s),
        ] {
            check(key, value.abs(), false);
        }
        if i.roll_deg.abs() >= 30.0 {
            errors.push(InputError::new(
                file,
                "/dynamic/initial/roll_deg",
                format!("expected |roll| < 30°, found {}", i.roll_deg),
            ));
        }
        let scale = spec.heave_inertia_scale;
        if !(scale.is_finite() && scale > 0.0 && scale <= 1.0) {
            errors.push(InputError::new(
                file,
                "/dynamic/heave_inertia_scale",
                format!("expected a value in (0, 1], found {scale}"),
            ));
        } else if scale != 1.0 && spec.turn != TurnModel::Kinematic {
            errors.push(InputError::new(
                file,
                "/dynamic/heave_inertia_scale",
                format!(
                    "a heave inertia scale other than 1 (found {scale}) is a setting of the \
                     quasi-static limit and needs /dynamic/turn = \"kinematic\""
                ),
            ));
        }
        if spec.turn == TurnModel::Kinematic && spec.relaxation_length_m != 0.0 {
            errors.push(InputError::new(
                file,
                "/dynamic/relaxation_length_m",
                format!(
                    "with /dynamic/turn = \"kinematic\" the slip angles are solved for the \
                     force balance, so tire relaxation has no meaning: set 0 (found {})",
                    spec.relaxation_length_m
                ),
            ));
        }
        if errors.len() > start {
            return None;
        }
        let m_uf = spec.front_unsprung_mass_kg;
        let m_ur = spec.rear_unsprung_mass_kg;
        let total = sprung_mass_kg + 2.0 * m_uf + 2.0 * m_ur;
        let l = wheelbase_m;
        let a = (sprung_mass_kg * (1.0 - front_share) * l + 2.0 * m_ur * l) / total;
        let t_r = spec.rear_track_m;
        let k_r = spec.rear_wheel_rate_n_per_m;
        let rear_anti_roll = spec.rear_roll_stiffness_nm_per_rad - 0.5 * k_r * t_r * t_r
            + spec.rear_anti_roll_bar_nm_per_rad;
        Some(Self {
            front_unsprung_kg: m_uf,
            rear_unsprung_kg: m_ur,
            total_mass_kg: total,
            a_m: a,
            b_m: l - a,
            sprung_cg_x_m: a - (1.0 - front_share) * l,
            wheel_centre_height_m: spec.wheel_centre_height_m,
            roll_inertia: spec.roll_inertia_kg_m2,
            yaw_inertia: spec.yaw_inertia_kg_m2,
            rear_track_m: t_r,
            rear_roll_centre_m: spec.rear_roll_centre_height_m,
            rear_roll_stiffness: spec.rear_roll_stiffness_nm_per_rad,
            rear_roll_damping: spec.rear_roll_damping_nm_s_per_rad,
            rear_wheel_rate: k_r,
            rear_damping_per_wheel: 2.0 * spec.rear_roll_damping_nm_s_per_rad / (t_r * t_r),
            rear_anti_roll,
            rear_arb: spec.rear_anti_roll_bar_nm_per_rad,
            front_arb: spec.front_anti_roll_bar_nm_per_rad,
            tire_damping: spec.tire_vertical_damping_n_s_per_m,
            relaxation_length_m: (spec.relaxation_length_m > 0.0)
                .then_some(spec.relaxation_length_m),
            rear_tire,
            lateral_tire_model: spec.lateral_tire_model,
            vsa_axles: spec.vsa_axles,
            stops: s.enabled.then_some(ProgressiveStops {
                bump_gap_m: s.bump_gap_m,
                rebound_gap_m: s.rebound_gap_m,
                k1: s.linear_rate_n_per_m,
                k3: s.cubic_rate_n_per_m3,
            }),
            stroke_m: [
                spec.stroke.compression_m,
                spec.stroke.extension_m,
                spec.stroke.rear_travel_m,
            ],
            turn: spec.turn,
            heave_inertia_scale: spec.heave_inertia_scale,
            initial: [
                i.roll_deg.to_radians(),
                i.roll_rate_deg_s.to_radians(),
                i.heave_m,
                i.lateral_velocity_m_per_s,
                i.yaw_rate_rad_s,
            ],
        })
    }
}
