//! A study run's output folder as a library type: [`Session::open`] checks what the folder
//! holds (finished, unfinished, another spec), applies `force` and `resume`, and writes the
//! spec snapshot; the kinds evaluate into it; [`Session::finish`] writes the deterministic
//! results (`evaluations.csv`, `pareto.csv`, `report.json`) and `run.json`, and returns a
//! [`Summary`]. Rendering reports and printing are the caller's (`report`, `cli`).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde::Serialize;

use super::objective::Objective;
use super::output::{Records, StudyReport, Tally, commit_report, write_results};
use super::runner::{Mode, RunOptions, run_cases};
use super::sections::KindSections;
use super::store::{
    Appender, CaseIndex, CaseRange, Layout, Record, RunFiles, Shard, Snapshot, read_records,
    read_snapshot, scan_records,
};
use super::validate::objective_for;
use super::validate::{Case, Study};
use crate::error::{Error, Result};
use crate::fsio;

/// How to open an output folder.
#[derive(Debug, Clone, Default)]
pub struct OpenOptions {
    /// Output folder (default: `results/<study name>/`).
    pub out: Option<PathBuf>,
    /// Finish an interrupted run: keep the cases already stored.
    pub resume: bool,
    /// Replace an existing run.
    pub force: bool,
    /// Evaluate only this slice of the cases, into `shards/`.
    pub shard: Option<Shard>,
    /// The files a run may hold besides those of every run ([`Layout::outputs`]): every
    /// kind's own and the rendered reports'. `force` removes them with the run's.
    pub outputs: Vec<&'static str>,
}

/// What [`Session::open`] found.
#[derive(Debug)]
pub enum Opened<'a> {
    /// A session to evaluate into.
    Ready(Session<'a>),
    /// `resume` of a run (or shard) that had already finished: nothing to evaluate.
    AlreadyFinished(Layout),
}

/// An opened output folder of one study run.
#[derive(Debug)]
pub struct Session<'a> {
    /// The exclusive lock on the folder, held for the session's life.
    _lock: std::fs::File,
    study: &'a Study,
    layout: Layout,
    shard: Option<Shard>,
    resume: bool,
    started: Instant,
    started_unix_s: f64,
}

/// What a kind hands to [`Session::finish`].
#[derive(Debug)]
pub struct Finished {
    /// Every stored record, in case order.
    pub records: Records,
    /// The kind's own `report.json` sections.
    pub sections: KindSections,
    /// Cases evaluated by this invocation.
    pub evaluated: u64,
    /// Cases taken from an interrupted invocation.
    pub resumed: u64,
}

/// The outcome of a finished run, for the summary line.
#[derive(Debug, Clone)]
pub struct Summary {
    /// The study's name.
    pub study: String,
    /// The output folder.
    pub dir: PathBuf,
    /// Records of the run (or shard).
    pub cases: u64,
    /// Of which not `ok`.
    pub failed: u64,
    /// Evaluated by this invocation.
    pub evaluated: u64,
    /// Taken from an interrupted invocation.
    pub resumed: u64,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// The run was one shard.
    pub shard: Option<Shard>,
}

/// Facts about one run for `run.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// Always 1.
    pub schema_version: u32,
    /// `CARGO_PKG_VERSION`.
    pub tool_version: &'static str,
    /// The spec file as given.
    pub spec_file: String,
    /// The output folder.
    pub out_dir: String,
    /// The shard (`I/N`) or null.
    pub shard: Option<String>,
    /// Worker threads.
    pub threads: usize,
    /// Host name (from `HOSTNAME` or `/etc/hostname`).
    pub host: String,
    /// Start time (seconds since the Unix epoch).
    pub started_unix_s: f64,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Cases of this run (or shard).
    pub cases: u64,
    /// Cases evaluated by this invocation.
    pub evaluated: u64,
    /// Cases taken from an earlier, interrupted invocation.
    pub resumed: u64,
    /// Sum of the per-case evaluation times in the records (s).
    pub case_time_total_s: f64,
    /// Evaluated cases per second of wall time in this invocation.
    pub cases_per_s: f64,
}

