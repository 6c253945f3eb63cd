//! Threshold searches, kinds `threshold` and `min_vsa`: the least (or greatest) value of one
//! variable for which a metric meets a target, for each point of the grid of the other
//! variables.
//!
//! `"search": {"variable": NAME, "find": "least", "metric": "wheel_lift_margin",
//! "meets": "at_least", "target": 0, "presample": 9, "tolerance": 1e-4,
//! "max_iterations": 100, "report_at_answer": "ride_frequency_hz"}` (`spec::ThresholdSearchSpec`,
//! read by `validate`). Kind `threshold` names its `variable`; `find` is `least`
//! (default) or `greatest`, `meets` is `at_least` (m ≥ target, default) or `at_most`
//! (m ≤ target). Kind `min_vsa` is the VSA case of it: `find` is always `least` and
//! `variable` defaults to the variable whose path is `/vsa/spring_rate_n_per_m` (name a
//! `/vsa/lever_position_m` variable to search the lever position instead). The searched
//! variable needs `min < max`. Every other variable is a grid axis and lists its `values`;
//! grid points are numbered with the last variable fastest. Examples: the least VSA stiffness
//! with no wheel lift; the greatest steering amplitude of the paper's sine, or the greatest
//! ISO 3888-2 entry speed, with `wheel_lift_margin` at least 0.
//!
//! Per grid point, with m(x) the metric at x and "met" meaning the case is `ok` and m(x)
//! meets the target (**a case whose status is not `ok`, e.g. `travel_limit`, counts as not
//! meeting the target**, whatever its metric):
//! 1. presample `presample` evenly spaced points over [min, max] (both ends included);
//! 2. every adjacent pair whose met/not-met differs brackets a crossing (so the bracket never
//!    leaves [min, max]);
//! 3. each crossing is refined by argmin's Brent root finder (`numerics::find_root`) on
//!    f(x) = m(x) − target (target − m(x) for `at_most`), with f = −1 for a non-ok case: the
//!    resulting step is harmless because Brent keeps a sign-changing bracket and falls back to
//!    bisection whenever interpolation misbehaves. Brent is restarted on the tightened bracket
//!    until its width is at most `tolerance`·|x_met| (the reported crossing x_met is the met
//!    end of the bracket, so the target is met at x_met and the crossing lies within a
//!    relative `tolerance` of it, on its not-met side).
//!
//! The answer, in the search direction (increasing x for `least`, decreasing for
//! `greatest`; "first" is the end of the range the search starts from): status `met_at_min`
//! / `met_at_max` (every presample point met: answer = that end), `none_in_range` (none met:
//! no answer), `found` (exactly one crossing, from not met to met in the search direction),
//! or `not_monotone` (any other pattern: answer = the starting end when met there, else the
//! first not-met-to-met crossing; every refined crossing is listed). A dip narrower than the
//! presample spacing cannot be seen.
//!
//! Outputs (`<kind>` is `min_vsa` or `threshold`):
//! - `<kind>.csv`: one row per grid point: `<grid variables…>,answer,status,crossings,
//!   metric_at_answer,<report_at_answer>,simulations,grid_equivalent,limited_by` (`answer`
//!   empty when none; `crossings` separated by `;`; the `report_at_answer` metric (default
//!   `ride_frequency_hz`) of the case at the answer; `simulations` used at this grid point;
//!   `grid_equivalent` = ceil((max − min)/(tolerance · |answer|)) + 1, the points of a uniform
//!   grid of the same precision, empty when the answer is missing or 0; `limited_by`: see
//!   [`ThresholdRow::limited_by`]);
//! - `<kind>_samples.csv`: `grid_point,x,metric,status`, every evaluation in evaluation
//!   order;
//! - `report.json` gains `"<kind>"` (`sections::ThresholdSection`: the settings and the
//!   rows, from which `report` renders the answer); `evaluations.csv` and
//!   `evaluations.jsonl` hold every evaluation as case `grid_point·10000 + n` (n-th evaluation
//!   of the grid point).
//!
//! **Resume** works at evaluation granularity: the search is deterministic, so a resumed run
//! replays it and takes every evaluation already stored instead of simulating it again.

