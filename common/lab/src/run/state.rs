//! The state of a run: its directory, resolved config, morphologies and last checkpoint. The
//! type is defined here, beneath what reads it (the files of the best controller, [`super::best`];
//! the pictures, [`super::pictures`]) and what drives it ([`super::session`], where its methods
//! are: creating, opening, running, extending).

use bha_sim::Morphology;

use super::checkpoint::Checkpoint;
use super::config::RunConfig;
use super::designer::Designer;
use super::dir::RunDir;

/// A run ready to evaluate its next generation.
pub struct Session {
    /// The run directory.
    pub dir: RunDir,
    /// The resolved config (as in `config.toml`).
    pub config: RunConfig,
    /// The morphologies, in config order.
    pub morphologies: Vec<Morphology>,
    /// The state after the last completed generation.
    pub checkpoint: Checkpoint<Designer>,
}
