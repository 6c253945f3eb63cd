//! Spec → resolved [`Study`]: every check that can be made without evaluating a case,
//! collecting all problems (file, JSON pointer, what was expected and what was found).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::objective::{Objective, objective_for};
use super::sampling::{Domain, Levels, Plan, SOBOL_MAX_DIMENSIONS, grid_count};
use super::spec::{
    CaseSpec, ConstraintSpec, KindSpec, Nsga2SearchSpec, ObjectiveSpec, ObjectiveTermSpec,
    SamplingSpec, SearchMethod, StudySpec, ThresholdSearchSpec, VariableSpec,
};
use crate::error::{Error, InputError, Result};
use crate::json::{
    escape_pointer, from_value, kind_of, nearest, read_value, set_number, set_pointer,
    struct_fields,
};
use crate::nsga2::Nsga2Settings;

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
/// a sweep, the typed search settings of a search (whose cases are made as it runs). What each
/// kind does with it is `study::kinds`'.
#[derive(Debug, Clone)]
pub enum Kind {
    /// Named cases.
    Simulate(Vec<NamedCase>),
    /// Sampled variable values.
    Sweep(Plan),
    /// The least VSA stiffness search.
    MinVsa(ThresholdSearchSpec),
    /// A threshold search.
    Threshold(ThresholdSearchSpec),
    /// An NSGA-II search, with every setting the spec leaves out at its default.
    Pareto(Nsga2Settings),
}

impl Kind {
    /// Whether the cases are made as the study runs (a search), not planned.
    pub fn is_search(&self) -> bool {
        matches!(self, Kind::MinVsa(_) | Kind::Threshold(_) | Kind::Pareto(_))
    }

    /// The named cases of a `simulate` study (none for other kinds).
    pub fn named_cases(&self) -> &[NamedCase] {
        match self {
            Kind::Simulate(cases) => cases,
            _ => &[],
        }
    }

