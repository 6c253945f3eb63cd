//! The harness of the tests that run the `pushrod` binary, after ripgrep's `tests/util.rs`.
//!
//! A test makes a [`Dir`], its own temporary folder (removed when the test ends), writes its
//! inputs there ([`Dir::write`], [`Dir::write_json`], [`Dir::copy`]) and runs the binary in it
//! through a [`TestCommand`] ([`Dir::command`]; [`Dir::program`] for `sh`, `bash` or
//! `python3`, which find the binary in `$PUSHROD`). Each way to run it states what the test
//! expects of the exit:
//!
//! - [`TestCommand::run_ok`]: exit 0; returns standard output;
//! - [`TestCommand::run_with_code`]: that exit code; returns both streams;
//! - [`TestCommand::run_refused`]: refused as bad input, as the binary refuses everything:
//!   exit 2, nothing on standard output, one message on standard error (its first line and
//!   only its first begins `pushrod: `; a message listing several problems has one line for
//!   each), no panic, and nothing written into the test's folder: no file or link made,
//!   changed or removed, but for the empty lock file of a run folder it locked
//!   ([`TestCommand::may_write`] lifts that check where the folder changes all the same);
//! - [`TestCommand::run_ok_or_refused`]: one of the two;
//! - [`TestCommand::run_aborted`]: ended by `SIGABRT` (the store's abort switch);
//! - [`TestCommand::spawn`]: for a test that talks to the running process (reads its output
//!   as it comes, signals it); [`Running`] then checks the exit the same ways.
//!
//! When a check fails, the panic message holds what it takes to see why: the check, the full
//! command line, its working folder, a listing of the test's folder, the exit status,
//! standard output and standard error.

use std::ffi::OsStr;
use std::fmt::Write as _;
use std::hash::{Hash, Hasher};
use std::io::Write as _;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, ExitStatus, Output, Stdio};

use serde_json::Value;

use super::root;

/// The binary under test.
pub const PUSHROD: &str = env!("CARGO_BIN_EXE_pushrod");

/// Characters of each output stream and entries of the folder listing that a failure report
/// shows at most (a 10⁵-row CSV on standard output would bury the rest).
const REPORT_CHARS: usize = 8_000;
const REPORT_ENTRIES: usize = 200;

/// The signal `std::process::abort` ends a process with (6 on every Unix).
const SIGABRT: i32 = 6;

/// A test's own temporary folder, removed when it is dropped.
pub struct Dir {
    temp: tempfile::TempDir,
}

impl Dir {
    /// A new empty folder.
    pub fn new() -> Dir {
        Dir {
            temp: tempfile::tempdir().expect("a temporary folder"),
        }
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        self.temp.path()
    }

    /// `relative` inside the folder.
    pub fn join(&self, relative: impl AsRef<Path>) -> PathBuf {
        self.path().join(relative)
    }

    /// Whether `relative` exists inside the folder (a dangling symbolic link counts).
    pub fn exists(&self, relative: impl AsRef<Path>) -> bool {
        self.join(relative).symlink_metadata().is_ok()
    }

