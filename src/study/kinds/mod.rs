//! The study kinds: what each does once its spec is validated. One module per kind
//! (`simulate`, `sweep`, `threshold` for kinds `min_vsa` and `threshold`, `pareto`), each an
//! implementation of [`StudyKind`], and one table, [`of`], from the validated kind of a study
//! to its implementation.
//!
//! `validate` reads a kind's sections of the spec into types once (`validate::Kind`: the
//! cases of a sweep or a `simulate` study, the `search` settings of a search as its
//! `spec::SearchSpec`); [`of`] resolves them against the study's variables and metrics (every
//! problem at its JSON pointer) before anything runs, so a kind's `run` never meets a setting
//! it has not checked.
//!
//! A new search kind is one module here (its `StudyKind`), one line of [`of`] (with its
//! `KindSpec` name and its raw settings, a `SearchSpec` variant, in `spec`), its typed
//! section of `report.json` (`sections`) and one section of the study report
//! (`report::study`).

pub mod pareto;
pub mod simulate;
pub mod sweep;
pub mod threshold;

use super::objective::Objective;
use super::runner::{CaseWriter, RunOptions};
use super::session::{Finished, Session};
use super::spec::SearchSpec;
use super::validate::{Kind, Study};
use crate::error::{Error, Result};

/// What one study kind does: how `validate` describes it, what it plans, how it runs and
/// which files it writes.
pub trait StudyKind: std::fmt::Debug + Sync {
    /// What `validate` says of the study after its name: ` with N cases` (the default, for
    /// the kinds whose cases are planned), or a search's `: ` and its size.
    fn describe(&self, study: &Study) -> String {
        format!(" with {} cases", study.case_count())
    }

    /// The simulations a run plans: by default its planned cases.
    fn planned(&self, study: &Study) -> Planned {
        Planned::Cases(study.case_count())
    }

    /// Evaluate the study into an opened `session`; `cases` writes the full outputs of a
    /// named case (kind `simulate`). Returns the records and the kind's `report.json`
    /// sections for [`Session::finish`].
    fn run(
        &self,
        session: &Session<'_>,
        objective: &dyn Objective,
        options: &RunOptions,
        cases: &CaseWriter<'_>,
    ) -> Result<Finished>;

    /// The files a run of this kind writes besides those of every run (`store::Layout`).
    fn outputs(&self) -> &'static [&'static str];
}

/// The simulations a run plans, for `validate`'s estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Planned {
    /// These many planned cases (a sweep, a `simulate` study): `validate` times the middle one.
    Cases(u64),
    /// A search: its simulations (`exact`, or a typical count); `validate` times the base
    /// document, as the search makes its cases as it runs.
    Simulations {
        /// How many.
        count: u64,
        /// Whether the count is exact.
        exact: bool,
    },
}

/// The table of kinds: the implementation of the study's kind, its settings resolved against
/// the study (after [`Study::check_with`], which fills in the stored metrics); a search of
/// more than `validate::LARGE_STUDY` simulations needs `allow_large`.
pub fn of(study: &Study, allow_large: bool) -> Result<Box<dyn StudyKind>> {
    Ok(match study.kind() {
        Kind::Simulate(_) => Box::new(simulate::Simulate),
        Kind::Sweep(_) => Box::new(sweep::Sweep),
        Kind::Search(SearchSpec::MinVsa(search)) => {
            Box::new(threshold::Settings::of(study, search, threshold::MIN_VSA)?)
        }
        Kind::Search(SearchSpec::Threshold(search)) => Box::new(threshold::Settings::of(
            study,
            search,
            threshold::THRESHOLD,
        )?),
        Kind::Search(SearchSpec::Pareto(search)) => {
            Box::new(pareto::Pareto::of(study, search, allow_large)?)
        }
    })
}

/// Every file any kind may write besides those of every run: what `--force` removes with
/// them, whatever the kind of the run it replaces.
pub fn every_output() -> impl Iterator<Item = &'static str> {
    [
        simulate::OUTPUTS,
        sweep::OUTPUTS,
        threshold::MIN_VSA.outputs,
        threshold::THRESHOLD.outputs,
        pareto::OUTPUTS,
    ]
    .into_iter()
    .flatten()
    .copied()
}

/// An input error at `location` of the study's spec.
pub(crate) fn spec_error(study: &Study, location: &str, message: impl Into<String>) -> Error {
    Error::input(study.file(), location, message.into())
}
