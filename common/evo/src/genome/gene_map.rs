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
    /// One bit (of 64) chosen by the key, for [`GeneFinder`]'s absence filter.
    fn key_bit(&self) -> u64;
}

/// The bit of a key `(a, b)` (a node key is `(key, 0)`): the top 6 bits of a multiplicative
/// hash, so that nearby keys spread over the 64 bits.
#[inline]
pub(crate) fn key_bit(a: i64, b: i64) -> u64 {
    let h = (a as u64)
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(b as u64)
        .wrapping_mul(0xff51_afd7_ed55_8ccd);
    1 << (h >> 58)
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

    /// The OR of the genes' [`Gene::key_bit`]s: two maps whose signatures share no bit share no
    /// key.
    pub fn signature(&self) -> u64 {
        self.genes.iter().fold(0, |s, g| s | g.key_bit())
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

/// Repeated lookups of the genes of one genome in another's map (distance, crossover), faster
/// than [`GeneMap::get`] with the same answers: a 64-bit signature of the keys rules most absent
/// keys out at once, and the search starts after the previous hit, so genes that two related
/// genomes hold in the same order (a child keeps its fitter parent's order) are found at once.
pub struct GeneFinder<'a, G> {
    genes: &'a [G],
    signature: u64,
    next: usize,
}

impl<'a, G: Gene> GeneFinder<'a, G> {
    /// A finder over `map`.
    pub fn new(map: &'a GeneMap<G>) -> Self {
        GeneFinder::with_signature(map, map.signature())
    }

    /// A finder over `map` whose [`GeneMap::signature`] is known.
    pub fn with_signature(map: &'a GeneMap<G>, signature: u64) -> Self {
        GeneFinder {
            genes: &map.genes,
            signature,
            next: 0,
        }
    }

    /// The gene with the key of `gene`, if the map has one.
    #[inline]
    pub fn find(&mut self, gene: &G) -> Option<&'a G> {
        if self.signature & gene.key_bit() == 0 {
            return None;
        }
        let key = gene.key();
        let start = self.next.min(self.genes.len());
        let (front, back) = self.genes.split_at(start);
        let i = match back.iter().position(|g| g.key() == key) {
            Some(i) => start + i,
            None => front.iter().position(|g| g.key() == key)?,
        };
        self.next = i + 1;
        Some(&self.genes[i])
    }
}

impl<'a, G: Gene> IntoIterator for &'a GeneMap<G> {
    type Item = &'a G;
    type IntoIter = std::slice::Iter<'a, G>;
    fn into_iter(self) -> Self::IntoIter {
        self.genes.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::genome::ConnectionGene;

    fn map(keys: &[(i64, i64)]) -> GeneMap<ConnectionGene> {
        let mut m = GeneMap::new();
        for (i, &key) in keys.iter().enumerate() {
            m.push_new(ConnectionGene {
                key,
                weight: i as f64,
                enabled: true,
            });
        }
        m
    }

    #[test]
    fn the_finder_answers_as_get_in_any_order() {
        let other = map(&[(-1, 0), (-2, 0), (1, 0), (-1, 1), (2, 1), (7, 3)]);
        // Probes out of order, repeated, and absent.
        let probes = [
            (2, 1),
            (-1, 0),
            (5, 5),
            (7, 3),
            (-2, 0),
            (-2, 0),
            (0, -1),
            (1, 0),
        ];
        let probes: Vec<ConnectionGene> = probes.iter().map(|&k| map(&[k]).at(0).clone()).collect();
        let mut finder = GeneFinder::new(&other);
        for p in &probes {
            assert_eq!(finder.find(p), other.get(p.key), "{:?}", p.key);
        }
        let empty = map(&[]);
        assert_eq!(GeneFinder::new(&empty).find(&probes[0]), None);
        assert_eq!(empty.signature(), 0);
        assert_ne!(other.signature() & probes[0].key_bit(), 0);
    }
}
