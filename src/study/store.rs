//! Result storage: one JSON line per finished case in `evaluations.jsonl` (appended and
//! written through at once, so a killed run loses only the cases in flight), shard files,
//! the study snapshot `study.json` used by resume and merge, and reading it all back.
//!
//! Layout of an output folder:
//! - `study.json`: the spec as read, its file and folder, the study key and the case count;
//! - `evaluations.jsonl`: records of an unsharded run (or the merged records);
//! - `shards/shard-I-of-N.jsonl` and, once the shard is complete, `shards/shard-I-of-N.json`;
//! - `evaluations.csv`, `report.json`, `run.json` (see `output`).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::objective::{CaseResult, CaseStatus};
use crate::error::{Error, Result};

/// One stored case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// Case index.
    pub case: u64,
    /// Content key (see `Study::case_key`).
    pub key: String,
    /// Name of a named (simulate) case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Variable values by variable name.
    pub values: BTreeMap<String, f64>,
    /// How the case ended.
    pub status: CaseStatus,
    /// Failure reason.
    pub reason: Option<String>,
    /// The study's metrics (null when absent).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Wall time of the evaluation (s); the only field that differs between runs.
    pub time_s: f64,
    /// FNV-1a of the record's JSON line without this field, set when it is stored: an edited
    /// or damaged record is detected when it is read back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<String>,
}

impl Record {
    /// The checksum of this record's content (its JSON without `check`).
    pub fn checksum(&self) -> String {
        checksum_of(&self.unchecked_json())
    }

    /// The record's JSON line without `check` (what its checksum is taken of), serialised
    /// from borrowed fields: the same bytes as the record with `check: None`.
    fn unchecked_json(&self) -> String {
        #[derive(Serialize)]
        struct Unchecked<'a> {
            case: u64,
            key: &'a str,
            #[serde(skip_serializing_if = "Option::is_none")]
            name: Option<&'a String>,
            values: &'a BTreeMap<String, f64>,
            status: &'a CaseStatus,
            reason: Option<&'a String>,
            metrics: &'a BTreeMap<String, Option<f64>>,
            time_s: f64,
        }
        serde_json::to_string(&Unchecked {
            case: self.case,
            key: &self.key,
            name: self.name.as_ref(),
            values: &self.values,
            status: &self.status,
            reason: self.reason.as_ref(),
            metrics: &self.metrics,
            time_s: self.time_s,
        })
        .expect("records serialise")
    }

    /// The case result carried by this record.
    pub fn result(&self) -> CaseResult {
        CaseResult {
            status: self.status,
            reason: self.reason.clone(),
            metrics: self.metrics.clone(),
        }
    }
}

/// The checksum of a record's JSON without `check`: FNV-1a, 16 hex digits.
fn checksum_of(json: &str) -> String {
    let mut hash = super::validate::Fnv1a::new();
    hash.write(json.as_bytes());
    format!("{:016x}", hash.finish())
}

/// A shard: slice `index` of `count` (cases with `case % count == index`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, from 0.
    pub index: u64,
    /// How many slices.
    pub count: u64,
}

impl Shard {
    /// Parse `I/N` (0 ≤ I < N).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::Usage(format!(
                "--shard: expected I/N with 0 ≤ I < N (e.g. 0/4), found '{text}'"
            ))
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The case indices of this shard among `total`.
    pub fn indices(&self, total: u64) -> impl Iterator<Item = u64> + '_ {
        (self.index..total).step_by(self.count as usize)
    }

    /// Number of cases of this shard among `total`.
    pub fn len(&self, total: u64) -> u64 {
        if total > self.index {
            (total - self.index).div_ceil(self.count)
        } else {
            0
        }
    }

    /// True when the shard has no case.
    pub fn is_empty(&self, total: u64) -> bool {
        self.len(total) == 0
    }

    /// File stem `shard-I-of-N`.
    pub fn stem(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// Parse a stem `shard-I-of-N`.
    pub fn from_stem(stem: &str) -> Option<Shard> {
        let rest = stem.strip_prefix("shard-")?;
        let (i, n) = rest.split_once("-of-")?;
        Some(Shard {
            index: i.parse().ok()?,
            count: n.parse().ok()?,
        })
    }
}

