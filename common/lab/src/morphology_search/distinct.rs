//! Distinct designs: how different two designs are, and the archive of the best designs that
//! differ enough from each other and from the reference morphologies (the published BHAs).
//!
//! The measure: the fraction of lattice cells whose material differs. Two designs are distinct
//! when it is at least `min_difference` (0.10 by default: 128 of the 1280 cells).

use serde::{Deserialize, Serialize};

/// The fraction of cells in which `a` and `b` differ (1 if their lengths differ).
pub fn difference(a: &[u8], b: &[u8]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return 1.0;
    }
    let differing = a.iter().zip(b).filter(|(x, y)| x != y).count();
    differing as f64 / a.len() as f64
}

/// A scored design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Material id per cell (z, y, x order, x fastest).
    pub cells: Vec<u8>,
    /// Its score: tip displacement under the uniform-phase controller, in voxel lengths.
    pub fitness: f64,
    /// The generation that found it.
    pub generation: u32,
    /// The key of the genome that encodes it.
    pub genome_key: u64,
}

/// A morphology the designs must differ from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Its name (the file's key, e.g. "AFPO").
    pub name: String,
    /// Where it came from (the file as given on the command line).
    pub source: String,
    /// Material id per cell.
    pub cells: Vec<u8>,
}

/// The best distinct designs found so far, fittest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Archive {
    /// At most `capacity` designs, fittest first, pairwise distinct and distinct from every
    /// reference.
    pub designs: Vec<Design>,
    /// How many designs it keeps.
    pub capacity: usize,
    /// The smallest [`difference`] between two kept designs, and between a kept design and a
    /// reference.
    pub min_difference: f64,
}

impl Archive {
    /// An empty archive.
    pub fn new(capacity: usize, min_difference: f64) -> Archive {
        Archive {
            designs: Vec::new(),
            capacity,
            min_difference,
        }
    }

    /// Merges `candidates` (in a fixed order) into the archive: drops those too close to a
    /// reference, sorts everything by fitness (stable: on a tie the earlier design wins), then
    /// keeps greedily each design that is distinct from every design kept before it, up to the
    /// capacity. A pure function of the archive and the candidates.
    pub fn offer(&mut self, candidates: Vec<Design>, references: &[Reference]) {
        let mut pool = std::mem::take(&mut self.designs);
        pool.extend(candidates.into_iter().filter(|d| {
            references
                .iter()
                .all(|r| difference(&d.cells, &r.cells) >= self.min_difference)
        }));
        pool.sort_by(|a, b| b.fitness.total_cmp(&a.fitness));
        for design in pool {
            if self.designs.len() == self.capacity {
                break;
            }
            if self
                .designs
                .iter()
                .all(|kept| difference(&kept.cells, &design.cells) >= self.min_difference)
            {
                self.designs.push(design);
            }
        }
    }

    /// The smallest difference of design `index` to the other kept designs and the references
    /// (1 if there is nothing to compare with).
    pub fn nearest(&self, index: usize, references: &[Reference]) -> f64 {
        let cells = &self.designs[index].cells;
        self.designs
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != index)
            .map(|(_, d)| difference(cells, &d.cells))
            .chain(references.iter().map(|r| difference(cells, &r.cells)))
            .fold(1.0, f64::min)
    }
}
