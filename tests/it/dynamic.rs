//! The dynamic vehicle (docs/model-dynamic.md) against independent truths: the linear yaw–roll model's
//! reference values (`tests/data/dynamics.md`), closed-form steady turns, symmetry, energy,
//! unilateral contact, integrator order and stability, and a property test over extreme
//! designs.

use std::path::{Path, PathBuf};

use crate::common::root;
use nalgebra::DMatrix;
use pushrod::vehicle::dynamic::{self, DynamicModel, eval};
use pushrod::vehicle::run::{Discard, Recorder, Row};
use pushrod::vehicle::{RunStatus, VehicleModel, simulate};
use serde_json::{Value, json};

fn dynamic_path() -> PathBuf {
    root().join("studies/base/peugeot307_dynamic.json")
}

/// The shipped dynamic vehicle with JSON-pointer patches.
fn vehicle(patches: &[(&str, Value)]) -> VehicleModel {
    let path = dynamic_path();
    let mut doc = pushrod::json::read_value(&path).expect("dynamic vehicle reads");
    for (pointer, value) in patches {
        pushrod::json::set_pointer(&mut doc, pointer, value.clone()).expect("patch applies");
    }
    VehicleModel::from_document(
        &doc,
        "test vehicle",
        path.parent().unwrap_or(Path::new(".")),
    )
    .unwrap_or_else(|e| panic!("test vehicle is valid: {e}"))
}

fn dm(model: &VehicleModel) -> &DynamicModel {
    model.dynamic.as_ref().expect("a dynamic vehicle")
}

