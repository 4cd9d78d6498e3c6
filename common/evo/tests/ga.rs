//! The standard GA: determinism, checkpoint/resume bit-identity, elitism and operator
//! invariants.

use std::f64::consts::TAU;

use bha_evo::ga::{two_point, GaConfig, StandardGa};
use bha_evo::{generation_rng, Algorithm, Evaluation, GenerationReport};
use proptest::prelude::*;

/// A small config so the tests stay fast; the operators are the paper's.
fn small() -> GaConfig {
    GaConfig {
        population_size: 12,
        genome_length: 40,
        ..GaConfig::paper()
    }
}

/// A deterministic stand-in for the simulator: rewards genes near 1 rad, and fails genomes whose
/// first gene is very negative, so failed evaluations occur in every run.
fn evaluate(genome: &[f64]) -> Evaluation {
    if genome[0] < -3.0 {
        Evaluation::Failed {
            reason: "diverged".into(),
        }
    } else {
        Evaluation::Fitness(-genome.iter().map(|g| (g - 1.0).powi(2)).sum::<f64>())
    }
}

fn step(ga: &mut StandardGa) -> GenerationReport {
    let evaluations: Vec<Evaluation> = ga.population().iter().map(|g| evaluate(g)).collect();
    ga.tell(&evaluations).unwrap()
}

