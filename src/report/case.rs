//! The full outputs of one named case of a `simulate` study.

use std::path::Path;

use crate::error::Result;
use crate::fsio;
use crate::study::Recorded;
use crate::study::store::RunFiles;

/// Write a recorded case into its folder `dir`: a vehicle run's time series, metrics and
/// charts, or the document and result of a case without a time series.
pub fn write_case(dir: &Path, recorded: &Recorded) -> Result<()> {
    match recorded {
        Recorded::Vehicle {
            model,
            outcome,
            rows,
        } => super::run::write_run(dir, model, outcome, rows),
        Recorded::Document { document, result } => {
            fsio::create_dir(dir)?;
            fsio::write_text(&dir.join(RunFiles::MARKER), "")?;
            let body = serde_json::json!({"document": document, "result": result});
            fsio::write_json(&dir.join(RunFiles::CASE), &body)
        }
    }
}
