//! The study report as a reviewer opens it: `report.html` (self-contained: inline SVG, no
//! scripts, no network) and `report.md`, written by every sweep and search run and rendered
//! again by `pushrod report DIR` from the stored results alone.

use std::path::{Path, PathBuf};

use serde_json::json;

use crate::common::cli::Dir;
use crate::common::root;

pub(crate) fn vehicle() -> String {
    root()
        .join("studies/base/peugeot307_paper.json")
        .display()
        .to_string()
}

/// `spec` run from a new test folder into its `out`: the folder and the path of `out`.
pub(crate) fn run_spec(spec: &serde_json::Value) -> (Dir, PathBuf) {
    let dir = Dir::new();
    let spec_path = dir.write("spec.json", spec.to_string());
    let out = dir.join("out");
    run_file(&dir, &spec_path, &out);
    (dir, out)
}

/// `pushrod run SPEC --quiet --out OUT` in `dir`, which must succeed.
pub(crate) fn run_file(dir: &Dir, spec: &Path, out: &Path) {
    dir.command()
        .arg("run")
        .arg(spec)
        .args(["--quiet", "--out"])
        .arg(out)
        .run_ok();
}

pub(crate) fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn sweep_report_shows_the_pareto_set_and_rerenders_identically() {
    let spec = json!({
        "schema_version": 1, "name": "report_sweep", "kind": "sweep", "vehicle": vehicle(),
        "variables": [
            {"name": "spring", "path": "/spring/rate_n_per_m", "min": 30000, "max": 70000},
            {"name": "rocker", "path": "/hardpoints/pushrod_rocker/0", "min": 0.38, "max": 0.42}
        ],
        "sampling": {"method": "grid", "counts": {"spring": 4, "rocker": 3}},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz", "max_roll_deg"],
        "objectives": [{"metric": "wheel_lift_margin", "sense": "maximize"},
                       {"metric": "ride_frequency_hz", "sense": "minimize"}],
        "constraints": [{"metric": "max_roll_deg", "max": 4.5}]
    });
    let (dir, out) = run_spec(&spec);
    let html = read(&out.join("report.html"));
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Self-contained: no scripts, no stylesheets or images fetched from anywhere (the only
    // URL is the SVG namespace name, which is never fetched).
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains("<img"));
    assert_eq!(
        html.matches("http").count(),
        html.matches("http://www.w3.org/2000/svg").count()
    );
    for section in [
        "Answer: the Pareto front",
        "How it was found: the study",
        "Cases by status",
    ] {
        assert!(html.contains(&format!("<h2>{section}</h2>")), "{section}");
    }
    assert!(html.contains("<svg") && html.contains("Pareto front"));
    assert!(html.contains("infeasible: violates a constraint (3)"));
    assert!(html.contains("Hypervolume of the front"));
    let md = read(&out.join("report.md"));
    assert!(md.contains("## Answer: the Pareto front") && md.contains("designs on the front"));
    // The front table lists the front's designs sorted by ride frequency.
    let table: Vec<&str> = md
        .lines()
        .skip_while(|l| !l.contains("designs on the front"))
        .take_while(|l| !l.starts_with("## "))
        .filter(|l| l.starts_with("| ") && !l.starts_with("| case"))
        .collect();
    assert!(!table.is_empty());
    // Columns: case, spring, rocker, margin, ride frequency.
    let frequencies: Vec<f64> = table
        .iter()
        .map(|l| {
            l.split(" | ")
                .nth(4)
                .unwrap()
                .trim_end_matches(" |")
                .trim()
                .parse()
                .unwrap()
        })
        .collect();
    assert!(
        frequencies.windows(2).all(|w| w[0] <= w[1]),
        "{frequencies:?}"
    );
    // Re-rendering from the stored results gives the same files.
    std::fs::remove_file(out.join("report.html")).unwrap();
    dir.command().arg("report").arg(&out).run_ok();
    assert_eq!(read(&out.join("report.html")), html);
    assert_eq!(read(&out.join("report.md")), md);
}

#[test]
fn report_of_a_folder_without_results_exits_2() {
    let dir = Dir::new();
    let stderr = dir.command().arg("report").arg(dir.path()).run_refused();
    assert!(stderr.contains("not a finished study folder"), "{stderr}");
    assert!(dir.names().is_empty(), "wrote nothing");
}

#[test]
fn min_vsa_and_nsga2_reports_have_their_charts() {
    let min_vsa = json!({
        "schema_version": 1, "name": "report_min_vsa", "kind": "min_vsa", "vehicle": vehicle(),
        "variables": [
            {"name": "vsa", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
            {"name": "spring", "path": "/spring/rate_n_per_m", "values": [30000, 40000]}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
        "search": {"metric": "wheel_lift_margin", "target": 0.06, "presample": 5, "tolerance": 1e-3}
    });
    let (_dir, out) = run_spec(&min_vsa);
    let html = read(&out.join("report.html"));
    assert!(html.contains("<h2>Answer: the least vsa</h2>"));
    assert!(html.contains("Least vsa for wheel lift margin ≥ 0.06: "));
    assert!(html.contains("wheel lift margin against vsa at spring [N/m] = 30000"));
    let nsga2 = json!({
        "schema_version": 1, "name": "report_nsga2", "kind": "pareto", "vehicle": vehicle(),
        "variables": [
            {"name": "spring", "path": "/spring/rate_n_per_m", "min": 30000, "max": 70000},
            {"name": "rocker", "path": "/hardpoints/pushrod_rocker/0", "min": 0.38, "max": 0.42}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
        "objectives": [{"metric": "wheel_lift_margin", "sense": "maximize"},
                       {"metric": "ride_frequency_hz", "sense": "minimize"}],
        "search": {"method": "nsga2", "population": 8, "generations": 3, "seed": 3}
    });
    let (_dir, out) = run_spec(&nsga2);
    let html = read(&out.join("report.html"));
    assert!(
        html.contains("<h2>How it was found: NSGA-II convergence</h2>")
            && html.contains("<h2>Answer: the Pareto front</h2>")
    );
}
