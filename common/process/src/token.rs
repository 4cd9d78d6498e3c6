//! The shared token read from a file (`--token-file`, `BHA_TOKEN_FILE`), the same way by both
//! binaries, so that a batch system can hand it over without putting it on a command line that
//! `ps` shows or in the environment of every process of a job.

use std::path::{Path, PathBuf};

/// Why a token file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TokenFileError {
    /// The file cannot be read.
    #[error("{}: cannot read the token file: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What reading it said (in the message, not a separate cause).
        error: std::io::Error,
    },
    /// The file holds no token.
    #[error("{}: the token file is empty", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file holds more than one line.
    #[error(
        "{}: the token file must hold the token on one line (it has {lines})",
        path.display()
    )]
    Lines {
        /// The file.
        path: PathBuf,
        /// Non-empty lines found.
        lines: usize,
    },
}

/// Reads the token in `path`: its one line, without the line ending and surrounding
/// whitespace (`echo "$token" > file` is fine). A file that others may read is used but
/// warned about, since anyone who can read it can join the run.
pub fn read_token_file(path: &Path) -> Result<String, TokenFileError> {
    let text = std::fs::read_to_string(path).map_err(|error| TokenFileError::Read {
        path: path.into(),
        error,
    })?;
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let token = match lines.as_slice() {
        [] => return Err(TokenFileError::Empty { path: path.into() }),
        [one] => (*one).to_string(),
        more => {
            return Err(TokenFileError::Lines {
                path: path.into(),
                lines: more.len(),
            })
        }
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        if let Ok(meta) = std::fs::metadata(path) {
            let mode = meta.permissions().mode() & 0o777;
            if mode & 0o077 != 0 {
                tracing::warn!(
                    "{}: the token file has mode {mode:03o}, so other users may read it: \
                     chmod 600 it",
                    path.display()
                );
            }
        }
    }
    Ok(token)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("token");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn the_token_is_the_one_line_without_its_ending() {
        for text in ["s3cret", "s3cret\n", "  s3cret \r\n\n"] {
            let (_dir, path) = file(text);
            assert_eq!(read_token_file(&path).unwrap(), "s3cret", "{text:?}");
        }
    }

    #[test]
    fn an_empty_a_missing_and_a_two_line_file_are_refused_by_name() {
        let (_dir, empty) = file(" \n");
        let err = read_token_file(&empty).unwrap_err().to_string();
        assert!(err.contains("is empty") && err.contains(&empty.display().to_string()));

        let missing = empty.with_file_name("nowhere");
        let err = read_token_file(&missing).unwrap_err().to_string();
        assert!(
            err.contains("cannot read") && err.contains("nowhere"),
            "{err}"
        );

        let (_dir, two) = file("a\nb\n");
        let err = read_token_file(&two).unwrap_err().to_string();
        assert!(err.contains("one line (it has 2)"), "{err}");
    }
}
