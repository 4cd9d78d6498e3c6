//! `bha-evo`: controller designers (NEAT, HyperNEAT, a standard GA) driven one generation at a
//! time through an ask/tell interface ([`Algorithm`]), and the decoders that turn a genome into
//! the phase offsets of a lattice ([`Lattice`]).

pub mod algorithm;
pub mod error;
pub mod ga;
pub mod hyperneat;
pub mod lattice;

pub use algorithm::{generation_rng, Algorithm, Evaluation, GenerationReport};
pub use error::EvoError;
pub use lattice::Lattice;
