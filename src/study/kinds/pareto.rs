//! Kind `pareto`: NSGA-II over the study's continuous variables.
//!
//! `"search": {"method": "nsga2", "population": 64, "generations": 40, "seed": 1}` plus any
//! other [`Nsga2Settings`] field (`spec::Nsga2SearchSpec`, read by `validate`) (`crossover_probability`, `crossover_eta`,
//! `mutation_probability`, `mutation_eta`). The genes are the variables with `min < max`;
//! a variable with `min == max` or a one-entry `values` list is a fixed setting. The spec
//! needs two or more `objectives` (and may have `constraints`, see `study::front`).
//!
//! Generation `g` (from 0) is one batch of `population` cases with indices
//! `g·population + i`, evaluated in parallel through the runner and appended to
//! `evaluations.jsonl`; the batch is then told to the optimiser (through the same
//! [`candidate`](crate::study::front::candidate()) mapping as `pareto.csv`) and the optimiser state is
//! written atomically to `nsga2_state.json`. `--resume` reloads that state, reuses the stored
//! records of the generation in flight and continues, so the final outputs equal those of an
//! uninterrupted run (which also continues from the state as read back, so that a
//! float that does not survive a JSON round trip cannot make the two differ). A run is a
//! pure function of the spec and the seed, whatever the thread count.
//!
//! Outputs besides those of a sweep (`evaluations.csv`, `pareto.csv` over all evaluated
//! cases, `report.json`): `generations.csv` (`generation,evaluations,hypervolume,
//! front_size`: the front of all cases evaluated up to and including each generation and
//! its hypervolume with the final reference point), also in `report.json` as
//! `"generations"` (`sections::GenerationRow`), next to `"nsga2"` (the settings in use).

use std::collections::BTreeMap;
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::{Planned, StudyKind, spec_error};
use crate::error::{Error, Result};
use crate::fsio;
use crate::nsga2::{Nsga2, Nsga2Settings};
use crate::pareto::Candidate;
use crate::study::front::{candidate, front_of, hypervolume, reference_point};
use crate::study::objective::Objective;
use crate::study::output::Records;
use crate::study::runner::{CaseWriter, RunOptions, run_points};
use crate::study::sampling::Domain;
use crate::study::sections::{GenerationRow, KindSections};
use crate::study::session::{Finished, Session};
use crate::study::spec::{Nsga2SearchSpec, SearchMethod};
use crate::study::store::{Appender, Record, read_records};
use crate::study::table::csv_line;
use crate::study::validate::{Case, LARGE_STUDY, Study};

/// NSGA-II convergence, one row per generation.
pub const GENERATIONS_CSV: &str = "generations.csv";
/// NSGA-II state after the last finished generation (resume).
pub const NSGA2_STATE: &str = "nsga2_state.json";
/// The files of a `pareto` run besides those of every run.
pub const OUTPUTS: &[&str] = &[GENERATIONS_CSV, NSGA2_STATE];

/// The stored optimiser state (`nsga2_state.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct State {
    study_key: String,
    nsga2: Nsga2,
}

/// How the variables map to genes: for each variable, its gene index or its fixed value.
#[derive(Debug, Clone)]
pub struct Genes {
    slots: Vec<std::result::Result<usize, f64>>,
    bounds: Vec<(f64, f64)>,
}

impl Genes {
    /// The genes of a study: variables with `min < max`; others must be fixed.
    pub fn of(study: &Study) -> Result<Genes> {
        let mut slots = Vec::new();
        let mut bounds = Vec::new();
        let mut errors = Vec::new();
        for (i, v) in study.variables().iter().enumerate() {
            match &v.domain {
                Domain::Range { min, max } if min < max => {
                    slots.push(Ok(bounds.len()));
                    bounds.push((*min, *max));
                }
                Domain::Range { min, .. } => slots.push(Err(*min)),
                Domain::List(values) if values.len() == 1 => slots.push(Err(values[0])),
                Domain::List(values) => errors.push(spec_error(
                    study,
                    &format!("/variables/{i}"),
                    format!(
                        "kind \"pareto\" searches ranges; expected \"min\" < \"max\" or one \
                         fixed value, found a list of {} values",
                        values.len()
                    ),
                )),
            }
        }
        if bounds.is_empty() && errors.is_empty() {
            errors.push(spec_error(
                study,
                "/variables",
                "expected at least one variable with min < max for kind \"pareto\", found none",
            ));
        }
        if !errors.is_empty() {
            return Err(Error::from_list(
                errors.iter().flat_map(Error::input_errors).collect(),
            ));
        }
        Ok(Genes { slots, bounds })
    }

