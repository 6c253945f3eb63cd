//! Manoeuvres, tracks and the path-following driver (issue 11): the ISO 3888 geometry
//! against its cited numbers (Project Chrono's `ISO3888_Wrapper`, ISO 3888-1/-2), cone
//! strikes on synthetic poses, the driver on a straight lane and a constant-radius curve
//! (kinematic steer plus understeer), preview tuning, and the default manoeuvre unchanged.

use std::path::{Path, PathBuf};

use crate::common::root;
use pushrod::vehicle::run::{Discard, Recorder};
use pushrod::vehicle::track::{BodyRect, Pose, Track, TrackKind, cones_struck};
use pushrod::vehicle::{GRAVITY, RunStatus, VehicleModel, simulate};
use serde_json::{Value, json};

fn iso_path() -> PathBuf {
    root().join("studies/base/peugeot307_iso3888_2.json")
}

fn load(path: &Path, patches: &[(&str, Value)]) -> VehicleModel {
    let mut doc = pushrod::json::read_value(path).expect("vehicle reads");
    for (pointer, value) in patches {
        pushrod::json::set_pointer(&mut doc, pointer, value.clone()).expect("patch applies");
    }
    VehicleModel::from_document(&doc, "test vehicle", path.parent().unwrap())
        .unwrap_or_else(|e| panic!("test vehicle is valid: {e}"))
}

/// The shipped ISO 3888-2 vehicle with patches.
fn iso(patches: &[(&str, Value)]) -> VehicleModel {
    load(&iso_path(), patches)
}

