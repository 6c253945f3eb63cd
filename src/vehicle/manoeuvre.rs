//! The `manoeuvre` section of a vehicle file: what the vehicle is asked to do, so the same
//! design runs every manoeuvre. Raw serde structures (every key with its unit suffix and
//! documented default) and the resolved [`Manoeuvre`].
//!
//! Without the section the run is today's: the `steering` section's profile (the paper's
//! mirrored sine by default, docs/model.md), so existing files and results do not change.
//! `steering_sine` and `table` replace that profile (keeping `steering`'s lead-in, lead-out
//! and Ackermann rule); `iso3888_2`, `iso3888_1` and `path` drive a track with the preview
//! driver of [`super::driver`] (dynamic model only).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::driver::DriverParams;
use super::profile::{ProfileSpec, SineSpec, TableSpec};
use super::track::{BodyRect, Track, TrackKind};
use crate::error::InputError;

/// The manoeuvre section.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ManoeuvreSpec {
    /// The paper's steering sine (docs/model.md), as `steering.profile.sine`.
    SteeringSine(SineSpec),
    /// A table of (time \[s\], inside-tire angle \[deg\]), as `steering.profile.table`.
    Table(TableSpec),
    /// The ISO 3888-2 severe lane change (obstacle avoidance) with the preview driver.
    #[serde(rename = "iso3888_2")]
    Iso3888_2(TrackSpec),
    /// The ISO 3888-1 double lane change with the preview driver.
    #[serde(rename = "iso3888_1")]
    Iso3888_1(TrackSpec),
    /// A user path (`points`) with the preview driver.
    Path(TrackSpec),
}

/// A driven track: entry speed, approach, body, driver (and the points of a user path).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Constant speed through the track [km/h]; default: the file's `speed_kph`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entry_speed_kph: Option<f64>,
    /// The side lane is to the left (default true: the standards' layout).
    #[serde(default = "yes")]
    pub left_turn: bool,
    /// Straight approach of P before the entry lane \[m\] (default 20: about 1 s at 70 km/h,
    /// long enough for the static start to settle).
    #[serde(default = "default_lead_in")]
    pub lead_in_m: f64,
    /// Run on past the end of the track \[m\] (default 10).
    #[serde(default = "default_lead_out")]
    pub lead_out_m: f64,
    /// The body rectangle tested against the cones.
    pub body: BodySpec,
    /// The driver (every key has a default).
    #[serde(default)]
    pub driver: DriverSpec,
    /// The user path's points (x \[m\], y \[m\]), x strictly increasing (only for `path`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<[f64; 2]>,
}

fn yes() -> bool {
    true
}

fn default_lead_in() -> f64 {
    20.0
}

fn default_lead_out() -> f64 {
    10.0
}

/// The body's plan-view rectangle (no defaults: physical data).
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Overall length \[m\] (Peugeot 307 hatchback: 4.202).
    pub length_m: f64,
    /// Overall width without mirrors \[m\]; default: `vehicle_width_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// Front overhang, front axle to the front of the body \[m\] (Peugeot 307: about 0.88).
    pub front_overhang_m: f64,
}

/// The preview driver's parameters ([`super::driver`]). Defaults tuned once on the paper's
/// dynamic vehicle through ISO 3888-2 at 70 km/h (docs/manoeuvres.md), not per design.
#[derive(Debug, Clone, Deserialize, JsonSchema, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriverSpec {
    /// Preview time T_p \[s\]. Default 0.6 [tuned once: least maximum path deviation of the
    /// paper's dynamic vehicle through ISO 3888-2 at 40 km/h over T_p = 0.3–1.2 s (at 70 km/h
    /// it lifts a wheel and rolls whatever the preview); MacAdam 1981 reports 0.5–1 s for
    /// human drivers].
    pub preview_time_s: f64,
    /// Transport delay τ \[s\]. Default 0.1 [MacAdam 1981: 0.1–0.3 s for attentive drivers].
    pub delay_s: f64,
    /// Gain G on the preview curvature. Default 1 (the kinematic preview law).
    pub gain: f64,
    /// Largest steer rate of the inside tire \[deg/s\]. Default 60 [≈ 1000 deg/s at the
    /// steering wheel with a 16:1 ratio, a quick human hand].
    pub max_steer_rate_deg_s: f64,
    /// Largest |inside tire steer angle| \[deg\]. Default 30 [recon: rack travel].
    pub max_steer_deg: f64,
}

