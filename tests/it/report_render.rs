//! What the reports show, read back from the files they write: every study kind's
//! `report.html` opens with the question, a table of contents and the answer; every chart's
//! legend lies outside its plot area (from the geometry the SVG carries); axis labels are
//! names with units, not identifiers; every plotted design has hover text; a run that ended
//! early is marked; `min_vsa` rows say what limits them; and a large Pareto chart keeps its
//! front and is thinned to a bounded size.

use std::path::{Path, PathBuf};

use serde_json::json;

use crate::cli_report::{read, run_file, run_spec, vehicle};
use crate::common::cli::Dir;
use crate::common::root;

/// A numeric attribute of the first tag at `from` in `svg`.
fn attr(tag: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let start = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    let end = start + tag[start..].find('"').unwrap();
    tag[start..end].parse().unwrap()
}

/// (x, y, width, height) of the first `<rect class="…">` in `segment`.
fn rect(segment: &str, class: &str) -> Option<[f64; 4]> {
    let at = segment.find(&format!("<rect class=\"{class}\""))?;
    let tag = &segment[at..at + segment[at..].find('>').unwrap()];
    Some(["x", "y", "width", "height"].map(|n| attr(tag, n)))
}

fn overlap(a: [f64; 4], b: [f64; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

/// The text of every `<text class="{class}" …>…</text>` in `svg`.
fn texts<'a>(svg: &'a str, class: &str) -> Vec<&'a str> {
    let key = format!("<text class=\"{class}\"");
    svg.match_indices(&key)
        .map(|(i, _)| {
            let open = i + svg[i..].find('>').unwrap() + 1;
            &svg[open..open + svg[open..].find("</text>").unwrap()]
        })
        .collect()
}

/// Check every chart in `svg` (one file, or a page with inline charts): a plot area, a
/// legend (when there is one) that does not intersect it, axis labels with a unit in
/// brackets and no identifier (no `_`). Returns the number of charts seen.
fn check_charts(svg: &str, what: &str) -> usize {
    let segments: Vec<&str> = svg.split("class=\"chart\"").skip(1).collect();
    for (i, seg) in segments.iter().enumerate() {
        let plot = rect(seg, "plot-area").unwrap_or_else(|| panic!("{what} #{i}: no plot area"));
        if let Some(legend) = rect(seg, "legend-box") {
            assert!(
                !overlap(plot, legend),
                "{what} #{i}: legend {legend:?} over the plot area {plot:?}"
            );
        }
        for class in ["x-label", "y-label"] {
            let labels = texts(seg, class);
            assert_eq!(labels.len(), 1, "{what} #{i}: {class}");
            let label = labels[0];
            assert!(
                label.contains(" [") && label.ends_with(']') && !label.contains('_'),
                "{what} #{i}: axis label '{label}' is not a name with a unit"
            );
        }
    }
    segments.len()
}

/// Every marker drawn in a chart's data area carries hover text: each `<circle` there
/// follows a `</title>`. Returns the number of titled markers.
fn check_titled_markers(svg: &str, what: &str) -> usize {
    let mut titled = 0;
    for seg in svg.split("class=\"chart\"").skip(1) {
        // The data area is the nested, clipped <svg> up to its </svg>.
        let Some(start) = seg.find("overflow=\"hidden\">") else {
            continue;
        };
        let data = &seg[start..start + seg[start..].find("</svg>").unwrap()];
        for (i, _) in data.match_indices("<circle") {
            assert!(
                data[..i].ends_with("</title>"),
                "{what}: a plotted point without hover text near {}",
                &data[i.saturating_sub(80)..i + 60]
            );
            titled += 1;
        }
    }
    titled
}

/// The sections of a report page in order: (id, heading).
fn sections(html: &str) -> Vec<(String, String)> {
    html.match_indices("<section id=\"")
        .map(|(i, _)| {
            let rest = &html[i + 13..];
            let id = &rest[..rest.find('"').unwrap()];
            let h = &rest[rest.find("<h2>").unwrap() + 4..rest.find("</h2>").unwrap()];
            (id.to_string(), h.to_string())
        })
        .collect()
}