/// The host name, best effort.
pub fn host_name() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| {
            std::fs::read_to_string("/etc/hostname")
                .ok()
                .map(|h| h.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn usage(message: String) -> Error {
    Error::Usage(message)
}

fn refused(message: String) -> Error {
    Error::Refused(message)
}

fn store(message: String) -> Error {
    Error::Store(message)
}

impl<'a> Session<'a> {
    /// Open the output folder for `study`: refuse a finished run (without `force`), an
    /// unfinished one (without `resume` or `force`) and a folder of another spec; with
    /// `force`, remove the previous run's outputs; create the folder and write the snapshot.
    pub fn open(study: &'a Study, options: &OpenOptions) -> Result<Opened<'a>> {
        if options.shard.is_some()
            && let Some(why) = study.kind().unshardable()
        {
            return Err(usage(format!("--shard: {why}")));
        }
        let layout = Layout {
            dir: options
                .out
                .clone()
                .unwrap_or_else(|| Path::new("results").join(study.name())),
        };
        let shard = options.shard;
        if let Some(s) = shard
            && s.count > study.case_count()
        {
            return Err(usage(format!(
                "--shard {}/{}: expected at most as many shards as cases ({}), found {}",
                s.index,
                s.count,
                study.case_count(),
                s.count
            )));
        }
        check_memory(study, available_memory())?;
        let lock = match shard {
            None => lock_folder(&layout)?,
            Some(s) => {
                fsio::create_dir(&layout.shards())?;
                lock_file(&layout, &layout.shard_lock(s))?
            }
        };
        let session = Session {
            _lock: lock,
            study,
            layout,
            shard,
            resume: options.resume,
            started: Instant::now(),
            started_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
        };
        let (records_path, finished_path) = (session.records_path(), session.finished_path());
        if finished_path.exists() && options.resume {
            return Ok(Opened::AlreadyFinished(session.layout));
        }
        if finished_path.exists() && !options.force {
            return Err(refused(format!(
                "{}: a finished run is there; use --force to replace it",
                finished_path.display()
            )));
        }
        if records_path.exists() && !options.resume && !options.force {
            return Err(refused(format!(
                "{}: an unfinished run is there; use --resume to finish it or --force to start \
                 again",
                records_path.display()
            )));
        }
        let layout = &session.layout;
        let snapshot_path = layout.study();
        if snapshot_path.exists() && !options.force {
            let old = read_snapshot(&snapshot_path)?;
            if old.study_key != study.study_key() {
                return Err(refused(format!(
                    "{}: holds a run of another spec or vehicle (study key {} here, {} now); use \
                     --force or another --out",
                    layout.dir.display(),
                    old.study_key,
                    study.study_key()
                )));
            }
        }
        let holds_a_run =
            layout.study().is_file() || records_path.exists() || finished_path.exists();
        let empty = std::fs::read_dir(&layout.dir).map_or(true, |entries| {
            entries
                .flatten()
                .all(|e| e.file_name() == std::ffi::OsStr::new(Layout::LOCK))
        });
        if options.force && !holds_a_run && !empty {
            return Err(refused(format!(
                "{}: holds no pushrod run (no {}); --force only replaces a run, so nothing was \
                 removed",
                layout.dir.display(),
                Layout::STUDY
            )));
        }
        for case in study.kind().named_cases() {
            let dir = layout.file(&case.name);
            if dir.exists() && !RunFiles::is_run_folder(&dir) {
                return Err(refused(format!(
                    "{}: exists and was not written by pushrod; move it or use another --out",
                    dir.display()
                )));
            }
        }
        if options.force {
            fsio::remove(&records_path)?;
            fsio::remove(&finished_path)?;
            if shard.is_none() {
                for name in Layout::outputs().chain(options.outputs.iter().copied()) {
                    fsio::remove(&layout.file(name))?;
                }
                for case in study.kind().named_cases() {
                    fsio::remove(&layout.file(&case.name))?;
                }
            }
        }
        fsio::create_dir(&layout.dir)?;
        if shard.is_some() {
            fsio::create_dir(&layout.shards())?;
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
        fsio::write_json_atomic(&snapshot_path, &snapshot, &session.tag())?;
        Ok(Opened::Ready(session))
    }

    /// The study.
    pub fn study(&self) -> &'a Study {
        self.study
    }

    /// The output folder.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Whether an interrupted run is being finished.
    pub fn resume(&self) -> bool {
        self.resume
    }

    /// The records file of this run (`evaluations.jsonl`, or the shard's).
    pub fn records_path(&self) -> PathBuf {
        self.shard
            .map_or(self.layout.evaluations(), |s| self.layout.shard_records(s))
    }

    /// The file whose presence marks this run finished (`report.json`, or the shard's).
    fn finished_path(&self) -> PathBuf {
        self.shard
            .map_or(self.layout.report(), |s| self.layout.shard_done(s))
    }

    fn tag(&self) -> String {
        self.shard.map_or("all".to_string(), |s| s.stem())
    }

    /// The records an interrupted run stored, by case (first copy of each), unchecked: the
    /// search kinds check them against the cases they regenerate.
    pub fn stored_records(&self) -> Result<BTreeMap<u64, Record>> {
        let mut stored = BTreeMap::new();
        let path = self.records_path();
        if path.exists() {
            for r in read_records(&path)?.0 {
                stored.entry(r.case).or_insert(r);
            }
        }
        Ok(stored)
    }

    /// Evaluate the planned cases of a sweep or `simulate` study (or of this shard) that are
    /// not stored yet. `mode` says whether each case also writes its full outputs.
    pub fn evaluate_planned(
        &self,
        objective: &dyn Objective,
        options: &RunOptions,
        mode: Mode<'_>,
    ) -> Result<Finished> {
        let study = self.study;
        let range = CaseRange::of(self.shard, study.case_count());
        let records_path = self.records_path();
        let (before, _) = if records_path.exists() {
            checked_index(study, &records_path, range)?
        } else {
            (CaseIndex::new(range), Tally::default())
        };
        let resumed = before.stored();
        let pending = range.len - resumed;
        let appender = Appender::open(&records_path)?;
        options.progress.start(pending, "cases");
        run_cases(
            study,
            objective,
            range,
            &|p| before.has_position(p),
            options,
            mode,
            &|r| appender.append(r),
        )?;
        options.progress.finish();
        drop(appender);
        drop(before);
        let (index, tally) = checked_index(study, &records_path, range)?;
        if !index.is_exact() {
            return Err(store(format!(
                "{}: expected {} records after the run, found {}",
                records_path.display(),
                range.len,
                index.found()
            )));
        }
        Ok(Finished {
            records: Records::Stored {
                path: records_path,
                index,
                tally,
            },
            sections: KindSections::default(),
            evaluated: pending,
            resumed,
        })
    }

    /// Write `run.json` (or the shard's completion file) and, for a whole run, the
    /// deterministic results but `report.json`; returns the summary and, for a whole run, the
    /// report to render and then [`Session::commit`].
    pub fn finish(
        &self,
        objective: &dyn Objective,
        threads: usize,
        done: Finished,
    ) -> Result<(Summary, Option<StudyReport>)> {
        let study = self.study;
        let wall_s = self.started.elapsed().as_secs_f64();
        let records = &done.records;
        let tally = records.tally();
        let info = RunInfo {
            schema_version: 1,
            tool_version: env!("CARGO_PKG_VERSION"),
            spec_file: study.file().to_string(),
            out_dir: self.layout.dir.display().to_string(),
            shard: self.shard.map(|s| format!("{}/{}", s.index, s.count)),
            threads,
            host: host_name(),
            started_unix_s: self.started_unix_s,
            wall_s,
            cases: tally.cases,
            evaluated: done.evaluated,
            resumed: done.resumed,
            case_time_total_s: tally.time_s,
            cases_per_s: if wall_s > 0.0 {
                done.evaluated as f64 / wall_s
            } else {
                0.0
            },
        };
        let report = match self.shard {
            Some(_) => {
                fsio::write_json_atomic(&self.finished_path(), &info, &self.tag())?;
                None
            }
            None => {
                fsio::write_json(&self.layout.file(Layout::RUN_INFO), &info)?;
                Some(write_results(
                    study,
                    objective,
                    records,
                    &self.layout.dir,
                    done.sections,
                )?)
            }
        };
        let summary = Summary {
            study: study.name().to_string(),
            dir: self.layout.dir.clone(),
            cases: tally.cases,
            failed: tally.failed,
            evaluated: done.evaluated,
            resumed: done.resumed,
            wall_s,
            shard: self.shard,
        };
        Ok((summary, report))
    }

    /// Write `report.json`, the finished marker: the last file of a run.
    pub fn commit(&self, report: &StudyReport) -> Result<()> {
        commit_report(&self.layout.dir, report)
    }
}

/// Create the output folder and take the exclusive lock on it (`.lock`), so that two runs
/// (or a run and a resume, or a merge) never write one folder at once; a shard's run locks
/// its shard instead. The operating system
/// releases it when the process ends, however it ends.
pub fn lock_folder(layout: &Layout) -> Result<std::fs::File> {
    fsio::create_dir(&layout.dir)?;
    lock_file(layout, &layout.file(Layout::LOCK))
}

/// Take the exclusive lock `path` of the folder (a shard's run locks only its own shard, so
/// that the shards of one study can run at once into one folder).
fn lock_file(layout: &Layout, path: &Path) -> Result<std::fs::File> {
    let path = path.to_path_buf();
    fsio::refuse_symlink(&path)?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| Error::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(refused(format!(
            "{}: another pushrod process is writing this folder (it holds {}); wait for it to \
             end or use another --out",
            layout.dir.display(),
            path.display()
        ))),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&path, e)),
    }
}

