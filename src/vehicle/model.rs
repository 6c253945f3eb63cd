//! The validated, immutable vehicle model (SI units), built once from a vehicle file.

use std::path::Path;

use serde_json::Value;

use super::corner::Corner;
use super::dynamic::{DynamicModel, ModelKind};
use super::manoeuvre::{Manoeuvre, resolve_track};
use super::metrics::Scope;
use super::spec::{
    CriticalSpeedSpec, HardpointsSpec, Integrator, LeverPosition, ProfileSpec, RideFrequencyMass,
    RightTire, SimulationSpec, SineSpec, SteeringSpec, TableSpec, VehicleSpec, VsaSchedule,
    VsaSpec,
};
use super::steering::Steering;
use crate::error::{Error, InputError, Result};
use crate::tire::{MagicFormula, SideTire};

/// Standard gravity [m/s²].
pub const GRAVITY: f64 = 9.80665;

/// Largest number of time steps one run may take.
const MAX_STEPS: f64 = 1e7;

/// The variable stiffness actuator, resolved.
#[derive(Debug, Clone)]
pub struct Vsa {
    /// n·k_v [N/m]: the springs' combined rate.
    pub springs_rate_n_per_m: f64,
    /// ℓ_out \[m\].
    pub lever_length_m: f64,
    /// r for `fixed`, r_min for `switching` \[m\].
    pub r_soft_m: f64,
    /// r for `fixed`, r_max for `switching` \[m\].
    pub r_stiff_m: f64,
    /// Motor speed limit [m/s].
    pub motor_speed_m_per_s: f64,
    /// Schedule.
    pub schedule: VsaSchedule,
    /// Steer magnitude above which `switching` goes stiff \[rad\].
    pub steer_threshold_rad: f64,
}

impl Vsa {
    /// Output stiffness K_VSA(r) = n·k_v·(r/ℓ_out)² [N/m] (energy equivalence, small
    /// deflection; paper §5.1).
    pub fn stiffness(&self, r: f64) -> f64 {
        self.springs_rate_n_per_m * (r / self.lever_length_m).powi(2)
    }

    /// Lever position the schedule asks for at inside steer angle `steer` \[m\].
    pub fn target_position(&self, steer: f64) -> f64 {
        match self.schedule {
            VsaSchedule::Fixed => self.r_soft_m,
            VsaSchedule::Switching => {
                if steer.abs() > self.steer_threshold_rad {
                    self.r_stiff_m
                } else {
                    self.r_soft_m
                }
            }
        }
    }

    /// The lever position `dt` after `r`, moved toward the schedule's target for inside
    /// steer `steer` at the motor's speed limit \[m\].
    pub fn next_position(&self, r: f64, steer: f64, dt: f64) -> f64 {
        if self.schedule == VsaSchedule::Fixed {
            return r;
        }
        let max_move = self.motor_speed_m_per_s * dt;
        r + (self.target_position(steer) - r).clamp(-max_move, max_move)
    }
}

/// Bump and rebound stops, resolved (None when disabled).
#[derive(Debug, Clone, Copy)]
pub struct Stops {
    /// Compression from static at which the bump stop engages \[m\].
    pub compression_gap_m: f64,
    /// Extension from static at which the rebound stop engages \[m\].
    pub extension_gap_m: f64,
    /// Rate [N/m].
    pub rate_n_per_m: f64,
}

