//! Spec → resolved [`Study`]: every check that can be made without evaluating a case,
//! collecting all problems (file, JSON pointer, what was expected and what was found).

//!
//! - `sections`: the header, the base document, the variables, the constraints;
//! - `kind`: the kind's sections (named cases, sampling plan, search settings);
//! - `structure`: a spec serde cannot read, section by section;
//! - `metrics`: the metric names against the objective.

mod kind;
mod metrics;
mod sections;
mod structure;

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::dlc::DoubleLaneChange;
use super::objective::{AnalyticTest, Objective};
use super::sampling::{Domain, Plan};
use super::spec::{ConstraintSpec, ObjectiveSpec, ObjectiveTermSpec, SearchSpec, StudySpec};
use crate::error::{Error, InputError, Result};
use crate::json::{from_value, read_value, set_number, set_pointer};
use kind::resolve_kind;
use metrics::{metric_problems, objective_metric_names};
use sections::{
    Problems, base_document, check_constraints_and_reference, check_header, resolve_variables,
};
use structure::structure_problems;

pub use sections::{MAX_ANALYTIC_DELAY_MS, name_problem};

/// More cases than this need `--allow-large`.
pub const LARGE_STUDY: u64 = 10_000_000;

/// One resolved design variable.
#[derive(Debug, Clone)]
pub struct Variable {
    /// Column name.
    pub name: String,
    /// JSON pointer into the base document.
    pub path: String,
    /// Range or list.
    pub domain: Domain,
    /// Unit for the CSV header (may be empty).
    pub unit: String,
}

/// One named case of a `simulate` study.
#[derive(Debug, Clone)]
pub struct NamedCase {
    /// Case name (a folder name).
    pub name: String,
    /// Pointer → new value.
    pub set: Vec<(String, Value)>,
}

/// The study's kind with what validation resolved of it: the cases of a `simulate` study or
/// a sweep, the typed settings of a search (whose cases are made as it runs). What each kind
/// does with it is `study::kinds`'.
#[derive(Debug, Clone)]
pub enum Kind {
    /// Named cases.
    Simulate(Vec<NamedCase>),
    /// Sampled variable values.
    Sweep(Plan),
    /// A search, with its settings.
    Search(SearchSpec),
}

impl Kind {
    /// Whether the cases are made as the study runs (a search), not planned.
    pub fn is_search(&self) -> bool {
        matches!(self, Kind::Search(_))
    }

    /// The named cases of a `simulate` study (none for other kinds).
    pub fn named_cases(&self) -> &[NamedCase] {
        match self {
            Kind::Simulate(cases) => cases,
            Kind::Sweep(_) | Kind::Search(_) => &[],
        }
    }

    /// Why the cases cannot be split into shards, if they cannot.
    pub fn unshardable(&self) -> Option<&'static str> {
        match self {
            Kind::Simulate(_) => Some("kind \"simulate\" runs its named cases in one process"),
            Kind::Sweep(_) => None,
            Kind::Search(_) => Some("a search (min_vsa, pareto) runs in one process"),
        }
    }
}

/// One case: its index, its name (simulate) and its variable values (sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the study, from 0.
    pub index: u64,
    /// Name of a named case.
    pub name: Option<String>,
    /// Variable values in variable order.
    pub values: Vec<f64>,
}

/// A validated study: the spec, its base document and its cases. Immutable; shared by
/// reference across threads.
#[derive(Debug, Clone)]
pub struct Study {
    spec: StudySpec,
    spec_value: Value,
    file: String,
    spec_dir: PathBuf,
    vehicle_path: Option<PathBuf>,
    base: Value,
    objective: ObjectiveSpec,
    variables: Vec<Variable>,
    kind: Kind,
    metrics: Vec<String>,
    key_seed: u64,
}

impl Study {
    /// Read and resolve a spec file (without the objective's checks: see [`prepare`]).
    pub fn load(spec_path: &Path) -> Result<Study> {
        let value = read_value(spec_path)?;
        Study::from_value(
            value,
            &spec_path.display().to_string(),
            &spec_dir(spec_path),
        )
    }

