//! Command handlers: `validate`, `run`, `merge` and `eval`. They check everything before
//! writing anything, and write only inside the output folder.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde_json::json;

use super::objective::{Objective, objective_for, write_json};
use super::output::{RunInfo, csv_line, host_name, write_results};
use super::runner::{Mode, RunOptions, collect_cases, run_cases};
use super::store::{
    Appender, Layout, Record, Shard, Snapshot, read_records, read_snapshot, write_json_atomic,
};
use super::validate::{Cases, Study, prepare};
use crate::error::{Error, InputError, Result};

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
}

/// `pushrod eval SPEC --points FILE.csv`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The study spec (JSON): its variables name the columns of the points file.
    pub spec: PathBuf,
    /// Design points: a CSV file with a header naming the variables.
    #[arg(long)]
    pub points: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

fn threads(requested: Option<usize>) -> Result<usize> {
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
    let (study, objective) = prepare(&args.spec, args.allow_large)?;
    if let Cases::Search(_) = study.cases() {
        let size = super::search::describe(&study, objective.as_ref())?;
        println!("{}: valid: study '{}': {size}", study.file(), study.name());
        return Ok(ExitCode::SUCCESS);
    }
    let n = study.case_count();
    // The middle case of the plan: the first one is a corner of the design space, where a
    // run may end early and make the estimate too low.
    let timed = n / 2;
    let doc = study
        .document(&study.case(timed))
        .map_err(|m| Error::input(study.file(), "", m))?;
    let start = Instant::now();
    let result = objective.evaluate(&doc);
    let one = start.elapsed().as_secs_f64();
    let workers = threads(None)?;
    println!(
        "{}: valid: study '{}' with {n} cases",
        study.file(),
        study.name()
    );
    println!(
        "one evaluation (case {timed}, status {}) took {}; estimated run time {} on {workers} threads",
        result.status,
        duration(one),
        duration(one * n as f64 / workers as f64)
    );
    Ok(ExitCode::SUCCESS)
}