    /// All variable values (variable order) of a gene vector.
    pub fn values(&self, x: &[f64]) -> Vec<f64> {
        self.slots
            .iter()
            .map(|s| match s {
                Ok(k) => x[*k],
                Err(fixed) => *fixed,
            })
            .collect()
    }
}

/// Kind `pareto`: the genes of the study and the NSGA-II settings, checked together.
#[derive(Debug, Clone)]
pub struct Pareto {
    /// How the variables map to genes.
    pub genes: Genes,
    /// The settings in use.
    pub settings: Nsga2Settings,
}

impl Pareto {
    /// Check the NSGA-II settings of the spec against the study's objectives and variables;
    /// `method` must be `"nsga2"`, a setting left out takes its `Nsga2Settings` default, and
    /// more than `validate::LARGE_STUDY` planned simulations (population × generations, in
    /// checked arithmetic) need `allow_large`.
    pub fn of(study: &Study, spec: &Nsga2SearchSpec, allow_large: bool) -> Result<Pareto> {
        if let (Some(population), Some(generations)) = (spec.population, spec.generations) {
            let planned = (population as u64).checked_mul(generations as u64);
            if planned.is_none_or(|p| p > LARGE_STUDY && !allow_large) {
                let found = planned.map_or("more than 2⁶⁴".to_string(), |p| p.to_string());
                return Err(spec_error(
                    study,
                    "/search",
                    format!(
                        "expected population × generations of at most {LARGE_STUDY} \
                         simulations without --allow-large, found {found}"
                    ),
                ));
            }
        }
        let Some(SearchMethod::Nsga2) = spec.method else {
            return Err(spec_error(
                study,
                "/search/method",
                "expected \"nsga2\", found nothing",
            ));
        };
        if study.objective_terms().len() < 2 {
            return Err(spec_error(
                study,
                "/objectives",
                format!(
                    "expected at least two objectives for kind \"pareto\", found {}",
                    study.objective_terms().len()
                ),
            ));
        }
        let d = Nsga2Settings::default();
        let settings = Nsga2Settings {
            population: spec.population.unwrap_or(d.population),
            generations: spec.generations.unwrap_or(d.generations),
            seed: spec.seed.unwrap_or(d.seed),
            crossover_probability: spec
                .crossover_probability
                .unwrap_or(d.crossover_probability),
            crossover_eta: spec.crossover_eta.unwrap_or(d.crossover_eta),
            mutation_probability: spec.mutation_probability.or(d.mutation_probability),
            mutation_eta: spec.mutation_eta.unwrap_or(d.mutation_eta),
        };
        let genes = Genes::of(study)?;
        Nsga2::new(genes.bounds.clone(), settings.clone())
            .map_err(|m| spec_error(study, "/search", m))?;
        Ok(Pareto { genes, settings })
    }
}

impl StudyKind for Pareto {
    fn describe(&self, _study: &Study) -> String {
        let s = &self.settings;
        format!(
            ": NSGA-II over {} genes: {} generations of {} = {} simulations",
            self.genes.bounds.len(),
            s.generations,
            s.population,
            s.generations * s.population
        )
    }