/// The dynamic vehicle driving a user path through `points`.
fn on_path(points: Vec<[f64; 2]>, speed_kph: f64, extra: &[(&str, Value)]) -> VehicleModel {
    let mut patches = vec![(
        "/manoeuvre",
        json!({"path": {
            "entry_speed_kph": speed_kph,
            "lead_in_m": 0.0,
            "lead_out_m": 0.0,
            "points": points,
            "body": {"length_m": 4.202, "front_overhang_m": 0.88}
        }}),
    )];
    patches.extend(extra.iter().cloned());
    iso(&patches)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn track_iso3888_2_geometry_matches_the_cited_numbers() {
    let w = 1.762;
    let t = Track::iso3888_2(w, true);
    assert_eq!(t.kind, TrackKind::Iso3888_2);
    // Chrono ISO3888_Wrapper (ISO3888_2): lengths 12, 13.5, 11, 12.5, 12 m.
    let starts: Vec<f64> = t.lanes.iter().map(|l| l.x_start_m).collect();
    assert_eq!(starts, vec![0.0, 25.5, 49.0]);
    assert_eq!(t.end_x_m(), 61.0);
    let (w1, w3, w5) = (1.1 * w + 0.25, w + 1.0, 3.0);
    let widths: Vec<f64> = t.lanes.iter().map(|l| l.width_m).collect();
    assert_eq!(widths, vec![w1, w3, w5]);
    // The side lane's right boundary 1 m left of the entry lane's left boundary.
    let l1 = t.lanes[0];
    let l3 = t.lanes[1];
    assert!(close(
        (l3.centre_y_m - 0.5 * l3.width_m) - (l1.centre_y_m + 0.5 * l1.width_m),
        1.0,
        1e-12
    ));
    assert!(close(l3.centre_y_m, 0.5 * w1 + 1.0 + 0.5 * w3, 1e-12));
    // Exit lane: right boundary in line with the entry lane's.
    let l5 = t.lanes[2];
    assert!(close(
        l5.centre_y_m - 0.5 * l5.width_m,
        l1.centre_y_m - 0.5 * l1.width_m,
        1e-12
    ));
    // A wide vehicle gets 1.3·W + 0.25 m instead of 3 m.
    assert!(close(
        Track::iso3888_2(2.5, true).lanes[2].width_m,
        3.5,
        1e-12
    ));
    // 3 cones per side per lane; the mirrored track is the mirror image.
    assert_eq!(t.cones.len(), 18);
    let right = Track::iso3888_2(w, false);
    let key = |p: [f64; 2]| (p[0].to_bits(), p[1].to_bits());
    let mut a: Vec<_> = t.cones.iter().map(|c| key(c.position_m)).collect();
    let mut b: Vec<_> = right
        .cones
        .iter()
        .map(|c| key([c.position_m[0], -c.position_m[1]]))
        .collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    // The reference path: lane centres along the entry and exit lanes, the side lane's
    // centre in its middle.
    assert_eq!(t.reference_y(-5.0), 0.0);
    assert_eq!(t.reference_y(12.0), 0.0);
    assert!(close(t.reference_y(31.0), l3.centre_y_m, 1e-12));
    assert!(close(t.reference_y(55.0), l5.centre_y_m, 1e-12));
}

#[test]
fn track_iso3888_1_geometry_matches_the_cited_numbers() {
    let w = 1.762;
    let t = Track::iso3888_1(w, true);
    // Chrono ISO3888_Wrapper (ISO3888_1): 15, 30, 25, 25, 15 m.
    let starts: Vec<f64> = t.lanes.iter().map(|l| l.x_start_m).collect();
    assert_eq!(starts, vec![0.0, 45.0, 95.0]);
    assert_eq!(t.end_x_m(), 110.0);
    let (w1, w3, w5) = (1.1 * w + 0.25, 1.2 * w + 0.25, 1.3 * w + 0.25);
    assert_eq!(t.lanes[0].width_m, w1);
    assert_eq!(t.lanes[1].width_m, w3);
    assert_eq!(t.lanes[2].width_m, w5);
    // Side lane's right boundary 3.5 m left of the entry lane's centreline.
    let l3 = t.lanes[1];
    assert!(close(l3.centre_y_m - 0.5 * w3, 3.5, 1e-12));
    assert!(close(t.lanes[2].centre_y_m, 0.5 * (w5 - w1), 1e-12));
}

#[test]
fn track_user_path_interpolates_linearly() {
    let t = Track::path(&[[0.0, 0.0], [10.0, 2.0], [20.0, 2.0]]);
    assert!(t.cones.is_empty());
    assert!(close(t.reference_y(5.0), 1.0, 1e-12));
    assert_eq!(t.reference_y(30.0), 2.0);
    assert_eq!(t.reference_y(-1.0), 0.0);
}

#[test]
fn track_cone_strike_just_inside_and_just_outside() {
    let t = Track::iso3888_2(1.762, true);
    let body = BodyRect {
        front_m: 2.0,
        rear_m: 2.2,
        half_width_m: 0.873,
    };
    // The first left cone is at (0, w1/2); put the body's left side 1 mm inside / outside.
    let cone = t.cones[0].position_m;
    assert!(t.cones[0].is_left);
    let eps = 1e-3;
    let inside = Pose {
        x_m: 0.5,
        y_m: cone[1] - body.half_width_m + eps,
        heading_rad: 0.0,
    };
    let outside = Pose {
        y_m: cone[1] - body.half_width_m - eps,
        ..inside
    };
    let hit = cones_struck(&t, &body, [&inside]);
    assert!(hit[0]);
    assert_eq!(hit.iter().filter(|&&h| h).count(), 1);
    assert!(cones_struck(&t, &body, [&outside]).iter().all(|&h| !h));
    // Just ahead of the nose and just behind the tail.
    let ahead = Pose {
        x_m: cone[0] - body.front_m - eps,
        y_m: cone[1],
        heading_rad: 0.0,
    };
    let behind = Pose {
        x_m: cone[0] + body.rear_m + eps,
        ..ahead
    };
    assert!(!cones_struck(&t, &body, [&ahead])[0]);
    assert!(!cones_struck(&t, &body, [&behind])[0]);
    let nose = Pose {
        x_m: cone[0] - body.front_m + eps,
        ..ahead
    };
    assert!(cones_struck(&t, &body, [&nose])[0]);
    // Rotated: a body yawed 90° covers the cone with its side.
    let yawed = Pose {
        x_m: cone[0] - body.half_width_m + eps,
        y_m: cone[1] - 1.0,
        heading_rad: std::f64::consts::FRAC_PI_2,
    };
    assert!(cones_struck(&t, &body, [&yawed])[0]);
}

#[test]
fn track_straight_lane_keeps_zero_steer_and_zero_deviation() {
    let model = on_path(vec![[0.0, 0.0], [60.0, 0.0]], 70.0, &[]);
    let mut rec = Recorder::default();
    let out = simulate(&model, &mut rec);
    assert_eq!(out.status, RunStatus::Ok);
    let t = out.metrics.track.as_ref().expect("track metrics");
    // Zero up to round-off (the mirrored tires' forces cancel to ~1e-16 N).
    assert!(t.peak_steer_deg < 1e-12, "{}", t.peak_steer_deg);
    assert!(t.max_path_deviation_m < 1e-12, "{}", t.max_path_deviation_m);
    assert!(t.passed);
    for row in &rec.rows {
        let d = &row.dynamic().unwrap().outputs;
        assert!(d.steer_rad[0].abs() < 1e-12 && d.path_y_m.abs() < 1e-12);
    }
    let last = rec.rows.last().unwrap().dynamic().unwrap().outputs;
    // The run ends on the step nearest to the path's end.
    let step = model.speed_m_per_s * model.simulation.dt_s;
    assert!(close(last.path_x_m, 60.0, step), "{}", last.path_x_m);
}

/// On a circle of radius R at constant speed the driver settles on the steady steer
/// δ = L/R + K_us·a_y/g (the linear tire law, so the understeer gradient is the linear
/// model's), following the circle within a few centimetres.
#[test]
fn track_constant_radius_curve_steady_steer_is_kinematic_plus_understeer() {
    let radius: f64 = 80.0;
    let points: Vec<[f64; 2]> = (0..=140)
        .map(|i| {
            let x = 0.5 * f64::from(i);
            [x, radius - (radius * radius - x * x).sqrt()]
        })
        .collect();
    let speed_kph = 50.0;
    let model = on_path(
        points,
        speed_kph,
        &[
            ("/dynamic/lateral_tire_model", json!("linear")),
            ("/steering/ackermann", json!("parallel")),
            ("/tire/vertical_stiffness_n_per_m", json!(1e8)),
            ("/dynamic/relaxation_length_m", json!(0.0)),
        ],
    );
    let mut rec = Recorder::default();
    let out = simulate(&model, &mut rec);
    assert_eq!(out.status, RunStatus::Ok);
    let k_us = out
        .metrics
        .dynamic
        .as_ref()
        .unwrap()
        .linear
        .understeer_rad_per_g;
    let l = model.wheelbase_m;
    // Steady state between x = 40 and 60 m (the arc's heading is below 50°).
    let steady: Vec<_> = rec
        .rows
        .iter()
        .filter_map(|r| r.dynamic().map(|d| d.outputs))
        .filter(|d| d.path_x_m > 40.0 && d.path_x_m < 60.0)
        .collect();
    assert!(steady.len() > 1000);
    for d in steady.iter().step_by(100) {
        let (x, y) = (d.path_x_m, d.path_y_m);
        let off = ((x * x + (radius - y).powi(2)).sqrt() - radius).abs();
        assert!(off < 0.05, "radial offset {off} m at x = {x}");
        let ay = d.ay_mps2;
        let expected = l / radius + k_us * ay / GRAVITY;
        let steer = d.steer_rad[0];
        assert!(
            (steer - expected).abs() < 0.02 * expected,
            "steer {steer} rad, expected L/R + K_us·a_y = {expected} rad (K_us {k_us} rad/g, a_y {ay})"
        );
    }
    // The understeer part is really there (not just L/R).
    let last = steady.last().unwrap();
    assert!(k_us * last.ay_mps2 / GRAVITY > 0.05 * l / radius);
}

/// The lane-change path error is smallest at a sensible preview time: a short preview
/// (0.3 s) overcorrects into a weave, a long one (1.2 s) cuts the corners.
#[test]
fn track_path_error_falls_when_the_preview_time_is_tuned() {
    let deviation = |tp: f64| {
        let m = iso(&[
            ("/manoeuvre/iso3888_2/entry_speed_kph", json!(40.0)),
            ("/manoeuvre/iso3888_2/driver/preview_time_s", json!(tp)),
        ]);
        let out = simulate(&m, &mut Discard);
        out.metrics.track.unwrap().max_path_deviation_m
    };
    let tuned = deviation(0.6);
    let short = deviation(0.3);
    let long = deviation(1.2);
    assert!(tuned < short && tuned < long, "{short} {tuned} {long}");
}

#[test]
fn track_driver_respects_rate_and_steer_limits() {
    let m = iso(&[
        (
            "/manoeuvre/iso3888_2/driver/max_steer_rate_deg_s",
            json!(20.0),
        ),
        ("/manoeuvre/iso3888_2/driver/max_steer_deg", json!(5.0)),
    ]);
    let out = simulate(&m, &mut Discard);
    let t = out.metrics.track.unwrap();
    assert!(t.peak_steer_rate_deg_s <= 20.0 + 1e-9);
    assert!(t.peak_steer_deg <= 5.0 + 1e-9);
}

/// Without a manoeuvre section the run is the `steering` profile; a `steering_sine`
/// manoeuvre with the same numbers gives the identical run, bit for bit.
#[test]
fn track_default_manoeuvre_is_the_steering_profile() {
    let dynamic = root().join("studies/base/peugeot307_dynamic.json");
    let plain = load(&dynamic, &[]);
    let mut doc = pushrod::json::read_value(&dynamic).unwrap();
    doc["manoeuvre"] = json!({"steering_sine": {"amplitude_deg": 10.8, "period_s": 0.7}});
    let sine = VehicleModel::from_document(&doc, "sine", dynamic.parent().unwrap()).unwrap();
    let (mut a, mut b) = (Recorder::default(), Recorder::default());
    let oa = simulate(&plain, &mut a);
    let ob = simulate(&sine, &mut b);
    assert_eq!(oa.status, ob.status);
    assert_eq!(a.rows.len(), b.rows.len());
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        let (da, db) = (ra.dynamic().unwrap().outputs, rb.dynamic().unwrap().outputs);
        assert_eq!(da.normal_force_n, db.normal_force_n);
        assert_eq!(da.steer_rad, db.steer_rad);
    }
    assert!(oa.metrics.track.is_none());
    let json = serde_json::to_value(&oa.metrics).unwrap();
    assert!(json.get("cones_struck").is_none());
    let json = serde_json::to_value(&simulate(&iso(&[]), &mut Discard).metrics).unwrap();
    assert!(json.get("cones_struck").is_some());
}

