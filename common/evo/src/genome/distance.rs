//! Genome distance of neat-python 0.93 (design/evolution.md §3): per part (nodes, connections),
//! homologous differences times the weight coefficient plus disjoint/excess genes times the
//! disjoint coefficient, normalised by the larger gene count.

use super::Genome;
use crate::config::GenomeConfig;

impl Genome {
    /// The compatibility distance between `self` and `other`.
    pub fn distance(&self, other: &Genome, config: &GenomeConfig) -> f64 {
        let cw = config.compatibility_weight_coefficient;
        let cd = config.compatibility_disjoint_coefficient;

        let mut node_distance = 0.0;
        if !self.nodes.is_empty() || !other.nodes.is_empty() {
            let mut disjoint = 0usize;
            for k2 in other.nodes.keys() {
                if !self.nodes.contains_key(k2) {
                    disjoint += 1;
                }
            }
            for n1 in self.nodes.iter() {
                match other.nodes.get(n1.key) {
                    Some(n2) => {
                        let mut d = (n1.bias - n2.bias).abs() + (n1.response - n2.response).abs();
                        if n1.activation != n2.activation {
                            d += 1.0;
                        }
                        if n1.aggregation != n2.aggregation {
                            d += 1.0;
                        }
                        node_distance += d * cw;
                    }
                    None => disjoint += 1,
                }
            }
            let max_nodes = self.nodes.len().max(other.nodes.len());
            node_distance = (node_distance + cd * disjoint as f64) / max_nodes as f64;
        }

        let mut connection_distance = 0.0;
        if !self.connections.is_empty() || !other.connections.is_empty() {
            let mut disjoint = 0usize;
            for k2 in other.connections.keys() {
                if !self.connections.contains_key(k2) {
                    disjoint += 1;
                }
            }
            for c1 in self.connections.iter() {
                match other.connections.get(c1.key) {
                    Some(c2) => {
                        let mut d = (c1.weight - c2.weight).abs();
                        if c1.enabled != c2.enabled {
                            d += 1.0;
                        }
                        connection_distance += d * cw;
                    }
                    None => disjoint += 1,
                }
            }
            let max_conn = self.connections.len().max(other.connections.len());
            connection_distance = (connection_distance + cd * disjoint as f64) / max_conn as f64;
        }

        node_distance + connection_distance
    }
}