/// The vehicle: geometry, masses, force elements, tire, steering and numerical settings.
#[derive(Debug, Clone)]
pub struct VehicleModel {
    /// Label.
    pub name: String,
    /// Axle mass PT·m_s carried by the roll-plane model \[kg\].
    pub axle_mass_kg: f64,
    /// Whole sprung mass m_s \[kg\].
    pub sprung_mass_kg: f64,
    /// PT.
    pub front_share: f64,
    /// L \[m\].
    pub wheelbase_m: f64,
    /// VW \[m\].
    pub vehicle_width_m: f64,
    /// CG in the chassis frame (y, z) \[m\].
    pub cg: [f64; 2],
    /// Forward speed [m/s].
    pub speed_m_per_s: f64,
    /// The left corner (the right one is its mirror image).
    pub corner: Corner,
    /// Spring rate along the strut [N/m].
    pub spring_rate_n_per_m: f64,
    /// Damping coefficient along the strut [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Stops, if enabled.
    pub stops: Option<Stops>,
    /// Lateral tire law (ISO).
    pub tire: MagicFormula,
    /// Right-tire convention.
    pub right_tire: RightTire,
    /// Tire radial stiffness K_p [N/m].
    pub tire_vertical_stiffness_n_per_m: f64,
    /// The VSA.
    pub vsa: Vsa,
    /// Ride-frequency mass reference.
    pub ride_frequency_mass: RideFrequencyMass,
    /// Steering input.
    pub steering: Steering,
    /// Numerical settings.
    pub simulation: SimulationSpec,
    /// Simulated time \[s\].
    pub duration_s: f64,
    /// The dynamic model's own parameters (`"model": "dynamic"`); `None` for the
    /// quasi-static model.
    pub dynamic: Option<DynamicModel>,
    /// The manoeuvre (default: the steering profile against time).
    pub manoeuvre: Manoeuvre,
    /// A critical-speed search replaces the single run (`super::critical`).
    pub critical_speed: Option<CriticalSpeedSpec>,
}

/// Collects validation problems with their JSON pointers.
struct Checker<'a> {
    file: &'a str,
    errors: Vec<InputError>,
}

impl Checker<'_> {
    fn fail(&mut self, pointer: &str, message: impl Into<String>) {
        self.errors
            .push(InputError::new(self.file, pointer, message.into()));
    }

    fn finite(&mut self, pointer: &str, value: f64) -> bool {
        if value.is_finite() {
            true
        } else {
            self.fail(pointer, format!("expected a finite number, found {value}"));
            false
        }
    }

    fn positive(&mut self, pointer: &str, value: f64) {
        if self.finite(pointer, value) && value <= 0.0 {
            self.fail(pointer, format!("expected a value > 0, found {value}"));
        }
    }

    fn non_negative(&mut self, pointer: &str, value: f64) {
        if self.finite(pointer, value) && value < 0.0 {
            self.fail(pointer, format!("expected a value ≥ 0, found {value}"));
        }
    }
}

impl VehicleModel {
    /// The (front) tire of `side` (0 left, 1 right) at inclination `gamma` \[rad\], with the
    /// file's right-tire convention.
    #[inline]
    pub fn side_tire(&self, side: usize, gamma: f64) -> SideTire {
        self.side_tire_of(&self.tire, side, gamma)
    }

    /// The tire file `tire` on `side` at inclination `gamma` \[rad\], with this vehicle's
    /// right-tire convention (the dynamic model's rear axle has its own file).
    #[inline]
    pub fn side_tire_of(&self, tire: &MagicFormula, side: usize, gamma: f64) -> SideTire {
        SideTire::new(
            tire,
            side == 1 && self.right_tire == RightTire::Mirrored,
            gamma,
        )
    }

    /// Whether this vehicle's runs compute the metrics of `scope`
    /// ([`crate::vehicle::metrics::METRICS`]).
    pub fn computes(&self, scope: Scope) -> bool {
        match scope {
            Scope::Every => true,
            Scope::Dynamic => self.dynamic.is_some(),
            Scope::Track => self.manoeuvre.track().is_some(),
            Scope::CriticalSpeed => self.critical_speed.is_some(),
        }
    }

