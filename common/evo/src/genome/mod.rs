//! NEAT genomes as neat-python 0.93 defines them (docs/design/evolution.md §0, §2): node genes and
//! connection genes keyed by `(in, out)`, in insertion order, plus the population-wide node-key
//! counter. Mutation, crossover and distance live in their own modules.

mod attribute;
mod connection;
mod crossover;
mod distance;
mod gene_map;
mod mutation;
mod node;

pub use connection::{ConnectionGene, ConnectionKey};
pub use distance::KeySignature;
pub use gene_map::{Gene, GeneFinder, GeneMap};
pub use node::{NodeGene, NodeKey};

use rand::seq::SliceRandom;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::activation::{Activation, Aggregation};
use crate::config::{GenomeConfig, InitialConnection};
use crate::graph::creates_cycle;

/// Key of a genome, unique within a run (elites keep theirs).
pub type GenomeKey = u64;

/// The population-wide source of hidden-node keys (neat-python keeps it on the genome config).
/// It starts at `max(existing keys) + 1` on first use and never reuses a key; two genomes that
/// split the same connection get different keys, as in 0.93.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NodeKeyCounter {
    next: Option<NodeKey>,
}

impl NodeKeyCounter {
    /// A counter that has not been used yet.
    pub fn new() -> Self {
        NodeKeyCounter { next: None }
    }

    /// The next fresh key for a genome with `nodes`.
    pub fn next_key(&mut self, nodes: &GeneMap<NodeGene>) -> NodeKey {
        let key = *self
            .next
            .get_or_insert_with(|| nodes.keys().max().map_or(0, |m| m + 1));
        self.next = Some(key + 1);
        key
    }
}

/// A NEAT genome: output and hidden node genes and connection genes, each in insertion order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Genome {
    /// Unique key within the run.
    pub key: GenomeKey,
    /// Output nodes first (keys 0 … num_outputs−1), then hidden nodes.
    pub nodes: GeneMap<NodeGene>,
    /// Connections keyed by `(in, out)`.
    pub connections: GeneMap<ConnectionGene>,
}

impl Genome {
    /// An empty genome (no nodes, no connections).
    pub fn empty(key: GenomeKey) -> Genome {
        Genome {
            key,
            nodes: GeneMap::new(),
            connections: GeneMap::new(),
        }
    }

    /// The smallest CPPN: genome `key` with one output node (key 0, sum aggregation) fed
    /// straight from the four query inputs (−1 … −4) with `weights`, so that its output is
    /// `activation(response · Σ wᵢ·qᵢ + bias)`: a closed form for tests and examples.
    pub fn one_node(
        key: GenomeKey,
        activation: Activation,
        bias: f64,
        response: f64,
        weights: [f64; 4],
    ) -> Genome {
        let mut g = Genome::empty(key);
        g.nodes.insert(NodeGene {
            key: 0,
            bias,
            response,
            activation,
            aggregation: Aggregation::Sum,
        });
        for (i, weight) in weights.into_iter().enumerate() {
            g.connections.insert(ConnectionGene {
                key: (-(i as i64) - 1, 0),
                weight,
                enabled: true,
            });
        }
        g
    }

    /// A new genome as neat-python's `configure_new` makes it: output nodes, `num_hidden` hidden
    /// nodes (keys from `counter`), the initial connections, and self-loops on every node when
    /// `feed_forward` is false.
    pub fn new_initial<R: Rng + ?Sized>(
        key: GenomeKey,
        config: &GenomeConfig,
        counter: &mut NodeKeyCounter,
        rng: &mut R,
    ) -> Genome {
        let mut g = Genome::empty(key);
        for k in config.output_keys() {
            g.nodes.insert(NodeGene::new(k, config, rng));
        }
        for _ in 0..config.num_hidden {
            let k = counter.next_key(&g.nodes);
            g.nodes.insert(NodeGene::new(k, config, rng));
        }
        let inputs: Vec<NodeKey> = config.input_keys().collect();
        let hidden: Vec<NodeKey> = g.nodes.keys().filter(|&k| !config.is_output(k)).collect();
        let outputs: Vec<NodeKey> = config.output_keys().collect();
        let keys: Vec<ConnectionKey> = match config.initial_connection {
            InitialConnection::Unconnected => Vec::new(),
            InitialConnection::FsNeatNoHidden => {
                let i = inputs[attribute::choice(rng, inputs.len())];
                outputs.iter().map(|&o| (i, o)).collect()
            }
            InitialConnection::FsNeatHidden => {
                let i = inputs[attribute::choice(rng, inputs.len())];
                hidden.iter().chain(&outputs).map(|&o| (i, o)).collect()
            }
            InitialConnection::FullNoDirect => g.full_connections(config, false),
            InitialConnection::FullDirect => g.full_connections(config, true),
            InitialConnection::PartialNoDirect(p) | InitialConnection::PartialDirect(p) => {
                let direct = matches!(
                    config.initial_connection,
                    InitialConnection::PartialDirect(_)
                );
                let mut all = g.full_connections(config, direct);
                all.shuffle(rng);
                let n = ((all.len() as f64) * p).round_ties_even() as usize;
                all.truncate(n.min(all.len()));
                all
            }
        };
        for k in keys {
            g.connections.insert(ConnectionGene::new(k, config, rng));
        }
        g
    }

