//! The layered feed-forward network (neat-python's `FeedForwardNetwork`).

use std::collections::HashSet;

use super::{eval_node, plan, BatchBuffer, Link, NodeEval, Slots};
use crate::error::EvoError;
use crate::genome::{ConnectionKey, Genome, NodeKey};
use crate::graph::{feed_forward_layers, required_for_output, NodeSet};

/// How nodes that cannot be scheduled are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeedForwardMode {
    /// Correct evaluation (neat-python 2.x layering): a required node without enabled inputs
    /// outputs `activation(bias)`; a cycle among the required nodes is an error.
    Correct,
    /// neat-python 0.93 exactly, as the paper ran it: nodes on a cycle (self-loops included),
    /// nodes without enabled inputs and everything downstream of them are never computed and
    /// read 0.0, so a blocked output is a constant 0 (docs/design/evolution.md §9.1).
    PaperCompat,
}

/// A compiled feed-forward network: node evaluations in layer order over flat value slots.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedForwardNetwork {
    num_inputs: usize,
    evals: Vec<NodeEval>,
    links: Vec<Link>,
    output_slots: Vec<usize>,
    /// Node slots that are never computed (they read 0).
    idle_slots: Vec<usize>,
    values: Vec<f64>,
    outputs: Vec<f64>,
    scratch: Vec<f64>,
}

impl FeedForwardNetwork {
    /// Compiles `genome` with `num_inputs` input pins and `num_outputs` outputs in `mode`.
    /// Errors on a malformed genome (dangling connection, missing output) and, in
    /// [`FeedForwardMode::Correct`], on a cycle among the nodes that feed an output.
    pub fn compile(
        genome: &Genome,
        num_inputs: usize,
        num_outputs: usize,
        mode: FeedForwardMode,
    ) -> Result<FeedForwardNetwork, EvoError> {
        let slots = Slots::new(genome, num_inputs, num_outputs)?;
        let enabled: Vec<ConnectionKey> = genome.enabled_connection_keys();
        let is_input = |k: NodeKey| k < 0;
        let outputs = 0..num_outputs as NodeKey;
        let required = required_for_output(is_input, outputs.clone(), &enabled);
        let mut seeds: Vec<NodeKey> = (1..=num_inputs as NodeKey).map(|k| -k).collect();
        if mode == FeedForwardMode::Correct {
            let fed: NodeSet = enabled.iter().map(|&(_, b)| b).collect();
            seeds.extend(required.iter().copied().filter(|k| !fed.contains(k)));
        }
        let layers = feed_forward_layers(seeds.iter().copied(), &required, &enabled);
        let mut order: Vec<NodeKey> = Vec::new();
        if mode == FeedForwardMode::Correct {
            let mut bias_nodes: Vec<NodeKey> = seeds.iter().copied().filter(|&k| k >= 0).collect();
            bias_nodes.sort_unstable();
            order.extend(bias_nodes);
        }
        order.extend(layers.into_iter().flatten());
        if mode == FeedForwardMode::Correct && order.len() < required.len() {
            let scheduled: HashSet<NodeKey> = order.iter().copied().collect();
            let mut stuck: Vec<NodeKey> = required
                .iter()
                .copied()
                .filter(|k| !scheduled.contains(k))
                .collect();
            stuck.sort_unstable();
            return Err(EvoError::CyclicNetwork {
                genome: genome.key,
                nodes: stuck,
            });
        }
        let (evals, links, output_slots) = plan(genome, &slots, &order, num_outputs, |c| c.enabled);
        let idle_slots = (num_inputs..slots.len())
            .filter(|&s| evals.iter().all(|e| e.slot != s))
            .collect();
        Ok(FeedForwardNetwork {
            num_inputs,
            evals,
            links,
            output_slots,
            idle_slots,
            values: vec![0.0; slots.len()],
            outputs: vec![0.0; num_outputs],
            scratch: Vec::new(),
        })
    }

    /// Number of input pins.
    pub fn num_inputs(&self) -> usize {
        self.num_inputs
    }

    /// Number of nodes evaluated per query.
    pub fn num_evaluated_nodes(&self) -> usize {
        self.evals.len()
    }

    /// Evaluates the network on `inputs` (one value per input pin, pin −1 first) and returns the
    /// outputs. Panics if `inputs.len()` differs from the number of input pins (a caller bug).
    #[inline]
    pub fn activate(&mut self, inputs: &[f64]) -> &[f64] {
        assert_eq!(inputs.len(), self.num_inputs, "one value per input pin");
        self.values[..self.num_inputs].copy_from_slice(inputs);
        for e in &self.evals {
            let v = eval_node(e, &self.links, &self.values, &mut self.scratch);
            self.values[e.slot] = v;
        }
        for (o, &slot) in self.outputs.iter_mut().zip(&self.output_slots) {
            *o = self.values[slot];
        }
        &self.outputs
    }

