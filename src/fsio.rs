//! Writing files: the one module through which library code writes (text, pretty JSON,
//! atomic replacement, folders). Every error names the path.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};

/// Refuse a path that is a symbolic link: outputs are never written through one (a link
/// planted in an output folder would redirect the write outside it).
pub fn refuse_symlink(path: &Path) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => Err(Error::Refused(format!(
            "{}: is a symbolic link; pushrod does not write through links in its output \
             folders",
            path.display()
        ))),
        _ => Ok(()),
    }
}

/// Write a text file (never through a symbolic link).
pub fn write_text(path: &Path, contents: &str) -> Result<()> {
    refuse_symlink(path)?;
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
    let tmp = temporary(path, tag);
    write_json(&tmp, value)?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// The temporary file beside `path` that an atomic write goes through: `NAME.tmp-TAG-PID`.
pub fn temporary(path: &Path, tag: &str) -> std::path::PathBuf {
    let mut name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_os_string());
    name.push(format!("{}{}", temporary_prefix(tag), std::process::id()));
    path.with_file_name(name)
}

/// What follows a file's name in the name of its temporary: `.tmp-TAG-`, then the writer's
/// process id.
fn temporary_prefix(tag: &str) -> String {
    format!(".tmp-{tag}-")
}

/// Remove the temporary files that interrupted atomic writes tagged `tag` of the files
/// `names` left in `dir` (of any process).
pub fn remove_temporaries(dir: &Path, names: &[&str], tag: &str) -> Result<()> {
    let prefix = temporary_prefix(tag);
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if names.iter().any(|f| {
            name.strip_prefix(f)
                .is_some_and(|rest| rest.starts_with(&prefix))
        }) {
            remove(&entry.path())?;
        }
    }
    Ok(())
}

/// Write a text file through a temporary file and a rename.
pub fn write_text_atomic(path: &Path, contents: &str, tag: &str) -> Result<()> {
    let tmp = temporary(path, tag);
    write_text(&tmp, contents)?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Create a folder and its parents (an existing folder must not be a symbolic link).
pub fn create_dir(path: &Path) -> Result<()> {
    refuse_symlink(path)?;
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Remove a file or a folder with its contents; nothing when absent. A symbolic link is
/// removed itself, never what it points to.
pub fn remove(path: &Path) -> Result<()> {
    use std::io::ErrorKind::{NotADirectory, NotFound};
    // One look at the entry itself (a link is not followed: it is a file here).
    let result = match std::fs::symlink_metadata(path) {
        Err(e) if matches!(e.kind(), NotFound | NotADirectory) => Ok(()),
        Err(e) => Err(e),
        Ok(entry) if entry.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
    };
    result.map_err(|e| Error::io(path, e))
}

/// A file written through a buffer into a temporary file beside `path` (never through a
/// symbolic link) and renamed onto `path` by [`AtomicFile::commit`], so a reader never sees
/// half a file; dropped without a commit, it removes the temporary file.
#[derive(Debug)]
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Start writing `path`; `tag` keeps the temporary names of concurrent writers apart.
    pub fn create(path: &Path, tag: &str) -> Result<AtomicFile> {
        refuse_symlink(path)?;
        let tmp = temporary(path, tag);
        refuse_symlink(&tmp)?;
        let file = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            file: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Append bytes; an error names the file.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        use std::io::Write;
        let file = self.file.as_mut().expect("an uncommitted file");
        file.write_all(bytes).map_err(|e| Error::io(&self.path, e))
    }

    /// Flush and rename the temporary file onto the path.
    pub fn commit(mut self) -> Result<()> {
        let file = self.file.take().expect("an uncommitted file");
        let result = match file.into_inner() {
            Ok(file) => {
                drop(file);
                std::fs::rename(&self.tmp, &self.path)
            }
            Err(e) => Err(e.into_error()),
        };
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result.map_err(|e| Error::io(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remove_takes_files_folders_and_links_but_never_what_a_link_points_to() {
        let tmp = tempfile::tempdir().unwrap();
        let at = |name: &str| tmp.path().join(name);
        std::fs::write(at("file"), "x").unwrap();
        std::fs::create_dir_all(at("folder/inside")).unwrap();
        std::fs::write(at("folder/inside/file"), "x").unwrap();
        std::fs::create_dir(at("kept")).unwrap();
        std::fs::write(at("kept/target"), "x").unwrap();
        std::os::unix::fs::symlink(at("kept/target"), at("file_link")).unwrap();
        std::os::unix::fs::symlink(at("kept"), at("folder_link")).unwrap();
        for name in ["file", "folder", "file_link", "folder_link"] {
            remove(&at(name)).unwrap();
            assert!(std::fs::symlink_metadata(at(name)).is_err(), "{name} left");
        }
        assert!(
            at("kept/target").is_file(),
            "a link's target is never removed"
        );
        // Nothing there, or a path through a file: nothing to do.
        remove(&at("absent")).unwrap();
        remove(&at("kept/target/below")).unwrap();
    }
}