/// Paths inside an output folder: the names of the files every study run writes (a kind's
/// own files are named by its module in `study::kinds`, the rendered reports by `report`).
#[derive(Debug, Clone)]
pub struct Layout {
    /// The output folder.
    pub dir: PathBuf,
}

impl Layout {
    /// The layout of the output folder `dir`.
    pub fn at(dir: &Path) -> Layout {
        Layout {
            dir: dir.to_path_buf(),
        }
    }

    /// The spec snapshot used by resume and merge.
    pub const STUDY: &'static str = "study.json";
    /// The case records (JSON lines).
    pub const EVALUATIONS: &'static str = "evaluations.jsonl";
    /// One row per case.
    pub const EVALUATIONS_CSV: &'static str = "evaluations.csv";
    /// The deterministic study report; its presence marks a finished run.
    pub const REPORT: &'static str = "report.json";
    /// Timings, threads, host (what legitimately differs between runs).
    pub const RUN_INFO: &'static str = "run.json";
    /// The Pareto table.
    pub const PARETO_CSV: &'static str = "pareto.csv";
    /// The shards' folder.
    pub const SHARDS: &'static str = "shards";
    /// The lock file a run holds for its life.
    pub const LOCK: &'static str = ".lock";

    /// Files every finished unsharded run may hold besides the records and the snapshot:
    /// what `--force` removes before a new run, with the files of the kinds
    /// (`study::kinds::every_output`) and the rendered reports (`report::FILES`).
    pub fn outputs() -> impl Iterator<Item = &'static str> {
        [
            Self::EVALUATIONS_CSV,
            Self::REPORT,
            Self::RUN_INFO,
            Self::PARETO_CSV,
        ]
        .into_iter()
    }

    /// A file of the output folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
    /// `study.json`.
    pub fn study(&self) -> PathBuf {
        self.file(Self::STUDY)
    }
    /// `evaluations.jsonl`.
    pub fn evaluations(&self) -> PathBuf {
        self.file(Self::EVALUATIONS)
    }
    /// `report.json`.
    pub fn report(&self) -> PathBuf {
        self.file(Self::REPORT)
    }
    /// `shards/`.
    pub fn shards(&self) -> PathBuf {
        self.file(Self::SHARDS)
    }
    /// The records file of a shard.
    pub fn shard_records(&self, shard: Shard) -> PathBuf {
        self.shards().join(format!("{}.jsonl", shard.stem()))
    }
    /// The lock file of a running shard.
    pub fn shard_lock(&self, shard: Shard) -> PathBuf {
        self.shards().join(format!("{}.lock", shard.stem()))
    }
    /// The completion file of a shard.
    pub fn shard_done(&self, shard: Shard) -> PathBuf {
        self.shards().join(format!("{}.json", shard.stem()))
    }
}

/// File names inside the folder of one run (`simulate`, or a named case of a study).
pub struct RunFiles;

impl RunFiles {
    /// The time series.
    pub const TIMESERIES: &'static str = "timeseries.csv";
    /// The run's metrics.
    pub const METRICS: &'static str = "metrics.json";
    /// A named case of the analytic objective: its document and result.
    pub const CASE: &'static str = "case.json";
    /// A driven track's path: position, reference, heading, steer and a_y per step.
    pub const TRACK: &'static str = "track.csv";
    /// A driven track's top view: lanes, cones, reference and driven path.
    pub const TRACK_SVG: &'static str = "track.svg";

    /// Marks a folder as one pushrod wrote (so `--force` may replace it).
    pub const MARKER: &'static str = ".pushrod-run";