    /// Read and validate a vehicle file; its `.tir` file is resolved relative to it.
    pub fn load(path: &Path) -> Result<Self> {
        let document = crate::json::read_value(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_document(&document, &path.display().to_string(), base)
    }

    /// Validate a vehicle document (e.g. a patched study case). `file` names it in errors;
    /// `base_dir` resolves the tire file.
    pub fn from_document(document: &Value, file: &str, base_dir: &Path) -> Result<Self> {
        let read = |path: &Path| Ok(crate::tire::read_tir(path)?.magic_formula);
        Self::from_document_with_tires(document, file, base_dir, &read)
    }

    /// [`VehicleModel::from_document`] with the `.tir` files read by `read_tire` (e.g. a
    /// study's cache of parsed files).
    pub fn from_document_with_tires(
        document: &Value,
        file: &str,
        base_dir: &Path,
        read_tire: &dyn Fn(&Path) -> Result<MagicFormula>,
    ) -> Result<Self> {
        let spec: VehicleSpec = crate::json::from_value(document, file)?;
        let tire_path = base_dir.join(&spec.tire.file);
        let tire = load_tire(&tire_path, file, read_tire)?;
        let rear_tire = match spec
            .dynamic
            .as_ref()
            .and_then(|d| d.rear_tire_file.as_ref())
        {
            Some(rear) if spec.model == ModelKind::Dynamic => {
                Some(load_tire(&base_dir.join(rear), file, read_tire)?)
            }
            _ => None,
        };
        Self::from_spec_with_rear_tire(&spec, tire, rear_tire, file).map_err(Error::from_list)
    }

    /// Validate a parsed spec with an already loaded tire, listing every problem (a dynamic
    /// vehicle's rear tires are then the front tire).
    pub fn from_spec(
        spec: &VehicleSpec,
        tire: MagicFormula,
        file: &str,
    ) -> std::result::Result<Self, Vec<InputError>> {
        Self::from_spec_with_rear_tire(spec, tire, None, file)
    }

    /// [`VehicleModel::from_spec`] with the dynamic model's rear tire (`None`: the front one).
    pub fn from_spec_with_rear_tire(
        spec: &VehicleSpec,
        tire: MagicFormula,
        rear_tire: Option<MagicFormula>,
        file: &str,
    ) -> std::result::Result<Self, Vec<InputError>> {
        let mut c = Checker {
            file,
            errors: Vec::new(),
        };
        check_body(spec, &mut c);
        let corner = check_hardpoints(&spec.hardpoints, &mut c);
        check_strut_and_tire(spec, &mut c);
        let (r_soft, r_stiff) = check_vsa(&spec.vsa, &mut c);
        // A manoeuvre section may give the steering profile instead of `steering/profile`.
        let override_profile = spec.manoeuvre.as_ref().and_then(|m| m.profile());
        let profile = override_profile.as_ref().unwrap_or(&spec.steering.profile);
        check_steering(&spec.steering, profile, override_profile.is_some(), &mut c);
        if let Some(critical) = &spec.critical_speed {
            c.errors.extend(critical.check(file));
        }
        let sim = &spec.simulation;
        c.positive("/simulation/dt_s", sim.dt_s);
        c.positive("/simulation/slip_tolerance_rad", sim.slip_tolerance_rad);
        if let Some(d) = sim.duration_s {
            c.positive("/simulation/duration_s", d);
        }
        check_error_control(spec, &mut c);
        if !c.errors.is_empty() {
            return Err(c.errors);
        }
        let (steering, stops, vsa) = (&spec.steering, &spec.bump_stops, &spec.vsa);
        let corner = corner.expect("corner is built when the hardpoints are valid");
        let track = 2.0 * corner.contact.x;
        let steering_model = Steering::new(
            profile,
            steering.lead_in_s,
            steering.lead_out_s,
            steering.ackermann,
            track / spec.wheelbase_m,
        );
        let dynamic = match spec.model {
            ModelKind::QuasiStatic => None,
            ModelKind::Dynamic => {
                let dynamic_spec = spec.dynamic.clone().unwrap_or_default();
                DynamicModel::from_spec(
                    &dynamic_spec,
                    rear_tire.unwrap_or(tire),
                    spec.sprung_mass_kg,
                    spec.front_share,
                    spec.wheelbase_m,
                    file,
                    &mut c.errors,
                )
            }
        };
        let a_m = dynamic.as_ref().map_or(
            (1.0 - spec.front_share) * spec.wheelbase_m,
            |d: &DynamicModel| d.a_m,
        );
        let mut speed_m_per_s = spec.speed_kph / 3.6;
        let manoeuvre = match spec.manoeuvre.as_ref().and_then(|m| m.track_spec()) {
            None => Manoeuvre::OpenLoop,
            Some((kind, track_spec)) => {
                if spec.model != ModelKind::Dynamic {
                    c.fail(
                        "/manoeuvre",
                        "a driven track needs the dynamic model (\"model\": \"dynamic\")",
                    );
                }
                if let Some(v) = track_spec.entry_speed_kph {
                    speed_m_per_s = v / 3.6;
                }
                resolve_track(
                    kind,
                    track_spec,
                    spec.vehicle_width_m,
                    a_m,
                    file,
                    &mut c.errors,
                )
                .map_or(Manoeuvre::OpenLoop, |t| Manoeuvre::Track(Box::new(t)))
            }
        };
        let duration_s = sim.duration_s.unwrap_or_else(|| match manoeuvre.track() {
            Some(t) if speed_m_per_s > 0.0 => t.duration_at(speed_m_per_s),
            _ => steering_model.duration(),
        });
        let steps = duration_s / sim.dt_s;
        if steps > MAX_STEPS {
            // Blame the entry that was given: a duration set in the file, else the step.
            let pointer = if sim.duration_s.is_some() {
                "/simulation/duration_s"
            } else {
                "/simulation/dt_s"
            };
            c.fail(
                pointer,
                format!(
                    "expected a run of at most {MAX_STEPS:.0} steps (duration / dt_s), found \
                     {steps:.0} ({duration_s} s / {} s)",
                    sim.dt_s
                ),
            );
        }
        if duration_s <= 0.0 {
            c.fail("/simulation/duration_s", "the manoeuvre has zero duration");
        }
        // The coarsest step that still resolves the manoeuvre: a tenth of the steering sine's
        // period and a twentieth of the run (a coarser step reports nonsense as `ok`).
        let resolvable = match (profile, manoeuvre.track()) {
            (ProfileSpec::Sine(sine), None) => (sine.period_s / 10.0).min(duration_s / 20.0),
            _ => duration_s / 20.0,
        };
        if duration_s > 0.0 && sim.dt_s > resolvable {
            c.fail(
                "/simulation/dt_s",
                format!(
                    "expected a step of at most {resolvable} s (a tenth of the steering period \
                     and a twentieth of the manoeuvre), found {}",
                    sim.dt_s
                ),
            );
        }
        if !c.errors.is_empty() {
            return Err(c.errors);
        }
        Ok(Self {
            name: spec.name.clone(),
            axle_mass_kg: spec.sprung_mass_kg * spec.front_share,
            sprung_mass_kg: spec.sprung_mass_kg,
            front_share: spec.front_share,
            wheelbase_m: spec.wheelbase_m,
            vehicle_width_m: spec.vehicle_width_m,
            cg: [spec.cg.lateral_m, spec.cg.height_m],
            speed_m_per_s,
            corner,
            spring_rate_n_per_m: spec.spring.rate_n_per_m,
            damping_n_s_per_m: spec.damper.coefficient_n_s_per_m,
            stops: stops.enabled.then_some(Stops {
                compression_gap_m: stops.compression_gap_m,
                extension_gap_m: stops.extension_gap_m,
                rate_n_per_m: stops.rate_n_per_m,
            }),
            tire,
            right_tire: spec.tire.right_side,
            tire_vertical_stiffness_n_per_m: spec.tire.vertical_stiffness_n_per_m,
            vsa: Vsa {
                springs_rate_n_per_m: vsa.springs * vsa.spring_rate_n_per_m,
                lever_length_m: vsa.lever_length_m,
                r_soft_m: r_soft,
                r_stiff_m: r_stiff,
                motor_speed_m_per_s: vsa.motor_speed_m_per_s,
                schedule: vsa.schedule,
                steer_threshold_rad: vsa.steer_threshold_deg.to_radians(),
            },
            ride_frequency_mass: spec.ride_frequency_mass,
            steering: steering_model,
            simulation: sim.clone(),
            duration_s,
            dynamic,
            manoeuvre,
            critical_speed: spec.critical_speed,
        })
    }
}

/// The adaptive integrator's settings: a tolerance only with `exponential_adaptive`, which
/// the quasi-static model alone has.
fn check_error_control(spec: &VehicleSpec, c: &mut Checker<'_>) {
    let sim = &spec.simulation;
    let adaptive = sim.integrator == Integrator::ExponentialAdaptive;
    match sim.tolerance_m {
        Some(tol) if adaptive => c.positive("/simulation/tolerance_m", tol),
        Some(_) => c.fail(
            "/simulation/tolerance_m",
            "only the exponential_adaptive integrator takes a tolerance",
        ),
        None => {}
    }
    if adaptive && spec.model == ModelKind::Dynamic {
        c.fail(
            "/simulation/integrator",
            "exponential_adaptive is the quasi-static model's; the dynamic model takes \
             exponential, rk4 or euler",
        );
    }
}

/// Masses, geometry, CG and speed.
fn check_body(spec: &VehicleSpec, c: &mut Checker<'_>) {
    if spec.schema_version != 1 {
        c.fail(
            "/schema_version",
            format!("expected 1, found {}", spec.schema_version),
        );
    }
    c.positive("/sprung_mass_kg", spec.sprung_mass_kg);
    if c.finite("/front_share", spec.front_share)
        && !(spec.front_share > 0.0 && spec.front_share <= 1.0)
    {
        c.fail(
            "/front_share",
            format!("expected a share in (0, 1], found {}", spec.front_share),
        );
    }
    c.positive("/wheelbase_m", spec.wheelbase_m);
    c.positive("/vehicle_width_m", spec.vehicle_width_m);
    c.positive("/cg/height_m", spec.cg.height_m);
    c.finite("/cg/lateral_m", spec.cg.lateral_m);
    c.positive("/speed_kph", spec.speed_kph);
}

/// The hardpoints, and the corner linkage they make (`None` when they are invalid).
fn check_hardpoints(hp: &HardpointsSpec, c: &mut Checker<'_>) -> Option<Corner> {
    let named = [
        ("lca_inner", hp.lca_inner),
        ("lca_outer", hp.lca_outer),
        ("uca_inner", hp.uca_inner),
        ("uca_outer", hp.uca_outer),
        ("contact", hp.contact),
        ("pushrod_lca", hp.pushrod_lca),
        ("pushrod_rocker", hp.pushrod_rocker),
        ("rocker_pivot", hp.rocker_pivot),
        ("strut_rocker", hp.strut_rocker),
        ("strut_chassis", hp.strut_chassis),
        ("vsa_rocker", hp.vsa_rocker),
        ("vsa_chassis", hp.vsa_chassis),
    ];
    let mut points_ok = true;
    for (name, p) in named {
        for (i, v) in p.iter().enumerate() {
            points_ok &= c.finite(&format!("/hardpoints/{name}/{i}"), *v);
        }
    }
    if points_ok && hp.contact[1].abs() > 1e-9 {
        c.fail(
            "/hardpoints/contact/1",
            format!(
                "the contact point is on the road at the static position: expected z = 0, found {}",
                hp.contact[1]
            ),
        );
    }
    if points_ok && hp.contact[0] <= 0.0 {
        c.fail(
            "/hardpoints/contact/0",
            format!(
                "left-side hardpoints have y > 0: expected a positive half track, found {}",
                hp.contact[0]
            ),
        );
    }
    if points_ok {
        match Corner::new(hp) {
            Ok(corner) => Some(corner),
            Err(message) => {
                c.fail("/hardpoints", message);
                None
            }
        }
    } else {
        None
    }
}

/// Spring, damper, bump stops and the tire's vertical stiffness.
fn check_strut_and_tire(spec: &VehicleSpec, c: &mut Checker<'_>) {
    c.non_negative("/spring/rate_n_per_m", spec.spring.rate_n_per_m);
    c.positive(
        "/damper/coefficient_n_s_per_m",
        spec.damper.coefficient_n_s_per_m,
    );
    let stops = &spec.bump_stops;
    if stops.enabled {
        c.positive("/bump_stops/compression_gap_m", stops.compression_gap_m);
        c.positive("/bump_stops/extension_gap_m", stops.extension_gap_m);
        c.positive("/bump_stops/rate_n_per_m", stops.rate_n_per_m);
    }
    c.positive(
        "/tire/vertical_stiffness_n_per_m",
        spec.tire.vertical_stiffness_n_per_m,
    );
}

/// The VSA; returns its soft and stiff lever positions (r_soft, r_stiff) \[m\].
fn check_vsa(vsa: &VsaSpec, c: &mut Checker<'_>) -> (f64, f64) {
    c.non_negative("/vsa/spring_rate_n_per_m", vsa.spring_rate_n_per_m);
    if c.finite("/vsa/springs", vsa.springs) && (vsa.springs < 0.0 || vsa.springs.fract() != 0.0) {
        c.fail(
            "/vsa/springs",
            format!("expected a whole number ≥ 0, found {}", vsa.springs),
        );
    }
    c.positive("/vsa/lever_length_m", vsa.lever_length_m);
    c.non_negative("/vsa/steer_threshold_deg", vsa.steer_threshold_deg);
    let levers = match (&vsa.lever_position_m, vsa.schedule) {
        (LeverPosition::Fixed(r), VsaSchedule::Fixed) => {
            c.non_negative("/vsa/lever_position_m", *r);
            (*r, *r)
        }
        (LeverPosition::Range([lo, hi]), VsaSchedule::Switching) => {
            c.non_negative("/vsa/lever_position_m/0", *lo);
            c.non_negative("/vsa/lever_position_m/1", *hi);
            if lo > hi {
                c.fail(
                    "/vsa/lever_position_m",
                    format!("r_min {lo} m is above r_max {hi} m"),
                );
            }
            c.positive("/vsa/motor_speed_m_per_s", vsa.motor_speed_m_per_s);
            (*lo, *hi)
        }
        (LeverPosition::Range(_), VsaSchedule::Fixed) => {
            c.fail(
                "/vsa/lever_position_m",
                "the fixed schedule takes one lever position, found a range [r_min, r_max]",
            );
            (0.0, 0.0)
        }
        (LeverPosition::Fixed(_), VsaSchedule::Switching) => {
            c.fail(
                "/vsa/lever_position_m",
                "the switching schedule takes a range [r_min, r_max], found one number",
            );
            (0.0, 0.0)
        }
    };
    c.non_negative("/vsa/motor_speed_m_per_s", vsa.motor_speed_m_per_s);
    levers
}

/// The steering profile and its lead-in and lead-out.
fn check_steering(
    steering: &SteeringSpec,
    profile: &ProfileSpec,
    from_manoeuvre: bool,
    c: &mut Checker<'_>,
) {
    c.non_negative("/steering/lead_in_s", steering.lead_in_s);
    c.non_negative("/steering/lead_out_s", steering.lead_out_s);
    let (sine_ptr, table_ptr) = if from_manoeuvre {
        ("/manoeuvre/steering_sine", "/manoeuvre/table")
    } else {
        ("/steering/profile/sine", "/steering/profile/table")
    };
    match profile {
        ProfileSpec::Sine(SineSpec {
            amplitude_deg,
            period_s,
            ..
        }) => {
            if c.finite(&format!("{sine_ptr}/amplitude_deg"), *amplitude_deg)
                && amplitude_deg.abs() >= 45.0
            {
                c.fail(
                    &format!("{sine_ptr}/amplitude_deg"),
                    format!("expected |angle| < 45°, found {amplitude_deg}"),
                );
            }
            c.positive(&format!("{sine_ptr}/period_s"), *period_s);
        }
        ProfileSpec::Table(TableSpec { points }) => {
            if points.len() < 2 {
                c.fail(
                    &format!("{table_ptr}/points"),
                    format!("expected at least 2 points, found {}", points.len()),
                );
            }
            for (i, p) in points.iter().enumerate() {
                let ok = c.finite(&format!("{table_ptr}/points/{i}/0"), p[0])
                    & c.finite(&format!("{table_ptr}/points/{i}/1"), p[1]);
                if ok && p[1].abs() >= 45.0 {
                    c.fail(
                        &format!("{table_ptr}/points/{i}/1"),
                        format!("expected |angle| < 45°, found {}", p[1]),
                    );
                }
                if i > 0 && p[0] <= points[i - 1][0] {
                    c.fail(
                        &format!("{table_ptr}/points/{i}/0"),
                        format!(
                            "times must increase strictly: {} follows {}",
                            p[0],
                            points[i - 1][0]
                        ),
                    );
                }
            }
            if let Some(first) = points.first()
                && first[0] < 0.0
            {
                c.fail(
                    &format!("{table_ptr}/points/0/0"),
                    format!("expected a time ≥ 0, found {}", first[0]),
                );
            }
        }
    }
}

/// Load the tire file named by a vehicle file; errors name both.
fn load_tire(
    path: &Path,
    vehicle_file: &str,
    read: &dyn Fn(&Path) -> Result<MagicFormula>,
) -> Result<MagicFormula> {
    if !path.is_file() {
        return Err(Error::input(
            vehicle_file,
            "/tire/file",
            format!("tire property file {} does not exist", path.display()),
        ));
    }
    read(path)
}