use std::cell::RefCell;
use std::collections::BTreeMap;

use rayon::prelude::*;

use super::{Planned, StudyKind, spec_error};
use crate::error::{Error, Result};
use crate::fsio;
use crate::numerics::{RootSettings, find_root};
use crate::study::objective::Objective;
use crate::study::output::Records;
use crate::study::runner::{CaseWriter, RunOptions, evaluate_point, pool};
use crate::study::sampling::Domain;
use crate::study::sections::{KindSections, ThresholdRow, ThresholdSection, ThresholdStatus};
use crate::study::session::{Finished, Session};
use crate::study::spec::{DEFAULT_REPORT_AT_ANSWER, Find, Meets, ThresholdSearchSpec};
use crate::study::store::{Appender, Record};
use crate::study::table::csv_line;
use crate::study::validate::{Case, Study};

/// Case indices of grid point g are g·STRIDE + n.
pub const STRIDE: u64 = 10_000;
/// Most Brent restarts per crossing.
const ROUNDS: usize = 12;

/// What tells kind `min_vsa` from kind `threshold`: its name, its files and its rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flavour {
    /// The answers, one row per grid point.
    pub table: &'static str,
    /// Every simulation of the search.
    pub samples: &'static str,
    /// Both files.
    pub outputs: &'static [&'static str],
    /// `min_vsa` searches the least VSA stiffness: `find` is always `least`, `variable`
    /// defaults to the variable at [`VSA_STIFFNESS`], and its section of `report.json` is
    /// `min_vsa` (`threshold` for kind `threshold`).
    pub vsa: bool,
}

/// Kind `min_vsa`.
pub const MIN_VSA: Flavour = Flavour {
    table: "min_vsa.csv",
    samples: "min_vsa_samples.csv",
    outputs: &["min_vsa.csv", "min_vsa_samples.csv"],
    vsa: true,
};

/// Kind `threshold`.
pub const THRESHOLD: Flavour = Flavour {
    table: "threshold.csv",
    samples: "threshold_samples.csv",
    outputs: &["threshold.csv", "threshold_samples.csv"],
    vsa: false,
};

/// The variable kind `min_vsa` searches unless its spec names one.
pub const VSA_STIFFNESS: &str = "/vsa/spring_rate_n_per_m";

/// Resolved settings of a threshold search.
#[derive(Debug, Clone)]
pub struct Settings {
    /// `min_vsa` or `threshold`.
    pub flavour: Flavour,
    /// Name of the searched variable.
    pub variable: String,
    /// Its index among the study's variables.
    pub index: usize,
    /// Least or greatest.
    pub find: Find,
    /// Its range.
    pub min: f64,
    /// Its range.
    pub max: f64,
    /// The metric that must meet the target.
    pub metric: String,
    /// At least or at most.
    pub meets: Meets,
    /// The target.
    pub target: f64,
    /// Presample points.
    pub presample: usize,
    /// Relative tolerance on the answer.
    pub tolerance: f64,
    /// Iteration cap of each Brent solve.
    pub max_iterations: u64,
    /// The second metric reported at each answer.
    pub report_at_answer: String,
    /// Names of the grid variables.
    pub grid_variables: Vec<String>,
    /// (variable index, values) of the grid axes.
    axes: Vec<(usize, Vec<f64>)>,
}