    /// Write `contents` to `relative` (its folders made as needed); its path.
    pub fn write(&self, relative: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap_or_else(|e| self.fail_on(parent, e));
        }
        std::fs::write(&path, contents).unwrap_or_else(|e| self.fail_on(&path, e));
        path
    }

    /// Write `value` as pretty-printed JSON to `relative`: a spec or a vehicle file; its path.
    pub fn write_json(&self, relative: impl AsRef<Path>, value: &Value) -> PathBuf {
        self.write(relative, serde_json::to_string_pretty(value).unwrap())
    }

    /// Copy the repository's file `from` (relative to the repository's root) into the
    /// folder under its own file name; its path here.
    pub fn copy(&self, from: &str) -> PathBuf {
        let source = root().join(from);
        let path = self.join(source.file_name().expect("a file name"));
        std::fs::copy(&source, &path).unwrap_or_else(|e| self.fail_on(&source, e));
        path
    }

    /// Make the folder `relative` (and its parents); its path.
    pub fn create_dir(&self, relative: impl AsRef<Path>) -> PathBuf {
        let path = self.join(relative);
        std::fs::create_dir_all(&path).unwrap_or_else(|e| self.fail_on(&path, e));
        path
    }

    /// The bytes of `relative`.
    pub fn read_bytes(&self, relative: impl AsRef<Path>) -> Vec<u8> {
        let path = self.join(relative);
        std::fs::read(&path).unwrap_or_else(|e| self.fail_on(&path, e))
    }

    /// The text of `relative`.
    pub fn read(&self, relative: impl AsRef<Path>) -> String {
        let path = self.join(relative);
        std::fs::read_to_string(&path).unwrap_or_else(|e| self.fail_on(&path, e))
    }

    /// The JSON document in `relative`.
    pub fn read_json(&self, relative: impl AsRef<Path>) -> Value {
        let path = self.join(relative);
        serde_json::from_str(&self.read(&path)).unwrap_or_else(|e| self.fail_on(&path, e))
    }

    /// The names directly in the folder, sorted.
    pub fn names(&self) -> Vec<String> {
        names_in(self.path())
    }

    /// The `pushrod` binary as a command to give arguments to, run in this folder.
    pub fn command(&self) -> TestCommand {
        self.test_command(Command::new(PUSHROD))
    }

    /// Another program (`sh`, `bash`, `python3`) run in this folder, with the binary under
    /// test in the environment variable `PUSHROD`.
    pub fn program(&self, program: impl AsRef<OsStr>) -> TestCommand {
        let mut command = Command::new(program);
        command.env("PUSHROD", PUSHROD);
        self.test_command(command)
    }

    fn test_command(&self, mut command: Command) -> TestCommand {
        command.current_dir(self.path());
        TestCommand {
            command,
            dir: self.path().to_path_buf(),
            stdin: None,
            may_write: false,
        }
    }

    fn fail_on(&self, path: &Path, error: impl std::fmt::Display) -> ! {
        panic!(
            "{}: {error}\n\ntest folder {}:\n{}",
            path.display(),
            self.path().display(),
            listing_text(self.path())
        )
    }
}

impl Default for Dir {
    fn default() -> Dir {
        Dir::new()
    }
}

/// A command of a test, run in the test's folder unless [`TestCommand::current_dir`] says
/// otherwise. Its builder methods are [`Command`]'s.
pub struct TestCommand {
    command: Command,
    /// The test's folder: listed in a failure report, and checked unchanged by
    /// [`TestCommand::run_refused`].
    dir: PathBuf,
    stdin: Option<Vec<u8>>,
    /// Set by [`TestCommand::may_write`].
    may_write: bool,
}

/// What a finished command wrote, as text.
#[derive(Debug)]
pub struct Outcome {
    pub stdout: String,
    pub stderr: String,
}

impl TestCommand {
    pub fn arg(&mut self, arg: impl AsRef<OsStr>) -> &mut TestCommand {
        self.command.arg(arg);
        self
    }

    pub fn args<S: AsRef<OsStr>>(&mut self, args: impl IntoIterator<Item = S>) -> &mut TestCommand {
        self.command.args(args);
        self
    }

    pub fn env(&mut self, key: impl AsRef<OsStr>, value: impl AsRef<OsStr>) -> &mut TestCommand {
        self.command.env(key, value);
        self
    }

    /// Run in `dir` instead of the test's folder (which is still the one listed and checked).
    pub fn current_dir(&mut self, dir: impl AsRef<Path>) -> &mut TestCommand {
        self.command.current_dir(dir);
        self
    }

    /// `bytes` on standard input (otherwise it is empty).
    pub fn stdin(&mut self, bytes: impl AsRef<[u8]>) -> &mut TestCommand {
        self.stdin = Some(bytes.as_ref().to_vec());
        self
    }

    /// Run, expecting nothing: whether it exited with code 0 (to probe for a tool).
    pub fn succeeds(&mut self) -> bool {
        self.output().status.success()
    }

    /// Run; it must exit with code 0. Its standard output.
    pub fn run_ok(&mut self) -> String {
        self.run_with_code(0).stdout
    }

    /// Run; it must exit with `code`. Both its streams.
    pub fn run_with_code(&mut self, code: i32) -> Outcome {
        let output = self.output();
        self.context().expect_code(code, &output)
    }

    /// Run; it must be refused as bad input (see the module doc). Its standard error, the
    /// whole message.
    pub fn run_refused(&mut self) -> String {
        let before = self.snapshot();
        let output = self.output();
        if output.status.code() != Some(2) {
            self.context()
                .fail("expected a refusal: exit code 2", &output);
        }
        self.refusal(&before, &output)
    }

    /// Run; it must either succeed (exit 0: `Ok` with its standard output) or be refused as
    /// [`TestCommand::run_refused`] checks (`Err` with its message).
    pub fn run_ok_or_refused(&mut self) -> Result<String, String> {
        let before = self.snapshot();
        let output = self.output();
        match output.status.code() {
            Some(0) => Ok(self.context().outcome(&output).stdout),
            Some(2) => Err(self.refusal(&before, &output)),
            _ => self
                .context()
                .fail("expected exit code 0 or a refusal (2)", &output),
        }
    }