impl Default for DriverSpec {
    fn default() -> Self {
        Self {
            preview_time_s: 0.6,
            delay_s: 0.1,
            gain: 1.0,
            max_steer_rate_deg_s: 60.0,
            max_steer_deg: 30.0,
        }
    }
}

/// A driven track, resolved (SI).
#[derive(Debug, Clone)]
pub struct TrackManoeuvre {
    /// The track.
    pub track: Track,
    /// The driver.
    pub driver: DriverParams,
    /// The body rectangle relative to P.
    pub body: BodyRect,
    /// Starting position of P along x \[m\] (−lead-in).
    pub start_x_m: f64,
    /// Where the run ends along x \[m\] (track end + lead-out).
    pub end_x_m: f64,
}

/// The resolved manoeuvre.
#[derive(Debug, Clone, Default)]
pub enum Manoeuvre {
    /// The steering profile of [`super::steering::Steering`] against time (default).
    #[default]
    OpenLoop,
    /// A track driven by the preview driver.
    Track(Box<TrackManoeuvre>),
}

impl TrackManoeuvre {
    /// The time from the start to the end of the run at a constant `speed_m_per_s` \[s\].
    pub fn duration_at(&self, speed_m_per_s: f64) -> f64 {
        (self.end_x_m - self.start_x_m) / speed_m_per_s
    }
}

impl Manoeuvre {
    /// The driven track, if any.
    pub fn track(&self) -> Option<&TrackManoeuvre> {
        match self {
            Manoeuvre::OpenLoop => None,
            Manoeuvre::Track(t) => Some(t),
        }
    }
}

impl ManoeuvreSpec {
    /// The steering profile an open-loop manoeuvre replaces `steering.profile` with.
    pub fn profile(&self) -> Option<ProfileSpec> {
        match self {
            ManoeuvreSpec::SteeringSine(sine) => Some(ProfileSpec::Sine(sine.clone())),
            ManoeuvreSpec::Table(table) => Some(ProfileSpec::Table(table.clone())),
            _ => None,
        }
    }

    /// The track part: kind and spec.
    pub fn track_spec(&self) -> Option<(TrackKind, &TrackSpec)> {
        match self {
            ManoeuvreSpec::Iso3888_2(s) => Some((TrackKind::Iso3888_2, s)),
            ManoeuvreSpec::Iso3888_1(s) => Some((TrackKind::Iso3888_1, s)),
            ManoeuvreSpec::Path(s) => Some((TrackKind::Path, s)),
            _ => None,
        }
    }
}

