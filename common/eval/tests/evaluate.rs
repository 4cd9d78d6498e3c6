//! The evaluation on paper-sized morphologies of the project's own (so these tests need none of
//! the paper's data): it is the simulator's tip displacement in voxel lengths, the mean over
//! several morphologies, identical bit for bit after the context and the genome travel over the
//! wire, and a clear failure when genome and context do not fit.

use std::path::Path;
use std::sync::Arc;

use bha_eval::{evaluate, lattice_of, substrate_id, ControllerSpec, EvalContext, TaskGenome};
use bha_evo::hyperneat::{self, HyperNeatSettings};
use bha_evo::{
    Activation, Aggregation, ConnectionGene, ControllerSettings, Evaluation, Genome, NodeGene,
};
use bha_proto::convert as wire;
use bha_proto::WireLimits;
use bha_sim::formats::paper_json;
use bha_sim::{simulate, Morphology, SimSettings};

/// A built-in morphology (`bender`, `swell`: full 20 × 8 × 8 lattices) or one of the project's
/// designs in `data/morphologies/` (`bha_8`: 956 voxels with holes).
fn morphology(name: &str) -> Morphology {
    if let Ok(m) = bha_sim::builtin::builtin(name) {
        return m;
    }
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/morphologies/{name}.json"));
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    paper_json::parse(&text).unwrap()
}

fn context(morphologies: Vec<Morphology>, controller: ControllerSpec) -> EvalContext {
    EvalContext::simulation(morphologies, SimSettings::paper(), controller)
}

/// A small CPPN: phase = sin(0.3·x − 0.2·z + 0.1) through one hidden gauss node on y.
fn cppn() -> Genome {
    let mut g = Genome::empty(7);
    let node = |key, activation| NodeGene {
        key,
        bias: 0.1,
        response: 1.0,
        activation,
        aggregation: Aggregation::Sum,
    };
    g.nodes.insert(node(0, Activation::Sin));
    g.nodes.insert(node(1, Activation::Gauss));
    for (key, weight) in [
        ((-1, 0), 0.3),
        ((-3, 0), -0.2),
        ((-2, 1), 0.5),
        ((1, 0), 0.7),
    ] {
        g.connections.insert(ConnectionGene {
            key,
            weight,
            enabled: true,
        });
    }
    g
}

fn fitness(e: &Evaluation) -> f64 {
    match e {
        Evaluation::Fitness(f) => *f,
        Evaluation::Failed { reason } => panic!("unexpected failure: {reason}"),
    }
}

#[test]
fn a_ga_genome_scores_the_simulated_tip_displacement_in_voxel_lengths() {
    let m = morphology("bha_8");
    let offsets: Vec<f64> = (0..m.cell_count()).map(|i| (i % 13) as f64 * 0.1).collect();
    let direct = simulate(&m, &offsets, &SimSettings::paper()).unwrap();
    let outcome = evaluate(
        &context(vec![m.clone()], ControllerSpec::Ga),
        &TaskGenome::Ga(offsets),
    );
    let expected = direct.tip_dz_m / m.voxel_size_m;
    assert_eq!(fitness(&outcome.evaluation).to_bits(), expected.to_bits());
    assert_eq!(outcome.morphologies.len(), 1);
    assert_eq!(outcome.morphologies[0].steps, direct.steps);
}

