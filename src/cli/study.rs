//! Study commands: `validate`, `run` and `merge` (`eval` is in `eval.rs`). They check everything before
//! writing anything, and write only inside the output folder.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::study::kinds::{self, Planned};
use crate::study::runner::{Progress, RunOptions};
use crate::study::session::{
    OpenOptions, Opened, Session, Summary, available_memory, check_memory,
};
use crate::study::store::{Layout, Shard};

/// `pushrod validate SPEC`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// The study spec (JSON).
    pub spec: PathBuf,
    /// Allow more than 10 million cases.
    #[arg(long)]
    pub allow_large: bool,
}

/// `pushrod run SPEC`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The study spec (JSON).
    pub spec: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (default: `results/<study name>/` under the current folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Finish an interrupted run: skip the cases already stored.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Replace an existing run in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Evaluate only slice I of N (cases with index % N == I), into shards/; then `merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// No progress bar and no summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Exit 1 when any case failed.
    #[arg(long)]
    pub strict: bool,
    /// Allow more than 10 million cases.
    #[arg(long)]
    pub allow_large: bool,
}

/// `pushrod merge DIR`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The output folder the shards wrote into.
    pub dir: PathBuf,
    /// Replace a merged run made from other shard results.
    #[arg(long)]
    pub force: bool,
}

/// The worker count: `--threads N` (at least 1) or all cores.
pub(super) fn threads(requested: Option<usize>) -> Result<usize> {
    match requested {
        Some(0) => Err(Error::Usage(
            "--threads: expected at least 1, found 0".into(),
        )),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// A duration in readable units.
fn duration(seconds: f64) -> String {
    match seconds {
        s if s < 1e-3 => format!("{:.1} µs", s * 1e6),
        s if s < 1.0 => format!("{:.1} ms", s * 1e3),
        s if s < 3600.0 => format!("{s:.1} s"),
        s => format!("{:.1} h", s / 3600.0),
    }
}

/// `validate`: check everything, time one evaluation, print the case count and an estimate.
pub fn validate(args: ValidateArgs) -> Result<ExitCode> {
    let (study, objective) = super::prepare(&args.spec, args.allow_large)?;
    check_memory(&study, available_memory())?;
    let kind = kinds::of(&study, args.allow_large)?;
    let workers = threads(None)?;
    println!(
        "{}: valid: study '{}'{}",
        study.file(),
        study.name(),
        kind.describe(&study)
    );
    match kind.planned(&study) {
        Planned::Cases(n) => {
            // The middle case of the plan: the first one is a corner of the design space,
            // where a run may end early and make the estimate too low.
            let timed = n / 2;
            let doc = study
                .document(&study.case(timed))
                .map_err(|m| Error::input(study.file(), "", m))?;
            let start = Instant::now();
            let result = objective.evaluate(&doc);
            let one = start.elapsed().as_secs_f64();
            println!(
                "one evaluation (case {timed}, status {}) took {}; estimated run time {} on \
                 {workers} threads",
                result.status,
                duration(one),
                duration(one * n as f64 / workers as f64)
            );
        }
        Planned::Simulations { count, exact } => {
            // A search's design points are made as it runs: time the base document.
            let start = Instant::now();
            let result = objective.evaluate(study.base_document());
            let one = start.elapsed().as_secs_f64();
            println!(
                "one evaluation (the base document, status {}) took {}; {}{count} \
                 simulations, estimated run time {} on {workers} threads",
                result.status,
                duration(one),
                if exact { "" } else { "about " },
                duration(one * count as f64 / workers as f64)
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `run`: evaluate the study (or one shard of it) into the output folder, then render its
/// reports.
pub fn run(args: RunArgs) -> Result<ExitCode> {
    let (study, objective) = super::prepare(&args.spec, args.allow_large)?;
    let kind = kinds::of(&study, args.allow_large)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let threads = threads(args.threads)?;
    let session = match Session::open(
        &study,
        &OpenOptions {
            out: args.out.clone(),
            resume: args.resume,
            force: args.force,
            shard,
            outputs: kinds::every_output()
                .chain(crate::report::FILES.iter().copied())
                .collect(),
        },
    )? {
        Opened::Ready(session) => session,
        Opened::AlreadyFinished(layout) => {
            if shard.is_none() && !reports_present(&layout) {
                crate::report::study::rerender(&layout.dir)?;
            }
            if !args.quiet {
                println!(
                    "{}: the run in {} is already finished; nothing to do",
                    study.name(),
                    layout.dir.display()
                );
            }
            return Ok(ExitCode::SUCCESS);
        }
    };
    let options = RunOptions {
        threads,
        progress: Progress::new(!args.quiet && std::io::stderr().is_terminal()),
    };
    let dir = session.layout().dir.clone();
    on_interrupt_explain_resume(&args, &dir);
    // A named case (kind `simulate`) keeps its full outputs in its own folder.
    let write_case = |name: &str, document: &serde_json::Value| {
        let recorded = objective.evaluate_recorded(document)?;
        crate::report::case::write_case(&dir.join(name), &recorded)?;
        Ok(recorded.result())
    };
    let finished = kind.run(&session, objective.as_ref(), &options, &write_case)?;
    let (summary, report) = session.finish(objective.as_ref(), threads, finished)?;
    if let Some(report) = report {
        // The rendered reports first, report.json (the finished marker) last.
        crate::report::study::render_study_report(&dir, &report)?;
        session.commit(&report)?;
    }
    if !args.quiet {
        println!("{}", summary_line(&summary));
    }
    Ok(if args.strict && summary.failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// On Ctrl-C (or SIGTERM), say how to take the run up again, then exit with 130 as the
/// signal would have: every stored record is a complete line, and `--resume` keeps them.
fn on_interrupt_explain_resume(args: &RunArgs, dir: &Path) {
    let mut command = format!(
        "pushrod run {} --out {} --resume",
        args.spec.display(),
        dir.display()
    );
    if let Some(shard) = &args.shard {
        command.push_str(&format!(" --shard {shard}"));
    }
    // A second handler cannot be set (one run per process); keep the first.
    let _ = ctrlc::set_handler(move || {
        eprintln!("\ninterrupted; the finished cases are stored. Resume with:\n  {command}");
        std::process::exit(130);
    });
}

/// Whether the rendered reports of a finished run are all there.
fn reports_present(layout: &Layout) -> bool {
    [crate::report::REPORT_HTML, crate::report::REPORT_MD]
        .iter()
        .all(|f| layout.file(f).is_file())
}

/// The line `run` prints at the end.
fn summary_line(s: &Summary) -> String {
    format!(
        "{}: {} cases ({} ok, {} failed; {} evaluated now, {} resumed) in {:.2} s -> {}",
        s.study,
        s.cases,
        s.cases - s.failed,
        s.failed,
        s.evaluated,
        s.resumed,
        s.wall_s,
        s.dir.display()
    )
}

/// `merge`: combine the shards of a study run, then render its report.
pub fn merge(args: MergeArgs) -> Result<ExitCode> {
    let merged = crate::study::session::merge_shards(&args.dir, args.force)?;
    if merged.already {
        println!(
            "{}: already merged from these {} shards ({} cases); nothing to do",
            merged.study, merged.shards, merged.cases
        );
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(report) = &merged.report {
        crate::report::study::render_study_report(&args.dir, report)?;
        crate::study::output::commit_report(&args.dir, report)?;
    }
    println!(
        "{}: merged {} shards: {} cases ({} failed) -> {}",
        merged.study,
        merged.shards,
        merged.cases,
        merged.failed,
        args.dir.display()
    );
    Ok(ExitCode::SUCCESS)
}
