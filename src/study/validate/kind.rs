//! The kind's sections of a spec: the named cases of a `simulate` study, the sampling plan
//! of a sweep, the `search` settings of a search read into their kind's type.

use std::collections::BTreeSet;

use serde_json::Value;

use super::sections::{Problems, name_problem};
use super::{Kind, NamedCase, Variable};
use crate::json::escape_pointer;
use crate::study::sampling::{Domain, Levels, Plan, SOBOL_MAX_DIMENSIONS, grid_count};
use crate::study::spec::{KindSpec, SamplingSpec, SearchSpec, StudySpec};

/// The study's kind: the cases of a `simulate` study or a sweep, the `search` section of a
/// The study's kind: the cases of a `simulate` study or a sweep, the `search` section of a
/// search read into its kind's type (every problem at its `/search/…` pointer).
pub(super) fn resolve_kind(
    spec: &StudySpec,
    base: Option<&Value>,
    variables: &[Variable],
    p: &mut Problems<'_>,
) -> Option<Kind> {
    if spec.search.is_some() && !spec.kind.is_search() {
        let searches: Vec<String> = KindSpec::ALL
            .into_iter()
            .filter(|k| k.is_search())
            .map(|k| format!("\"{}\"", k.name()))
            .collect();
        let (last, rest) = searches.split_last().expect("there are search kinds");
        p.at((
            "/search".into(),
            format!(
                "\"search\" applies to kinds {} and {last}; expected none, found one",
                rest.join(", ")
            ),
        ));
    }
    match spec.kind {
        KindSpec::Simulate => named_cases(spec, base, p).map(Kind::Simulate),
        KindSpec::Sweep => sweep_plan(spec, variables, p).map(Kind::Sweep),
        search => search_settings(search, spec, p).map(Kind::Search),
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

/// The `search` object read as the settings of search kind `kind`; its problems are
/// reported at `/search/…`.
fn search_settings(kind: KindSpec, spec: &StudySpec, p: &mut Problems<'_>) -> Option<SearchSpec> {
    let Some(search) = &spec.search else {
        p.at((
            "/search".into(),
            "expected the search settings object, found none".into(),
        ));
        return None;
    };
    match SearchSpec::read(kind, &Value::Object(search.clone()), p.file)? {
        Ok(settings) => Some(settings),
        Err(e) => {
            let inner = if e.location == "/" { "" } else { &e.location };
            p.at((format!("/search{inner}"), e.message));
            None
        }
    }
}
