//! The scalar results of one run (docs/model.md) and [`METRICS`], the one table that names
//! them: it drives `metrics.json`, the metric names a study may ask for, and their units
//! (from the name's suffix, see [`crate::units`]). Adding a metric is one field here and one
//! entry of the table.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::dynamic::{DynamicMetrics, WheelMetrics};
use super::manoeuvre::TrackMetrics;

/// Scalar results of one run. Times and tires of events are `None` when the event did not
/// happen.
#[derive(Debug, Clone, Default)]
pub struct Metrics {
    /// min over time and tires of F_N(t)/F_N,static: 1 no transfer, 0 lift, < 0 lifted.
    pub wheel_lift_margin: f64,
    /// Time at which the margin was smallest \[s\].
    pub min_margin_time_s: f64,
    /// First time a normal force crossed zero (linear interpolation between steps) \[s\].
    pub lift_time_s: Option<f64>,
    /// The tire that lifted first (`left` = the paper's inside tire).
    pub lift_tire: Option<&'static str>,
    /// Smallest normal force of either tire \[N\].
    pub min_normal_force_n: f64,
    /// Ride natural frequency, eqs. (3)–(4) \[Hz\].
    pub ride_frequency_hz: f64,
    /// Static motion ratio MR = |dℓ/dz| of the strut.
    pub motion_ratio: f64,
    /// Static motion ratio of the VSA line.
    pub vsa_motion_ratio: f64,
    /// Wheel rate K_s·MR² + K_VSA·MR_VSA² at the soft setting \[N/m\].
    pub wheel_rate_n_per_m: f64,
    /// VSA output stiffness at the soft (straight-line) setting \[N/m\].
    pub vsa_stiffness_n_per_m: f64,
    /// Largest |roll| \[deg\].
    pub max_roll_deg: f64,
    /// Largest |a_y| \[m/s²\].
    pub max_abs_ay_mps2: f64,
    /// Largest |α| of either tire \[deg\].
    pub max_abs_alpha_deg: f64,
    /// Steps whose slip solve fell back to least squares.
    pub least_squares_steps: u64,
    /// Steps with a tire past the peak of its curve.
    pub saturated_steps: u64,
    /// Largest loop-closure error over the run \[m\].
    pub max_closure_error_m: f64,
    /// Time steps taken.
    pub steps: u64,
    /// Metrics of the dynamic model (docs/model-dynamic.md); `None` for the quasi-static model.
    pub dynamic: Option<Box<DynamicMetrics>>,
    /// Metrics of a driven track (cones, path, steering); `None` for other manoeuvres.
    pub track: Option<Box<TrackMetrics>>,
    /// The critical-speed search of a vehicle file with a `critical_speed` section.
    pub critical: Option<CriticalMetrics>,
}

/// The critical-speed metrics of a run made by `vehicle::critical::run`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalMetrics {
    /// Greatest passing entry speed \[km/h\], `None` when even `min_kph` fails.
    pub speed_kph: Option<f64>,
    /// Simulations run, the final run at the answer included.
    pub simulations: u32,
    /// `max_kph` passed: the critical speed is above the searched range.
    pub saturated: bool,
}

/// How a metric's number is written in `metrics.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number (null when not finite or absent).
    Real,
    /// A count, written as an integer.
    Count,
}

/// One numeric metric: its name (with its unit as suffix), kind and getter.
#[derive(Clone, Copy)]
pub struct MetricDef {
    /// The name in files and specs.
    pub name: &'static str,
    /// Real or count.
    pub kind: Kind,
    /// The value of a run as computed (`None`: the event did not happen); may be non-finite,
    /// which [`Metrics::numeric`] reports as `None` and [`Metrics::non_finite`] names.
    pub get: fn(&Metrics) -> Option<f64>,
    /// Which runs compute it (the others leave it out of `metrics.json`).
    pub scope: Scope,
}

/// Which runs compute a metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Every run, of either model.
    Every,
    /// Runs of the dynamic model.
    Dynamic,
    /// Runs of the dynamic model on a driven track.
    Track,
    /// Runs of a vehicle file with a `critical_speed` section (a critical-speed search).
    CriticalSpeed,
}

impl Scope {
    /// Why a run outside this scope does not compute the metric.
    pub fn requirement(self) -> &'static str {
        match self {
            Scope::Every => "every run computes it",
            Scope::Dynamic => "only the dynamic model computes it (\"model\": \"dynamic\")",
            Scope::Track => {
                "only a driven track computes it (manoeuvre iso3888_2, iso3888_1 or path)"
            }
            Scope::CriticalSpeed => {
                "only a critical-speed search computes it (the vehicle file's critical_speed section)"
            }
        }
    }

    /// Whether run metrics `m` hold this scope's part.
    fn present_in(self, m: &Metrics) -> bool {
        match self {
            Scope::Every => true,
            Scope::Dynamic => m.dynamic.is_some(),
            Scope::Track => m.track.is_some(),
            Scope::CriticalSpeed => m.critical.is_some(),
        }
    }
}

