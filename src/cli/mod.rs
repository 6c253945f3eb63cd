//! The command layer: every subcommand's arguments and handler. The only code that prints to
//! the terminal; library modules return values and write files through `fsio`. Nothing
//! imports this module but `main.rs`.

mod case;
mod mechanism;
mod simulate;
mod study;
mod tire;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::Result;

/// pushrod: push-rod suspension with a variable stiffness actuator, Davies-method statics and
/// kinematics, Magic Formula tire, double lane change and design studies.
#[derive(Debug, Parser)]
#[command(name = "pushrod", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the version and the conventions in use.
    Info,
    /// Run one vehicle through the double lane change; write timeseries.csv, metrics.json
    /// and SVG charts.
    Simulate {
        /// The vehicle file (JSON).
        vehicle: PathBuf,
        /// Output folder (default: results/<vehicle file stem>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Change one entry of the vehicle document: /json/pointer=value (repeatable).
        #[arg(long = "set", value_name = "POINTER=VALUE")]
        set: Vec<String>,
        /// Replace an earlier run in the output folder.
        #[arg(long)]
        force: bool,
    },
    /// Re-render a finished study's reports (report.html, report.md, figures) from its
    /// stored results, without simulating.
    Report {
        /// The study's output folder.
        dir: PathBuf,
    },
    /// Check a study spec without running it.
    Validate(study::ValidateArgs),
    /// Run a study (or one shard of it).
    Run(study::RunArgs),
    /// Merge the shards of a study run.
    Merge(study::MergeArgs),
    /// Evaluate design points from a CSV file; prints a metrics CSV.
    Eval(study::EvalArgs),
    /// Case N of a study run: simulate it again with full outputs (--out), or write its
    /// vehicle file (--export).
    Case(case::CaseArgs),
    /// Analyse a planar mechanism file (Davies method) and print the result as JSON.
    Mechanism {
        /// The mechanism file (JSON).
        file: std::path::PathBuf,
    },
    /// Magic Formula tire: force curves and slip-angle inversion from a .tir file.
    Tire(tire::TireArgs),
}

/// Parse the process arguments and run the chosen subcommand.
pub fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Info => {
            println!(
                "pushrod {}: SI units, ISO 8855 frame (x forward, y left, z up), roll plane (y, z)",
                env!("CARGO_PKG_VERSION")
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate {
            vehicle,
            out,
            set,
            force,
        } => {
            let line = simulate::simulate_command(&vehicle, out.as_deref(), &set, force)?;
            println!("{line}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Report { dir } => {
            crate::report::study::rerender(&dir)?;
            println!("reports written in {}", dir.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate(args) => study::validate(args),
        Command::Run(args) => study::run(args),
        Command::Merge(args) => study::merge(args),
        Command::Eval(args) => study::eval(args),
        Command::Case(args) => case::run(args),
        Command::Mechanism { file } => mechanism::run(&file),
        Command::Tire(args) => tire::run(args),
    }
}
