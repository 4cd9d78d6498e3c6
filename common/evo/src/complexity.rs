//! Size measures of a genome (the paper's Table 3 reports the fittest controller's hidden nodes
//! and connections).

use serde::{Deserialize, Serialize};

use crate::genome::{ConnectionKey, Genome, NodeKey};
use crate::graph::required_for_output;

/// How big a genome is, as stored and as expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Complexity {
    /// Hidden node genes.
    pub hidden_nodes: usize,
    /// Enabled connection genes.
    pub enabled_connections: usize,
    /// Hidden nodes on an enabled path to an output (the ones that matter).
    pub expressed_hidden_nodes: usize,
    /// Enabled connections into a node on a path to an output.
    pub expressed_connections: usize,
}

impl Complexity {
    /// The measures of `genome` with `num_outputs` outputs (keys 0 … num_outputs−1).
    pub fn of(genome: &Genome, num_outputs: usize) -> Complexity {
        let is_output = |k: NodeKey| k >= 0 && (k as usize) < num_outputs;
        let enabled: Vec<ConnectionKey> = genome.enabled_connection_keys();
        let required = required_for_output(|k| k < 0, 0..num_outputs as NodeKey, &enabled);
        Complexity {
            hidden_nodes: genome.nodes.keys().filter(|&k| !is_output(k)).count(),
            enabled_connections: enabled.len(),
            expressed_hidden_nodes: required.iter().filter(|&&k| !is_output(k)).count(),
            expressed_connections: enabled.iter().filter(|(_, b)| required.contains(b)).count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::Activation;
    use crate::genome::{ConnectionGene, NodeGene};

    #[test]
    fn counts_stored_and_expressed_parts() {
        let mut g = Genome::empty(1);
        for key in [0, 1, 2] {
            g.nodes
                .insert(NodeGene::summing(key, 0.0, Activation::Identity));
        }
        // 1 feeds the output; 2 is a dead end; (-2, 0) is disabled.
        for (key, enabled) in [
            ((-1, 1), true),
            ((1, 0), true),
            ((-1, 2), true),
            ((-2, 0), false),
        ] {
            g.connections.insert(ConnectionGene {
                key,
                weight: 1.0,
                enabled,
            });
        }
        let c = Complexity::of(&g, 1);
        assert_eq!(
            c,
            Complexity {
                hidden_nodes: 2,
                enabled_connections: 3,
                expressed_hidden_nodes: 1,
                expressed_connections: 2,
            }
        );
    }
}