    /// Whether `dir` is a run folder pushrod wrote.
    pub fn is_run_folder(dir: &Path) -> bool {
        dir.join(Self::MARKER).is_file()
    }
}

/// The snapshot of the study kept in `study.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Always 1.
    pub schema_version: u32,
    /// Key of spec + base document.
    pub study_key: String,
    /// Number of cases.
    pub cases: u64,
    /// The spec file as given.
    pub spec_file: String,
    /// Its folder (absolute), to resolve the vehicle path again.
    pub spec_dir: PathBuf,
    /// The spec as read.
    pub spec: Value,
}

/// Appends records to a JSON-lines file, one `write` per record, safe to share across
/// threads.
#[derive(Debug)]
pub struct Appender {
    path: PathBuf,
    file: Mutex<File>,
}

impl Appender {
    /// Open `path` for appending (created if absent), after cutting any unterminated last
    /// line (the trace of a killed writer) so new records start on a line of their own.
    pub fn open(path: &Path) -> Result<Appender> {
        crate::fsio::refuse_symlink(path)?;
        if path.exists() {
            let valid_len = scan_records(path, |_, _| Ok(()))?;
            let file = OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            file.set_len(valid_len).map_err(|e| Error::io(path, e))?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        Ok(Appender {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// Append one record and hand it to the operating system at once.
    pub fn append(&self, record: &Record) -> Result<()> {
        // The record's JSON with `check` added as its last field, as serde writes it.
        let mut line = record.unchecked_json();
        let check = checksum_of(&line);
        line.pop();
        line.push_str(",\"check\":\"");
        line.push_str(&check);
        line.push_str("\"}\n");
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|e| Error::io(&self.path, e))?;
        abort_if_asked();
        Ok(())
    }
}

/// The environment variable of the deterministic interruption used by the kill-and-resume
/// tests: with `PUSHROD_ABORT_AFTER_RECORDS=N`, the process aborts (no clean-up, like a
/// SIGKILL) right after storing its N-th record. Not a user setting.
pub const ABORT_AFTER_RECORDS: &str = "PUSHROD_ABORT_AFTER_RECORDS";

/// Abort the process once this process has stored the records [`ABORT_AFTER_RECORDS`] asks
/// for (called with the store's lock held, so the count is exact).
fn abort_if_asked() {
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicU64, Ordering};
    static LIMIT: OnceLock<Option<u64>> = OnceLock::new();
    static STORED: AtomicU64 = AtomicU64::new(0);
    let limit = LIMIT.get_or_init(|| {
        std::env::var(ABORT_AFTER_RECORDS)
            .ok()
            .and_then(|v| v.parse().ok())
    });
    if let Some(limit) = *limit
        && STORED.fetch_add(1, Ordering::SeqCst) + 1 >= limit
    {
        std::process::abort();
    }
}

/// Read all complete records of a JSON-lines file; also returns the byte length of the
/// complete lines (an unterminated last line is ignored).
pub fn read_records(path: &Path) -> Result<(Vec<Record>, u64)> {
    let mut records = Vec::new();
    let len = scan_records(path, |_, record| {
        records.push(record);
        Ok(())
    })?;
    Ok((records, len))
}

/// Hand every complete record of a JSON-lines file to `visit` in file order, with the byte
/// offset of its line, one at a time (nothing is held); each record is checked against its
/// checksum. Returns the byte length of the complete lines (an unterminated last line is
/// ignored).
pub fn scan_records(path: &Path, mut visit: impl FnMut(u64, Record) -> Result<()>) -> Result<u64> {
    scan_lines(path, |n, offset, line| {
        match parse_line(path, || format!("line {n}"), line, true)? {
            Some(record) => visit(offset, record),
            None => Ok(()),
        }
    })
}

/// The first stored record of each case that `wanted` accepts, sorted by case, each checked
/// against its checksum; the other lines are skipped unparsed when they start as the tool
/// writes them (`{"case":N,`).
pub fn read_cases(path: &Path, wanted: impl Fn(u64) -> bool) -> Result<Vec<Record>> {
    let mut found = BTreeMap::new();
    scan_lines(path, |n, _, line| {
        if let Some(case) = leading_case(line)
            && !wanted(case)
        {
            return Ok(());
        }
        if let Some(record) = parse_line(path, || format!("line {n}"), line, true)?
            && wanted(record.case)
        {
            found.entry(record.case).or_insert(record);
        }
        Ok(())
    })?;
    Ok(found.into_values().collect())
}

/// The case number of a record line that starts as the tool writes it (`{"case":N,`).
fn leading_case(line: &[u8]) -> Option<u64> {
    let rest = line.strip_prefix(b"{\"case\":")?;
    let digits = rest.iter().take_while(|b| b.is_ascii_digit()).count();
    if rest.get(digits) != Some(&b',') {
        return None;
    }
    std::str::from_utf8(&rest[..digits]).ok()?.parse().ok()
}

/// Hand every complete line of a file to `visit` with its number (from 1) and byte offset;
/// returns the byte length of the complete lines.
fn scan_lines(path: &Path, mut visit: impl FnMut(usize, u64, &[u8]) -> Result<()>) -> Result<u64> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = BufReader::with_capacity(READ_BUFFER, file);
    let mut line = Vec::new();
    let mut offset = 0u64;
    let mut n = 0usize;
    loop {
        line.clear();
        let read = reader
            .read_until(b'\n', &mut line)
            .map_err(|e| Error::io(path, e))?;
        if read == 0 || line.last() != Some(&b'\n') {
            return Ok(offset);
        }
        n += 1;
        visit(n, offset, &line)?;
        offset += read as u64;
    }
}

/// Buffer of the readers of a records file.
const READ_BUFFER: usize = 1 << 20;

/// The record of a line of a records file, checked against its checksum when `verify`;
/// `None` for a blank line. `at` names the line in errors (`line 3`).
fn parse_line(
    path: &Path,
    at: impl Fn() -> String,
    line: &[u8],
    verify: bool,
) -> Result<Option<Record>> {
    let invalid = |e: &dyn std::fmt::Display| {
        Error::input(
            path.display().to_string(),
            at(),
            format!("expected a case record, found invalid data ({e})"),
        )
    };
    let text = std::str::from_utf8(line).map_err(|e| invalid(&e))?;
    let text = text.strip_suffix('\n').unwrap_or(text);
    let text = text.strip_suffix('\r').unwrap_or(text);
    if text.trim().is_empty() {
        return Ok(None);
    }
    let record: Record = serde_json::from_str(text).map_err(|e| invalid(&e))?;
    if verify
        && let Some(check) = &record.check
        && *check != record.checksum()
    {
        return Err(Error::input(
            path.display().to_string(),
            at(),
            format!(
                "expected a record matching its checksum {check}, found an edited or damaged \
                 record (case {}); use --force to start again",
                record.case
            ),
        ));
    }
    Ok(Some(record))
}

/// Where each case of a [`CaseRange`] is stored in a records file: the byte offset of its
/// first record (8 bytes per case), so that the records can be read back in case order
/// without holding them.
#[derive(Debug, Clone)]
pub struct CaseIndex {
    range: CaseRange,
    offsets: Vec<u64>,
    stored: u64,
    foreign: std::collections::BTreeSet<u64>,
}

impl CaseIndex {
    const ABSENT: u64 = u64::MAX;

