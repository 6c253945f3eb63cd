//! `pushrod case DIR N`: case N of a study run again with full outputs, or exported as a
//! vehicle file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::Value;

use super::simulate::simulate_document;
use crate::error::{Error, Result};
use crate::fsio;
use crate::study::session::{case_of_run, study_of_run};
use crate::study::spec::ObjectiveSpec;
use crate::vehicle::spec::FILE_POINTERS;

/// Arguments of `pushrod case`.
#[derive(Debug, clap::Args)]
pub struct CaseArgs {
    /// The study's output folder.
    pub dir: PathBuf,
    /// The case number (the `case` column of evaluations.csv and pareto.csv).
    pub case: u64,
    /// Simulate the case with full outputs (time series, metrics, figures) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the case's vehicle document (tire paths made absolute) to this file.
    #[arg(long)]
    pub export: Option<PathBuf>,
    /// Replace an earlier run in --out, or an earlier export.
    #[arg(long)]
    pub force: bool,
}

/// The `case` command.
pub fn run(args: CaseArgs) -> Result<ExitCode> {
    if args.out.is_none() && args.export.is_none() {
        return Err(Error::Usage(format!(
            "case {}: give --out DIR to simulate it with full outputs, or --export FILE to \
             write its vehicle file (or both)",
            args.case
        )));
    }
    // Every refusal before anything is written.
    if let Some(file) = &args.export
        && file.exists()
        && !args.force
    {
        return Err(Error::Refused(format!(
            "{}: exists; use --force to replace it",
            file.display()
        )));
    }
    let (study, _objective) = study_of_run(&args.dir)?;
    if args.out.is_some() && *study.objective() != ObjectiveSpec::VehicleDlc {
        return Err(Error::Usage(format!(
            "case {}: the study's objective is not a vehicle simulation; its metrics are in {}",
            args.case,
            args.dir.join("evaluations.csv").display()
        )));
    }
    let (record, mut document) = case_of_run(&study, &args.dir, args.case)?;
    let base =
        std::path::absolute(study.vehicle_dir()).map_err(|e| Error::io(study.vehicle_dir(), e))?;
    for pointer in FILE_POINTERS {
        if let Some(Value::String(file)) = document.pointer_mut(pointer)
            && Path::new(file.as_str()).is_relative()
        {
            *file = base.join(&*file).display().to_string();
        }
    }
    let label = format!("{} case {}", args.dir.display(), args.case);
    if let Some(out) = &args.out {
        // The case's values, recorded in metrics.json like --set overrides.
        let assignments: Vec<String> = study
            .variables()
            .iter()
            .filter_map(|v| Some(format!("{}={}", v.path, record.values.get(&v.name)?)))
            .collect();
        let line = simulate_document(&document, &label, &base, out, &assignments, args.force, 1)?;
        println!("{line}");
    }
    if let Some(file) = &args.export {
        fsio::write_json(file, &document)?;
        println!(
            "case {} ({}) written to {}",
            args.case,
            record.status,
            file.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
