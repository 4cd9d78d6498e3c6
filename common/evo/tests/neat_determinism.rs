//! Same seed → bit-identical runs; a checkpoint resumed mid-run continues exactly as the
//! uninterrupted run (compared bit for bit over 24 generations); failed evaluations rank last.

use bha_evo::controller::{phase_offsets, ControllerSettings};
use bha_evo::neat::Neat;
use bha_evo::{Algorithm, Evaluation, Genome, Lattice, NeatConfig};

/// A deterministic stand-in fitness of a controller: a smooth function of its offsets on a small
/// lattice, failed when the genome decodes to all zeros (exercises the failed path).
fn fitness(genome: &Genome) -> Evaluation {
    let lattice = Lattice {
        dims: [4, 2, 2],
        materials: (0..16).map(|i| [0u8, 1, 3][i % 3]).collect(),
    };
    let offsets = phase_offsets(genome, &ControllerSettings::paper(), &lattice).unwrap();
    if offsets.iter().all(|&o| o == 0.0) {
        return Evaluation::Failed {
            reason: "all zero".into(),
        };
    }
    let f = offsets
        .iter()
        .enumerate()
        .map(|(i, o)| (o - (i as f64 * 0.4).sin()).powi(2))
        .sum::<f64>();
    Evaluation::Fitness(-f)
}

/// Every bit of a generation: genome structure and attributes, plus fitnesses.
fn fingerprint(neat: &Neat, evals: &[Evaluation]) -> Vec<u64> {
    let mut out = Vec::new();
    for g in neat.population() {
        out.push(g.key);
        for n in g.nodes.iter() {
            out.extend([
                n.key as u64,
                n.bias.to_bits(),
                n.response.to_bits(),
                n.activation as u64,
            ]);
        }
        for c in g.connections.iter() {
            out.extend([
                c.key.0 as u64,
                c.key.1 as u64,
                c.weight.to_bits(),
                c.enabled as u64,
            ]);
        }
    }
    for e in evals {
        out.push(e.fitness().map_or(u64::MAX, f64::to_bits));
    }
    out
}

fn run(neat: &mut Neat, generations: u32) -> Vec<Vec<u64>> {
    let mut prints = Vec::new();
    for _ in 0..generations {
        let evals: Vec<Evaluation> = neat.population().iter().map(fitness).collect();
        prints.push(fingerprint(neat, &evals));
        neat.tell(&evals).unwrap();
    }
    prints
}

#[test]
fn same_seed_same_run_bit_for_bit() {
    let mut a = Neat::new(NeatConfig::paper(), 7).unwrap();
    let mut b = Neat::new(NeatConfig::paper(), 7).unwrap();
    assert!(
        run(&mut a, 15) == run(&mut b, 15),
        "same seed, different runs"
    );
    let mut c = Neat::new(NeatConfig::paper(), 8).unwrap();
    assert_ne!(
        run(&mut c, 2),
        run(&mut Neat::new(NeatConfig::paper(), 7).unwrap(), 2)
    );
}

#[test]
fn checkpoint_resume_continues_exactly() {
    let mut straight = Neat::new(NeatConfig::paper(), 11).unwrap();
    let expected = run(&mut straight, 24);

    let mut first = Neat::new(NeatConfig::paper(), 11).unwrap();
    let mut got = run(&mut first, 9);
    let checkpoint = first.to_checkpoint();
    drop(first);
    let mut resumed = Neat::from_checkpoint(&checkpoint).unwrap();
    assert_eq!(resumed.generation(), 9);
    got.extend(run(&mut resumed, 15));
    assert_eq!(got.len(), expected.len());
    for (g, (a, b)) in got.iter().zip(&expected).enumerate() {
        assert!(a == b, "generation {g} differs after resume");
    }
    assert_eq!(resumed, straight);
}

#[test]
fn bad_checkpoints_are_errors() {
    let e = Neat::from_checkpoint("{\"config\": 3}")
        .unwrap_err()
        .to_string();
    assert!(e.contains("checkpoint"), "{e}");
    let neat = Neat::new(NeatConfig::paper(), 1).unwrap();
    let text = neat
        .to_checkpoint()
        .replace("\"pop_size\":50", "\"pop_size\":51");
    let e = Neat::from_checkpoint(&text).unwrap_err().to_string();
    assert!(e.contains("pop_size"), "{e}");
}

