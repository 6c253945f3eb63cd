//! The double-lane-change simulation against independent truths (issue 4).

use crate::common::*;
use approx::assert_relative_eq;
use pushrod::vehicle::quasi_static::Row;
use pushrod::vehicle::run::Recorder;
use pushrod::vehicle::{GRAVITY, RunStatus, VehicleModel, simulate};
use serde_json::json;

fn run(model: &VehicleModel) -> (pushrod::vehicle::RunOutcome, Vec<Row>) {
    let mut recorder = Recorder::default();
    let outcome = simulate(model, &mut recorder);
    let rows = recorder.rows.iter();
    (
        outcome,
        rows.map(|r| *r.quasi_static().expect("a quasi-static row"))
            .collect(),
    )
}

/// The "always-true check" of docs/model.md (*One time step*): at every step the lateral
/// forces balance the d'Alembert load, F_L,left + F_L,right = PT·m_s·a_y (what the slip
/// solve must achieve), and the roll-moment balance about the left contact holds with the
/// recorded CG, track and contact positions. (The vertical sum F_N,left + F_N,right =
/// PT·m_s·g is checked too, but it holds by construction of the statics.)
#[test]
fn lateral_and_roll_moment_balance_at_every_step() {
    for patches in [
        vec![],
        vec![("/vsa/springs", json!(0))],
        vec![("/cg/lateral_m", json!(0.05))],
    ] {
        let model = vehicle_with(&patches);
        let (_, rows) = run(&model);
        assert!(rows.len() > 100);
        let m = model.axle_mass_kg;
        let weight = m * GRAVITY;
        for row in &rows {
            let o = &row.outputs;
            let vertical = o.normal_force_n[0] + o.normal_force_n[1] - weight;
            assert!(vertical.abs() <= 1e-6 * weight, "t = {}: {vertical}", o.t_s);
            let lateral = o.lateral_force_n[0] + o.lateral_force_n[1] - m * o.ay_mps2;
            assert!(lateral.abs() <= 1e-6 * weight, "t = {}: {lateral}", o.t_s);
            // Moments about the left contact (road level), positive about +x.
            let [yl, yr] = o.contact_y_m;
            // cg_m is relative to the contacts' midpoint (lateral) and the road (height).
            let [cg_y, zg] = o.cg_m;
            let yg = cg_y + 0.5 * (yl + yr);
            let moment = o.normal_force_n[1] * (yr - yl) - weight * (yg - yl) + m * o.ay_mps2 * zg;
            assert!(
                moment.abs() <= 1e-6 * weight * o.track_m,
                "t = {}: {moment}",
                o.t_s
            );
            assert_relative_eq!(yl - yr, o.track_m, max_relative = 1e-12);
        }
    }
}

/// δ = 0: the loads stay at PT·m_s·g/2, no roll, struts at rest (to the slip solve's
/// tolerance, here 1e-12 rad: an error of ε in the root α_i = 0 moves the struts at about
/// 30·ε m/s, so the default 1e-10 rad would allow 3e-9 m/s).
#[test]
fn straight_run_keeps_static_loads() {
    let model = vehicle_with(&[
        ("/steering/profile/sine/amplitude_deg", json!(0.0)),
        ("/simulation/slip_tolerance_rad", json!(1e-12)),
    ]);
    let (outcome, rows) = run(&model);
    assert_eq!(outcome.status, RunStatus::Ok);
    let half = 0.5 * model.axle_mass_kg * GRAVITY;
    for row in &rows {
        let o = &row.outputs;
        assert_relative_eq!(o.normal_force_n[0], half, max_relative = 1e-9);
        assert_relative_eq!(o.normal_force_n[1], half, max_relative = 1e-9);
        assert!(o.roll_rad.abs() < 1e-9, "{}", o.roll_rad);
        assert!(o.strut_rate_mps[0].abs() < 1e-9 && o.strut_rate_mps[1].abs() < 1e-9);
        assert!(o.ay_mps2.abs() < 1e-7, "t = {}: a_y {}", o.t_s, o.ay_mps2);
    }
    assert_relative_eq!(outcome.metrics.wheel_lift_margin, 1.0, max_relative = 1e-9);
}

