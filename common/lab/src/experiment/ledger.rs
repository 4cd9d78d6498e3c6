//! `DIR/invocations.jsonl`: one line per invocation of an experiment that ran trials (it is
//! appended when the invocation ends: complete, interrupted or failed), so that the report of
//! a study run in several sittings states the wall time of all of them, not only the last.
//!
//! Each line is a JSON object: `{"ending": "complete"|"interrupted"|"failed",
//! "wall_seconds": 12.5, "workers": 2, "trials_selected": 60, "command": "…"}`. An invocation
//! killed without a chance to write (SIGKILL, a power cut) leaves no line; the report says how
//! many invocations it counts.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::files::FileError;

/// The file name under the experiment directory.
pub const FILE: &str = "invocations.jsonl";

/// How an invocation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InvocationEnding {
    /// Every selected trial was complete at its end.
    Complete,
    /// Stopped by SIGINT/SIGTERM, every trial at its last checkpoint.
    Interrupted,
    /// Ended by an error.
    Failed,
}

/// One invocation's line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Invocation {
    /// How it ended.
    pub ending: InvocationEnding,
    /// Its wall time, in s.
    pub wall_seconds: f64,
    /// Workers at its end (embedded plus remote).
    pub workers: usize,
    /// The trials it selected (`--only`).
    pub trials_selected: usize,
    /// Its command line.
    pub command: String,
    /// The code and the machine it ran on; absent in lines written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
    /// The commit (`-dirty` when modified) of the previous invocation that recorded one, when
    /// this invocation continued the study on other code.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continued_from_commit: Option<String>,
}

/// The commit of the last of `earlier` that recorded one, if it differs from `now`'s: what an
/// invocation that continues a study on other code records in
/// [`Invocation::continued_from_commit`].
pub fn commit_change(
    earlier: &[Invocation],
    now: &crate::provenance::Provenance,
) -> Option<String> {
    let last = earlier.iter().rev().find_map(|i| i.provenance.as_ref())?;
    (last.commit_label() != now.commit_label()).then(|| last.commit_label())
}

/// A ledger that cannot be read or appended to.
#[derive(Debug, Error)]
pub enum LedgerError {
    /// The file cannot be opened, read or appended to.
    #[error(transparent)]
    File(#[from] FileError),
    /// A line that is not an invocation.
    #[error("{}: line {line}: not an invocation", path.display())]
    Line {
        /// The ledger.
        path: PathBuf,
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        #[source]
        source: serde_json::Error,
    },
}

/// The ledger's path under the experiment directory `root`.
pub fn path(root: &Path) -> PathBuf {
    root.join(FILE)
}

/// Appends `invocation` as one line (the line is written with one `write` call, so a crash
/// leaves either the whole line or none of it).
pub fn append(root: &Path, invocation: &Invocation) -> Result<(), LedgerError> {
    let file = path(root);
    let mut line = serde_json::to_string(invocation).expect("an invocation serialises to JSON");
    line.push('\n');
    let mut out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&file)
        .map_err(FileError::at(&file, "cannot open for appending"))?;
    out.write_all(line.as_bytes())
        .map_err(FileError::at(&file, "cannot append"))?;
    Ok(())
}

/// Every invocation recorded under `root`, oldest first (none when the file is absent).
pub fn read(root: &Path) -> Result<Vec<Invocation>, LedgerError> {
    let file = path(root);
    let text = match std::fs::read_to_string(&file) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(FileError::new(&file, "cannot read", e).into()),
    };
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|source| LedgerError::Line {
                path: file.clone(),
                line: i + 1,
                source,
            })
        })
        .collect()
}

/// The wall time summed over `invocations`, in s.
pub fn total_wall_seconds(invocations: &[Invocation]) -> f64 {
    invocations.iter().map(|i| i.wall_seconds).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn invocation(ending: InvocationEnding, wall_seconds: f64) -> Invocation {
        Invocation {
            ending,
            wall_seconds,
            workers: 2,
            trials_selected: 3,
            command: "bha-server experiment \"x y\".toml".into(),
            provenance: None,
            continued_from_commit: None,
        }
    }

    #[test]
    fn an_invocation_on_another_commit_names_the_previous_one() {
        let at = |commit: &str, dirty: &str| crate::provenance::Provenance {
            commit: commit.into(),
            dirty: dirty.into(),
            ..crate::provenance::current()
        };
        let mut old = invocation(InvocationEnding::Interrupted, 1.0);
        // Lines written before provenance was recorded are skipped.
        let unstamped = invocation(InvocationEnding::Interrupted, 1.0);
        assert_eq!(
            commit_change(std::slice::from_ref(&unstamped), &at("b", "false")),
            None
        );
        old.provenance = Some(at("a", "false"));
        let earlier = [old, unstamped];
        assert_eq!(commit_change(&earlier, &at("a", "false")), None);
        assert_eq!(
            commit_change(&earlier, &at("b", "false")).as_deref(),
            Some("a")
        );
        assert_eq!(
            commit_change(&earlier, &at("a", "true")).as_deref(),
            Some("a")
        );
    }

    #[test]
    fn a_line_without_provenance_still_reads() {
        let line = r#"{"ending":"complete","wall_seconds":1.5,"workers":1,"trials_selected":2,"command":"c"}"#;
        let i: Invocation = serde_json::from_str(line).unwrap();
        assert_eq!(i.provenance, None);
        assert_eq!(i.continued_from_commit, None);
    }

    #[test]
    fn appended_invocations_read_back_in_order_and_sum() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read(dir.path()).unwrap().is_empty());
        let first = invocation(InvocationEnding::Interrupted, 12.25);
        let second = invocation(InvocationEnding::Complete, 30.5);
        append(dir.path(), &first).unwrap();
        append(dir.path(), &second).unwrap();
        let back = read(dir.path()).unwrap();
        assert_eq!(back, vec![first, second]);
        assert_eq!(total_wall_seconds(&back), 42.75);
    }

    #[test]
    fn a_damaged_line_is_an_error_naming_the_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        append(dir.path(), &invocation(InvocationEnding::Complete, 1.0)).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(path(dir.path()))
            .unwrap()
            .write_all(b"{\"ending\": \"complete\"\n")
            .unwrap();
        let error = format!("{:#}", read(dir.path()).unwrap_err());
        assert!(error.contains(FILE) && error.contains("line 2"), "{error}");
    }
}
