//! `pushrod eval SPEC --points FILE.csv`: evaluate given design points and print one CSV row
//! per point, the bridge to external optimisers (pymoo, Optuna, SciPy; `examples/`).
//!
//! The points file is read as CSV (RFC 4180, the `csv` crate): a UTF-8 BOM, quoted headers,
//! CRLF line ends, blank lines and a leading unnamed index column (what pandas' `to_csv`
//! writes by default) are all accepted, `-` reads standard input. A malformed file (a
//! missing, unknown or repeated column, a field count that differs from the header's, a
//! cell that is not a finite number) is refused with one line per problem naming the file,
//! the line and the column, exit code 2, before anything is evaluated. A point that is a
//! valid number but not a valid design (a negative spring rate) is not an error: its row
//! has status `invalid` and the reason, and the other points are evaluated.
//!
//! Output columns: `case` (the point's position in the file, from 0), the variables (the
//! inputs echoed), the study's metrics, `status`, `reason`; names `name [unit]` as in
//! `evaluations.csv`, or plain with `--plain-headers`. Rows are printed as soon as every
//! earlier point has finished, so the order is always the file's; the output is flushed
//! whenever the next row is not ready yet (a reader sees each row as soon as it could
//! without one system call per row when rows come faster than that).

use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use rayon::prelude::*;

use crate::error::{Error, InputError, Result};
use crate::format::{cell, number};
use crate::study::runner::Progress;
use crate::study::table::{csv_line, metric_headers, variable_headers};
use crate::study::validate::Study;
use crate::study::{CaseResult, Objective};

/// `pushrod eval SPEC --points FILE.csv`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The study spec (JSON): its variables name the columns of the points file.
    pub spec: PathBuf,
    /// Design points: a CSV file with a header naming the variables (`-`: standard input).
    #[arg(long, value_name = "FILE.csv|-")]
    pub points: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Plain column names in the output (`spring`, not `spring [N/m]`).
    #[arg(long)]
    pub plain_headers: bool,
}

/// The design points of a file, in file order.
#[derive(Debug)]
struct Points {
    /// The file as named in messages (`<stdin>` for `-`).
    file: String,
    /// Variable values of each point, in variable order.
    rows: Vec<Vec<f64>>,
}

