//! The study library through its public API: resolution, case values, keys, patching, the
//! objective factory and the parallel runner with an objective defined outside the crate.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use pushrod::study::runner::{Mode, RunOptions, run_cases};
use pushrod::study::store::CaseRange;
use pushrod::study::{
    AnalyticTest, CaseResult, CaseStatus, Objective, Recorded, Study, objective_for,
};
use pushrod::{Error, InputError};
use serde_json::{Value, json};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn sweep_spec() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data_dir().join("sweep.json")).unwrap()).unwrap()
}

fn resolve(spec: Value) -> pushrod::Result<Study> {
    Study::from_value(spec, "spec.json", &data_dir())
}

fn locations(error: Error) -> Vec<String> {
    error
        .input_errors()
        .into_iter()
        .map(|e| e.location)
        .collect()
}

#[test]
fn study_and_objective_are_shareable_across_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Study>();
    assert_send_sync::<AnalyticTest>();
    assert_send_sync::<Box<dyn Objective>>();
}

#[test]
fn grid_cases_are_min_plus_i_step_with_the_first_variable_slowest() {
    let study = resolve(sweep_spec()).unwrap();
    assert_eq!(study.case_count(), 13 * 3 * 5);
    let spring_step = (80000.0 - 20000.0) / 12.0;
    let rocker_step = (0.38 - 0.34) / 4.0;
    for index in 0..study.case_count() {
        let (i, j, k) = (index / 15, (index / 5) % 3, index % 5);
        let spring = if i == 12 {
            80000.0
        } else {
            20000.0 + i as f64 * spring_step
        };
        let rocker = if k == 4 {
            0.38
        } else {
            0.34 + k as f64 * rocker_step
        };
        let vsa = [0.0, 20000.0, 40000.0][j as usize];
        assert_eq!(
            study.case(index).values,
            vec![spring, vsa, rocker],
            "case {index}"
        );
    }
}

#[test]
fn patched_documents_differ_from_the_base_only_at_the_variables() {
    let study = resolve(sweep_spec()).unwrap();
    let case = study.case(37);
    let doc = study.document(&case).unwrap();
    let mut expected = study.base_document().clone();
    expected["spring"]["rate_n_per_m"] = json!(case.values[0]);
    expected["vsa"]["spring_rate_n_per_m"] = json!(case.values[1]);
    expected["hardpoints"]["pushrod_rocker"][0] = json!(case.values[2]);
    assert_eq!(doc, expected);
}

#[test]
fn case_keys_are_stable_distinct_and_follow_the_content() {
    let study = resolve(sweep_spec()).unwrap();
    let keys: Vec<String> = (0..study.case_count())
        .map(|i| study.case_key(&study.case(i)))
        .collect();
    let distinct: std::collections::BTreeSet<_> = keys.iter().collect();
    assert_eq!(distinct.len(), keys.len());

    // Same content written differently (key order, whitespace): same keys.
    let text = serde_json::to_string(&sweep_spec()).unwrap();
    let reparsed: Value = serde_json::from_str(&text).unwrap();
    let again = resolve(reparsed).unwrap();
    assert_eq!(again.case_key(&again.case(5)), keys[5]);

    // An inline vehicle equal to the file gives the same base document but another spec,
    // and a changed vehicle number changes every key.
    let mut inline = sweep_spec();
    inline["vehicle"] = study.base_document().clone();
    let inline_study = resolve(inline.clone()).unwrap();
    assert_eq!(inline_study.base_document(), study.base_document());
    assert!(inline_study.vehicle_path().is_none());
    inline["vehicle"]["mass"]["sprung_kg"] = json!(1500);
    let changed = resolve(inline).unwrap();
    assert_ne!(
        changed.case_key(&changed.case(5)),
        inline_study.case_key(&inline_study.case(5))
    );
    assert_ne!(changed.study_key(), inline_study.study_key());
}

#[test]
fn the_study_exposes_its_files_for_a_vehicle_objective() {
    let study = resolve(sweep_spec()).unwrap();
    assert_eq!(study.spec_dir(), data_dir());
    assert_eq!(
        study.vehicle_path(),
        Some(data_dir().join("vehicle_small.json").as_path())
    );
    assert_eq!(study.base_document()["spring"]["rate_n_per_m"], 40000);
    assert_eq!(study.spec_value(), &sweep_spec());
}