    /// Resolve a parsed spec; `file` names it in messages, `dir` resolves a vehicle path.
    /// Every section is checked and every problem reported at once; a check whose input
    /// already failed (a pointer into a vehicle file that could not be read) is skipped.
    ///
    /// A spec that serde cannot read (an unknown key, a wrong type) is checked section by
    /// section instead, so that every such problem is listed, with the pointer checks that
    /// still apply (`structure_problems`).
    pub fn from_value(value: Value, file: &str, dir: &Path) -> Result<Study> {
        let spec: StudySpec = match from_value(&value, file) {
            Ok(spec) => spec,
            Err(first) => {
                return Err(Error::from_list(structure_problems(
                    &value, file, dir, first,
                )));
            }
        };
        let mut p = Problems {
            file,
            list: Vec::new(),
        };
        check_header(&spec, &mut p);
        let (base, vehicle_path) = base_document(&spec.vehicle, dir, &mut p);
        let variables = resolve_variables(&spec, base.as_ref(), &mut p);
        check_constraints_and_reference(&spec, &mut p);
        let kind = resolve_kind(&spec, base.as_ref(), &variables, &mut p);
        if !p.list.is_empty() {
            return Err(Error::from_list(p.list));
        }
        let base = base.expect("no errors means a base document");
        let kind = kind.expect("no errors means a resolved kind");
        let mut key = Fnv1a::new();
        key.write(serde_json::to_string(&value).expect("JSON").as_bytes());
        key.write(&[0]);
        key.write(serde_json::to_string(&base).expect("JSON").as_bytes());
        Ok(Study {
            objective: spec.objective.clone().unwrap_or(ObjectiveSpec::VehicleDlc),
            metrics: spec.metrics.clone(),
            spec,
            spec_value: value,
            file: file.to_string(),
            spec_dir: dir.to_path_buf(),
            vehicle_path,
            base,
            variables,
            kind,
            key_seed: key.finish(),
        })
    }

    /// The typed spec.
    pub fn spec(&self) -> &StudySpec {
        &self.spec
    }
    /// The spec exactly as read (embedded in reports).
    pub fn spec_value(&self) -> &Value {
        &self.spec_value
    }
    /// The spec file as shown in messages.
    pub fn file(&self) -> &str {
        &self.file
    }
    /// The folder of the spec file.
    pub fn spec_dir(&self) -> &Path {
        &self.spec_dir
    }
    /// The vehicle file, when `vehicle` is a path (resolve its own relative paths from it).
    pub fn vehicle_path(&self) -> Option<&Path> {
        self.vehicle_path.as_deref()
    }
    /// The folder that relative paths in the base document (the tire file) start from: the
    /// vehicle file's, or the spec's for an inline vehicle.
    pub fn vehicle_dir(&self) -> &Path {
        self.vehicle_path()
            .and_then(Path::parent)
            .unwrap_or_else(|| self.spec_dir())
    }
    /// The file name to use in messages about the base document.
    pub fn vehicle_file(&self) -> String {
        match &self.vehicle_path {
            Some(p) => p.display().to_string(),
            None => format!("{} (inline vehicle)", self.file),
        }
    }
    /// The base (unpatched) document.
    pub fn base_document(&self) -> &Value {
        &self.base
    }
    /// The objective choice.
    pub fn objective(&self) -> &ObjectiveSpec {
        &self.objective
    }
    /// The study name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }
    /// The design variables.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }
    /// The kind and what validation resolved of it.
    pub fn kind(&self) -> &Kind {
        &self.kind
    }
    /// Metrics stored per case (after [`prepare`]: the objective's names when the spec lists
    /// none).
    pub fn metrics(&self) -> &[String] {
        &self.metrics
    }
    /// The spec's objectives.
    pub fn objective_terms(&self) -> &[ObjectiveTermSpec] {
        &self.spec.objectives
    }
    /// The spec's constraints.
    pub fn constraints(&self) -> &[ConstraintSpec] {
        &self.spec.constraints
    }
    /// The sampling seed, if any.
    pub fn seed(&self) -> Option<u64> {
        match &self.kind {
            Kind::Sweep(plan) => plan.seed(),
            _ => None,
        }
    }