impl Settings {
    /// Check the `search` settings of a threshold study against its variables and stored
    /// metrics (after `check_with`).
    pub fn of(study: &Study, spec: &ThresholdSearchSpec, flavour: Flavour) -> Result<Settings> {
        let vars = study.variables();
        let index = match &spec.variable {
            Some(name) => vars.iter().position(|v| &v.name == name).ok_or_else(|| {
                spec_error(
                    study,
                    "/search/variable",
                    format!("expected the name of a variable, found '{name}'"),
                )
            })?,
            None if flavour.vsa => vars
                .iter()
                .position(|v| v.path == VSA_STIFFNESS)
                .ok_or_else(|| {
                    spec_error(
                        study,
                        "/search/variable",
                        "expected a variable name, or a variable with path \
                         /vsa/spring_rate_n_per_m to search by default, found neither",
                    )
                })?,
            None => {
                return Err(spec_error(
                    study,
                    "/search/variable",
                    "expected the name of the variable to search, found none",
                ));
            }
        };
        let (min, max) = match vars[index].domain {
            Domain::Range { min, max } if min < max => (min, max),
            _ => {
                return Err(spec_error(
                    study,
                    &format!("/variables/{index}"),
                    "the searched variable needs \"min\" < \"max\"",
                ));
            }
        };
        let mut problems = Vec::new();
        if flavour.vsa && spec.find == Find::Greatest {
            problems.push(spec_error(
                study,
                "/search/find",
                "kind \"min_vsa\" finds the least value; for the greatest use kind \
                 \"threshold\"",
            ));
        }
        if !study.metrics().contains(&spec.metric) {
            problems.push(spec_error(
                study,
                "/search/metric",
                format!(
                    "expected a stored metric ({}), found '{}'",
                    study.metrics().join(", "),
                    spec.metric
                ),
            ));
        }
        if spec.report_at_answer != DEFAULT_REPORT_AT_ANSWER
            && !study.metrics().contains(&spec.report_at_answer)
        {
            problems.push(spec_error(
                study,
                "/search/report_at_answer",
                format!(
                    "expected a stored metric ({}), found '{}'",
                    study.metrics().join(", "),
                    spec.report_at_answer
                ),
            ));
        }
        if !spec.target.is_finite() {
            problems.push(spec_error(
                study,
                "/search/target",
                "expected a finite number",
            ));
        }
        if !(2..=1000).contains(&spec.presample) {
            problems.push(spec_error(
                study,
                "/search/presample",
                format!("expected 2 to 1000 points, found {}", spec.presample),
            ));
        }
        if !(spec.tolerance > 1e-12 && spec.tolerance <= 0.1) {
            problems.push(spec_error(
                study,
                "/search/tolerance",
                format!(
                    "expected a relative tolerance in (1e-12, 0.1], found {}",
                    spec.tolerance
                ),
            ));
        }
        if !(1..=1000).contains(&spec.max_iterations) {
            problems.push(spec_error(
                study,
                "/search/max_iterations",
                format!("expected 1 to 1000, found {}", spec.max_iterations),
            ));
        }
        let mut axes = Vec::new();
        for (i, v) in vars.iter().enumerate().filter(|(i, _)| *i != index) {
            match &v.domain {
                Domain::List(values) => axes.push((i, values.clone())),
                Domain::Range { .. } => problems.push(spec_error(
                    study,
                    &format!("/variables/{i}"),
                    "a grid variable of a threshold search lists its \"values\"; found a range",
                )),
            }
        }
        let points = axes.iter().map(|(_, l)| l.len() as u64).product::<u64>();
        if points > 100_000 {
            problems.push(spec_error(
                study,
                "/variables",
                format!("expected at most 100000 grid points, found {points}"),
            ));
        }
        if !problems.is_empty() {
            return Err(Error::from_list(
                problems.iter().flat_map(Error::input_errors).collect(),
            ));
        }
        Ok(Settings {
            flavour,
            variable: vars[index].name.clone(),
            index,
            find: if flavour.vsa { Find::Least } else { spec.find },
            min,
            max,
            metric: spec.metric.clone(),
            meets: spec.meets,
            target: spec.target,
            presample: spec.presample,
            tolerance: spec.tolerance,
            max_iterations: spec.max_iterations,
            report_at_answer: spec.report_at_answer.clone(),
            grid_variables: axes.iter().map(|(i, _)| vars[*i].name.clone()).collect(),
            axes,
        })
    }