impl MetricDef {
    /// The unit, from the name's suffix (`1` when dimensionless).
    pub fn unit(&self) -> &'static str {
        crate::units::of_metric(self.name)
    }
}

impl std::fmt::Debug for MetricDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MetricDef")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .finish()
    }
}

/// `Some(v)` for a finite value, `None` (JSON null) otherwise.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

macro_rules! real {
    ($name:ident) => {
        MetricDef {
            name: stringify!($name),
            kind: Kind::Real,
            get: |m| Some(m.$name),
            scope: Scope::Every,
        }
    };
}

macro_rules! count {
    ($name:ident) => {
        MetricDef {
            name: stringify!($name),
            kind: Kind::Count,
            get: |m| Some(m.$name as f64),
            scope: Scope::Every,
        }
    };
}

/// A dynamic-model metric from [`DynamicMetrics`].
macro_rules! dynamic {
    ($name:expr, $kind:ident, $get:expr) => {
        MetricDef {
            name: $name,
            kind: Kind::$kind,
            get: |m| {
                let get: fn(&DynamicMetrics) -> Option<f64> = $get;
                m.dynamic.as_deref().and_then(get)
            },
            scope: Scope::Dynamic,
        }
    };
}

/// A dynamic-model metric of one wheel (0 FL, 1 FR, 2 RL, 3 RR).
macro_rules! wheel {
    ($name:expr, $wheel:expr, $get:expr) => {
        MetricDef {
            name: $name,
            kind: Kind::Real,
            get: |m| {
                let get: fn(&WheelMetrics) -> Option<f64> = $get;
                m.dynamic.as_deref().and_then(|d| get(&d.wheels[$wheel]))
            },
            scope: Scope::Dynamic,
        }
    };
}

/// A metric of a driven track from [`TrackMetrics`].
macro_rules! track {
    ($name:expr, $kind:ident, $get:expr) => {
        MetricDef {
            name: $name,
            kind: Kind::$kind,
            get: |m| {
                let get: fn(&TrackMetrics) -> f64 = $get;
                m.track.as_deref().map(get)
            },
            scope: Scope::Track,
        }
    };
}

macro_rules! critical {
    ($name:expr, $kind:ident, $get:expr) => {
        MetricDef {
            name: $name,
            kind: Kind::$kind,
            get: |m| {
                let get: fn(&CriticalMetrics) -> Option<f64> = $get;
                m.critical.as_ref().and_then(get)
            },
            scope: Scope::CriticalSpeed,
        }
    };
}

/// Every numeric metric, in the order studies list them.
pub const METRICS: &[MetricDef] = &[
    real!(wheel_lift_margin),
    real!(min_margin_time_s),
    MetricDef {
        name: "lift_time_s",
        kind: Kind::Real,
        get: |m| m.lift_time_s,
        scope: Scope::Every,
    },
    real!(min_normal_force_n),
    real!(ride_frequency_hz),
    real!(motion_ratio),
    real!(vsa_motion_ratio),
    real!(wheel_rate_n_per_m),
    real!(vsa_stiffness_n_per_m),
    real!(max_roll_deg),
    real!(max_abs_ay_mps2),
    real!(max_abs_alpha_deg),
    count!(least_squares_steps),
    count!(saturated_steps),
    real!(max_closure_error_m),
    count!(steps),
    // The dynamic model's (docs/model-dynamic.md), per wheel in the order FL, FR, RL, RR.
    wheel!("min_normal_ratio_front_left", 0, |w| Some(
        w.min_normal_ratio
    )),
    wheel!("lift_time_front_left_s", 0, |w| w.lift_time_s),
    wheel!("airborne_time_front_left_s", 0, |w| Some(w.airborne_time_s)),
    wheel!("max_lift_height_front_left_m", 0, |w| Some(
        w.max_lift_height_m
    )),
    wheel!("min_normal_ratio_front_right", 1, |w| Some(
        w.min_normal_ratio
    )),
    wheel!("lift_time_front_right_s", 1, |w| w.lift_time_s),
    wheel!("airborne_time_front_right_s", 1, |w| Some(
        w.airborne_time_s
    )),
    wheel!("max_lift_height_front_right_m", 1, |w| Some(
        w.max_lift_height_m
    )),
    wheel!("min_normal_ratio_rear_left", 2, |w| Some(
        w.min_normal_ratio
    )),
    wheel!("lift_time_rear_left_s", 2, |w| w.lift_time_s),
    wheel!("airborne_time_rear_left_s", 2, |w| Some(w.airborne_time_s)),
    wheel!("max_lift_height_rear_left_m", 2, |w| Some(
        w.max_lift_height_m
    )),
    wheel!("min_normal_ratio_rear_right", 3, |w| Some(
        w.min_normal_ratio
    )),
    wheel!("lift_time_rear_right_s", 3, |w| w.lift_time_s),
    wheel!("airborne_time_rear_right_s", 3, |w| Some(w.airborne_time_s)),
    wheel!("max_lift_height_rear_right_m", 3, |w| Some(
        w.max_lift_height_m
    )),
    dynamic!("max_abs_ltr_front", Real, |d| Some(d.max_abs_ltr[0])),
    dynamic!("max_abs_ltr_rear", Real, |d| Some(d.max_abs_ltr[1])),
    dynamic!("ltr_margin", Real, |d| Some(d.ltr_margin)),
    dynamic!("two_wheel_lift", Count, |d| Some(f64::from(u8::from(
        d.two_wheel_lift
    )))),
    dynamic!("peak_ay_mps2", Real, |d| Some(d.peak_ay_mps2)),
    dynamic!("peak_yaw_rate_deg_s", Real, |d| Some(d.peak_yaw_rate_deg_s)),
    dynamic!("peak_sideslip_deg", Real, |d| Some(d.peak_sideslip_deg)),
    dynamic!("roll_frequency_hz", Real, |d| Some(d.roll_frequency_hz)),
    dynamic!("roll_damping_ratio", Real, |d| Some(d.roll_damping_ratio)),
    dynamic!("roll_alone_frequency_hz", Real, |d| Some(
        d.roll_alone_frequency_hz
    )),
    dynamic!("roll_alone_damping_ratio", Real, |d| Some(
        d.roll_alone_damping_ratio
    )),
    dynamic!("heave_frequency_front_hz", Real, |d| Some(
        d.heave_frequency_hz[0]
    )),
    dynamic!("heave_frequency_rear_hz", Real, |d| Some(
        d.heave_frequency_hz[1]
    )),
    dynamic!("max_strut_compression_m", Real, |d| Some(
        d.max_strut_compression_m
    )),
    // A driven track's (iso3888_2, iso3888_1, path manoeuvres).
    track!("cones_struck", Count, |t| t.cones_struck as f64),
    track!("track_passed", Count, |t| f64::from(u8::from(t.passed))),
    track!("max_path_deviation_m", Real, |t| t.max_path_deviation_m),
    track!("peak_steer_deg", Real, |t| t.peak_steer_deg),
    track!("peak_steer_rate_deg_s", Real, |t| t.peak_steer_rate_deg_s),
    // A critical-speed search's (the vehicle file's `critical_speed` section).
    critical!("critical_speed_kph", Real, |c| c.speed_kph),
    critical!("critical_speed_simulations", Count, |c| Some(f64::from(
        c.simulations
    ))),
    critical!("critical_speed_saturated", Count, |c| Some(f64::from(
        u8::from(c.saturated)
    ))),
];

