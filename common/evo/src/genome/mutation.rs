//! `DefaultGenome.mutate` of neat-python 0.93 (docs/design/evolution.md §8): the structural mutations
//! (independent trials, or one of them with `single_structural_mutation`), then attribute
//! mutation of every gene, the new ones included.

use rand::Rng;

use super::attribute::{choice, random};
use super::{ConnectionGene, Genome, NodeGene, NodeKey, NodeKeyCounter};
use crate::config::GenomeConfig;
use crate::graph::creates_cycle;

impl Genome {
    /// One full mutation call.
    pub fn mutate<R: Rng + ?Sized>(
        &mut self,
        config: &GenomeConfig,
        counter: &mut NodeKeyCounter,
        rng: &mut R,
    ) {
        let c = config;
        if c.single_structural_mutation {
            let div = (c.node_add_prob + c.node_delete_prob + c.conn_add_prob + c.conn_delete_prob)
                .max(1.0);
            let r = random(rng);
            if r < c.node_add_prob / div {
                self.mutate_add_node(c, counter, rng);
            } else if r < (c.node_add_prob + c.node_delete_prob) / div {
                self.mutate_delete_node(c, rng);
            } else if r < (c.node_add_prob + c.node_delete_prob + c.conn_add_prob) / div {
                self.mutate_add_connection(c, rng);
            } else if r
                < (c.node_add_prob + c.node_delete_prob + c.conn_add_prob + c.conn_delete_prob)
                    / div
            {
                self.mutate_delete_connection(rng);
            }
        } else {
            if random(rng) < c.node_add_prob {
                self.mutate_add_node(c, counter, rng);
            }
            if random(rng) < c.node_delete_prob {
                self.mutate_delete_node(c, rng);
            }
            if random(rng) < c.conn_add_prob {
                self.mutate_add_connection(c, rng);
            }
            if random(rng) < c.conn_delete_prob {
                self.mutate_delete_connection(rng);
            }
        }
        for cg in self.connections.iter_mut() {
            cg.mutate(c, rng);
        }
        for ng in self.nodes.iter_mut() {
            ng.mutate(c, rng);
        }
    }

    /// Splits a uniformly chosen connection (enabled or not): it is disabled, and a new node
    /// (fresh attributes) is linked in with weight 1 on the way in and the old weight out.
    pub fn mutate_add_node<R: Rng + ?Sized>(
        &mut self,
        config: &GenomeConfig,
        counter: &mut NodeKeyCounter,
        rng: &mut R,
    ) {
        if self.connections.is_empty() {
            if config.structural_mutation_surer() {
                self.mutate_add_connection(config, rng);
            }
            return;
        }
        let split = choice(rng, self.connections.len());
        let new = counter.next_key(&self.nodes);
        let node = NodeGene::new(new, config, rng);
        self.nodes.insert(node);
        let old = self.connections.at_mut(split);
        old.enabled = false;
        let ((i, o), weight) = (old.key, old.weight);
        self.connections.insert(ConnectionGene {
            key: (i, new),
            weight: 1.0,
            enabled: true,
        });
        self.connections.insert(ConnectionGene {
            key: (new, o),
            weight,
            enabled: true,
        });
    }

    /// Removes a uniformly chosen hidden node and every connection touching it.
    pub fn mutate_delete_node<R: Rng + ?Sized>(&mut self, config: &GenomeConfig, rng: &mut R) {
        let available: Vec<NodeKey> = self.hidden_keys(config).collect();
        if available.is_empty() {
            return;
        }
        let del = available[choice(rng, available.len())];
        self.connections
            .retain(|c| c.key.0 != del && c.key.1 != del);
        self.nodes.remove(del);
    }

    /// Adds a connection between a uniformly chosen target node and a uniformly chosen source
    /// (node or input pin). Abandoned if the key exists (re-enabled with the "surer" option),
    /// if both ends are outputs, or, for feed-forward genomes, if it would close a cycle.
    pub fn mutate_add_connection<R: Rng + ?Sized>(&mut self, config: &GenomeConfig, rng: &mut R) {
        let n_nodes = self.nodes.len();
        let out_node = self.nodes.at(choice(rng, n_nodes)).key;
        let pick = choice(rng, n_nodes + config.num_inputs);
        let in_node = if pick < n_nodes {
            self.nodes.at(pick).key
        } else {
            -((pick - n_nodes) as NodeKey + 1)
        };
        let key = (in_node, out_node);
        if let Some(existing) = self.connections.get_mut(key) {
            if config.structural_mutation_surer() {
                existing.enabled = true;
            }
            return;
        }
        if config.is_output(in_node) && config.is_output(out_node) {
            return;
        }
        if config.feed_forward && creates_cycle(self.connections.iter().map(|c| c.key), key) {
            return;
        }
        self.connections
            .insert(ConnectionGene::new(key, config, rng));
    }

    /// Removes a uniformly chosen connection (its nodes stay).
    pub fn mutate_delete_connection<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        if !self.connections.is_empty() {
            let i = choice(rng, self.connections.len());
            let key = self.connections.at(i).key;
            self.connections.remove(key);
        }
    }
}
