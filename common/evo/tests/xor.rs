//! XOR with neat-python's standard settings: 20 seeds, no failures within 300 generations, and a
//! median number of generations no worse than neat-python 0.93's 81.

use bha_evo::neat::Neat;
use bha_evo::xor::{run_xor, xor_fitness, XOR_MAX_GENERATIONS};
use bha_evo::{Algorithm, Evaluation, NeatConfig};

#[test]
fn xor_solves_every_seed_with_a_median_within_neat_python() {
    let config = NeatConfig::xor_standard();
    let mut generations: Vec<u32> = (0..20)
        .map(|seed| {
            let outcome = run_xor(&config, seed, XOR_MAX_GENERATIONS).unwrap();
            outcome
                .solved_in
                .unwrap_or_else(|| panic!("seed {seed} not solved in {XOR_MAX_GENERATIONS}"))
        })
        .collect();
    generations.sort_unstable();
    let median = (generations[9] + generations[10]) as f64 / 2.0;
    eprintln!("XOR generations to solve (sorted): {generations:?}, median {median}");
    assert!(median <= 81.0, "median {median} > neat-python's 81");
}

#[test]
fn xor_fitness_of_a_hand_built_solution() {
    // The initial genome of the XOR config is a single sigmoid with direct links: it cannot
    // solve XOR (fitness ≤ 3), and its fitness is 4 − Σ errors².
    let neat = Neat::new(NeatConfig::xor_standard(), 0).unwrap();
    let g = &neat.population()[0];
    let Evaluation::Fitness(f) = xor_fitness(g) else {
        panic!("failed")
    };
    assert!(f <= 3.0 + 1e-9 && f > 0.0, "{f}");
}
