//! Kind `simulate`: evaluate the spec's named cases, each with its full outputs (time series,
//! metrics, charts) in a folder of its own named after the case, written through the
//! caller's case writer (the study never writes reports itself).

use super::StudyKind;
use crate::error::Result;
use crate::study::objective::Objective;
use crate::study::runner::{CaseWriter, Mode, RunOptions};
use crate::study::session::{Finished, Session};

/// Kind `simulate` (its named cases are the study's, `validate::Kind::Simulate`).
#[derive(Debug)]
pub struct Simulate;

/// A `simulate` study writes nothing of its own besides its case folders (named by the
/// spec) and the comparison `report` renders.
pub const OUTPUTS: &[&str] = &[];

impl StudyKind for Simulate {
    fn run(
        &self,
        session: &Session<'_>,
        objective: &dyn Objective,
        options: &RunOptions,
        cases: &CaseWriter<'_>,
    ) -> Result<Finished> {
        session.evaluate_planned(objective, options, Mode::WriteCases(cases))
    }

    fn outputs(&self) -> &'static [&'static str] {
        OUTPUTS
    }
}
