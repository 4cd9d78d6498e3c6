//! Stagnation (neat-python's `DefaultStagnation.update`, docs/design/evolution.md §5): a species whose
//! fitness has not improved for `max_stagnation` generations is dropped, except the best
//! `species_elitism` species.

use crate::config::{SpeciesFitnessFunction, StagnationConfig};
use crate::genome::GenomeKey;
use crate::species::Species;

/// The species fitness of members with fitness ranks `fitnesses` (failed members excluded;
/// `None` when no member succeeded, which ranks below every fitness).
pub fn species_fitness(f: SpeciesFitnessFunction, fitnesses: &[f64]) -> Option<f64> {
    if fitnesses.is_empty() {
        return None;
    }
    Some(match f {
        SpeciesFitnessFunction::Max => fitnesses.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        SpeciesFitnessFunction::Min => fitnesses.iter().copied().fold(f64::INFINITY, f64::min),
        SpeciesFitnessFunction::Mean => fitnesses.iter().sum::<f64>() / fitnesses.len() as f64,
        SpeciesFitnessFunction::Median => {
            let mut v = fitnesses.to_vec();
            v.sort_by(f64::total_cmp);
            let n = v.len();
            if n % 2 == 1 {
                v[n / 2]
            } else {
                (v[n / 2 - 1] + v[n / 2]) / 2.0
            }
        }
    })
}

/// Orders fitness ranks with `None` (failed) below every fitness.
pub(crate) fn rank_cmp(a: Option<f64>, b: Option<f64>) -> std::cmp::Ordering {
    match (a, b) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        (Some(_), None) => std::cmp::Ordering::Greater,
        (None, Some(_)) => std::cmp::Ordering::Less,
        (None, None) => std::cmp::Ordering::Equal,
    }
}

/// Updates every species' fitness and history for `generation` and returns the indices of the
/// species in ascending species-fitness order (a stable sort), each with whether it is stagnant.
pub fn update(
    config: &StagnationConfig,
    species: &mut [Species],
    fitness: impl Fn(GenomeKey) -> Option<f64>,
    generation: u32,
) -> Vec<(usize, bool)> {
    for s in species.iter_mut() {
        let prev = s
            .fitness_history
            .iter()
            .flatten()
            .copied()
            .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.max(f))));
        let members: Vec<f64> = s.members.iter().filter_map(|&k| fitness(k)).collect();
        s.fitness = species_fitness(config.species_fitness_func, &members);
        s.fitness_history.push(s.fitness);
        s.adjusted_fitness = None;
        let improved = match (prev, s.fitness) {
            (None, Some(_)) => true,
            (Some(p), Some(f)) => f > p,
            _ => false,
        };
        if improved {
            s.last_improved = generation;
        }
    }
    let mut order: Vec<usize> = (0..species.len()).collect();
    order.sort_by(|&a, &b| rank_cmp(species[a].fitness, species[b].fitness));
    let n = order.len();
    let mut num_non_stagnant = n;
    let mut result = Vec::with_capacity(n);
    for (idx, &i) in order.iter().enumerate() {
        let stagnant_time = generation.saturating_sub(species[i].last_improved);
        let mut is_stagnant = false;
        if num_non_stagnant > config.species_elitism {
            is_stagnant = stagnant_time >= config.max_stagnation;
        }
        if n - idx <= config.species_elitism {
            is_stagnant = false;
        }
        if is_stagnant {
            num_non_stagnant -= 1;
        }
        result.push((i, is_stagnant));
    }
    result
}
