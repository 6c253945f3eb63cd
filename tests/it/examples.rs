//! The Python examples of `examples/` run against the built binary, when their optimiser is
//! installed (`pip install pymoo optuna`); otherwise each test prints why it skipped. CI
//! needs neither: the examples' spec is checked without Python.

use crate::common::root;
use std::path::Path;
use std::process::Command;

/// Whether `python3 -c "import MODULE"` works.
fn importable(module: &str) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Run `examples/SCRIPT args…` with this build's binary; its standard output.
fn run_example(script: &str, args: &[&str]) -> String {
    let out = Command::new("python3")
        .arg(root().join("examples").join(script))
        .args(args)
        .env("PUSHROD", env!("CARGO_BIN_EXE_pushrod"))
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{script}: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The numbers of one CSV line.
fn numbers(line: &str) -> Vec<f64> {
    line.split(',').map(|c| c.parse().unwrap()).collect()
}

#[test]
fn the_examples_spec_validates() {
    let out = Command::new(env!("CARGO_BIN_EXE_pushrod"))
        .arg("validate")
        .arg(Path::new(&root()).join("examples/spring_vsa.json"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn pymoo_nsga2_finds_a_front() {
    if !importable("pymoo") {
        println!("skipped: pymoo is not installed (pip install pymoo)");
        return;
    }
    let stdout = run_example(
        "pymoo_nsga2.py",
        &["--population", "8", "--generations", "2"],
    );
    let mut lines = stdout.lines();
    assert_eq!(
        lines.next(),
        Some("spring_rate,vsa_spring_rate,wheel_lift_margin,ride_frequency_hz")
    );
    let front: Vec<Vec<f64>> = lines.map(numbers).collect();
    assert!(!front.is_empty(), "{stdout}");
    for point in &front {
        assert!((20000.0..=80000.0).contains(&point[0]), "{point:?}");
        assert!((0.0..=60000.0).contains(&point[1]), "{point:?}");
        assert!(point[3] > 0.5 && point[3] < 3.0, "{point:?}");
    }
}

#[test]
fn optuna_tpe_reports_a_best_trial() {
    if !importable("optuna") {
        println!("skipped: optuna is not installed (pip install optuna)");
        return;
    }
    let stdout = run_example("optuna_tpe.py", &["--batches", "2", "--batch-size", "4"]);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "trial,value,spring_rate,vsa_spring_rate,wheel_lift_margin"
    );
    let best = numbers(lines[1]);
    assert!(best[1] > 0.5 && best[1].is_finite(), "{stdout}");
    assert!((20000.0..=80000.0).contains(&best[2]), "{stdout}");
}
