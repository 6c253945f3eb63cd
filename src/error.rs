//! Crate-level error type.
//!
//! Errors are for bad input and broken invariants; physics outcomes (a singular pose, a
//! non-converged solve, a lifted wheel) are statuses inside results, never `Err`.
//!
//! Every input error names the file, the location inside it (a JSON pointer such as
//! `/vsa/springs`, a `.tir` line, or a command-line flag) and what was expected and found, on
//! one line. The binary maps every `Error` to exit code 2.

use std::fmt;
use std::path::{Path, PathBuf};

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// One problem with user input: where it is and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The file (or `<command line>`, `<inline>`) the problem is in.
    pub file: String,
    /// Where inside the file: a JSON pointer, `line N`, or a key name. May be empty.
    pub location: String,
    /// What was expected and what was found, as one sentence.
    pub message: String,
}

impl InputError {
    /// A new input error.
    pub fn new(
        file: impl Into<String>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self {
            file: file.into(),
            location: location.into(),
            message: message.into(),
        }
    }
}

/// The longest piece of an error line echoed from the input (a file name, a location, a
/// message quoting a value) \[characters\]: a 200 MB name gives a short line, not a 200 MB one.
pub const MAX_ECHO_CHARS: usize = 300;

/// `text`, cut to [`MAX_ECHO_CHARS`] characters with an ellipsis.
fn cut(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(MAX_ECHO_CHARS) {
        Some((i, _)) => format!("{}… (cut)", &text[..i]).into(),
        None => text.into(),
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (file, location, message) = (cut(&self.file), cut(&self.location), cut(&self.message));
        if location.is_empty() {
            write!(f, "{file}: {message}")
        } else {
            write!(f, "{file}: {location}: {message}")
        }
    }
}

/// The crate's error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// One invalid input.
    #[error("{0}")]
    Input(InputError),
    /// Several invalid inputs found by one validation pass (all are listed, one per line).
    #[error("{}", join_lines(.0))]
    Inputs(Vec<InputError>),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A command-line mistake that clap cannot catch (conflicting or out-of-range values).
    #[error("{0}")]
    Usage(String),
    /// The command would replace, remove or write through something it must not: a file or
    /// folder it did not write, a finished run without `--force`, a link, a folder another
    /// process holds (docs/formats.md, the run folder).
    #[error("{0}")]
    Refused(String),
    /// A run folder's stored results are missing, incomplete or of another study.
    #[error("{0}")]
    Store(String),
    /// A physics question the model cannot answer for this input (a pose out of the
    /// linkage's travel).
    #[error("{0}")]
    Physics(String),
    /// A broken invariant of the program itself (a bug to report).
    #[error("{0}")]
    Internal(String),
}

fn join_lines(errors: &[InputError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e)
    }
}

impl Error {
    /// An input error in one call.
    pub fn input(
        file: impl Into<String>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Input(InputError::new(file, location, message))
    }

    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    /// Several input errors; a single one stays a plain [`Error::Input`].
    pub fn from_list(mut errors: Vec<InputError>) -> Self {
        if errors.len() == 1 {
            Error::Input(errors.remove(0))
        } else {
            Error::Inputs(errors)
        }
    }

    /// The input errors carried by this error (empty for the other kinds).
    pub fn input_errors(&self) -> Vec<InputError> {
        match self {
            Error::Input(e) => vec![e.clone()],
            Error::Inputs(list) => list.clone(),
            _ => Vec::new(),
        }
    }
}
