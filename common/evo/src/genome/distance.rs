//! Genome distance of neat-python 0.93 (docs/design/evolution.md §3): per part (nodes, connections),
//! homologous differences times the weight coefficient plus disjoint/excess genes times the
//! disjoint coefficient, normalised by the larger gene count.

use super::{GeneFinder, Genome};
use crate::config::GenomeConfig;

/// The key signatures ([`super::GeneMap::signature`]) of a genome's nodes and connections, for
/// computing many distances to it without recomputing them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeySignature {
    nodes: u64,
    connections: u64,
}

impl Genome {
    /// The key signature of this genome, for [`Genome::distance_with`].
    pub fn key_signature(&self) -> KeySignature {
        KeySignature {
            nodes: self.nodes.signature(),
            connections: self.connections.signature(),
        }
    }

    /// The compatibility distance between `self` and `other`.
    pub fn distance(&self, other: &Genome, config: &GenomeConfig) -> f64 {
        self.distance_with(other, other.key_signature(), config)
    }

    /// [`Genome::distance`] to `other`, whose key signature is `signature`.
    pub fn distance_with(
        &self,
        other: &Genome,
        signature: KeySignature,
        config: &GenomeConfig,
    ) -> f64 {
        let cw = config.compatibility_weight_coefficient;
        let cd = config.compatibility_disjoint_coefficient;

        let mut node_distance = 0.0;
        if !self.nodes.is_empty() || !other.nodes.is_empty() {
            let mut homologous = 0usize;
            let mut finder = GeneFinder::with_signature(&other.nodes, signature.nodes);
            for n1 in self.nodes.iter() {
                if let Some(n2) = finder.find(n1) {
                    let mut d = (n1.bias - n2.bias).abs() + (n1.response - n2.response).abs();
                    if n1.activation != n2.activation {
                        d += 1.0;
                    }
                    if n1.aggregation != n2.aggregation {
                        d += 1.0;
                    }
                    node_distance += d * cw;
                    homologous += 1;
                }
            }
            let disjoint = self.nodes.len() + other.nodes.len() - 2 * homologous;
            let max_nodes = self.nodes.len().max(other.nodes.len());
            node_distance = (node_distance + cd * disjoint as f64) / max_nodes as f64;
        }

        let mut connection_distance = 0.0;
        if !self.connections.is_empty() || !other.connections.is_empty() {
            let mut homologous = 0usize;
            let mut finder = GeneFinder::with_signature(&other.connections, signature.connections);
            for c1 in self.connections.iter() {
                if let Some(c2) = finder.find(c1) {
                    let mut d = (c1.weight - c2.weight).abs();
                    if c1.enabled != c2.enabled {
                        d += 1.0;
                    }
                    connection_distance += d * cw;
                    homologous += 1;
                }
            }
            let disjoint = self.connections.len() + other.connections.len() - 2 * homologous;
            let max_conn = self.connections.len().max(other.connections.len());
            connection_distance = (connection_distance + cd * disjoint as f64) / max_conn as f64;
        }

        node_distance + connection_distance
    }
}

#[cfg(test)]
mod tests {
    use crate::activation::Activation;
    use crate::config::NeatConfig;
    use crate::genome::{ConnectionGene, Genome, NodeGene};

    fn genome(nodes: &[(i64, f64, Activation)], conns: &[((i64, i64), f64, bool)]) -> Genome {
        let mut g = Genome::empty(1);
        for &(key, bias, activation) in nodes {
            g.nodes.insert(NodeGene::summing(key, bias, activation));
        }
        for &(key, weight, enabled) in conns {
            g.connections.insert(ConnectionGene {
                key,
                weight,
                enabled,
            });
        }
        g
    }

    #[test]
    fn hand_computed_distance() {
        let c = NeatConfig::paper().genome; // weight coefficient 0.5, disjoint 1.0
        let a = genome(
            &[(0, 0.5, Activation::Sin), (1, 0.0, Activation::Abs)],
            &[
                ((-1, 0), 1.0, true),
                ((-1, 1), 2.0, true),
                ((1, 0), 1.0, true),
            ],
        );
        let b = genome(
            &[(0, 1.5, Activation::Tanh)],
            &[((-1, 0), 0.5, false), ((-2, 0), 1.0, true)],
        );
        // nodes: homologous 0: 0.5·(1.0 + 0 + 1 + 0) = 1.0; disjoint 1 → (1.0 + 1) / 2 = 1.0
        // connections: (-1,0): 0.5·(0.5 + 1) = 0.75; disjoint 3 → (0.75 + 3) / 3 = 1.25
        assert_eq!(a.distance(&b, &c), 2.25);
        assert_eq!(b.distance(&a, &c), 2.25);
        assert_eq!(Genome::empty(1).distance(&Genome::empty(2), &c), 0.0);
    }
}
