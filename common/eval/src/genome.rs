//! The genomes a task carries.

use bha_evo::Genome;
use serde::{Deserialize, Serialize};

/// A genome to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TaskGenome {
    /// NEAT: the CPPN genome that paints the offsets.
    Neat(Genome),
    /// HyperNEAT: the CPPN genome that paints the substrate's weights, and the id
    /// ([`crate::substrate_id`]) of the substrate it was evolved for; a context with another
    /// substrate refuses it.
    HyperNeat {
        /// The CPPN genome.
        cppn: Genome,
        /// [`crate::substrate_id`] of the substrate.
        substrate: String,
    },
    /// Standard GA: one phase offset per lattice cell, z, y, x order (x fastest).
    Ga(Vec<f64>),
}

impl TaskGenome {
    /// The kind, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            TaskGenome::Neat(_) => "neat",
            TaskGenome::HyperNeat { .. } => "hyperneat",
            TaskGenome::Ga(_) => "ga",
        }
    }
}
