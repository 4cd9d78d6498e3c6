//! An insertion-ordered map of genes keyed by their own key, like the Python dicts neat-python
//! keeps genes in: iteration order is insertion order, which fixes the order of RNG draws and of
//! floating-point sums. Genomes hold tens of genes, so lookups scan a `Vec`.

use serde::{Deserialize, Serialize};

/// A gene that knows its key.
pub trait Gene {
    /// The key type.
    type Key: Copy + Eq + std::fmt::Debug;
    /// The gene's key.
    fn key(&self) -> Self::Key;
}

/// Genes in insertion order, unique by key. Serialises as a plain list of genes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct GeneMap<G> {
    genes: Vec<G>,
}

impl<G> Default for GeneMap<G> {
    fn default() -> Self {
        GeneMap { genes: Vec::new() }
    }
}

impl<G: Gene> GeneMap<G> {
    /// An empty map.
    pub fn new() -> Self {
        GeneMap { genes: Vec::new() }
    }

    /// An empty map with room for `n` genes.
    pub fn with_capacity(n: usize) -> Self {
        GeneMap {
            genes: Vec::with_capacity(n),
        }
    }

    /// Number of genes.
    pub fn len(&self) -> usize {
        self.genes.len()
    }

    /// Whether there are no genes.
    pub fn is_empty(&self) -> bool {
        self.genes.is_empty()
    }

    /// Position of the gene with `key`.
    pub fn position(&self, key: G::Key) -> Option<usize> {
        self.genes.iter().position(|g| g.key() == key)
    }

    /// The gene with `key`.
    pub fn get(&self, key: G::Key) -> Option<&G> {
        self.genes.iter().find(|g| g.key() == key)
    }

    /// The gene with `key`, mutably.
    pub fn get_mut(&mut self, key: G::Key) -> Option<&mut G> {
        self.genes.iter_mut().find(|g| g.key() == key)
    }

    /// Whether a gene has `key`.
    pub fn contains_key(&self, key: G::Key) -> bool {
        self.position(key).is_some()
    }

    /// Inserts `gene`: replaces a gene with the same key in place (keeping its position, as a
    /// Python dict assignment does), otherwise appends it.
    pub fn insert(&mut self, gene: G) {
        match self.position(gene.key()) {
            Some(i) => self.genes[i] = gene,
            None => self.genes.push(gene),
        }
    }

    /// Appends `gene`, whose key the caller knows is not in the map yet (a child built from one
    /// parent's unique keys): no search, unlike [`GeneMap::insert`]. Checked in debug builds.
    pub fn push_new(&mut self, gene: G) {
        debug_assert!(
            !self.contains_key(gene.key()),
            "key {:?} is taken",
            gene.key()
        );
        self.genes.push(gene);
    }

    /// The gene with `key`, searched from position `hint` on and then from the start: as fast
    /// as an index when genes of two related genomes sit at the same positions (a child keeps
    /// its fitter parent's order), and as [`GeneMap::get`] otherwise. Returns its position too.
    #[inline]
    pub fn get_from(&self, key: G::Key, hint: usize) -> Option<(usize, &G)> {
        let hint = hint.min(self.genes.len());
        let (front, back) = self.genes.split_at(hint);
        back.iter()
            .position(|g| g.key() == key)
            .map(|i| i + hint)
            .or_else(|| front.iter().position(|g| g.key() == key))
            .map(|i| (i, &self.genes[i]))
    }

    /// Removes and returns the gene with `key`, keeping the order of the others.
    pub fn remove(&mut self, key: G::Key) -> Option<G> {
        self.position(key).map(|i| self.genes.remove(i))
    }

    /// Keeps only the genes for which `keep` is true, in order.
    pub fn retain(&mut self, keep: impl FnMut(&G) -> bool) {
        self.genes.retain(keep);
    }

    /// The genes in insertion order.
    pub fn iter(&self) -> std::slice::Iter<'_, G> {
        self.genes.iter()
    }

    /// The genes in insertion order, mutably (keys must not be changed).
    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, G> {
        self.genes.iter_mut()
    }

    /// The keys in insertion order.
    pub fn keys(&self) -> impl Iterator<Item = G::Key> + '_ {
        self.genes.iter().map(Gene::key)
    }

    /// The gene at insertion position `i`.
    pub fn at(&self, i: usize) -> &G {
        &self.genes[i]
    }

    /// The gene at insertion position `i`, mutably.
    pub fn at_mut(&mut self, i: usize) -> &mut G {
        &mut self.genes[i]
    }

    /// The genes as a slice, in insertion order.
    pub fn as_slice(&self) -> &[G] {
        &self.genes
    }
}

impl<'a, G: Gene> IntoIterator for &'a GeneMap<G> {
    type Item = &'a G;
    type IntoIter = std::slice::Iter<'a, G>;
    fn into_iter(self) -> Self::IntoIter {
        self.genes.iter()
    }
}