    /// Number of grid points.
    pub fn grid_points(&self) -> u64 {
        self.axes.iter().map(|(_, l)| l.len() as u64).product()
    }

    /// The grid variables' values at grid point `g` (last axis fastest).
    pub fn grid_values(&self, g: u64) -> Vec<f64> {
        let mut rest = g;
        let mut out = vec![0.0; self.axes.len()];
        for (k, (_, values)) in self.axes.iter().enumerate().rev() {
            let n = values.len() as u64;
            out[k] = values[(rest % n) as usize];
            rest /= n;
        }
        out
    }

    /// The study's variable values at grid point `g` with the searched variable at `x`.
    fn case_values(&self, grid: &[f64], x: f64, n_vars: usize) -> Vec<f64> {
        let mut values = vec![0.0; n_vars];
        values[self.index] = x;
        for ((i, _), &v) in self.axes.iter().zip(grid) {
            values[*i] = v;
        }
        values
    }

    /// The `report.json` section of a search with these settings that found `rows`.
    pub fn section(&self, rows: Vec<ThresholdRow>) -> ThresholdSection {
        ThresholdSection {
            variable: self.variable.clone(),
            find: self.find,
            min: self.min,
            max: self.max,
            metric: self.metric.clone(),
            meets: self.meets,
            target: self.target,
            presample: self.presample,
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            grid_variables: self.grid_variables.clone(),
            report_at_answer: self.report_at_answer.clone(),
            rows,
        }
    }
}

impl StudyKind for Settings {
    fn describe(&self, _study: &Study) -> String {
        format!(
            ": {} '{}' in [{}, {}] with {} {} {} at {} grid points ({} presample simulations \
             each, then Brent)",
            self.find.word(),
            self.variable,
            self.min,
            self.max,
            self.metric,
            self.meets.symbol(),
            self.target,
            self.grid_points(),
            self.presample
        )
    }

    /// The presample plus a typical refinement: about 12 Brent evaluations per grid point
    /// for a single crossing at the default tolerance.
    fn planned(&self, _study: &Study) -> Planned {
        Planned::Simulations {
            count: self.grid_points() * (self.presample as u64 + 12),
            exact: false,
        }
    }

    fn run(
        &self,
        session: &Session<'_>,
        objective: &dyn Objective,
        options: &RunOptions,
        _cases: &CaseWriter<'_>,
    ) -> Result<Finished> {
        run(self, session, objective, options)
    }

    fn outputs(&self) -> &'static [&'static str] {
        self.flavour.outputs
    }
}

/// What limited a design that missed the target (see [`ThresholdRow::limited_by`]).
fn limit_of(record: &Record, meets: Meets) -> String {
    if !record.status.is_ok() {
        return record.status.to_string();
    }
    const WHEELS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];
    let first = WHEELS
        .iter()
        .filter_map(|w| {
            let t = record
                .metrics
                .get(&format!("lift_time_{w}_s"))
                .copied()
                .flatten()?;
            Some((t, *w))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match (first, record.metrics.get("lift_time_s").copied().flatten()) {
        (Some((_, wheel)), _) => format!("lift {wheel}"),
        (None, Some(_)) => "lift".to_string(),
        (None, None) => match meets {
            Meets::AtLeast => "below target".to_string(),
            Meets::AtMost => "above target".to_string(),
        },
    }
}

/// The evaluations of one grid point: a cache by x, stored records taken on resume.
struct Point<'a> {
    study: &'a Study,
    objective: &'a dyn Objective,
    settings: &'a Settings,
    g: u64,
    grid: Vec<f64>,
    stored: &'a BTreeMap<u64, Record>,
    sink: &'a (dyn Fn(&Record) -> Result<()> + Sync),
    log: Vec<Record>,
    by_x: BTreeMap<u64, usize>,
    error: Option<Error>,
}