/// The test vehicle of `tests/data/dynamics.md`: the shipped dynamic vehicle with vertically
/// rigid tires (K_p = `kp`), no relaxation, no ARB, VSA at `vsa_springs` × 20 kN/m.
fn oracle_vehicle(vsa_springs: f64, kp: f64, extra: &[(&str, Value)]) -> VehicleModel {
    let mut patches = vec![
        ("/vsa/springs", json!(vsa_springs)),
        ("/tire/vertical_stiffness_n_per_m", json!(kp)),
        ("/dynamic/relaxation_length_m", json!(0.0)),
        ("/steering/ackermann", json!("parallel")),
    ];
    patches.extend(extra.iter().cloned());
    vehicle(&patches)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The reference values of `tests/data/dynamics.md` (no VSA, VSA 40 kN/m).
struct Reference {
    springs: f64,
    k_phi: f64,
    roll_gradient_deg_per_g: f64,
    roll_alone: [f64; 2],
    yaw_mode: [f64; 2],
    roll_mode: [f64; 2],
}

const REFERENCES: [Reference; 2] = [
    Reference {
        springs: 0.0,
        k_phi: 59_768.8,
        roll_gradient_deg_per_g: 11.378,
        roll_alone: [1.0353, 0.1917],
        yaw_mode: [0.331, 0.978],
        roll_mode: [0.941, 0.460],
    },
    Reference {
        springs: 2.0,
        k_phi: 94_537.6,
        roll_gradient_deg_per_g: 6.704,
        roll_alone: [1.3488, 0.1471],
        yaw_mode: [0.537, 0.920],
        roll_mode: [1.394, 0.486],
    },
];

/// The design's linear yaw–roll parameters reproduce the reference table (rigid tires: the
/// series tire roll stiffness is then negligible).
#[test]
fn linear_yaw_roll_parameters_match_the_reference() {
    for r in &REFERENCES {
        let model = oracle_vehicle(r.springs, 1e12, &[]);
        let d = dm(&model);
        let statics = eval::statics(&model, d).expect("static pose");
        let k_vsa = model.vsa.stiffness(model.vsa.r_soft_m);
        let lin = dynamic::yaw_roll(&model, d, &statics, k_vsa, false);
        assert!((statics.normal_force_n[0] - 4511.06).abs() < 0.01);
        assert!((statics.normal_force_n[2] - 3138.13).abs() < 0.01);
        assert!(
            rel(lin.cornering_stiffness_n_per_rad[0], 98_877.9) < 2e-6,
            "{lin:?}"
        );
        assert!(rel(lin.cornering_stiffness_n_per_rad[1], 77_516.6) < 2e-6);
        assert!(rel(lin.understeer_rad_per_g, 0.010278) < 1e-4);
        assert!(rel(lin.yaw_gain_per_s, 6.4895) < 1e-4);
        assert!((lin.roll_centre_m[0] - 0.0645).abs() < 1e-4);
        assert!((lin.e_m - 0.7213).abs() < 1e-4);
        let k_phi = lin.roll_stiffness_n_m_per_rad[0] + lin.roll_stiffness_n_m_per_rad[1];
        assert!(rel(k_phi, r.k_phi) < 1e-4, "{k_phi} vs {}", r.k_phi);
        let c_phi = lin.roll_damping_n_m_s_per_rad[0] + lin.roll_damping_n_m_s_per_rad[1];
        assert!(rel(c_phi, 2938.5) < 1e-4);
        let grad = lin.roll_gradient_rad_per_mps2.to_degrees() * 9.80665;
        assert!(rel(grad, r.roll_gradient_deg_per_g) < 1e-4, "{grad}");
        assert!(rel(lin.roll_alone[0], r.roll_alone[0]) < 1e-3);
        assert!(rel(lin.roll_alone[1], r.roll_alone[1]) < 1e-3);
        assert!(rel(lin.roll_mode[0], r.roll_mode[0]) < 2e-3, "{lin:?}");
        assert!((lin.roll_mode[1] - r.roll_mode[1]).abs() < 2e-3);
        let yaw = lin.yaw_mode.expect("oscillatory lateral/yaw mode");
        assert!(rel(yaw[0], r.yaw_mode[0]) < 3e-3, "{yaw:?}");
        assert!((yaw[1] - r.yaw_mode[1]).abs() < 2e-3);
    }
}

/// Eigenvalues of the numerically linearised dynamic model at the static, straight-running
/// state (complex, upper half-plane): (damped frequency \[Hz\], damping ratio).
fn linearised_modes(model: &VehicleModel) -> Vec<[f64; 2]> {
    let d = dm(model);
    let statics = eval::statics(model, d).expect("static pose");
    let x0 = dynamic::run::initial_state(model, d, &statics);
    let k_vsa = model.vsa.stiffness(model.vsa.r_soft_m);
    let f = |x: &[f64; eval::N]| dynamic::run::rates(model, d, 0.0, k_vsa, x).expect("rates");
    let mut jac = DMatrix::zeros(eval::N, eval::N);
    for j in 0..eval::N {
        let h = 1e-7 * (1.0 + x0[j].abs());
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (f(&xp), f(&xm));
        for i in 0..eval::N {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac.complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 1e-6)
        .map(|z| [z.im / std::f64::consts::TAU, -z.re / z.norm()])
        .collect()
}

/// Linearised modes as complex eigenvalues with positive imaginary part.
fn complex_modes(modes: &[[f64; 2]]) -> Vec<nalgebra::Complex<f64>> {
    modes
        .iter()
        .map(|m| {
            let omega_d = m[0] * std::f64::consts::TAU;
            let omega = omega_d / (1.0 - m[1] * m[1]).sqrt();
            nalgebra::Complex::new(-m[1] * omega, omega_d)
        })
        .collect()
}

/// The full nonlinear model, linearised numerically at the static state (linear tires,
/// near-rigid tires as the reference assumes), has the coupled yaw and roll modes of the
/// linear yaw–roll model of the same design. The linear model here uses the linkage's wheel
/// rate at the static load (dF_N/dz, which includes its geometric stiffness: +8 % over
/// K_s·MR² for the default hardpoints); with the textbook K_s·MR² it is the reference table
/// itself (`linear_yaw_roll_parameters_match_the_reference`). What remains is the model's
/// own physics the linear one leaves out: the inclined roll axis (the contacts' lateral
/// velocity from roll), the unsprung masses at the wheel centres, the tires' vertical
/// compliance, heave.
#[test]
fn linearised_model_has_the_linear_models_eigenvalues() {
    for r in &REFERENCES {
        let model = oracle_vehicle(
            r.springs,
            1e7,
            &[("/dynamic/lateral_tire_model", json!("linear"))],
        );
        let d = dm(&model);
        let statics = eval::statics(&model, d).expect("static pose");
        let k_vsa = model.vsa.stiffness(model.vsa.r_soft_m);
        let lin = dynamic::yaw_roll(&model, d, &statics, k_vsa, true);
        let got = complex_modes(&linearised_modes(&model));
        let want = complex_modes(&[lin.roll_mode, lin.yaw_mode.expect("oscillatory yaw mode")]);
        // (natural-frequency, decay-rate) tolerances: the roll mode also carries the inclined
        // roll axis (front 0.065 m, rear 0.10 m), which the linear model ignores: the contacts'
        // lateral velocity from roll (h_rc − h_axis)·φ̇ adds slip, −2.6 % and −5 % here.
        for (w, tol) in want.into_iter().zip([[0.03, 0.06], [0.02, 0.03]]) {
            let nearest = got
                .iter()
                .copied()
                .min_by(|p, q| (p - w).norm().total_cmp(&(q - w).norm()))
                .expect("modes");
            // Natural frequency |λ| and decay rate Re λ; the yaw mode is near critical damping
            // (ζ ≈ 0.98), where Im λ alone is ill-conditioned.
            assert!(
                rel(nearest.norm(), w.norm()) < tol[0] && rel(nearest.re, w.re) < tol[1],
                "springs {}: want {w}, got {nearest} among {got:?}",
                r.springs
            );
        }
        // And against the reference table directly: within the geometric stiffness's effect.
        let roll = got
            .iter()
            .copied()
            .min_by(|p, q| {
                let target = complex_modes(&[r.roll_mode])[0];
                (p - target).norm().total_cmp(&(q - target).norm())
            })
            .expect("roll mode");
        assert!(
            rel(roll.im / std::f64::consts::TAU, r.roll_mode[0]) < 0.06,
            "{roll}"
        );
    }
}

/// A small steer ramped in over 0.5 s and held: `deg` at the road wheels, run for `hold_s`.
fn step_steer(deg: f64, hold_s: f64) -> Vec<(&'static str, Value)> {
    vec![
        (
            "/steering/profile",
            json!({"table": {"points": [[0.0, 0.0], [0.5, deg], [0.5 + hold_s, deg]]}}),
        ),
        ("/dynamic/lateral_tire_model", json!("linear")),
    ]
}

fn last_row(model: &VehicleModel) -> (RunStatus, pushrod::vehicle::dynamic::DynOutputs) {
    let mut rec = Recorder::default();
    let out = simulate(model, &mut rec);
    let row = rec
        .rows
        .last()
        .expect("rows")
        .dynamic()
        .expect("dynamic row")
        .outputs;
    (out.status, row)
}

/// With linear tires and a small steer, the steady yaw-rate gain is the linear model's
/// (V/L)/(1 + K_us·V²/(g·L)) and the steady roll gradient is m_s·e/(K_φ − m_s·g·e).
#[test]
fn linear_tire_steady_turn_yaw_gain_and_roll_gradient() {
    for r in &REFERENCES {
        let model = oracle_vehicle(r.springs, 1e8, &step_steer(0.5, 4.5));
        let (status, row) = last_row(&model);
        assert_eq!(status, RunStatus::Ok);
        let gain = row.yaw_rate_rad_s / 0.5f64.to_radians();
        let gradient = row.roll_rad.to_degrees() / (row.ay_mps2 / 9.80665);
        eprintln!(
            "springs {} gain {gain} gradient {gradient} ay {} rdot",
            r.springs, row.ay_mps2
        );
        assert!(rel(gain, 6.4895) < 0.01, "yaw gain {gain}");
        assert!(
            rel(gradient, r.roll_gradient_deg_per_g) < 0.02,
            "roll gradient {gradient}"
        );
    }
}

/// The steady turn's load transfer splits between the axles as the roll-moment
/// distribution says (Milliken, *Race Car Vehicle Dynamics*, §18.4): per axle,
/// ΔF_N·t = K_φ,axle·φ + m_s,axle·a_y·h_rc + Σ m_u·a_y·h_wc, and the normal forces add up
/// to the weight.
#[test]
#[allow(clippy::needless_range_loop)]
fn steady_turn_roll_and_load_transfer_split() {
    let model = oracle_vehicle(2.0, 1e7, &step_steer(0.5, 4.5));
    let d = dm(&model);
    let statics = eval::statics(&model, d).expect("static pose");
    let lin = dynamic::yaw_roll(&model, d, &statics, 40_000.0, true);
    let (status, row) = last_row(&model);
    assert_eq!(status, RunStatus::Ok);
    let ay = row.ay_mps2;
    let weight = (1400.0 + 160.0) * 9.80665;
    let sum: f64 = row.normal_force_n.iter().sum();
    assert!(rel(sum, weight) < 1e-6, "{sum} vs {weight}");
    let m_s = 1400.0;
    let e = lin.e_m;
    let k_phi = lin.roll_stiffness_n_m_per_rad[0] + lin.roll_stiffness_n_m_per_rad[1];
    // The unsprung masses' lateral inertia acts on the corners at the wheel centres (0.3 m),
    // above the roll centres, and reaches the springs too.
    let axis = 0.6 * lin.roll_centre_m[0] + 0.4 * lin.roll_centre_m[1];
    let roll = (m_s * e + 160.0 * (0.3 - axis)) * ay / (k_phi - m_s * 9.80665 * e);
    assert!(
        rel(row.roll_rad, roll) < 0.02,
        "roll {} vs {roll}",
        row.roll_rad
    );
    let tracks = [row.track_m, 1.45];
    for axle in 0..2 {
        let (l, r) = (
            row.normal_force_n[2 * axle],
            row.normal_force_n[2 * axle + 1],
        );
        let transfer = 0.5 * (r - l);
        // Spring part K_φ,axle·φ plus the geometric part F_y,axle·h_rc (the axle's tire
        // lateral force through its roll centre).
        let lateral = row.lateral_force_n[2 * axle] + row.lateral_force_n[2 * axle + 1];
        let predicted = (lin.roll_stiffness_n_m_per_rad[axle] * row.roll_rad
            + lateral * lin.roll_centre_m[axle])
            / tracks[axle];
        assert!(
            rel(transfer, predicted) < 0.03,
            "axle {axle}: transfer {transfer} vs {predicted}"
        );
    }
}

/// A free roll decay (straight running, 1° initial roll) follows the linear yaw–roll model's
/// free response from the same initial state.
#[test]
fn free_roll_decay_follows_the_linear_prediction() {
    let model = oracle_vehicle(
        2.0,
        1e7,
        &[
            ("/dynamic/lateral_tire_model", json!("linear")),
            (
                "/steering/profile",
                json!({"table": {"points": [[0.0, 0.0], [2.0, 0.0]]}}),
            ),
            ("/dynamic/initial/roll_deg", json!(1.0)),
        ],
    );
    let d = dm(&model);
    let statics = eval::statics(&model, d).expect("static pose");
    let lin = dynamic::yaw_roll(&model, d, &statics, 40_000.0, true);
    let mut rec = Recorder::default();
    assert_eq!(simulate(&model, &mut rec).status, RunStatus::Ok);
    // Linear free response by RK4 at the simulation's step.
    let a = lin.system;
    let f =
        |x: [f64; 4]| -> [f64; 4] { std::array::from_fn(|i| (0..4).map(|j| a[i][j] * x[j]).sum()) };
    let phi0 = 1f64.to_radians();
    let mut x = [0.0, 0.0, phi0, 0.0];
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    let mut crossed = false;
    for row in &rec.rows {
        let dyn_row = row.dynamic().expect("dynamic row").outputs;
        worst = worst.max((dyn_row.roll_rad - x[2]).abs());
        crossed |= dyn_row.roll_rad < -0.05 * phi0;
        let k1 = f(x);
        let k2 = f(std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]));
        let k3 = f(std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]));
        let k4 = f(std::array::from_fn(|i| x[i] + h * k3[i]));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    assert!(crossed, "the decay overshoots (ζ < 1)");
    assert!(worst < 0.05 * phi0, "largest difference {worst} rad");
}

