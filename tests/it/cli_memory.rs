//! Memory exhaustion is an exit code 2 with one line, not an abort (issue 13, point 4).

use std::io::Write;

use crate::common::cli::Dir;

/// A vehicle file within the input size limit whose parse needs far more memory than the
/// process may have (`ulimit -v`): 20 million array elements take 40 MB of text and about
/// 640 MB as JSON values. The allocator's backstop ends the run with exit code 2 and its
/// message; without it Rust aborts (SIGABRT, no exit code) with "memory allocation failed".
#[test]
fn an_allocation_that_cannot_succeed_exits_with_code_2_and_one_line() {
    let dir = Dir::new();
    let vehicle = dir.join("huge.json");
    let mut file = std::io::BufWriter::new(std::fs::File::create(&vehicle).unwrap());
    file.write_all(b"{\"schema_version\": 1, \"padding\": [0")
        .unwrap();
    for _ in 0..20_000_000 {
        file.write_all(b",0").unwrap();
    }
    file.write_all(b"]}\n").unwrap();
    file.flush().unwrap();
    drop(file);
    let stderr = dir
        .program("sh")
        .arg("-c")
        .arg(r#"ulimit -v 400000 && exec "$PUSHROD" simulate "$0" --out "$1""#)
        .arg(&vehicle)
        .arg(dir.join("out"))
        .run_refused();
    assert!(
        stderr.starts_with("pushrod: out of memory: an allocation of ")
            && stderr.lines().count() == 1,
        "{stderr}"
    );
    assert!(!dir.exists("out"), "nothing is written");
}