impl Point<'_> {
    /// f(x) = metric − target (target − metric for `at_most`), or −1 for a non-ok case (see
    /// the module docs): the target is met where f ≥ 0.
    fn f(&mut self, x: f64) -> f64 {
        let n = match self.by_x.get(&x.to_bits()) {
            Some(&n) => n,
            None => match self.evaluate(x) {
                Ok(n) => n,
                Err(e) => {
                    self.error.get_or_insert(e);
                    return -1.0;
                }
            },
        };
        match (
            metric_of(&self.log[n], &self.settings.metric),
            self.settings.meets,
        ) {
            (Some(m), Meets::AtLeast) => m - self.settings.target,
            (Some(m), Meets::AtMost) => self.settings.target - m,
            (None, _) => -1.0,
        }
    }

    fn evaluate(&mut self, x: f64) -> Result<usize> {
        let n = self.log.len();
        let case = Case {
            index: self.g * STRIDE + n as u64,
            name: None,
            values: self
                .settings
                .case_values(&self.grid, x, self.study.variables().len()),
        };
        if n as u64 >= STRIDE {
            return Err(Error::Internal(format!(
                "min_vsa: more than {STRIDE} evaluations at grid point {}",
                self.g
            )));
        }
        let record = match self.stored.get(&case.index) {
            Some(r) if r.key == self.study.case_key(&case) => r.clone(),
            Some(r) => {
                return Err(Error::Refused(format!(
                    "evaluations.jsonl: case {} (key {}) was not written by this spec; use \
                     --force",
                    r.case, r.key
                )));
            }
            None => {
                let r = evaluate_point(self.study, self.objective, case)?;
                (self.sink)(&r)?;
                // What a resumed run reads back.
                serde_json::from_str(&serde_json::to_string(&r).expect("serialisable"))
                    .expect("round trip")
            }
        };
        self.log.push(record);
        self.by_x.insert(x.to_bits(), n);
        Ok(n)
    }

    /// Refine a crossing between `below` (not met) and `met`; returns the met end of the
    /// final bracket.
    fn refine(&mut self, mut below: f64, mut met: f64) -> f64 {
        let tol = self.settings.tolerance;
        for _ in 0..ROUNDS {
            if (met - below).abs() <= tol * met.abs() || self.f(met) == 0.0 {
                break;
            }
            let scale = below.abs().min(met.abs()).max(0.5 * met.abs());
            let settings = RootSettings {
                tol: 0.5 * tol * scale,
                max_iters: self.settings.max_iterations,
            };
            let cell = RefCell::new(&mut *self);
            // A failure (no convergence within the cap) still leaves evaluations that
            // tighten the bracket; the bracket is read from them below.
            let _ = find_root(
                |x| cell.borrow_mut().f(x),
                below.min(met),
                below.max(met),
                &settings,
            );
            let (b, m) = self.tightest(below, met);
            if (b, m) == (below, met) {
                break;
            }
            (below, met) = (b, m);
        }
        met
    }

    /// The tightest bracket of evaluated points inside [below, met] (either order).
    fn tightest(&mut self, below: f64, met: f64) -> (f64, f64) {
        let t = |x: f64| (x - below) / (met - below);
        // The x values as requested (not as read back from JSON), so they key `by_x`.
        let inside: Vec<f64> = self
            .by_x
            .keys()
            .map(|&bits| f64::from_bits(bits))
            .filter(|&x| (0.0..=1.0).contains(&t(x)))
            .collect();
        let points: Vec<(f64, bool)> = inside.into_iter().map(|x| (x, self.f(x) >= 0.0)).collect();
        let b = points
            .iter()
            .filter(|p| !p.1)
            .map(|p| p.0)
            .fold(below, |a, x| if t(x) > t(a) { x } else { a });
        let m = points
            .iter()
            .filter(|p| p.1 && t(p.0) > t(b))
            .map(|p| p.0)
            .fold(met, |a, x| if t(x) < t(a) { x } else { a });
        (b, m)
    }

    fn search(&mut self) -> Result<ThresholdRow> {
        let s = self.settings;
        let n = s.presample;
        let mut xs: Vec<f64> = (0..n)
            .map(|i| {
                if i + 1 == n {
                    s.max
                } else {
                    s.min + (s.max - s.min) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        // The presample in the search direction: a `greatest` search is a `least` search
        // with the range walked downwards.
        if s.find == Find::Greatest {
            xs.reverse();
        }
        let met: Vec<bool> = xs.iter().map(|&x| self.f(x) >= 0.0).collect();
        let mut crossings = Vec::new();
        let mut onward = Vec::new();
        for i in 0..n - 1 {
            if met[i] != met[i + 1] {
                let (missed, hit) = if met[i + 1] {
                    (xs[i], xs[i + 1])
                } else {
                    (xs[i + 1], xs[i])
                };
                let x = self.refine(missed, hit);
                crossings.push(x);
                if met[i + 1] {
                    onward.push(x);
                }
            }
        }
        crossings.sort_by(f64::total_cmp);
        let met_at_start = match s.find {
            Find::Least => ThresholdStatus::MetAtMin,
            Find::Greatest => ThresholdStatus::MetAtMax,
        };
        let (status, answer) = match (crossings.len(), met[0]) {
            (0, true) => (met_at_start, Some(xs[0])),
            (0, false) => (ThresholdStatus::NoneInRange, None),
            (1, false) => (ThresholdStatus::Found, Some(onward[0])),
            (_, true) => (ThresholdStatus::NotMonotone, Some(xs[0])),
            (_, false) => (ThresholdStatus::NotMonotone, onward.first().copied()),
        };
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let at = answer.map(|x| &self.log[self.by_x[&x.to_bits()]]);
        // The nearest evaluated design on the not-met side of the answer.
        let beyond = |x: f64, a: f64| match s.find {
            Find::Least => x < a,
            Find::Greatest => x > a,
        };
        let limited_by = match answer {
            Some(a) if a != xs[0] => self
                .log
                .iter()
                .filter(|r| beyond(r.values[&s.variable], a))
                .min_by(|p, q| {
                    (p.values[&s.variable] - a)
                        .abs()
                        .total_cmp(&(q.values[&s.variable] - a).abs())
                })
                .map(|r| limit_of(r, s.meets))
                .unwrap_or_default(),
            _ => String::new(),
        };
        Ok(ThresholdRow {
            grid_point: self.g,
            grid: s
                .grid_variables
                .iter()
                .cloned()
                .zip(self.grid.iter().copied())
                .collect(),
            answer,
            status,
            crossings,
            metric_at_answer: at.and_then(|r| metric_of(r, &s.metric)),
            at_answer: BTreeMap::from([(
                s.report_at_answer.clone(),
                at.and_then(|r| r.metrics.get(&s.report_at_answer).copied().flatten()),
            )]),
            simulations: self.log.len() as u64,
            grid_equivalent: answer
                .filter(|&a| a != 0.0)
                .map(|a| ((s.max - s.min) / (s.tolerance * a.abs())).ceil() as u64 + 1),
            limited_by,
        })
    }
}

/// The metric of an ok record (None for non-ok or missing).
fn metric_of(r: &Record, metric: &str) -> Option<f64> {
    if !r.status.is_ok() {
        return None;
    }
    r.metrics.get(metric).copied().flatten()
}

/// Search every grid point in parallel; `stored` holds records of an interrupted run.
pub fn search_all(
    study: &Study,
    objective: &dyn Objective,
    settings: &Settings,
    options: &RunOptions,
    stored: &BTreeMap<u64, Record>,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<(Vec<ThresholdRow>, Vec<Record>)> {
    let grid: Vec<u64> = (0..settings.grid_points()).collect();
    let progress = &options.progress;
    progress.start(grid.len() as u64, "grid points");
    let results: Vec<(ThresholdRow, Vec<Record>)> = pool(options.threads)?.install(|| {
        grid.par_iter()
            .map(|&g| {
                let mut point = Point {
                    study,
                    objective,
                    settings,
                    g,
                    grid: settings.grid_values(g),
                    stored,
                    sink,
                    log: Vec::new(),
                    by_x: BTreeMap::new(),
                    error: None,
                };
                let row = point.search()?;
                progress.done(row.answer.is_some());
                Ok((row, point.log))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    progress.finish();
    let mut rows = Vec::new();
    let mut records = Vec::new();
    for (row, log) in results {
        rows.push(row);
        records.extend(log);
    }
    Ok((rows, records))
}

fn number(x: Option<f64>) -> String {
    x.map_or(String::new(), crate::format::number)
}

/// `min_vsa.csv` text.
pub fn rows_csv(settings: &Settings, rows: &[ThresholdRow]) -> String {
    let mut header = settings.grid_variables.clone();
    for h in [
        "answer",
        "status",
        "crossings",
        "metric_at_answer",
        &settings.report_at_answer,
        "simulations",
        "grid_equivalent",
        "limited_by",
    ] {
        header.push(h.into());
    }
    let mut out = csv_line(&header);
    for r in rows {
        let mut line: Vec<String> = settings
            .grid_variables
            .iter()
            .map(|n| crate::format::number(r.grid[n]))
            .collect();
        line.push(number(r.answer));
        line.push(r.status.name().into());
        line.push(
            r.crossings
                .iter()
                .map(|&x| crate::format::number(x))
                .collect::<Vec<_>>()
                .join(";"),
        );
        line.push(number(r.metric_at_answer));
        line.push(number(
            r.at_answer
                .get(&settings.report_at_answer)
                .copied()
                .flatten(),
        ));
        line.push(r.simulations.to_string());
        line.push(r.grid_equivalent.map_or(String::new(), |n| n.to_string()));
        line.push(r.limited_by.clone());
        out.push_str(&csv_line(&line));
    }
    out
}

/// `min_vsa_samples.csv` text for records sorted by case.
pub fn samples_csv(settings: &Settings, records: &[Record]) -> String {
    let mut out = csv_line(&["grid_point", "x", "metric", "status"].map(String::from));
    for r in records {
        out.push_str(&csv_line(&[
            (r.case / STRIDE).to_string(),
            crate::format::number(r.values[&settings.variable]),
            number(r.metrics.get(&settings.metric).copied().flatten()),
            r.status.to_string(),
        ]));
    }
    out
}

/// Run a threshold study in `session` (see the module docs); writes its two tables and
/// returns the records with its report section.
fn run(
    settings: &Settings,
    session: &Session<'_>,
    objective: &dyn Objective,
    options: &RunOptions,
) -> Result<Finished> {
    let study = session.study();
    let stored = session.stored_records()?;
    let appender = Appender::open(&session.records_path())?;
    let (rows, mut records) = search_all(study, objective, settings, options, &stored, &|r| {
        appender.append(r)
    })?;
    drop(appender);
    records.sort_by_key(|r| r.case);
    let resumed = records
        .iter()
        .filter(|r| stored.contains_key(&r.case))
        .count() as u64;
    let layout = session.layout();
    let flavour = settings.flavour;
    fsio::write_text(&layout.file(flavour.table), &rows_csv(settings, &rows))?;
    fsio::write_text(
        &layout.file(flavour.samples),
        &samples_csv(settings, &records),
    )?;
    let section = Some(settings.section(rows));
    let sections = if flavour.vsa {
        KindSections {
            min_vsa: section,
            ..KindSections::default()
        }
    } else {
        KindSections {
            threshold: section,
            ..KindSections::default()
        }
    };
    Ok(Finished {
        evaluated: records.len() as u64 - resumed,
        resumed,
        records: Records::Held(records),
        sections,
    })
}
