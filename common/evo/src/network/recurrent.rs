//! The recurrent network (neat-python's `RecurrentNetwork`): every tick computes every evaluated
//! node from the previous tick's values (a synchronous update), so a signal needs k ticks to
//! cross k links.

use super::{eval_node, plan, Link, NodeEval, Slots};
use crate::error::EvoError;
use crate::genome::{ConnectionKey, Genome, NodeKey};
use crate::graph::required_for_output;

/// A compiled recurrent network with two value buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct RecurrentNetwork {
    num_inputs: usize,
    evals: Vec<NodeEval>,
    links: Vec<Link>,
    output_slots: Vec<usize>,
    current: Vec<f64>,
    next: Vec<f64>,
    outputs: Vec<f64>,
    scratch: Vec<f64>,
}

impl RecurrentNetwork {
    /// Compiles `genome` as neat-python 0.93 does: the required nodes are found over all
    /// connection keys (disabled ones included), an enabled link is kept when its source or
    /// target is required, and only nodes with a kept incoming link are evaluated; the others
    /// (outputs included) stay 0.
    pub fn compile(
        genome: &Genome,
        num_inputs: usize,
        num_outputs: usize,
    ) -> Result<RecurrentNetwork, EvoError> {
        let slots = Slots::new(genome, num_inputs, num_outputs)?;
        let all: Vec<ConnectionKey> = genome.connection_keys();
        let required = required_for_output(|k| k < 0, 0..num_outputs as NodeKey, &all);
        let kept = |c: &&crate::genome::ConnectionGene| {
            c.enabled && (required.contains(&c.key.0) || required.contains(&c.key.1))
        };
        // Nodes in order of their first kept incoming link (neat-python's dict order).
        let mut order: Vec<NodeKey> = Vec::new();
        for c in genome.connections.iter().filter(kept) {
            if !order.contains(&c.key.1) {
                order.push(c.key.1);
            }
        }
        let (evals, links, output_slots) = plan(genome, &slots, &order, num_outputs, |c| kept(&c));
        Ok(RecurrentNetwork {
            num_inputs,
            evals,
            links,
            output_slots,
            current: vec![0.0; slots.len()],
            next: vec![0.0; slots.len()],
            outputs: vec![0.0; num_outputs],
            scratch: Vec::new(),
        })
    }

    /// Zeroes every value (the state between independent queries).
    pub fn reset(&mut self) {
        self.current.fill(0.0);
        self.next.fill(0.0);
    }

    /// One synchronous tick on `inputs`; returns the outputs after it. Panics if `inputs.len()`
    /// differs from the number of input pins (a caller bug).
    pub fn activate(&mut self, inputs: &[f64]) -> &[f64] {
        assert_eq!(inputs.len(), self.num_inputs, "one value per input pin");
        self.current[..self.num_inputs].copy_from_slice(inputs);
        self.next[..self.num_inputs].copy_from_slice(inputs);
        for e in &self.evals {
            self.next[e.slot] = eval_node(e, &self.links, &self.current, &mut self.scratch);
        }
        std::mem::swap(&mut self.current, &mut self.next);
        for (o, &slot) in self.outputs.iter_mut().zip(&self.output_slots) {
            *o = self.current[slot];
        }
        &self.outputs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::Activation;
    use crate::genome::{ConnectionGene, NodeGene};

    #[test]
    fn signal_needs_one_tick_per_link_and_self_loops_accumulate() {
        let mut g = Genome::empty(1);
        for key in [0, 1] {
            g.nodes
                .insert(NodeGene::summing(key, 0.0, Activation::Identity));
        }
        for (key, weight) in [((-1, 1), 2.0), ((1, 0), 1.0), ((0, 0), 0.5)] {
            g.connections.insert(ConnectionGene {
                key,
                weight,
                enabled: true,
            });
        }
        let mut net = RecurrentNetwork::compile(&g, 1, 1).unwrap();
        assert_eq!(net.activate(&[1.0]), &[0.0]);
        assert_eq!(net.activate(&[1.0]), &[2.0]);
        assert_eq!(net.activate(&[1.0]), &[3.0]);
        net.reset();
        assert_eq!(net.activate(&[1.0]), &[0.0]);
    }
}