/// Check a stored record against the study: index in range, key of this spec and vehicle,
/// values and name of the plan.
fn check_planned(study: &Study, path: &Path, r: &Record) -> Result<()> {
    let matches = r.case < study.case_count() && {
        let case = study.case(r.case);
        let values_match = study
            .variables()
            .iter()
            .zip(&case.values)
            .all(|(v, x)| r.values.get(&v.name) == Some(x))
            && r.values.len() == case.values.len();
        study.case_key(&case) == r.key && values_match && r.name == case.name
    };
    if matches {
        Ok(())
    } else {
        Err(refused(format!(
            "{}: case {} (key {}) was not written by this spec and vehicle; use --force or \
             another --out",
            path.display(),
            r.case,
            r.key
        )))
    }
}

/// Index the stored records of `path` for the cases of `range` in one pass, each record
/// checked against the study (`check_planned`); of duplicates of one case the first copy
/// counts. Returns the index and the counts of the indexed records.
pub fn checked_index(study: &Study, path: &Path, range: CaseRange) -> Result<(CaseIndex, Tally)> {
    let mut index = CaseIndex::new(range);
    let mut tally = Tally::default();
    scan_records(path, |offset, r| {
        check_planned(study, path, &r)?;
        if index.insert(r.case, offset) {
            tally.add(&r);
        }
        Ok(())
    })?;
    Ok((index, tally))
}