/// `eval`: check the spec and the points, then evaluate and print the rows in file order.
pub fn eval(args: EvalArgs) -> Result<ExitCode> {
    let (study, objective) = super::prepare(&args.spec, true)?;
    if study.variables().is_empty() {
        return Err(Error::Usage(format!(
            "{}: eval needs a study with variables",
            study.file()
        )));
    }
    let points = read_points(&args.points, &study)?;
    for warning in bounds_warnings(&study, &points) {
        eprintln!("pushrod: warning: {warning}");
    }
    let threads = super::study::threads(args.threads)?;
    let units = !args.plain_headers;
    let mut header = vec!["case".to_string()];
    header.extend(variable_headers(&study, units));
    header.extend(metric_headers(study.metrics(), objective.as_ref(), units));
    header.extend(["status".to_string(), "reason".to_string()]);
    // Buffered here (standard output alone writes at every line end) and flushed when the
    // next row is not ready yet.
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let stdout_error = |e| Error::io("<stdout>", e);
    out.write_all(csv_line(&header).as_bytes())
        .and_then(|()| out.flush())
        .map_err(stdout_error)?;
    let progress = Progress::new(std::io::stderr().is_terminal());
    progress.start(points.rows.len() as u64, "points");
    let mut written = Ok(());
    evaluate_in_order(&study, objective.as_ref(), &points, threads, |delivery| {
        written = match delivery {
            Delivery::Row(i, result) => {
                progress.done(result.is_ok());
                out.write_all(eval_row(&study, i, &points.rows[i], &result).as_bytes())
            }
            Delivery::Waiting => out.flush(),
        };
        written.is_ok()
    })?;
    if written.is_ok() {
        written = out.flush();
    }
    progress.finish();
    match written {
        // The reader stopped reading (`| head`): what it wanted was written.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        other => other.map_err(stdout_error)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// One output row: case, the inputs, the metrics, status, reason.
fn eval_row(study: &Study, case: usize, values: &[f64], result: &CaseResult) -> String {
    let mut row = vec![case.to_string()];
    row.extend(values.iter().map(|&x| number(x)));
    for m in study.metrics() {
        row.push(cell(result.metrics.get(m).copied().flatten()));
    }
    row.push(result.status.to_string());
    row.push(result.reason.clone().unwrap_or_default());
    csv_line(&row)
}

/// The case document of one point, or why it is not a valid design (status `invalid`).
fn document(
    study: &Study,
    objective: &dyn Objective,
    vehicle_file: &str,
    values: &[f64],
) -> std::result::Result<serde_json::Value, String> {
    let mut doc = study.base_document().clone();
    for (v, &x) in study.variables().iter().zip(values) {
        crate::json::set_number(&mut doc, &v.path, x)?;
    }
    let problems = objective.check(&doc, vehicle_file);
    if problems.is_empty() {
        Ok(doc)
    } else {
        Err(problems
            .iter()
            .map(|e| format!("{}: {}", e.location, e.message))
            .collect::<Vec<_>>()
            .join("; "))
    }
}

/// Points evaluated per block. A point's case document (the whole vehicle document, a few
/// KB) is built by the worker that evaluates it, and a block's results are all handed over
/// before the next block starts, so memory holds at most a block's documents and results,
/// whatever the number of points.
const BLOCK: usize = 1024;

/// What [`evaluate_in_order`] hands its sink.
enum Delivery {
    /// The result of the point at this index (in file order).
    Row(usize, CaseResult),
    /// No further row is ready: the evaluation waits for one (the moment to flush).
    Waiting,
}

/// Evaluate every point on `threads` workers and hand the results to `sink` in file order,
/// each as soon as every earlier one is done, with [`Delivery::Waiting`] before each wait
/// for the next; stop after the block in flight once `sink` returns false (its output is
/// gone).
fn evaluate_in_order(
    study: &Study,
    objective: &dyn Objective,
    points: &Points,
    threads: usize,
    mut sink: impl FnMut(Delivery) -> bool,
) -> Result<()> {
    let vehicle_file = study.vehicle_file();
    let pool = crate::study::runner::pool(threads)?;
    let total = points.rows.len();
    for start in (0..total).step_by(BLOCK) {
        let block = start..(start + BLOCK).min(total);
        let (sender, receiver) = std::sync::mpsc::channel::<(usize, CaseResult)>();
        let mut going = true;
        std::thread::scope(|scope| {
            let work = block.clone();
            scope.spawn(|| {
                pool.install(|| {
                    work.into_par_iter().for_each_with(sender, |sender, i| {
                        let values = &points.rows[i];
                        let result = match document(study, objective, &vehicle_file, values) {
                            Ok(doc) => objective.evaluate(&doc),
                            Err(reason) => CaseResult::invalid(reason),
                        };
                        // The receiver lives until every sender is dropped.
                        let _ = sender.send((i, result));
                    });
                });
            });
            let mut pending = BTreeMap::new();
            let mut next = block.start;
            loop {
                let message = match receiver.try_recv() {
                    Ok(message) => Some(message),
                    Err(std::sync::mpsc::TryRecvError::Empty) => {
                        going = going && sink(Delivery::Waiting);
                        receiver.recv().ok()
                    }
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => None,
                };
                let Some((i, result)) = message else {
                    break;
                };
                pending.insert(i, result);
                while going && let Some(result) = pending.remove(&next) {
                    going = sink(Delivery::Row(next, result));
                    next += 1;
                }
            }
        });
        if !going {
            break;
        }
    }
    Ok(())
}

/// One warning per variable with points outside its bounds (the objective still evaluates
/// them: an optimiser may probe beyond a study's sampling range on purpose).
fn bounds_warnings(study: &Study, points: &Points) -> Vec<String> {
    let mut warnings = Vec::new();
    for (j, v) in study.variables().iter().enumerate() {
        let (lo, hi) = v.domain.bounds();
        let outside = points
            .rows
            .iter()
            .filter(|row| !(lo..=hi).contains(&row[j]))
            .count();
        if outside > 0 {
            warnings.push(format!(
                "{}: column '{}': {outside} of {} points outside the variable's bounds \
                 [{}, {}] (evaluated all the same)",
                points.file,
                v.name,
                points.rows.len(),
                number(lo),
                number(hi)
            ));
        }
    }
    warnings
}

/// Read the points of `path` (`-`: standard input) for `study`'s variables.
fn read_points(path: &Path, study: &Study) -> Result<Points> {
    let (text, file) = if path.as_os_str() == "-" {
        (crate::json::read_stdin()?, "<stdin>".to_string())
    } else {
        (crate::json::read_text(path)?, path.display().to_string())
    };
    parse_points(&text, &file, study)
}

/// Where a column of the points file goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Column {
    /// A leading unnamed index column (pandas): ignored.
    Index,
    /// Variable number i.
    Variable(usize),
}

/// Parse points text (see the module docs); `file` names it in messages.
fn parse_points(text: &str, file: &str, study: &Study) -> Result<Points> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let malformed = |e: csv::Error| {
        let line = e.position().map_or(0, |p| p.line());
        Error::input(file, format!("line {line}"), format!("malformed CSV: {e}"))
    };
    let mut records = reader.records();
    let Some(header) = records.next().transpose().map_err(malformed)? else {
        return Err(Error::input(
            file,
            "line 1",
            "expected a header naming the variables, found an empty file",
        ));
    };
    let header_line = header.position().map_or(1, |p| p.line());
    let at = format!("line {header_line}");
    let columns = header_columns(&header, study, file, &at)?;

    let variables = study.variables();
    let mut errors = Vec::new();
    let mut rows = Vec::new();
    for record in records {
        let record = record.map_err(malformed)?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() != columns.len() {
            errors.push(InputError::new(
                file,
                format!("line {line}"),
                format!(
                    "expected {} fields (as many as the header), found {}",
                    columns.len(),
                    record.len()
                ),
            ));
            continue;
        }
        let mut values = vec![f64::NAN; variables.len()];
        for (k, (column, text)) in columns.iter().zip(record.iter()).enumerate() {
            let Column::Variable(j) = *column else {
                continue;
            };
            match text.parse::<f64>() {
                Ok(x) if x.is_finite() => values[j] = x,
                _ => errors.push(InputError::new(
                    file,
                    format!("line {line}, column {} ({})", k + 1, variables[j].name),
                    format!("expected a finite number, found '{text}'"),
                )),
            }
        }
        rows.push(values);
    }
    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
    Ok(Points {
        file: file.to_string(),
        rows,
    })
}