    /// Number of cases (0 for the searches, whose cases are made as they run).
    pub fn case_count(&self) -> u64 {
        match &self.kind {
            Kind::Sweep(plan) => plan.len(),
            Kind::Simulate(cases) => cases.len() as u64,
            Kind::Search(_) => 0,
        }
    }

    /// Case `index` (< case_count).
    pub fn case(&self, index: u64) -> Case {
        match &self.kind {
            Kind::Sweep(plan) => Case {
                index,
                name: None,
                values: plan.values(index),
            },
            Kind::Simulate(cases) => Case {
                index,
                name: Some(cases[index as usize].name.clone()),
                values: Vec::new(),
            },
            Kind::Search(_) => Case {
                index,
                name: None,
                values: Vec::new(),
            },
        }
    }

    /// The base document patched with a case.
    pub fn document(&self, case: &Case) -> std::result::Result<Value, String> {
        let mut doc = self.base.clone();
        self.patch(&mut doc, case)?;
        Ok(doc)
    }

    /// Patch `doc` (a copy of the base document) with a case.
    pub fn patch(&self, doc: &mut Value, case: &Case) -> std::result::Result<(), String> {
        for (v, &x) in self.variables.iter().zip(&case.values) {
            set_number(doc, &v.path, x)?;
        }
        if let (Kind::Simulate(cases), Some(_)) = (&self.kind, &case.name) {
            for (pointer, value) in &cases[case.index as usize].set {
                set_pointer(doc, pointer, value.clone())?;
            }
        }
        Ok(())
    }

    /// The content key of a case: FNV-1a (64 bit, hex) of the canonical spec, the canonical
    /// base document, the case index and its variable values (bit patterns).
    pub fn case_key(&self, case: &Case) -> String {
        let mut h = Fnv1a(self.key_seed);
        h.write(&case.index.to_le_bytes());
        for x in &case.values {
            h.write(&x.to_bits().to_le_bytes());
        }
        if let Some(name) = &case.name {
            h.write(name.as_bytes());
        }
        format!("{:016x}", h.finish())
    }

    /// A key of the whole study (spec + base document), to tell runs of different studies
    /// apart.
    pub fn study_key(&self) -> String {
        format!("{:016x}", self.key_seed)
    }

    /// Refuse more than [`LARGE_STUDY`] planned cases unless allowed (a search checks its
    /// planned simulations itself, `study::kinds`).
    pub fn check_size(&self, allow_large: bool) -> Result<()> {
        let n = self.case_count();
        if n > LARGE_STUDY && !allow_large {
            return Err(Error::input(
                &self.file,
                "/sampling",
                format!("expected at most {LARGE_STUDY} cases without --allow-large, found {n}"),
            ));
        }
        Ok(())
    }

