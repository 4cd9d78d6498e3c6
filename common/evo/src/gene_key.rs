//! The keys that identify genes: a node's key and a connection's `(source, target)` pair (in
//! neat-python 0.93 the connection key is the innovation identity: two genes with the same key
//! are homologous), and the small sorted set of node keys the graph algorithms work on. They sit
//! beneath both the genome that holds the genes and the graph algorithms that walk them.

/// Key of a node: −1 … −num_inputs are input pins (not genes), 0 … num_outputs−1 outputs, the
/// rest hidden nodes from the population-wide counter.
pub type NodeKey = i64;

/// `(source, target)` node keys.
pub type ConnectionKey = (NodeKey, NodeKey);

/// A set of node keys kept as a sorted list: genomes hold tens of nodes, so bisection beats
/// hashing. Iterates in ascending key order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NodeSet(Vec<NodeKey>);

impl NodeSet {
    /// The empty set.
    pub fn new() -> NodeSet {
        NodeSet(Vec::new())
    }

    /// Whether `key` is in the set.
    pub fn contains(&self, key: &NodeKey) -> bool {
        self.0.binary_search(key).is_ok()
    }

    /// Adds `key`; false if it was there already.
    pub fn insert(&mut self, key: NodeKey) -> bool {
        match self.0.binary_search(&key) {
            Ok(_) => false,
            Err(i) => {
                self.0.insert(i, key);
                true
            }
        }
    }

    /// The keys, ascending.
    pub fn iter(&self) -> std::slice::Iter<'_, NodeKey> {
        self.0.iter()
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Extend<NodeKey> for NodeSet {
    fn extend<I: IntoIterator<Item = NodeKey>>(&mut self, keys: I) {
        self.0.extend(keys);
        self.0.sort_unstable();
        self.0.dedup();
    }
}

impl FromIterator<NodeKey> for NodeSet {
    fn from_iter<I: IntoIterator<Item = NodeKey>>(keys: I) -> NodeSet {
        let mut set = NodeSet::new();
        set.extend(keys);
        set
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_set_is_sorted_and_unique() {
        let mut set: NodeSet = [3, -1, 3, 0].into_iter().collect();
        assert_eq!(set.iter().copied().collect::<Vec<_>>(), vec![-1, 0, 3]);
        assert!(set.insert(1));
        assert!(!set.insert(1));
        assert!(set.contains(&1) && !set.contains(&2));
        set.extend([2, -1]);
        assert_eq!(
            set.iter().copied().collect::<Vec<_>>(),
            vec![-1, 0, 1, 2, 3]
        );
        assert_eq!(set.len(), 5);
        assert!(!set.is_empty() && NodeSet::new().is_empty());
    }
}
