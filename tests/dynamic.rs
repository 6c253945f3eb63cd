//! The dynamic vehicle (MODEL.md §9) against independent truths: the linear yaw–roll model's
//! reference values (`tests/data/dynamics.md`), closed-form steady turns, symmetry, energy,
//! unilateral contact, integrator order and stability, and a property test over extreme
//! designs.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use pushrod::vehicle::dynamic::{self, DynamicModel, eval};
use pushrod::vehicle::sim::{Discard, Recorder};
use pushrod::vehicle::{RunStatus, VehicleModel, simulate};
use serde_json::{Value, json};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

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
    VehicleModel::from_document(&doc, "test vehicle", path.parent().unwrap_or(Path::new(".")))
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
        assert!(rel(lin.cornering_stiffness_n_per_rad[0], 98_877.9) < 2e-6, "{lin:?}");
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
    let x0 = dynamic::run::initial_state(d, &statics);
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
        assert!(rel(roll.im / std::f64::consts::TAU, r.roll_mode[0]) < 0.06, "{roll}");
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
    let row = rec.rows.last().expect("rows").dynamic.expect("dynamic row");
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
        let gain = row.yaw_rate_rad_per_s / 0.5f64.to_radians();
        let gradient = row.roll_rad.to_degrees() / (row.ay_mps2 / 9.80665);
        eprintln!("springs {} gain {gain} gradient {gradient} ay {} rdot", r.springs, row.ay_mps2);
        assert!(rel(gain, 6.4895) < 0.01, "yaw gain {gain}");
        assert!(rel(gradient, r.roll_gradient_deg_per_g) < 0.02, "roll gradient {gradient}");
    }
}

#[test]
#[ignore]
fn debug_eigen() {
    for (kp, mu, h, hr, kph) in [(1e7, 0.0, 0.3, 0.0645404, 70.0), (1e7, 0.0, 0.3, 0.0645404, 5000.0), (1e7, 0.0, 0.3, 0.0645404, 20.0)] {
        let model = oracle_vehicle(0.0, kp, &[("/dynamic/front_unsprung_mass_kg", json!(mu)), ("/dynamic/rear_unsprung_mass_kg", json!(mu)), ("/dynamic/wheel_centre_height_m", json!(h)), ("/dynamic/lateral_tire_model", json!("linear")), ("/dynamic/rear_roll_centre_height_m", json!(hr)), ("/speed_kph", json!(kph))]);
        let d = dm(&model);
        let statics = eval::statics(&model, d).expect("static pose");
        let x0 = dynamic::run::initial_state(d, &statics);
        let f = |x: &[f64; eval::N]| dynamic::run::rates(&model, d, 0.0, 0.0, x).expect("rates");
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
        let lin = dynamic::yaw_roll(&model, d, &statics, 0.0, true);
        eprintln!("kp {kp} mu {mu} h {h} linear roll {:?} yaw {:?}", lin.roll_mode, lin.yaw_mode);
        for z in jac.complex_eigenvalues().iter() {
            eprintln!("  {:.4} {:.4}  f={:.4} zeta={:.4}", z.re, z.im, z.im / 6.2832, -z.re / z.norm());
        }

    }
}