    /// Evaluates the network on every query of `queries` (each one value per input pin, pin −1
    /// first) into `batch`; read the results with [`FeedForwardNetwork::batch_output`]. Gives
    /// the same values as [`FeedForwardNetwork::activate`] query by query, bit for bit. Panics if
    /// a query has the wrong number of inputs (a caller bug).
    pub fn activate_batch<Q: AsRef<[f64]>>(
        &mut self,
        queries: impl ExactSizeIterator<Item = Q>,
        batch: &mut BatchBuffer,
    ) {
        batch.load(
            self.values.len(),
            self.num_inputs,
            &self.idle_slots,
            queries,
        );
        batch.run(&self.evals, &self.links, &mut self.scratch);
    }

    /// Output `output` of every query of the last [`FeedForwardNetwork::activate_batch`] into
    /// `batch`. Panics if `output` is not an output index.
    pub fn batch_output<'b>(&self, batch: &'b BatchBuffer, output: usize) -> &'b [f64] {
        batch.row(self.output_slots[output])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::Activation;
    use crate::genome::{ConnectionGene, NodeGene};

    fn node(key: NodeKey, bias: f64, activation: Activation) -> NodeGene {
        NodeGene::summing(key, bias, activation)
    }

    fn conn(a: NodeKey, b: NodeKey, weight: f64, enabled: bool) -> ConnectionGene {
        ConnectionGene {
            key: (a, b),
            weight,
            enabled,
        }
    }

    fn genome(nodes: Vec<NodeGene>, conns: Vec<ConnectionGene>) -> Genome {
        let mut g = Genome::empty(7);
        for n in nodes {
            g.nodes.insert(n);
        }
        for c in conns {
            g.connections.insert(c);
        }
        g
    }

    #[test]
    fn hand_computed_two_layer_network() {
        // out = identity(0.5 + 2·h + (−1)·x2), h = relu(−0.25 + 1.5·x1)
        let g = genome(
            vec![
                node(0, 0.5, Activation::Identity),
                node(1, -0.25, Activation::Relu),
            ],
            vec![
                conn(-1, 1, 1.5, true),
                conn(1, 0, 2.0, true),
                conn(-2, 0, -1.0, true),
            ],
        );
        let mut net = FeedForwardNetwork::compile(&g, 2, 1, FeedForwardMode::Correct).unwrap();
        assert_eq!(net.activate(&[1.0, 3.0]), &[0.5 + 2.0 * 1.25 - 3.0]);
        assert_eq!(net.activate(&[-1.0, 0.0]), &[0.5]);
    }

    #[test]
    fn self_loop_kills_the_output_only_in_paper_mode() {
        let mut g = genome(
            vec![node(0, 0.5, Activation::Identity)],
            vec![conn(-1, 0, 1.0, true), conn(0, 0, 1.0, true)],
        );
        let mut paper =
            FeedForwardNetwork::compile(&g, 1, 1, FeedForwardMode::PaperCompat).unwrap();
        assert_eq!(paper.activate(&[2.0]), &[0.0]);
        let err = FeedForwardNetwork::compile(&g, 1, 1, FeedForwardMode::Correct).unwrap_err();
        assert!(err.to_string().contains("cycle"), "{err}");
        g.connections.get_mut((0, 0)).unwrap().enabled = false;
        let mut net = FeedForwardNetwork::compile(&g, 1, 1, FeedForwardMode::Correct).unwrap();
        assert_eq!(net.activate(&[2.0]), &[2.5]);
    }

    #[test]
    fn orphan_outputs_give_activation_of_bias_when_correct() {
        let g = genome(
            vec![node(0, 0.2, Activation::Sigmoid)],
            vec![conn(-1, 0, 1.0, false)],
        );
        let mut net = FeedForwardNetwork::compile(&g, 1, 1, FeedForwardMode::Correct).unwrap();
        assert_eq!(net.activate(&[5.0]), &[Activation::Sigmoid.apply(0.2)]);
        let mut paper =
            FeedForwardNetwork::compile(&g, 1, 1, FeedForwardMode::PaperCompat).unwrap();
        assert_eq!(paper.activate(&[5.0]), &[0.0]);
    }

    #[test]
    fn malformed_genomes_are_errors() {
        let g = genome(
            vec![node(0, 0.0, Activation::Identity)],
            vec![conn(-3, 0, 1.0, true)],
        );
        let e = FeedForwardNetwork::compile(&g, 2, 1, FeedForwardMode::Correct).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        let g = genome(vec![node(1, 0.0, Activation::Identity)], vec![]);
        let e = FeedForwardNetwork::compile(&g, 2, 1, FeedForwardMode::Correct).unwrap_err();
        assert!(e.to_string().contains("output node 0"), "{e}");
    }
}
