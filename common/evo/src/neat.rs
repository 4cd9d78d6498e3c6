//! The NEAT algorithm driven by ask/tell: [`Neat`] holds the population, species, counters and
//! best genome; [`Algorithm::tell`] records a generation's evaluations and breeds the next one
//! (stagnation, adjusted fitness, exact spawn allocation, elitism, crossover + mutation,
//! speciation), as neat-python 0.93's `Population.run` loop does (docs/design/evolution.md §7).
//!
//! Randomness: the initial population uses stream 0 of the run's seed, the reproduction after
//! generation `g` uses [`generation_rng`]`(seed, g)`; nothing else draws. So the whole state
//! serialises (a checkpoint), and a resumed run continues bit for bit.

use rand::SeedableRng;
use rand::{Rng, RngExt};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::algorithm::{
    fitness_rank, generation_rng, told_ranks, Algorithm, Evaluation, GenerationReport,
};
use crate::config::{FitnessCriterion, NeatConfig};
use crate::error::EvoError;
use crate::genome::{Genome, GenomeKey, NodeKeyCounter};
use crate::reproduction::compute_spawn;
use crate::species::{Species, SpeciesSet};
use crate::stagnation::{self, rank_cmp};

/// Positions of a population's genomes by key: a sorted list searched by bisection (cheaper than
/// hashing for a few hundred keys).
struct KeyIndex(Vec<(GenomeKey, usize)>);

impl KeyIndex {
    fn new(population: &[Genome]) -> KeyIndex {
        let mut keys: Vec<(GenomeKey, usize)> = population
            .iter()
            .enumerate()
            .map(|(i, g)| (g.key, i))
            .collect();
        keys.sort_unstable();
        KeyIndex(keys)
    }

    /// The position of the genome with `key`, if it is in the population.
    fn get(&self, key: GenomeKey) -> Option<usize> {
        self.0
            .binary_search_by_key(&key, |&(k, _)| k)
            .ok()
            .map(|i| self.0[i].1)
    }

    /// The position of a member of the population (species members always are).
    fn position(&self, key: GenomeKey) -> usize {
        self.get(key)
            .expect("species members are in the population")
    }
}

/// NEAT as an ask/tell [`Algorithm`] over [`Genome`]s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Neat {
    config: NeatConfig,
    seed: u64,
    generation: u32,
    population: Vec<Genome>,
    species: SpeciesSet,
    node_keys: NodeKeyCounter,
    next_genome_key: GenomeKey,
    best: Option<(Genome, f64)>,
}

