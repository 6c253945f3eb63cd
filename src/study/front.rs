//! The Pareto outputs of a study (a sweep or a `pareto` search with two or more objectives):
//! the candidates of its records, fronts, hypervolumes and `pareto.csv`.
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
//! ## `pareto.csv` and the `pareto` section of `report.json` ([`ParetoInput`])
//! Written for every `sweep` and `pareto` study with two or more objectives. One row per ok
//! case: `case,<variable> [unit]…,<objective metric> [unit]…,violation,rank,on_front` (the
//! column names and order of `evaluations.csv`, numbers as `crate::format` writes them), sorted by rank,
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

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::objective::Objective;
use super::spec::{ObjectiveTermSpec, Sense};
use super::store::Record;
use super::table::{csv_line, metric_headers, variable_headers};
use super::validate::Study;
use crate::format::number;
use crate::pareto::{Candidate, hypervolume_2d, hypervolume_3d, nondominated_ranks};

/// The Pareto front of a study with two or more objectives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParetoSection {
    /// The objectives, in spec order.
    pub objectives: Vec<ObjectiveTermSpec>,
    /// Front members (case indices) in `pareto.csv` order.
    pub front: Vec<u64>,
    /// Exact hypervolume (2 or 3 objectives).
    pub hypervolume: Option<f64>,
    /// Reference point, in the objectives' own units and senses.
    pub reference: Vec<f64>,
}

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

/// What `pareto.csv` and the `pareto` section of `report.json` are made of, gathered from
/// the records one at a time in case order: the case and candidate of each ok record (the
/// objective cells of an ok record that is a failed candidate are kept apart, as they are
/// not its candidate's).
pub struct ParetoInput<'a> {
    study: &'a Study,
    cases: Vec<u64>,
    candidates: Vec<Candidate>,
    cells: BTreeMap<usize, Vec<Option<f64>>>,
}

impl<'a> ParetoInput<'a> {
    /// The input of a study with two or more objectives, `None` otherwise.
    pub fn new(study: &'a Study) -> Option<Self> {
        (study.objective_terms().len() >= 2).then(|| Self {
            study,
            cases: Vec::new(),
            candidates: Vec::new(),
            cells: BTreeMap::new(),
        })
    }

    /// Take one record (in case order).
    pub fn add(&mut self, r: &Record) {
        if !r.status.is_ok() {
            return;
        }
        let c = candidate(self.study, r);
        if c.violation >= crate::pareto::FAILED_VIOLATION {
            let cells = self
                .study
                .objective_terms()
                .iter()
                .map(|o| r.metrics.get(&o.metric).copied().flatten())
                .collect();
            self.cells.insert(self.cases.len(), cells);
        }
        self.cases.push(r.case);
        self.candidates.push(c);
    }

    /// The objective cells of ok record `i`.
    fn cells(&self, i: usize) -> Vec<Option<f64>> {
        match self.cells.get(&i) {
            Some(cells) => cells.clone(),
            None => self
                .study
                .objective_terms()
                .iter()
                .zip(&self.candidates[i].objectives)
                .map(|(o, &x)| Some(minimised(o.sense, x)))
                .collect(),
        }
    }

    /// Write `pareto.csv` to `out` (the variable values of a case from `values_of`) and
    /// return the `report.json` section.
    pub fn write(
        self,
        objective: &dyn Objective,
        values_of: &dyn Fn(u64) -> Vec<Option<f64>>,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<ParetoSection> {
        let (study, candidates) = (self.study, &self.candidates);
        let terms = study.objective_terms();
        let ranks = nondominated_ranks(candidates);
        let failed = |c: &Candidate| c.violation >= crate::pareto::FAILED_VIOLATION;
        let mut order: Vec<u32> = (0..candidates.len() as u32).collect();
        order.sort_by(|&a, &b| {
            let (a, b) = (a as usize, b as usize);
            ranks[a]
                .cmp(&ranks[b])
                .then(candidates[a].objectives[0].total_cmp(&candidates[b].objectives[0]))
                .then(self.cases[a].cmp(&self.cases[b]))
        });
        let on_front = |i: usize| ranks[i] == 0 && candidates[i].is_feasible();

        let mut header = vec!["case".to_string()];
        header.extend(variable_headers(study, true));
        let metrics: Vec<String> = terms.iter().map(|o| o.metric.clone()).collect();
        header.extend(metric_headers(&metrics, objective, true));
        header.extend(["violation", "rank", "on_front"].map(String::from));
        out.write_all(csv_line(&header).as_bytes())?;
        let cell = |x: Option<f64>| x.map_or(String::new(), number);
        for &i in &order {
            let i = i as usize;
            let mut row = vec![self.cases[i].to_string()];
            row.extend(values_of(self.cases[i]).into_iter().map(cell));
            row.extend(self.cells(i).into_iter().map(cell));
            let c = &candidates[i];
            row.push(if failed(c) {
                String::new()
            } else {
                number(c.violation)
            });
            row.push(ranks[i].to_string());
            row.push(on_front(i).to_string());
            out.write_all(csv_line(&row).as_bytes())?;
        }

        let reference = reference_point(study, candidates);
        let front: Vec<usize> = order
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| on_front(i))
            .collect();
        let members: Vec<&Candidate> = front.iter().map(|&i| &candidates[i]).collect();
        Ok(ParetoSection {
            objectives: terms.to_vec(),
            front: front.iter().map(|&i| self.cases[i]).collect(),
            hypervolume: hypervolume(&members, &reference),
            reference: terms
                .iter()
                .zip(&reference)
                .map(|(o, &x)| minimised(o.sense, x))
                .collect(),
        })
    }
}
