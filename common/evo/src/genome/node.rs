//! Node genes: the attributes of an output or hidden node.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::attribute::random;
use super::gene_map::Gene;
use crate::activation::{Activation, Aggregation};
use crate::config::GenomeConfig;

pub use crate::gene_key::NodeKey;

/// A node gene: `activation(bias + response · aggregation(inputs))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeGene {
    /// The node's key.
    pub key: NodeKey,
    /// Added to the weighted input.
    pub bias: f64,
    /// Multiplies the aggregated input.
    pub response: f64,
    /// Activation function.
    pub activation: Activation,
    /// Aggregation function.
    pub aggregation: Aggregation,
}

impl Gene for NodeGene {
    type Key = NodeKey;
    fn key(&self) -> NodeKey {
        self.key
    }
    fn key_bit(&self) -> u64 {
        super::gene_map::key_bit(self.key, 0)
    }
}

impl NodeGene {
    /// A node of response 1 that sums its inputs: `activation(Σ inputs + bias)`, the node of a
    /// hand-built genome.
    pub fn summing(key: NodeKey, bias: f64, activation: Activation) -> NodeGene {
        NodeGene {
            key,
            bias,
            response: 1.0,
            activation,
            aggregation: Aggregation::Sum,
        }
    }

    /// A new node with fresh attributes, drawn in neat-python's order (bias, response,
    /// activation, aggregation).
    pub fn new<R: Rng + ?Sized>(key: NodeKey, config: &GenomeConfig, rng: &mut R) -> NodeGene {
        let bias = config.bias.init(rng);
        let response = config.response.init(rng);
        let activation = config.activation.init(rng);
        let aggregation = config.aggregation.init(rng);
        NodeGene {
            key,
            bias,
            response,
            activation,
            aggregation,
        }
    }

    /// Mutates every attribute in order.
    pub fn mutate<R: Rng + ?Sized>(&mut self, config: &GenomeConfig, rng: &mut R) {
        self.bias = config.bias.mutate(self.bias, rng);
        self.response = config.response.mutate(self.response, rng);
        self.activation = config.activation.mutate(self.activation, rng);
        self.aggregation = config.aggregation.mutate(self.aggregation, rng);
    }

    /// A homologous child gene: each attribute from `self` or `other` with even odds
    /// (`random() > 0.5` picks `self`, as in neat-python).
    pub fn crossover<R: Rng + ?Sized>(&self, other: &NodeGene, rng: &mut R) -> NodeGene {
        NodeGene {
            key: self.key,
            bias: if random(rng) > 0.5 {
                self.bias
            } else {
                other.bias
            },
            response: if random(rng) > 0.5 {
                self.response
            } else {
                other.response
            },
            activation: if random(rng) > 0.5 {
                self.activation
            } else {
                other.activation
            },
            aggregation: if random(rng) > 0.5 {
                self.aggregation
            } else {
                other.aggregation
            },
        }
    }
}
