//! The authors' GA variant ([`GaVariant::Authors`]), checked against what the paper's authors'
//! script (`client/ga/Population.py`) does: which slots become parents, the tie rule of the
//! tournament, the elite's strict `>` from 0.0 and the empty-genotype case.

use bha_evo::ga::{GaConfig, GaVariant, StandardGa};
use bha_evo::{Algorithm, Evaluation};

fn config(variant: GaVariant, crossover: f64, mutation: f64) -> GaConfig {
    GaConfig {
        genome_length: 16,
        crossover_probability: crossover,
        mutation_probability: mutation,
        variant,
        ..GaConfig::paper()
    }
}

fn distinct(population: &[Vec<f64>]) -> usize {
    let mut keys: Vec<Vec<u64>> = population
        .iter()
        .map(|g| g.iter().map(|v| v.to_bits()).collect())
        .collect();
    keys.sort();
    keys.dedup();
    keys.len()
}

/// With every fitness equal, the tournament keeps each slot's own genome (`fitness[i] <
/// fitness[adversary]` is false on a tie, so i survives), so the mating pool is the population.
/// Without crossover or mutation the authors' pairs `(perm[k], perm[k+1])`, k = 0..24, copy only
/// `perm[0..=25]`: at most 26 distinct genomes (27 with the elite in slot 0), where the
/// standard GA's disjoint pairs copy all 50 (49 when the elite in slot 0 displaces a genome and
/// duplicates its own copy elsewhere).
#[test]
fn only_26_of_50_genomes_become_parents_and_a_tie_keeps_the_slots_own_genome() {
    let tied = vec![Evaluation::Fitness(1.0); 50];
    for seed in 0..20 {
        let mut authors = StandardGa::new(config(GaVariant::Authors, 0.0, 0.0), seed).unwrap();
        let before = authors.population().to_vec();
        authors.tell(&tied).unwrap();
        let after = authors.population();
        assert!(
            distinct(after) <= 27,
            "seed {seed}: {} distinct",
            distinct(after)
        );
        assert!(after.iter().all(|g| before.contains(g)));
        // The first of equal fitnesses is the elite (strict `>` while scanning).
        assert_eq!(after[0], before[0]);
        let mut standard = StandardGa::new(config(GaVariant::Standard, 0.0, 0.0), seed).unwrap();
        standard.tell(&tied).unwrap();
        let copied = distinct(standard.population());
        assert!(copied >= 49, "seed {seed}: {copied} distinct");
    }
}

/// The authors' `get_best_individual` starts from `best_fitness = 0.0` and keeps a genome only
/// if its fitness is strictly greater: a population of fitnesses ≤ 0 leaves the default
/// Individual (an empty genotype) as the "elite", which the script writes into slot 0. bha keeps
/// no elite then and leaves slot 0's bred child (a full phase field) in place.
#[test]
fn fitnesses_at_or_below_zero_are_never_the_elite_and_slot_0_keeps_a_full_genome() {
    let mut ga = StandardGa::new(config(GaVariant::Authors, 0.9, 0.1), 7).unwrap();
    let mut non_positive: Vec<Evaluation> = (0..50)
        .map(|i| Evaluation::Fitness(-f64::from(i) / 100.0))
        .collect();
    non_positive[3] = Evaluation::Fitness(0.0);
    ga.tell(&non_positive).unwrap();
    assert!(ga.best().is_none());
    assert!(ga.population().iter().all(|g| g.len() == 16));

    // The standard GA keeps the best finite fitness, negative or not.
    let mut standard = StandardGa::new(config(GaVariant::Standard, 0.9, 0.1), 7).unwrap();
    standard.tell(&non_positive).unwrap();
    assert_eq!(standard.best().unwrap().1, 0.0);

    // Once a positive fitness appears it is kept and copied into slot 0 of the next generation.
    let mut positive = non_positive.clone();
    positive[10] = Evaluation::Fitness(0.25);
    positive[20] = Evaluation::Fitness(0.25);
    let elite = ga.population()[10].clone();
    ga.tell(&positive).unwrap();
    assert_eq!(ga.best().unwrap(), (&elite, 0.25));
    assert_eq!(ga.population()[0], elite);
    // A later equal fitness does not replace it (strict `>` across generations too).
    let mut equal = vec![Evaluation::Fitness(0.1); 50];
    equal[5] = Evaluation::Fitness(0.25);
    ga.tell(&equal).unwrap();
    assert_eq!(ga.best().unwrap().0, &elite);
}

#[test]
fn the_authors_variant_is_deterministic_and_survives_a_checkpoint() {
    let evaluate = |g: &[f64]| Evaluation::Fitness(1.0 + g.iter().map(|x| x.sin()).sum::<f64>());
    let mut a = StandardGa::new(config(GaVariant::Authors, 0.9, 0.1), 11).unwrap();
    for _ in 0..5 {
        let e: Vec<Evaluation> = a.population().iter().map(|g| evaluate(g)).collect();
        a.tell(&e).unwrap();
    }
    let json = serde_json::to_string(&a).unwrap();
    assert!(json.contains("\"variant\":\"authors\""), "{json:.200}");
    let mut b: StandardGa = serde_json::from_str(&json).unwrap();
    for _ in 0..5 {
        let e: Vec<Evaluation> = a.population().iter().map(|g| evaluate(g)).collect();
        a.tell(&e).unwrap();
        b.tell(&e).unwrap();
    }
    assert_eq!(a, b);
    let standard = StandardGa::new(config(GaVariant::Standard, 0.9, 0.1), 11).unwrap();
    assert!(!serde_json::to_string(&standard)
        .unwrap()
        .contains("variant"));
}
