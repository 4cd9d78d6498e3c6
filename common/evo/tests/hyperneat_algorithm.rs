//! HyperNEAT as an algorithm: NEAT over CPPN genomes decoded through the substrate. Same seed →
//! bit-identical run; checkpoint + resume → identical to the uninterrupted run.

use bha_evo::hyperneat::{self, HyperNeat, HyperNeatSettings};
use bha_evo::{Algorithm, Evaluation, GenerationReport, Lattice, NeatConfig};

fn lattice() -> Lattice {
    Lattice {
        dims: [20, 8, 8],
        materials: (0..1280).map(|i| [1u8, 3, 3, 0][(i / 3) % 4]).collect(),
    }
}

/// A stand-in for the simulator that depends on the decoded offsets: contractile cells near
/// π/2 score. A genome that cannot be decoded is a failed evaluation.
fn evaluate(
    genome: &bha_evo::Genome,
    settings: &HyperNeatSettings,
    lattice: &Lattice,
) -> Evaluation {
    match hyperneat::phase_offsets(genome, settings, lattice) {
        Ok(offsets) => {
            let score: f64 = offsets
                .iter()
                .zip(&lattice.materials)
                .filter(|(_, &m)| m == 3)
                .map(|(o, _)| o.sin() + 0.1 * (o * 0.37 + 1.0).cos())
                .sum();
            Evaluation::Fitness(score / offsets.len() as f64)
        }
        Err(e) => Evaluation::Failed {
            reason: e.to_string(),
        },
    }
}

fn config() -> NeatConfig {
    let mut c = hyperneat::paper_config();
    c.pop_size = 24;
    c.no_fitness_termination = true;
    c
}

fn step(run: &mut HyperNeat, settings: &HyperNeatSettings, lattice: &Lattice) -> GenerationReport {
    let evaluations: Vec<Evaluation> = run
        .population()
        .iter()
        .map(|g| evaluate(g, settings, lattice))
        .collect();
    run.tell(&evaluations).unwrap()
}

#[test]
fn the_paper_hyperneat_config_is_the_neat_config() {
    let Some([path]) = bha_paper_data::test_files(["reference/paper_controller_HyperNEAT.cfg"])
    else {
        return;
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut file = NeatConfig::from_neat_python_ini(&text).unwrap();
    assert!(
        !file.genome.feed_forward,
        "the paper's file keeps feed_forward = False"
    );
    file.genome.feed_forward = true;
    assert_eq!(file, hyperneat::paper_config());
    HyperNeatSettings::paper()
        .validate(&hyperneat::paper_config().genome)
        .unwrap();
}

#[test]
fn the_same_seed_gives_a_bit_identical_hyperneat_run() {
    let (settings, lattice) = (HyperNeatSettings::paper(), lattice());
    let mut a = HyperNeat::new(config(), 9).unwrap();
    let mut b = HyperNeat::new(config(), 9).unwrap();
    for _ in 0..20 {
        assert_eq!(a.population(), b.population());
        let (ra, rb) = (
            step(&mut a, &settings, &lattice),
            step(&mut b, &settings, &lattice),
        );
        assert_eq!(ra.float_bits(), rb.float_bits());
        assert_eq!(ra, rb);
    }
    assert_eq!(a, b);
    let (best, fitness) = a.best().unwrap();
    let offsets = hyperneat::phase_offsets(best, &settings, &lattice).unwrap();
    let again = hyperneat::phase_offsets(best, &settings, &lattice).unwrap();
    assert_eq!(
        offsets.iter().map(|o| o.to_bits()).collect::<Vec<_>>(),
        again.iter().map(|o| o.to_bits()).collect::<Vec<_>>()
    );
    assert!(fitness.is_finite());
}

#[test]
fn hyperneat_checkpoint_and_resume_is_identical_to_the_uninterrupted_run() {
    let (settings, lattice) = (HyperNeatSettings::paper(), lattice());
    let mut uninterrupted = HyperNeat::new(config(), 4).unwrap();
    let reports: Vec<GenerationReport> = (0..24)
        .map(|_| step(&mut uninterrupted, &settings, &lattice))
        .collect();

    let mut first = HyperNeat::new(config(), 4).unwrap();
    for _ in 0..4 {
        step(&mut first, &settings, &lattice);
    }
    let checkpoint = first.to_checkpoint();
    drop(first);
    let mut resumed = HyperNeat::from_checkpoint(&checkpoint).unwrap();
    for expected in &reports[4..] {
        let got = step(&mut resumed, &settings, &lattice);
        assert_eq!(got.float_bits(), expected.float_bits());
    }
    assert_eq!(resumed, uninterrupted);
}