fn rows_of(model: &VehicleModel) -> (RunStatus, Vec<Row>) {
    let mut rec = Recorder::default();
    let status = simulate(model, &mut rec).status;
    (status, rec.rows)
}

/// Steering the mirrored profile mirrors every output: v, r, φ change sign, left and right
/// wheels swap (parallel steer, so both wheels' angles mirror too).
#[test]
fn mirror_symmetry() {
    let patches = |sign: f64| {
        vec![
            ("/steering/ackermann", json!("parallel")),
            ("/steering/profile/sine/amplitude_deg", json!(sign * 6.0)),
        ]
    };
    let (s1, a) = rows_of(&vehicle(&patches(1.0)));
    let (s2, b) = rows_of(&vehicle(&patches(-1.0)));
    assert_eq!(s1, RunStatus::Ok);
    assert_eq!(s2, RunStatus::Ok);
    assert_eq!(a.len(), b.len());
    let close = |x: f64, y: f64, what: &str, t: f64| {
        assert!(
            (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
            "{what} at {t}: {x} vs {y}"
        );
    };
    for (ra, rb) in a.iter().zip(&b) {
        let (p, q) = (ra.dynamic().unwrap().outputs, rb.dynamic().unwrap().outputs);
        let t = p.t_s;
        close(
            p.lateral_velocity_m_per_s,
            -q.lateral_velocity_m_per_s,
            "v",
            t,
        );
        close(p.yaw_rate_rad_s, -q.yaw_rate_rad_s, "r", t);
        close(p.roll_rad, -q.roll_rad, "roll", t);
        close(p.heave_m, q.heave_m, "heave", t);
        for (i, j) in [(0, 1), (1, 0), (2, 3), (3, 2)] {
            close(p.normal_force_n[i], q.normal_force_n[j], "F_N", t);
            close(p.lateral_force_n[i], -q.lateral_force_n[j], "F_L", t);
        }
    }
}

/// With no steer the vehicle runs straight: no lateral motion, yaw or roll at all, and the
/// normal forces stay static.
#[test]
fn straight_run_stays_straight() {
    let model = vehicle(&[("/steering/profile/sine/amplitude_deg", json!(0.0))]);
    let (status, rows) = rows_of(&model);
    assert_eq!(status, RunStatus::Ok);
    let d = dm(&model);
    let statics = eval::statics(&model, d).unwrap();
    for row in &rows {
        let r = row.dynamic().unwrap().outputs;
        assert!(
            r.lateral_velocity_m_per_s.abs() < 1e-12,
            "{}",
            r.lateral_velocity_m_per_s
        );
        assert!(r.yaw_rate_rad_s.abs() < 1e-12);
        assert!(r.roll_rad.abs() < 1e-12);
        assert!(r.heave_m.abs() < 1e-9, "{}", r.heave_m);
        for i in 0..4 {
            assert!((r.normal_force_n[i] - statics.normal_force_n[i]).abs() < 1e-4);
        }
    }
}

/// The paper's steering at 70 km/h lifts wheels and sets them down again: F_N is never
/// negative, the lift height is never negative and is zero exactly when the wheel is on the
/// ground, and the margin (the unclipped compliant-tire force) goes below zero.
#[test]
#[allow(clippy::needless_range_loop)]
fn a_wheel_lifts_and_lands_again() {
    let model = vehicle(&[]);
    let mut rec = Recorder::default();
    let outcome = simulate(&model, &mut rec);
    assert_eq!(outcome.status, RunStatus::Ok);
    let mut landed = false;
    let mut was_airborne = [false; 4];
    for row in &rec.rows {
        let r = row.dynamic().unwrap().outputs;
        for i in 0..4 {
            assert!(r.normal_force_n[i] >= 0.0);
            assert!(r.lift_height_m[i] >= 0.0);
            if r.normal_force_n[i] > 0.0 {
                assert_eq!(r.lift_height_m[i], 0.0);
                assert_eq!(r.normal_force_n[i], r.virtual_normal_force_n[i]);
                landed |= was_airborne[i];
                was_airborne[i] = false;
            } else {
                assert_eq!(
                    r.lateral_force_n[i], 0.0,
                    "an airborne wheel has no lateral force"
                );
                was_airborne[i] = true;
            }
        }
    }
    assert!(landed, "some wheel lands after lifting");
    let m = &outcome.metrics;
    assert!(m.wheel_lift_margin < 0.0);
    assert!(m.lift_time_s.is_some() && m.lift_tire.is_some());
    let d = m.dynamic.as_ref().unwrap();
    let lifted = d.wheels.iter().filter(|w| w.lift_time_s.is_some()).count();
    assert!(lifted >= 1);
    for w in &d.wheels {
        assert!(w.min_normal_ratio >= 0.0);
        assert_eq!(w.lift_time_s.is_some(), w.airborne_time_s > 0.0);
        assert_eq!(w.lift_time_s.is_some(), w.max_lift_height_m > 0.0);
    }
}

/// A smooth manoeuvre (no lift, no stops) at several steps: errors against a fine RK4 run
/// fall as the integrators' orders say (ROS2 and Heun 2, Euler 1, RK4 4).
#[test]
fn dt_convergence_and_integrator_order() {
    let run = |integrator: &str, dt: f64| {
        let model = vehicle(&[
            ("/steering/profile/sine/amplitude_deg", json!(2.0)),
            ("/simulation/integrator", json!(integrator)),
            ("/simulation/dt_s", json!(dt)),
            ("/simulation/duration_s", json!(0.6)),
        ]);
        let (status, row) = last_row(&model);
        assert_eq!(status, RunStatus::Ok, "{integrator} at {dt}");
        [
            row.roll_rad,
            row.yaw_rate_rad_s,
            row.lateral_velocity_m_per_s,
        ]
    };
    let reference = run("rk4", 1.25e-4);
    let error = |x: [f64; 3]| {
        (0..3)
            .map(|i| ((x[i] - reference[i]) / reference[i].abs().max(1e-3)).abs())
            .fold(0.0, f64::max)
    };
    for (integrator, order, dts) in [
        ("exponential", 2.0, [2e-3, 1e-3, 5e-4]),
        ("euler", 1.0, [5e-4, 2.5e-4, 1.25e-4]),
        ("rk4", 4.0, [4e-3, 2e-3, 1e-3]),
    ] {
        let e: Vec<f64> = dts.iter().map(|&dt| error(run(integrator, dt))).collect();
        for k in 0..2 {
            let ratio = e[k] / e[k + 1];
            let expected = 2f64.powf(order);
            assert!(
                ratio > 0.7 * expected && ratio < 1.4 * expected,
                "{integrator}: errors {e:?}, ratio {ratio} for order {order}"
            );
        }
    }
}

/// A very stiff front anti-roll bar couples the two strut equations stiffly
/// (k_t·θ′²/C·dt ≈ 10); the default integrator treats that coupling implicitly and stays
/// stable and smooth, where explicit Euler blows up.
#[test]
fn stiff_coupled_arb_is_stable_with_the_default_integrator() {
    let patches = |integrator: &str| {
        vec![
            ("/dynamic/front_anti_roll_bar_nm_per_rad", json!(1e6)),
            ("/simulation/integrator", json!(integrator)),
            ("/steering/profile/sine/amplitude_deg", json!(4.0)),
        ]
    };
    let (status, rows) = rows_of(&vehicle(&patches("exponential")));
    assert_eq!(status, RunStatus::Ok);
    // Smooth: the bar's twist (ℓ_L − ℓ_R) changes no faster than the roll mode allows.
    let twist: Vec<f64> = rows
        .iter()
        .map(|r| {
            let d = &r.dynamic().expect("dynamic row").outputs;
            d.strut_length_m[0] - d.strut_length_m[1]
        })
        .collect();
    let mut sign_changes = 0;
    for w in twist.windows(3) {
        if (w[1] - w[0]) * (w[2] - w[1]) < 0.0 {
            sign_changes += 1;
        }
    }
    assert!(
        sign_changes < 20,
        "the twist oscillates step to step: {sign_changes}"
    );
    let (status, _) = rows_of(&vehicle(&patches("euler")));
    assert_ne!(status, RunStatus::Ok, "explicit Euler is unstable here");
}

/// Energy: with no steer and no unsprung masses (whose vertical inertia the model leaves
/// out), a dropped chassis (heave 20 mm) satisfies ΔT + ΔU = ∫(P_tires − P_dissipation)dt,
/// to an error that falls with the step.
#[test]
fn energy_balance_of_a_heave_drop() {
    let residual = |dt: f64| {
        let model = vehicle(&[
            ("/steering/profile/sine/amplitude_deg", json!(0.0)),
            ("/dynamic/front_unsprung_mass_kg", json!(0.0)),
            ("/dynamic/rear_unsprung_mass_kg", json!(0.0)),
            ("/dynamic/relaxation_length_m", json!(0.0)),
            ("/dynamic/tire_vertical_damping_n_s_per_m", json!(100.0)),
            ("/dynamic/initial/heave_m", json!(0.02)),
            ("/simulation/dt_s", json!(dt)),
            ("/simulation/duration_s", json!(1.0)),
        ]);
        let (status, rows) = rows_of(&model);
        assert_eq!(status, RunStatus::Ok);
        let first = rows[0].dynamic().unwrap().outputs;
        let e0 = first.kinetic_energy_j + first.potential_energy_j;
        let mut work = 0.0;
        let mut dissipated = 0.0;
        for pair in rows.windows(2) {
            let (p, q) = (
                pair[0].dynamic().unwrap().outputs,
                pair[1].dynamic().unwrap().outputs,
            );
            let h = q.t_s - p.t_s;
            work += 0.5 * h * (p.tire_power_w + q.tire_power_w);
            dissipated += 0.5 * h * (p.dissipation_w + q.dissipation_w);
        }
        let last = rows.last().unwrap().dynamic().unwrap().outputs;
        let e1 = last.kinetic_energy_j + last.potential_energy_j;
        assert!(dissipated > 0.5 * (e0 - e1).abs().max(1.0), "{dissipated}");
        ((e1 - e0) - (work - dissipated)).abs() / dissipated
    };
    // The residual is the integrator's: it falls about as dt² (second-order ROS2 plus the
    // trapezoidal quadrature of the powers).
    let r: Vec<f64> = [2e-3, 5e-4, 1.25e-4]
        .iter()
        .map(|&dt| residual(dt))
        .collect();
    assert!(r[2] < 5e-4, "energy residuals {r:?}");
    assert!(
        r[1] < r[0] / 6.0 && r[2] < r[1] / 6.0,
        "energy residuals {r:?}"
    );
}

/// A strut that runs out of stroke ends the run with a status (`travel_limit`, reason
/// `stroke limit: …`), its time and the metrics so far.
#[test]
fn stroke_limit_is_a_status() {
    let model = vehicle(&[("/dynamic/stroke/compression_m", json!(0.01))]);
    let outcome = simulate(&model, &mut Discard);
    assert_eq!(
        outcome.status.name(),
        "stroke_limit",
        "{:?}",
        outcome.status
    );
    let reason = outcome.status.reason().unwrap();
    assert!(
        reason.starts_with(pushrod::vehicle::run::STROKE_LIMIT),
        "{reason}"
    );
    assert!(outcome.metrics.steps > 0);
    assert!(outcome.metrics.wheel_lift_margin.is_finite());
}

/// Files without the key run the quasi-static model, exactly as before: no dynamic metrics,
/// no dynamic rows, and the key is not written back.
#[test]
fn quasi_static_is_the_default() {
    let path = root().join("studies/base/peugeot307_paper.json");
    let model = VehicleModel::load(&path).expect("paper vehicle");
    assert!(model.dynamic.is_none());
    let mut rec = Recorder::default();
    let outcome = simulate(&model, &mut rec);
    assert!(outcome.metrics.dynamic.is_none());
    assert!(rec.rows.iter().all(|r| r.dynamic().is_none()));
    let spec: pushrod::vehicle::VehicleSpec =
        serde_json::from_value(pushrod::json::read_value(&path).unwrap()).unwrap();
    let text = serde_json::to_string(&spec).unwrap();
    assert!(!text.contains("\"model\"") && !text.contains("\"dynamic\""));
    let metrics = serde_json::to_string(&outcome.metrics).unwrap();
    assert!(!metrics.contains("dynamic"));
}

mod extreme {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Extreme dynamic designs never panic or produce non-finite rows: they end as a
        /// status (ok, stroke_limit, travel_limit, rollover, non_finite).
        #[test]
        fn extreme_designs_end_in_a_status(
            spring in 0.0..400_000.0f64,
            damper in 50.0..20_000.0f64,
            vsa_springs in 0u32..10,
            arb in 0.0..2e6f64,
            rear_roll in 0.0..200_000.0f64,
            kp in 2e4..2e7f64,
            cg in 0.3..1.3f64,
            steer in -30.0..30.0f64,
            tire_damping in 0.0..500.0f64,
            relaxation in 0.0..1.0f64,
            stops in any::<bool>(),
            both_axles in any::<bool>(),
        ) {
            let model = vehicle(&[
                ("/spring/rate_n_per_m", json!(spring)),
                ("/damper/coefficient_n_s_per_m", json!(damper)),
                ("/vsa/springs", json!(vsa_springs)),
                ("/dynamic/front_anti_roll_bar_nm_per_rad", json!(arb)),
                ("/dynamic/rear_roll_stiffness_nm_per_rad", json!(rear_roll)),
                ("/tire/vertical_stiffness_n_per_m", json!(kp)),
                ("/cg/height_m", json!(cg)),
                ("/steering/profile/sine/amplitude_deg", json!(steer)),
                ("/dynamic/tire_vertical_damping_n_s_per_m", json!(tire_damping)),
                ("/dynamic/relaxation_length_m", json!(relaxation)),
                ("/dynamic/stops/enabled", json!(stops)),
                ("/dynamic/vsa_axles", json!(if both_axles { "front_and_rear" } else { "front" })),
                ("/simulation/duration_s", json!(0.8)),
            ]);
            let mut rec = Recorder::default();
            let outcome = simulate(&model, &mut rec);
            for row in &rec.rows {
                let r = row.dynamic().unwrap().outputs;
                prop_assert!(r.normal_force_n.iter().all(|f| f.is_finite() && *f >= 0.0));
                prop_assert!(r.roll_rad.is_finite() && r.yaw_rate_rad_s.is_finite());
            }
            let m = &outcome.metrics;
            if m.steps > 0 {
                prop_assert!(m.wheel_lift_margin.is_finite());
            }
            prop_assert!(m.dynamic.is_some());
            prop_assert!(m.numeric().all(|(_, v)| v.is_none_or(f64::is_finite)));
        }
    }
}