    /// An index of `range` with nothing stored.
    pub fn new(range: CaseRange) -> CaseIndex {
        CaseIndex {
            range,
            offsets: vec![Self::ABSENT; range.len as usize],
            stored: 0,
            foreign: Default::default(),
        }
    }

    /// Note a record of `case` at `offset`; the first record of a case wins. A case outside
    /// the range is counted apart (see [`CaseIndex::found`]). Returns whether the record is
    /// the one indexed for its case.
    pub fn insert(&mut self, case: u64, offset: u64) -> bool {
        match self.range.position(case) {
            Some(p) if self.offsets[p as usize] == Self::ABSENT => {
                self.offsets[p as usize] = offset;
                self.stored += 1;
                true
            }
            Some(_) => false,
            None => {
                self.foreign.insert(case);
                false
            }
        }
    }

    /// Whether case number `position` of the range is stored.
    pub fn has_position(&self, position: u64) -> bool {
        self.offsets[position as usize] != Self::ABSENT
    }

    /// The cases of the range that are stored.
    pub fn stored(&self) -> u64 {
        self.stored
    }

    /// The distinct cases stored, in the range or not.
    pub fn found(&self) -> u64 {
        self.stored + self.foreign.len() as u64
    }

    /// Whether every case of the range is stored and nothing else.
    pub fn is_exact(&self) -> bool {
        self.stored == self.range.len && self.foreign.is_empty()
    }