#[test]
fn track_needs_the_dynamic_model_and_valid_points() {
    let mut doc = pushrod::json::read_value(&iso_path()).unwrap();
    pushrod::json::set_pointer(&mut doc, "/model", json!("quasi_static")).unwrap();
    let err = VehicleModel::from_document(&doc, "v.json", iso_path().parent().unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("/manoeuvre"), "{err}");
    let mut doc = pushrod::json::read_value(&iso_path()).unwrap();
    pushrod::json::set_pointer(
        &mut doc,
        "/manoeuvre",
        json!({"path": {"points": [[0.0, 0.0], [0.0, 1.0]], "body": {"length_m": 4.0, "front_overhang_m": 0.8}}}),
    )
    .unwrap();
    let err = VehicleModel::from_document(&doc, "v.json", iso_path().parent().unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("/manoeuvre/path/points/1/0"), "{err}");
}

/// The critical entry speed through ISO 3888-2 (greatest speed with no wheel lift) within
/// 20 simulations at 0.1 km/h, checked by separate runs at answer·(1 ± 1 %).
#[test]
fn track_critical_speed_bisection_brackets_the_lift_threshold() {
    use pushrod::vehicle::critical::{at_entry_speed, critical_entry_speed, passes_without_lift};
    let model = iso(&[]);
    let found = critical_entry_speed(&model, 20.0, 100.0, 0.1);
    assert!(found.evaluations <= 20, "{} simulations", found.evaluations);
    let v = found
        .speed_kph
        .expect("the paper vehicle passes at 20 km/h");
    assert!(!found.saturated);
    assert!(found.bracket_kph[1] - found.bracket_kph[0] <= 0.1);
    let run = |s: f64| passes_without_lift(&simulate(&at_entry_speed(&model, s), &mut Discard));
    assert!(run(v * 0.99), "passes below the answer {v}");
    assert!(!run(v * 1.01), "fails above the answer {v}");
    eprintln!(
        "critical entry speed {v:.2} km/h in {} simulations",
        found.evaluations
    );
}