/// The paper vehicle (`peugeot307_paper.json`) with its bump stops on, as the quasi-static
/// model runs it and, with `patches`, as the dynamic model in the kinematic-turn mode.
fn paper_with_stops(patches: &[(&str, Value)]) -> VehicleModel {
    let path = root().join("studies/base/peugeot307_paper.json");
    let mut doc = pushrod::json::read_value(&path).expect("paper vehicle reads");
    pushrod::json::set_pointer(&mut doc, "/bump_stops/enabled", json!(true)).unwrap();
    for (pointer, value) in patches {
        match pointer.strip_prefix('/').filter(|k| !k.contains('/')) {
            // Top-level keys the paper file does not have (`model`, `dynamic`).
            Some(key) => doc[key] = value.clone(),
            None => {
                pushrod::json::set_pointer(&mut doc, pointer, value.clone()).expect("patch applies")
            }
        }
    }
    VehicleModel::from_document(&doc, "limit vehicle", path.parent().unwrap())
        .unwrap_or_else(|e| panic!("limit vehicle is valid: {e}"))
}

/// The dynamic model at step `eps` of the quasi-static limit: kinematic turn, the paper's
/// front axle, spring, damper, VSA and (linear) stops; roll and heave inertia, unsprung masses
/// × ε; tire vertical stiffness / ε; no relaxation.
fn limit_vehicle(eps: f64) -> VehicleModel {
    let qs = paper_with_stops(&[]);
    let stops = qs.stops.expect("stops on");
    paper_with_stops(&[
        ("/model", json!("dynamic")),
        (
            "/dynamic",
            json!({
                "turn": "kinematic",
                "relaxation_length_m": 0.0,
                "roll_inertia_kg_m2": 450.0 * eps,
                "heave_inertia_scale": eps,
                "front_unsprung_mass_kg": 40.0 * eps,
                "rear_unsprung_mass_kg": 40.0 * eps,
                "stops": {
                    "enabled": true,
                    "bump_gap_m": stops.compression_gap_m,
                    "rebound_gap_m": stops.extension_gap_m,
                    "linear_rate_n_per_m": stops.rate_n_per_m,
                    "cubic_rate_n_per_m3": 0.0,
                },
                // The quasi-static model has no stroke limit (only the linkage's own reach).
                "stroke": {"compression_m": 1.0, "extension_m": 1.0, "rear_travel_m": 1.0},
            }),
        ),
        (
            "/tire/vertical_stiffness_n_per_m",
            json!(qs.tire_vertical_stiffness_n_per_m / eps),
        ),
    ])
}