/// What each header cell names: a variable (by name, or `name [unit]` as `eval` writes it)
/// or, first and unnamed, an index column. Every problem of the header is listed.
fn header_columns(
    header: &csv::StringRecord,
    study: &Study,
    file: &str,
    at: &str,
) -> Result<Vec<Column>> {
    let variables = study.variables();
    let names: Vec<&str> = variables.iter().map(|v| v.name.as_str()).collect();
    let mut errors = Vec::new();
    let mut columns = Vec::new();
    let mut seen: Vec<Option<usize>> = vec![None; variables.len()];
    for (k, name) in header.iter().enumerate() {
        let found = variables.iter().position(|v| {
            name == v.name || name == crate::units::with_unit(&v.name, &v.unit).as_str()
        });
        match found {
            Some(j) => {
                if let Some(first) = seen[j] {
                    errors.push(InputError::new(
                        file,
                        format!("{at}, column {}", k + 1),
                        format!(
                            "expected each variable once, found '{name}' as columns {} and {}",
                            first + 1,
                            k + 1
                        ),
                    ));
                }
                seen[j] = Some(k);
                columns.push(Column::Variable(j));
            }
            None if k == 0 && (name.is_empty() || name == "Unnamed: 0") => {
                columns.push(Column::Index);
            }
            None => {
                let hint = match crate::json::nearest(name, &names) {
                    Some(near) => format!("did you mean '{near}'?"),
                    None => format!("the variables are {}", names.join(", ")),
                };
                errors.push(InputError::new(
                    file,
                    format!("{at}, column {}", k + 1),
                    format!("expected a variable name, found '{name}'; {hint}"),
                ));
                columns.push(Column::Index);
            }
        }
    }
    for (v, seen) in variables.iter().zip(&seen) {
        if seen.is_none() {
            errors.push(InputError::new(
                file,
                at,
                format!("expected a column named '{}', found none", v.name),
            ));
        }
    }
    if errors.is_empty() {
        Ok(columns)
    } else {
        Err(Error::from_list(errors))
    }
}