#[test]
fn vehicle_dlc_is_the_default_objective() {
    let mut spec = sweep_spec();
    spec.as_object_mut().unwrap().remove("objective");
    let study = resolve(spec).unwrap();
    let objective = objective_for(&study).unwrap();
    assert!(objective.metric_names().contains(&"wheel_lift_margin"));
    assert_eq!(objective.metric_unit("ride_frequency_hz"), "Hz");
}

#[test]
fn random_plans_echo_their_seed_and_values_plans_zip_lists() {
    let mut spec = sweep_spec();
    spec["sampling"] = json!({"method": "sobol", "samples": 64, "seed": 5});
    let study = resolve(spec.clone()).unwrap();
    assert_eq!((study.case_count(), study.seed()), (64, Some(5)));
    for i in 0..64 {
        let v = study.case(i).values;
        assert!((20000.0..=80000.0).contains(&v[0]));
        assert!([0.0, 20000.0, 40000.0].contains(&v[1]));
        assert!((0.34..=0.38).contains(&v[2]));
    }
    spec["sampling"] = json!({"method": "lhs", "samples": 10, "seed": 9});
    assert_eq!(resolve(spec.clone()).unwrap().seed(), Some(9));

    spec["sampling"] = json!({"method": "values"});
    spec["variables"] = json!([
        {"name": "spring", "path": "/spring/rate_n_per_m", "values": [1, 2, 3]},
        {"name": "mass", "path": "/mass/sprung_kg", "values": [10, 20, 30]}
    ]);
    let study = resolve(spec.clone()).unwrap();
    assert_eq!(study.case_count(), 3);
    assert_eq!(study.case(2).values, vec![3.0, 30.0]);
    spec["variables"][1]["values"] = json!([10, 20]);
    assert_eq!(
        locations(resolve(spec).unwrap_err()),
        ["/variables/1/values"]
    );
}

#[test]
fn structural_problems_are_all_listed_with_their_paths() {
    let mut spec = sweep_spec();
    spec["schema_version"] = json!(2);
    spec["sampling"]["counts"] = json!({"spring": 3, "vsa": 2, "nope": 1});
    spec["constraints"] = json!([{"metric": "g"}]);
    assert_eq!(
        locations(resolve(spec).unwrap_err()),
        [
            "/schema_version",
            "/constraints/0",
            "/sampling/counts/nope",
            "/sampling/counts/vsa",
            "/sampling/counts",
        ]
    );

    let mut spec = sweep_spec();
    spec["kind"] = json!("min_vsa");
    assert_eq!(locations(resolve(spec.clone()).unwrap_err()), ["/search"]);
    spec["search"] = json!({"tolerance": 100});
    assert!(
        resolve(spec).is_ok(),
        "min_vsa with its search settings parses"
    );

    let mut spec = sweep_spec();
    spec["kind"] = json!("simulate");
    assert_eq!(
        locations(resolve(spec).unwrap_err()),
        ["/variables", "/cases"]
    );
}

#[test]
fn metric_names_are_checked_against_the_objective() {
    let mut spec = sweep_spec();
    spec["objectives"][1]["metric"] = json!("comfort");
    spec["constraints"][0]["metric"] = json!("roll");
    let mut study = resolve(spec).unwrap();
    let objective = objective_for(&study).unwrap();
    let errors = study
        .check_with(objective.as_ref())
        .unwrap_err()
        .input_errors();
    assert_eq!(
        errors,
        vec![
            InputError::new(
                "spec.json",
                "/objectives/1/metric",
                "expected a metric of the objective, found 'comfort'; the objective's metrics are f1, f2, g"
            ),
            InputError::new(
                "spec.json",
                "/constraints/0/metric",
                "expected a metric of the objective, found 'roll'; the objective's metrics are f1, f2, g"
            ),
        ]
    );
    let mut spec = sweep_spec();
    spec.as_object_mut().unwrap().remove("metrics");
    let mut study = resolve(spec).unwrap();
    study.check_with(objective.as_ref()).unwrap();
    assert_eq!(study.metrics(), ["f1", "f2", "g"]);
}

/// An objective defined outside the crate, as the vehicle objective will be: the metric is
/// the sum of the patched spring rate and VSA rate, a closed form the test checks.
struct SumOfRates;