#[test]
fn failed_and_non_finite_evaluations_rank_last() {
    let mut neat = Neat::new(NeatConfig::paper(), 3).unwrap();
    let n = neat.population().len();
    let mut evals = vec![
        Evaluation::Failed {
            reason: "diverged".into()
        };
        n
    ];
    evals[4] = Evaluation::Fitness(-1e9);
    evals[5] = Evaluation::Fitness(f64::NAN);
    evals[6] = Evaluation::Fitness(f64::INFINITY);
    let best_key = neat.population()[4].key;
    let report = neat.tell(&evals).unwrap();
    assert_eq!(report.failed, n - 1);
    assert_eq!(report.best, Some(-1e9));
    let (best, f) = neat.best().unwrap();
    assert_eq!((best.key, f), (best_key, -1e9));
    // The only successful genome is an elite of its species, kept with its key.
    assert!(neat.population().iter().any(|g| g.key == best_key));
    let e = neat.tell(&evals[..3]).unwrap_err().to_string();
    assert!(e.contains("expected 50"), "{e}");
}

#[test]
fn every_evaluation_failing_still_breeds_a_full_population() {
    let mut neat = Neat::new(NeatConfig::paper(), 5).unwrap();
    for _ in 0..5 {
        let evals = vec![Evaluation::Failed { reason: "x".into() }; neat.population().len()];
        let r = neat.tell(&evals).unwrap();
        assert_eq!(r.best, None);
        assert_eq!(neat.population().len(), 50);
    }
    assert!(neat.best().is_none());
}

/// FNV-1a over a run's fingerprints: a stable digest to pin a run.
fn digest(prints: &[Vec<u64>]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for word in prints.iter().flatten() {
        for byte in word.to_le_bytes() {
            h = (h ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Regression guard for speed work: these runs (the paper's controllers with the stand-in
/// fitness, and XOR) must keep every bit. The digests were regenerated on purpose once, with the
/// move to rand 0.10 (issue 9: every random stream changed; checkpoint format 2); before that
/// they were those of the code before the NEAT speed work of issue 3. A change of either digest
/// is a change of behaviour: make it only on purpose, and say so. (The activations call the platform's libm,
/// so another libm, not glibc on x86-64, may round differently and give other digests.)
#[test]
fn known_runs_keep_their_bits() {
    let mut paper = Neat::new(NeatConfig::paper(), 11).unwrap();
    let paper_digest = digest(&run(&mut paper, 25));
    let mut xor = Neat::new(NeatConfig::xor_standard(), 3).unwrap();
    let mut prints = Vec::new();
    for _ in 0..40 {
        let evals: Vec<Evaluation> = xor
            .population()
            .iter()
            .map(bha_evo::xor::xor_fitness)
            .collect();
        prints.push(fingerprint(&xor, &evals));
        xor.tell(&evals).unwrap();
    }
    let xor_digest = digest(&prints);
    assert_eq!(
        (paper_digest, xor_digest),
        (0xf299_f391_14b5_0ba4, 0x4eb3_7d8b_71b8_a4f9),
        "digests {paper_digest:#018x}, {xor_digest:#018x}"
    );
}

#[test]
fn concluding_at_the_threshold_records_the_best_without_breeding() {
    let mut config = NeatConfig::paper();
    config.pop_size = 12;
    config.fitness_threshold = 0.25;
    let mut neat = Neat::new(config, 3).unwrap();
    let evals: Vec<Evaluation> = (0..12)
        .map(|i| Evaluation::Fitness(if i == 5 { 0.3 } else { 0.01 * i as f64 }))
        .collect();
    assert!(neat.reaches_threshold(&evals));
    let before: Vec<u64> = neat.population().iter().map(|g| g.key).collect();
    let report = neat.conclude(&evals).unwrap();
    assert_eq!(report.generation, 0);
    assert_eq!(report.best.map(f64::to_bits), Some(0.3f64.to_bits()));
    // Nothing bred: same generation, same genomes; the best is genome 5 of the evaluated ones.
    assert_eq!(neat.generation(), 0);
    let after: Vec<u64> = neat.population().iter().map(|g| g.key).collect();
    assert_eq!(after, before);
    let (best, f) = neat.best().unwrap();
    assert_eq!((best.key, f.to_bits()), (before[5], 0.3f64.to_bits()));
    // Below the threshold it is not reached; failed evaluations never reach it.
    let low: Vec<Evaluation> = (0..12).map(|_| Evaluation::Fitness(0.1)).collect();
    assert!(!neat.reaches_threshold(&low));
    let failed: Vec<Evaluation> = (0..12)
        .map(|_| Evaluation::Failed { reason: "x".into() })
        .collect();
    assert!(!neat.reaches_threshold(&failed));
}