impl Neat {
    /// A run with `config` and `seed`: the initial population, speciated in generation 0.
    pub fn new(config: NeatConfig, seed: u64) -> Result<Neat, EvoError> {
        config.validate()?;
        let mut neat = Neat {
            config,
            seed,
            generation: 0,
            population: Vec::new(),
            species: SpeciesSet::new(),
            node_keys: NodeKeyCounter::new(),
            next_genome_key: 1,
            best: None,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(0);
        neat.population = neat.new_population(&mut rng);
        neat.species
            .speciate(&neat.config, &neat.population, neat.generation);
        Ok(neat)
    }

    fn new_population<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Vec<Genome> {
        (0..self.config.pop_size)
            .map(|_| {
                let key = self.next_genome_key;
                self.next_genome_key += 1;
                Genome::new_initial(key, &self.config.genome, &mut self.node_keys, rng)
            })
            .collect()
    }

    /// The configuration.
    pub fn config(&self) -> &NeatConfig {
        &self.config
    }

    /// The run's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The current species (of the current population), ascending by key.
    pub fn species(&self) -> &[Species] {
        &self.species.species
    }

    /// Whether these evaluations of the current population meet the configured
    /// `fitness_criterion`/`fitness_threshold` (neat-python stops before reproduction then).
    /// A failed evaluation never meets it; always false with `no_fitness_termination`.
    pub fn reaches_threshold(&self, evaluations: &[Evaluation]) -> bool {
        if self.config.no_fitness_termination || evaluations.is_empty() {
            return false;
        }
        let ranks: Vec<Option<f64>> = evaluations.iter().map(fitness_rank).collect();
        let t = self.config.fitness_threshold;
        match self.config.fitness_criterion {
            FitnessCriterion::Max => ranks.iter().flatten().any(|&f| f >= t),
            FitnessCriterion::Min => ranks.iter().all(|f| f.is_some_and(|f| f >= t)),
            FitnessCriterion::Mean => {
                let all: Option<Vec<f64>> = ranks.into_iter().collect();
                all.is_some_and(|v| v.iter().sum::<f64>() / v.len() as f64 >= t)
            }
        }
    }

    /// Records the evaluations of the current population without breeding a next one:
    /// neat-python's stop once [`Neat::reaches_threshold`] holds (it breaks before
    /// reproduction). The best genome is updated as by `tell`; the population and the
    /// generation counter stay as evaluated.
    pub fn conclude(&mut self, evaluations: &[Evaluation]) -> Result<GenerationReport, EvoError> {
        let ranks = told_ranks(self.population.len(), evaluations)?;
        let report =
            GenerationReport::from_ranks(self.generation, &ranks, self.species.species.len());
        if let Some(best) = self.improved_best(&ranks) {
            self.best = Some(best);
        }
        Ok(report)
    }

    /// The fittest genome of these ranks (first of equals) with its fitness, if it beats the
    /// best so far.
    fn improved_best(&self, ranks: &[Option<f64>]) -> Option<(Genome, f64)> {
        let mut generation_best: Option<(usize, f64)> = None;
        for (i, f) in ranks.iter().enumerate() {
            if let Some(f) = *f {
                if generation_best.is_none_or(|(_, b)| f > b) {
                    generation_best = Some((i, f));
                }
            }
        }
        generation_best
            .filter(|&(_, f)| self.best.as_ref().is_none_or(|(_, b)| f > *b))
            .map(|(i, f)| (self.population[i].clone(), f))
    }

    /// Serialises the whole state (JSON): resuming with [`Neat::from_checkpoint`] continues
    /// exactly as the uninterrupted run.
    pub fn to_checkpoint(&self) -> String {
        serde_json::to_string(self).expect("the NEAT state always serialises")
    }

    /// Restores a state written by [`Neat::to_checkpoint`]; the config inside is re-validated.
    pub fn from_checkpoint(text: &str) -> Result<Neat, EvoError> {
        let neat: Neat =
            serde_json::from_str(text).map_err(|e| EvoError::Checkpoint(e.to_string()))?;
        neat.config.validate()?;
        if neat.population.len() != neat.config.pop_size {
            return Err(EvoError::Checkpoint(format!(
                "population has {} genomes, pop_size is {}",
                neat.population.len(),
                neat.config.pop_size
            )));
        }
        for g in &neat.population {
            g.check(&neat.config.genome)
                .map_err(|p| EvoError::Checkpoint(format!("invalid genome: {p}")))?;
        }
        Ok(neat)
    }

    /// Breeds the next population from the evaluated one (neat-python's `reproduce`) and
    /// speciates it, returning the number of species before reproduction.
    fn reproduce(&mut self, ranks: &[Option<f64>]) -> Result<(), EvoError> {
        let generation = self.generation;
        let config = &self.config;
        let repro = &config.reproduction;
        let mut rng = generation_rng(self.seed, generation);
        let index = KeyIndex::new(&self.population);
        let fitness = |k: GenomeKey| index.get(k).and_then(|i| ranks[i]);

        // Stagnation updates the species in place; `undo` restores them if reproduction fails.
        let undo: Vec<(Option<f64>, u32, Option<f64>)> = self
            .species
            .species
            .iter()
            .map(|s| (s.fitness, s.last_improved, s.adjusted_fitness))
            .collect();
        let mut species = std::mem::take(&mut self.species);
        let verdicts = stagnation::update(
            &config.stagnation,
            &mut species.species,
            fitness,
            generation,
        );
        let remaining: Vec<usize> = verdicts
            .iter()
            .filter(|(_, stagnant)| !stagnant)
            .map(|&(i, _)| i)
            .collect();

        let mut node_keys = self.node_keys.clone();
        let mut next_key = self.next_genome_key;
        let mut new_population: Vec<Genome> = Vec::with_capacity(config.pop_size);
        if remaining.is_empty() {
            if !config.reset_on_extinction {
                for (s, (fitness, last_improved, adjusted)) in species.species.iter_mut().zip(undo)
                {
                    s.fitness = fitness;
                    s.last_improved = last_improved;
                    s.adjusted_fitness = adjusted;
                    s.fitness_history.pop();
                }
                self.species = species;
                return Err(EvoError::Extinction { generation });
            }
            species.species.clear();
            for _ in 0..config.pop_size {
                new_population.push(Genome::new_initial(
                    next_key,
                    &config.genome,
                    &mut node_keys,
                    &mut rng,
                ));
                next_key += 1;
            }
        } else {
            // Adjusted fitness over the successful members of the remaining species.
            let member_fitness = |s: &Species| -> Vec<f64> {
                s.members.iter().filter_map(|&k| fitness(k)).collect()
            };
            let all: Vec<f64> = remaining
                .iter()
                .flat_map(|&i| member_fitness(&species.species[i]))
                .collect();
            let min_f = all.iter().copied().fold(f64::INFINITY, f64::min);
            let max_f = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let range = (max_f - min_f).max(1.0);
            let mut adjusted = Vec::with_capacity(remaining.len());
            for &i in &remaining {
                let f = member_fitness(&species.species[i]);
                let af = if f.is_empty() {
                    0.0
                } else {
                    (f.iter().sum::<f64>() / f.len() as f64 - min_f) / range
                };
                species.species[i].adjusted_fitness = Some(af);
                adjusted.push(af);
            }
            let previous: Vec<usize> = remaining
                .iter()
                .map(|&i| species.species[i].members.len())
                .collect();
            let min_size = repro.min_species_size.max(repro.elitism);
            let spawn = compute_spawn(&adjusted, &previous, config.pop_size, min_size);

            for (&i, &spawn) in remaining.iter().zip(&spawn) {
                let s = &species.species[i];
                let mut members: Vec<(GenomeKey, Option<f64>)> =
                    s.members.iter().map(|&k| (k, fitness(k))).collect();
                // Best first; ties to the larger key (neat-python 2.0's deterministic order).
                members.sort_by(|a, b| rank_cmp(b.1, a.1).then(b.0.cmp(&a.0)));
                let elites = repro.elitism.min(spawn).min(members.len());
                for &(k, _) in &members[..elites] {
                    new_population.push(self.population[index.position(k)].clone());
                }
                let children = spawn - elites;
                if children == 0 {
                    continue;
                }
                let cutoff = ((repro.survival_threshold * members.len() as f64).ceil() as usize)
                    .max(2)
                    .min(members.len());
                let pool = &members[..cutoff];
                for _ in 0..children {
                    let (k1, f1) = pool[rng.random_range(0..pool.len())];
                    let (k2, f2) = pool[rng.random_range(0..pool.len())];
                    let p1 = &self.population[index.position(k1)];
                    let p2 = &self.population[index.position(k2)];
                    let mut child = Genome::crossover(next_key, p1, f1, p2, f2, &mut rng);
                    next_key += 1;
                    child.mutate(&config.genome, &mut node_keys, &mut rng);
                    new_population.push(child);
                }
            }
            // Stagnant species end here.
            let keep: Vec<u64> = remaining.iter().map(|&i| species.species[i].key).collect();
            species.species.retain(|s| keep.contains(&s.key));
        }
        species.speciate(config, &new_population, generation);
        self.species = species;
        self.population = new_population;
        self.node_keys = node_keys;
        self.next_genome_key = next_key;
        self.generation += 1;
        Ok(())
    }
}

impl Algorithm for Neat {
    type Genome = Genome;

    fn population(&self) -> &[Genome] {
        &self.population
    }

    fn generation(&self) -> u32 {
        self.generation
    }

    /// Records the evaluations (a failed one or a non-finite fitness ranks below every
    /// fitness), updates the best genome (strict improvement, first of equals) and breeds the
    /// next generation. On error (wrong count, extinction) the state is unchanged.
    fn tell(&mut self, evaluations: &[Evaluation]) -> Result<GenerationReport, EvoError> {
        let ranks = told_ranks(self.population.len(), evaluations)?;
        let report =
            GenerationReport::from_ranks(self.generation, &ranks, self.species.species.len());
        // Copied before reproduction replaces the population, kept only if it succeeds.
        let new_best = self.improved_best(&ranks);
        self.reproduce(&ranks)?;
        if new_best.is_some() {
            self.best = new_best;
        }
        Ok(report)
    }

    fn best(&self) -> Option<(&Genome, f64)> {
        self.best.as_ref().map(|(g, f)| (g, *f))
    }
}