impl Objective for SumOfRates {
    fn metric_names(&self) -> Vec<&'static str> {
        vec!["f1", "f2", "g"]
    }
    fn check(&self, _: &Value, _: &str) -> Vec<InputError> {
        Vec::new()
    }
    fn evaluate(&self, document: &Value) -> CaseResult {
        let k = document["spring"]["rate_n_per_m"].as_f64().unwrap()
            + document["vsa"]["spring_rate_n_per_m"].as_f64().unwrap();
        CaseResult {
            status: if k > 100_000.0 {
                CaseStatus::TravelLimit
            } else {
                CaseStatus::Ok
            },
            reason: None,
            metrics: BTreeMap::from([("f1".into(), Some(k)), ("g".into(), Some(f64::NAN))]),
        }
    }
    fn evaluate_recorded(&self, d: &Value) -> pushrod::Result<Recorded> {
        Ok(Recorded::Document {
            document: d.clone(),
            result: self.evaluate(d),
        })
    }
}

#[test]
fn the_runner_hands_every_case_to_the_sink_once_whatever_the_thread_count() {
    let mut study = resolve(sweep_spec()).unwrap();
    study.check_with(&SumOfRates).unwrap();
    let range = CaseRange::all(study.case_count());
    let mut by_threads = Vec::new();
    for threads in [1, 2] {
        let sink = Mutex::new(Vec::new());
        let failed = run_cases(
            &study,
            &SumOfRates,
            range,
            &|_| false,
            &RunOptions::quiet(threads),
            Mode::Evaluate,
            &|r| {
                sink.lock().unwrap().push(r.clone());
                Ok(())
            },
        )
        .unwrap();
        let mut records = sink.into_inner().unwrap();
        records.sort_by_key(|r| r.case);
        assert_eq!(records.len() as u64, range.len);
        // spring + vsa > 100 000 only with vsa 40 000 and spring above 60 000: levels
        // 20 000 + 5 000·i, i = 9…12 → 4 spring levels × 5 rocker levels = 20 cases.
        assert_eq!(failed, 20);
        for r in &records {
            let case = study.case(r.case);
            assert_eq!(r.key, study.case_key(&case));
            assert_eq!(r.metrics["f1"], Some(case.values[0] + case.values[1]));
            assert_eq!(r.metrics["f2"], None, "a missing metric is null");
            assert_eq!(r.metrics["g"], None, "NaN is stored as null");
        }
        by_threads.push(
            records
                .into_iter()
                .map(|mut r| {
                    r.time_s = 0.0;
                    r
                })
                .collect::<Vec<_>>(),
        );
    }
    assert_eq!(by_threads[0], by_threads[1]);
}

#[test]
fn the_example_spec_of_issue_5_parses_as_written() {
    // Verbatim from the issue; its vehicle file is stood in for by the test vehicle.
    let example = r#"{
      "schema_version": 1,
      "name": "spring_vsa_sweep",
      "vehicle": "base/peugeot307_paper.json",
      "kind": "sweep",
      "variables": [
        {"name": "spring", "path": "/spring/rate_n_per_m",  "min": 20000, "max": 80000},
        {"name": "vsa",    "path": "/vsa/spring_rate_n_per_m", "values": [0, 20000, 40000]},
        {"name": "rocker", "path": "/hardpoints/pushrod_rocker/0", "min": 0.34, "max": 0.38}
      ],
      "sampling": {"method": "grid", "counts": {"spring": 13, "rocker": 5}},
      "metrics": ["wheel_lift_margin", "ride_frequency_hz", "max_roll_deg", "lift_time_s"],
      "objectives": [{"metric": "wheel_lift_margin", "sense": "maximize"},
                     {"metric": "ride_frequency_hz", "sense": "minimize"}],
      "constraints": [{"metric": "max_roll_deg", "max": 8.0}]
    }"#;
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("base")).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base");
    for file in ["peugeot307_paper.json", "tire_205_60R15.tir"] {
        std::fs::copy(shipped.join(file), dir.path().join("base").join(file)).unwrap();
    }
    let spec_path = dir.path().join("spring_vsa_sweep.json");
    std::fs::write(&spec_path, example).unwrap();
    let study = Study::load(&spec_path).unwrap();
    assert_eq!(study.case_count(), 195);
    assert_eq!(study.name(), "spring_vsa_sweep");
    assert_eq!(
        study.vehicle_path(),
        Some(dir.path().join("base/peugeot307_paper.json").as_path())
    );
    assert_eq!(study.variables()[0].unit, "N/m");
    // Every variable path, the vehicle and its tire file check out against the simulation.
    let mut study = study;
    let objective = objective_for(&study).unwrap();
    study.check_with(objective.as_ref()).unwrap();
}
