//! Pareto outputs of a study and the search kinds `min_vsa`, `threshold` and `pareto`.
//!
//! ## From records to candidates ([`candidate`])
//! Each objective `{metric, sense}` of the spec becomes one minimised value of a
//! [`Candidate`]: a `minimize` metric as it is, a `maximize` metric negated. The violation is
//! the sum over the constraints of each bound's excess divided by the bound's scale
//! (`|bound|`, or 1 when the bound is 0): `max(0, min − x)/s + max(0, x − max)/s`, so a 5 %
//! shortfall weighs the same whatever the metric's unit. A case whose status is not `ok`, or
//! whose objective or constraint metric is missing or not finite, is
//! [`Candidate::failed`]: it never enters a front.
//!
//! ## `pareto.csv` and the `pareto` section of `report.json` ([`pareto_outputs`])
//! Written for every `sweep` and `pareto` study with two or more objectives. One row per ok
//! case: `case,<variables…>,<objective metrics…>,violation,rank,on_front`, sorted by rank,
//! then by the first objective (best first), then by case. `rank` is the constrained
//! non-domination rank among the ok cases (0 = first front; infeasible cases rank after all
//! feasible ones by violation); `on_front` is `true` for the feasible rank-0 cases.
//! **Duplicates** (the policy of `crate::pareto`): cases with identical objective vectors share
//! a rank and every copy is on the front.
//!
//! `report.json` gains `"pareto": {"objectives": [{metric, sense}], "front": [case indices
//! in pareto.csv order], "hypervolume": h, "reference": [...]}`. The hypervolume (exact, 2
//! or 3 objectives; null for more) is that of the front in the minimised space, bounded by
//! the reference point. The reference point is given in the objectives' own units and senses:
//! the spec's `"reference": [...]`, or by default for each objective the worst value over the
//! ok cases with finite objectives plus 10 % of its range over those cases (plus 10 % of
//! |worst| when the range is 0, or plus 1 when that is 0 too), so that every such case lies
//! strictly inside it.

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::objective::Objective;
use super::output::{ParetoSection, csv_line};
use super::runner::RunOptions;
use super::session::{Finished, Session};
use super::spec::{KindSpec, Sense};
use super::store::Record;
use super::validate::Study;
use crate::error::{Error, InputError, Result};
use crate::pareto::{Candidate, hypervolume_2d, hypervolume_3d, nondominated_ranks};

/// The minimised candidate of one record (see the module docs).
pub fn candidate(study: &Study, record: &Record) -> Candidate {
    let n = study.objective_terms().len();
    let value = |metric: &str| {
        record
            .metrics
            .get(metric)
            .copied()
            .flatten()
            .filter(|x| x.is_finite())
    };
    if !record.status.is_ok() {
        return Candidate::failed(n);
    }
    let mut objectives = Vec::with_capacity(n);
    for o in study.objective_terms() {
        match value(&o.metric) {
            Some(x) => objectives.push(minimised(o.sense, x)),
            None => return Candidate::failed(n),
        }
    }
    let mut violation = 0.0;
    for c in study.constraints() {
        let Some(x) = value(&c.metric) else {
            return Candidate::failed(n);
        };
        let scale = |b: f64| if b == 0.0 { 1.0 } else { b.abs() };
        if let Some(lo) = c.min {
            violation += (lo - x).max(0.0) / scale(lo);
        }
        if let Some(hi) = c.max {
            violation += (x - hi).max(0.0) / scale(hi);
        }
    }
    Candidate {
        objectives,
        violation,
    }
}

/// A value in the minimised space (negated when maximised); its own inverse.
pub fn minimised(sense: Sense, x: f64) -> f64 {
    match sense {
        Sense::Minimize => x,
        Sense::Maximize => -x,
    }
}

/// The hypervolume reference point in the minimised space: the spec's `reference` or the
/// documented default over the non-failed `candidates`.
pub fn reference_point(study: &Study, candidates: &[Candidate]) -> Vec<f64> {
    if let Some(r) = &study.spec().reference {
        return study
            .objective_terms()
            .iter()
            .zip(r)
            .map(|(o, &x)| minimised(o.sense, x))
            .collect();
    }
    let usable: Vec<&Candidate> = candidates
        .iter()
        .filter(|c| c.violation < crate::pareto::FAILED_VIOLATION)
        .collect();
    (0..study.objective_terms().len())
        .map(|k| {
            let values = usable.iter().map(|c| c.objectives[k]);
            let worst = values.clone().fold(f64::NEG_INFINITY, f64::max);
            let best = values.fold(f64::INFINITY, f64::min);
            if !worst.is_finite() {
                return 1.0;
            }
            let range = worst - best;
            let pad = if range > 0.0 {
                range
            } else if worst != 0.0 {
                worst.abs()
            } else {
                10.0
            };
            worst + 0.1 * pad
        })
        .collect()
}

/// Exact hypervolume of `points` (minimised) bounded by `reference`: 2 or 3 objectives,
/// `None` for other counts.
pub fn hypervolume(points: &[&Candidate], reference: &[f64]) -> Option<f64> {
    match reference.len() {
        2 => Some(hypervolume_2d(
            &points
                .iter()
                .map(|c| [c.objectives[0], c.objectives[1]])
                .collect::<Vec<_>>(),
            [reference[0], reference[1]],
        )),
        3 => Some(hypervolume_3d(
            &points
                .iter()
                .map(|c| [c.objectives[0], c.objectives[1], c.objectives[2]])
                .collect::<Vec<_>>(),
            [reference[0], reference[1], reference[2]],
        )),
        _ => None,
    }
}