/// The outcome of [`merge_shards`].
#[derive(Debug)]
pub struct Merged {
    /// The study's name.
    pub study: String,
    /// Shards merged.
    pub shards: u64,
    /// Cases merged.
    pub cases: u64,
    /// Of which not `ok`.
    pub failed: u64,
    /// The folder already held this merge; nothing was written.
    pub already: bool,
    /// The merged report, to render and then commit with [`commit_report`].
    pub report: Option<StudyReport>,
    /// The folder's lock, held until the report is committed.
    pub lock: Option<std::fs::File>,
}

/// Check that every shard in `dir` is present and complete, deduplicate by key, and write the
/// combined `evaluations.jsonl`, `evaluations.csv`, `report.json` and `run.json`.
///
/// A folder that is already merged is not overwritten without `force`: merging it again
/// from the same shards is a no-op that succeeds (a re-queued Slurm task and its merge job
/// may run twice), merging different shards into it is refused.
pub fn merge_shards(dir: &Path, force: bool) -> Result<Merged> {
    let layout = Layout::at(dir);
    // Read first: a folder without a study is refused before anything (the lock) is written.
    let snapshot = read_snapshot(&layout.study())?;
    let _lock = lock_folder(&layout)?;
    let (study, objective) = study_of_snapshot(&layout, &snapshot)?;

    let shards_dir = layout.shards();
    let entries = std::fs::read_dir(&shards_dir).map_err(|e| Error::io(&shards_dir, e))?;
    let mut counts = std::collections::BTreeSet::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(&shards_dir, e))?;
        let file_name = entry.file_name().to_string_lossy().to_string();
        if let Some(stem) = file_name.strip_suffix(".jsonl")
            && let Some(s) = Shard::from_stem(stem)
        {
            counts.insert(s.count);
        }
    }
    let count = match counts.len() {
        1 => *counts.first().expect("one count"),
        0 => {
            return Err(store(format!(
                "{}: expected shard files shard-I-of-N.jsonl, found none",
                shards_dir.display()
            )));
        }
        _ => {
            return Err(store(format!(
                "{}: expected shards of one split, found splits into {:?} shards",
                shards_dir.display(),
                counts
            )));
        }
    };
    let total = study.case_count();
    let mut problems = Vec::new();
    let mut shards = Vec::new();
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
        let range = CaseRange::of(Some(shard), total);
        let (stored, _) = checked_index(&study, &records, range)?;
        if !stored.is_exact() {
            problems.push(format!(
                "shard {index}/{count} holds {} of its {} cases ({})",
                stored.found(),
                range.len,
                records.display()
            ));
        }
        shards.push((records, stored));
        infos.push(crate::json::read_value(&done)?);
    }
    if !problems.is_empty() {
        return Err(store(format!(
            "{}: cannot merge: {}",
            layout.dir.display(),
            problems.join("; ")
        )));
    }
    // The merged records in case order, written to a temporary file (case `c` is in shard
    // `c % count`) and indexed as they are written.
    let merged = layout.evaluations();
    let tmp = fsio::temporary(&merged, "merge");
    let (index, tally) = write_merged(&shards, total, &tmp)?;
    let summary = Merged {
        study: study.name().to_string(),
        shards: count,
        failed: tally.failed,
        cases: tally.cases,
        already: false,
        report: None,
        lock: None,
    };
    if layout.report().exists() && !force {
        let same = same_contents(&merged, &tmp);
        fsio::remove(&tmp)?;
        if same {
            return Ok(Merged {
                already: true,
                ..summary
            });
        }
        return Err(refused(format!(
            "{}: holds a merged run of other shard results; use --force to replace it",
            layout.dir.display()
        )));
    }
    std::fs::rename(&tmp, &merged).map_err(|e| Error::io(&merged, e))?;
    fsio::write_json(
        &layout.file(Layout::RUN_INFO),
        &serde_json::json!({"schema_version": 1, "tool_version": env!("CARGO_PKG_VERSION"),
                "merged_shards": count, "host": host_name(), "shards": infos}),
    )?;
    let records = Records::Stored {
        path: merged,
        index,
        tally,
    };
    let report = write_results(
        &study,
        objective.as_ref(),
        &records,
        &layout.dir,
        KindSections::default(),
    )?;
    Ok(Merged {
        report: Some(report),
        lock: Some(_lock),
        ..summary
    })
}

