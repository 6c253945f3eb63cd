//! `pushrod mechanism FILE`: analyse a planar mechanism file and print the result as JSON.

use std::path::Path;
use std::process::ExitCode;

use crate::error::Result;

/// Analyse `path` and print the result JSON on stdout.
pub fn run(path: &Path) -> Result<ExitCode> {
    let report = crate::mechanism::analyse_file(path)?;
    println!("{}", report.to_json());
    Ok(ExitCode::SUCCESS)
}
