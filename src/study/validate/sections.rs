//! The checks of a spec's sections that need no objective: the header, the base document,
//! the variables, the constraints and the hypervolume reference. Each problem is collected
//! with its JSON pointer.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::Variable;
use crate::error::{Error, InputError};
use crate::json::{kind_of, read_value};
use crate::study::sampling::Domain;
use crate::study::spec::{ObjectiveSpec, StudySpec};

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
pub(super) fn number_pointer_problem(doc: &Value, pointer: &str) -> Option<String> {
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
pub(super) struct Problems<'a> {
    pub(super) file: &'a str,
    pub(super) list: Vec<InputError>,
}

impl Problems<'_> {
    /// A problem at `location` of the spec.
    pub(super) fn at(&mut self, (location, message): (String, String)) {
        self.list
            .push(InputError::new(self.file, location, message));
    }
    pub(super) fn push(&mut self, error: InputError) {
        self.list.push(error);
    }
    pub(super) fn extend(&mut self, errors: Vec<InputError>) {
        self.list.extend(errors);
    }
}

/// The schema version, the study name and the analytic objective's delay.
pub(super) fn check_header(spec: &StudySpec, p: &mut Problems<'_>) {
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
pub(super) fn base_document(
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
pub(super) fn resolve_variables(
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
pub(super) fn check_constraints_and_reference(spec: &StudySpec, p: &mut Problems<'_>) {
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
