//! A run's files written as the run goes (`report::run::RunWriter`): the same files as from
//! the kept rows, a long run's charts drawn from a bounded sample, and a write that fails
//! leaving no folder that looks finished.

use std::path::Path;

use crate::common::cli::Dir;
use crate::common::*;
use pushrod::report::run::{MAX_CHART_ROWS, RunWriter, write_run};
use pushrod::vehicle::run::Recorder;
use serde_json::json;

/// A chart's subtitle, its wrapped lines joined by spaces.
fn subtitle(svg: &str) -> String {
    let lines: Vec<&str> = svg
        .split(r#"<text class="subtitle""#)
        .skip(1)
        .filter_map(|t| t.split('>').nth(1)?.split('<').next())
        .collect();
    lines.join(" ")
}

/// The files of a folder, sorted, with their contents.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut list: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    list.sort();
    list
}

/// Streaming a run and writing it from all of its rows give the same files, byte for byte:
/// for the paper vehicle, and for a driven track (track.csv and the track charts) that ends
/// early.
#[test]
fn streamed_files_equal_the_files_written_from_the_rows() {
    for (vehicle, charts) in [
        ("studies/base/peugeot307_paper.json", 6),
        ("studies/base/peugeot307_iso3888_2.json", 11),
    ] {
        let model = pushrod::vehicle::VehicleModel::load(&root().join(vehicle)).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let (streamed, kept) = (tmp.path().join("a/run"), tmp.path().join("b/run"));
        let mut writer = RunWriter::create(&streamed, &model, 10, 1).unwrap();
        let outcome = pushrod::vehicle::run(&model, &mut writer);
        writer.finish(&outcome, &[]).unwrap();
        let mut recorder = Recorder::default();
        let again = pushrod::vehicle::run(&model, &mut recorder);
        write_run(&kept, &model, &again, &recorder.rows).unwrap();
        let (a, b) = (files(&streamed), files(&kept));
        let names: Vec<&str> = a.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names.iter().filter(|n| n.ends_with(".svg")).count(),
            charts,
            "{vehicle}: {names:?}"
        );
        assert!(names.contains(&"timeseries.csv") && names.contains(&"metrics.json"));
        assert!(!names.iter().any(|n| n.contains(".tmp-")), "{names:?}");
        assert!(a == b, "{vehicle}: the streamed files differ");
        let lines = |name: &str| {
            let text = &a.iter().find(|f| f.0 == name).unwrap().1;
            text.iter().filter(|&&c| c == b'\n').count()
        };
        assert_eq!(
            lines("timeseries.csv"),
            recorder.rows.len() + 1,
            "{vehicle}"
        );
    }
}

/// A run longer than the charts keep: every row in timeseries.csv, the charts drawn from one
/// row in k (said in their subtitle) with a bounded number of points; memory is bounded by
/// the sample.
#[test]
fn a_long_run_streams_every_row_and_samples_its_charts() {
    let model = vehicle_with(&[
        ("/simulation/duration_s", json!(3500.0)),
        ("/simulation/dt_s", json!(0.05)),
    ]);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("long");
    let rows = 70_001;
    assert!(rows > MAX_CHART_ROWS);
    let mut writer = RunWriter::create(&dir, &model, rows, 1).unwrap();
    let outcome = pushrod::vehicle::run(&model, &mut writer);
    writer.finish(&outcome, &[]).unwrap();
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, rows + 1);
    let last_t = csv.lines().last().unwrap().split(',').next().unwrap();
    assert_eq!(last_t, "3500");
    let svg = std::fs::read_to_string(dir.join("normal_force.svg")).unwrap();
    let subtitle = subtitle(&svg);
    assert!(
        subtitle.ends_with("(charts drawn from 1 in 2 of the 70001 steps)"),
        "{subtitle}"
    );
    // Two series over 618 pixel columns: at most four points a column each.
    let points = svg.matches('L').count();
    assert!(points <= 2 * 4 * 619, "{points} points drawn");
    // The x axis ends at the last step: its tick labels reach 3500 s.
    assert!(
        svg.contains(">3500</text>") || svg.contains(">3000</text>"),
        "{svg}"
    );
}

