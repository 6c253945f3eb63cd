//! Writing files: the one module through which library code writes (text, pretty JSON,
//! atomic replacement, folders). Every error names the path.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};

/// Write a text file.
pub fn write_text(path: &Path, contents: &str) -> Result<()> {
    std::fs::write(path, contents).map_err(|e| Error::io(path, e))
}

/// Write a value as pretty JSON with a final newline.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).expect("serialisable value");
    text.push('\n');
    write_text(path, &text)
}

/// Write `value` as pretty JSON to `path` through a temporary file and a rename, so a reader
/// never sees half a file (several shard processes may write the same snapshot); `tag` keeps
/// the temporary names of concurrent writers apart.
pub fn write_json_atomic(path: &Path, value: &impl Serialize, tag: &str) -> Result<()> {
    let tmp = path.with_extension(format!("json.tmp-{tag}-{}", std::process::id()));
    write_json(&tmp, value)?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Write a text file through a temporary file and a rename.
pub fn write_text_atomic(path: &Path, contents: &str, tag: &str) -> Result<()> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_os_string());
    let mut tmp_name = name;
    tmp_name.push(format!(".tmp-{tag}-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    write_text(&tmp, contents)?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Create a folder and its parents.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Remove a file or a folder with its contents; nothing when absent.
pub fn remove(path: &Path) -> Result<()> {
    let result = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else if path.exists() {
        std::fs::remove_file(path)
    } else {
        Ok(())
    };
    result.map_err(|e| Error::io(path, e))
}