/// Steering the mirrored profile (parallel steer, so the steering itself is mirror
/// symmetric) gives the mirror image: left and right swap, lateral quantities change sign.
#[test]
fn mirrored_steering_mirrors_the_results() {
    let base = [("/steering/ackermann", json!("parallel"))];
    let (a, rows_a) = run(&vehicle_with(&base));
    let (b, rows_b) = run(&vehicle_with(&[
        base[0].clone(),
        ("/steering/profile/sine/amplitude_deg", json!(-10.8)),
    ]));
    assert_eq!(a.status, b.status);
    assert_eq!(rows_a.len(), rows_b.len());
    let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-8 * scale;
    for (ra, rb) in rows_a.iter().zip(&rows_b) {
        let (oa, ob) = (&ra.outputs, &rb.outputs);
        assert!(
            close(oa.normal_force_n[0], ob.normal_force_n[1], 1e4),
            "t = {}",
            oa.t_s
        );
        assert!(
            close(oa.lateral_force_n[0], -ob.lateral_force_n[1], 1e4),
            "t = {}",
            oa.t_s
        );
        assert!(close(oa.alpha_rad[0], -ob.alpha_rad[1], 1.0));
        assert!(close(oa.roll_rad, -ob.roll_rad, 1.0));
        assert!(close(oa.strut_length_m[0], ob.strut_length_m[1], 1.0));
    }
    assert_relative_eq!(
        a.metrics.wheel_lift_margin,
        b.metrics.wheel_lift_margin,
        max_relative = 1e-8
    );
}

/// With springs 1e4× stiffer the vehicle is rigid: the inside load tends to
/// PT·m_s·(g/2 − a_y·h/t). This is also the stiff case (K·MR²·dt/C ≈ 2·10⁵) that the default
/// integrator must handle; explicit Euler cannot.
#[test]
fn rigid_limit_matches_the_rigid_axle() {
    let model = vehicle_with(&[
        ("/spring/rate_n_per_m", json!(4.0e8)),
        ("/vsa/springs", json!(0)),
    ]);
    let (outcome, rows) = run(&model);
    assert_eq!(outcome.status, RunStatus::Ok);
    let (h, t) = (0.8, 1.4);
    let m = model.axle_mass_kg;
    let mut checked = 0;
    for row in &rows {
        let o = &row.outputs;
        let rigid = m * (GRAVITY / 2.0 - o.ay_mps2 * h / t);
        if rigid.abs() > 500.0 {
            assert!(
                (o.normal_force_n[0] - rigid).abs() <= 0.005 * rigid.abs(),
                "t = {}: {} vs {rigid}",
                o.t_s,
                o.normal_force_n[0]
            );
            checked += 1;
        }
    }
    assert!(checked > 1000);
    let euler = vehicle_with(&[
        ("/spring/rate_n_per_m", json!(4.0e8)),
        ("/vsa/springs", json!(0)),
        ("/simulation/integrator", json!("euler")),
    ]);
    let (outcome, _) = run(&euler);
    assert_ne!(
        outcome.status,
        RunStatus::Ok,
        "explicit Euler is unstable here"
    );
}