/// Largest differences over the run between a dynamic and a quasi-static run: front normal
/// force over the static one, strut length \[m\], roll \[rad\], and (reported, not asserted)
/// a_y [m/s²] and the front slip angles \[rad\].
fn limit_errors(dynamic: &[Row], quasi_static: &[Row]) -> [f64; 5] {
    let mut err = [0.0_f64; 5];
    let front = |r: &Row| r.quasi_static().expect("quasi-static row").outputs;
    let f0 = front(&quasi_static[0]).normal_force_n[0];
    for (d, q) in dynamic.iter().zip(quasi_static) {
        let (d, q) = (&d.dynamic().expect("dynamic row").outputs, &front(q));
        assert!((d.t_s - q.t_s).abs() < 1e-12);
        for s in 0..2 {
            err[0] = err[0].max((d.normal_force_n[s] - q.normal_force_n[s]).abs() / f0);
            err[1] = err[1].max((d.strut_length_m[s] - q.strut_length_m[s]).abs());
            err[4] = err[4].max((d.alpha_used_rad[s] - q.alpha_rad[s]).abs());
        }
        err[3] = err[3].max((d.ay_mps2 - q.ay_mps2).abs());
        err[2] = err[2].max((d.roll_rad - q.roll_rad).abs());
    }
    err
}

