//! `pushrod simulate VEHICLE`: one run with full outputs.

use std::path::Path;

use crate::error::{Error, InputError, Result};
use crate::report::run::RunWriter;
use crate::study::store::RunFiles;
use crate::vehicle::{RunOutcome, VehicleModel};

/// The `simulate` command: load a vehicle, apply `--set` patches, run, write the outputs
/// (every `every`-th step of the time series; refusing a folder that holds a run unless
/// `force`, and one pushrod did not write). Returns the one-line summary to print.
pub fn simulate_command(
    vehicle: &Path,
    out: Option<&Path>,
    sets: &[String],
    force: bool,
    every: u64,
) -> Result<String> {
    let mut document = crate::json::read_value(vehicle)?;
    let mut problems = Vec::new();
    for assignment in sets {
        let at = |m: String| InputError::new("<command line>", format!("--set {assignment}"), m);
        match crate::json::parse_assignment(assignment) {
            Ok((pointer, value)) => {
                if let Err(m) = crate::json::set_pointer(&mut document, &pointer, value) {
                    problems.push(at(m));
                }
            }
            Err(m) => problems.push(at(m)),
        }
    }
    if !problems.is_empty() {
        return Err(Error::from_list(problems));
    }
    let file = vehicle.display().to_string();
    let base = vehicle.parent().unwrap_or(Path::new("."));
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
    simulate_document(&document, &file, base, &dir, sets, force, every)
}

/// Validate a vehicle document (`file` names it in messages, `base` is the folder its
/// relative paths start from), run it and write its outputs into `dir` (every `every`-th
/// step of the time series), recording `sets` as the overrides it was given. Returns the
/// one-line summary to print.
pub fn simulate_document(
    document: &serde_json::Value,
    file: &str,
    base: &Path,
    dir: &Path,
    sets: &[String],
    force: bool,
    every: u64,
) -> Result<String> {
    let model =
        VehicleModel::from_document(document, file, base).map_err(|e| blame_overrides(e, sets))?;
    // The time series streams to disk as the run goes; the model's bound on the number of
    // steps (10⁷) bounds it (at most 25 bytes a cell: 9 GB quasi-static, 21 GB dynamic).
    let rows = (model.duration_s / model.simulation.dt_s).ceil() as u64 + 1;
    if dir.exists() {
        let empty = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_none());
        if !empty && !RunFiles::is_run_folder(dir) {
            return Err(Error::Refused(format!(
                "{}: exists and was not written by pushrod; choose another --out",
                dir.display()
            )));
        }
        if !empty && !force {
            return Err(Error::Refused(format!(
                "{}: holds an earlier run; use --force to replace it or another --out",
                dir.display()
            )));
        }
    }
    let mut writer = RunWriter::create(dir, &model, rows, every)?;
    let outcome = crate::vehicle::run(&model, &mut writer);
    writer.finish(&outcome, sets)?;
    Ok(summary_line(&outcome, dir))
}

/// Problems of the patched vehicle document at an entry a `--set` changed are the flag's,
/// not the file's.
fn blame_overrides(error: Error, sets: &[String]) -> Error {
    let list = error.input_errors();
    if list.is_empty() || sets.is_empty() {
        return error;
    }
    let flag_of = |location: &str| {
        sets.iter().find(|a| {
            let pointer = a.split_once('=').map_or(a.as_str(), |(p, _)| p);
            location == pointer || location.starts_with(&format!("{pointer}/"))
        })
    };
    Error::from_list(
        list.into_iter()
            .map(|e| match flag_of(&e.location) {
                Some(a) => InputError::new(
                    "<command line>",
                    format!("--set {a}"),
                    format!("{}: {}", e.location, e.message),
                ),
                None => e,
            })
            .collect(),
    )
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
