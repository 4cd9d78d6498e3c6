//! Invariants of NEAT genomes and populations, as property tests: genomes stay valid after any
//! sequence of mutations and crossovers, distance is symmetric and zero for identical genomes,
//! and the population size is exactly the configured one every generation.

use bha_evo::config::InitialConnection;
use bha_evo::neat::Neat;
use bha_evo::{Algorithm, Evaluation, Genome, NeatConfig, NodeKeyCounter};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A config with every structural mutation likely, so short sequences exercise them all.
fn busy_config(feed_forward: bool, single: bool) -> NeatConfig {
    let mut c = NeatConfig::paper();
    let g = &mut c.genome;
    g.feed_forward = feed_forward;
    g.single_structural_mutation = single;
    g.node_add_prob = 0.5;
    g.node_delete_prob = 0.3;
    g.conn_add_prob = 0.7;
    g.conn_delete_prob = 0.3;
    g.num_hidden = 1;
    g.initial_connection = InitialConnection::FullDirect;
    c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn genomes_stay_valid_under_mutation_and_crossover(
        seed in any::<u64>(),
        steps in 1usize..60,
        feed_forward in any::<bool>(),
        single in any::<bool>(),
    ) {
        let config = busy_config(feed_forward, single);
        let gc = &config.genome;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut counter = NodeKeyCounter::new();
        let mut pool: Vec<Genome> = (1..=4)
            .map(|k| Genome::new_initial(k, gc, &mut counter, &mut rng))
            .collect();
        let mut seen_node_keys = std::collections::HashSet::new();
        for next_key in 5..5 + steps as u64 {
            let a = rng.random_range(0..pool.len());
            let b = rng.random_range(0..pool.len());
            let (fa, fb) = (Some(rng.random::<f64>()), if rng.random_bool(0.1) { None } else { Some(rng.random::<f64>()) });
            let mut child = Genome::crossover(next_key, &pool[a], fa, &pool[b], fb, &mut rng);
            let before: Vec<i64> = child.nodes.keys().collect();
            child.mutate(gc, &mut counter, &mut rng);
            // Fresh hidden nodes never reuse a key seen before in another lineage's new node.
            for k in child.nodes.keys().filter(|k| !before.contains(k)) {
                prop_assert!(seen_node_keys.insert(k), "node key {k} reused");
            }
            prop_assert!(child.check(gc).is_ok(), "{:?}", child.check(gc));
            for c in child.connections.iter() {
                prop_assert!(c.weight.abs() <= 30.0);
            }
            for n in child.nodes.iter() {
                prop_assert!(n.bias.abs() <= 30.0 && n.response.abs() <= 3.0);
            }
            let slot = rng.random_range(0..pool.len());
            pool[slot] = child;
        }
    }

    #[test]
    fn distance_is_symmetric_and_zero_for_identical(seed in any::<u64>(), steps in 0usize..20) {
        let config = busy_config(true, false);
        let gc = &config.genome;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut counter = NodeKeyCounter::new();
        let mut a = Genome::new_initial(1, gc, &mut counter, &mut rng);
        let mut b = Genome::new_initial(2, gc, &mut counter, &mut rng);
        for _ in 0..steps {
            a.mutate(gc, &mut counter, &mut rng);
            b.mutate(gc, &mut counter, &mut rng);
        }
        let ab = a.distance(&b, gc);
        let ba = b.distance(&a, gc);
        // The homologous sums run in each genome's own gene order, so they may differ in the
        // last bits only.
        prop_assert!((ab - ba).abs() <= 1e-12 * ab.abs().max(1.0), "{ab} vs {ba}");
        prop_assert!(ab >= 0.0);
        prop_assert_eq!(a.distance(&a.clone(), gc), 0.0);
    }

    #[test]
    fn population_size_is_exact_every_generation(
        seed in any::<u64>(),
        pop_size in 5usize..60,
        threshold in 0.5f64..4.0,
        fail_rate in 0.0f64..0.5,
    ) {
        let mut config = NeatConfig::paper();
        config.pop_size = pop_size;
        config.species_set.compatibility_threshold = threshold;
        config.stagnation.max_stagnation = 3;
        let mut neat = Neat::new(config.clone(), seed).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        for _ in 0..12 {
            prop_assert_eq!(neat.population().len(), pop_size);
            let evals: Vec<Evaluation> = neat
                .population()
                .iter()
                .map(|_| if rng.random_bool(fail_rate) {
                    Evaluation::Failed { reason: "test".into() }
                } else {
                    Evaluation::Fitness(rng.random_range(-1.0..1.0))
                })
                .collect();
            neat.tell(&evals).unwrap();
            let keys: std::collections::HashSet<u64> = neat.population().iter().map(|g| g.key).collect();
            prop_assert_eq!(keys.len(), pop_size, "genome keys unique");
            let members: usize = neat.species().iter().map(|s| s.members.len()).sum();
            prop_assert_eq!(members, pop_size, "every genome in exactly one species");
            for g in neat.population() {
                prop_assert!(g.check(&config.genome).is_ok());
            }
        }
    }
}