    /// The test's folder may change while this command runs, and a refusal is then not
    /// checked to leave it as it was: another process writes into it, or the command is
    /// refused only after it has begun writing (a link met where a finished run's file goes).
    pub fn may_write(&mut self) -> &mut TestCommand {
        self.may_write = true;
        self
    }

    /// The refusal's message, once its output is checked (see the module doc).
    fn refusal(&self, before: &Option<Vec<Entry>>, output: &Output) -> String {
        let context = self.context();
        let Outcome { stdout, stderr } = context.outcome(output);
        let problem = if !stdout.is_empty() {
            Some("a refusal writes nothing on standard output".to_string())
        } else if !stderr.starts_with("pushrod: ") || !stderr.ends_with('\n') {
            Some("a refusal is a message on standard error that begins `pushrod: `".to_string())
        } else if stderr.lines().skip(1).any(|l| l.starts_with("pushrod: ")) {
            Some("a refusal is one message: only its first line begins `pushrod: `".to_string())
        } else if stderr.lines().any(str::is_empty) {
            Some("a refusal's message has no empty line".to_string())
        } else if stderr.contains("panicked") {
            Some("a refusal is no panic".to_string())
        } else {
            before.as_ref().and_then(|before| {
                changes(before, &snapshot(&self.dir)).map(|c| {
                    format!("a refused command writes nothing, but in the test folder it {c}")
                })
            })
        };
        if let Some(problem) = problem {
            context.fail(&problem, output);
        }
        stderr
    }

    /// The test's folder before the run, unless it may change.
    fn snapshot(&self) -> Option<Vec<Entry>> {
        (!self.may_write).then(|| snapshot(&self.dir))
    }

    /// Run; it must end by `SIGABRT`, as the store's abort switch
    /// (`pushrod::study::store::ABORT_AFTER_RECORDS`) ends it.
    pub fn run_aborted(&mut self) -> Outcome {
        let output = self.output();
        let context = self.context();
        if output.status.signal() != Some(SIGABRT) {
            context.fail("expected the process to abort (SIGABRT)", &output);
        }
        context.outcome(&output)
    }

    /// Start it with standard output and standard error piped, and standard input empty
    /// unless [`TestCommand::stdin`] gave bytes (written from a thread of their own, so a
    /// command that writes before it has read them all cannot block the test).
    pub fn spawn(&mut self) -> Running {
        let stdin = if self.stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        };
        let mut child = self
            .command
            .stdin(stdin)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{:?} does not start: {e}", self.command));
        if let (Some(bytes), Some(mut pipe)) = (self.stdin.clone(), child.stdin.take()) {
            // A command that stops before reading them all closes the pipe: no error here.
            std::thread::spawn(move || pipe.write_all(&bytes));
        }
        Running {
            child,
            context: self.context(),
        }
    }

    fn output(&mut self) -> Output {
        self.spawn().wait()
    }

    fn context(&self) -> Context {
        let cwd = self
            .command
            .get_current_dir()
            .map_or_else(|| "(inherited)".into(), |d| d.display().to_string());
        Context {
            command: format!("command: {:?}\n\ncwd: {cwd}", self.command),
            dir: self.dir.clone(),
        }
    }
}

/// A started command ([`TestCommand::spawn`]).
pub struct Running {
    child: Child,
    context: Context,
}

impl Running {
    /// The process id (to signal it).
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// Its standard output, to read as it comes; whatever is left unread is not in the
    /// finished command's [`Outcome`].
    pub fn take_stdout(&mut self) -> ChildStdout {
        self.child
            .stdout
            .take()
            .expect("standard output not taken before")
    }

    /// Wait; it must exit with code 0. Its standard output.
    pub fn wait_ok(self) -> String {
        self.wait_with_code(0).stdout
    }

    /// Wait; it must exit with `code`. Both its streams.
    pub fn wait_with_code(self, code: i32) -> Outcome {
        let context = self.context.clone();
        context.expect_code(code, &self.wait())
    }

    fn wait(self) -> Output {
        self.child
            .wait_with_output()
            .expect("the process is waited for")
    }
}

/// What a failure report names besides the output: the command line with its working
/// folder, and the test's folder.
#[derive(Clone)]
struct Context {
    command: String,
    dir: PathBuf,
}

impl Context {
    /// The outcome of a command that had to exit with `code`.
    fn expect_code(&self, code: i32, output: &Output) -> Outcome {
        if output.status.code() != Some(code) {
            self.fail(&format!("expected exit code {code}"), output);
        }
        self.outcome(output)
    }

