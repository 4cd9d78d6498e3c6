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

use anyhow::{bail, Context};
use bha_sim::builtin::{ACTIVE_ID, PASSIVE_ID};
use bha_sim::formats::paper_json;
use bha_sim::formats::vxa::{export_vxa, VxaSettings};

use super::search::SearchState;
use crate::files::write_atomic;
use crate::run::history::render_csv;

/// The checkpoint file of a search directory.
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join("checkpoint.json")
}

/// Checks that `dir` can hold a new search (absent or empty); `flag` names it in errors.
pub fn check_new_dir(dir: &Path, flag: &str) -> anyhow::Result<()> {
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir)
            .with_context(|| format!("{flag} {}: cannot read the directory", dir.display()))?;
        if entries.next().is_some() {
            bail!(
                "{flag} {}: the directory is not empty (continue a stopped search with --resume {})",
                dir.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// Reads the state of the search in `dir`.
pub fn read_checkpoint(dir: &Path) -> anyhow::Result<SearchState> {
    let path = checkpoint_path(dir);
    if !path.is_file() {
        bail!(
            "--resume {}: no morphology search here ({} is missing)",
            dir.display(),
            path.display()
        );
    }
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let state: SearchState = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a morphology-search checkpoint", path.display()))?;
    state
        .config
        .validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(state)
}

/// Writes the checkpoint, then every derived file.
pub fn write_all(dir: &Path, state: &SearchState) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir.join("designs"))
        .with_context(|| format!("{}: cannot create the directory", dir.display()))?;
    let checkpoint = serde_json::to_string(state).context("the search state does not serialise")?;
    write_atomic(&checkpoint_path(dir), checkpoint.as_bytes())?;
    write_atomic(
        &dir.join("generations.csv"),
        render_csv(&state.history).as_bytes(),
    )?;
    write_designs(dir, state)?;
    write_atomic(
        &dir.join("references.csv"),
        references_csv(state).as_bytes(),
    )
}

fn write_designs(dir: &Path, state: &SearchState) -> anyhow::Result<()> {
    let vxa_settings = VxaSettings::from_sim(&state.config.settings);
    let mut csv = String::from(
        "rank,name,fitness_voxels,generation,genome_key,voxels,passive,contractile,\
         nearest_difference\n",
    );
    for (rank, design) in state.archive.designs.iter().enumerate() {
        let m = state.design_morphology(rank);
        let offsets = vec![state.config.phase; m.cell_count()];
        let vxa = export_vxa(&m, Some(&offsets), &vxa_settings)
            .with_context(|| format!("{}: cannot be written as .vxa", m.name))?;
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
    write_atomic(&dir.join("designs.csv"), csv.as_bytes())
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
