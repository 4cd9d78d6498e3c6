//! Conversions between the domain types ([`bha_eval`]) and the `bha.v1` messages, with the
//! validation of everything that arrives: every incoming message is checked (lengths, ids,
//! non-finite numbers, sizes) and turned into a [`WireError`] that names the field, never a
//! panic.

mod context;
mod genome;
mod outcome;
mod settings;

pub use context::{context_from_wire, context_id, context_to_wire, MAX_PROBE_WAIT_US};
pub use genome::{check_genome, genome_from_wire, genome_to_wire};
pub use outcome::{outcome_from_wire, outcome_to_wire};

/// Size limits applied to incoming genomes and contexts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WireLimits {
    /// Genes (nodes plus connections) of one CPPN genome.
    pub max_genome_genes: usize,
    /// Offsets of one GA genome.
    pub max_offsets: usize,
    /// Morphologies of one context.
    pub max_morphologies: usize,
    /// Lattice cells of one morphology.
    pub max_cells: usize,
}

impl Default for WireLimits {
    /// Far above anything the paper needs (a 20 × 8 × 8 lattice has 1280 cells, the paper's
    /// genomes a few dozen genes), far below what would exhaust a worker.
    fn default() -> Self {
        WireLimits {
            max_genome_genes: 10_000,
            max_offsets: 1 << 20,
            max_morphologies: 64,
            max_cells: 1 << 20,
        }
    }
}

/// A message that does not make sense.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// A field is missing, out of range, too large or not finite.
    #[error("{field}: {problem}")]
    Invalid {
        /// The field at fault, e.g. `genome.ga.offsets[3]`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A context whose content does not hash to its id.
    #[error(
        "field context_id {claimed:?}: the context's content hashes to {actual}, not to its id"
    )]
    ContextHash {
        /// The id it came with.
        claimed: String,
        /// The hash of its content.
        actual: String,
    },
}

pub(crate) fn invalid(field: impl Into<String>, problem: impl Into<String>) -> WireError {
    WireError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

pub(crate) fn finite(field: &str, v: f64) -> Result<f64, WireError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("{v} is not a finite number")))
    }
}
