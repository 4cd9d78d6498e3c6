//! The CMA-ES designers through a whole run (`Session::run` with the inline evaluator): the
//! budget of generations × population evaluations is spent exactly, an interrupted run resumes
//! to the uninterrupted one bit for bit, and NEAT → CMA-ES hands NEAT's fittest controller to
//! CMA-ES as a phase field that simulates to the same fitness.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use bha_eval::{ControllerSpec, EvalContext, TaskGenome, TaskOutcome};
use bha_evo::Evaluation;
use bha_lab::input::load_morphology;
use bha_lab::run::config::RunFlags;
use bha_lab::run::designer::{AlgorithmKind, Designer};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, RunParams};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{Ending, Session};
use bha_lab::{BatchProgress, Evaluator, EvaluatorError, InlineEvaluator};
use bha_sim::Profile;

const SPEC: &str = "builtin:bender";
const GENERATIONS: u32 = 4;
const POPULATION: usize = 7;
const BUDGET: u64 = GENERATIONS as u64 * POPULATION as u64;

fn new_session(dir: &std::path::Path, algorithm: AlgorithmKind) -> Session {
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let params = RunParams {
        algorithm,
        seed: 5,
        generations: GENERATIONS,
        population: Some(POPULATION),
        profile: Profile::Paper,
        neat_config: None,
    };
    let mut config = plan_run(
        &params,
        &[SPEC.to_string()],
        std::slice::from_ref(&morphology),
    )
    .unwrap();
    if algorithm == AlgorithmKind::NeatCmaes {
        // Two NEAT generations (14 evaluations ≥ 0.4 × 28), then CMA-ES.
        config.designer.set_neat_share(0.4).unwrap();
    }
    let state = Designer::new(&config.designer, config.run.seed).unwrap();
    Session::create(
        RunDir::create(dir).unwrap(),
        config,
        vec![morphology],
        state,
    )
    .unwrap()
}

/// Evaluates inline for `generations` generations, then reports an interruption.
struct StopsAfter {
    generations: usize,
    calls: AtomicUsize,
}

impl Evaluator for StopsAfter {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        if self.calls.fetch_add(1, Ordering::SeqCst) >= self.generations {
            return Err(EvaluatorError::Interrupted);
        }
        InlineEvaluator.evaluate(context, genomes, progress)
    }
    fn workers(&self) -> usize {
        1
    }
}

fn generations_csv(dir: &std::path::Path) -> String {
    // Drop the wall-time column, the only one that differs between identical runs.
    std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn run_whole(dir: &std::path::Path, algorithm: AlgorithmKind) -> Session {
    let mut session = new_session(dir, algorithm);
    let progress = Progress::new(session.planned_generations(), 0);
    let Ending::Complete(summary) = session.run(&InlineEvaluator, &progress).unwrap() else {
        panic!("the run was not interrupted");
    };
    assert_eq!(summary.evaluations, BUDGET, "{algorithm}");
    assert_eq!(summary.population, POPULATION);
    assert_eq!(summary.generations, session.planned_generations());
    assert!(summary.best_fitness_voxels.is_some_and(f64::is_finite));
    session
}

#[test]
fn cmaes_spends_exactly_the_budget_in_generations_of_lambda() {
    let tmp = tempfile::tempdir().unwrap();
    let session = run_whole(&tmp.path().join("run"), AlgorithmKind::Cmaes);
    let lambda = match &session.checkpoint.algorithm {
        Designer::Cmaes(search) => search.strategy().lambda() as u64,
        _ => panic!("not a CMA-ES designer"),
    };
    assert!(BUDGET % lambda != 0, "the test wants a cut last generation");
    let rows: Vec<u64> = session
        .checkpoint
        .history
        .iter()
        .map(|r| r.evaluations as u64)
        .collect();
    assert_eq!(rows.len() as u64, BUDGET.div_ceil(lambda));
    assert!(rows[..rows.len() - 1].iter().all(|&e| e == lambda));
    assert_eq!(*rows.last().unwrap(), BUDGET % lambda);
}

#[test]
fn interrupted_runs_resume_to_the_uninterrupted_result() {
    // neat-cmaes is stopped once in its NEAT phase and once after turning to CMA-ES.
    for (algorithm, stops) in [
        (AlgorithmKind::Cmaes, vec![3]),
        (AlgorithmKind::NeatCmaes, vec![1, 3]),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let whole = tmp.path().join("whole");
        run_whole(&whole, algorithm);
        let parts = tmp.path().join("parts");
        let mut session = new_session(&parts, algorithm);
        let mut done = 0;
        for stop in stops {
            let stopping = StopsAfter {
                generations: stop - done,
                calls: AtomicUsize::new(0),
            };
            match session.run(&stopping, &Progress::new(0, 0)).unwrap() {
                Ending::Interrupted(d) => assert_eq!(d as usize, stop),
                Ending::Complete(_) => panic!("{algorithm}: should have been interrupted"),
            }
            done = stop;
            session = Session::open(RunDir::open(&parts).unwrap(), &RunFlags::default()).unwrap();
            session.write_derived().unwrap();
        }
        let Ending::Complete(summary) =
            session.run(&InlineEvaluator, &Progress::new(0, 0)).unwrap()
        else {
            panic!("{algorithm}: the resumed run was interrupted");
        };
        assert_eq!(summary.evaluations, BUDGET);
        assert_eq!(
            generations_csv(&parts),
            generations_csv(&whole),
            "{algorithm}"
        );
        for file in ["best_genome.json", "best_offsets.txt"] {
            assert_eq!(
                std::fs::read(parts.join(file)).unwrap(),
                std::fs::read(whole.join(file)).unwrap(),
                "{algorithm}: {file}"
            );
        }
    }
}

#[test]
fn neat_cmaes_starts_from_neats_fittest_controller() {
    let tmp = tempfile::tempdir().unwrap();
    let mut session = new_session(&tmp.path().join("run"), AlgorithmKind::NeatCmaes);
    // Two NEAT generations: the designer has turned to CMA-ES.
    let stopping = StopsAfter {
        generations: 2,
        calls: AtomicUsize::new(0),
    };
    session.run(&stopping, &Progress::new(0, 0)).unwrap();
    let neat_best = session.checkpoint.history[..2]
        .iter()
        .filter_map(|r| r.best)
        .fold(f64::NEG_INFINITY, f64::max);
    let Some((TaskGenome::Ga(field), fitness)) = session.checkpoint.algorithm.best() else {
        panic!("the best controller is not a phase field after the switch");
    };
    assert_eq!(fitness.to_bits(), neat_best.to_bits());
    // The phase field simulates to NEAT's fitness, bit for bit.
    let context = Arc::new(EvalContext::simulation(
        session.morphologies.clone(),
        session.config.simulation.clone(),
        ControllerSpec::Ga,
    ));
    let outcome = InlineEvaluator
        .evaluate(&context, vec![TaskGenome::Ga(field)], &|_| {})
        .unwrap();
    assert_eq!(outcome[0].evaluation, Evaluation::Fitness(fitness));
    // The next generation is sampled around it.
    assert!(session
        .checkpoint
        .algorithm
        .genomes()
        .iter()
        .all(|g| matches!(g, TaskGenome::Ga(_))));
}
