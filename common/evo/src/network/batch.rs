//! Evaluating a compiled network on many queries at once (a whole controller lattice): node by
//! node over all queries, so each node's function is dispatched once and its sums run as plain
//! loops over contiguous rows. Every query gets exactly the operations of a single evaluation, in
//! the same order, so the results are the same bit for bit.

use super::{Link, NodeEval};
use crate::activation::Aggregation;

/// Values of every slot for every query of a batch (slot-major rows) and one row of sums.
/// Reusing one buffer across batches avoids allocating per controller.
#[derive(Clone, Debug, Default)]
pub struct BatchBuffer {
    values: Vec<f64>,
    sums: Vec<f64>,
    len: usize,
}

impl BatchBuffer {
    /// An empty buffer; it grows to the first batch's size.
    pub fn new() -> BatchBuffer {
        BatchBuffer::default()
    }

    /// Number of queries of the last batch.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the last batch had no query.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The values of `slot` for every query of the last batch.
    pub(super) fn row(&self, slot: usize) -> &[f64] {
        &self.values[slot * self.len..(slot + 1) * self.len]
    }

    /// Sizes `slots` rows for `queries`, writes the queries' inputs (one slice per query, one
    /// value per input pin) into the first rows and zeroes the `idle` rows (slots that are
    /// never computed and read 0). Every other row is written by its node before any read, so
    /// it is not cleared. Panics if a query has another number of inputs than `num_inputs` (a
    /// caller bug).
    pub(super) fn load<Q: AsRef<[f64]>>(
        &mut self,
        slots: usize,
        num_inputs: usize,
        idle: &[usize],
        queries: impl ExactSizeIterator<Item = Q>,
    ) {
        let n = queries.len();
        self.len = n;
        self.values.resize(slots * n, 0.0);
        for &slot in idle {
            self.values[slot * n..(slot + 1) * n].fill(0.0);
        }
        self.sums.resize(n, 0.0);
        for (i, q) in queries.enumerate() {
            let q = q.as_ref();
            assert_eq!(q.len(), num_inputs, "one value per input pin");
            for (k, &v) in q.iter().enumerate() {
                self.values[k * n + i] = v;
            }
        }
    }

    /// Evaluates `evals` in order over every query of the loaded batch.
    pub(super) fn run(&mut self, evals: &[NodeEval], links: &[Link], scratch: &mut Vec<f64>) {
        let BatchBuffer { values, sums, len } = self;
        let n = *len;
        for e in evals {
            let links = &links[e.links.clone()];
            if e.aggregation == Aggregation::Sum {
                // `0.0 + v·w` first, as the single evaluation's sum starts at 0.0 (so a
                // product of −0 sums to +0 there too), then the other links in order.
                match links.split_first() {
                    None => sums.fill(0.0),
                    Some((first, rest)) => {
                        let src = &values[first.src * n..(first.src + 1) * n];
                        for (s, &v) in sums.iter_mut().zip(src) {
                            *s = 0.0 + v * first.weight;
                        }
                        for l in rest {
                            let src = &values[l.src * n..(l.src + 1) * n];
                            for (s, &v) in sums.iter_mut().zip(src) {
                                *s += v * l.weight;
                            }
                        }
                    }
                }
            } else {
                for (i, s) in sums.iter_mut().enumerate() {
                    *s = e.aggregation.apply(
                        links.iter().map(|l| values[l.src * n + i] * l.weight),
                        scratch,
                    );
                }
            }
            let out = &mut values[e.slot * n..(e.slot + 1) * n];
            e.activation.apply_affine(e.bias, e.response, sums, out);
        }
    }
}