/// The motion ratio and every rate of the corner's velocity analysis equal central finite
/// differences of the exact position solve, over ±80 mm of strut travel.
#[test]
fn corner_rates_match_finite_differences_of_positions() {
    let model = vehicle_with(&[]);
    let corner = &model.corner;
    let l0 = corner.static_strut_length();
    let h = 1e-5;
    for i in -8..=8 {
        let l = l0 + 0.01 * i as f64;
        let p = corner.pose(l).expect("pose in range");
        let (plus, minus) = (corner.pose(l + h).unwrap(), corner.pose(l - h).unwrap());
        let fd = (plus.contact - minus.contact) / (2.0 * h);
        assert_relative_eq!(
            p.contact_rate.x,
            fd.x,
            epsilon = 1e-8,
            max_relative = TOL_FD
        );
        assert_relative_eq!(
            p.contact_rate.y,
            fd.y,
            epsilon = 1e-8,
            max_relative = TOL_FD
        );
        let fd_vsa = (plus.vsa_length - minus.vsa_length) / (2.0 * h);
        assert_relative_eq!(p.vsa_rate, fd_vsa, epsilon = 1e-8, max_relative = TOL_FD);
        let fd_up = (plus.upright_angle - minus.upright_angle) / (2.0 * h);
        assert_relative_eq!(p.upright_rate, fd_up, epsilon = 1e-8, max_relative = TOL_FD);
        assert!(corner.closure_error(&p) < 1e-12);
    }
    // docs/model.md (*The linkage*): the default layout's motion ratio lies between 0.84 and 0.95.
    let mr = (1.0 / corner.pose(l0).unwrap().contact_rate.y).abs();
    assert!((0.84..=0.95).contains(&mr), "{mr}");
}

/// RK4 converges: the margin changes by less than 1e-3 from dt = 1 ms to 0.5 ms, and the
/// default exponential integrator agrees with RK4 at 0.5 ms to the same level.
#[test]
fn time_step_convergence() {
    let margin = |integrator: &str, dt: f64| {
        let model = vehicle_with(&[
            ("/simulation/integrator", json!(integrator)),
            ("/simulation/dt_s", json!(dt)),
        ]);
        let (outcome, _) = run(&model);
        assert_eq!(outcome.status, RunStatus::Ok);
        outcome.metrics.wheel_lift_margin
    };
    let rk4_1 = margin("rk4", 1e-3);
    let rk4_05 = margin("rk4", 5e-4);
    assert!((rk4_1 - rk4_05).abs() < 1e-3, "{rk4_1} vs {rk4_05}");
    let exp_1 = margin("exponential", 1e-3);
    assert!((exp_1 - rk4_05).abs() < 1e-3, "{exp_1} vs {rk4_05}");
}

/// No VSA is K_VSA = 0 exactly: zero springs, zero spring rate, zero lever position and a
/// zero-stiffness VSA on a different line all give bit-identical runs.
#[test]
fn no_vsa_equals_zero_vsa_stiffness() {
    let reference = run(&vehicle_with(&[("/vsa/springs", json!(0))])).1;
    for patches in [
        vec![("/vsa/spring_rate_n_per_m", json!(0.0))],
        vec![("/vsa/lever_position_m", json!(0.0))],
        vec![
            ("/vsa/springs", json!(0)),
            ("/hardpoints/vsa_rocker", json!([0.30, 0.65])),
            ("/hardpoints/vsa_chassis", json!([0.05, 0.60])),
        ],
    ] {
        let rows = run(&vehicle_with(&patches)).1;
        assert_eq!(rows.len(), reference.len());
        for (a, b) in rows.iter().zip(&reference) {
            assert_eq!(a.outputs.normal_force_n, b.outputs.normal_force_n);
            assert_eq!(a.outputs.strut_length_m, b.outputs.strut_length_m);
            assert_eq!(a.outputs.alpha_rad, b.outputs.alpha_rad);
        }
    }
}

/// Ride frequency of the default vehicle from eqs. (3)–(4) by hand, with the motion ratio
/// from a finite difference of the position solve.
#[test]
fn ride_frequency_by_hand() {
    let model = vehicle_with(&[]);
    let corner = &model.corner;
    let l0 = corner.static_strut_length();
    let h = 1e-6;
    let dz = (corner.pose(l0 + h).unwrap().contact.y - corner.pose(l0 - h).unwrap().contact.y)
        / (2.0 * h);
    let mr = 1.0 / dz.abs();
    // The VSA shares the strut line: MR_VSA = MR. K_VSA = n·k_v·(r/ℓ_out)² = 2·20000·1².
    let k_w = 40_000.0 * mr * mr + 40_000.0 * mr * mr;
    let k_p = 200_000.0;
    let k_eq = k_p * k_w / (k_p + k_w);
    let w_n = (k_eq / (1400.0 * 0.6)).sqrt() / (2.0 * std::f64::consts::PI);
    let (outcome, _) = run(&model);
    assert_relative_eq!(outcome.metrics.ride_frequency_hz, w_n, max_relative = 1e-8);
    let per_corner = vehicle_with(&[("/ride_frequency_mass", json!("per_corner"))]);
    let (outcome, _) = run(&per_corner);
    assert_relative_eq!(
        outcome.metrics.ride_frequency_hz,
        w_n * 2f64.sqrt(),
        max_relative = 1e-8
    );
}