/// The critical entry speeds of the paper vehicle through ISO 3888-2 (the figures of
/// docs/manoeuvres.md): stiffening the front in roll, by the front VSA of the shipped file or
/// by a front anti-roll bar instead, raises the speed at which a wheel first lifts.
#[test]
fn track_critical_speeds_rise_with_front_roll_stiffness() {
    use pushrod::vehicle::critical::critical_entry_speed;
    let speed = |patches: &[(&str, Value)]| {
        let found = critical_entry_speed(&iso(patches), 20.0, 100.0, 0.1);
        found
            .speed_kph
            .unwrap_or_else(|| panic!("a critical speed in 20–100 km/h: {found:?}"))
    };
    let without = speed(&[("/vsa/springs", json!(0.0))]);
    let vsa = speed(&[]);
    let arb = speed(&[
        ("/vsa/springs", json!(0.0)),
        ("/dynamic/front_anti_roll_bar_nm_per_rad", json!(20_000.0)),
    ]);
    eprintln!("critical entry speeds: no VSA {without:.1}, front VSA {vsa:.1}, ARB {arb:.1} km/h");
    assert!(vsa > without + 1.0, "front VSA {vsa} vs none {without}");
    assert!(arb > without + 1.0, "front ARB {arb} vs none {without}");
}