    /// The indexed range.
    pub fn range(&self) -> CaseRange {
        self.range
    }

    /// Hand the stored records of the range to `visit` in case order, reading each from its
    /// offset in `path` (one buffered pass when the file is in case order, as a run writes
    /// it up to the interleaving of its threads).
    pub fn read_in_order(
        &self,
        path: &Path,
        mut visit: impl FnMut(Record) -> Result<()>,
    ) -> Result<()> {
        let mut reader = self.reader(path)?;
        while let Some(record) = reader.next_record()? {
            visit(record)?;
        }
        Ok(())
    }

    /// A reader of the stored records of the range in case order (see
    /// [`CaseIndex::read_in_order`]).
    pub fn reader(&self, path: &Path) -> Result<OrderedReader<'_>> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        Ok(OrderedReader {
            path: path.to_path_buf(),
            reader: BufReader::with_capacity(READ_BUFFER, file),
            at: 0,
            offsets: self.offsets.iter(),
            line: Vec::new(),
        })
    }
}

/// Reads the records a [`CaseIndex`] points at, in case order.
pub struct OrderedReader<'a> {
    path: PathBuf,
    reader: BufReader<File>,
    at: u64,
    offsets: std::slice::Iter<'a, u64>,
    line: Vec<u8>,
}

impl OrderedReader<'_> {
    /// The record of the next stored case, `None` after the last.
    pub fn next_record(&mut self) -> Result<Option<Record>> {
        let Some(&offset) = self.offsets.find(|&&o| o != CaseIndex::ABSENT) else {
            return Ok(None);
        };
        let path = self.path.as_path();
        if offset != self.at {
            self.reader
                .seek_relative(offset as i64 - self.at as i64)
                .map_err(|e| Error::io(path, e))?;
        }
        self.line.clear();
        let read = self
            .reader
            .read_until(b'\n', &mut self.line)
            .map_err(|e| Error::io(path, e))?;
        self.at = offset + read as u64;
        let at = || format!("byte {offset}");
        // Checked against its checksum by the scan that built the index (under the
        // folder's lock), so not again.
        let record = parse_line(path, at, &self.line, false)?.ok_or_else(|| {
            Error::input(
                path.display().to_string(),
                at(),
                "expected a case record, found a changed file",
            )
        })?;
        Ok(Some(record))
    }
}

/// The cases `first, first + step, …` (`len` of them): a whole plan, or one shard's slice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseRange {
    /// The first case.
    pub first: u64,
    /// The step between cases (≥ 1).
    pub step: u64,
    /// How many cases.
    pub len: u64,
}

impl CaseRange {
    /// Every case of a plan of `total`.
    pub fn all(total: u64) -> CaseRange {
        CaseRange {
            first: 0,
            step: 1,
            len: total,
        }
    }

    /// The cases of `shard` among `total`, or all of them.
    pub fn of(shard: Option<Shard>, total: u64) -> CaseRange {
        match shard {
            None => CaseRange::all(total),
            Some(s) => CaseRange {
                first: s.index,
                step: s.count,
                len: s.len(total),
            },
        }
    }

