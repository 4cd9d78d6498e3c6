//! The XOR benchmark of NEAT (neat-python's `examples/xor`): fitness `4 − Σ(out − target)²` over
//! the four cases, solved at `fitness_threshold` (3.9), with a feed-forward network.
//!
//! The example evaluates genomes with neat-python 0.93's `FeedForwardNetwork`, so by default so do
//! we ([`FeedForwardMode::PaperCompat`]): on feed-forward genomes the only difference from the
//! correct mode is that a hidden node left without enabled inputs blocks what it feeds instead of
//! acting as a bias unit. That changes the search: measured over 40 seeds, 0.93 semantics solve
//! every run (median 70 generations), the correct mode leaves 2 of 40 runs stuck at fitness 3.

use crate::algorithm::{Algorithm, Evaluation};
use crate::config::NeatConfig;
use crate::error::EvoError;
use crate::genome::Genome;
use crate::neat::Neat;
use crate::network::{FeedForwardMode, FeedForwardNetwork};

/// The four XOR cases: inputs and target.
pub const XOR_CASES: [([f64; 2], f64); 4] = [
    ([0.0, 0.0], 0.0),
    ([0.0, 1.0], 1.0),
    ([1.0, 0.0], 1.0),
    ([1.0, 1.0], 0.0),
];

/// Generations neat-python's XOR example allows.
pub const XOR_MAX_GENERATIONS: u32 = 300;

/// The XOR fitness of `genome` (2 inputs, 1 output) with neat-python 0.93's network semantics.
pub fn xor_fitness(genome: &Genome) -> Evaluation {
    xor_fitness_in(genome, FeedForwardMode::PaperCompat)
}

/// The XOR fitness of `genome` evaluated in `mode`; a genome that cannot be compiled or gives a
/// non-finite output is a failed evaluation.
pub fn xor_fitness_in(genome: &Genome, mode: FeedForwardMode) -> Evaluation {
    let mut net = match FeedForwardNetwork::compile(genome, 2, 1, mode) {
        Ok(net) => net,
        Err(e) => {
            return Evaluation::Failed {
                reason: e.to_string(),
            }
        }
    };
    let mut fitness = 4.0;
    for (inputs, target) in XOR_CASES {
        let out = net.activate(&inputs)[0];
        fitness -= (out - target) * (out - target);
    }
    if fitness.is_finite() {
        Evaluation::Fitness(fitness)
    } else {
        Evaluation::Failed {
            reason: "non-finite network output".into(),
        }
    }
}

/// The outcome of one XOR run.
#[derive(Clone, Debug, PartialEq)]
pub struct XorOutcome {
    /// Index (from 0) of the generation in which a genome reached the threshold, as
    /// neat-python's `Population.generation` when `run` stops; `None` if never.
    pub solved_in: Option<u32>,
    /// Genomes evaluated.
    pub evaluations: usize,
    /// Best fitness of every evaluated generation.
    pub best_per_generation: Vec<f64>,
}

/// Runs XOR with `config` and `seed` for at most `max_generations` generations.
pub fn run_xor(
    config: &NeatConfig,
    seed: u64,
    max_generations: u32,
) -> Result<XorOutcome, EvoError> {
    let mut neat = Neat::new(config.clone(), seed)?;
    let mut outcome = XorOutcome {
        solved_in: None,
        evaluations: 0,
        best_per_generation: Vec::new(),
    };
    for generation in 0..max_generations {
        let evaluations: Vec<Evaluation> = neat.population().iter().map(xor_fitness).collect();
        outcome.evaluations += evaluations.len();
        let best = evaluations
            .iter()
            .filter_map(Evaluation::fitness)
            .fold(f64::NEG_INFINITY, f64::max);
        outcome.best_per_generation.push(best);
        if neat.reaches_threshold(&evaluations) {
            outcome.solved_in = Some(generation);
            break;
        }
        neat.tell(&evaluations)?;
    }
    Ok(outcome)
}
