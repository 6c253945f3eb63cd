//! `pushrod eval` as optimisers call it: points files as pandas, spreadsheets and shells
//! write them, invalid designs as rows, malformed files refused naming line and column.

use std::path::{Path, PathBuf};

use crate::common::cli::{Dir, TestCommand};
use crate::common::root;
use serde_json::json;

/// A test folder with the analytic sweep of tests/data (variables spring, vsa, rocker).
fn analytic() -> (Dir, PathBuf) {
    let dir = Dir::new();
    dir.copy("tests/data/vehicle_small.json");
    let spec = dir.copy("tests/data/sweep.json");
    (dir, spec)
}

/// `pushrod eval SPEC --points POINTS extra…` in the test folder.
fn eval(dir: &Dir, spec: &Path, points: &str, extra: &[&str]) -> TestCommand {
    let mut command = dir.command();
    command
        .arg("eval")
        .arg(spec)
        .args(["--points", points])
        .args(extra);
    command
}

/// [`eval`] of `content` written as `points.csv`.
fn eval_file(dir: &Dir, spec: &Path, content: &[u8], extra: &[&str]) -> TestCommand {
    dir.write("points.csv", content);
    eval(dir, spec, "points.csv", extra)
}

/// Refused, with each of `lines` in the message.
fn assert_refusal_names(command: &mut TestCommand, lines: &[&str]) {
    let stderr = command.run_refused();
    for line in lines {
        assert!(stderr.contains(line), "expected '{line}' in '{stderr}'");
    }
}

const HEADER: &str = "case,spring [N/m],vsa [N/m],rocker [m],f1 [1],f2 [1],g [1],status,reason";

#[test]
fn rows_echo_the_inputs_in_file_order_with_units_or_plain() {
    let (dir, spec) = analytic();
    let out = eval_file(
        &dir,
        &spec,
        b"rocker,spring,vsa\n0.34,20000,0\n0.36,35000,20000\n0.38,80000,40000\n",
        &[],
    )
    .run_with_code(0);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines[0], HEADER);
    assert_eq!(lines[1], "0,20000,0,0.34,0,1,1,ok,");
    // Row 1: x = (0.25, 0.5, ≈0.5) → g = 1 + 9·mean(x2, x3), f2 = g·(1 − √(f1/g)).
    let x3 = (0.36 - 0.34) / (0.38 - 0.34);
    let g = 1.0 + 9.0 * (0.5 + x3) / 2.0;
    let f2 = g * (1.0 - (0.25f64 / g).sqrt());
    assert_eq!(lines[2], format!("1,35000,20000,0.36,0.25,{f2},{g},ok,"));
    assert!(
        lines[3].starts_with("2,80000,40000,0.38,,,,failed,analytic_test"),
        "{}",
        lines[3]
    );
    assert_eq!(lines.len(), 4);
    assert!(out.stderr.is_empty(), "{}", out.stderr);

    let stdout = eval_file(
        &dir,
        &spec,
        b"rocker,spring,vsa\n0.34,20000,0\n",
        &["--plain-headers"],
    )
    .run_ok();
    assert_eq!(
        stdout.lines().next().unwrap(),
        "case,spring,vsa,rocker,f1,f2,g,status,reason"
    );
}

#[test]
fn bom_quoted_headers_index_column_crlf_and_stdin_are_read() {
    let (dir, spec) = analytic();
    let expected = "0,20000,0,0.34,0,1,1,ok,";
    let inputs: [(&str, &[u8]); 5] = [
        ("bom", b"\xef\xbb\xbfrocker,spring,vsa\n0.34,20000,0\n"),
        (
            "quoted",
            b"\"rocker\",\"spring\",\"vsa\"\n\"0.34\",20000,0\n",
        ),
        ("pandas index", b",spring,vsa,rocker\n0,20000,0,0.34\n"),
        ("crlf", b"rocker,spring,vsa\r\n0.34,20000,0\r\n\r\n"),
        (
            "units",
            b"spring [N/m],vsa [N/m],rocker [m]\n20000,0,0.34\n",
        ),
    ];
    for (what, content) in inputs {
        let stdout = eval_file(&dir, &spec, content, &[]).run_ok();
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(lines, [HEADER, expected], "{what}");
    }
    // `-` reads standard input; pandas' default to_csv with BOM and CRLF at once.
    let stdout = eval(&dir, &spec, "-", &[])
        .stdin(b"\xef\xbb\xbf,rocker,spring,vsa\r\n7,0.34,20000,0\r\n")
        .run_ok();
    assert_eq!(stdout.lines().collect::<Vec<_>>(), [HEADER, expected]);
}