#[test]
fn several_morphologies_give_the_mean_and_survive_the_wire_bit_for_bit() {
    let ctx = context(
        vec![
            morphology("bha_8"),
            morphology("bender"),
            morphology("swell"),
        ],
        ControllerSpec::Neat(ControllerSettings::paper()),
    );
    let genome = TaskGenome::Neat(cppn());
    let here = evaluate(&ctx, &genome);
    let f = fitness(&here.evaluation);
    let mean = here
        .morphologies
        .iter()
        .map(|m| m.tip_dz_voxels)
        .sum::<f64>()
        / 3.0;
    assert_eq!(f.to_bits(), mean.to_bits());
    assert!(f != 0.0, "the controller moves the tip");

    // What a remote worker sees: the context and genome decoded from their wire forms.
    let limits = WireLimits::default();
    let remote_ctx = wire::context_from_wire(wire::context_to_wire(&ctx), &limits).unwrap();
    assert_eq!(remote_ctx, ctx);
    let remote_genome = wire::genome_from_wire(wire::genome_to_wire(&genome), &limits).unwrap();
    assert_eq!(remote_genome, genome);
    let there = evaluate(&Arc::new(remote_ctx), &remote_genome);
    assert_eq!(fitness(&there.evaluation).to_bits(), f.to_bits());
    // And the server accepts the remote result as the same value.
    let wire_result = wire::outcome_to_wire(1, &there);
    let Some(bha_proto::v1::task_result::Outcome::Evaluated(e)) = wire_result.outcome else {
        panic!("an evaluated result");
    };
    let back = wire::outcome_from_wire(e, wire_result.timings, 3).unwrap();
    assert_eq!(back.evaluation, here.evaluation);
    assert_eq!(back.morphologies, here.morphologies);
}

#[test]
fn genomes_that_do_not_fit_the_context_fail_with_a_reason() {
    let m = morphology("bender");
    let reason = |ctx: &EvalContext, g: &TaskGenome| match evaluate(ctx, g).evaluation {
        Evaluation::Failed { reason } => reason,
        Evaluation::Fitness(f) => panic!("expected a failure, got fitness {f}"),
    };
    let ga = context(vec![m.clone()], ControllerSpec::Ga);
    let r = reason(&ga, &TaskGenome::Ga(vec![0.0; 5]));
    assert!(r.contains("5 offsets") && r.contains(&m.name), "{r}");
    let r = reason(&ga, &TaskGenome::Ga(vec![f64::NAN; m.cell_count()]));
    assert!(r.contains("not finite"), "{r}");
    let r = reason(&ga, &TaskGenome::Neat(cppn()));
    assert!(
        r.contains("neat genome cannot be decoded by a ga controller"),
        "{r}"
    );
    let neat = context(vec![m], ControllerSpec::Neat(ControllerSettings::paper()));
    let mut cyclic = cppn();
    cyclic.connections.insert(ConnectionGene {
        key: (0, 1),
        weight: 1.0,
        enabled: true,
    });
    let r = reason(&neat, &TaskGenome::Neat(cyclic));
    assert!(r.contains("NEAT genome 7"), "{r}");
}

#[test]
fn the_probe_context_simulates_nothing() {
    let out = evaluate(
        &EvalContext::Probe,
        &TaskGenome::Ga(vec![1.0, 2.0, f64::NAN]),
    );
    assert_eq!(out.evaluation, Evaluation::Fitness(1.5));
    assert!(out.morphologies.is_empty());
    let out = evaluate(&EvalContext::Probe, &TaskGenome::Neat(cppn()));
    assert_eq!(
        out.evaluation,
        Evaluation::Fitness((0.3 - 0.2 + 0.5 + 0.7) / 4.0)
    );
}