/// A left turn gives leftward lateral force on both tires and positive roll. The quasi-static
/// load transfer follows a_y with only the strut's short lag, so the smallest normal force
/// comes just after a steer peak (peaks of |δ| at 0.175 + 0.35·k s): with the 40 kN/m VSA at
/// the third one, 0.875 s (the mirrored lane return makes 0.525 s and 0.875 s two right-hand
/// peaks in a row; the second finds the struts already compressed). The paper's lift at
/// 0.52 s is at the second peak.
#[test]
fn signs_and_the_paper_landmark() {
    let model = vehicle_with(&[]);
    let (outcome, rows) = run(&model);
    let at = |t: f64| {
        rows.iter()
            .find(|r| (r.outputs.t_s - t).abs() < 1e-9)
            .unwrap()
            .outputs
    };
    let first_turn = at(0.175);
    assert!(first_turn.lateral_force_n[0] > 0.0 && first_turn.lateral_force_n[1] > 0.0);
    assert!(first_turn.ay_mps2 > 0.0 && first_turn.roll_rad > 0.0);
    assert!(first_turn.normal_force_n[0] < first_turn.normal_force_n[1]);
    assert_eq!(outcome.status, RunStatus::Ok);
    let t = outcome.metrics.min_margin_time_s;
    assert!((0.875..=0.885).contains(&t), "smallest margin at {t} s");
}

/// Integrator order on the (non-stiff) paper vehicle: halving the step cuts the error of the
/// strut length at t = 0.3 s by about 2ᵖ (Euler p = 1, ETD2RK p = 2, RK4 p = 4), against an
/// RK4 reference at dt = 1/16 ms; and at equal steps the higher order is the more accurate.
#[test]
fn integrator_orders() {
    let strut_at = |integrator: &str, dt: f64| {
        let model = vehicle_with(&[
            ("/simulation/integrator", json!(integrator)),
            ("/simulation/dt_s", json!(dt)),
            ("/simulation/duration_s", json!(0.3)),
        ]);
        let (outcome, rows) = run(&model);
        assert_eq!(outcome.status, RunStatus::Ok);
        let last = rows.last().unwrap().outputs;
        assert!((last.t_s - 0.3).abs() < 1e-9);
        last.strut_length_m[0]
    };
    let reference = strut_at("rk4", 0.001 / 16.0);
    let error = |integrator: &str, dt: f64| (strut_at(integrator, dt) - reference).abs();
    for (integrator, order, dt) in [
        ("euler", 1.0, 2e-3),
        ("exponential", 2.0, 2e-3),
        ("rk4", 4.0, 1e-2),
    ] {
        let ratio = error(integrator, dt) / error(integrator, dt / 2.0);
        let expected = 2f64.powf(order);
        assert!(
            ratio > 0.7 * expected && ratio < 1.4 * expected,
            "{integrator}: error ratio {ratio}, expected about {expected}"
        );
    }
    let dt = 2e-3;
    assert!(error("euler", dt) > error("exponential", dt));
    assert!(error("exponential", dt) > error("rk4", dt));
}