/// The page states its question, then a table of contents linking every section, then the
/// answer section first.
fn check_answer_first(html: &str, what: &str) {
    let question = html.find("<p class=\"question\">").expect("a question");
    let toc = html
        .find("<nav class=\"toc\">")
        .expect("a table of contents");
    let s = sections(html);
    assert!(!s.is_empty(), "{what}: no sections");
    let first = html.find("<section").unwrap();
    assert!(
        question < toc && toc < first,
        "{what}: question, contents, sections"
    );
    assert!(
        s[0].1.starts_with("Answer"),
        "{what}: the first section is {:?}",
        s[0]
    );
    for (id, _) in &s {
        assert!(
            html[toc..first].contains(&format!("href=\"#{id}\"")),
            "{what}: {id} not in the contents"
        );
    }
}

#[test]
fn svg_geometry_checks_fail_on_a_legend_over_the_data_and_on_identifiers() {
    // The checks themselves can fail: a legend inside the plot area and an identifier label.
    let bad = r#"<svg class="chart"><rect class="plot-area" x="78" y="40" width="600" height="300"/><rect class="legend-box" x="500" y="50" width="100" height="40"/><text class="x-label" x="1">time [s]</text><text class="y-label" x="1">F [N]</text></svg>"#;
    assert!(std::panic::catch_unwind(|| check_charts(bad, "bad")).is_err());
    let ident = bad
        .replace("y=\"50\"", "y=\"400\"")
        .replace("F [N]", "ride_frequency_hz (minimize)");
    assert!(std::panic::catch_unwind(|| check_charts(&ident, "ident")).is_err());
    let good = ident.replace("ride_frequency_hz (minimize)", "ride frequency [Hz]");
    assert_eq!(check_charts(&good, "good"), 1);
    let untitled = r#"<svg class="chart"><svg overflow="hidden"><circle cx="1"/></svg></svg>"#;
    assert!(std::panic::catch_unwind(|| check_titled_markers(untitled, "u")).is_err());
}

#[test]
fn single_objective_sweep_answers_with_the_best_design_and_constraints() {
    let spec = json!({
        "schema_version": 1, "name": "best", "kind": "sweep", "vehicle": vehicle(),
        "variables": [
            {"name": "spring_rate", "path": "/spring/rate_n_per_m", "min": 30000, "max": 70000}
        ],
        "sampling": {"method": "grid", "counts": {"spring_rate": 5}},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz", "max_roll_deg"],
        "objectives": [{"metric": "wheel_lift_margin", "sense": "maximize"}],
        "constraints": [{"metric": "ride_frequency_hz", "max": 1.2}]
    });
    let (_dir, out) = run_spec(&spec);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "sweep");
    let report: serde_json::Value = serde_json::from_str(&read(&out.join("report.json"))).unwrap();
    let best = &report["objectives"][0];
    let case = best["best_feasible_case"]
        .as_u64()
        .expect("a feasible best");
    let value = best["best_feasible_value"].as_f64().unwrap();
    let answer = &html[..html.find("<section id=\"how-it-was-found").unwrap()];
    assert!(
        answer.contains(&format!(
            "Best feasible design (maximize wheel lift margin): case {case}, wheel lift margin \
             [-] = {}.",
            pushrod::report::labels::num(value)
        )),
        "{answer}"
    );
    assert!(answer.contains("spring rate [N/m]") && answer.contains("ride frequency [Hz]"));
    assert!(
        answer.contains("ride frequency [Hz] ≤ 1.2"),
        "the constraint"
    );
    let satisfied = report["constraints"][0]["satisfied"].as_u64().unwrap();
    assert!(answer.contains(&format!("<td class=\"num\">{satisfied}</td>")));
    assert!(answer.contains(&format!(
        "pushrod case {} {case} --out {}/case_{case}",
        out.display(),
        out.display()
    )));
    // Numbers right-aligned, text left.
    assert!(answer.contains("<th class=\"num\">spring rate [N/m]</th>"));
    assert!(answer.contains("<td>ride frequency [Hz] ≤ 1.2</td>"));
}