#[test]
fn a_hyperneat_genome_paints_the_substrate_and_survives_the_wire_bit_for_bit() {
    let m = morphology("bender");
    let settings = HyperNeatSettings::paper();
    let offsets = hyperneat::phase_offsets(&cppn(), &settings, &lattice_of(&m)).unwrap();
    let direct = simulate(&m, &offsets, &SimSettings::paper()).unwrap();
    let ctx = context(
        vec![m.clone()],
        ControllerSpec::HyperNeat(Box::new(settings)),
    );
    let genome = TaskGenome::HyperNeat {
        cppn: cppn(),
        substrate: substrate_id(&HyperNeatSettings::paper().substrate).unwrap(),
    };
    let here = evaluate(&ctx, &genome);
    let f = fitness(&here.evaluation);
    assert_eq!(f.to_bits(), (direct.tip_dz_m / m.voxel_size_m).to_bits());

    let limits = WireLimits::default();
    let remote_ctx = wire::context_from_wire(wire::context_to_wire(&ctx), &limits).unwrap();
    assert_eq!(remote_ctx, ctx);
    let remote_genome = wire::genome_from_wire(wire::genome_to_wire(&genome), &limits).unwrap();
    assert_eq!(remote_genome, genome);
    let there = evaluate(&remote_ctx, &remote_genome);
    assert_eq!(fitness(&there.evaluation).to_bits(), f.to_bits());

    // A genome evolved for another substrate is refused, naming both.
    let other = TaskGenome::HyperNeat {
        cppn: cppn(),
        substrate: substrate_id(&HyperNeatSettings::paper_code().substrate).unwrap(),
    };
    match evaluate(&ctx, &other).evaluation {
        Evaluation::Failed { reason } => assert!(
            reason.contains("was evolved for substrate")
                && reason.contains(&substrate_id(&HyperNeatSettings::paper().substrate).unwrap()),
            "{reason}"
        ),
        Evaluation::Fitness(f) => panic!("expected a failure, got {f}"),
    }

    // A HyperNEAT genome is not a NEAT controller's, nor the other way round.
    let neat = context(vec![m], ControllerSpec::Neat(ControllerSettings::paper()));
    match evaluate(&neat, &genome).evaluation {
        Evaluation::Failed { reason } => assert!(
            reason.contains("hyperneat genome cannot be decoded by a neat controller"),
            "{reason}"
        ),
        Evaluation::Fitness(f) => panic!("expected a failure, got {f}"),
    }
    match evaluate(&ctx, &TaskGenome::Neat(cppn())).evaluation {
        Evaluation::Failed { reason } => assert!(
            reason.contains("neat genome cannot be decoded by a hyperneat controller"),
            "{reason}"
        ),
        Evaluation::Fitness(f) => panic!("expected a failure, got {f}"),
    }
}

#[test]
fn a_context_prepares_its_worlds_once_and_gives_the_same_bits_as_fresh_ones() {
    let shared_ctx = context(
        vec![morphology("bha_8"), morphology("swell")],
        ControllerSpec::Ga,
    );
    let cells = morphology("bha_8").cell_count();
    let genomes: Vec<TaskGenome> = (0..3)
        .map(|k| TaskGenome::Ga((0..cells).map(|i| ((i + k) % 7) as f64 * 0.2).collect()))
        .collect();
    for g in &genomes {
        let reused = evaluate(&shared_ctx, g);
        let fresh = evaluate(
            &context(
                vec![morphology("bha_8"), morphology("swell")],
                ControllerSpec::Ga,
            ),
            g,
        );
        assert_eq!(
            fitness(&reused.evaluation).to_bits(),
            fitness(&fresh.evaluation).to_bits()
        );
        assert_eq!(reused.morphologies, fresh.morphologies);
    }
    // A morphology that cannot be simulated fails every genome with the simulator's reason.
    let mut broken = morphology("bha_8");
    broken.voxel_size_m = -1.0;
    let ctx = context(vec![broken], ControllerSpec::Ga);
    for g in &genomes {
        match evaluate(&ctx, g).evaluation {
            Evaluation::Failed { reason } => assert!(reason.contains("voxel size"), "{reason}"),
            Evaluation::Fitness(f) => panic!("expected a failure, got {f}"),
        }
    }
}

#[test]
fn a_timed_probe_scores_like_the_probe_and_reports_its_wait() {
    let genome = TaskGenome::Ga(vec![0.25, 0.5, f64::NAN, 1.0]);
    let plain = evaluate(&EvalContext::Probe, &genome);
    let timed = evaluate(&EvalContext::TimedProbe { wait_us: 1_000 }, &genome);
    // The mean of the finite offsets, whether or not the probe waits first.
    assert_eq!(plain.evaluation, Evaluation::Fitness(1.75 / 3.0));
    assert_eq!(timed.evaluation, plain.evaluation);
    assert!(timed.morphologies.is_empty());
    // The measured wait is reported as the evaluation's time; a sleep never ends early.
    assert!(timed.timings.simulate_us >= 1_000, "{:?}", timed.timings);
    assert_eq!(plain.timings.simulate_us, 0);
}
