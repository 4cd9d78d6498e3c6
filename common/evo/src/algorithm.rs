//! The ask/tell contract every controller designer implements, so the server can drive NEAT,
//! HyperNEAT and the GA interchangeably, one generation at a time.
//!
//! Randomness: an algorithm holds its seed and derives one RNG stream per generation
//! ([`generation_rng`]); it never uses a global RNG. Its whole state serialises with serde, so a
//! checkpoint is the serialised algorithm and a resumed run continues bit for bit.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The outcome of evaluating one genome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Evaluation {
    /// A finite fitness; higher is better.
    Fitness(f64),
    /// The evaluation failed (diverged simulation, a task that failed on several workers, ...).
    /// It ranks below every fitness and is reported, never replaced by a made-up value.
    Failed {
        /// Why it failed, for the report.
        reason: String,
    },
}

impl Evaluation {
    /// The fitness, or `None` for a failed evaluation.
    pub fn fitness(&self) -> Option<f64> {
        match self {
            Evaluation::Fitness(f) => Some(*f),
            Evaluation::Failed { .. } => None,
        }
    }
}

/// Statistics of one evaluated generation (one row of `generations.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationReport {
    /// Index of the evaluated generation, from 0.
    pub generation: u32,
    /// Best fitness of this generation (`None` if every evaluation failed).
    pub best: Option<f64>,
    /// Mean over the successful evaluations.
    pub mean: Option<f64>,
    /// Median over the successful evaluations.
    pub median: Option<f64>,
    /// Population standard deviation over the successful evaluations.
    pub std: Option<f64>,
    /// Number of species (1 for algorithms without speciation).
    pub species: usize,
    /// Evaluations made this generation.
    pub evaluations: usize,
    /// Failed evaluations this generation.
    pub failed: usize,
}

/// The fitness rank of an evaluation: `None` for a failed one or a non-finite fitness, which
/// rank below every fitness.
pub fn fitness_rank(e: &Evaluation) -> Option<f64> {
    e.fitness().filter(|f| f.is_finite())
}

/// The fitness ranks of the evaluations told for a population of `population` genomes, or
/// [`crate::EvoError::EvaluationCount`] unless there is exactly one per genome.
pub fn told_ranks(
    population: usize,
    evaluations: &[Evaluation],
) -> Result<Vec<Option<f64>>, crate::EvoError> {
    if evaluations.len() != population {
        return Err(crate::EvoError::EvaluationCount {
            expected: population,
            got: evaluations.len(),
        });
    }
    Ok(evaluations.iter().map(fitness_rank).collect())
}

impl GenerationReport {
    /// The statistics of one generation from its fitness ranks (see [`fitness_rank`]): they
    /// cover the successful evaluations only; the others are counted in `failed`.
    pub fn from_ranks(generation: u32, ranks: &[Option<f64>], species: usize) -> GenerationReport {
        let mut fitnesses: Vec<f64> = ranks.iter().flatten().copied().collect();
        fitnesses.sort_by(f64::total_cmp);
        let n = fitnesses.len();
        let mean = (n > 0).then(|| fitnesses.iter().sum::<f64>() / n as f64);
        let median = (n > 0).then(|| {
            if n % 2 == 1 {
                fitnesses[n / 2]
            } else {
                (fitnesses[n / 2 - 1] + fitnesses[n / 2]) / 2.0
            }
        });
        let std = mean
            .map(|m| (fitnesses.iter().map(|f| (f - m) * (f - m)).sum::<f64>() / n as f64).sqrt());
        GenerationReport {
            generation,
            best: fitnesses.last().copied(),
            mean,
            median,
            std,
            species,
            evaluations: ranks.len(),
            failed: ranks.len() - n,
        }
    }

    /// The bits of the floating-point statistics (best, mean, median, std), for comparing runs
    /// bit for bit.
    pub fn float_bits(&self) -> [Option<u64>; 4] {
        [self.best, self.mean, self.median, self.std].map(|v| v.map(f64::to_bits))
    }

    /// The statistics of one generation's evaluations (see [`GenerationReport::from_ranks`]).
    pub fn summarize(
        generation: u32,
        evaluations: &[Evaluation],
        species: usize,
    ) -> GenerationReport {
        let ranks: Vec<Option<f64>> = evaluations.iter().map(fitness_rank).collect();
        GenerationReport::from_ranks(generation, &ranks, species)
    }
}

/// A controller designer driven by ask/tell.
pub trait Algorithm {
    /// The genome type of this algorithm.
    type Genome: Clone;

    /// Ask: the genomes of the current generation, in a fixed order.
    fn population(&self) -> &[Self::Genome];

    /// Index of the current generation, from 0.
    fn generation(&self) -> u32;

    /// Tell: the evaluations of [`Algorithm::population`], in the same order. Records the
    /// generation's statistics and breeds the next generation.
    fn tell(&mut self, evaluations: &[Evaluation]) -> Result<GenerationReport, crate::EvoError>;

    /// The best genome seen so far and its fitness, if any evaluation succeeded.
    fn best(&self) -> Option<(&Self::Genome, f64)>;
}

/// The RNG stream of one generation of a run: a pure function of (seed, generation).
pub fn generation_rng(seed: u64, generation: u32) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::from(generation) + 1);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_skip_failed_evaluations() {
        let evaluations = vec![
            Evaluation::Fitness(3.0),
            Evaluation::Failed {
                reason: "diverged".into(),
            },
            Evaluation::Fitness(1.0),
            Evaluation::Fitness(f64::NAN),
        ];
        let r = GenerationReport::summarize(4, &evaluations, 1);
        assert_eq!(r.generation, 4);
        assert_eq!(r.best, Some(3.0));
        assert_eq!(r.mean, Some(2.0));
        assert_eq!(r.median, Some(2.0));
        assert_eq!(r.std, Some(1.0));
        assert_eq!((r.evaluations, r.failed, r.species), (4, 2, 1));
    }

    #[test]
    fn all_failed_gives_no_statistics() {
        let r = GenerationReport::summarize(0, &[Evaluation::Failed { reason: "x".into() }], 1);
        assert_eq!((r.best, r.mean, r.median, r.std), (None, None, None, None));
        assert_eq!(r.failed, 1);
    }
}