#[test]
fn pareto_chart_keeps_its_legend_outside_titles_every_design_and_skips_failed_runs() {
    // Soft springs end in travel_limit: failed runs exist and must not be plotted.
    let spec = json!({
        "schema_version": 1, "name": "front", "kind": "sweep", "vehicle": vehicle(),
        "variables": [
            {"name": "spring_rate", "path": "/spring/rate_n_per_m", "min": 20000, "max": 70000},
            {"name": "vsa_rate", "path": "/vsa/spring_rate_n_per_m", "values": [0, 20000]}
        ],
        "sampling": {"method": "grid", "counts": {"spring_rate": 6}},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
        "objectives": [{"metric": "wheel_lift_margin", "sense": "maximize"},
                       {"metric": "ride_frequency_hz", "sense": "minimize"}]
    });
    let (_dir, out) = run_spec(&spec);
    let svg = read(&out.join("pareto.svg"));
    assert_eq!(check_charts(&svg, "pareto.svg"), 1);
    let report: serde_json::Value = serde_json::from_str(&read(&out.join("report.json"))).unwrap();
    let failed =
        report["cases"].as_u64().unwrap() - report["counts_by_status"]["ok"].as_u64().unwrap();
    assert!(failed > 0, "the spec has failed runs");
    let ok = report["counts_by_status"]["ok"].as_u64().unwrap() as usize;
    // Every ok design is drawn with hover text (dominated and front), the failed ones not.
    assert_eq!(check_titled_markers(&svg, "pareto.svg"), ok);
    for case in report["pareto"]["front"].as_array().unwrap() {
        assert!(
            svg.contains(&format!("<title>case {case}: ok;")),
            "front case {case}"
        );
    }
    assert!(!svg.contains("travel_limit"), "no failed run plotted");
    assert!(
        !svg.contains("infeasible"),
        "no constraints, no infeasible entry"
    );
    assert!(svg.contains("ride frequency [Hz]") && svg.contains("wheel lift margin [-]"));
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "pareto sweep");
    assert!(html.contains(&format!("{failed} failed runs are not plotted")));
}

#[test]
fn simulate_study_writes_a_page_with_the_answer_and_every_chart_outside_legends() {
    let dir = Dir::new();
    let out = dir.join("paper_dlc");
    run_file(&dir, &root().join("studies/paper_dlc.json"), &out);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "paper_dlc");
    assert!(html.contains("The paper's finding is not reproduced as stated"));
    // Every chart file of the study and of its cases, and every chart inlined in the page.
    let mut files: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(&out).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            files.extend(
                std::fs::read_dir(&p)
                    .unwrap()
                    .map(|e| e.unwrap().path())
                    .filter(|f| f.extension().is_some_and(|x| x == "svg")),
            );
        } else if p.extension().is_some_and(|x| x == "svg") {
            files.push(p);
        }
    }
    assert!(files.len() > 60, "{} charts", files.len());
    for f in &files {
        let svg = read(f);
        assert!(check_charts(&svg, &f.display().to_string()) >= 1);
    }
    assert!(check_charts(&html, "paper_dlc report.html") > 60);
    // Per-case charts name their case in the title, in full.
    let roll = read(&out.join("without_vsa_bump_stops/roll.svg"));
    let titles = texts(&roll, "title");
    assert!(
        titles.contains(&"Roll angle: without vsa bump stops"),
        "{titles:?}"
    );
    assert!(titles.contains(&"Lateral acceleration: without vsa bump stops"));
    // Legends are readable case names; the run that ended early is marked where it ended.
    let fig07 = read(&out.join("fig07_normal_force_inside.svg"));
    assert!(fig07.contains(">without vsa bump stops</text>"));
    assert!(!fig07.contains(">without_vsa_bump_stops</text>"));
    assert!(fig07.contains("run ended early (without vsa: travel_limit)"));
    assert!(fig07.contains("<title>without vsa: travel_limit</title>"));
    assert!(
        texts(&fig07, "subtitle")
            .join(" ")
            .contains("The paper's lift at 0.52 s is on the right tire (its Fig. 10)")
    );
    let rear = read(&out.join("fig15_dynamic_normal_force_rear_left.svg"));
    assert!(
        !rear.contains("paper's lift"),
        "the paper's note is for its own figures"
    );
    let normal = read(&out.join("without_vsa/normal_force.svg"));
    assert!(
        normal.contains("run ended: travel_limit at 0.201 s"),
        "end marker"
    );
    assert!(!read(&out.join("with_vsa/normal_force.svg")).contains("run ended"));
    // Each case has the commands that re-run it and export its vehicle.
    for (i, name) in ["without_vsa", "with_vsa"].iter().enumerate() {
        assert!(html.contains(&format!(
            "pushrod case {} {i} --out {}/case_{i}",
            out.display(),
            out.display()
        )));
        assert!(html.contains(&format!("--export {name}.json")));
    }
    // `pushrod report` renders the same page again from the stored results.
    std::fs::remove_file(out.join("report.html")).unwrap();
    dir.command().arg("report").arg(&out).run_ok();
    assert_eq!(read(&out.join("report.html")), html);
}

