//! The search directory: the checkpoint after every generation, and the files derived from it.
//!
//! ```text
//! DIR/checkpoint.json     the whole search state (config, NEAT, archive, history, reference scores)
//! DIR/generations.csv     one row per generation (rejected designs count as failed; `seconds`
//!                         is wall time, the only column that differs between identical runs)
//! DIR/designs/NAME.json   each kept design in the paper's JSON format
//! DIR/designs/NAME.vxa    the same with its uniform phase offsets and the search's settings
//! DIR/designs.csv         rank, name, score, generation, genome, counts, nearest difference
//! DIR/references.csv      the references' scores under the same controller
//! ```
//! Every file is written atomically; the checkpoint first.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use bha_sim::builtin::{ACTIVE_ID, PASSIVE_ID};
use bha_sim::formats::paper_json;
use bha_sim::formats::vxa::{export_vxa, VxaError, VxaSettings};
use thiserror::Error;

use super::search::{SearchError, SearchState};
use crate::files::{write_atomic, FileError};
use crate::run::history::render_csv;

/// A search directory that cannot be started, continued or written, or a search that stopped.
/// Errors name the directory or file, never a command-line flag.
#[derive(Debug, Error)]
pub enum SearchDirError {
    /// A file cannot be read or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// A new search's directory is not empty.
    #[error(
        "{}: the directory is not empty (a stopped search there is continued by resuming it)",
        dir.display()
    )]
    NotEmpty {
        /// The directory.
        dir: PathBuf,
    },
    /// A search to continue is not there.
    #[error("{}: no morphology search here ({} is missing)", dir.display(), checkpoint.display())]
    Missing {
        /// The directory.
        dir: PathBuf,
        /// The checkpoint it lacks.
        checkpoint: PathBuf,
    },
    /// A checkpoint that does not parse.
    #[error("{}: not a morphology-search checkpoint", path.display())]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: serde_json::Error,
    },
    /// A search config that is not valid (in a checkpoint, or for a new search).
    #[error("{}{problem}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Config {
        /// The checkpoint it was read from (`None`: a new search's config).
        path: Option<PathBuf>,
        /// The setting at fault and what is wrong.
        problem: String,
    },
    /// A kept design that cannot be written as .vxa.
    #[error("{name}: cannot be written as .vxa")]
    Vxa {
        /// The design.
        name: String,
        /// Why.
        #[source]
        source: VxaError,
    },
    /// The search stopped.
    #[error(transparent)]
    Search(#[from] SearchError),
}

/// The checkpoint file of a search directory.
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join("checkpoint.json")
}

/// Checks that `dir` can hold a new search (absent or empty).
pub fn check_new_dir(dir: &Path) -> Result<(), SearchDirError> {
    if dir.exists() {
        let mut entries =
            std::fs::read_dir(dir).map_err(FileError::at(dir, "cannot read the directory"))?;
        if entries.next().is_some() {
            return Err(SearchDirError::NotEmpty {
                dir: dir.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Reads the state of the search in `dir`.
pub fn read_checkpoint(dir: &Path) -> Result<SearchState, SearchDirError> {
    let path = checkpoint_path(dir);
    if !path.is_file() {
        return Err(SearchDirError::Missing {
            dir: dir.to_path_buf(),
            checkpoint: path,
        });
    }
    let text = std::fs::read_to_string(&path).map_err(FileError::at(&path, "cannot read"))?;
    let state: SearchState =
        serde_json::from_str(&text).map_err(|source| SearchDirError::Checkpoint {
            path: path.clone(),
            source,
        })?;
    state
        .config
        .validate()
        .map_err(|problem| SearchDirError::Config {
            path: Some(path),
            problem,
        })?;
    Ok(state)
}

/// Writes the checkpoint, then every derived file.
pub fn write_all(dir: &Path, state: &SearchState) -> Result<(), SearchDirError> {
    std::fs::create_dir_all(dir.join("designs"))
        .map_err(FileError::at(dir, "cannot create the directory"))?;
    let checkpoint = serde_json::to_string(state).map_err(|e| {
        SearchDirError::Search(SearchError::Internal(format!(
            "the search state does not serialise: {e}"
        )))
    })?;
    write_atomic(&checkpoint_path(dir), checkpoint.as_bytes())?;
    write_atomic(
        &dir.join("generations.csv"),
        render_csv(&state.history).as_bytes(),
    )?;
    write_designs(dir, state)?;
    write_atomic(
        &dir.join("references.csv"),
        references_csv(state).as_bytes(),
    )?;
    Ok(())
}

fn write_designs(dir: &Path, state: &SearchState) -> Result<(), SearchDirError> {
    let vxa_settings = VxaSettings::from_sim(&state.config.settings);
    let mut csv = String::from(
        "rank,name,fitness_voxels,generation,genome_key,voxels,passive,contractile,\
         nearest_difference\n",
    );
    for (rank, design) in state.archive.designs.iter().enumerate() {
        let m = state.design_morphology(rank);
        let offsets = vec![state.config.phase; m.cell_count()];
        let vxa = export_vxa(&m, Some(&offsets), &vxa_settings).map_err(|source| {
            SearchDirError::Vxa {
                name: m.name.clone(),
                source,
            }
        })?;
        let designs = dir.join("designs");
        write_atomic(
            &designs.join(format!("{}.json", m.name)),
            paper_json::write(&m).as_bytes(),
        )?;
        write_atomic(&designs.join(format!("{}.vxa", m.name)), vxa.as_bytes())?;
        let count = |id: u8| m.cells.iter().filter(|&&c| c == id).count();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            rank + 1,
            m.name,
            design.fitness,
            design.generation,
            design.genome_key,
            m.voxel_count(),
            count(PASSIVE_ID),
            count(ACTIVE_ID),
            state.archive.nearest(rank, &state.config.references)
        );
    }
    write_atomic(&dir.join("designs.csv"), csv.as_bytes())?;
    Ok(())
}

fn references_csv(state: &SearchState) -> String {
    let mut csv = String::from("name,source,fitness_voxels,failure\n");
    for (r, score) in state
        .config
        .references
        .iter()
        .zip(state.reference_scores.iter().flatten())
    {
        let (fitness, failure) = match &score.evaluation {
            bha_evo::Evaluation::Fitness(f) => (f.to_string(), String::new()),
            bha_evo::Evaluation::Failed { reason } => (String::new(), reason.replace(',', ";")),
        };
        let _ = writeln!(csv, "{},{},{fitness},{failure}", r.name, r.source);
    }
    csv
}
