//! Command-line interface: subcommands and their argument parsing.
//!
//! This module and `report` are the only places that print or write files.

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
    /// Magic Formula tire: force curves and slip-angle inversion from a .tir file.
    Tire(crate::tire::cli::TireArgs),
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
        Command::Tire(args) => crate::tire::cli::run(args),
    }
}
