//! The search kinds through the library: `min_vsa` on the paper vehicle (checked by separate
//! simulations) and on the analytic objective (against a closed form), and the mapping of
//! records to Pareto candidates.

use std::collections::BTreeMap;

use crate::common::root;
use pushrod::pareto::Candidate;
use pushrod::study::front::{candidate, reference_point};
use pushrod::study::kinds::threshold::{MIN_VSA, STRIDE, Settings, THRESHOLD, search_all};
use pushrod::study::sections::ThresholdRow as Row;
use pushrod::study::spec::SearchSpec;
use pushrod::study::validate::Kind;
use pushrod::study::{CaseStatus, Objective, Record, RunOptions, Study, objective_for};
use serde_json::{Value, json};

/// A resolved and checked study with its objective.
fn study(spec: Value) -> (Study, Box<dyn Objective>) {
    let mut study = Study::from_value(spec, "spec.json", &root().join("studies")).unwrap();
    let objective = objective_for(&study).unwrap();
    study.check_with(objective.as_ref()).unwrap();
    (study, objective)
}

/// The threshold settings of a `min_vsa` or `threshold` study.
fn settings_of(study: &Study) -> pushrod::Result<Settings> {
    match study.kind() {
        Kind::Search(SearchSpec::MinVsa(search)) => Settings::of(study, search, MIN_VSA),
        Kind::Search(SearchSpec::Threshold(search)) => Settings::of(study, search, THRESHOLD),
        other => panic!("not a threshold study: {other:?}"),
    }
}

fn min_vsa(spec: Value, threads: usize) -> (Study, Box<dyn Objective>, Vec<Row>, Vec<Record>) {
    let (study, objective) = study(spec);
    let settings = settings_of(&study).unwrap();
    let (rows, records) = search_all(
        &study,
        objective.as_ref(),
        &settings,
        &RunOptions::quiet(threads),
        &BTreeMap::new(),
        &|_| Ok(()),
    )
    .unwrap();
    (study, objective, rows, records)
}

