//! `pushrod schema` and `pushrod completions`: every shipped vehicle file and study spec is
//! valid against the emitted JSON Schema, a file with an unknown key is not, and a shell
//! gets a completion script.

use std::path::PathBuf;

use crate::common::cli::Dir;
use crate::common::root;
use serde_json::{Value, json};

/// `pushrod ARGS…` in a test folder of its own, which must succeed; its standard output.
fn stdout_of(args: &[&str]) -> String {
    Dir::new().command().args(args).run_ok()
}

fn validator(file: &str) -> jsonschema::Validator {
    let schema: Value = serde_json::from_str(&stdout_of(&["schema", file])).unwrap();
    jsonschema::validator_for(&schema).unwrap()
}

fn read(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The JSON files directly in `dir`.
fn json_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

fn assert_valid(validator: &jsonschema::Validator, path: &std::path::Path, doc: &Value) {
    let errors: Vec<String> = validator
        .iter_errors(doc)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{}: {errors:#?}", path.display());
}

#[test]
fn every_shipped_file_is_valid_against_its_schema_and_an_unknown_key_is_not() {
    let study = validator("study");
    let vehicle = validator("vehicle");
    let studies: Vec<PathBuf> = json_files("studies")
        .into_iter()
        .chain(json_files("examples"))
        .chain([root().join("tests/data/sweep.json")])
        .collect();
    assert!(studies.len() >= 9, "{studies:?}");
    for path in &studies {
        let mut doc = read(path);
        assert_valid(&study, path, &doc);
        doc["colour"] = json!("red");
        assert!(!study.is_valid(&doc), "{}: colour accepted", path.display());
        let mut doc = read(path);
        if let Some(Value::Array(variables)) = doc.get_mut("variables") {
            variables[0]["colour"] = json!("red");
            assert!(!study.is_valid(&doc), "{}: variable colour", path.display());
        }
    }
    let vehicles = json_files("studies/base");
    assert!(vehicles.len() >= 4, "{vehicles:?}");
    for path in &vehicles {
        let mut doc = read(path);
        assert_valid(&vehicle, path, &doc);
        doc["vsa"]["colour"] = json!("red");
        assert!(!vehicle.is_valid(&doc), "{}: /vsa/colour", path.display());
        let mut doc = read(path);
        doc["spring"]["rate_n_per_m"] = json!("stiff");
        assert!(!vehicle.is_valid(&doc), "{}: a string rate", path.display());
        let mut doc = read(path);
        doc.as_object_mut().unwrap().remove("hardpoints");
        assert!(!vehicle.is_valid(&doc), "{}: no hardpoints", path.display());
    }
    // A vehicle file is no study spec and the other way round.
    assert!(!study.is_valid(&read(&vehicles[0])));
    assert!(!vehicle.is_valid(&read(&studies[0])));
}

#[test]
fn completions_give_a_script_for_each_shell() {
    let bash = stdout_of(&["completions", "bash"]);
    assert!(bash.contains("_pushrod()"), "{bash}");
    assert!(bash.contains("complete -F _pushrod"), "{bash}");
    for command in [
        "simulate",
        "eval",
        "schema",
        "completions",
        "--plain-headers",
    ] {
        assert!(bash.contains(command), "{command} missing");
    }
    assert!(stdout_of(&["completions", "zsh"]).starts_with("#compdef pushrod"));
    assert!(stdout_of(&["completions", "fish"]).contains("complete -c pushrod"));
}

/// The schema's keys of each spec struct are serde's own (after renames), unknown keys are
/// refused, and the required keys are the physical ones: the derives stay faithful to the
/// serde attributes.
#[test]
fn the_schemas_keys_are_serdes_keys() {
    use pushrod::json::struct_fields;
    use pushrod::study::spec as study;
    use pushrod::vehicle::dynamic::spec as dynamic;
    use pushrod::vehicle::{manoeuvre, spec as vehicle};

    let schemas = [
        serde_json::to_value(schemars::schema_for!(vehicle::VehicleSpec)).unwrap(),
        serde_json::to_value(schemars::schema_for!(study::StudySpec)).unwrap(),
    ];
    let definition = |name: &str| -> Value {
        for schema in &schemas {
            if schema["title"] == name {
                return schema.clone();
            }
            if let Some(d) = schema["$defs"].get(name) {
                return d.clone();
            }
        }
        panic!("no schema for {name}")
    };
    let keys = |schema: &Value, member: &str| -> Vec<String> {
        let mut keys: Vec<String> = match &schema[member] {
            Value::Object(map) => map.keys().cloned().collect(),
            Value::Array(list) => list.iter().map(|v| v.as_str().unwrap().into()).collect(),
            _ => Vec::new(),
        };
        keys.sort();
        keys
    };
    let structs: Vec<(&str, &[&str])> = vec![
        ("VehicleSpec", struct_fields::<vehicle::VehicleSpec>()),
        ("CgSpec", struct_fields::<vehicle::CgSpec>()),
        ("HardpointsSpec", struct_fields::<vehicle::HardpointsSpec>()),
        ("SpringSpec", struct_fields::<vehicle::SpringSpec>()),
        ("DamperSpec", struct_fields::<vehicle::DamperSpec>()),
        ("BumpStopsSpec", struct_fields::<vehicle::BumpStopsSpec>()),
        ("TireSpec", struct_fields::<vehicle::TireSpec>()),
        ("VsaSpec", struct_fields::<vehicle::VsaSpec>()),
        ("SteeringSpec", struct_fields::<vehicle::SteeringSpec>()),
        ("SimulationSpec", struct_fields::<vehicle::SimulationSpec>()),
        ("DynamicSpec", struct_fields::<dynamic::DynamicSpec>()),
        (
            "ProgressiveStopsSpec",
            struct_fields::<dynamic::ProgressiveStopsSpec>(),
        ),
        ("StrokeSpec", struct_fields::<dynamic::StrokeSpec>()),
        ("InitialSpec", struct_fields::<dynamic::InitialSpec>()),
        ("TrackSpec", struct_fields::<manoeuvre::TrackSpec>()),
        ("BodySpec", struct_fields::<manoeuvre::BodySpec>()),
        ("DriverSpec", struct_fields::<manoeuvre::DriverSpec>()),
        ("StudySpec", struct_fields::<study::StudySpec>()),
        ("VariableSpec", struct_fields::<study::VariableSpec>()),
        (
            "ObjectiveTermSpec",
            struct_fields::<study::ObjectiveTermSpec>(),
        ),
        ("ConstraintSpec", struct_fields::<study::ConstraintSpec>()),
        ("CaseSpec", struct_fields::<study::CaseSpec>()),
        (
            "AnalyticTestSpec",
            struct_fields::<study::AnalyticTestSpec>(),
        ),
    ];
    for (name, fields) in structs {
        let schema = definition(name);
        let mut expected: Vec<String> = fields.iter().map(|f| f.to_string()).collect();
        expected.sort();
        assert!(!expected.is_empty(), "{name}");
        assert_eq!(keys(&schema, "properties"), expected, "{name}");
        assert_eq!(schema["additionalProperties"], false, "{name}");
        let properties = keys(&schema, "properties");
        for key in keys(&schema, "required") {
            assert!(
                properties.contains(&key),
                "{name}: required {key} is no key"
            );
        }
    }
    // Spot checks of serde attributes: defaults are optional, physics is required.
    let vehicle = definition("VehicleSpec");
    let required = keys(&vehicle, "required");
    for key in ["sprung_mass_kg", "hardpoints", "spring", "vsa", "steering"] {
        assert!(required.contains(&key.to_string()), "{key}");
    }
    for key in [
        "model",
        "dynamic",
        "name",
        "manoeuvre",
        "simulation",
        "ride_frequency_mass",
    ] {
        assert!(!required.contains(&key.to_string()), "{key}");
    }
    assert!(keys(&definition("DynamicSpec"), "required").is_empty());
    assert_eq!(
        keys(&definition("StudySpec"), "required"),
        ["kind", "name", "schema_version", "vehicle"]
    );
}