fn bits(ga: &StandardGa) -> Vec<Vec<u64>> {
    ga.population()
        .iter()
        .map(|g| g.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn the_same_seed_gives_a_bit_identical_run() {
    let mut a = StandardGa::new(small(), 42).unwrap();
    let mut b = StandardGa::new(small(), 42).unwrap();
    let mut failures = 0;
    for _ in 0..25 {
        assert_eq!(bits(&a), bits(&b));
        let (ra, rb) = (step(&mut a), step(&mut b));
        assert_eq!(ra.float_bits(), rb.float_bits());
        assert_eq!(ra, rb);
        failures += ra.failed;
    }
    assert!(failures > 0, "the run should exercise failed evaluations");
    assert_eq!(a, b);
    let c = StandardGa::new(small(), 43).unwrap();
    assert_ne!(bits(&StandardGa::new(small(), 42).unwrap()), bits(&c));
}

#[test]
fn checkpoint_and_resume_is_identical_to_the_uninterrupted_run() {
    let mut uninterrupted = StandardGa::new(small(), 7).unwrap();
    let mut reports = Vec::new();
    for _ in 0..30 {
        reports.push(step(&mut uninterrupted));
    }

    let mut first = StandardGa::new(small(), 7).unwrap();
    for _ in 0..10 {
        step(&mut first);
    }
    let checkpoint = serde_json::to_string(&first).unwrap();
    drop(first);
    let mut resumed: StandardGa = serde_json::from_str(&checkpoint).unwrap();
    assert_eq!(resumed.generation(), 10);
    for expected in &reports[10..] {
        let got = step(&mut resumed);
        assert_eq!(got.float_bits(), expected.float_bits());
        assert_eq!(&got, expected);
    }
    assert_eq!(bits(&resumed), bits(&uninterrupted));
    let (best_a, fa) = resumed.best().unwrap();
    let (best_b, fb) = uninterrupted.best().unwrap();
    assert_eq!(fa.to_bits(), fb.to_bits());
    assert_eq!(best_a, best_b);
}

#[test]
fn evolution_improves_the_stand_in_fitness() {
    let mut ga = StandardGa::new(small(), 1).unwrap();
    let first = step(&mut ga).best.unwrap();
    for _ in 0..60 {
        step(&mut ga);
    }
    assert!(ga.best().unwrap().1 > first);
}

#[test]
fn failed_evaluations_are_never_the_elite() {
    let mut ga = StandardGa::new(small(), 3).unwrap();
    let all_failed = vec![
        Evaluation::Failed {
            reason: "worker lost".into()
        };
        12
    ];
    let report = ga.tell(&all_failed).unwrap();
    assert_eq!(report.failed, 12);
    assert_eq!(report.best, None);
    assert!(ga.best().is_none(), "no elite before a success");
    let mut evaluations = all_failed.clone();
    evaluations[5] = Evaluation::Fitness(-3.0);
    let winner = ga.population()[5].clone();
    ga.tell(&evaluations).unwrap();
    assert_eq!(ga.best().unwrap(), (&winner, -3.0));
    assert_eq!(ga.population()[0], winner, "the elite sits in slot 0");
    ga.tell(&all_failed).unwrap();
    assert_eq!(ga.best().unwrap(), (&winner, -3.0));
    assert_eq!(ga.population()[0], winner);
}

#[test]
fn tell_rejects_the_wrong_number_of_evaluations() {
    let mut ga = StandardGa::new(small(), 3).unwrap();
    let err = ga.tell(&[Evaluation::Fitness(1.0)]).unwrap_err();
    assert!(err.to_string().contains("expected 12"), "{err}");
    assert_eq!(ga.generation(), 0, "a rejected tell changes nothing");
}

#[test]
fn invalid_config_is_rejected() {
    let err = StandardGa::new(
        GaConfig {
            population_size: 0,
            ..small()
        },
        0,
    )
    .unwrap_err();
    assert!(err.to_string().contains("ga.population_size"), "{err}");
}

#[test]
fn damaged_checkpoints_are_rejected_with_the_field() {
    let ga = StandardGa::new(small(), 5).unwrap();
    let mut value = serde_json::to_value(&ga).unwrap();
    value["population"][3][7] = serde_json::json!(100.0);
    let err = serde_json::from_value::<StandardGa>(value).unwrap_err();
    assert!(err.to_string().contains("population[3]"), "{err}");

    let mut value = serde_json::to_value(&ga).unwrap();
    value["population"].as_array_mut().unwrap().pop();
    let err = serde_json::from_value::<StandardGa>(value).unwrap_err();
    assert!(err.to_string().contains("population"), "{err}");

    let mut value = serde_json::to_value(&ga).unwrap();
    value["config"]["mutation_probability"] = serde_json::json!(2.0);
    let err = serde_json::from_value::<StandardGa>(value).unwrap_err();
    assert!(err.to_string().contains("ga.mutation_probability"), "{err}");
}

#[test]
fn paper_population_has_1280_genes_in_range() {
    let ga = StandardGa::new(GaConfig::paper(), 0).unwrap();
    assert_eq!(ga.population().len(), 50);
    for genome in ga.population() {
        assert_eq!(genome.len(), 1280);
        assert!(genome.iter().all(|g| g.abs() <= TAU));
    }
}

/// Random evaluations (some failed) for a population of `n`.
fn random_evaluations(n: usize) -> impl Strategy<Value = Vec<Evaluation>> {
    prop::collection::vec(
        prop_oneof![
            4 => (-10.0f64..10.0).prop_map(Evaluation::Fitness),
            1 => Just(Evaluation::Failed { reason: "diverged".into() }),
        ],
        n,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn offsets_stay_in_range_and_elitism_never_loses_the_best(
        seed in any::<u64>(),
        bound in 0.1f64..10.0,
        generations in prop::collection::vec(random_evaluations(10), 1..12),
    ) {
        let config = GaConfig { population_size: 10, genome_length: 16, offset_bound: bound, ..GaConfig::paper() };
        let mut ga = StandardGa::new(config, seed).unwrap();
        let mut best_so_far: Option<f64> = None;
        for evaluations in &generations {
            let best_now = evaluations.iter().filter_map(Evaluation::fitness).fold(None, |b: Option<f64>, f| Some(b.map_or(f, |b| b.max(f))));
            if let Some(f) = best_now {
                best_so_far = Some(best_so_far.map_or(f, |b| b.max(f)));
            }
            ga.tell(evaluations).unwrap();
            for genome in ga.population() {
                prop_assert!(genome.iter().all(|g| g.abs() <= bound));
            }
            match (ga.best(), best_so_far) {
                (Some((genome, f)), Some(expected)) => {
                    prop_assert_eq!(f.to_bits(), expected.to_bits());
                    prop_assert_eq!(&ga.population()[0], genome);
                }
                (None, None) => {}
                (got, expected) => prop_assert!(false, "best {:?} vs expected {:?}", got.map(|b| b.1), expected),
            }
        }
    }

    #[test]
    fn crossover_keeps_both_parental_genes_at_every_position(
        seed in any::<u64>(),
        parents in (2usize..64).prop_flat_map(|n| (prop::collection::vec(-TAU..TAU, n), prop::collection::vec(-TAU..TAU, n))),
    ) {
        let (p1, p2) = parents;
        let (mut c1, mut c2) = (p1.clone(), p2.clone());
        two_point(&mut c1, &mut c2, &mut generation_rng(seed, 0));
        let mut swapped = Vec::new();
        for i in 0..p1.len() {
            let mut children = [c1[i].to_bits(), c2[i].to_bits()];
            let mut parents = [p1[i].to_bits(), p2[i].to_bits()];
            children.sort_unstable();
            parents.sort_unstable();
            prop_assert_eq!(children, parents);
            if c1[i].to_bits() != p1[i].to_bits() || c2[i].to_bits() != p2[i].to_bits() {
                swapped.push(i);
            }
        }
        if let (Some(first), Some(last)) = (swapped.first(), swapped.last()) {
            prop_assert!(last - first < p1.len());
        }
    }
}
