//! Species and speciation (neat-python's `DefaultSpeciesSet.speciate`, docs/design/evolution.md §4),
//! iterating in ascending key order as neat-python 2.0 does so the result is deterministic.
//! Every existing species keeps its closest genome as the new representative with no threshold
//! test; species end only through stagnation.

use serde::{Deserialize, Serialize};

use crate::config::NeatConfig;
use crate::genome::{Genome, GenomeKey, KeySignature};

/// Key of a species, from 1.
pub type SpeciesKey = u64;

/// A species: its representative, members and fitness history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Species {
    /// Unique key.
    pub key: SpeciesKey,
    /// Generation in which it was founded.
    pub created: u32,
    /// Last generation in which its species fitness improved.
    pub last_improved: u32,
    /// The genome new members are compared with.
    pub representative: Genome,
    /// Member genome keys, representative first.
    pub members: Vec<GenomeKey>,
    /// Species fitness of the last evaluated generation (`None`: no successful member).
    pub fitness: Option<f64>,
    /// Adjusted fitness of the last reproduction.
    pub adjusted_fitness: Option<f64>,
    /// Species fitness per evaluated generation.
    pub fitness_history: Vec<Option<f64>>,
}

/// A species being formed by [`SpeciesSet::speciate`].
struct Group {
    key: SpeciesKey,
    /// Population index of the representative.
    rep: usize,
    /// Population indices of the members, representative first.
    members: Vec<usize>,
    /// The row of already computed distances from the representative, if it has one.
    known_row: Option<usize>,
}

/// All species of a run and the species-key counter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeciesSet {
    /// Species in ascending key order.
    pub species: Vec<Species>,
    next_key: SpeciesKey,
}

impl Default for SpeciesSet {
    fn default() -> Self {
        SpeciesSet::new()
    }
}

impl SpeciesSet {
    /// No species yet.
    pub fn new() -> SpeciesSet {
        SpeciesSet {
            species: Vec::new(),
            next_key: 1,
        }
    }

    /// Partitions `population` into species in `generation`.
    pub fn speciate(&mut self, config: &NeatConfig, population: &[Genome], generation: u32) {
        let g = &config.genome;
        let threshold = config.species_set.compatibility_threshold;
        // Genome indices ascending by key; a taken genome is marked and skipped.
        let mut by_key: Vec<(GenomeKey, usize)> = population
            .iter()
            .enumerate()
            .map(|(i, g)| (g.key, i))
            .collect();
        by_key.sort_unstable();
        let mut taken = vec![false; population.len()];
        let n = population.len();
        let signatures: Vec<KeySignature> = population.iter().map(Genome::key_signature).collect();
        // Distances from each old representative to every genome still unspeciated then.
        let mut known = vec![f64::NAN; self.species.len() * n];
        let mut groups: Vec<Group> = Vec::new();
        for (si, s) in self.species.iter().enumerate() {
            let row = &mut known[si * n..(si + 1) * n];
            let mut best: Option<(f64, usize)> = None;
            for &(_, i) in by_key.iter().filter(|&&(_, i)| !taken[i]) {
                let d = s
                    .representative
                    .distance_with(&population[i], signatures[i], g);
                row[i] = d;
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, i));
                }
            }
            // More species than genomes can only happen in degenerate configs: the species
            // without a genome ends here.
            if let Some((_, i)) = best {
                taken[i] = true;
                // An unchanged representative (an elite that stayed it) has the distances
                // just computed: the same genes in the same order give the same bits.
                let same = s.representative == population[i];
                groups.push(Group {
                    key: s.key,
                    rep: i,
                    members: vec![i],
                    known_row: same.then_some(si),
                });
            }
        }
        for &(_, i) in &by_key {
            if taken[i] {
                continue;
            }
            let mut best: Option<(f64, usize)> = None;
            for (gi, group) in groups.iter().enumerate() {
                let d = match group.known_row {
                    Some(row) => known[row * n + i],
                    None => population[group.rep].distance_with(&population[i], signatures[i], g),
                };
                if d < threshold && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, gi));
                }
            }
            match best {
                Some((_, gi)) => groups[gi].members.push(i),
                None => {
                    let key = self.next_key;
                    self.next_key += 1;
                    groups.push(Group {
                        key,
                        rep: i,
                        members: vec![i],
                        known_row: None,
                    });
                }
            }
        }
        let mut old = std::mem::take(&mut self.species);
        for Group {
            key, rep, members, ..
        } in groups
        {
            let members: Vec<GenomeKey> = members.iter().map(|&i| population[i].key).collect();
            let representative = population[rep].clone();
            match old.iter().position(|s| s.key == key) {
                Some(pos) => {
                    let mut s = old.swap_remove(pos);
                    s.representative = representative;
                    s.members = members;
                    self.species.push(s);
                }
                None => self.species.push(Species {
                    key,
                    created: generation,
                    last_improved: generation,
                    representative,
                    members,
                    fitness: None,
                    adjusted_fitness: None,
                    fitness_history: Vec::new(),
                }),
            }
        }
        self.species.sort_by_key(|s| s.key);
    }
}
