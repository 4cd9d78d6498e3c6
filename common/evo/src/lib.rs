//! `bha-evo`: controller designers (NEAT, HyperNEAT, a standard GA) driven one generation at a
//! time through an ask/tell interface ([`Algorithm`]), and the decoders that turn a genome into
//! the phase offsets of a lattice ([`Lattice`]).
//!
//! NEAT follows neat-python 0.93 with the paper's settings (docs/design/evolution.md), except where
//! the paper's code is wrong: controllers are correct feed-forward CPPNs by default.

pub mod activation;
pub mod algorithm;
pub mod cmaes;
pub mod complexity;
pub mod config;
pub mod controller;
pub mod error;
pub mod ga;
pub mod gene_key;
pub mod genome;
pub mod graph;
pub mod hyperneat;
pub mod lattice;
pub mod neat;
pub mod network;
pub mod reproduction;
pub mod species;
pub mod stagnation;
pub mod xor;

pub use activation::{Activation, Aggregation};
pub use algorithm::{fitness_rank, generation_rng, Algorithm, Evaluation, GenerationReport};
pub use complexity::Complexity;
pub use config::{GenomeConfig, NeatConfig};
pub use controller::{phase_offsets, ControllerSettings, NeatController, NetworkKind, Offsets};
pub use error::EvoError;
pub use genome::{ConnectionGene, Genome, NodeGene, NodeKeyCounter};
pub use lattice::Lattice;
pub use neat::Neat;
pub use network::{FeedForwardMode, FeedForwardNetwork, RecurrentNetwork};
