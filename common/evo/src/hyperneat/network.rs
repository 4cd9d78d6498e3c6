//! The substrate network a CPPN paints, compiled to flat arrays for fast per-cell queries.

use serde::{Deserialize, Serialize};

use super::{Cppn, Substrate, SubstrateActivation, WeightMapping, CONTROLLER_INPUTS};

/// The size of a decoded substrate network, as the paper's Table 3 counts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SubstrateComplexity {
    /// Hidden neurons with a path of expressed links to the output (the others cannot affect
    /// the controller).
    pub hidden_neurons: usize,
    /// Expressed links (CPPN output above the threshold), anywhere in the substrate.
    pub links: usize,
    /// Expressed links on a path to the output (into a neuron that has one): the links the
    /// controller actually computes.
    pub active_links: usize,
}

/// One evaluated neuron of the compiled network.
#[derive(Clone, Debug)]
struct CompiledNeuron {
    /// Its slot in the value buffer.
    slot: u32,
    /// Its bias.
    bias: f64,
    /// One past its last link in the link arrays (links are stored neuron after neuron).
    links_end: u32,
}

/// A substrate with its link weights and biases painted by a CPPN, compiled to flat arrays.
/// Only neurons with a path to the output are kept, in feed-forward order. The value buffer
/// holds the input neurons first, then every other neuron in layer order.
#[derive(Clone, Debug)]
pub struct SubstrateNetwork {
    input_channels: Vec<usize>,
    neurons: Vec<CompiledNeuron>,
    link_sources: Vec<u32>,
    link_weights: Vec<f64>,
    slots: usize,
    output: usize,
    activation: SubstrateActivation,
    complexity: SubstrateComplexity,
}

impl SubstrateNetwork {
    /// Queries `cppn` once per candidate link, `(x_src, y_src, x_dst, y_dst)`, and once per
    /// non-input neuron for its bias ([`WeightMapping::bias_query`], by default
    /// `(x_dst, y_dst, 0, 0)`), maps the outputs with `mapping`, and compiles the result.
    pub fn build(substrate: &Substrate, mapping: &WeightMapping, cppn: &mut impl Cppn) -> Self {
        let layers = substrate.layers();
        let mut first_slot = Vec::with_capacity(layers.len());
        let mut slots = 0;
        for layer in layers {
            first_slot.push(slots);
            slots += layer.neurons.len();
        }
        // Every non-input neuron with its bias and its expressed links, in slot order.
        let mut biases = vec![0.0; slots];
        let mut links_end = vec![0usize; slots];
        let mut link_sources: Vec<u32> = Vec::new();
        let mut link_weights: Vec<f64> = Vec::new();
        for (l, layer) in layers.iter().enumerate().skip(1) {
            for (j, dst) in layer.neurons.iter().enumerate() {
                let slot = first_slot[l] + j;
                biases[slot] = mapping.bias(cppn.query(mapping.bias_query(*dst)));
                for &s in &layer.sources {
                    for (k, src) in layers[s].neurons.iter().enumerate() {
                        if let Some(w) = mapping.weight(cppn.query([src.x, src.y, dst.x, dst.y])) {
                            link_sources.push(slot_u32(first_slot[s] + k));
                            link_weights.push(w);
                        }
                    }
                }
                links_end[slot] = link_sources.len();
            }
        }
        let links_start = |slot: usize| if slot == 0 { 0 } else { links_end[slot - 1] };
        let inputs = layers[0].neurons.len();

        // Backward closure from the output: sources always sit in earlier slots, so one
        // descending pass marks every neuron with a path to the output.
        let output = slots - 1;
        let mut needed = vec![false; slots];
        needed[output] = true;
        for slot in (inputs..slots).rev() {
            if needed[slot] {
                for &src in &link_sources[links_start(slot)..links_end[slot]] {
                    needed[src as usize] = true;
                }
            }
        }

        let mut network = SubstrateNetwork {
            input_channels: substrate.input_channels().to_vec(),
            neurons: Vec::new(),
            link_sources: Vec::new(),
            link_weights: Vec::new(),
            slots,
            output,
            activation: substrate.activation(),
            complexity: SubstrateComplexity {
                hidden_neurons: needed[inputs..output].iter().filter(|&&n| n).count(),
                links: link_sources.len(),
                active_links: 0,
            },
        };
        for slot in (inputs..slots).filter(|&s| needed[s]) {
            let range = links_start(slot)..links_end[slot];
            network
                .link_sources
                .extend_from_slice(&link_sources[range.clone()]);
            network.link_weights.extend_from_slice(&link_weights[range]);
            network.neurons.push(CompiledNeuron {
                slot: slot_u32(slot),
                bias: biases[slot],
                links_end: slot_u32(network.link_sources.len()),
            });
        }
        network.complexity.active_links = network.link_sources.len();
        network
    }