    /// Why the cases cannot be split into shards, if they cannot.
    pub fn unshardable(&self) -> Option<&'static str> {
        match self {
            Kind::Simulate(_) => Some("kind \"simulate\" runs its named cases in one process"),
            Kind::Sweep(_) => None,
            Kind::MinVsa(_) | Kind::Threshold(_) | Kind::Pareto(_) => {
                Some("a search (min_vsa, pareto) runs in one process")
            }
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
            Kind::MinVsa(_) | Kind::Threshold(_) | Kind::Pareto(_) => 0,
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
            Kind::MinVsa(_) | Kind::Threshold(_) | Kind::Pareto(_) => Case {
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

    /// Refuse more than [`LARGE_STUDY`] cases (or, for an NSGA-II search, planned
    /// simulations: population × generations, in checked arithmetic) unless allowed.
    pub fn check_size(&self, allow_large: bool) -> Result<()> {
        let n = self.case_count();
        if n > LARGE_STUDY && !allow_large {
            return Err(Error::input(
                &self.file,
                "/sampling",
                format!("expected at most {LARGE_STUDY} cases without --allow-large, found {n}"),
            ));
        }
        if let Kind::Pareto(settings) = &self.kind {
            let planned = (settings.population as u64).checked_mul(settings.generations as u64);
            let too_many = planned.is_none_or(|p| p > LARGE_STUDY && !allow_large);
            if too_many {
                let found = planned.map_or("more than 2⁶⁴".to_string(), |p| p.to_string());
                return Err(Error::input(
                    &self.file,
                    "/search",
                    format!(
                        "expected population × generations of at most {LARGE_STUDY} \
                         simulations without --allow-large, found {found}"
                    ),
                ));
            }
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
            Kind::Sweep(_) | Kind::MinVsa(_) | Kind::Threshold(_) | Kind::Pareto(_) => {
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

/// The metric names of the objective a raw spec asks for (the double lane change when its
/// `objective` is absent or unreadable), without resolving the study.
fn objective_metric_names(spec: &Value) -> Vec<&'static str> {
    let objective = spec
        .get("objective")
        .and_then(|o| from_value::<ObjectiveSpec>(o, "").ok())
        .unwrap_or(ObjectiveSpec::VehicleDlc);
    match objective {
        ObjectiveSpec::VehicleDlc => super::dlc::DoubleLaneChange::new(".").metric_names(),
        ObjectiveSpec::AnalyticTest(_) => {
            super::objective::AnalyticTest::new(Vec::new(), 0).metric_names()
        }
    }
}

/// Every metric name of a (raw) spec that is not one of `known` (with the nearest name as
/// a hint) or that the base document's runs do not compute (`unavailable` says why), and
/// every repeat in `metrics`.
fn metric_problems(
    file: &str,
    spec: &Value,
    known: &[&str],
    unavailable: &dyn Fn(&str) -> Option<&'static str>,
) -> Vec<InputError> {
    let list = |key: &str| {
        spec.get(key)
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default()
    };
    let metrics = list("metrics");
    let mut uses: Vec<(String, &str)> = Vec::new();
    for (i, m) in metrics.iter().enumerate() {
        if let Some(m) = m.as_str() {
            uses.push((format!("/metrics/{i}"), m));
        }
    }
    let (objectives, constraints) = (list("objectives"), list("constraints"));
    for (key, entries) in [("objectives", &objectives), ("constraints", &constraints)] {
        for (i, entry) in entries.iter().enumerate() {
            if let Some(m) = entry.get("metric").and_then(Value::as_str) {
                uses.push((format!("/{key}/{i}/metric"), m));
            }
        }
    }
    let mut errors = Vec::new();
    for (location, metric) in uses {
        if let Some(why) = unavailable(metric) {
            errors.push(InputError::new(
                file,
                location,
                format!("metric '{metric}' is not computed for this vehicle: {why}"),
            ));
        } else if !known.contains(&metric) {
            let hint = match nearest(metric, known) {
                Some(name) => format!("did you mean '{name}'?"),
                None => format!("the objective's metrics are {}", known.join(", ")),
            };
            errors.push(InputError::new(
                file,
                location,
                format!("expected a metric of the objective, found '{metric}'; {hint}"),
            ));
        }
    }
    let mut seen = BTreeSet::new();
    for (i, m) in metrics.iter().enumerate() {
        if let Some(m) = m.as_str()
            && !seen.insert(m)
        {
            errors.push(InputError::new(
                file,
                format!("/metrics/{i}"),
                format!("expected each metric once, found '{m}' again"),
            ));
        }
    }
    errors
}

/// The problems of a spec that serde cannot read, section by section: every unknown key of
/// the top level and of each list entry (with the nearest expected name), the first problem
/// serde finds in each other section or entry, and the variables' pointers into the base
/// document. `first` (serde's own first error) is kept when nothing else names its place.
fn structure_problems(value: &Value, file: &str, dir: &Path, first: InputError) -> Vec<InputError> {
    let mut p = Problems {
        file,
        list: Vec::new(),
    };
    let Value::Object(map) = value else {
        return vec![first];
    };
    unknown_keys(map, "", struct_fields::<StudySpec>(), &mut p);
    for (key, section) in map {
        let at = format!("/{}", escape_pointer(key));
        match key.as_str() {
            "schema_version" => alone::<u32>(section, &at, &mut p),
            "name" => alone::<String>(section, &at, &mut p),
            "objective" => alone::<Option<ObjectiveSpec>>(section, &at, &mut p),
            "kind" => alone::<KindSpec>(section, &at, &mut p),
            "variables" => each::<VariableSpec>(section, &at, &mut p),
            "sampling" => alone::<Option<SamplingSpec>>(section, &at, &mut p),
            "metrics" => alone::<Vec<String>>(section, &at, &mut p),
            "objectives" => each::<ObjectiveTermSpec>(section, &at, &mut p),
            "reference" => alone::<Option<Vec<f64>>>(section, &at, &mut p),
            "constraints" => each::<ConstraintSpec>(section, &at, &mut p),
            "cases" => each::<CaseSpec>(section, &at, &mut p),
            "search" => alone::<Option<serde_json::Map<String, Value>>>(section, &at, &mut p),
            _ => {}
        }
    }
    let (base, _) = match map.get("vehicle") {
        Some(vehicle) => base_document(vehicle, dir, &mut p),
        None => (None, None),
    };
    if let (Some(base), Some(Value::Array(variables))) = (&base, map.get("variables")) {
        for (i, v) in variables.iter().enumerate() {
            if let Some(path) = v.get("path").and_then(Value::as_str)
                && let Some(message) = number_pointer_problem(base, path)
            {
                p.at((format!("/variables/{i}/path"), message));
            }
        }
    }
    if !p.list.iter().any(|e| e.location == first.location) {
        p.list.insert(0, first);
    }
    p.list
}

/// Each unknown key of `object` (at `at`), with the nearest of `fields` as a hint.
fn unknown_keys(
    object: &serde_json::Map<String, Value>,
    at: &str,
    fields: &[&str],
    p: &mut Problems<'_>,
) {
    for key in object.keys().filter(|k| !fields.contains(&k.as_str())) {
        let hint = match nearest(key, fields) {
            Some(near) => format!("did you mean `{near}`?"),
            None => format!("expected one of `{}`", fields.join("`, `")),
        };
        p.at((
            format!("{at}/{}", escape_pointer(key)),
            format!("unknown field `{key}`; {hint}"),
        ));
    }
}

/// serde's first problem with one section, at its place in the spec.
fn alone<T: serde::de::DeserializeOwned>(section: &Value, at: &str, p: &mut Problems<'_>) {
    if let Err(e) = from_value::<T>(section, p.file) {
        let inner = if e.location == "/" { "" } else { &e.location };
        p.at((format!("{at}{inner}"), e.message));
    }
}

/// A list section entry by entry: each entry's unknown keys, then serde's first other problem.
fn each<T: serde::de::DeserializeOwned>(section: &Value, at: &str, p: &mut Problems<'_>) {
    let Value::Array(entries) = section else {
        return alone::<Vec<T>>(section, at, p);
    };
    for (i, entry) in entries.iter().enumerate() {
        let at = format!("{at}/{i}");
        match entry {
            Value::Object(object) => {
                let fields = struct_fields::<T>();
                unknown_keys(object, &at, fields, p);
                let known: serde_json::Map<String, Value> = object
                    .iter()
                    .filter(|(k, _)| fields.contains(&k.as_str()))
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect();
                alone::<T>(&Value::Object(known), &at, p);
            }
            other => alone::<T>(other, &at, p),
        }
    }
}

fn resolve_plan(
    sampling: &SamplingSpec,
    variables: &[Variable],
    error: &mut dyn FnMut(String, String),
) -> Option<Plan> {
    match sampling {
        SamplingSpec::Grid { counts } => {
            let mut ok = true;
            for name in counts.keys() {
                match variables.iter().find(|v| &v.name == name) {
                    None => {
                        error(
                            format!("/sampling/counts/{}", escape_pointer(name)),
                            format!("expected the name of a variable, found '{name}'"),
                        );
                        ok = false;
                    }
                    Some(v) if matches!(v.domain, Domain::List(_)) => {
                        error(
                            format!("/sampling/counts/{}", escape_pointer(name)),
                            format!(
                                "variable '{name}' lists its values; expected no count, found one"
                            ),
                        );
                        ok = false;
                    }
                    _ => {}
                }
            }
            let mut levels = Vec::new();
            for v in variables {
                match &v.domain {
                    Domain::List(values) => levels.push(Levels::List(values.clone())),
                    Domain::Range { min, max } => match counts.get(&v.name) {
                        Some(0) => {
                            error(
                                format!("/sampling/counts/{}", escape_pointer(&v.name)),
                                "expected a count ≥ 1, found 0".into(),
                            );
                            ok = false;
                        }
                        Some(&count) => levels.push(Levels::Range {
                            min: *min,
                            max: *max,
                            count,
                        }),
                        None => {
                            error(
                                "/sampling/counts".into(),
                                format!("expected a count for variable '{}', found none", v.name),
                            );
                            ok = false;
                        }
                    },
                }
            }
            if ok && grid_count(&levels).is_none() {
                error(
                    "/sampling/counts".into(),
                    "expected a grid of fewer than 2^64 cases".into(),
                );
                ok = false;
            }
            ok.then(|| Plan::grid(levels))
        }
        SamplingSpec::Values => {
            let mut lists = Vec::new();
            for (i, v) in variables.iter().enumerate() {
                match &v.domain {
                    Domain::List(values) => lists.push(values.clone()),
                    Domain::Range { .. } => error(
                        format!("/variables/{i}"),
                        "sampling \"values\" needs a \"values\" list for every variable".into(),
                    ),
                }
            }
            if lists.len() != variables.len() {
                return None;
            }
            let n = lists[0].len();
            for (i, l) in lists.iter().enumerate() {
                if l.len() != n {
                    error(
                        format!("/variables/{i}/values"),
                        format!(
                            "expected {n} values (as many as variable '{}'), found {}",
                            variables[0].name,
                            l.len()
                        ),
                    );
                    return None;
                }
            }
            Some(Plan::Values(lists))
        }
        SamplingSpec::Lhs { samples, seed } => {
            samples_ok(*samples, error).then(|| Plan::lhs(domains(variables), *samples, *seed))
        }
        SamplingSpec::Sobol { samples, seed } => {
            let mut ok = samples_ok(*samples, error);
            if variables.len() > SOBOL_MAX_DIMENSIONS {
                error(
                    "/variables".into(),
                    format!(
                        "sobol sampling supports at most {SOBOL_MAX_DIMENSIONS} variables, \
                         found {}",
                        variables.len()
                    ),
                );
                ok = false;
            }
            ok.then(|| Plan::sobol(domains(variables), *samples, *seed))
        }
    }
}

fn samples_ok(samples: u64, error: &mut dyn FnMut(String, String)) -> bool {
    if samples == 0 || samples >= u32::MAX as u64 {
        error(
            "/sampling/samples".into(),
            format!("expected 1 to {} samples, found {samples}", u32::MAX - 1),
        );
        return false;
    }
    true
}

fn domains(variables: &[Variable]) -> Vec<Domain> {
    variables.iter().map(|v| v.domain.clone()).collect()
}

/// Why `name` cannot name a study, case or variable (None when it can).
pub fn name_problem(name: &str) -> Option<String> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    (!ok).then(|| {
        format!(
            "expected 1 to 64 letters, digits, '-' or '_' (it names a folder or a column), \
             found '{name}'"
        )
    })
}

/// Why `pointer` does not address a number of `doc` (None when it does).
fn number_pointer_problem(doc: &Value, pointer: &str) -> Option<String> {
    if !pointer.starts_with('/') {
        return Some(format!(
            "expected a JSON pointer starting with '/', found '{pointer}'"
        ));
    }
    match doc.pointer(pointer) {
        Some(Value::Number(_)) => None,
        Some(other) => Some(format!(
            "expected a pointer to a number of the vehicle document, found '{pointer}' \
             addressing a {}",
            kind_of(other)
        )),
        None => Some(format!(
            "expected a pointer to a number of the vehicle document, found '{pointer}', \
             which addresses no entry"
        )),
    }
}

/// The problems found in one spec file.
struct Problems<'a> {
    file: &'a str,
    list: Vec<InputError>,
}

impl Problems<'_> {
    /// A problem at `location` of the spec.
    fn at(&mut self, (location, message): (String, String)) {
        self.list
            .push(InputError::new(self.file, location, message));
    }
    fn push(&mut self, error: InputError) {
        self.list.push(error);
    }
    fn extend(&mut self, errors: Vec<InputError>) {
        self.list.extend(errors);
    }
}

fn check_header(spec: &StudySpec, p: &mut Problems<'_>) {
    if spec.schema_version != 1 {
        p.at((
            "/schema_version".into(),
            format!("expected 1, found {}", spec.schema_version),
        ));
    }
    if let Some(message) = name_problem(&spec.name) {
        p.at(("/name".into(), message));
    }
    if let Some(ObjectiveSpec::AnalyticTest(settings)) = &spec.objective
        && settings.delay_ms > MAX_ANALYTIC_DELAY_MS
    {
        p.at((
            "/objective/analytic_test/delay_ms".into(),
            format!(
                "expected at most {MAX_ANALYTIC_DELAY_MS} ms per case, found {}",
                settings.delay_ms
            ),
        ));
    }
}

/// The longest `analytic_test` delay per case \[ms\]: it imitates an expensive objective, and
/// a larger one would only make a run hang.
pub const MAX_ANALYTIC_DELAY_MS: u64 = 60_000;

/// The base document (inline, or read from the vehicle path) and its path.
fn base_document(
    vehicle: &Value,
    dir: &Path,
    p: &mut Problems<'_>,
) -> (Option<Value>, Option<PathBuf>) {
    let mut vehicle_path = None;
    let base = match vehicle {
        Value::String(relative) => {
            let path = dir.join(relative);
            vehicle_path = Some(path.clone());
            match read_value(&path) {
                Ok(doc @ Value::Object(_)) => Some(doc),
                Ok(other) => {
                    p.push(InputError::new(
                        path.display().to_string(),
                        "/",
                        format!("expected a JSON object, found a {}", kind_of(&other)),
                    ));
                    None
                }
                Err(Error::Io { source, .. }) => {
                    p.at((
                        "/vehicle".into(),
                        format!(
                            "expected a readable vehicle file, found '{}' ({source})",
                            path.display()
                        ),
                    ));
                    None
                }
                Err(e) => {
                    p.extend(e.input_errors());
                    None
                }
            }
        }
        doc @ Value::Object(_) => Some(doc.clone()),
        other => {
            p.at((
                "/vehicle".into(),
                format!(
                    "expected a vehicle file path or an inline object, found a {}",
                    kind_of(other)
                ),
            ));
            None
        }
    };
    (base, vehicle_path)
}

/// The variables whose domain resolves; each problem is reported.
fn resolve_variables(
    spec: &StudySpec,
    base: Option<&Value>,
    p: &mut Problems<'_>,
) -> Vec<Variable> {
    let mut variables = Vec::new();
    let mut names = BTreeSet::new();
    for (i, v) in spec.variables.iter().enumerate() {
        let loc = format!("/variables/{i}");
        if let Some(message) = name_problem(&v.name) {
            p.at((format!("{loc}/name"), message));
        } else if !names.insert(v.name.clone()) {
            p.at((
                format!("{loc}/name"),
                format!("expected a unique variable name, found '{}' again", v.name),
            ));
        }
        if let Some(j) = spec.variables[..i].iter().position(|w| w.path == v.path) {
            p.at((
                format!("{loc}/path"),
                format!(
                    "expected each pointer once, found '{}' also at /variables/{j}/path",
                    v.path
                ),
            ));
        }
        if let Some(base) = base
            && let Some(message) = number_pointer_problem(base, &v.path)
        {
            p.at((format!("{loc}/path"), message));
        }
        let domain = match (v.min, v.max, &v.values) {
            (Some(min), Some(max), None) => {
                if min > max {
                    p.at((
                        format!("{loc}/max"),
                        format!("expected max ≥ min ({min}), found {max}"),
                    ));
                } else if !(max - min).is_finite() {
                    p.at((
                        format!("{loc}/max"),
                        format!(
                            "expected a range whose width max − min is a finite number, found \
                             [{min}, {max}]"
                        ),
                    ));
                }
                Some(Domain::Range { min, max })
            }
            (None, None, Some(values)) => {
                if values.is_empty() {
                    p.at((
                        format!("{loc}/values"),
                        "expected at least one value, found an empty list".into(),
                    ));
                    None
                } else {
                    Some(Domain::List(values.clone()))
                }
            }
            _ => {
                p.at((
                    loc.clone(),
                    "expected either \"min\" and \"max\" or \"values\"".into(),
                ));
                None
            }
        };
        if let Some(domain) = domain {
            variables.push(Variable {
                name: v.name.clone(),
                path: v.path.clone(),
                domain,
                unit: v
                    .unit
                    .clone()
                    .unwrap_or_else(|| crate::units::of_pointer(&v.path).to_string()),
            });
        }
    }
    variables
}

/// Constraint bounds and the hypervolume reference (metric names are checked against the
/// objective in `check_with`).
fn check_constraints_and_reference(spec: &StudySpec, p: &mut Problems<'_>) {
    for (i, c) in spec.constraints.iter().enumerate() {
        match (c.min, c.max) {
            (None, None) => p.at((
                format!("/constraints/{i}"),
                "expected \"min\" or \"max\", found neither".into(),
            )),
            (Some(min), Some(max)) if min > max => p.at((
                format!("/constraints/{i}/max"),
                format!("expected max ≥ min ({min}), found {max}"),
            )),
            _ => {}
        }
    }

    if let Some(reference) = &spec.reference
        && (reference.len() != spec.objectives.len() || reference.iter().any(|r| !r.is_finite()))
    {
        p.at((
            "/reference".into(),
            format!(
                "expected {} finite numbers (one per objective), found {:?}",
                spec.objectives.len(),
                reference
            ),
        ));
    }
}

/// The study's kind: the cases of a `simulate` study or a sweep, the `search` section of a
/// search read into its kind's type (every problem at its `/search/…` pointer).
fn resolve_kind(
    spec: &StudySpec,
    base: Option<&Value>,
    variables: &[Variable],
    p: &mut Problems<'_>,
) -> Option<Kind> {
    if spec.search.is_some()
        && !matches!(
            spec.kind,
            KindSpec::MinVsa | KindSpec::Threshold | KindSpec::Pareto
        )
    {
        p.at((
            "/search".into(),
            "\"search\" applies to kinds \"min_vsa\", \"threshold\" and \"pareto\"; \
             expected none, found one"
                .into(),
        ));
    }
    match spec.kind {
        KindSpec::Simulate => named_cases(spec, base, p).map(Kind::Simulate),
        KindSpec::Sweep => sweep_plan(spec, variables, p).map(Kind::Sweep),
        KindSpec::MinVsa => search_section(spec, p).map(Kind::MinVsa),
        KindSpec::Threshold => search_section(spec, p).map(Kind::Threshold),
        KindSpec::Pareto => search_section(spec, p)
            .and_then(|s| nsga2_settings(s, p))
            .map(Kind::Pareto),
    }
}

/// The named cases of a `simulate` study.
fn named_cases(
    spec: &StudySpec,
    base: Option<&Value>,
    p: &mut Problems<'_>,
) -> Option<Vec<NamedCase>> {
    if !spec.variables.is_empty() || spec.sampling.is_some() {
        p.at((
            "/variables".into(),
            "kind \"simulate\" evaluates \"cases\"; expected no variables or \
                     sampling, found some"
                .into(),
        ));
    }
    if spec.cases.is_empty() {
        p.at((
            "/cases".into(),
            "expected at least one named case for kind \"simulate\", found none".into(),
        ));
    }
    let mut seen = BTreeSet::new();
    let mut named = Vec::new();
    for (i, case) in spec.cases.iter().enumerate() {
        if let Some(message) = name_problem(&case.name) {
            p.at((format!("/cases/{i}/name"), message));
        } else if !seen.insert(case.name.clone()) {
            p.at((
                format!("/cases/{i}/name"),
                format!("expected a unique case name, found '{}' again", case.name),
            ));
        }
        if let Some(base) = base {
            for pointer in case.set.keys() {
                if base.pointer(pointer).is_none() || !pointer.starts_with('/') {
                    p.at((
                        format!("/cases/{i}/set/{}", escape_pointer(pointer)),
                        format!(
                            "expected a JSON pointer to an entry of the vehicle \
                                     document, found '{pointer}'"
                        ),
                    ));
                }
            }
        }
        named.push(NamedCase {
            name: case.name.clone(),
            set: case.set.clone().into_iter().collect(),
        });
    }
    Some(named)
}

/// The sampling plan of a sweep.
fn sweep_plan(spec: &StudySpec, variables: &[Variable], p: &mut Problems<'_>) -> Option<Plan> {
    if !spec.cases.is_empty() {
        p.at((
            "/cases".into(),
            "kind \"sweep\" samples \"variables\"; expected no cases, found some".into(),
        ));
    }
    if spec.variables.is_empty() {
        p.at((
            "/variables".into(),
            "expected at least one variable for kind \"sweep\", found none".into(),
        ));
    }
    match &spec.sampling {
        None => {
            p.at((
                "/sampling".into(),
                "expected a sampling plan for kind \"sweep\", found none".into(),
            ));
            None
        }
        Some(sampling) if variables.len() == spec.variables.len() => {
            resolve_plan(sampling, variables, &mut |l, m| p.at((l, m)))
        }
        Some(_) => None,
    }
}

/// The `search` object read as `T`; its problems are reported at `/search/…`.
fn search_section<T: serde::de::DeserializeOwned>(
    spec: &StudySpec,
    p: &mut Problems<'_>,
) -> Option<T> {
    let Some(search) = &spec.search else {
        p.at((
            "/search".into(),
            "expected the search settings object, found none".into(),
        ));
        return None;
    };
    match from_value(&Value::Object(search.clone()), p.file) {
        Ok(settings) => Some(settings),
        Err(e) => {
            let inner = if e.location == "/" { "" } else { &e.location };
            p.at((format!("/search{inner}"), e.message));
            None
        }
    }
}

/// The NSGA-II settings of a `pareto` search: `method` must be `"nsga2"`, every setting left
/// out takes its default (checked with the genes by `kinds::pareto`).
fn nsga2_settings(spec: Nsga2SearchSpec, p: &mut Problems<'_>) -> Option<Nsga2Settings> {
    let Some(SearchMethod::Nsga2) = spec.method else {
        p.at((
            "/search/method".into(),
            "expected \"nsga2\", found nothing".into(),
        ));
        return None;
    };
    let d = Nsga2Settings::default();
    Some(Nsga2Settings {
        population: spec.population.unwrap_or(d.population),
        generations: spec.generations.unwrap_or(d.generations),
        seed: spec.seed.unwrap_or(d.seed),
        crossover_probability: spec
            .crossover_probability
            .unwrap_or(d.crossover_probability),
        crossover_eta: spec.crossover_eta.unwrap_or(d.crossover_eta),
        mutation_probability: spec.mutation_probability.or(d.mutation_probability),
        mutation_eta: spec.mutation_eta.unwrap_or(d.mutation_eta),
    })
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