    /// neat-python's `compute_full_connections`.
    fn full_connections(&self, config: &GenomeConfig, direct: bool) -> Vec<ConnectionKey> {
        let hidden: Vec<NodeKey> = self
            .nodes
            .keys()
            .filter(|&k| !config.is_output(k))
            .collect();
        let output: Vec<NodeKey> = self.nodes.keys().filter(|&k| config.is_output(k)).collect();
        let mut keys = Vec::new();
        if !hidden.is_empty() {
            for i in config.input_keys() {
                keys.extend(hidden.iter().map(|&h| (i, h)));
            }
            for &h in &hidden {
                keys.extend(output.iter().map(|&o| (h, o)));
            }
        }
        if direct || hidden.is_empty() {
            for i in config.input_keys() {
                keys.extend(output.iter().map(|&o| (i, o)));
            }
        }
        if !config.feed_forward {
            keys.extend(self.nodes.keys().map(|k| (k, k)));
        }
        keys
    }

    /// The hidden node keys, in order.
    pub fn hidden_keys<'a>(
        &'a self,
        config: &'a GenomeConfig,
    ) -> impl Iterator<Item = NodeKey> + 'a {
        self.nodes.keys().filter(|&k| !config.is_output(k))
    }

    /// The keys of the enabled connections, in order.
    pub fn enabled_connection_keys(&self) -> Vec<ConnectionKey> {
        self.connections
            .iter()
            .filter(|c| c.enabled)
            .map(|c| c.key)
            .collect()
    }

    /// All connection keys (enabled or not), in order.
    pub fn connection_keys(&self) -> Vec<ConnectionKey> {
        self.connections.keys().collect()
    }

    /// Checks the structural invariants: every output present, no input pin as a node gene, keys
    /// unique, every connection between existing ends (its source a pin or a node, its target a
    /// node), and no cycle when `feed_forward`. Returns what is wrong.
    pub fn check(&self, config: &GenomeConfig) -> Result<(), String> {
        let key = self.key;
        for o in config.output_keys() {
            if !self.nodes.contains_key(o) {
                return Err(format!("genome {key}: output node {o} is missing"));
            }
        }
        for (i, n) in self.nodes.iter().enumerate() {
            if n.key < 0 {
                return Err(format!(
                    "genome {key}: node gene {} has an input-pin key",
                    n.key
                ));
            }
            if self.nodes.as_slice()[..i].iter().any(|m| m.key == n.key) {
                return Err(format!("genome {key}: node key {} appears twice", n.key));
            }
        }
        let keys = self.connection_keys();
        for (i, &(a, b)) in keys.iter().enumerate() {
            if keys[..i].contains(&(a, b)) {
                return Err(format!("genome {key}: connection ({a}, {b}) appears twice"));
            }
            if !(config.is_input(a) || self.nodes.contains_key(a)) {
                return Err(format!(
                    "genome {key}: connection ({a}, {b}) has a dangling source"
                ));
            }
            if !self.nodes.contains_key(b) {
                return Err(format!(
                    "genome {key}: connection ({a}, {b}) has a dangling target"
                ));
            }
        }
        if config.feed_forward {
            for (i, &k) in keys.iter().enumerate() {
                if creates_cycle(keys[..i].iter().copied(), k) {
                    return Err(format!(
                        "genome {key}: connection {k:?} closes a cycle in a feed-forward genome"
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::NeatConfig;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn paper_genome_with_feed_forward_false_has_self_loop() {
        let mut c = NeatConfig::paper().genome;
        c.feed_forward = false;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let g = Genome::new_initial(1, &c, &mut NodeKeyCounter::new(), &mut rng);
        assert_eq!(
            g.connection_keys(),
            vec![(-1, 0), (-2, 0), (-3, 0), (-4, 0), (0, 0)]
        );
        assert!(g.check(&c).is_ok());
    }

    #[test]
    fn paper_genome_is_feed_forward_by_default() {
        let c = NeatConfig::paper().genome;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let g = Genome::new_initial(1, &c, &mut NodeKeyCounter::new(), &mut rng);
        assert_eq!(
            g.connection_keys(),
            vec![(-1, 0), (-2, 0), (-3, 0), (-4, 0)]
        );
        assert_eq!(g.nodes.len(), 1);
        let n = g.nodes.get(0).unwrap();
        assert_eq!(n.response, 1.0);
        assert!(g.check(&c).is_ok());
    }

    #[test]
    fn hidden_nodes_take_counter_keys() {
        let mut c = NeatConfig::xor_standard().genome;
        c.num_hidden = 2;
        c.initial_connection = InitialConnection::FullNoDirect;
        let mut counter = NodeKeyCounter::new();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let a = Genome::new_initial(1, &c, &mut counter, &mut rng);
        let b = Genome::new_initial(2, &c, &mut counter, &mut rng);
        assert_eq!(a.nodes.keys().collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(b.nodes.keys().collect::<Vec<_>>(), vec![0, 3, 4]);
        assert_eq!(
            a.connection_keys(),
            vec![(-1, 1), (-1, 2), (-2, 1), (-2, 2), (1, 0), (2, 0)]
        );
    }
}