/// Stiff design (VSA 200× the paper's, K·MR²·dt/C ≈ 3600): the default integrator stays
/// stable and its margin is converged in the step; RK4 is not stable there.
#[test]
fn stiff_designs_are_stable_with_the_default_integrator() {
    let stiff = [("/vsa/spring_rate_n_per_m", json!(4.0e6))];
    let margin = |dt: f64, integrator: &str| {
        let model = vehicle_with(&[
            stiff[0].clone(),
            ("/simulation/dt_s", json!(dt)),
            ("/simulation/integrator", json!(integrator)),
        ]);
        run(&model).0
    };
    let coarse = margin(1e-3, "exponential");
    let fine = margin(2.5e-4, "exponential");
    assert_eq!(coarse.status, RunStatus::Ok);
    assert!((coarse.metrics.wheel_lift_margin - fine.metrics.wheel_lift_margin).abs() < 1e-3);
    assert_ne!(margin(1e-3, "rk4").status, RunStatus::Ok);
}

/// The closed-form step (normal forces from the whole-vehicle balance, strut forces by
/// virtual power on each corner) equals the generic Davies network statics of the full
/// roll-plane linkage at the same pose, all along runs with and without VSA, a lateral CG and
/// bump stops; and the roll rate equals the network's circuit-law solution.
#[test]
fn closed_form_step_equals_the_davies_network() {
    use pushrod::vehicle::network::RollPlaneNetwork;
    use pushrod::vehicle::quasi_static::step::State;
    for patches in [
        vec![],
        vec![
            ("/vsa/springs", json!(0)),
            ("/bump_stops/enabled", json!(true)),
        ],
        vec![
            ("/cg/lateral_m", json!(0.04)),
            ("/hardpoints/vsa_chassis", json!([0.05, 0.70])),
        ],
    ] {
        let model = vehicle_with(&patches);
        let (_, rows) = run(&model);
        let mut checked = 0;
        for row in rows.iter().step_by(37) {
            let o = &row.outputs;
            let state = State {
                strut_m: o.strut_length_m,
                drift_m: 0.0,
            };
            let net = RollPlaneNetwork::at(&model, &state, o).expect("network at the pose");
            let statics = net.statics(&model, o);
            assert!(statics.ok, "t = {}", o.t_s);
            for side in 0..2 {
                assert_relative_eq!(
                    statics.normal_force_n[side],
                    o.normal_force_n[side],
                    epsilon = 1e-6,
                    max_relative = 1e-7
                );
                assert_relative_eq!(
                    statics.strut_force_n[side],
                    o.strut_force_n[side],
                    epsilon = 1e-6,
                    max_relative = 1e-7
                );
            }
            let slide = -model.speed_m_per_s * o.alpha_rad[0].tan();
            let roll_rate = net.roll_rate(o.strut_rate_mps, slide);
            assert_relative_eq!(
                roll_rate,
                o.roll_rate_rad_s,
                epsilon = 1e-9,
                max_relative = 1e-7
            );
            checked += 1;
        }
        assert!(checked > 30);
    }
}

mod robustness {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

        /// Any valid design, however extreme, ends with a status and finite metrics: never a
        /// panic, never a NaN among the metrics of the steps taken (issue 4: "a run never
        /// panics").
        #[test]
        fn extreme_designs_end_with_a_status(
            spring in 0.0f64..1e8,
            damper in 10.0f64..1e5,
            vsa in 0.0f64..1e7,
            height in 0.1f64..2.0,
            speed in 1.0f64..200.0,
            amplitude in -40.0f64..40.0,
            rocker_y in -0.05f64..0.05,
            dt in 2e-4f64..1e-2,
            integrator in prop::sample::select(vec!["exponential", "rk4", "euler"]),
        ) {
            let mut doc = paper_document();
            let patches = [
                ("/spring/rate_n_per_m", json!(spring)),
                ("/damper/coefficient_n_s_per_m", json!(damper)),
                ("/vsa/spring_rate_n_per_m", json!(vsa)),
                ("/cg/height_m", json!(height)),
                ("/speed_kph", json!(speed)),
                ("/steering/profile/sine/amplitude_deg", json!(amplitude)),
                ("/hardpoints/pushrod_rocker/0", json!(0.40 + rocker_y)),
                ("/simulation/dt_s", json!(dt)),
                ("/simulation/integrator", json!(integrator)),
            ];
            for (pointer, value) in patches {
                pushrod::json::set_pointer(&mut doc, pointer, value).unwrap();
            }
            let base = paper_vehicle_path();
            if let Ok(model) = VehicleModel::from_document(&doc, "fuzz", base.parent().unwrap()) {
                let (outcome, _) = run(&model);
                let m = &outcome.metrics;
                // Null (NaN) only for a run that failed before its first step.
                prop_assert!(m.steps == 0 || m.wheel_lift_margin.is_finite());
                prop_assert!(m.ride_frequency_hz.is_finite());
                prop_assert!(m.max_roll_deg.is_finite());
                if outcome.status == RunStatus::Ok {
                    prop_assert!(m.max_closure_error_m < 1e-9);
                }
            }
        }
    }
}