/// Write the records of complete `shards` (each file with its index) into `path` in case
/// order, one JSON line each; returns the index of `path` and the counts of its records.
fn write_merged(
    shards: &[(PathBuf, CaseIndex)],
    total: u64,
    path: &Path,
) -> Result<(CaseIndex, Tally)> {
    let mut readers = shards
        .iter()
        .map(|(file, index)| index.reader(file))
        .collect::<Result<Vec<_>>>()?;
    let mut index = CaseIndex::new(CaseRange::all(total));
    let mut tally = Tally::default();
    fsio::refuse_symlink(path)?;
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
    let mut offset = 0u64;
    for case in 0..total {
        let reader = &mut readers[(case % shards.len() as u64) as usize];
        let Some(r) = reader.next_record()? else {
            break;
        };
        let mut line = serde_json::to_string(&r).expect("records serialise");
        line.push('\n');
        out.write_all(line.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        index.insert(r.case, offset);
        tally.add(&r);
        offset += line.len() as u64;
    }
    out.flush().map_err(|e| Error::io(path, e))?;
    Ok((index, tally))
}

/// Whether two files hold the same bytes (false when either cannot be read).
fn same_contents(a: &Path, b: &Path) -> bool {
    use std::io::Read;
    let (Ok(fa), Ok(fb)) = (std::fs::File::open(a), std::fs::File::open(b)) else {
        return false;
    };
    let (mut ra, mut rb) = (std::io::BufReader::new(fa), std::io::BufReader::new(fb));
    let (mut ba, mut bb) = ([0u8; 8192], [0u8; 8192]);
    loop {
        let n = match ra.read(&mut ba) {
            Ok(n) => n,
            Err(_) => return false,
        };
        if n == 0 {
            return rb.read(&mut bb).is_ok_and(|m| m == 0);
        }
        if rb.read_exact(&mut bb[..n]).is_err() || ba[..n] != bb[..n] {
            return false;
        }
    }
}

/// The study of a run folder, rebuilt from its `study.json` snapshot (the spec as it ran, and
/// its folder, so the base vehicle is read again) and checked against the snapshot's study
/// key: a spec or vehicle changed since the run is refused.
pub fn study_of_run(dir: &Path) -> Result<(Study, Box<dyn Objective>)> {
    let layout = Layout::at(dir);
    let snapshot = read_snapshot(&layout.study())?;
    study_of_snapshot(&layout, &snapshot)
}

fn study_of_snapshot(layout: &Layout, snapshot: &Snapshot) -> Result<(Study, Box<dyn Objective>)> {
    let mut study = Study::from_value(
        snapshot.spec.clone(),
        &snapshot.spec_file,
        &snapshot.spec_dir,
    )?;
    if study.study_key() != snapshot.study_key {
        return Err(store(format!(
            "{}: the spec or the vehicle changed since the run (study key {} then, {} now)",
            layout.study().display(),
            snapshot.study_key,
            study.study_key()
        )));
    }
    let objective = objective_for(&study)?;
    study.check_with(objective.as_ref())?;
    Ok((study, objective))
}

/// Case `index` of a run folder's study: its stored record (checked against the plan) and
/// its document, the base document with the case's values (or a named case's entries).
pub fn case_of_run(study: &Study, dir: &Path, index: u64) -> Result<(Record, serde_json::Value)> {
    let layout = Layout::at(dir);
    let path = layout.evaluations();
    if !path.exists() {
        return Err(store(format!(
            "{}: no stored cases (a sharded run is merged first: pushrod merge {})",
            path.display(),
            dir.display()
        )));
    }
    // A search's cases are not a function of their index: its records are checked below,
    // by the key of their own values.
    let found = if study.kind().is_search() {
        read_records(&path)?.0.into_iter().find(|r| r.case == index)
    } else {
        let mut found = None;
        scan_records(&path, |_, r| {
            check_planned(study, &path, &r)?;
            if r.case == index && found.is_none() {
                found = Some(r);
            }
            Ok(())
        })?;
        found
    };
    let record = found.ok_or_else(|| {
        store(format!(
            "{}: no case {index} (the case column of evaluations.csv)",
            path.display()
        ))
    })?;
    // A named case is its name; any other case is its variable values.
    let values = if study.kind().named_cases().is_empty() {
        study
            .variables()
            .iter()
            .map(|v| {
                record.values.get(&v.name).copied().ok_or_else(|| {
                    store(format!(
                        "{}: case {index} has no value of variable '{}'",
                        path.display(),
                        v.name
                    ))
                })
            })
            .collect::<Result<Vec<f64>>>()?
    } else {
        Vec::new()
    };
    let case = Case {
        index,
        name: record.name.clone(),
        values,
    };
    if study.case_key(&case) != record.key {
        return Err(store(format!(
            "{}: case {index} (key {}) was not written by this spec and vehicle",
            path.display(),
            record.key
        )));
    }
    let document = study
        .document(&case)
        .map_err(|m| usage(format!("case {index}: {m}")))?;
    Ok((record, document))
}

/// Bytes a run holds per case at its end: the index of its stored records (8) and, with
/// two or more objectives, the Pareto candidate of each case (about 100 with the ranks and
/// the sort), for `objectives` objective terms.
pub fn case_bytes(objectives: usize) -> u64 {
    if objectives >= 2 {
        8 + 100 + 8 * objectives as u64
    } else {
        8
    }
}

/// The memory the system can give a process now (`MemAvailable` of `/proc/meminfo`), or
/// `None` where that is not known.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuse, before anything is written, a run whose end cannot be held in memory (the index
/// of its records and its Pareto candidates, [`case_bytes`]; the merge of a sharded run
/// holds the same): an allocation that cannot succeed is an exit 2, not an abort after
/// hours.
pub fn check_memory(study: &Study, available: Option<u64>) -> Result<()> {
    let Some(available) = available else {
        return Ok(());
    };
    if study.kind().is_search() {
        return Ok(());
    }
    let cases = study.case_count();
    let needed = cases.saturating_mul(case_bytes(study.objective_terms().len()));
    if needed > available {
        return Err(usage(format!(
            "{}: this run would hold {cases} records at its end, about {:.1} GB, and the \
             machine has {:.1} GB available; use fewer cases (the merge of a sharded run \
             holds them all too)",
            study.file(),
            needed as f64 / 1e9,
            available as f64 / 1e9
        )));
    }
    Ok(())
}