#[test]
fn malformed_files_are_refused_naming_line_and_column() {
    let (dir, spec) = analytic();
    let cases: [(&[u8], &[&str]); 4] = [
        (
            b"spring,vsa\n1,2\n",
            &["points.csv: line 1: expected a column named 'rocker', found none"],
        ),
        (
            b"spring,vsa,rocker,sprng\n1,2,3,4\n",
            &[
                "points.csv: line 1, column 4: expected a variable name, found 'sprng'; did you mean 'spring'?",
            ],
        ),
        (
            b"spring,vsa,rocker,spring\n1,2,3,4\n",
            &[
                "points.csv: line 1, column 4: expected each variable once, found 'spring' as columns 1 and 4",
            ],
        ),
        (
            b"spring,vsa,rocker\n20000,0,0.34\n20000,x,0.34\n1,2\n",
            &[
                "points.csv: line 3, column 2 (vsa): expected a finite number, found 'x'",
                "points.csv: line 4: expected 3 fields (as many as the header), found 2",
            ],
        ),
    ];
    for (content, lines) in cases {
        assert_refusal_names(&mut eval_file(&dir, &spec, content, &[]), lines);
    }
    assert_refusal_names(
        eval(&dir, &spec, "-", &[]).stdin(b""),
        &["<stdin>: line 1: expected a header naming the variables, found an empty file"],
    );
}

#[test]
fn points_outside_the_bounds_are_evaluated_with_one_warning_per_variable() {
    let (dir, spec) = analytic();
    let out = eval_file(
        &dir,
        &spec,
        b"rocker,spring,vsa\n0.30,20000,0\n0.40,20000,0\n0.35,20000,0\n",
        &[],
    )
    .run_with_code(0);
    assert_eq!(out.stdout.lines().count(), 4);
    assert_eq!(
        out.stderr,
        "pushrod: warning: points.csv: column 'rocker': 2 of 3 points outside the variable's \
         bounds [0.34, 0.38] (evaluated all the same)\n"
    );
}

/// The paper vehicle's spring and VSA rates, as the examples' spec asks.
fn vehicle_spec(dir: &Dir) -> PathBuf {
    let spec = json!({
        "schema_version": 1,
        "name": "eval_vehicle",
        "vehicle": root().join("studies/base/peugeot307_paper.json"),
        "kind": "sweep",
        "variables": [
            {"name": "spring", "path": "/spring/rate_n_per_m", "min": 20000, "max": 80000},
            {"name": "vsa", "path": "/vsa/spring_rate_n_per_m", "min": 0, "max": 60000}
        ],
        "sampling": {"method": "grid", "counts": {"spring": 2, "vsa": 2}},
        "metrics": ["wheel_lift_margin", "ride_frequency_hz"]
    });
    dir.write_json("vehicle_spec.json", &spec)
}

#[test]
fn a_non_physical_point_is_an_invalid_row_and_the_others_are_evaluated() {
    let dir = Dir::new();
    let spec = vehicle_spec(&dir);
    let out = eval_file(
        &dir,
        &spec,
        b"spring,vsa\n40000,20000\n-5000,20000\n60000,0\n",
        &["--threads", "2"],
    )
    .run_with_code(0);
    let stdout = &out.stdout;
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "case,spring [N/m],vsa [N/m],wheel_lift_margin [1],ride_frequency_hz [Hz],status,reason"
    );
    assert_eq!(lines.len(), 4, "{stdout}");
    assert!(lines[1].starts_with("0,40000,20000,"), "{}", lines[1]);
    assert!(!lines[1].contains("invalid"), "{}", lines[1]);
    assert_eq!(
        lines[2],
        "1,-5000,20000,,,invalid,\"/spring/rate_n_per_m: expected a value ≥ 0, found -5000\""
    );
    assert!(lines[3].starts_with("2,60000,0,"), "{}", lines[3]);
    // Warned as out of bounds too (the bound is the sampling range, not physics).
    assert!(
        out.stderr.contains("column 'spring': 1 of 3 points"),
        "{}",
        out.stderr
    );
    let cells: Vec<&str> = lines[1].split(',').collect();
    let margin: f64 = cells[3].parse().unwrap();
    let frequency: f64 = cells[4].parse().unwrap();
    assert!(margin.is_finite() && frequency > 0.5, "{}", lines[1]);
}

