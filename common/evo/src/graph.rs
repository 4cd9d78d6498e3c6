//! Graph algorithms on connection keys, as neat-python's `neat/graphs.py` defines them: the
//! cycle test of add-connection, the nodes required for the outputs, and the feed-forward layers.

pub use crate::gene_key::{ConnectionKey, NodeKey, NodeSet};

/// Whether adding `test` to `connections` would close a cycle (a self-loop counts). The
/// visited set is a small list: genomes hold tens of nodes, so a scan beats hashing.
pub fn creates_cycle<I>(connections: I, test: ConnectionKey) -> bool
where
    I: IntoIterator<Item = ConnectionKey> + Clone,
{
    let (i, o) = test;
    if i == o {
        return true;
    }
    let mut visited: Vec<NodeKey> = vec![o];
    loop {
        let mut added = 0;
        for (a, b) in connections.clone() {
            if visited.contains(&a) && !visited.contains(&b) {
                if b == i {
                    return true;
                }
                visited.push(b);
                added += 1;
            }
        }
        if added == 0 {
            return false;
        }
    }
}

/// The non-input nodes that have a path to an output through `connections` (outputs included).
pub fn required_for_output(
    is_input: impl Fn(NodeKey) -> bool,
    outputs: impl IntoIterator<Item = NodeKey>,
    connections: &[ConnectionKey],
) -> NodeSet {
    let mut required: NodeSet = outputs.into_iter().collect();
    let mut frontier = required.clone();
    loop {
        let t: NodeSet = connections
            .iter()
            .filter(|(a, b)| frontier.contains(b) && !frontier.contains(a))
            .map(|&(a, _)| a)
            .collect();
        if t.is_empty() {
            break;
        }
        let layer: Vec<NodeKey> = t.iter().copied().filter(|&x| !is_input(x)).collect();
        if layer.is_empty() {
            break;
        }
        required.extend(layer);
        frontier.extend(t.iter().copied());
    }
    required
}

/// Feed-forward layers of the `required` nodes: starting from `seeds` (the inputs, and in
/// neat-python 2.x the required nodes without incoming links), each layer holds the required
/// nodes fed by the scheduled set whose every incoming link comes from it. Nodes on a cycle,
/// and everything downstream of one, are never scheduled. Layer members are sorted by key.
pub fn feed_forward_layers(
    seeds: impl IntoIterator<Item = NodeKey>,
    required: &NodeSet,
    connections: &[ConnectionKey],
) -> Vec<Vec<NodeKey>> {
    let mut scheduled: NodeSet = seeds.into_iter().collect();
    let mut layers = Vec::new();
    loop {
        let candidates: NodeSet = connections
            .iter()
            .filter(|(a, b)| scheduled.contains(a) && !scheduled.contains(b))
            .map(|&(_, b)| b)
            .collect();
        let mut layer: Vec<NodeKey> = candidates
            .iter()
            .copied()
            .filter(|n| {
                required.contains(n)
                    && connections
                        .iter()
                        .filter(|(_, b)| b == n)
                        .all(|(a, _)| scheduled.contains(a))
            })
            .collect();
        if layer.is_empty() {
            break;
        }
        layer.sort_unstable();
        scheduled.extend(layer.iter().copied());
        layers.push(layer);
    }
    layers
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycles() {
        let c = [(-1, 1), (1, 2), (2, 0)];
        assert!(creates_cycle(c, (0, 1)));
        assert!(creates_cycle(c, (2, 2)));
        assert!(!creates_cycle(c, (-1, 0)));
        assert!(!creates_cycle(c, (1, 0)));
    }

    #[test]
    fn required_and_layers() {
        // -1 → 1 → 0, -2 → 0, 3 dangling (no path to the output), 2 fed by 1 only.
        let c = [(-1, 1), (1, 0), (-2, 0), (1, 3), (2, 0)];
        let req = required_for_output(|k| k < 0, [0], &c);
        assert_eq!(req.iter().copied().collect::<Vec<_>>(), vec![0, 1, 2]);
        let layers = feed_forward_layers([-1, -2], &req, &c);
        // 2 has no inputs, so 0 is never scheduled in 0.93's layering.
        assert_eq!(layers, vec![vec![1]]);
        let layers = feed_forward_layers([-1, -2, 2], &req, &c);
        assert_eq!(layers, vec![vec![1], vec![0]]);
    }
}
