//! The standard GA as an ask/tell [`Algorithm`].

use rand::distr::{Distribution, Uniform};
use rand::seq::SliceRandom;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::algorithm::told_ranks;
use crate::{generation_rng, Algorithm, Evaluation, EvoError, GenerationReport};

use super::authors;
use super::crossover::two_point;
use super::decode::gene_outside;
use super::mutation::replace_one_gene;
use super::selection::binary_tournament;
use super::{GaConfig, GaVariant};

/// A genome of the standard GA: the phase offsets themselves, one per lattice cell in lattice
/// order, in radians.
pub type PhaseGenome = Vec<f64>;

/// The best individual seen so far and its fitness.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elite {
    /// Its genes.
    pub genome: PhaseGenome,
    /// Its (finite) fitness.
    pub fitness: f64,
}

impl Elite {
    /// Replaces `best` by the fittest of `population` whose fitness (`ranks`, `None` for a
    /// failed evaluation) beats it; the first of equals wins.
    pub fn keep_best(best: &mut Option<Elite>, population: &[PhaseGenome], ranks: &[Option<f64>]) {
        Elite::keep_best_above(best, population, ranks, f64::NEG_INFINITY);
    }

    /// [`Elite::keep_best`] for fitnesses strictly above `floor` only: the authors' script
    /// tracks its best with a strict `>` starting from 0.0, so it never keeps a fitness ≤ 0.
    pub fn keep_best_above(
        best: &mut Option<Elite>,
        population: &[PhaseGenome],
        ranks: &[Option<f64>],
        floor: f64,
    ) {
        for (genome, &rank) in population.iter().zip(ranks) {
            if let Some(fitness) = rank.filter(|&f| f > floor) {
                if best.as_ref().is_none_or(|b| fitness > b.fitness) {
                    *best = Some(Elite {
                        genome: genome.clone(),
                        fitness,
                    });
                }
            }
        }
    }
}

/// The standard GA. Its whole state serialises (a checkpoint); deserialising validates it, so a
/// damaged checkpoint is rejected with a message instead of producing a broken run.
///
/// Generation `g` is bred with the RNG stream [`generation_rng`]`(seed, g)`: stream 0 draws the
/// initial population, stream `g + 1` breeds generation `g + 1` from generation `g`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GaState")]
pub struct StandardGa {
    config: GaConfig,
    seed: u64,
    generation: u32,
    population: Vec<PhaseGenome>,
    best: Option<Elite>,
}

/// The unvalidated serialised form of [`StandardGa`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GaState {
    config: GaConfig,
    seed: u64,
    generation: u32,
    population: Vec<PhaseGenome>,
    best: Option<Elite>,
}

impl TryFrom<GaState> for StandardGa {
    type Error = EvoError;

    fn try_from(s: GaState) -> Result<Self, EvoError> {
        s.config.validate()?;
        let bound = s.config.offset_bound;
        let bad = |field: String, problem: String| Err(EvoError::Config { field, problem });
        if s.population.len() != s.config.population_size {
            return bad(
                "ga state population".into(),
                format!(
                    "holds {} genomes, config.population_size is {}",
                    s.population.len(),
                    s.config.population_size
                ),
            );
        }
        let genomes = s
            .population
            .iter()
            .enumerate()
            .map(|(i, g)| (format!("population[{i}]"), g));
        let elite = s
            .best
            .iter()
            .map(|e| ("best.genome".to_string(), &e.genome));
        for (name, genome) in genomes.chain(elite) {
            if genome.len() != s.config.genome_length {
                return bad(
                    format!("ga state {name}"),
                    format!(
                        "has {} genes, config.genome_length is {}",
                        genome.len(),
                        s.config.genome_length
                    ),
                );
            }
            if let Some((_, g)) = gene_outside(genome, bound) {
                return bad(
                    format!("ga state {name}"),
                    format!("gene {g} is outside [-{bound}, {bound}]"),
                );
            }
        }
        if let Some(e) = &s.best {
            if !e.fitness.is_finite() {
                return bad(
                    "ga state best.fitness".into(),
                    format!("{} is not finite", e.fitness),
                );
            }
        }
        Ok(StandardGa {
            config: s.config,
            seed: s.seed,
            generation: s.generation,
            population: s.population,
            best: s.best,
        })
    }
}

