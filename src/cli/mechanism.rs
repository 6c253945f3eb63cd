//! `pushrod mechanism FILE`: analyse a planar mechanism file and print the result as JSON.

use std::path::Path;
use std::process::ExitCode;

use crate::davies::mechanism::Mechanism;
use crate::error::Result;

/// Analyse `path` and print the result JSON on stdout.
pub fn run(path: &Path) -> Result<ExitCode> {
    let value = crate::json::read_value(path)?;
    let mechanism = Mechanism::from_value(&value, &path.display().to_string())?;
    let out = mechanism.analyse();
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("a JSON value always serialises")
    );
    Ok(ExitCode::SUCCESS)
}