/// The feasible rank-0 members among `candidates`.
pub fn front_of(candidates: &[Candidate]) -> Vec<usize> {
    let ranks = nondominated_ranks(candidates);
    (0..candidates.len())
        .filter(|&i| ranks[i] == 0 && candidates[i].is_feasible())
        .collect()
}

/// `pareto.csv` text and the `report.json` `pareto` section for records sorted by case, or
/// `None` when the study has fewer than two objectives.
pub fn pareto_outputs(study: &Study, records: &[Record]) -> Option<(String, ParetoSection)> {
    let terms = study.objective_terms();
    if terms.len() < 2 {
        return None;
    }
    let ok: Vec<&Record> = records.iter().filter(|r| r.status.is_ok()).collect();
    let candidates: Vec<Candidate> = ok.iter().map(|r| candidate(study, r)).collect();
    let ranks = nondominated_ranks(&candidates);
    let failed = |c: &Candidate| c.violation >= crate::pareto::FAILED_VIOLATION;
    let mut order: Vec<usize> = (0..ok.len()).collect();
    order.sort_by(|&a, &b| {
        ranks[a]
            .cmp(&ranks[b])
            .then(candidates[a].objectives[0].total_cmp(&candidates[b].objectives[0]))
            .then(ok[a].case.cmp(&ok[b].case))
    });
    let on_front = |i: usize| ranks[i] == 0 && candidates[i].is_feasible();

    let mut header = vec!["case".to_string()];
    header.extend(study.variables().iter().map(|v| v.name.clone()));
    header.extend(terms.iter().map(|o| o.metric.clone()));
    header.extend(["violation", "rank", "on_front"].map(String::from));
    let mut csv = csv_line(&header);
    for &i in &order {
        let r = ok[i];
        let mut row = vec![r.case.to_string()];
        for v in study.variables() {
            row.push(r.values.get(&v.name).map_or(String::new(), f64::to_string));
        }
        for o in terms {
            let x = r.metrics.get(&o.metric).copied().flatten();
            row.push(x.map_or(String::new(), |x| x.to_string()));
        }
        let c = &candidates[i];
        row.push(if failed(c) {
            String::new()
        } else {
            c.violation.to_string()
        });
        row.push(ranks[i].to_string());
        row.push(on_front(i).to_string());
        csv.push_str(&csv_line(&row));
    }

    let reference = reference_point(study, &candidates);
    let front: Vec<usize> = order.iter().copied().filter(|&i| on_front(i)).collect();
    let members: Vec<&Candidate> = front.iter().map(|&i| &candidates[i]).collect();
    let section = ParetoSection {
        objectives: terms.to_vec(),
        front: front.iter().map(|&i| ok[i].case).collect(),
        hypervolume: hypervolume(&members, &reference),
        reference: terms
            .iter()
            .zip(&reference)
            .map(|(o, &x)| minimised(o.sense, x))
            .collect(),
    };
    Some((csv, section))
}

/// The spec's `search` object deserialised into `T`; problems are reported at `/search/...`.
pub(crate) fn search_settings<T: DeserializeOwned>(study: &Study, skip: &[&str]) -> Result<T> {
    let mut map = study.spec().search.clone().unwrap_or_default();
    for key in skip {
        map.remove(*key);
    }
    crate::json::from_value(&Value::Object(map), study.file()).map_err(|e| {
        Error::Input(InputError::new(
            &e.file,
            format!("/search{}", e.location),
            e.message,
        ))
    })
}

/// An input error at `location` of the study's spec.
pub(crate) fn spec_error(study: &Study, location: &str, message: impl Into<String>) -> Error {
    Error::input(study.file(), location, message.into())
}

/// Check a search study's settings; returns a line describing its size for `validate`.
pub fn describe(study: &Study, objective: &dyn Objective) -> Result<String> {
    match study.spec().kind {
        KindSpec::MinVsa | KindSpec::Threshold => super::threshold::describe(study, objective),
        KindSpec::Pareto => super::pareto_kind::describe(study),
        other => Err(Error::Usage(format!("{other:?} is not a search kind"))),
    }
}

/// The simulations a search plans: exact for NSGA-II (population × generations); for a
/// threshold search, its presample plus a typical refinement (about 12 Brent evaluations per
/// grid point for a single crossing at the default tolerance), so `exact` is false.
pub fn planned_simulations(study: &Study) -> Result<(u64, bool)> {
    match study.spec().kind {
        KindSpec::MinVsa | KindSpec::Threshold => {
            let s = super::threshold::Settings::of(study)?;
            Ok((s.grid_points() * (s.presample as u64 + 12), false))
        }
        KindSpec::Pareto => {
            let (_, s) = super::pareto_kind::settings(study)?;
            Ok((s.population as u64 * s.generations as u64, true))
        }
        other => Err(Error::Usage(format!("{other:?} is not a search kind"))),
    }
}

/// `run` of a search kind in an opened session: its records, for [`Session::finish`].
pub fn run(
    session: &Session<'_>,
    objective: &dyn Objective,
    options: &RunOptions,
) -> Result<Finished> {
    match session.study().spec().kind {
        KindSpec::MinVsa | KindSpec::Threshold => {
            super::threshold::run(session, objective, options)
        }
        KindSpec::Pareto => super::pareto_kind::run(session, objective, options),
        other => Err(Error::Usage(format!("{other:?} is not a search kind"))),
    }
}