/// Validate a track spec. `a_m`: front axle ahead of P \[m\]; `vehicle_width_m` the file's
/// width. Problems are pushed onto `errors` with their pointers.
pub fn resolve_track(
    kind: TrackKind,
    spec: &TrackSpec,
    vehicle_width_m: f64,
    a_m: f64,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<TrackManoeuvre> {
    let start = errors.len();
    let name = match kind {
        TrackKind::Iso3888_2 => "iso3888_2",
        TrackKind::Iso3888_1 => "iso3888_1",
        TrackKind::Path => "path",
    };
    let mut fail = |key: &str, message: String| {
        errors.push(InputError::new(
            file,
            format!("/manoeuvre/{name}/{key}"),
            message,
        ));
    };
    let mut check = |key: &str, value: f64, positive: bool| {
        let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
        if !ok {
            let want = if positive { "> 0" } else { "≥ 0" };
            fail(
                key,
                format!("expected a finite value {want}, found {value}"),
            );
        }
    };
    if let Some(v) = spec.entry_speed_kph {
        check("entry_speed_kph", v, true);
    }
    check("lead_in_m", spec.lead_in_m, false);
    check("lead_out_m", spec.lead_out_m, false);
    check("body/length_m", spec.body.length_m, true);
    if let Some(w) = spec.body.width_m {
        check("body/width_m", w, true);
    }
    check("body/front_overhang_m", spec.body.front_overhang_m, false);
    let d = &spec.driver;
    check("driver/preview_time_s", d.preview_time_s, true);
    check("driver/delay_s", d.delay_s, false);
    check("driver/gain", d.gain, true);
    check("driver/max_steer_rate_deg_s", d.max_steer_rate_deg_s, true);
    check("driver/max_steer_deg", d.max_steer_deg, true);
    let mut fail = |key: &str, message: String| {
        errors.push(InputError::new(
            file,
            format!("/manoeuvre/{name}/{key}"),
            message,
        ));
    };
    if d.max_steer_deg >= 45.0 {
        fail(
            "driver/max_steer_deg",
            format!("expected an angle < 45°, found {}", d.max_steer_deg),
        );
    }
    let front = a_m + spec.body.front_overhang_m;
    if spec.body.length_m.is_finite() && spec.body.length_m <= front - a_m {
        fail(
            "body/length_m",
            format!(
                "the body ({} m) must be longer than its front overhang ({} m)",
                spec.body.length_m, spec.body.front_overhang_m
            ),
        );
    }
    match kind {
        TrackKind::Path => {
            if spec.points.len() < 2 {
                fail(
                    "points",
                    format!("expected at least 2 points, found {}", spec.points.len()),
                );
            }
            for (i, p) in spec.points.iter().enumerate() {
                if !(p[0].is_finite() && p[1].is_finite()) {
                    fail(
                        &format!("points/{i}"),
                        format!("expected finite numbers, found {p:?}"),
                    );
                } else if i > 0 && p[0] <= spec.points[i - 1][0] {
                    fail(
                        &format!("points/{i}/0"),
                        format!(
                            "x must increase strictly: {} follows {}",
                            p[0],
                            spec.points[i - 1][0]
                        ),
                    );
                }
            }
        }
        _ => {
            if !spec.points.is_empty() {
                fail("points", "points are for the `path` manoeuvre only".into());
            }
        }
    }
    if errors.len() > start {
        return None;
    }
    let track = match kind {
        TrackKind::Iso3888_2 => Track::iso3888_2(vehicle_width_m, spec.left_turn),
        TrackKind::Iso3888_1 => Track::iso3888_1(vehicle_width_m, spec.left_turn),
        TrackKind::Path => Track::path(&spec.points),
    };
    let start_x = track.centreline.first().map_or(0.0, |p| p[0]) - spec.lead_in_m;
    let end_x = track.end_x_m() + spec.lead_out_m;
    let width = spec.body.width_m.unwrap_or(vehicle_width_m);
    Some(TrackManoeuvre {
        track,
        driver: DriverParams {
            preview_time_s: d.preview_time_s,
            delay_s: d.delay_s,
            gain: d.gain,
            max_steer_rate_rad_s: d.max_steer_rate_deg_s.to_radians(),
            max_steer_rad: d.max_steer_deg.to_radians(),
        },
        body: BodyRect {
            front_m: front,
            rear_m: spec.body.length_m - front,
            half_width_m: 0.5 * width,
        },
        start_x_m: start_x,
        end_x_m: end_x,
    })
}

/// Metrics of a driven track.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TrackMetrics {
    /// Cones the body rectangle touched (each counted once).
    pub cones_struck: u64,
    /// Indices of the struck cones in [`Track::cones`].
    pub struck_cones: Vec<usize>,
    /// No cone struck.
    pub passed: bool,
    /// Largest |y − y_ref(x)| of P between the start and the end of the track \[m\].
    pub max_path_deviation_m: f64,
    /// Largest |inside tire steer angle| \[deg\].
    pub peak_steer_deg: f64,
    /// Largest |rate of the inside tire steer angle| \[deg/s\].
    pub peak_steer_rate_deg_s: f64,
}