/// The table entry of a metric name.
pub fn metric(name: &str) -> Option<&'static MetricDef> {
    METRICS.iter().find(|d| d.name == name)
}

impl Metrics {
    /// Numeric metrics by name, in [`METRICS`] order; `None` for events that did not happen
    /// and for non-finite values (JSON null).
    pub fn numeric(&self) -> impl Iterator<Item = (&'static str, Option<f64>)> + '_ {
        METRICS
            .iter()
            .map(|d| (d.name, (d.get)(self).and_then(finite)))
    }

    /// The first metric whose value is not a finite number (e.g. the ride frequency of an
    /// infinitely stiff spring), if any.
    pub fn non_finite(&self) -> Option<&'static str> {
        METRICS
            .iter()
            .find(|d| (d.get)(self).is_some_and(|x| !x.is_finite()))
            .map(|d| d.name)
    }

    /// The names of [`METRICS`].
    pub fn names() -> Vec<&'static str> {
        METRICS.iter().map(|d| d.name).collect()
    }
}

/// `metrics.json`'s `metrics` object: every entry of [`METRICS`] (counts as integers) plus
/// the text metric `lift_tire`, keys sorted.
impl Serialize for Metrics {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut entries: Vec<(&str, serde_json::Value)> = METRICS
            .iter()
            .filter(|d| d.scope.present_in(self))
            .map(|d| {
                let value = match ((d.get)(self).and_then(finite), d.kind) {
                    (None, _) => serde_json::Value::Null,
                    (Some(x), Kind::Count) => (x as u64).into(),
                    (Some(x), Kind::Real) => x.into(),
                };
                (d.name, value)
            })
            .collect();
        entries.push(("lift_tire", self.lift_tire.into()));
        entries.sort_by_key(|(name, _)| *name);
        let mut map = serializer.serialize_map(Some(entries.len()))?;
        for (name, value) in entries {
            map.serialize_entry(name, &value)?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_have_units() {
        let mut names = Metrics::names();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), METRICS.len());
        assert_eq!(metric("ride_frequency_hz").unwrap().unit(), "Hz");
        assert_eq!(metric("steps").unwrap().unit(), "1");
    }

    #[test]
    fn metrics_json_holds_every_metric() {
        let m = Metrics {
            steps: 3,
            wheel_lift_margin: f64::INFINITY,
            ..Metrics::default()
        };
        let value = serde_json::to_value(&m).unwrap();
        for d in METRICS {
            assert_eq!(
                value.get(d.name).is_some(),
                d.scope == Scope::Every,
                "{}",
                d.name
            );
        }
        assert_eq!(value["steps"], 3);
        assert!(value["wheel_lift_margin"].is_null());
        assert!(value["lift_tire"].is_null());
    }
}
