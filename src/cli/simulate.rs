//! `pushrod simulate VEHICLE`: one run with full outputs.

use std::path::Path;

use crate::error::{Error, Result};
use crate::report::run::write_run;
use crate::vehicle::sim::Recorder;
use crate::vehicle::{RunOutcome, VehicleModel};

/// The `simulate` command: load a vehicle, apply `--set` patches, run, write the outputs.
/// Returns the one-line summary to print.
pub fn simulate_command(vehicle: &Path, out: Option<&Path>, sets: &[String]) -> Result<String> {
    let mut document = crate::json::read_value(vehicle)?;
    for assignment in sets {
        let (pointer, value) = crate::json::parse_assignment(assignment)
            .map_err(|m| Error::input("<command line>", format!("--set {assignment}"), m))?;
        crate::json::set_pointer(&mut document, &pointer, value)
            .map_err(|m| Error::input("<command line>", format!("--set {assignment}"), m))?;
    }
    let file = vehicle.display().to_string();
    let base = vehicle.parent().unwrap_or(Path::new("."));
    let model = VehicleModel::from_document(&document, &file, base)?;
    let dir = match out {
        Some(dir) => dir.to_path_buf(),
        None => {
            let stem = vehicle
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "vehicle".into());
            Path::new("results").join(stem)
        }
    };
    let mut recorder = Recorder::default();
    let outcome = crate::vehicle::simulate(&model, &mut recorder);
    write_run(&dir, &model, &outcome, &recorder.rows)?;
    Ok(summary_line(&outcome, &dir))
}

/// One line saying how a run went and where its outputs are.
pub fn summary_line(outcome: &RunOutcome, dir: &Path) -> String {
    let m = &outcome.metrics;
    let lift = match (m.lift_time_s, m.lift_tire) {
        (Some(t), Some(tire)) => format!("{tire} tire lifts at {t:.3} s"),
        _ => "no wheel lift".to_string(),
    };
    let status = match outcome.status.reason() {
        Some(reason) => format!("{} ({reason})", outcome.status.name()),
        None => outcome.status.name().to_string(),
    };
    format!(
        "{status}: wheel-lift margin {:.4}, {lift}, max roll {:.2}°, ride frequency {:.3} Hz; outputs in {}",
        m.wheel_lift_margin,
        m.max_roll_deg,
        m.ride_frequency_hz,
        dir.display()
    )
}
