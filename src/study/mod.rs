//! Design studies: JSON study specs, sampling, parallel evaluation against an
//! [`Objective`], resumable and shardable result storage, the deterministic study report.
//!
//! Pipeline: `spec` (raw serde) → `validate` (resolved [`Study`]) → `sampling` (case values
//! from the case index) → `runner` (rayon pool, progress bar) → `store` (JSON lines) →
//! `output` (`evaluations.csv`, `pareto.csv` through `front`, the typed `report.json` with the
//! kinds' `sections`). `session` owns a run's output folder; `kinds` holds what each study
//! kind does (`simulate`, `sweep`, `threshold` for kinds `threshold` and `min_vsa`, `pareto`)
//! and the table of them. Rendering (HTML, Markdown, charts) is `report`'s, printing the
//! command layer's.
//!
//! Inside the module each file uses only those below it: `kinds` → `session` → `output` →
//! `front` → `runner` → `store` → `validate` → `sampling`, `spec` (with `table` and
//! `sections` beside `output`).
//!
//! ```
//! use pushrod::study::{Study, objective_for};
//! use serde_json::json;
//!
//! let spec = json!({
//!     "schema_version": 1, "name": "demo", "kind": "sweep",
//!     "objective": {"analytic_test": {"delay_ms": 0}},
//!     "vehicle": {"spring": {"rate_n_per_m": 40000.0}},
//!     "variables": [{"name": "k", "path": "/spring/rate_n_per_m", "min": 20000, "max": 60000}],
//!     "sampling": {"method": "grid", "counts": {"k": 5}}
//! });
//! let mut study = Study::from_value(spec, "demo.json", std::path::Path::new(".")).unwrap();
//! let objective = objective_for(&study).unwrap();
//! study.check_with(objective.as_ref()).unwrap();
//! let case = study.case(1); // k = 20000 + 1·10000
//! assert_eq!(case.values, vec![30000.0]);
//! let result = objective.evaluate(&study.document(&case).unwrap());
//! assert_eq!(result.metrics["f1"], Some(0.25)); // (30000 − 20000)/(60000 − 20000)
//! ```

pub mod dlc;
pub mod front;
pub mod kinds;
pub mod objective;
pub mod output;
pub mod runner;
pub mod sampling;
pub mod sections;
pub mod session;
pub mod spec;
pub mod store;
pub mod table;
pub mod validate;

pub use dlc::DoubleLaneChange;
pub use objective::{AnalyticTest, CaseResult, CaseStatus, Objective, Recorded};
pub use runner::{Mode, RunOptions, run_cases};
pub use spec::StudySpec;
pub use store::{Appender, Record, Shard};
pub use validate::{Case, Study, objective_for, prepare};
