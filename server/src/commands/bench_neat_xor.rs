//! `bha-server bench neat-xor`: NEAT on XOR with neat-python's standard settings (or a given
//! config), seeds 0..N−1: failures, quartiles of generations to solve, evaluations, and the NEAT
//! machinery time per generation (everything but fitness evaluation: tell = stagnation,
//! reproduction, mutation, speciation).
//!
//! The machinery is timed by replay: each run is deterministic, so its evaluations are recorded
//! in a first pass and fed again to a fresh `Neat` with the same seed in a second pass that does
//! nothing but `tell`, timed in thread CPU time.

use std::process::ExitCode;

use bha_evo::neat::Neat;
use bha_evo::xor::{xor_fitness, XOR_MAX_GENERATIONS};
use bha_evo::{Algorithm, Evaluation, NeatConfig};
use serde::Serialize;

use super::cpu_time::Stopwatch;
use crate::cli::{BenchNeatXorArgs, Format};
use bha_lab::input::load_neat_config;

/// The report of the benchmark.
#[derive(Debug, Serialize)]
struct XorReport {
    seeds: u64,
    pop_size: usize,
    max_generations: u32,
    /// Runs that did not reach the threshold within `max_generations`.
    failures: usize,
    /// Generation index (from 0) in which the threshold was reached, over solved runs.
    median_generations: Option<f64>,
    q1_generations: Option<f64>,
    q3_generations: Option<f64>,
    /// Genomes evaluated per run, mean over all runs.
    mean_evaluations: f64,
    /// NEAT machinery (tell) per generation, in milliseconds.
    ms_per_generation: f64,
    /// Generations bred in total (the denominator of `ms_per_generation`).
    generations_bred: u64,
    /// Whether `ms_per_generation` is thread CPU time (else wall time).
    cpu_time: bool,
}

/// The `q`-quantile of sorted values with linear interpolation (NumPy's default).
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    Some(sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64))
}

pub fn run(args: BenchNeatXorArgs) -> anyhow::Result<ExitCode> {
    let config = match &args.config {
        Some(path) => load_neat_config(path)?,
        None => NeatConfig::xor_standard(),
    };
    anyhow::ensure!(
        config.genome.num_inputs == 2 && config.genome.num_outputs == 1,
        "XOR needs [DefaultGenome] num_inputs = 2 and num_outputs = 1"
    );
    anyhow::ensure!(args.seeds >= 1, "--seeds must be at least 1");
    let mut solved: Vec<f64> = Vec::new();
    let mut failures = 0;
    let mut evaluations = 0usize;
    let mut machinery_ms = 0.0;
    let mut bred = 0u64;
    let mut cpu_time = true;
    for seed in 0..args.seeds {
        let mut neat = Neat::new(config.clone(), seed)?;
        let mut solved_in = None;
        let mut told: Vec<Vec<Evaluation>> = Vec::new();
        for generation in 0..XOR_MAX_GENERATIONS {
            let evals: Vec<Evaluation> = neat.population().iter().map(xor_fitness).collect();
            evaluations += evals.len();
            if neat.reaches_threshold(&evals) {
                solved_in = Some(generation);
                break;
            }
            neat.tell(&evals)?;
            told.push(evals);
        }
        match solved_in {
            Some(g) => solved.push(f64::from(g)),
            None => failures += 1,
        }
        // Replay: the same run, machinery only.
        let mut replay = Neat::new(config.clone(), seed)?;
        let clock = Stopwatch::start();
        for evals in &told {
            replay.tell(evals)?;
        }
        machinery_ms += clock.elapsed().as_secs_f64() * 1e3;
        cpu_time &= clock.is_cpu_time();
        bred += told.len() as u64;
        anyhow::ensure!(
            replay == neat,
            "seed {seed}: the replayed run differs (nondeterminism)"
        );
    }
    solved.sort_by(f64::total_cmp);
    let report = XorReport {
        seeds: args.seeds,
        pop_size: config.pop_size,
        max_generations: XOR_MAX_GENERATIONS,
        failures,
        median_generations: quantile(&solved, 0.5),
        q1_generations: quantile(&solved, 0.25),
        q3_generations: quantile(&solved, 0.75),
        mean_evaluations: evaluations as f64 / args.seeds as f64,
        ms_per_generation: machinery_ms / bred.max(1) as f64,
        cpu_time,
        generations_bred: bred,
    };
    match args.format {
        Format::Json => println!("{}", serde_json::to_string(&report)?),
        Format::Text => {
            let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
            println!(
                "NEAT XOR: {} seeds, population {}, at most {} generations",
                report.seeds, report.pop_size, report.max_generations
            );
            println!("failures            {}", report.failures);
            println!(
                "generations to solve median {} (quartiles {}–{})",
                show(report.median_generations),
                show(report.q1_generations),
                show(report.q3_generations)
            );
            println!("evaluations per run {:.0}", report.mean_evaluations);
            println!(
                "NEAT machinery      {:.4} ms per generation, {} time (neat-python 0.93: 6.9 ms)",
                report.ms_per_generation,
                if report.cpu_time { "CPU" } else { "wall" }
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    fn quantiles_interpolate_linearly() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.25), Some(1.75));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
