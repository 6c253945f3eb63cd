//! Kind `sweep`: evaluate every point of the sampling plan (`study::sampling`), in parallel,
//! resumable and shardable; its outputs are those of every run (`evaluations.csv`, and with
//! two or more objectives `pareto.csv`).

use super::StudyKind;
use crate::error::Result;
use crate::study::objective::Objective;
use crate::study::runner::{CaseWriter, Mode, RunOptions};
use crate::study::session::{Finished, Session};

/// Kind `sweep` (its plan is the study's, `validate::Kind::Sweep`).
#[derive(Debug)]
pub struct Sweep;

/// A sweep writes only what every run writes.
pub const OUTPUTS: &[&str] = &[];

impl StudyKind for Sweep {
    fn run(
        &self,
        session: &Session<'_>,
        objective: &dyn Objective,
        options: &RunOptions,
        _cases: &CaseWriter<'_>,
    ) -> Result<Finished> {
        session.evaluate_planned(objective, options, Mode::Evaluate)
    }

    fn outputs(&self) -> &'static [&'static str] {
        OUTPUTS
    }
}