impl StandardGa {
    /// A new run: validates `config` and draws generation 0 uniformly in
    /// [−offset_bound, offset_bound].
    pub fn new(config: GaConfig, seed: u64) -> Result<Self, EvoError> {
        config.validate()?;
        let mut rng = generation_rng(seed, 0);
        let values = gene_values(&config)?;
        let population = (0..config.population_size)
            .map(|_| {
                (0..config.genome_length)
                    .map(|_| values.sample(&mut rng))
                    .collect()
            })
            .collect();
        Ok(StandardGa {
            config,
            seed,
            generation: 0,
            population,
            best: None,
        })
    }

    /// The settings of this run.
    pub fn config(&self) -> &GaConfig {
        &self.config
    }

    /// The seed of this run.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Breeds the next population from the current one and its evaluations: tournament, pairing
    /// in a random order, crossover, mutation, then the elite into slot 0.
    fn breed<R: Rng + ?Sized>(
        &self,
        evaluations: &[Evaluation],
        rng: &mut R,
    ) -> Result<Vec<PhaseGenome>, EvoError> {
        let mut pool = binary_tournament(evaluations, rng);
        let values = gene_values(&self.config)?;
        let (crossover, mutation) = (
            self.config.crossover_probability,
            self.config.mutation_probability,
        );
        let mut next = match self.config.variant {
            GaVariant::Standard => {
                pool.shuffle(rng);
                let mut next: Vec<PhaseGenome> =
                    pool.iter().map(|&i| self.population[i].clone()).collect();
                for pair in next.chunks_exact_mut(2) {
                    if rng.random_bool(crossover) {
                        let (first, second) = pair.split_at_mut(1);
                        two_point(&mut first[0], &mut second[0], rng);
                    }
                }
                for child in &mut next {
                    if rng.random_bool(mutation) {
                        replace_one_gene(child, &values, rng);
                    }
                }
                next
            }
            GaVariant::Authors => {
                let pool: Vec<&PhaseGenome> = pool.iter().map(|&i| &self.population[i]).collect();
                authors::breed(&pool, crossover, mutation, &values, rng)
            }
        };
        if self.config.keep_best {
            if let Some(elite) = &self.best {
                next[0].clone_from(&elite.genome);
            }
        }
        Ok(next)
    }
}

/// The distribution of a fresh gene: uniform on [−offset_bound, offset_bound].
fn gene_values(config: &GaConfig) -> Result<Uniform<f64>, EvoError> {
    Uniform::new_inclusive(-config.offset_bound, config.offset_bound).map_err(|e| {
        EvoError::Config {
            field: "offset_bound".into(),
            problem: format!("{}: {e}", config.offset_bound),
        }
    })
}

impl Algorithm for StandardGa {
    type Genome = PhaseGenome;

    fn population(&self) -> &[PhaseGenome] {
        &self.population
    }

    fn generation(&self) -> u32 {
        self.generation
    }

    fn tell(&mut self, evaluations: &[Evaluation]) -> Result<GenerationReport, EvoError> {
        let ranks = told_ranks(self.population.len(), evaluations)?;
        let report = GenerationReport::from_ranks(self.generation, &ranks, 1);
        match self.config.variant {
            GaVariant::Standard => Elite::keep_best(&mut self.best, &self.population, &ranks),
            GaVariant::Authors => {
                Elite::keep_best_above(&mut self.best, &self.population, &ranks, 0.0)
            }
        }
        let mut rng = generation_rng(self.seed, self.generation + 1);
        self.population = self.breed(evaluations, &mut rng)?;
        self.generation += 1;
        Ok(report)
    }

    fn best(&self) -> Option<(&PhaseGenome, f64)> {
        self.best.as_ref().map(|e| (&e.genome, e.fitness))
    }
}