/// ISO 3888-1 is drivable too: the run covers the 110 m track and reports its metrics.
#[test]
fn track_iso3888_1_runs_through_the_whole_track() {
    let mut doc = pushrod::json::read_value(&iso_path()).unwrap();
    let spec = doc["manoeuvre"]["iso3888_2"].clone();
    doc["manoeuvre"] = json!({ "iso3888_1": spec });
    doc["manoeuvre"]["iso3888_1"]["entry_speed_kph"] = json!(40.0);
    let m = VehicleModel::from_document(&doc, "iso1", iso_path().parent().unwrap()).unwrap();
    let mut rec = Recorder::default();
    let out = simulate(&m, &mut rec);
    assert_eq!(out.status, RunStatus::Ok);
    let last = rec.rows.last().unwrap().dynamic().unwrap().outputs;
    assert!(last.path_x_m > 110.0);
    let t = out.metrics.track.unwrap();
    assert!(t.max_path_deviation_m > 0.0 && t.peak_steer_deg > 0.0);
}

/// `pushrod simulate` of the shipped ISO 3888-2 vehicle draws the track: top view, steer
/// and a_y against distance, and `track.csv`.
#[test]
fn track_simulate_writes_the_track_figures() {
    let dir = crate::common::cli::Dir::new();
    let out = dir.join("out");
    dir.command()
        .arg("simulate")
        .arg(iso_path())
        .arg("--out")
        .arg(&out)
        .run_ok();
    for file in ["track.svg", "track_steer.svg", "track_ay.svg", "track.csv"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let svg = std::fs::read_to_string(out.join("track.svg")).unwrap();
    assert!(svg.contains("cones") && svg.contains("reference path"));
    let csv = std::fs::read_to_string(out.join("track.csv")).unwrap();
    assert!(csv.starts_with("t_s,x_m,y_m,y_ref_m"));
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert!(metrics["metrics"]["cones_struck"].is_u64());
}

/// A vehicle with a `critical_speed` section runs the search and then the vehicle at its
/// answer: the outputs are those of a separate run at that speed, with the search's
/// metrics added.
#[test]
fn track_critical_speed_section_runs_the_vehicle_at_its_answer() {
    use pushrod::vehicle::critical::at_entry_speed;
    use pushrod::vehicle::spec::CriticalSpeedSpec;
    let mut model = iso(&[]);
    model.critical_speed = Some(CriticalSpeedSpec {
        min_kph: 20.0,
        max_kph: 100.0,
        resolution_kph: 0.1,
    });
    let out = pushrod::vehicle::run(&model, &mut Discard);
    let c = out.metrics.critical.expect("critical metrics");
    let v = c.speed_kph.expect("a critical speed");
    assert!(c.simulations <= 20 && !c.saturated, "{c:?}");
    assert_eq!(out.status, RunStatus::Ok);
    assert!(out.metrics.lift_time_s.is_none());
    model.critical_speed = None;
    let separate = simulate(&at_entry_speed(&model, v), &mut Discard);
    assert_eq!(
        out.metrics.wheel_lift_margin,
        separate.metrics.wheel_lift_margin
    );
    assert_eq!(out.metrics.steps, separate.metrics.steps);
    let faster = simulate(&at_entry_speed(&model, v + 0.1), &mut Discard);
    assert!(
        faster.status != RunStatus::Ok || faster.metrics.lift_time_s.is_some(),
        "fails within the resolution above the answer {v}"
    );
}