#[test]
fn track_figures_and_the_switching_vsa_stiffness_are_in_the_simulate_report() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/base");
    let spec = json!({
        "schema_version": 1, "name": "track", "kind": "simulate",
        "vehicle": base.join("peugeot307_iso3888_2.json").display().to_string(),
        "cases": [{"name": "iso_track", "set": {}}]
    });
    let (_dir, out) = run_spec(&spec);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "track");
    for title in [
        "Top view of the track: iso track",
        "Steer along the track: iso track",
        "Lateral acceleration along the track: iso track",
        "Wheel loads along the track: iso track",
    ] {
        assert!(html.contains(title), "{title}");
    }
    for f in ["track.svg", "track_wheel_loads.svg", "wheel_loads.svg"] {
        assert_eq!(check_charts(&read(&out.join("iso_track").join(f)), f), 1);
    }
    let spec = json!({
        "schema_version": 1, "name": "switching", "kind": "simulate",
        "vehicle": base.join("peugeot307_switching.json").display().to_string(),
        "cases": [{"name": "switching", "set": {}}, {"name": "fixed",
         "set": {"/vsa/schedule": "fixed", "/vsa/lever_position_m": 0.1}}]
    });
    let (_dir, out) = run_spec(&spec);
    let svg = read(&out.join("switching/vsa_stiffness.svg"));
    assert_eq!(check_charts(&svg, "vsa_stiffness.svg"), 1);
    assert!(svg.contains("VSA stiffness (switching schedule): switching"));
    assert!(
        !out.join("fixed/vsa_stiffness.svg").exists(),
        "a fixed VSA has no schedule"
    );
    assert!(read(&out.join("report.html")).contains("VSA stiffness (switching schedule)"));
}

#[test]
fn min_vsa_rows_say_what_limits_them_and_the_chart_says_what_was_found() {
    let spec = json!({
        "schema_version": 1, "name": "limits", "kind": "min_vsa", "vehicle": vehicle(),
        "variables": [
            {"name": "vsa", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000},
            {"name": "spring", "path": "/spring/rate_n_per_m", "values": [20000, 30000, 60000]}
        ],
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"],
        "search": {"metric": "wheel_lift_margin", "target": 0.0, "presample": 5, "tolerance": 1e-3}
    });
    let (_dir, out) = run_spec(&spec);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "min_vsa");
    assert!(check_charts(&html, "min_vsa") >= 2);
    assert!(check_titled_markers(&html, "min_vsa") >= 3);
    let csv = read(&out.join("min_vsa.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let mut found = 0;
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let (status, limit) = (cells[col("status")], cells[col("limited_by")]);
        let at = cells[col("metric_at_answer")].parse::<f64>().unwrap();
        if status == "found" {
            found += 1;
            assert!(!limit.is_empty(), "a found answer has a limit: {line}");
            // The row's limit, in words, and the margin at the answer.
            let row = format!(
                "<td>{}</td><td class=\"num\">{}</td>",
                pushrod::report::labels::limited_by(limit),
                pushrod::report::labels::num(at)
            );
            assert!(html.contains(&row), "{row}");
        }
    }
    assert_eq!(found, 2, "{csv}");
    // Soft springs end in the linkage toggle: the chart title says so, not "lift threshold".
    assert!(html.contains("linkage toggle (travel_limit)"));
    let titles = texts(&html, "title").join(" ");
    assert!(
        titles.contains(
            "Least vsa for wheel lift margin ≥ 0: the edge of the linkage-toggle (travel_limit) \
             region, not a lift threshold"
        ),
        "the chart is titled by what was found: {titles}"
    );
    assert!(html.contains("nothing (met at the minimum)"));
}

