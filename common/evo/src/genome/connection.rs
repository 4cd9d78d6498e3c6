//! Connection genes, keyed by `(input, output)`: in neat-python 0.93 two genes with the same key
//! are homologous (there is no innovation number).

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::attribute::random;
use super::gene_map::Gene;
use crate::config::GenomeConfig;

pub use crate::gene_key::ConnectionKey;

/// A connection gene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConnectionGene {
    /// `(source, target)`.
    pub key: ConnectionKey,
    /// Multiplies the source's value.
    pub weight: f64,
    /// Disabled connections are kept in the genome but not expressed.
    pub enabled: bool,
}

impl Gene for ConnectionGene {
    type Key = ConnectionKey;
    fn key(&self) -> ConnectionKey {
        self.key
    }
    fn key_bit(&self) -> u64 {
        super::gene_map::key_bit(self.key.0, self.key.1)
    }
}

impl ConnectionGene {
    /// A new connection with fresh attributes (weight, then enabled).
    pub fn new<R: Rng + ?Sized>(
        key: ConnectionKey,
        config: &GenomeConfig,
        rng: &mut R,
    ) -> ConnectionGene {
        let weight = config.weight.init(rng);
        let enabled = config.enabled.init(rng);
        ConnectionGene {
            key,
            weight,
            enabled,
        }
    }

    /// Mutates the weight, then the enabled flag.
    pub fn mutate<R: Rng + ?Sized>(&mut self, config: &GenomeConfig, rng: &mut R) {
        self.weight = config.weight.mutate(self.weight, rng);
        self.enabled = config.enabled.mutate(self.enabled, rng);
    }

    /// A homologous child gene, attribute by attribute with even odds (`enabled` included; 0.93
    /// has no 75 % disable rule).
    pub fn crossover<R: Rng + ?Sized>(
        &self,
        other: &ConnectionGene,
        rng: &mut R,
    ) -> ConnectionGene {
        ConnectionGene {
            key: self.key,
            weight: if random(rng) > 0.5 {
                self.weight
            } else {
                other.weight
            },
            enabled: if random(rng) > 0.5 {
                self.enabled
            } else {
                other.enabled
            },
        }
    }
}
