//! Design studies: JSON study specs, sampling, parallel evaluation against an
//! [`Objective`], resumable and shardable result storage, reports.
//!
//! Pipeline: `spec` (raw serde) → `validate` (resolved [`Study`]) → `sampling` (case values
//! from the case index) → `runner` (rayon pool, progress bar) → `store` (JSON lines) →
//! `output` (CSV, report). `cli` holds the command handlers.

pub mod cli;
pub mod objective;
pub mod output;
pub mod runner;
pub mod sampling;
pub mod spec;
pub mod store;
pub mod validate;

pub use objective::{AnalyticTest, CaseResult, Objective, objective_for};
pub use runner::{Mode, RunOptions, run_cases};
pub use spec::StudySpec;
pub use store::{Appender, Record, Shard};
pub use validate::{Case, Study, prepare};
