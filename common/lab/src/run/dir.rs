//! Paths and life cycle of a run directory.

use std::path::{Path, PathBuf};

use super::{DirInUse, RunError};

/// The files of one run directory (see the [module docs](super)).
#[derive(Clone, Debug)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// Prepares `root` for a new run: creates it if needed, and refuses a directory that is not
    /// empty (a finished or stopped run would be overwritten).
    pub fn create(root: &Path) -> Result<Self, RunError> {
        let dir = Self {
            root: root.to_path_buf(),
        };
        if root.exists() {
            if !root.is_dir() {
                return Err(RunError::DirInUse {
                    dir: root.into(),
                    problem: DirInUse::NotADirectory,
                });
            }
            let mut entries = std::fs::read_dir(root).map_err(|source| RunError::Io {
                path: root.into(),
                source,
            })?;
            if entries.next().is_some() {
                let problem = if dir.config().exists() {
                    DirInUse::HoldsARun
                } else {
                    DirInUse::NotEmpty
                };
                return Err(RunError::DirInUse {
                    dir: root.into(),
                    problem,
                });
            }
        } else {
            std::fs::create_dir_all(root).map_err(|source| RunError::Io {
                path: root.into(),
                source,
            })?;
        }
        Ok(dir)
    }

    /// Opens the run in `root` for `--resume`: it must hold a config and a checkpoint.
    pub fn open(root: &Path) -> Result<Self, RunError> {
        let dir = Self {
            root: root.to_path_buf(),
        };
        if !root.is_dir() {
            return Err(RunError::NotARun {
                dir: root.into(),
                problem: "no such directory".into(),
            });
        }
        for (file, what) in [
            (dir.config(), "config.toml"),
            (dir.checkpoint(), "checkpoint.json"),
            (dir.morphologies(), "morphologies.json"),
        ] {
            if !file.is_file() {
                return Err(RunError::NotARun {
                    dir: root.into(),
                    problem: format!("{what} is missing"),
                });
            }
        }
        Ok(dir)
    }

    /// The directory itself.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// `config.toml`: the resolved run config.
    pub fn config(&self) -> PathBuf {
        self.root.join("config.toml")
    }
    /// `morphologies.json`: the morphologies as loaded.
    pub fn morphologies(&self) -> PathBuf {
        self.root.join("morphologies.json")
    }
    /// `checkpoint.json`: the state after the last completed generation.
    pub fn checkpoint(&self) -> PathBuf {
        self.root.join("checkpoint.json")
    }
    /// `generations.csv`.
    pub fn generations_csv(&self) -> PathBuf {
        self.root.join("generations.csv")
    }
    /// `best_genome.json`.
    pub fn best_genome(&self) -> PathBuf {
        self.root.join("best_genome.json")
    }
    /// The best controller's phase offsets on one morphology; `name` is `None` for a run on a
    /// single morphology.
    pub fn best_offsets(&self, name: Option<&str>) -> PathBuf {
        match name {
            None => self.root.join("best_offsets.txt"),
            Some(n) => self.root.join(format!("best_offsets.{}.txt", file_stem(n))),
        }
    }
    /// The best controller on one morphology as .vxa; `name` as for [`RunDir::best_offsets`].
    pub fn best_vxa(&self, name: Option<&str>) -> PathBuf {
        match name {
            None => self.root.join("best.vxa"),
            Some(n) => self.root.join(format!("best.{}.vxa", file_stem(n))),
        }
    }
    /// `summary.json`, written when the run completes.
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.json")
    }
}

/// A morphology name made safe for a file name: letters, digits, `-` and `_` kept, anything
/// else (`:`, `/`, spaces) becomes `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn create_refuses_a_non_empty_directory_and_names_it() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("notes.txt"), "x").unwrap();
        let err = RunDir::create(tmp.path()).unwrap_err().to_string();
        assert!(err.contains("is not empty"), "{err}");
        assert!(err.contains(&tmp.path().display().to_string()), "{err}");
    }

    #[test]
    fn create_refuses_an_existing_run_and_suggests_resume() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("config.toml"), "x").unwrap();
        let err = RunDir::create(tmp.path()).unwrap_err();
        assert!(
            matches!(
                err,
                RunError::DirInUse {
                    problem: DirInUse::HoldsARun,
                    ..
                }
            ),
            "{err}"
        );
        // The library names no flag (each front end adds its own); it says what to do.
        let text = err.to_string();
        assert!(text.contains("resume it"), "{text}");
        assert!(!text.contains("--"), "{text}");
    }

    #[test]
    fn create_makes_missing_directories() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("a/b");
        RunDir::create(&root).unwrap();
        assert!(root.is_dir());
    }

    #[test]
    fn open_refuses_a_directory_without_a_run() {
        let tmp = tempfile::tempdir().unwrap();
        let err = RunDir::open(tmp.path()).unwrap_err().to_string();
        assert!(err.contains("not a run directory"), "{err}");
        assert!(err.contains("config.toml is missing"), "{err}");
        let err = RunDir::open(&tmp.path().join("nope"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("no such directory"), "{err}");
    }

    #[test]
    fn file_stems_are_safe() {
        assert_eq!(file_stem("builtin:bender"), "builtin_bender");
        assert_eq!(file_stem("a/b c"), "a_b_c");
    }
}
