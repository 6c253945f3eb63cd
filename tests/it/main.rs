//! The integration tests, one crate (one link) for all of them. `davies_alloc` stays its own
//! crate: it installs a counting global allocator.

#[path = "../common/mod.rs"]
mod common;

mod accuracy;
mod architecture;
mod cli_case;
mod cli_errors;
mod cli_eval;
mod cli_mechanism;
mod cli_memory;
mod cli_report;
mod cli_safety;
mod cli_schema;
mod cli_search;
mod cli_study;
mod cli_tire;
mod cli_vehicle;
mod davies;
mod docs;
mod dynamic;
mod examples;
mod harness;
mod nsga2;
mod pareto;
mod report_render;
mod run_writer;
mod search;
mod study;
mod tire;
mod track;
mod vehicle;