    /// Exact: population × generations.
    fn planned(&self, _study: &Study) -> Planned {
        Planned::Simulations {
            count: self.settings.population as u64 * self.settings.generations as u64,
            exact: true,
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
        OUTPUTS
    }
}

/// A value after a JSON round trip (what a resumed run reads back).
fn round_trip<T: Serialize + serde::de::DeserializeOwned>(value: &T) -> T {
    let text = serde_json::to_string(value).expect("serialisable");
    serde_json::from_str(&text).expect("round trip")
}

/// Run a pareto study in `session` (see the module docs); writes `generations.csv` and the
/// NSGA-II state after each generation, and returns the records with the `nsga2` and
/// `generations` report sections.
fn run(
    pareto: &Pareto,
    session: &Session<'_>,
    objective: &dyn Objective,
    options: &RunOptions,
) -> Result<Finished> {
    let study = session.study();
    let (genes, nsga2_settings) = (&pareto.genes, &pareto.settings);
    let records_path = session.records_path();
    let layout = session.layout();
    let state_path = layout.file(NSGA2_STATE);
    let mut opt = match session.resume() && state_path.exists() {
        true => {
            let value = crate::json::read_value(&state_path)?;
            let state: State = crate::json::from_value(&value, &state_path.display().to_string())?;
            if state.study_key != study.study_key() || state.nsga2.settings() != nsga2_settings {
                return Err(Error::Refused(format!(
                    "{}: holds the state of another spec; use --force",
                    state_path.display()
                )));
            }
            state.nsga2
        }
        false => Nsga2::new(genes.bounds.clone(), nsga2_settings.clone())
            .map_err(|m| spec_error(study, "/search", m))?,
    };
    let mut stored = session.stored_records()?;
    let appender = Appender::open(&records_path)?;
    let population = nsga2_settings.population as u64;
    let generations = nsga2_settings.generations as u64;
    let mut evaluated = 0u64;
    options
        .progress
        .start(population * generations - stored.len() as u64, "sims");
    while !opt.finished() {
        let g = opt.generation() as u64;
        options
            .progress
            .stage(format!("sims, gen {}/{generations}", g + 1));
        let cases: Vec<Case> = opt
            .ask()
            .iter()
            .enumerate()
            .map(|(i, x)| Case {
                index: g * population + i as u64,
                name: None,
                values: genes.values(x),
            })
            .collect();
        let mut batch: BTreeMap<u64, Record> = BTreeMap::new();
        for case in &cases {
            if let Some(r) = stored.remove(&case.index) {
                if r.key != study.case_key(case) {
                    return Err(Error::Refused(format!(
                        "{}: case {} (key {}) was not written by this spec and state; use \
                         --force",
                        records_path.display(),
                        r.case,
                        r.key
                    )));
                }
                batch.insert(r.case, r);
            }
        }
        let pending: Vec<Case> = cases
            .iter()
            .filter(|c| !batch.contains_key(&c.index))
            .cloned()
            .collect();
        evaluated += pending.len() as u64;
        let fresh = Mutex::new(Vec::new());
        run_points(study, objective, &pending, options, &|r| {
            appender.append(r)?;
            fresh
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(r.clone());
            Ok(())
        })?;
        for r in fresh.into_inner().unwrap_or_else(|p| p.into_inner()) {
            batch.insert(r.case, round_trip(&r));
        }
        let told: Vec<Candidate> = batch.values().map(|r| candidate(study, r)).collect();
        opt.tell(told);
        let state = State {
            study_key: study.study_key(),
            nsga2: opt,
        };
        fsio::write_json_atomic(&state_path, &state, "nsga2")?;
        opt = round_trip(&state).nsga2;
    }
    drop(appender);
    options.progress.finish();

    let mut records: Vec<Record> = read_records(&records_path)?.0;
    records.sort_by_key(|r| r.case);
    records.dedup_by_key(|r| r.case);
    let expected = population * generations;
    if records.len() as u64 != expected {
        return Err(Error::Store(format!(
            "{}: expected {expected} records after the run, found {}",
            records_path.display(),
            records.len()
        )));
    }
    let log = generation_log(study, &records, population as usize);
    let mut csv =
        csv_line(&["generation", "evaluations", "hypervolume", "front_size"].map(String::from));
    for row in &log {
        csv.push_str(&csv_line(&[
            row.generation.to_string(),
            row.evaluations.to_string(),
            row.hypervolume.map_or(String::new(), |h| h.to_string()),
            row.front_size.to_string(),
        ]));
    }
    fsio::write_text(&layout.file(GENERATIONS_CSV), &csv)?;
    let sections = KindSections {
        nsga2: Some(nsga2_settings.clone()),
        generations: Some(log),
        ..KindSections::default()
    };
    Ok(Finished {
        records: Records::Held(records),
        sections,
        evaluated,
        resumed: expected - evaluated,
    })
}

/// The hypervolume log of the records (sorted by case, `population` per generation).
pub fn generation_log(study: &Study, records: &[Record], population: usize) -> Vec<GenerationRow> {
    let candidates: Vec<Candidate> = records.iter().map(|r| candidate(study, r)).collect();
    let reference = reference_point(study, &candidates);
    (0..records.len().div_ceil(population))
        .map(|g| {
            let upto = ((g + 1) * population).min(records.len());
            let front = front_of(&candidates[..upto]);
            let members: Vec<&Candidate> = front.iter().map(|&i| &candidates[i]).collect();
            GenerationRow {
                generation: g as u64,
                evaluations: upto as u64,
                hypervolume: hypervolume(&members, &reference),
                front_size: front.len() as u64,
            }
        })
        .collect()
}