/// A write that fails (here the rename of timeseries.csv onto a folder of that name) is an
/// error naming the file, and leaves no metrics.json (the last file of a finished run) and
/// no temporary file.
#[test]
fn a_failed_write_leaves_no_finished_looking_folder() {
    let model = pushrod::vehicle::VehicleModel::load(&paper_vehicle_path()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut writer = RunWriter::create(&dir, &model, 10, 1).unwrap();
    std::fs::create_dir_all(dir.join("timeseries.csv/in_the_way")).unwrap();
    let outcome = pushrod::vehicle::run(&model, &mut writer);
    let err = writer.finish(&outcome, &[]).unwrap_err().to_string();
    assert!(err.contains("timeseries.csv"), "{err}");
    let names: Vec<String> = files_and_folders(&dir);
    assert!(!names.iter().any(|n| n == "metrics.json"), "{names:?}");
    assert!(!names.iter().any(|n| n.contains(".tmp-")), "{names:?}");
    assert!(
        names.iter().any(|n| n == ".pushrod-run"),
        "--force may replace it"
    );
}

/// A write that fails in the middle of a run (here the file-size limit, `ulimit -f`, with
/// its signal ignored so the write returns `EFBIG` as on a full disk): one line naming the
/// file, exit 2, and no `metrics.json` or temporary file left; the rest of the run is
/// computed without rows (`RunWriter::wants_rows`), and still ends.
#[test]
fn a_write_that_fails_mid_run_is_one_line_and_leaves_no_finished_folder() {
    let tmp = Dir::new();
    let dir = tmp.join("run");
    // 30 000 rows (≈ 16 MB of time series) against a limit of 500 KB.
    let stderr = tmp
        .program("sh")
        .arg("-c")
        .arg(r#"trap '' XFSZ; ulimit -f 1000; exec "$PUSHROD" simulate "$0" --set /simulation/duration_s=30 --out "$1""#)
        .arg(paper_vehicle_path())
        .arg(&dir)
        .run_with_code(2)
        .stderr;
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("timeseries.csv"), "{stderr}");
    let names = files_and_folders(&dir);
    assert!(!names.iter().any(|n| n == "metrics.json"), "{names:?}");
    assert!(!names.iter().any(|n| n.contains(".tmp-")), "{names:?}");
}

fn files_and_folders(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// `simulate --force` over a track run with a run without a track leaves none of the old
/// run's files behind, nor the temporary file of an interrupted run.
#[test]
fn force_replaces_every_file_of_the_earlier_run() {
    let tmp = Dir::new();
    let out = tmp.join("out");
    for vehicle in ["peugeot307_iso3888_2", "peugeot307_paper"] {
        tmp.command()
            .arg("simulate")
            .arg(root().join(format!("studies/base/{vehicle}.json")))
            .arg("--out")
            .arg(&out)
            .arg("--force")
            .run_ok();
        if vehicle == "peugeot307_iso3888_2" {
            // What an interrupted run leaves: its temporary file.
            std::fs::write(out.join("timeseries.csv.tmp-run-1"), "t_s\n0\n").unwrap();
        }
    }
    let mut names = files_and_folders(&out);
    names.sort();
    assert_eq!(
        names,
        [
            ".pushrod-run",
            "lateral_force.svg",
            "metrics.json",
            "normal_force.svg",
            "roll.svg",
            "slip_angle.svg",
            "steer.svg",
            "strut_length.svg",
            "timeseries.csv"
        ]
    );
}

/// `simulate --every K` writes the steps 0, K, 2K, … and the last, each line as the full run
/// writes it (`timeseries.csv` and a driven track's `track.csv`), and the same metrics (they
/// use every step); the charts say they show 1 step in K. `--every 0` is refused.
#[test]
fn every_k_writes_the_full_runs_lines_of_every_kth_step_and_the_last() {
    let tmp = Dir::new();
    let simulate = |vehicle: &str, out: &str, extra: &[&str]| {
        tmp.command()
            .arg("simulate")
            .arg(root().join(vehicle))
            .args(["--out", out])
            .args(extra)
            .run_ok();
        tmp.join(out)
    };
    let read = |dir: &Path, file: &str| std::fs::read_to_string(dir.join(file)).unwrap();
    let k = 9;
    for (vehicle, csv_files) in [
        (
            "studies/base/peugeot307_paper.json",
            &["timeseries.csv"][..],
        ),
        (
            "studies/base/peugeot307_iso3888_2.json",
            &["timeseries.csv", "track.csv"][..],
        ),
    ] {
        let full = simulate(vehicle, "full", &[]);
        let sparse = simulate(vehicle, "sparse", &["--every", &k.to_string()]);
        for file in csv_files {
            let all: Vec<String> = read(&full, file).lines().map(String::from).collect();
            let steps = all.len() - 1;
            assert!(
                !(steps - 1).is_multiple_of(k),
                "{vehicle}: the last step is not a K-th one"
            );
            let mut expected = vec![all[0].clone()];
            expected.extend((0..steps).step_by(k).map(|i| all[1 + i].clone()));
            expected.push(all[steps].clone());
            let written: Vec<String> = read(&sparse, file).lines().map(String::from).collect();
            assert_eq!(written, expected, "{vehicle}: {file}");
        }
        let metrics = |dir: &Path| -> serde_json::Value {
            serde_json::from_str(&read(dir, "metrics.json")).unwrap()
        };
        assert_eq!(metrics(&full), metrics(&sparse), "{vehicle}");
        let steps = read(&full, "timeseries.csv").lines().count() - 1;
        let subtitle = subtitle(&read(&sparse, "roll.svg"));
        assert!(
            subtitle.contains(&format!(
                "(charts drawn from 1 in {k} of the {steps} steps)"
            )),
            "{vehicle}: {subtitle}"
        );
        std::fs::remove_dir_all(full).unwrap();
        std::fs::remove_dir_all(sparse).unwrap();
    }
    let stderr = tmp
        .command()
        .arg("simulate")
        .arg(paper_vehicle_path())
        .args(["--every", "0", "--out", "none"])
        .run_refused();
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--every"), "{stderr}");
    assert!(!tmp.exists("none"));
}
