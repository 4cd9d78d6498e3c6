//! The HyperNEAT designer: NEAT itself, evolving CPPN genomes with 4 inputs (a link's
//! coordinates) and 1 output (its weight). Only the decoding differs from NEAT's controllers:
//! workers turn a genome into phase offsets with [`super::phase_offsets`].

use crate::{Neat, NeatConfig};

/// HyperNEAT's ask/tell algorithm: [`Neat`] over CPPN genomes (same RNG streams, determinism
/// and checkpoints). There is deliberately no second NEAT.
pub type HyperNeat = Neat;

/// The paper's HyperNEAT settings: `paper_controller_HyperNEAT.cfg` holds the same NEAT
/// settings as the NEAT controllers' file (4 inputs, 1 output, pop_size 50, ...), so this is
/// [`NeatConfig::paper`], with feed-forward CPPNs as design §14 prescribes.
pub fn paper_config() -> NeatConfig {
    NeatConfig::paper()
}
