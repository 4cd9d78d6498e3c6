//! `evaluate_batch` (the batch engine behind a worker's tasks) gives every genome the outcome
//! of `evaluate` on it alone, bit for bit: fitness, per-morphology results and failures, also
//! when some genomes do not fit the context, when some diverge and the others go on, over
//! several morphologies, and whatever the grouping of tasks by context.

use std::path::Path;
use std::sync::Arc;

use bha_eval::{
    evaluate, evaluate_batch, evaluate_batch_caught, evaluate_grouped, ControllerSpec, EvalContext,
    TaskGenome, TaskOutcome,
};
use bha_evo::{Activation, Aggregation, ConnectionGene, ControllerSettings, Genome, NodeGene};
use bha_sim::formats::paper_json;
use bha_sim::{Morphology, SimSettings};

/// A built-in morphology or one of `data/morphologies/` (none of the paper's data needed).
fn morphology(name: &str) -> Morphology {
    if let Ok(m) = bha_sim::builtin::builtin(name) {
        return m;
    }
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/morphologies/{name}.json"));
    paper_json::parse(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The outcome without its timings; `{:?}` prints each f64 in its shortest round-trip form, so
/// equal text means equal bits.
fn bits(outcome: &TaskOutcome) -> String {
    format!("{:?} {:?}", outcome.evaluation, outcome.morphologies)
}

/// A random phase field: offsets in [−1, 1) from a seed.
fn field(cells: usize, seed: u64) -> Vec<f64> {
    bha_sim::builtin::seeded_field(cells, seed, 1.0)
}

/// Checks `evaluate_batch` and `evaluate_batch_caught` against `evaluate` on each genome; the
/// single outcomes.
fn check(context: &EvalContext, genomes: &[TaskGenome]) -> Vec<TaskOutcome> {
    let refs: Vec<&TaskGenome> = genomes.iter().collect();
    let singles: Vec<TaskOutcome> = genomes.iter().map(|g| evaluate(context, g)).collect();
    let batch = evaluate_batch(context, &refs);
    let caught = evaluate_batch_caught(context, &refs);
    assert_eq!(batch.len(), genomes.len());
    assert_eq!(caught.len(), genomes.len());
    for (i, single) in singles.iter().enumerate() {
        assert_eq!(bits(&batch[i]), bits(single), "genome {i}");
        assert_eq!(
            bits(caught[i].as_ref().unwrap()),
            bits(single),
            "genome {i}, caught"
        );
    }
    singles
}

fn ga_context(names: &[&str], settings: SimSettings) -> EvalContext {
    EvalContext::simulation(
        names.iter().map(|n| morphology(n)).collect(),
        settings,
        ControllerSpec::Ga,
    )
}

#[test]
fn a_batch_of_ga_genomes_gets_each_genomes_own_outcome() {
    let context = ga_context(&["bender"], SimSettings::paper());
    let cells = morphology("bender").cell_count();
    // Full batches, a partial one, and genomes that fail before simulating among them.
    let mut genomes: Vec<TaskGenome> = (0..6).map(|s| TaskGenome::Ga(field(cells, s))).collect();
    genomes.insert(2, TaskGenome::Ga(vec![0.0; cells - 1]));
    let mut non_finite = field(cells, 99);
    non_finite[7] = f64::NAN;
    genomes.insert(5, TaskGenome::Ga(non_finite));
    let singles = check(&context, &genomes);
    assert_eq!(
        singles
            .iter()
            .filter(|o| o.evaluation.fitness().is_some())
            .count(),
        6
    );
}

#[test]
fn over_several_morphologies_every_genome_gets_its_mean() {
    let context = ga_context(&["bender", "bha_8", "swell"], SimSettings::paper());
    let cells = morphology("bender").cell_count();
    let genomes: Vec<TaskGenome> = (10..15).map(|s| TaskGenome::Ga(field(cells, s))).collect();
    for outcome in check(&context, &genomes) {
        assert_eq!(outcome.morphologies.len(), 3);
    }
}

#[test]
fn a_diverging_genome_fails_alone_and_the_others_go_on() {
    let cells = morphology("bender").cell_count();
    let genomes: Vec<TaskGenome> = (20..28).map(|s| TaskGenome::Ga(field(cells, s))).collect();
    // Under a doubling series of strain limits, one splits the batch into diverged and not.
    let mut split = false;
    for k in 0..10 {
        let settings = SimSettings {
            max_strain: 0.005 * f64::from(1u32 << k),
            ..SimSettings::paper()
        };
        let singles = check(&ga_context(&["bender", "swell"], settings), &genomes);
        let failed = singles
            .iter()
            .filter(|o| o.evaluation.fitness().is_none())
            .count();
        split |= failed > 0 && failed < genomes.len();
    }
    assert!(
        split,
        "no strain limit split the genomes into diverged and not"
    );
}

/// A CPPN: phase = sin(w·x + 0.1) for a weight per genome.
fn cppn(weight: f64) -> Genome {
    let mut g = Genome::empty(3);
    g.nodes.insert(NodeGene {
        key: 0,
        bias: 0.1,
        response: 1.0,
        activation: Activation::Sin,
        aggregation: Aggregation::Sum,
    });
    g.connections.insert(ConnectionGene {
        key: (-1, 0),
        weight,
        enabled: true,
    });
    g
}

#[test]
fn neat_genomes_and_tasks_of_several_contexts_batch_by_context() {
    let neat = Arc::new(EvalContext::simulation(
        vec![morphology("bender")],
        SimSettings::paper(),
        ControllerSpec::Neat(ControllerSettings::default()),
    ));
    let ga = Arc::new(ga_context(&["swell"], SimSettings::paper()));
    let cells = morphology("swell").cell_count();
    let genomes: Vec<TaskGenome> = (0..5)
        .map(|i| TaskGenome::Neat(cppn(0.1 + 0.05 * f64::from(i))))
        .collect();
    check(&neat, &genomes);
    // Tasks of two contexts interleaved, as a worker may hold them; a NEAT genome sent to the
    // GA context fails with a reason, alone.
    let ga_genomes: Vec<TaskGenome> = (0..3).map(|s| TaskGenome::Ga(field(cells, s))).collect();
    let tasks: Vec<(&Arc<EvalContext>, &TaskGenome)> = vec![
        (&neat, &genomes[0]),
        (&neat, &genomes[1]),
        (&ga, &ga_genomes[0]),
        (&ga, &genomes[2]),
        (&ga, &ga_genomes[1]),
        (&neat, &genomes[3]),
        (&ga, &ga_genomes[2]),
    ];
    let grouped = evaluate_grouped(&tasks);
    assert_eq!(grouped.len(), tasks.len());
    for (i, ((context, genome), outcome)) in tasks.iter().zip(&grouped).enumerate() {
        let single = evaluate(context, genome);
        assert_eq!(bits(outcome.as_ref().unwrap()), bits(&single), "task {i}");
    }
    assert!(grouped[3].as_ref().unwrap().evaluation.fitness().is_none());
}

#[test]
fn probe_contexts_evaluate_each_genome_as_alone() {
    let genomes: Vec<TaskGenome> = (0..5).map(|s| TaskGenome::Ga(field(8, s))).collect();
    check(&EvalContext::Probe, &genomes);
}