/// `run`: evaluate the study (or one shard of it) into the output folder.
pub fn run(args: RunArgs) -> Result<ExitCode> {
    let (study, objective) = prepare(&args.spec, args.allow_large)?;
    let search = matches!(study.cases(), Cases::Search(_));
    if search {
        super::search::describe(&study, objective.as_ref())?;
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if search && shard.is_some() {
        return Err(Error::Usage(
            "--shard: a search (min_vsa, pareto) runs in one process".into(),
        ));
    }
    let named = matches!(study.cases(), Cases::Named(_));
    if named && shard.is_some() {
        return Err(Error::Usage(
            "--shard: kind \"simulate\" runs its named cases in one process".into(),
        ));
    }
    let threads = threads(args.threads)?;
    let layout = Layout {
        dir: args
            .out
            .clone()
            .unwrap_or_else(|| Path::new("results").join(study.name())),
    };
    let records_path = shard.map_or(layout.evaluations(), |s| layout.shard_records(s));
    let finished_path = shard.map_or(layout.report(), |s| layout.shard_done(s));
    if finished_path.exists() && !args.force {
        return Err(Error::Usage(format!(
            "{}: a finished run is there; use --force to replace it",
            finished_path.display()
        )));
    }
    if records_path.exists() && !args.resume && !args.force {
        return Err(Error::Usage(format!(
            "{}: an unfinished run is there; use --resume to finish it or --force to start again",
            records_path.display()
        )));
    }
    let snapshot_path = layout.study();
    if snapshot_path.exists() && !args.force {
        let old = read_snapshot(&snapshot_path)?;
        if old.study_key != study.study_key() {
            return Err(Error::Usage(format!(
                "{}: holds a run of another spec or vehicle (study key {} here, {} now); use \
                 --force or another --out",
                layout.dir.display(),
                old.study_key,
                study.study_key()
            )));
        }
    }
    if args.force {
        let mut stale = vec![records_path.clone(), finished_path.clone()];
        if shard.is_none() {
            for f in [
                "evaluations.csv",
                "run.json",
                "summary.md",
                "pareto.csv",
                "generations.csv",
                "nsga2_state.json",
                "min_vsa.csv",
                "min_vsa_samples.csv",
            ] {
                stale.push(layout.dir.join(f));
            }
            if let Cases::Named(cases) = study.cases() {
                stale.extend(cases.iter().map(|c| layout.dir.join(&c.name)));
            }
        }
        for path in stale {
            remove(&path)?;
        }
    }
    let create = |p: &Path| std::fs::create_dir_all(p).map_err(|e| Error::io(p, e));
    create(&layout.dir)?;
    if shard.is_some() {
        create(&layout.shards())?;
    }
    let spec_dir =
        std::path::absolute(study.spec_dir()).map_err(|e| Error::io(study.spec_dir(), e))?;
    let snapshot = Snapshot {
        schema_version: 1,
        study_key: study.study_key(),
        cases: study.case_count(),
        spec_file: study.file().to_string(),
        spec_dir,
        spec: study.spec_value().clone(),
    };
    let tag = shard.map_or("all".to_string(), |s| s.stem());
    write_json_atomic(&snapshot_path, &snapshot, &tag)?;
    if search {
        return super::search::run(super::search::Context {
            study: &study,
            objective: objective.as_ref(),
            args: &args,
            threads,
            dir: &layout.dir,
        });
    }

    let total = study.case_count();
    let wanted: Vec<u64> = match shard {
        Some(s) => s.indices(total).collect(),
        None => (0..total).collect(),
    };
    let stored = if records_path.exists() {
        checked_records(&study, &records_path)?
    } else {
        BTreeMap::new()
    };
    let pending: Vec<u64> = wanted
        .iter()
        .copied()
        .filter(|i| !stored.contains_key(i))
        .collect();
    let resumed = (wanted.len() - pending.len()) as u64;

    let started_unix_s = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let start = Instant::now();
    let appender = Appender::open(&records_path)?;
    let options = RunOptions {
        threads,
        progress: !args.quiet && std::io::stderr().is_terminal(),
    };
    let mode = if named {
        Mode::WriteCases(&layout.dir)
    } else {
        Mode::Evaluate
    };
    run_cases(&study, objective.as_ref(), &pending, &options, mode, &|r| {
        appender.append(r)
    })?;
    drop(appender);
    let wall_s = start.elapsed().as_secs_f64();

    let records: Vec<Record> = checked_records(&study, &records_path)?
        .into_values()
        .collect();
    if records.len() != wanted.len() {
        return Err(Error::Usage(format!(
            "{}: expected {} records after the run, found {}",
            records_path.display(),
            wanted.len(),
            records.len()
        )));
    }
    let info = RunInfo {
        schema_version: 1,
        tool_version: env!("CARGO_PKG_VERSION"),
        spec_file: study.file().to_string(),
        out_dir: layout.dir.display().to_string(),
        shard: shard.map(|s| format!("{}/{}", s.index, s.count)),
        threads,
        host: host_name(),
        started_unix_s,
        wall_s,
        cases: wanted.len() as u64,
        evaluated: pending.len() as u64,
        resumed,
        case_time_total_s: records.iter().map(|r| r.time_s).sum(),
        cases_per_s: if wall_s > 0.0 {
            pending.len() as f64 / wall_s
        } else {
            0.0
        },
    };
    match shard {
        Some(_) => write_json_atomic(&finished_path, &info, &tag)?,
        None => {
            write_json(&layout.dir.join("run.json"), &info)?;
            if named {
                let cases: Vec<(String, _)> = records
                    .iter()
                    .map(|r| (r.name.clone().unwrap_or_default(), r.result()))
                    .collect();
                objective.write_summary(&cases, &layout.dir)?;
            }
            write_results(&study, objective.as_ref(), &records, &layout.dir)?;
            if !named {
                crate::report::study::write_study_report(&layout.dir)?;
            }
        }
    }
    let failed = records.iter().filter(|r| r.status != "ok").count();
    if !args.quiet {
        println!(
            "{}: {} cases ({} ok, {failed} failed; {} evaluated now, {resumed} resumed) in {:.2} s \
             -> {}",
            study.name(),
            records.len(),
            records.len() - failed,
            pending.len(),
            wall_s,
            layout.dir.display()
        );
    }
    Ok(if args.strict && failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// A finished search, handed to [`finish_search`] for the common final outputs.
#[derive(Debug)]
pub struct Finished {
    /// Every stored record, sorted by case.
    pub records: Vec<Record>,
    /// The search's own `report.json` sections.
    pub extra: serde_json::Map<String, serde_json::Value>,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Cases evaluated by this invocation.
    pub evaluated: u64,
    /// Cases taken from an interrupted invocation.
    pub resumed: u64,
}

/// The outputs every search writes at its end: `run.json`, `evaluations.csv`, `pareto.csv`
/// (two or more objectives), `report.json` with the search's sections, `report.html` and
/// `report.md`; then the summary line.
pub fn finish_search(context: super::search::Context<'_>, done: Finished) -> Result<ExitCode> {
    let (study, dir, args) = (context.study, context.dir, context.args);
    let records = &done.records;
    let info = RunInfo {
        schema_version: 1,
        tool_version: env!("CARGO_PKG_VERSION"),
        spec_file: study.file().to_string(),
        out_dir: dir.display().to_string(),
        shard: None,
        threads: context.threads,
        host: host_name(),
        started_unix_s: SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64() - done.wall_s),
        wall_s: done.wall_s,
        cases: records.len() as u64,
        evaluated: done.evaluated,
        resumed: done.resumed,
        case_time_total_s: records.iter().map(|r| r.time_s).sum(),
        cases_per_s: if done.wall_s > 0.0 {
            done.evaluated as f64 / done.wall_s
        } else {
            0.0
        },
    };
    write_json(&dir.join("run.json"), &info)?;
    super::output::write_results_with(study, context.objective, records, dir, done.extra)?;
    crate::report::study::write_study_report(dir)?;
    let failed = records.iter().filter(|r| r.status != "ok").count();
    if !args.quiet {
        println!(
            "{}: {} simulations ({} ok, {failed} not ok; {} evaluated now, {} resumed) in {:.2} \
             s -> {}",
            study.name(),
            records.len(),
            records.len() - failed,
            done.evaluated,
            done.resumed,
            done.wall_s,
            dir.display()
        );
    }
    Ok(if args.strict && failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Stored records by case index, each checked against the study (index in range, key of
/// this spec and vehicle); duplicates of one case are dropped.
fn checked_records(study: &Study, path: &Path) -> Result<BTreeMap<u64, Record>> {
    let (records, _) = read_records(path)?;
    let mut by_case = BTreeMap::new();
    for r in records {
        let matches = r.case < study.case_count() && study.case_key(&study.case(r.case)) == r.key;
        if !matches {
            return Err(Error::Usage(format!(
                "{}: case {} (key {}) was not written by this spec and vehicle; use --force or \
                 another --out",
                path.display(),
                r.case,
                r.key
            )));
        }
        by_case.entry(r.case).or_insert(r);
    }
    Ok(by_case)
}

fn remove(path: &Path) -> Result<()> {
    let result = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else if path.exists() {
        std::fs::remove_file(path)
    } else {
        Ok(())
    };
    result.map_err(|e| Error::io(path, e))
}

/// `merge`: check that every shard is present and complete, deduplicate by key, write the
/// combined `evaluations.jsonl`, `evaluations.csv`, `report.json` and `run.json`.
pub fn merge(args: MergeArgs) -> Result<ExitCode> {
    let layout = Layout { dir: args.dir };
    let snapshot = read_snapshot(&layout.study())?;
    let mut study = Study::from_value(
        snapshot.spec.clone(),
        &snapshot.spec_file,
        &snapshot.spec_dir,
    )?;
    if study.study_key() != snapshot.study_key {
        return Err(Error::Usage(format!(
            "{}: the spec or the vehicle changed since the shards ran (study key {} then, {} now)",
            layout.study().display(),
            snapshot.study_key,
            study.study_key()
        )));
    }
    let objective = objective_for(&study)?;
    study.check_with(objective.as_ref())?;

    let shards_dir = layout.shards();
    let entries = std::fs::read_dir(&shards_dir).map_err(|e| Error::io(&shards_dir, e))?;
    let mut counts = std::collections::BTreeSet::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(&shards_dir, e))?;
        let file_name = entry.file_name().to_string_lossy().to_string();
        if let Some(stem) = file_name.strip_suffix(".jsonl") {
            if let Some(s) = Shard::from_stem(stem) {
                counts.insert(s.count);
            }
        }
    }
    let count = match counts.len() {
        1 => *counts.first().expect("one count"),
        0 => {
            return Err(Error::Usage(format!(
                "{}: expected shard files shard-I-of-N.jsonl, found none",
                shards_dir.display()
            )));
        }
        _ => {
            return Err(Error::Usage(format!(
                "{}: expected shards of one split, found splits into {:?} shards",
                shards_dir.display(),
                counts
            )));
        }
    };
    let total = study.case_count();
    let mut problems = Vec::new();
    let mut merged: BTreeMap<u64, Record> = BTreeMap::new();
    let mut infos = Vec::new();
    for index in 0..count {
        let shard = Shard { index, count };
        let (records, done) = (layout.shard_records(shard), layout.shard_done(shard));
        if !records.exists() || !done.exists() {
            problems.push(format!(
                "shard {index}/{count} is {} ({})",
                if records.exists() {
                    "incomplete"
                } else {
                    "missing"
                },
                records.display()
            ));
            continue;
        }
        let stored = checked_records(&study, &records)?;
        let expected: Vec<u64> = shard.indices(total).collect();
        if stored.keys().copied().collect::<Vec<_>>() != expected {
            problems.push(format!(
                "shard {index}/{count} holds {} of its {} cases ({})",
                stored.len(),
                expected.len(),
                records.display()
            ));
        }
        for (case, r) in stored {
            merged.entry(case).or_insert(r);
        }
        infos.push(crate::json::read_value(&done)?);
    }
    if !problems.is_empty() {
        return Err(Error::Usage(format!(
            "{}: cannot merge: {}",
            layout.dir.display(),
            problems.join("; ")
        )));
    }
    let records: Vec<Record> = merged.into_values().collect();
    let mut text = String::new();
    for r in &records {
        text.push_str(&serde_json::to_string(r).expect("records serialise"));
        text.push('\n');
    }
    let tmp = layout.dir.join("evaluations.jsonl.tmp-merge");
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, layout.evaluations()).map_err(|e| Error::io(layout.evaluations(), e))?;
    write_json(
        &layout.dir.join("run.json"),
        &json!({"schema_version": 1, "tool_version": env!("CARGO_PKG_VERSION"),
                "merged_shards": count, "host": host_name(), "shards": infos}),
    )?;
    write_results(&study, objective.as_ref(), &records, &layout.dir)?;
    crate::report::study::write_study_report(&layout.dir)?;
    let failed = records.iter().filter(|r| r.status != "ok").count();
    println!(
        "{}: merged {count} shards: {} cases ({failed} failed) -> {}",
        study.name(),
        records.len(),
        layout.dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `eval`: evaluate the design points of a CSV file and print a metrics CSV in row order.
pub fn eval(args: EvalArgs) -> Result<ExitCode> {
    let (study, objective) = prepare(&args.spec, true)?;
    if study.variables().is_empty() {
        return Err(Error::Usage(format!(
            "{}: eval needs a study with variables",
            study.file()
        )));
    }
    let points = read_points(&args.points, &study)?;
    let file = args.points.display().to_string();
    let mut documents = Vec::new();
    let mut errors = Vec::new();
    for (line, values) in &points {
        let mut doc = study.base_document().clone();
        for (v, &x) in study.variables().iter().zip(values) {
            if let Err(m) = crate::json::set_number(&mut doc, &v.path, x) {
                errors.push(InputError::new(&file, format!("line {line}"), m));
            }
        }
        for e in objective.check(&doc, &study.vehicle_file()) {
            errors.push(InputError::new(
                &file,
                format!("line {line}"),
                format!("{}: {}", e.location, e.message),
            ));
        }
        documents.push(doc);
    }
    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
    let options = RunOptions {
        threads: threads(args.threads)?,
        progress: std::io::stderr().is_terminal(),
    };
    let results = collect_cases(objective.as_ref(), &documents, &options)?;
    print!("{}", eval_csv(&study, objective.as_ref(), &results));
    Ok(ExitCode::SUCCESS)
}

fn eval_csv(study: &Study, objective: &dyn Objective, results: &[super::CaseResult]) -> String {
    let mut header = vec!["point".to_string(), "status".into(), "reason".into()];
    for m in study.metrics() {
        let unit = objective.metric_unit(m);
        header.push(if unit.is_empty() {
            m.clone()
        } else {
            format!("{m} [{unit}]")
        });
    }
    let mut out = csv_line(&header);
    for (i, r) in results.iter().enumerate() {
        let mut row = vec![
            i.to_string(),
            r.status.clone(),
            r.reason.clone().unwrap_or_default(),
        ];
        for m in study.metrics() {
            let x = r
                .metrics
                .get(m)
                .copied()
                .flatten()
                .filter(|x| x.is_finite());
            row.push(x.map_or(String::new(), |x| x.to_string()));
        }
        out.push_str(&csv_line(&row));
    }
    out
}

/// Points of a CSV file: (line number, values in variable order).
fn read_points(path: &Path, study: &Study) -> Result<Vec<(usize, Vec<f64>)>> {
    let text = crate::json::read_text(path)?;
    let file = path.display().to_string();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(Error::input(
            &file,
            "line 1",
            "expected a header naming the variables, found an empty file",
        ));
    };
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut errors = Vec::new();
    let mut order = Vec::new();
    for v in study.variables() {
        match columns.iter().position(|c| *c == v.name) {
            Some(i) => order.push(i),
            None => errors.push(InputError::new(
                &file,
                "line 1",
                format!("expected a column named '{}', found none", v.name),
            )),
        }
    }
    for c in &columns {
        if !study.variables().iter().any(|v| v.name == *c) {
            errors.push(InputError::new(
                &file,
                "line 1",
                format!("expected only variable names as columns, found '{c}'"),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
    let mut points = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            errors.push(InputError::new(
                &file,
                format!("line {}", n + 1),
                format!("expected {} fields, found {}", columns.len(), fields.len()),
            ));
            continue;
        }
        let mut values = Vec::new();
        for (v, &i) in study.variables().iter().zip(&order) {
            match fields[i].parse::<f64>() {
                Ok(x) if x.is_finite() => values.push(x),
                _ => errors.push(InputError::new(
                    &file,
                    format!("line {}, column {}", n + 1, v.name),
                    format!("expected a finite number, found '{}'", fields[i]),
                )),
            }
        }
        points.push((n + 1, values));
    }
    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
    Ok(points)
}
