//! `pushrod tire curve|invert` run as a process: output format, values, and bad arguments.

use crate::common::cli::Dir;
use pushrod::tire::{MagicFormula, invert_lateral_force};

const TIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/studies/base/tire_205_60R15.tir"
);

/// `pushrod ARGS…` in a test folder of its own, which must succeed; its standard output.
fn pushrod(args: &[&str]) -> String {
    Dir::new().command().args(args).run_ok()
}

#[test]
fn curve_prints_csv_with_oracle_values() {
    let text = pushrod(&[
        "tire",
        "curve",
        TIR,
        "--fz",
        "2000,4000",
        "--alpha-deg",
        "-12:12:0.5",
    ]);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("fz_n,alpha_rad,alpha_deg,camber_rad,fy_n")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 49);
    assert!(rows.iter().all(|r| r.len() == 5 && r[3] == 0.0));
    assert_eq!((rows[0][0], rows[0][2]), (2000.0, -12.0));
    assert_eq!((rows[97][0], rows[97][2]), (4000.0, 12.0));
    // α = 3° = 0.05236 rad at 4000 N, against the library (itself checked against the oracle).
    let tire = MagicFormula::pacejka_205_60r15();
    let row = rows.iter().find(|r| r[0] == 4000.0 && r[2] == 3.0).unwrap();
    assert_eq!(row[1], 3f64.to_radians());
    assert_eq!(row[4], tire.lateral_force(4000.0, 3f64.to_radians(), 0.0));
    // The oracle row α = 0.0525 rad lies between 3.0° and 3.5°; a list hits it exactly.
    let out = pushrod(&[
        "tire",
        "curve",
        TIR,
        "--fz",
        "4000",
        "--alpha-deg",
        &0.0525f64.to_degrees().to_string(),
        "--camber-deg",
        "0",
    ]);
    let line = out.lines().nth(1).unwrap().to_string();
    let fy: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
    assert!((fy - -2170.099672).abs() < 1e-3, "{line}");
}

#[test]
fn curve_with_camber_list() {
    let text = pushrod(&[
        "tire",
        "curve",
        TIR,
        "--fz",
        "3000",
        "--alpha-deg",
        "1",
        "--camber-deg",
        "-2,2",
    ]);
    let cambers: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(cambers, vec![(-2f64).to_radians(), 2f64.to_radians()]);
}

#[test]
fn invert_prints_json() {
    let out = pushrod(&[
        "tire", "invert", TIR, "--fz", "4000", "--fy", "3000", "--json",
    ]);
    let value: serde_json::Value = serde_json::from_str(&out).unwrap();
    let keys: Vec<&String> = value.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 4);
    let alpha = value["alpha_rad"].as_f64().unwrap();
    let tire = MagicFormula::pacejka_205_60r15();
    // Independent check through the forward model: the slip angle reproduces the force.
    assert!((tire.lateral_force(4000.0, alpha, 0.0) - 3000.0).abs() < 1e-6);
    assert!(
        alpha < 0.0,
        "ISO sign: a positive force needs a negative slip angle"
    );
    assert_eq!(value["alpha_deg"].as_f64().unwrap(), alpha.to_degrees());
    assert!(value["residual_n"].as_f64().unwrap().abs() < 1e-6);
    assert_eq!(value["saturated"], serde_json::Value::Bool(false));
    assert!(out.starts_with("{\"alpha_rad\":"));
}

#[test]
fn invert_reports_saturation() {
    let text = pushrod(&[
        "tire",
        "invert",
        TIR,
        "--fz",
        "4000",
        "--fy",
        "-5000",
        "--camber-deg",
        "1",
    ]);
    let expected = invert_lateral_force(
        &MagicFormula::pacejka_205_60r15(),
        4000.0,
        1f64.to_radians(),
        -5000.0,
    );
    assert!(expected.saturated);
    assert!(text.contains("saturated = true"), "{text}");
    assert!(
        text.contains(&format!("alpha_rad = {}", expected.alpha_iso_rad)),
        "{text}"
    );
    assert!(
        text.contains(&format!("shortfall_n = {}", expected.shortfall_n)),
        "{text}"
    );
}

fn assert_fails(dir: &Dir, args: &[&str], expected_stderr: &str) {
    let refused = dir.command().args(args).run_refused();
    assert_eq!(refused, expected_stderr, "{args:?}");
}

#[test]
fn bad_arguments_exit_2_with_one_line_naming_the_flag() {
    let cases = [
        (
            "curve TIR --fz 4000 --alpha-deg -12:12",
            "--alpha-deg: expected start:stop:step, found `-12:12`",
        ),
        (
            "curve TIR --fz 4000 --alpha-deg -12:12:0",
            "--alpha-deg: the step of start:stop:step must be positive, found 0 in `-12:12:0`",
        ),
        (
            "curve TIR --fz NaN --alpha-deg 1",
            "--fz: expected a finite number, found `NaN`",
        ),
        (
            "invert TIR --fz 4000 --fy lots",
            "--fy: expected a finite number, found `lots`",
        ),
        (
            "invert TIR --fz 4000 --fy 1 --camber-deg inf",
            "--camber-deg: expected a finite number, found `inf`",
        ),
        (
            "curve TIR --fz -100 --alpha-deg 1",
            "--fz: expected a value in [0, 100000], found -100",
        ),
        (
            "invert TIR --fz 4000 --fy 1 --camber-deg -45",
            "--camber-deg: expected a value in [-30, 30], found -45",
        ),
    ];
    let dir = Dir::new();
    for (args, message) in cases {
        let args: Vec<&str> = std::iter::once("tire")
            .chain(args.split(' ').map(|a| if a == "TIR" { TIR } else { a }))
            .collect();
        assert_fails(
            &dir,
            &args,
            &format!("pushrod: <command line>: {message}\n"),
        );
    }
}

#[test]
fn missing_and_bad_files_exit_2_naming_the_file() {
    let dir = Dir::new();
    let missing = dir.join("nope.tir");
    let missing = missing.to_str().unwrap();
    let message = dir
        .command()
        .args(["tire", "invert", missing, "--fz", "4000", "--fy", "1"])
        .run_refused();
    assert!(
        message.starts_with(&format!("pushrod: {missing}: ")),
        "{message}"
    );
    assert_eq!(message.lines().count(), 1);

    let text = std::fs::read_to_string(TIR)
        .unwrap()
        .replace("FNOMIN                   = 4000", "FNOMIN = -4000");
    let bad = dir.write("bad.tir", &text);
    let line = text.lines().position(|l| l.starts_with("FNOMIN")).unwrap() + 1;
    let bad = bad.to_str().unwrap();
    assert_fails(
        &dir,
        &["tire", "curve", bad, "--fz", "4000", "--alpha-deg", "1"],
        &format!(
            "pushrod: {bad}: line {line}, FNOMIN: FNOMIN must be a positive load, found -4000 N\n"
        ),
    );
}