/// The switching VSA: soft (r_min) in a straight line, stiff (r_max) while steering, the
/// springs never moved faster than the motor allows; the ride frequency is the soft one, and
/// the margin lies between the fixed soft and fixed stiff designs, closer to stiff the faster
/// the motor.
#[test]
fn switching_vsa_follows_its_schedule_at_the_motor_speed() {
    let switching = |speed: f64| {
        vehicle_with(&[
            ("/vsa/schedule", json!("switching")),
            ("/vsa/lever_position_m", json!([0.02, 0.1])),
            ("/vsa/motor_speed_m_per_s", json!(speed)),
            ("/steering/lead_in_s", json!(0.1)),
        ])
    };
    let model = switching(0.5);
    let (outcome, rows) = run(&model);
    assert_eq!(outcome.status, RunStatus::Ok);
    let (n_kv, l_out, dt) = (2.0 * 20_000.0, 0.1, 1e-3);
    let r_of = |row: &Row| l_out * (row.outputs.vsa_stiffness_n_per_m / n_kv).sqrt();
    assert!((r_of(&rows[0]) - 0.02).abs() < 1e-12, "soft while straight");
    let mut reached_stiff = false;
    for pair in rows.windows(2) {
        let step = (r_of(&pair[1]) - r_of(&pair[0])).abs();
        assert!(step <= 0.5 * dt + 1e-12, "moved {step} m in one step");
        reached_stiff |= (r_of(&pair[1]) - 0.1).abs() < 1e-12;
    }
    assert!(reached_stiff);
    let fixed = |r: f64| {
        let m = vehicle_with(&[
            ("/vsa/lever_position_m", json!(r)),
            ("/steering/lead_in_s", json!(0.1)),
        ]);
        run(&m).0
    };
    let (soft, stiff) = (fixed(0.02), fixed(0.1));
    assert_relative_eq!(
        outcome.metrics.ride_frequency_hz,
        soft.metrics.ride_frequency_hz,
        max_relative = 1e-12
    );
    let slow = run(&switching(0.05)).0.metrics.wheel_lift_margin;
    let fast = run(&switching(5.0)).0.metrics.wheel_lift_margin;
    let (lo, hi) = (
        soft.metrics.wheel_lift_margin,
        stiff.metrics.wheel_lift_margin,
    );
    assert!(
        lo < slow && slow < fast && fast <= hi + 1e-9,
        "{lo} < {slow} < {fast} ≤ {hi}"
    );
}

/// Issue 10: `cg_y_m` is the CG relative to the contacts' midpoint, not to a road origin that
/// moves with the integrated slide: it stays within the roll geometry (|y| ≤ h·|sin φ| plus
/// the track's asymmetry) while the contacts slide metres sideways.
#[test]
fn issue_10_cg_is_relative_to_the_contacts_midpoint() {
    let model = vehicle_with(&[]);
    let (_, rows) = run(&model);
    let mut slide: f64 = 0.0;
    for row in &rows {
        let o = &row.outputs;
        slide = slide.max(o.contact_y_m[0].abs());
        let bound = model.cg[1] * o.roll_rad.sin().abs() + 0.05;
        assert!(o.cg_m[0].abs() <= bound, "t = {}: {}", o.t_s, o.cg_m[0]);
    }
    assert!(slide > 1.0, "the contacts slide sideways: {slide} m");
}
