//! Networks compiled from a genome into flat arrays for fast evaluation: [`FeedForwardNetwork`]
//! (layered) and [`RecurrentNetwork`] (synchronous ticks). Every node computes
//! `activation(bias + response · aggregation(value_src · weight, …))`, summing in connection
//! order as neat-python does.

mod batch;
mod feed_forward;
mod recurrent;

pub use batch::BatchBuffer;
pub use feed_forward::{FeedForwardMode, FeedForwardNetwork};
pub use recurrent::RecurrentNetwork;

use crate::activation::{Activation, Aggregation};
use crate::error::EvoError;
use crate::genome::{Genome, NodeKey};

/// One scheduled node: where its value goes and which links feed it.
#[derive(Clone, Debug, PartialEq)]
struct NodeEval {
    slot: usize,
    bias: f64,
    response: f64,
    activation: Activation,
    aggregation: Aggregation,
    links: std::ops::Range<usize>,
}

/// A link into a node: the source's value slot and the weight.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Link {
    src: usize,
    weight: f64,
}

/// Value slots of a genome: input pin `-k` at `k − 1`, node genes after, in genome order.
struct Slots {
    num_inputs: usize,
    /// (node key, slot), ascending by key.
    nodes: Vec<(NodeKey, usize)>,
}

impl Slots {
    /// Maps keys to slots and checks the genome's structure: outputs present, no connection to
    /// a missing node or an unknown input pin.
    fn new(genome: &Genome, num_inputs: usize, num_outputs: usize) -> Result<Slots, EvoError> {
        let invalid = |problem: String| EvoError::InvalidGenome {
            genome: genome.key,
            problem,
        };
        let mut nodes: Vec<(NodeKey, usize)> = Vec::with_capacity(genome.nodes.len());
        for (i, n) in genome.nodes.iter().enumerate() {
            if n.key < 0 {
                return Err(invalid(format!("node gene with input-pin key {}", n.key)));
            }
            if nodes.iter().any(|&(k, _)| k == n.key) {
                return Err(invalid(format!("node key {} appears twice", n.key)));
            }
            nodes.push((n.key, num_inputs + i));
        }
        nodes.sort_unstable();
        let slots = Slots { num_inputs, nodes };
        for o in 0..num_outputs as NodeKey {
            if slots.node_slot(o).is_none() {
                return Err(invalid(format!("output node {o} is missing")));
            }
        }
        for c in genome.connections.iter() {
            let (a, b) = c.key;
            if slots.slot(a).is_none() {
                return Err(invalid(format!(
                    "connection ({a}, {b}) from a missing node"
                )));
            }
            if b < 0 || slots.node_slot(b).is_none() {
                return Err(invalid(format!("connection ({a}, {b}) to a missing node")));
            }
        }
        Ok(slots)
    }

    fn slot(&self, key: NodeKey) -> Option<usize> {
        if key < 0 {
            let k = key.unsigned_abs() as usize;
            (k <= self.num_inputs).then(|| k - 1)
        } else {
            self.node_slot(key)
        }
    }

    /// The slot of node gene `key`.
    fn node_slot(&self, key: NodeKey) -> Option<usize> {
        self.nodes
            .binary_search_by_key(&key, |&(k, _)| k)
            .ok()
            .map(|i| self.nodes[i].1)
    }

    fn len(&self) -> usize {
        self.num_inputs + self.nodes.len()
    }
}

/// The evaluation plan of `order`'s nodes: one [`NodeEval`] per node, in order, each reading the
/// connections into it that `keep` accepts (in genome order, so sums follow neat-python's order),
/// plus the slots of the outputs. Shared by the feed-forward and the recurrent network.
fn plan(
    genome: &Genome,
    slots: &Slots,
    order: &[NodeKey],
    num_outputs: usize,
    keep: impl Fn(&crate::genome::ConnectionGene) -> bool,
) -> (Vec<NodeEval>, Vec<Link>, Vec<usize>) {
    let mut evals = Vec::with_capacity(order.len());
    let mut links = Vec::new();
    for &key in order {
        let node = genome.nodes.get(key).expect("slots checked every node");
        let start = links.len();
        for c in genome
            .connections
            .iter()
            .filter(|c| c.key.1 == key && keep(c))
        {
            links.push(Link {
                src: slots.slot(c.key.0).expect("slots checked every source"),
                weight: c.weight,
            });
        }
        evals.push(NodeEval {
            slot: slots.slot(key).expect("node has a slot"),
            bias: node.bias,
            response: node.response,
            activation: node.activation,
            aggregation: node.aggregation,
            links: start..links.len(),
        });
    }
    let output_slots = (0..num_outputs as NodeKey)
        .map(|o| slots.slot(o).expect("outputs checked"))
        .collect();
    (evals, links, output_slots)
}

/// Evaluates one node from `values` (the fast path sums without an iterator adaptor chain).
#[inline(always)]
fn eval_node(e: &NodeEval, links: &[Link], values: &[f64], scratch: &mut Vec<f64>) -> f64 {
    let links = &links[e.links.clone()];
    let s = match e.aggregation {
        Aggregation::Sum => {
            let mut s = 0.0;
            for l in links {
                s += values[l.src] * l.weight;
            }
            s
        }
        agg => agg.apply(links.iter().map(|l| values[l.src] * l.weight), scratch),
    };
    e.activation.apply(e.bias + e.response * s)
}