/// docs/model-dynamic.md: "with inertias and lags taken to zero and the kinematic turn geometry
/// imposed, the dynamic model returns the quasi-static model's run". The dynamic model with
/// `turn = "kinematic"` (front/rear roll-moment split PT by the rear image) and the limit
/// parameter ε (roll inertia 450·ε kg·m², heave inertia scale ε, unsprung masses 40·ε kg,
/// tire vertical stiffness 200 kN/m / ε, no relaxation), against the quasi-static run of
/// the paper vehicle with its bump stops on (same linkage, spring, damper, VSA, linear stops),
/// both at dt = 0.25 ms. The largest differences over the run fall about tenfold per decade of
/// ε (first order); at ε = 1e-3 (measured 0.53 % of the static front load, 0.059 mm,
/// 0.077 mrad) they are within 1 %, 0.1 mm and 0.15 mrad. What remains at small ε is the
/// integrator's: the stiff tire force K_p·δ converges only to first order in dt there
/// (0.82 %, 0.53 %, 0.39 % at dt = 0.5, 0.25, 0.1 ms), `docs/model-dynamic.md` §11.
#[test]
fn kinematic_turn_limit_returns_the_quasi_static_run() {
    let dt = 2.5e-4;
    let (status, qs) = rows_of(&paper_with_stops(&[("/simulation/dt_s", json!(dt))]));
    assert_eq!(status, RunStatus::Ok);
    let mut previous: Option<[f64; 5]> = None;
    for eps in [0.1, 0.01, 0.001] {
        let mut model = limit_vehicle(eps);
        model.simulation.dt_s = dt;
        let (status, dy) = rows_of(&model);
        assert_eq!(status, RunStatus::Ok, "ε = {eps}");
        assert_eq!(dy.len(), qs.len());
        let err = limit_errors(&dy, &qs);
        println!(
            "ε = {eps}: F_N {:.3e}, strut {:.3e} m, roll {:.3e} rad, a_y {:.3e} m/s², α {:.3e} rad",
            err[0], err[1], err[2], err[3], err[4]
        );
        if let Some(prev) = previous {
            for k in 0..3 {
                assert!(err[k] < prev[k] / 5.0, "ε = {eps}: {err:?} after {prev:?}");
            }
        }
        previous = Some(err);
    }
    let err = previous.unwrap();
    assert!(err[0] < 0.01 && err[1] < 1e-4 && err[2] < 1.5e-4, "{err:?}");
}

/// The limit settings are refused outside the kinematic-turn mode, and the mode refuses a
/// tire relaxation it cannot use.
#[test]
fn kinematic_turn_settings_are_checked() {
    let path = root().join("studies/base/peugeot307_paper.json");
    let mut doc = pushrod::json::read_value(&path).unwrap();
    doc["model"] = json!("dynamic");
    doc["dynamic"] = json!({"heave_inertia_scale": 0.5});
    let e = VehicleModel::from_document(&doc, "v", path.parent().unwrap()).unwrap_err();
    assert!(
        e.to_string().contains("/dynamic/heave_inertia_scale"),
        "{e}"
    );
    doc["dynamic"] = json!({"turn": "kinematic"});
    let e = VehicleModel::from_document(&doc, "v", path.parent().unwrap()).unwrap_err();
    assert!(
        e.to_string().contains("/dynamic/relaxation_length_m"),
        "{e}"
    );
    doc["dynamic"] = json!({"turn": "kinematic", "relaxation_length_m": 0.0});
    assert!(VehicleModel::from_document(&doc, "v", path.parent().unwrap()).is_ok());
}
