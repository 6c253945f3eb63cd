//! The command layer: every subcommand's arguments and handler. The only code that prints to
//! the terminal; library modules return values and write files through `fsio`. Nothing
//! imports this module but `main.rs`.

mod case;
mod eval;
mod mechanism;
mod simulate;
mod study;
mod tire;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use crate::error::{Error, Result};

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
        /// Write every K-th step to the CSV files and charts (the first and the last
        /// always); the metrics use every step.
        #[arg(long, value_name = "K", default_value_t = 1)]
        every: u64,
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
    /// Evaluate design points from a CSV file (or stdin); print one CSV row per point.
    ///
    /// Rows come in file order: the inputs, the metrics, status and reason. The bridge to
    /// external optimisers (pymoo, Optuna, SciPy; see examples/).
    Eval(eval::EvalArgs),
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
    /// Print a shell completion script.
    ///
    /// For example `pushrod completions bash >
    /// ~/.local/share/bash-completion/completions/pushrod`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the JSON Schema of the vehicle file or of the study spec.
    ///
    /// Draft 2020-12, derived from the file structs: keys, types, defaults and their
    /// documentation, for editors and validators.
    Schema {
        /// Which file.
        #[arg(value_enum)]
        file: SchemaOf,
    },
}

/// The files `pushrod schema` describes.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum SchemaOf {
    /// The vehicle file (`pushrod simulate`).
    Vehicle,
    /// The study spec (`pushrod validate`, `run`, `eval`).
    Study,
}

/// Parse the process arguments and run the chosen subcommand.
pub fn run() -> Result<ExitCode> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e)
            if e.use_stderr()
                && e.kind() != clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand =>
        {
            return Err(Error::Usage(usage_error(&e)));
        }
        // Help and version (and the help a bare `pushrod` prints) as clap prints them.
        Err(e) => e.exit(),
    };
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
            every,
        } => {
            if every == 0 {
                return Err(Error::Usage("--every: expected at least 1, found 0".into()));
            }
            let line = simulate::simulate_command(&vehicle, out.as_deref(), &set, force, every)
                .map_err(|e| FileKind::Vehicle.or_hint(e, &vehicle))?;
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
        Command::Eval(args) => eval::eval(args),
        Command::Case(args) => case::run(args),
        Command::Mechanism { file } => {
            mechanism::run(&file).map_err(|e| FileKind::Mechanism.or_hint(e, &file))
        }
        Command::Tire(args) => tire::run(args),
        Command::Completions { shell } => {
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "pushrod", &mut script);
            write_stdout(&String::from_utf8_lossy(&script))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Schema { file } => {
            let schema = match file {
                SchemaOf::Vehicle => schemars::schema_for!(crate::vehicle::spec::VehicleSpec),
                SchemaOf::Study => schemars::schema_for!(crate::study::spec::StudySpec),
            };
            let mut text = serde_json::to_string_pretty(&schema).expect("a schema serialises");
            text.push('\n');
            write_stdout(&text)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The kinds of input file, each read by its own command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FileKind {
    Study,
    Vehicle,
    Mechanism,
    Tire,
}

impl FileKind {
    /// What `path` holds, told by its extension (`.tir`) or its required keys; None when
    /// it is none of them (or unreadable).
    fn of(path: &Path) -> Option<FileKind> {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("tir"))
        {
            return Some(FileKind::Tire);
        }
        let value = crate::json::read_value(path).ok()?;
        let has = |key: &str| value.get(key).is_some();
        if has("kind") && has("vehicle") {
            Some(FileKind::Study)
        } else if has("hardpoints") || has("sprung_mass_kg") {
            Some(FileKind::Vehicle)
        } else if has("bodies") && has("couplings") {
            Some(FileKind::Mechanism)
        } else {
            None
        }
    }

    fn words(self) -> &'static str {
        match self {
            FileKind::Study => "a study spec",
            FileKind::Vehicle => "a vehicle file",
            FileKind::Mechanism => "a mechanism file",
            FileKind::Tire => "a .tir tire file",
        }
    }

    fn command(self) -> &'static str {
        match self {
            FileKind::Study => "pushrod run (or validate, eval)",
            FileKind::Vehicle => "pushrod simulate",
            FileKind::Mechanism => "pushrod mechanism",
            FileKind::Tire => "pushrod tire curve (or invert)",
        }
    }

    /// `error` of a command that reads this kind of file from `path`, or, when `path` holds
    /// another kind, one line naming the command that reads it.
    fn or_hint(self, error: Error, path: &Path) -> Error {
        match FileKind::of(path) {
            Some(found) if found != self => Error::input(
                path.display().to_string(),
                "",
                format!(
                    "expected {}, found {}: use `{}`",
                    self.words(),
                    found.words(),
                    found.command()
                ),
            ),
            _ => error,
        }
    }
}

/// [`crate::study::validate::prepare`] with the hint for a file that is not a study spec.
fn prepare(
    spec: &Path,
    allow_large: bool,
) -> Result<(
    crate::study::validate::Study,
    Box<dyn crate::study::Objective>,
)> {
    crate::study::validate::prepare(spec, allow_large).map_err(|e| FileKind::Study.or_hint(e, spec))
}

/// Write `text` to standard output; a closed pipe is an error naming `<stdout>`, not a
/// panic.
fn write_stdout(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| Error::io("<stdout>", e))
}

/// A command-line error of clap's in one line: its message (the lines before clap's first
/// blank line, joined), its tips (`a similar argument exists: '--force'`) and the usage of
/// the command it is about, without clap's `--help` hint.
fn usage_error(error: &clap::Error) -> String {
    let text = error.render().to_string();
    let mut blocks = text.split("\n\n").map(|b| {
        b.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    });
    let first = blocks.next().unwrap_or_default();
    let mut line = first.strip_prefix("error: ").unwrap_or(&first).to_string();
    for block in blocks {
        if let Some(tip) = block.strip_prefix("tip: ") {
            line.push_str(&format!("; {tip}"));
        } else if let Some(usage) = block.strip_prefix("Usage: ") {
            line.push_str(&format!(" (usage: {usage})"));
        }
    }
    line
}