    /// Both streams as text, which they must be.
    fn outcome(&self, output: &Output) -> Outcome {
        match (
            String::from_utf8(output.stdout.clone()),
            String::from_utf8(output.stderr.clone()),
        ) {
            (Ok(stdout), Ok(stderr)) => Outcome { stdout, stderr },
            _ => self.fail("expected UTF-8 output", output),
        }
    }

    /// Panic with `problem` and everything it takes to see why.
    fn fail(&self, problem: &str, output: &Output) -> ! {
        panic!(
            "\n\n==========\n{problem}\n\n{}\n\ntest folder {}:\n{}\n\nstatus: {}\n\n\
             stdout:\n{}\n\nstderr:\n{}\n==========\n",
            self.command,
            self.dir.display(),
            listing_text(&self.dir),
            describe_status(output.status),
            cut(&String::from_utf8_lossy(&output.stdout)),
            cut(&String::from_utf8_lossy(&output.stderr)),
        )
    }
}

fn describe_status(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exit code {code}"),
        (None, Some(signal)) => format!("ended by signal {signal}"),
        (None, None) => format!("{status}"),
    }
}

/// `text`, or its first [`REPORT_CHARS`] characters and how much was left out.
fn cut(text: &str) -> String {
    match text.char_indices().nth(REPORT_CHARS) {
        None => text.to_string(),
        Some((at, _)) => format!("{}\n… ({} more bytes)", &text[..at], text.len() - at),
    }
}

fn listing_text(dir: &Path) -> String {
    let mut entries = Vec::new();
    list(dir, Path::new(""), &mut entries);
    let mut text = String::new();
    for entry in entries.iter().take(REPORT_ENTRIES) {
        let _ = writeln!(text, "  {}", entry.line);
    }
    if entries.len() > REPORT_ENTRIES {
        let _ = writeln!(text, "  … ({} more)", entries.len() - REPORT_ENTRIES);
    }
    if entries.is_empty() {
        text.push_str("  (empty)\n");
    }
    text
}

/// One entry of a folder's listing: its path relative to the folder, its line in a listing,
/// and what a write would change (a hash of a file's bytes or a link's target).
struct Entry {
    path: String,
    line: String,
    state: u64,
}

impl Entry {
    /// The empty lock file a command leaves in a run folder it locked
    /// (`pushrod::study::session::lock_folder`; a shard's is `shards/NAME.lock`).
    fn is_lock(&self) -> bool {
        self.path.ends_with(".lock") && self.line.ends_with(" (0 bytes)")
    }
}

/// The entries under `dir/at`, depth first in name order.
fn list(dir: &Path, at: &Path, entries: &mut Vec<Entry>) {
    for name in names_in(&dir.join(at)) {
        let relative = at.join(&name);
        let path = dir.join(&relative);
        let Ok(meta) = path.symlink_metadata() else {
            continue;
        };
        let shown = relative.display().to_string();
        let mut hasher = std::hash::DefaultHasher::new();
        let line = if meta.is_symlink() {
            let target = std::fs::read_link(&path).unwrap_or_default();
            target.hash(&mut hasher);
            format!("{shown} -> {}", target.display())
        } else if meta.is_dir() {
            format!("{shown}/")
        } else {
            std::fs::read(&path).unwrap_or_default().hash(&mut hasher);
            format!("{shown} ({} bytes)", meta.len())
        };
        entries.push(Entry {
            path: shown,
            line,
            state: hasher.finish(),
        });
        if meta.is_dir() {
            list(dir, &relative, entries);
        }
    }
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Every entry under `dir`.
fn snapshot(dir: &Path) -> Vec<Entry> {
    let mut entries = Vec::new();
    list(dir, Path::new(""), &mut entries);
    entries
}

/// What differs between two snapshots of a folder, in words, or `None`: an entry made (but
/// a lock file), changed (a file's bytes, a link's target) or removed.
fn changes(before: &[Entry], after: &[Entry]) -> Option<String> {
    let mut said = Vec::new();
    for e in after {
        match before.iter().find(|b| b.path == e.path) {
            None if e.is_lock() => {}
            None => said.push(format!("made {}", e.line)),
            Some(b) if b.state != e.state => said.push(format!("changed {}", e.line)),
            Some(_) => {}
        }
    }
    for b in before {
        if !after.iter().any(|e| e.path == b.path) {
            said.push(format!("removed {}", b.line));
        }
    }
    (!said.is_empty()).then(|| said.join(", "))
}