    /// The network's size (the paper's Table 3 measures).
    pub fn complexity(&self) -> SubstrateComplexity {
        self.complexity
    }

    /// A value buffer of the right size for [`SubstrateNetwork::activate`].
    pub fn scratch(&self) -> Vec<f64> {
        vec![0.0; self.slots]
    }

    /// The links of each compiled neuron, in order.
    fn neuron_links(&self) -> impl Iterator<Item = (&CompiledNeuron, &[u32], &[f64])> + '_ {
        let mut start = 0;
        self.neurons.iter().map(move |neuron| {
            let range = start..neuron.links_end as usize;
            start = range.end;
            (
                neuron,
                &self.link_sources[range.clone()],
                &self.link_weights[range],
            )
        })
    }

    /// The output neuron's value for one cell's controller inputs `(x, y, z, material)`. Every
    /// neuron computes `activation((Σ vᵢ·wᵢ) + bias)` (ReLU in the paper), summing its links in order from 0. `values` is
    /// a buffer from [`SubstrateNetwork::scratch`], reused between calls to avoid allocation.
    pub fn activate(&self, inputs: [f64; CONTROLLER_INPUTS], values: &mut [f64]) -> f64 {
        for (value, &channel) in values.iter_mut().zip(&self.input_channels) {
            *value = inputs[channel];
        }
        for (neuron, sources, weights) in self.neuron_links() {
            let mut sum = 0.0;
            for (&src, &w) in sources.iter().zip(weights) {
                sum += values[src as usize] * w;
            }
            values[neuron.slot as usize] = self.activation.apply(sum + neuron.bias);
        }
        values[self.output]
    }

    /// The output for many cells at once, bit-identical to [`SubstrateNetwork::activate`] per
    /// cell. Cells are processed in blocks of [`BLOCK`], one contiguous row of values per neuron,
    /// so every link is one vectorisable multiply-add over the block. `emit` receives the output
    /// of each cell in order.
    pub fn activate_all(&self, cells: &[[f64; CONTROLLER_INPUTS]], mut emit: impl FnMut(f64)) {
        let mut rows = vec![0.0; self.slots * BLOCK];
        for block in cells.chunks(BLOCK) {
            for (i, &channel) in self.input_channels.iter().enumerate() {
                let row = &mut rows[i * BLOCK..(i + 1) * BLOCK];
                for (value, cell) in row.iter_mut().zip(block) {
                    *value = cell[channel];
                }
            }
            for (neuron, sources, weights) in self.neuron_links() {
                // Sources sit in earlier slots, so they are all in `before`.
                let (before, rest) = rows.split_at_mut(neuron.slot as usize * BLOCK);
                let sum = &mut rest[..BLOCK];
                sum.fill(0.0);
                for (&src, &w) in sources.iter().zip(weights) {
                    let src = &before[src as usize * BLOCK..(src as usize + 1) * BLOCK];
                    for (s, &v) in sum.iter_mut().zip(src) {
                        *s += v * w;
                    }
                }
                let activation = self.activation;
                for s in sum.iter_mut() {
                    *s = activation.apply(*s + neuron.bias);
                }
            }
            let output = &rows[self.output * BLOCK..self.output * BLOCK + block.len()];
            output.iter().copied().for_each(&mut emit);
        }
    }
}

/// Cells evaluated together by [`SubstrateNetwork::activate_all`]: a block's rows for the
/// paper's substrate (18 neurons × 128 cells × 8 bytes = 18 KiB) fit in the L1 cache.
pub const BLOCK: usize = 128;

/// Slot and link indices fit in `u32`: [`Substrate::new`] bounds the candidate links.
fn slot_u32(i: usize) -> u32 {
    u32::try_from(i).expect("Substrate::new bounds the substrate's size")
}
