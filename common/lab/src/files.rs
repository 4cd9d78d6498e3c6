//! Writing output files atomically: the contents go to a temporary file in the target's
//! directory, which is then renamed over the target, so a failure never leaves a partial file.
//! [`FileError`] is the lab's error for a file that cannot be read or written, [`SerialiseError`]
//! for contents that cannot be written as JSON.

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// A file that cannot be read, written or created: its path, what failed, and the system's
/// reason (the error's source).
#[derive(Debug, Error)]
#[error("{}: {what}", path.display())]
pub struct FileError {
    /// The file (or directory).
    pub path: PathBuf,
    /// What failed (`cannot read`, `cannot write`, …).
    pub what: String,
    /// The system's reason.
    #[source]
    pub source: std::io::Error,
}

impl FileError {
    /// `path`: `what`, because of `source`.
    pub fn new(path: &Path, what: impl Into<String>, source: std::io::Error) -> FileError {
        FileError {
            path: path.to_path_buf(),
            what: what.into(),
            source,
        }
    }

    /// A closure for `map_err` on an I/O result about `path`.
    pub fn at<'a>(path: &'a Path, what: &'a str) -> impl FnOnce(std::io::Error) -> FileError + 'a {
        move |source| FileError::new(path, what, source)
    }
}

/// A value that cannot be written as JSON: what it is, and serde's reason (the error's source).
#[derive(Debug, Error)]
#[error("cannot serialise {what}")]
pub struct SerialiseError {
    /// What was being serialised (`the summary`, `morphology bender for its hash`, …).
    pub what: String,
    /// serde's reason.
    #[source]
    pub source: serde_json::Error,
}

impl SerialiseError {
    /// A closure for `map_err` on a serde_json result about `what`.
    pub fn of(what: impl Into<String>) -> impl FnOnce(serde_json::Error) -> SerialiseError {
        move |source| SerialiseError {
            what: what.into(),
            source,
        }
    }
}

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), FileError> {
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".bha-partial-");
    // The finished file gets the mode of any newly created file (0666 less the umask), not the
    // temporary file's private 0600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut temp = builder.tempfile_in(dir).map_err(|e| {
        FileError::new(
            path,
            format!("cannot create a temporary file in {}", dir.display()),
            e,
        )
    })?;
    temp.write_all(contents)
        .and_then(|()| temp.as_file().sync_all())
        .map_err(FileError::at(path, "cannot write"))?;
    temp.persist(path)
        .map_err(|e| FileError::new(path, "cannot rename the finished file into place", e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_file_has_the_contents_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out.txt"]);
    }

    #[cfg(unix)]
    #[test]
    fn a_written_file_gets_the_mode_of_a_newly_created_file_not_0600() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        let atomic = dir.path().join("atomic");
        write_atomic(&atomic, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&atomic), mode(&plain), "0666 less the umask");
    }
}
