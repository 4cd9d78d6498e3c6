//! The standard GA baseline of the paper: the genome is the field of phase offsets itself (one
//! real per lattice cell), evolved by binary tournament, two-point crossover, single-gene
//! mutation and elitism 1. It implements [`crate::Algorithm`], so the server drives it like NEAT.

mod authors;
mod config;
mod crossover;
mod decode;
mod mutation;
mod selection;
mod standard;

pub use authors::{overlapping_pairs, segment_child};
pub use config::{GaConfig, GaVariant};
pub use crossover::{crossover_points, two_point};
pub use decode::{gene_outside, phase_offsets};
pub use mutation::replace_one_gene;
pub use selection::{binary_tournament, ranks_above};
pub use standard::{Elite, PhaseGenome, StandardGa};
