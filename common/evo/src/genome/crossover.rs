//! `configure_crossover` of neat-python 0.93 (docs/design/evolution.md §6.4).

use rand::Rng;

use super::{GeneFinder, GeneMap, Genome, GenomeKey};

impl Genome {
    /// The child of two parents with fitness ranks `fitness1`, `fitness2` (`None` = failed,
    /// below any fitness). The fitter parent (the second one on ties, as in neat-python) gives
    /// every gene it has; genes both parents have are mixed attribute by attribute; genes only
    /// the other parent has are not inherited.
    pub fn crossover<R: Rng + ?Sized>(
        key: GenomeKey,
        genome1: &Genome,
        fitness1: Option<f64>,
        genome2: &Genome,
        fitness2: Option<f64>,
        rng: &mut R,
    ) -> Genome {
        let first_fitter = match (fitness1, fitness2) {
            (Some(a), Some(b)) => a > b,
            (Some(_), None) => true,
            (None, _) => false,
        };
        let (p1, p2) = if first_fitter {
            (genome1, genome2)
        } else {
            (genome2, genome1)
        };
        // The child takes p1's keys, which are unique: genes are appended without a search.
        let mut child = Genome {
            key,
            nodes: GeneMap::with_capacity(p1.nodes.len() + 1),
            connections: GeneMap::with_capacity(p1.connections.len() + 3),
        };
        let mut finder = GeneFinder::new(&p2.connections);
        for c1 in p1.connections.iter() {
            let gene = match finder.find(c1) {
                Some(c2) => c1.crossover(c2, rng),
                None => c1.clone(),
            };
            child.connections.push_new(gene);
        }
        let mut finder = GeneFinder::new(&p2.nodes);
        for n1 in p1.nodes.iter() {
            let gene = match finder.find(n1) {
                Some(n2) => n1.crossover(n2, rng),
                None => n1.clone(),
            };
            child.nodes.push_new(gene);
        }
        child
    }
}