fn paper_spec(target: f64, spring_rates: &[f64]) -> Value {
    json!({
        "schema_version": 1, "name": "t", "vehicle": "base/peugeot307_paper.json",
        "kind": "min_vsa",
        "variables": [
            {"name": "kv", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
            {"name": "ks", "path": "/spring/rate_n_per_m", "values": spring_rates}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
        "search": {"target": target}
    })
}

/// The margin of the paper vehicle with the given spring rates, `None` when not ok.
fn margin(objective: &dyn Objective, study: &Study, kv: f64, ks: f64) -> Option<f64> {
    let mut doc = study.base_document().clone();
    pushrod::json::set_number(&mut doc, "/vsa/spring_rate_n_per_m", kv).unwrap();
    pushrod::json::set_number(&mut doc, "/spring/rate_n_per_m", ks).unwrap();
    let r = objective.evaluate(&doc);
    r.is_ok().then(|| r.metrics["wheel_lift_margin"]).flatten()
}

#[test]
fn min_vsa_answer_brackets_the_target_on_the_paper_vehicle() {
    // Target 0.07: a smooth crossing at 40 kN/m; target 0: at 20 kN/m the answer is the end of
    // the travel-limit region (non-ok cases count as below the target).
    for (target, ks) in [(0.07, 40000.0), (0.0, 20000.0)] {
        let (study, objective, rows, records) = min_vsa(paper_spec(target, &[ks]), 1);
        let row = &rows[0];
        assert_eq!(row.status.name(), "found", "{row:?}");
        let s = row.answer.unwrap();
        let tol = 1e-4;
        let above = margin(objective.as_ref(), &study, s * (1.0 + tol), ks);
        let below = margin(objective.as_ref(), &study, s * (1.0 - tol), ks);
        assert!(above.is_some_and(|m| m >= target), "{s}: {above:?}");
        assert!(below.is_none_or(|m| m < target), "{s}: {below:?}");
        assert!(row.metric_at_answer.unwrap() >= target);
        assert_eq!(row.simulations, records.len() as u64);
        // A far cheaper search than the uniform grid of the same precision.
        assert!(row.grid_equivalent.unwrap() > 100 * row.simulations);
        let expected = ((60000.0 - 0.0) / (tol * s)).ceil() as u64 + 1;
        assert_eq!(row.grid_equivalent, Some(expected));
    }
}

#[test]
fn min_vsa_says_so_when_the_target_is_out_of_range_or_met_at_min() {
    let (_, _, rows, _) = min_vsa(paper_spec(0.5, &[40000.0, 80000.0]), 2);
    for row in &rows {
        assert_eq!(row.status.name(), "none_in_range");
        assert_eq!(row.answer, None);
        assert_eq!(row.simulations, 9, "the presample only");
    }
    let (_, _, rows, _) = min_vsa(paper_spec(0.0, &[80000.0]), 1);
    assert_eq!(rows[0].status.name(), "met_at_min");
    assert_eq!(rows[0].answer, Some(0.0));
}

/// The analytic objective with the searched variable second: f2 = g − √(f1·g) with
/// g = 1 + 9·x2 and x1, x2 the scaled variables.
fn analytic_spec(target: f64, firsts: &[f64]) -> Value {
    json!({
        "schema_version": 1, "name": "t", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0, "k": 0.0}, "kind": "min_vsa",
        "variables": [
            {"name": "a", "path": "/a", "values": firsts},
            {"name": "k", "path": "/k", "min": 100.0, "max": 200.0}
        ],
        "search": {"variable": "k", "metric": "f2", "target": target, "tolerance": 1e-6}
    })
}

#[test]
fn min_vsa_matches_the_closed_form_of_the_analytic_objective() {
    // a ∈ {0, 0.4, 0.8, 1}: scaled by its own bounds (0, 1), x1 = a; x1 = 1 is the failure
    // region, where no case is ok.
    let target = 3.0;
    let (_, _, rows, records) = min_vsa(analytic_spec(target, &[0.0, 0.4, 0.8, 1.0]), 2);
    for row in &rows[..3] {
        let f1: f64 = row.grid["a"];
        // u = √g solves u² − √f1·u − T = 0.
        let u = (f1.sqrt() + (f1 + 4.0 * target).sqrt()) / 2.0;
        let exact = 100.0 + 100.0 * (u * u - 1.0) / 9.0;
        let s = row.answer.unwrap();
        assert_eq!(row.status.name(), "found");
        assert!(s >= exact && s <= exact * (1.0 + 1e-6), "{s} vs {exact}");
    }
    assert_eq!(rows[3].status.name(), "none_in_range");
    // Evaluation order: grid point by grid point, case = g·STRIDE + n.
    let cases: Vec<u64> = records.iter().map(|r| r.case).collect();
    assert!(cases.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(records[0].case, 0);
    assert!(records.iter().any(|r| r.case == STRIDE));
}

#[test]
fn min_vsa_is_identical_for_one_and_two_threads() {
    let spec = analytic_spec(2.0, &[0.1, 0.2, 0.3, 0.5, 0.7]);
    let (_, _, rows1, records1) = min_vsa(spec.clone(), 1);
    let (_, _, rows2, records2) = min_vsa(spec, 2);
    assert_eq!(
        serde_json::to_string(&rows1).unwrap(),
        serde_json::to_string(&rows2).unwrap()
    );
    let strip = |r: &[Record]| -> Vec<(u64, String)> {
        r.iter().map(|r| (r.case, r.key.clone())).collect()
    };
    assert_eq!(strip(&records1), strip(&records2));
}

#[test]
fn a_non_monotone_metric_lists_every_crossing() {
    // f2 as a function of x1 (g = 1): 1 − √x1 decreases, so with the searched variable first
    // the target 0.5 is met at the minimum and lost at x1 = 0.25.
    let spec = json!({
        "schema_version": 1, "name": "t", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": "min_vsa",
        "variables": [
            {"name": "a", "path": "/a", "min": 0.0, "max": 0.8},
            {"name": "b", "path": "/b", "values": [0.0]}
        ],
        "search": {"variable": "a", "metric": "f2", "target": 0.5, "presample": 4}
    });
    let (study, _, rows, _) = min_vsa(spec, 1);
    let row = &rows[0];
    // Scaled x1 = a/0.8 and f2 = 1 − √x1 (b has one value, so x2 = 0 and g = 1).
    assert_eq!(row.status.name(), "not_monotone");
    assert_eq!(row.answer, Some(0.0));
    assert_eq!(row.crossings.len(), 1);
    let exact = 0.25 * 0.8;
    assert!(
        (row.crossings[0] - exact).abs() <= 1e-4 * exact,
        "{:?}",
        row.crossings
    );
    assert!(row.crossings[0] <= exact, "the met side of the crossing");
    assert_eq!(study.variables().len(), 2);
}

fn record(status: CaseStatus, metrics: &[(&str, f64)]) -> Record {
    Record {
        case: 0,
        key: String::new(),
        name: None,
        values: BTreeMap::new(),
        status,
        reason: None,
        metrics: metrics
            .iter()
            .map(|(m, x)| (m.to_string(), Some(*x)))
            .collect(),
        time_s: 0.0,
        check: None,
    }
}

#[test]
fn records_map_to_minimised_candidates_with_relative_violations() {
    let (study, _) = study(json!({
        "schema_version": 1, "name": "t", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0}, "kind": "sweep",
        "variables": [{"name": "a", "path": "/a", "min": 0, "max": 1}],
        "sampling": {"method": "grid", "counts": {"a": 2}},
        "objectives": [{"metric": "f1", "sense": "maximize"}, {"metric": "f2", "sense": "minimize"}],
        "constraints": [{"metric": "g", "min": 2.0, "max": 4.0}, {"metric": "f2", "max": 0.0}]
    }));
    let c = candidate(
        &study,
        &record(CaseStatus::Ok, &[("f1", 0.5), ("f2", 0.25), ("g", 1.5)]),
    );
    // g = 1.5 is 0.5 below 2 (0.25 relative); f2 = 0.25 above 0 (bound 0: scale 1).
    assert_eq!(c.objectives, vec![-0.5, 0.25]);
    assert!((c.violation - (0.25 + 0.25)).abs() < 1e-15);
    let ok = candidate(
        &study,
        &record(CaseStatus::Ok, &[("f1", 0.1), ("f2", -1.0), ("g", 4.0)]),
    );
    assert_eq!(ok.violation, 0.0);
    assert_eq!(
        candidate(
            &study,
            &record(
                CaseStatus::TravelLimit,
                &[("f1", 0.5), ("f2", 0.0), ("g", 3.0)]
            )
        ),
        Candidate::failed(2)
    );
    let mut missing = record(CaseStatus::Ok, &[("f1", 0.5), ("g", 3.0)]);
    missing.metrics.insert("f2".into(), None);
    assert_eq!(candidate(&study, &missing), Candidate::failed(2));
    // Default reference: worst + 10 % of the range in the minimised space.
    let r = reference_point(&study, &[c, ok, Candidate::failed(2)]);
    assert!((r[0] - (-0.1 + 0.04)).abs() < 1e-15, "{r:?}");
    assert!((r[1] - (0.25 + 0.125)).abs() < 1e-15, "{r:?}");
}

/// A `threshold` study on the analytic objective: f2 = 1 − √x1 with x1 = a/0.8 (b has one
/// value, so g = 1), decreasing in a.
fn greatest_spec(find: &str, meets: &str) -> Value {
    json!({
        "schema_version": 1, "name": "t", "objective": {"analytic_test": {}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": "threshold",
        "variables": [
            {"name": "a", "path": "/a", "min": 0.0, "max": 0.8},
            {"name": "b", "path": "/b", "values": [0.0]}
        ],
        "search": {"variable": "a", "find": find, "metric": "f2", "meets": meets,
                   "target": 0.5, "tolerance": 1e-6}
    })
}

#[test]
fn threshold_finds_the_greatest_value_and_the_at_most_sense_in_closed_form() {
    // f2 ≥ 0.5 ⇔ x1 ≤ 0.25 ⇔ a ≤ 0.2: the greatest such a is 0.2, reported from the met side.
    let exact = 0.25 * 0.8;
    let (_, _, rows, _) = min_vsa(greatest_spec("greatest", "at_least"), 1);
    let row = &rows[0];
    assert_eq!(row.status.name(), "found", "{row:?}");
    let s = row.answer.unwrap();
    assert!(s <= exact && s >= exact * (1.0 - 1e-6), "{s} vs {exact}");
    assert!(row.metric_at_answer.unwrap() >= 0.5);
    assert_eq!(row.limited_by, "below target");
    // f2 ≤ 0.5 ⇔ a ≥ 0.2: the least such a, again from the met side. Above a = 0.72
    // (x1 > 0.9) the analytic objective fails, which counts as not met: a second crossing.
    let (_, _, rows, _) = min_vsa(greatest_spec("least", "at_most"), 1);
    let row = &rows[0];
    assert_eq!(row.status.name(), "not_monotone", "{row:?}");
    assert_eq!(row.crossings.len(), 2, "{row:?}");
    let failure_edge = 0.9 * 0.8;
    assert!(row.crossings[1] <= failure_edge && row.crossings[1] >= failure_edge * (1.0 - 1e-6));
    let s = row.answer.unwrap();
    assert!(s >= exact && s <= exact * (1.0 + 1e-6), "{s} vs {exact}");
    assert!(row.metric_at_answer.unwrap() <= 0.5);
    assert_eq!(row.limited_by, "above target");
    // f2 ≤ 1 holds wherever the objective evaluates: the greatest a is the failure edge.
    let mut spec = greatest_spec("greatest", "at_most");
    spec["search"]["target"] = json!(1.0);
    let (_, _, rows, _) = min_vsa(spec, 1);
    assert_eq!(rows[0].status.name(), "found");
    assert!(rows[0].answer.unwrap() <= failure_edge);
    assert_eq!(rows[0].limited_by, "failed");
    // Met over the whole range: the greatest is its top.
    let mut spec = analytic_spec(1.0, &[0.0]);
    spec["kind"] = json!("threshold");
    spec["search"]["find"] = json!("greatest");
    let (_, _, rows, _) = min_vsa(spec, 1);
    assert_eq!(
        (rows[0].status.name(), rows[0].answer),
        ("met_at_max", Some(200.0))
    );
    assert_eq!(rows[0].limited_by, "");
}

#[test]
fn min_vsa_refuses_greatest_and_threshold_needs_its_variable() {
    let mut spec = analytic_spec(3.0, &[0.0]);
    spec["search"]["find"] = json!("greatest");
    let (min_vsa_study, _) = study(spec);
    let e = settings_of(&min_vsa_study).unwrap_err().to_string();
    assert!(e.contains("/search/find") && e.contains("threshold"), "{e}");
    let mut spec = greatest_spec("greatest", "at_least");
    spec["search"].as_object_mut().unwrap().remove("variable");
    let (threshold_study, _) = study(spec);
    let e = settings_of(&threshold_study).unwrap_err().to_string();
    assert!(e.contains("/search/variable"), "{e}");
}

/// The greatest amplitude of the paper's steering sine that the dynamic paper vehicle runs
/// without a wheel lift, checked by separate simulations just inside and just beyond it.
#[test]
fn greatest_steer_amplitude_without_lift_is_a_lift_threshold() {
    let tol = 1e-3;
    let spec = json!({
        "schema_version": 1, "name": "t", "vehicle": "base/peugeot307_dynamic.json",
        "kind": "threshold",
        "variables": [
            {"name": "amplitude", "path": "/steering/profile/sine/amplitude_deg",
             "min": 1.0, "max": 10.8}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz", "lift_time_s",
                    "lift_time_front_left_s", "lift_time_front_right_s",
                    "lift_time_rear_left_s", "lift_time_rear_right_s"],
        "search": {"variable": "amplitude", "find": "greatest", "target": 0.0,
                   "tolerance": tol}
    });
    let (study, objective, rows, records) = min_vsa(spec, 2);
    let row = &rows[0];
    assert_eq!(row.status.name(), "found", "{row:?}");
    assert!(row.limited_by.starts_with("lift"), "{row:?}");
    assert!(row.simulations <= 30, "{row:?}");
    assert_eq!(row.simulations, records.len() as u64);
    let a = row.answer.unwrap();
    let lift_margin = |amplitude: f64| {
        let mut doc = study.base_document().clone();
        pushrod::json::set_number(&mut doc, "/steering/profile/sine/amplitude_deg", amplitude)
            .unwrap();
        let r = objective.evaluate(&doc);
        assert!(r.is_ok(), "{r:?}");
        r.metrics["wheel_lift_margin"].unwrap()
    };
    assert!(lift_margin(a * (1.0 - tol)) >= 0.0);
    assert!(lift_margin(a * (1.0 + tol)) < 0.0);
}