/// More points than one evaluation block (1024): every row comes back once, in file order,
/// with its own inputs and f1 = (spring − 20000)/60000, or failed where that exceeds 0.9 (the
/// analytic objective's failure region) — across the block boundaries too.
#[test]
fn points_beyond_one_block_come_back_in_file_order() {
    let (dir, spec) = analytic();
    let n = 2500;
    let mut points = String::from("spring,vsa,rocker\n");
    for i in 0..n {
        points.push_str(&format!("{},20000,0.36\n", 20000 + 24 * i));
    }
    let stdout = eval_file(&dir, &spec, points.as_bytes(), &[]).run_ok();
    let rows: Vec<&str> = stdout.lines().skip(1).collect();
    assert_eq!(rows.len(), n);
    for (i, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[0], i.to_string(), "{row}");
        assert_eq!(cells[1], (20000 + 24 * i).to_string(), "{row}");
        let x1 = (24 * i) as f64 / 60000.0;
        if x1 > 0.9 {
            assert_eq!(cells[7], "failed", "{row}");
        } else {
            let f1: f64 = cells[4].parse().unwrap();
            assert!((f1 - x1).abs() < 1e-12 && cells[7] == "ok", "{row}");
        }
    }
}

/// A reader that stops reading (`| head`) ends the evaluation quietly: exit code 0, no
/// message, instead of evaluating the rest and failing on the closed pipe.
#[test]
fn a_closed_output_stops_the_evaluation_quietly() {
    let (dir, spec) = analytic();
    let mut points = String::from("spring,vsa,rocker\n");
    for i in 0..5000 {
        points.push_str(&format!("{},20000,0.36\n", 20000 + 12 * i));
    }
    let mut child = eval_file(&dir, &spec, points.as_bytes(), &[]).spawn();
    let mut stdout = child.take_stdout();
    let mut first = [0u8; 64];
    std::io::Read::read_exact(&mut stdout, &mut first).unwrap();
    drop(stdout);
    let out = child.wait_with_code(0);
    assert!(out.stderr.is_empty(), "{}", out.stderr);
}

/// Rows stream: each is on the output as soon as it is done, not at the end (the output is
/// buffered, and flushed whenever the next row is not ready). Four points of 500 ms each on
/// one thread: the first row is read about 1.5 s before the output ends (at least 0.7 s:
/// it would be 0 if the rows came out at the end, and a slower machine only widens it).
#[test]
fn each_row_is_on_the_output_while_later_points_are_evaluated() {
    use std::io::BufRead;
    let (dir, spec) = analytic();
    let mut doc = dir.read_json("sweep.json");
    doc["objective"] = json!({"analytic_test": {"delay_ms": 500}});
    dir.write("sweep.json", doc.to_string());
    let points = "spring,vsa,rocker\n30000,0,0.35\n40000,0,0.35\n50000,0,0.35\n60000,0,0.35\n";
    let mut child = eval_file(&dir, &spec, points.as_bytes(), &["--threads", "1"]).spawn();
    let mut lines = std::io::BufReader::new(child.take_stdout()).lines();
    assert_eq!(lines.next().unwrap().unwrap(), HEADER);
    let first = lines.next().unwrap().unwrap();
    let first_at = std::time::Instant::now();
    assert!(first.starts_with("0,30000,"), "{first}");
    let rest: Vec<String> = lines.map(Result::unwrap).collect();
    let before_end = first_at.elapsed();
    assert_eq!(rest.len(), 3, "{rest:?}");
    child.wait_ok();
    assert!(
        before_end >= std::time::Duration::from_millis(700),
        "the first row came {before_end:?} before the end: held back, not streamed"
    );
}
