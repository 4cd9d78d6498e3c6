//! The genomes a task carries.

use bha_evo::Genome;
use bha_sim::Morphology;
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
    /// A morphology to score under a [`crate::EvalContext::Morphology`] context (a morphology
    /// search's design, decoded on the server).
    Morphology(Box<Morphology>),
}

impl TaskGenome {
    /// The kind, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            TaskGenome::Neat(_) => "neat",
            TaskGenome::HyperNeat { .. } => "hyperneat",
            TaskGenome::Ga(_) => "ga",
            TaskGenome::Morphology(_) => "morphology",
        }
    }
}