    /// Case number `position` (< len) of the range.
    pub fn case(&self, position: u64) -> u64 {
        self.first + position * self.step
    }

    /// The position of `case` in the range, if it is one of its cases.
    pub fn position(&self, case: u64) -> Option<u64> {
        let offset = case.checked_sub(self.first)?;
        (offset % self.step == 0 && offset / self.step < self.len).then_some(offset / self.step)
    }
}

/// Read a `study.json` snapshot.
pub fn read_snapshot(path: &Path) -> Result<Snapshot> {
    let value = crate::json::read_value(path)?;
    Ok(crate::json::from_value(
        &value,
        &path.display().to_string(),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        let total = 10;
        let mut all: Vec<u64> = (0..3)
            .flat_map(|i| {
                Shard { index: i, count: 3 }
                    .indices(total)
                    .collect::<Vec<_>>()
            })
            .collect();
        all.sort();
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        assert_eq!(Shard { index: 0, count: 3 }.len(total), 4);
        assert_eq!(Shard { index: 2, count: 3 }.len(total), 3);
        assert_eq!(Shard::parse("1/3").unwrap(), Shard { index: 1, count: 3 });
        for bad in ["3/3", "1", "a/2", "0/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard { index: 4, count: 7 };
        assert_eq!(Shard::from_stem(&s.stem()), Some(s));
    }

    #[test]
    fn the_checksum_is_that_of_the_serde_json_without_check() {
        let record = Record {
            case: 7,
            key: "k".into(),
            name: Some("a \"named\" case".into()),
            values: BTreeMap::new(),
            status: CaseStatus::Failed,
            reason: Some("why".into()),
            metrics: BTreeMap::from([("f".into(), Some(-0.0)), ("g".into(), None)]),
            time_s: 1.5e-7,
            check: Some("ignored".into()),
        };
        let plain = Record {
            check: None,
            ..record.clone()
        };
        let json = serde_json::to_string(&plain).unwrap();
        assert_eq!(record.unchecked_json(), json);
        assert_eq!(record.checksum(), checksum_of(&json));
    }

    #[test]
    fn an_unterminated_last_line_is_cut_on_reopen() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.jsonl");
        let record = Record {
            case: 1,
            key: "k".into(),
            name: None,
            values: BTreeMap::from([("x".into(), 0.5)]),
            status: CaseStatus::Ok,
            reason: None,
            metrics: BTreeMap::from([("f".into(), None)]),
            time_s: 0.0,
            check: None,
        };
        let appender = Appender::open(&path).unwrap();
        appender.append(&record).unwrap();
        drop(appender);
        // The stored line and the checksum are the serde JSON of the record (with and
        // without `check`), as every earlier version wrote them.
        let plain = serde_json::to_string(&record).unwrap();
        assert_eq!(record.checksum(), checksum_of(&plain));
        let stored = Record {
            check: Some(record.checksum()),
            ..record.clone()
        };
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{}\n", serde_json::to_string(&stored).unwrap())
        );
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("{\"case\": 2, \"ke");
        std::fs::write(&path, &text).unwrap();
        let appender = Appender::open(&path).unwrap();
        appender.append(&record).unwrap();
        let (records, _) = read_records(&path).unwrap();
        let stored = Record {
            check: Some(record.checksum()),
            ..record
        };
        assert_eq!(records, vec![stored.clone(), stored.clone()]);
        // An edited record no longer matches its checksum.
        let edited = std::fs::read_to_string(&path)
            .unwrap()
            .replacen("\"x\":0.5", "\"x\":0.6", 1);
        std::fs::write(&path, edited).unwrap();
        let error = read_records(&path).unwrap_err().to_string();
        assert!(
            error.contains("line 1") && error.contains("checksum"),
            "{error}"
        );
    }
}
