//! The problems of a spec that serde cannot read, section by section, so that every unknown
//! key and wrong type is listed at once (with the pointer checks that still apply).

use std::path::Path;

use serde_json::Value;

use super::sections::{Problems, base_document, number_pointer_problem};
use crate::error::InputError;
use crate::json::{escape_pointer, from_value, nearest, struct_fields};
use crate::study::spec::{
    CaseSpec, ConstraintSpec, KindSpec, ObjectiveSpec, ObjectiveTermSpec, SamplingSpec, StudySpec,
    VariableSpec,
};

/// The problems of a spec that serde cannot read, section by section: every unknown key of
/// the top level and of each list entry (with the nearest expected name), the first problem
/// serde finds in each other section or entry, and the variables' pointers into the base
/// document. `first` (serde's own first error) is kept when nothing else names its place.
pub(super) fn structure_problems(
    value: &Value,
    file: &str,
    dir: &Path,
    first: InputError,
) -> Vec<InputError> {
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
