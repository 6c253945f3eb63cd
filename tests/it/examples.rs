//! The Python examples of `examples/` run against the built binary. They need python3 with
//! pymoo and optuna (`pip install -r examples/requirements.txt`), so a plain `cargo test`
//! ignores them; `.ci/run` installs the packages in a virtual environment and runs them
//! (`cargo test --release --test it examples -- --ignored`). Run without a package, a test
//! fails, naming it. The examples' spec is checked without Python.

use crate::common::cli::Dir;
use crate::common::root;

/// Fails unless `python3 -c "import MODULE"` works.
fn require(dir: &Dir, module: &str) {
    let found = dir
        .program("python3")
        .args(["-c", &format!("import {module}")])
        .succeeds();
    assert!(
        found,
        "python3 cannot import {module}: pip install -r examples/requirements.txt (what \
         .ci/run installs in a virtual environment), then put its python3 first on the PATH"
    );
}

/// Run `examples/SCRIPT args…` with this build's binary; its standard output.
fn run_example(dir: &Dir, script: &str, args: &[&str]) -> String {
    dir.program("python3")
        .arg(root().join("examples").join(script))
        .args(args)
        .run_ok()
}

/// The numbers of one CSV line.
fn numbers(line: &str) -> Vec<f64> {
    line.split(',').map(|c| c.parse().unwrap()).collect()
}

#[test]
fn the_examples_spec_validates() {
    Dir::new()
        .command()
        .arg("validate")
        .arg(root().join("examples/spring_vsa.json"))
        .run_ok();
}

#[test]
#[ignore = "needs python3 with pymoo (pip install -r examples/requirements.txt); .ci/run \
            installs it and runs the ignored example tests"]
fn pymoo_nsga2_finds_a_front() {
    let dir = Dir::new();
    require(&dir, "pymoo");
    let stdout = run_example(
        &dir,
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
#[ignore = "needs python3 with optuna (pip install -r examples/requirements.txt); .ci/run \
            installs it and runs the ignored example tests"]
fn optuna_tpe_reports_a_best_trial() {
    let dir = Dir::new();
    require(&dir, "optuna");
    let stdout = run_example(
        &dir,
        "optuna_tpe.py",
        &["--batches", "2", "--batch-size", "4"],
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "trial,value,spring_rate,vsa_spring_rate,wheel_lift_margin"
    );
    let best = numbers(lines[1]);
    assert!(best[1] > 0.5 && best[1].is_finite(), "{stdout}");
    assert!((20000.0..=80000.0).contains(&best[2]), "{stdout}");
}
