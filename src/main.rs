//! The `pushrod` command: parse arguments, run, map the result to an exit code.

use std::process::ExitCode;

fn main() -> ExitCode {
    match pushrod::cli::run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("pushrod: {error}");
            ExitCode::from(2)
        }
    }
}
