//! The run directory of `bha-server evolve`: everything a run writes, and everything a stopped
//! run needs to continue with `--resume`.
//!
//! ```text
//! DIR/config.toml        the resolved run config (algorithm and its settings, profile and
//!                        simulation settings, seed, sizes, morphology specs and hashes)
//! DIR/morphologies.json  the morphologies as loaded, so a resume does not depend on the inputs
//! DIR/checkpoint.json    after every generation: the serialised algorithm and the run's history
//! DIR/generations.csv    one row per generation (see [`history`])
//! DIR/best_genome.json   the fittest genome so far, with its fitness and generation
//! DIR/best_offsets.txt   its phase offsets, one per lattice cell (z, y, x order, x fastest)
//! DIR/best.vxa           the morphology with those offsets, for VoxCAD
//! DIR/summary.json       written when the run completes
//! DIR/fitness.png        best and mean fitness per generation, drawn when the run completes
//! DIR/best.png           the best controller's phase field and final shape (see [`pictures`])
//! ```
//! With several morphologies the offsets, the .vxa and the picture of the best controller are
//! written once per morphology, `best_offsets.<name>.txt`, `best.<name>.vxa`, `best.<name>.png`.
//!
//! Every file is written atomically ([`crate::files::write_atomic`]), so a run killed at any moment
//! leaves each file either in its previous or in its new state. The checkpoint is written first;
//! the other per-generation files are derived from it and are rewritten from it on resume.

pub mod best;
pub mod checkpoint;
pub mod config;
pub mod designer;
pub mod dir;
mod error;
pub mod history;
pub mod pictures;
pub mod plan;
pub mod progress;
pub mod session;
pub mod summary;
pub mod watch;

pub use error::{DirInUse, RunError};

/// A run-defining setting of `config.toml`'s `[run]` and `[[morphologies]]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunSetting {
    /// The designer.
    Algorithm,
    /// The simulation profile.
    Profile,
    /// The generations.
    Generations,
    /// The genomes per generation.
    Population,
    /// The seed.
    Seed,
    /// The morphologies.
    Morphologies,
}

impl RunSetting {
    /// Its name in `config.toml`.
    pub fn name(self) -> &'static str {
        match self {
            RunSetting::Algorithm => "algorithm",
            RunSetting::Profile => "profile",
            RunSetting::Generations => "generations",
            RunSetting::Population => "population",
            RunSetting::Seed => "seed",
            RunSetting::Morphologies => "morphologies",
        }
    }
}

impl std::fmt::Display for RunSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