/// A two-objective study of the closed-form test objective (ZDT1) over (a, b).
fn analytic(name: &str, kind: &str) -> serde_json::Value {
    json!({
        "schema_version": 1, "name": name, "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"a": 0.0, "b": 0.0}, "kind": kind,
        "variables": [
            {"name": "a", "path": "/a", "min": 0, "max": 1},
            {"name": "b", "path": "/b", "min": 0, "max": 1}
        ],
        "objectives": [{"metric": "f1", "sense": "minimize"}, {"metric": "f2", "sense": "minimize"}]
    })
}

#[test]
fn a_large_pareto_chart_keeps_the_whole_front_and_thins_the_rest() {
    assert_eq!(pushrod::report::study::thinned(10, 4), vec![0, 3, 6, 9]);
    assert_eq!(pushrod::report::study::thinned(3, 4), vec![0, 1, 2]);
    let cases = 12_000;
    let mut spec = analytic("big", "sweep");
    spec["sampling"] = json!({"method": "lhs", "samples": cases, "seed": 3});
    let (_dir, out) = run_spec(&spec);
    let svg = read(&out.join("pareto.svg"));
    let report: serde_json::Value = serde_json::from_str(&read(&out.join("report.json"))).unwrap();
    let front = report["pareto"]["front"].as_array().unwrap();
    assert!(!front.is_empty());
    for case in front {
        assert!(
            svg.contains(&format!("<title>case {case}: ok;")),
            "front case {case}"
        );
    }
    let plotted = svg.matches("<title>").count();
    let max = pushrod::report::study::MAX_PLOTTED_OFF_FRONT;
    assert!(
        plotted <= front.len() + max && plotted > max / 2,
        "{plotted} points for a front of {}",
        front.len()
    );
    assert!(svg.len() < 2_000_000, "pareto.svg is {} bytes", svg.len());
    let html = read(&out.join("report.html"));
    let ok = report["counts_by_status"]["ok"].as_u64().unwrap() as usize;
    let off = ok - front.len();
    assert!(
        html.contains(&format!(
            "of the {off} designs off it (every {}-th in case order",
            off.div_ceil(max)
        )),
        "the caption states the thinning"
    );
    assert!(
        html.len() < 3_000_000,
        "report.html is {} bytes",
        html.len()
    );
}

#[test]
fn nsga2_and_analytic_simulate_studies_also_answer_first() {
    let mut nsga2 = analytic("nsga", "pareto");
    nsga2["search"] = json!({"method": "nsga2", "population": 8, "generations": 3, "seed": 2});
    let (_dir, out) = run_spec(&nsga2);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "nsga2");
    assert!(check_charts(&html, "nsga2") == 2, "front and convergence");
    assert!(check_titled_markers(&html, "nsga2") >= 8 + 3);
    let named = json!({
        "schema_version": 1, "name": "named", "objective": {"analytic_test": {"delay_ms": 0}},
        "vehicle": {"a": 0.5, "b": 0.5}, "kind": "simulate",
        "cases": [{"name": "first_case", "set": {}}, {"name": "second", "set": {"/a": 0.1}}]
    });
    let (_dir, out) = run_spec(&named);
    let html = read(&out.join("report.html"));
    check_answer_first(&html, "analytic simulate");
    assert!(html.contains("<td>1: second</td>") && html.contains("pushrod case "));
}