    /// Check the metric names against the objective, fill in the default metric list and
    /// let the objective check the base document and the patched corner documents.
    pub fn check_with(&mut self, objective: &dyn Objective) -> Result<()> {
        let base = &self.base;
        let errors = metric_problems(
            &self.file,
            &self.spec_value,
            &objective.metric_names(),
            &|metric| objective.unavailable(base, metric),
        );
        if !errors.is_empty() {
            return Err(Error::from_list(errors));
        }
        if self.metrics.is_empty() {
            self.metrics = objective
                .default_metrics(&self.base)
                .iter()
                .map(|s| s.to_string())
                .collect();
        }
        let vehicle_file = self.vehicle_file();
        let mut problems: Vec<InputError> = Vec::new();
        for doc in self.probe_documents() {
            for e in objective.check(&doc?, &vehicle_file) {
                if !problems.contains(&e) {
                    problems.push(e);
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(Error::from_list(problems))
        }
    }

    /// Documents checked before a run: the base document, then for sampled studies the
    /// all-lower-bound and all-upper-bound corners, for simulate studies every case.
    fn probe_documents(&self) -> Vec<Result<Value>> {
        let mut docs = vec![Ok(self.base.clone())];
        let wrap =
            |r: std::result::Result<Value, String>| r.map_err(|m| Error::input(&self.file, "", m));
        match &self.kind {
            Kind::Simulate(_) => {
                for i in 0..self.case_count() {
                    docs.push(wrap(self.document(&self.case(i))));
                }
            }
            Kind::Sweep(_) | Kind::Search(_) => {
                for pick in [0usize, 1] {
                    let values = self
                        .variables
                        .iter()
                        .map(|v| {
                            let (lo, hi) = v.domain.bounds();
                            if pick == 0 { lo } else { hi }
                        })
                        .collect();
                    let case = Case {
                        index: 0,
                        name: None,
                        values,
                    };
                    docs.push(wrap(self.document(&case)));
                }
            }
        }
        docs
    }
}

/// Everything `validate` checks: spec, vehicle, variables, sampling, size, metrics and the
/// objective's own checks of the patched documents. Returns the study and its objective.
///
/// The spec's metric names are checked in the same pass as the rest of the spec: a spec
/// with an unknown key, a bad pointer and a misspelt metric lists all three.
pub fn prepare(spec_path: &Path, allow_large: bool) -> Result<(Study, Box<dyn Objective>)> {
    let value = read_value(spec_path)?;
    let file = spec_path.display().to_string();
    let mut study = match Study::from_value(value.clone(), &file, &spec_dir(spec_path)) {
        Ok(study) => study,
        Err(e) => {
            let mut list = e.input_errors();
            if list.is_empty() {
                return Err(e);
            }
            for problem in
                metric_problems(&file, &value, &objective_metric_names(&value), &|_| None)
            {
                if !list.contains(&problem) {
                    list.push(problem);
                }
            }
            return Err(Error::from_list(list));
        }
    };
    study.check_size(allow_large)?;
    let objective = objective_for(&study)?;
    study.check_with(objective.as_ref())?;
    Ok((study, objective))
}

/// The folder a spec's relative paths start from.
fn spec_dir(spec_path: &Path) -> PathBuf {
    spec_path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// FNV-1a, 64 bit (Fowler, Noll, Vo): a stable hash that no dependency upgrade can change.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fnv1a(u64);

impl Fnv1a {
    pub(crate) fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
    pub(crate) fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub(crate) fn finish(self) -> u64 {
        self.0
    }
}

/// The objective a study asks for.
///
/// `vehicle_dlc` (the default) is the double-lane-change simulation; its relative paths (the
/// tire file) start at the vehicle file's folder, or at the spec's for an inline vehicle.
/// `analytic_test` is the built-in closed-form test function.
pub fn objective_for(study: &Study) -> Result<Box<dyn Objective>> {
    match study.objective() {
        ObjectiveSpec::VehicleDlc => Ok(Box::new(DoubleLaneChange::new(study.vehicle_dir()))),
        ObjectiveSpec::AnalyticTest(settings) => Ok(Box::new(AnalyticTest::new(
            study
                .variables()
                .iter()
                .map(|v| (v.path.clone(), v.domain.bounds()))
                .collect(),
            settings.delay_ms,
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // Published FNV-1a 64 test vectors (Noll's reference page).
        let hash = |s: &str| {
            let mut h = Fnv1a::new();
            h.write(s.as_bytes());
            h.finish()
        };
        assert_eq!(hash(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(hash("foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn names_are_folder_safe() {
        assert!(name_problem("spring_vsa-1").is_none());
        for bad in ["", "../x", "a/b", "a b", "é"] {
            assert!(name_problem(bad).is_some(), "{bad}");
        }
    }
}
