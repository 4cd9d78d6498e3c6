//! Issue 16: the `cmaes` and `neat-cmaes` designers as runs. Tiny runs on the built-in bender,
//! in-process with the inline evaluator: seeded and bit-deterministic, bounded by the budget of
//! `generations × population` evaluations, resumable mid-run (also across the switch from NEAT
//! to CMA-ES) to the uninterrupted result, and their settings checked with the field named.

mod evaluator_support;
mod run_support;

use std::path::Path;
use std::sync::Arc;

use bha_eval::{EvalContext, TaskGenome};
use bha_lab::input::load_morphology;
use bha_lab::run::config::RunFlags;
use bha_lab::run::designer::{
    acting_cells, AlgorithmKind, Budget, Designer, DesignerPreset, DesignerSettings,
};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, DesignerOptions, RunParams};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{Ending, Session};
use bha_lab::run::summary::Summary;
use bha_lab::{Evaluator, InlineEvaluator};
use bha_sim::Profile;
use evaluator_support::StopsAfter;

const SPEC: &str = "builtin:bender";
const GENERATIONS: u32 = 4;
const POPULATION: usize = 8;

fn params(algorithm: AlgorithmKind, neat_share: Option<f64>) -> RunParams {
    RunParams {
        algorithm,
        seed: 5,
        generations: GENERATIONS,
        population: Some(POPULATION),
        profile: Profile::Paper,
        environment: bha_sim::Environment::none(),
        options: DesignerOptions {
            neat_share,
            ..DesignerOptions::default()
        },
    }
}

/// A new session of a tiny run of `algorithm` in `dir`.
fn new_session(dir: &Path, algorithm: AlgorithmKind) -> Session {
    run_support::planned_session(dir, SPEC, &params(algorithm, None))
}

/// The generations the planned run of `algorithm` announces (progress lines, experiment ETA).
fn planned(algorithm: AlgorithmKind) -> u32 {
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let config = plan_run(
        &params(algorithm, None),
        &[SPEC.to_string()],
        std::slice::from_ref(&morphology),
    )
    .unwrap();
    config.designer.planned_generations(config.run.generations)
}

fn progress() -> Progress {
    Progress::new(GENERATIONS, 0)
}

fn complete(dir: &Path, algorithm: AlgorithmKind) -> Summary {
    match new_session(dir, algorithm)
        .run(&InlineEvaluator::default(), &progress())
        .unwrap()
    {
        Ending::Complete(summary) => *summary,
        Ending::Interrupted(_) => panic!("the inline run was interrupted"),
    }
}

/// `generations.csv` without its wall-time column, the only one that differs between
/// identical runs.
fn generations_csv(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn file(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()))
}

/// The per-generation evaluations column of `generations.csv`.
fn evaluations_column(dir: &Path) -> Vec<u64> {
    generations_csv(dir)
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn cmaes_runs_are_bit_deterministic_and_spend_exactly_their_budget() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let summary = complete(&a, AlgorithmKind::Cmaes);
    complete(&b, AlgorithmKind::Cmaes);
    assert_eq!(generations_csv(&a), generations_csv(&b));
    assert_eq!(file(&a, "best_genome.json"), file(&b, "best_genome.json"));
    assert_eq!(file(&a, "best_offsets.txt"), file(&b, "best_offsets.txt"));

    let budget = u64::from(GENERATIONS) * POPULATION as u64;
    assert_eq!(summary.algorithm, "cmaes");
    assert_eq!(summary.evaluations, budget, "{summary:?}");
    let per_generation = evaluations_column(&a);
    assert_eq!(per_generation.iter().sum::<u64>(), budget);
    assert_eq!(summary.generations as usize, per_generation.len());
    assert_eq!(summary.generations, planned(AlgorithmKind::Cmaes));
    // Hansen's λ for the bender's acting cells; only the last generation is cut to fit.
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let n = acting_cells(&morphology).len();
    let lambda = bha_evo::cmaes::default_population(n) as u64;
    let (last, full) = per_generation.split_last().unwrap();
    assert!(
        full.iter().all(|&e| e == lambda),
        "{per_generation:?}, λ {lambda}"
    );
    assert!(*last <= lambda, "{per_generation:?}");
    assert!(summary.best_fitness_voxels.is_some_and(f64::is_finite));
    // The genome sent and kept is a whole phase field (the GA's wire form).
    let best = String::from_utf8(file(&a, "best_genome.json")).unwrap();
    assert!(best.contains("\"Ga\""), "{best}");
}

#[test]
fn cmaes_keeps_the_passive_cells_at_zero_and_searches_the_acting_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    complete(&dir, AlgorithmKind::Cmaes);
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let acting = acting_cells(&morphology);
    let offsets: Vec<f64> = String::from_utf8(file(&dir, "best_offsets.txt"))
        .unwrap()
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(offsets.len(), morphology.cell_count());
    for (i, v) in offsets.iter().enumerate() {
        if acting.binary_search(&i).is_err() {
            assert_eq!(*v, 0.0, "cell {i} does not act");
        } else {
            assert!(v.abs() <= std::f64::consts::TAU, "cell {i}: {v}");
        }
    }
    assert!(
        acting.iter().any(|&i| offsets[i] != 0.0),
        "the acting cells were searched"
    );
}

#[test]
fn neat_cmaes_runs_are_bit_deterministic_and_switch_after_neats_share() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let summary = complete(&a, AlgorithmKind::NeatCmaes);
    complete(&b, AlgorithmKind::NeatCmaes);
    assert_eq!(generations_csv(&a), generations_csv(&b));
    assert_eq!(file(&a, "best_genome.json"), file(&b, "best_genome.json"));

    let budget = u64::from(GENERATIONS) * POPULATION as u64;
    assert_eq!(summary.algorithm, "neat-cmaes");
    assert_eq!(summary.evaluations, budget, "{summary:?}");
    // The default share 0.1 of 4 generations: 1 NEAT generation (at least one) of the
    // population, then CMA-ES generations of λ for the rest.
    let per_generation = evaluations_column(&a);
    assert_eq!(per_generation[0], POPULATION as u64, "{per_generation:?}");
    assert_eq!(per_generation.iter().sum::<u64>(), budget);
    assert_eq!(summary.generations, planned(AlgorithmKind::NeatCmaes));
    // The best so far never drops at the switch: CMA-ES starts with NEAT's best as its own.
    let best_so_far: Vec<f64> = generations_csv(&a)
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect();
    assert!(
        best_so_far.windows(2).all(|w| w[1] >= w[0]),
        "{best_so_far:?}"
    );
    // One generation index for the whole run: CMA-ES's continue NEAT's.
    let indices: Vec<u32> = generations_csv(&a)
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(indices, (0..indices.len() as u32).collect::<Vec<_>>());
    assert!(summary
        .best_generation
        .is_some_and(|g| g < summary.generations));
    // The fittest controller is a phase field whichever phase found it.
    let best = String::from_utf8(file(&a, "best_genome.json")).unwrap();
    assert!(best.contains("\"Ga\""), "{best}");
}

#[test]
fn neat_cmaes_starts_cmaes_from_neats_fittest_phase_field() {
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let mut p = params(AlgorithmKind::NeatCmaes, Some(0.5));
    p.generations = 2;
    let config = plan_run(&p, &[SPEC.into()], std::slice::from_ref(&morphology)).unwrap();
    let mut designer = Designer::new(&config.designer, config.run.seed).unwrap();
    let context = Arc::new(EvalContext::simulation(
        vec![morphology.clone()],
        config.simulation.clone(),
        designer.controller_spec(),
    ));
    let outcomes = InlineEvaluator::default()
        .evaluate(&context, designer.genomes(), &|_| {})
        .unwrap();
    let evaluations: Vec<_> = outcomes.into_iter().map(|o| o.evaluation).collect();
    assert!(designer.best().is_none(), "nothing told yet");
    designer
        .tell(&evaluations, std::slice::from_ref(&morphology), 5)
        .unwrap();
    // Now in the CMA-ES phase: its best is NEAT's best, decoded, with NEAT's fitness.
    let fittest = evaluations
        .iter()
        .filter_map(|e| match e {
            bha_evo::Evaluation::Fitness(f) => Some(*f),
            bha_evo::Evaluation::Failed { .. } => None,
        })
        .fold(f64::NEG_INFINITY, f64::max);
    let (genome, fitness) = designer.best().unwrap();
    assert_eq!(fitness.to_bits(), fittest.to_bits());
    let TaskGenome::Ga(field) = &genome else {
        panic!(
            "the best after the switch is a phase field, not {}",
            genome.kind()
        );
    };
    // Re-simulating that field gives NEAT's fitness bit for bit.
    let ga_context = Arc::new(EvalContext::simulation(
        vec![morphology.clone()],
        config.simulation.clone(),
        designer.controller_spec(),
    ));
    let again = InlineEvaluator::default()
        .evaluate(&ga_context, vec![genome.clone()], &|_| {})
        .unwrap();
    assert_eq!(
        again[0].evaluation,
        bha_evo::Evaluation::Fitness(fittest),
        "the decoded field is the controller NEAT's fitness was measured on"
    );
    // The CMA-ES mean is that field on the acting cells.
    let Designer::NeatCmaes(state) = &designer else {
        panic!("a neat-cmaes designer");
    };
    let search = state
        .state()
        .search()
        .expect("switched after NEAT's one generation");
    let acting = acting_cells(&morphology);
    let expected: Vec<u64> = acting.iter().map(|&c| field[c].to_bits()).collect();
    let mean: Vec<u64> = search
        .strategy()
        .mean()
        .iter()
        .map(|m| m.to_bits())
        .collect();
    assert_eq!(mean, expected);
    // σ₀ is the preset's small step, in periods (the paper profile's unit).
    assert_eq!(search.strategy().sigma(), 0.01);
    assert!(designer
        .genomes()
        .iter()
        .all(|g| matches!(g, TaskGenome::Ga(_))));
}

/// Interrupts a run of `algorithm` after `calls` generations, resumes it, and compares it with
/// an uninterrupted run.
fn resume_matches(algorithm: AlgorithmKind, calls: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    complete(&whole, algorithm);

    let parts = tmp.path().join("parts");
    let stopping = StopsAfter::interrupting(calls);
    match new_session(&parts, algorithm)
        .run(&stopping, &progress())
        .unwrap()
    {
        Ending::Interrupted(done) => assert_eq!(done as usize, calls),
        Ending::Complete(_) => panic!("{algorithm}: the run should have been interrupted"),
    }
    assert!(!parts.join("summary.json").exists());
    let mut resumed = Session::open(RunDir::open(&parts).unwrap(), &RunFlags::default()).unwrap();
    assert!(!resumed.is_complete(), "{algorithm} after {calls}");
    resumed.write_derived().unwrap();
    let Ending::Complete(summary) = resumed
        .run(&InlineEvaluator::default(), &progress())
        .unwrap()
    else {
        panic!("the resumed run was interrupted");
    };
    assert_eq!(
        generations_csv(&parts),
        generations_csv(&whole),
        "{algorithm} interrupted after {calls} generations"
    );
    assert_eq!(
        file(&parts, "best_genome.json"),
        file(&whole, "best_genome.json")
    );
    assert_eq!(
        file(&parts, "best_offsets.txt"),
        file(&whole, "best_offsets.txt")
    );
    assert!(summary.evaluations <= u64::from(GENERATIONS) * POPULATION as u64);
    // A resume of the finished run finds it complete.
    let again = Session::open(RunDir::open(&parts).unwrap(), &RunFlags::default()).unwrap();
    assert!(again.is_complete());
}

#[test]
fn an_interrupted_cmaes_run_resumes_to_the_uninterrupted_result() {
    resume_matches(AlgorithmKind::Cmaes, 1);
}

#[test]
fn an_interrupted_neat_cmaes_run_resumes_in_either_phase() {
    // After the NEAT generation (the checkpoint holds the freshly started CMA-ES), and in the
    // middle of the CMA-ES phase.
    resume_matches(AlgorithmKind::NeatCmaes, 1);
    resume_matches(AlgorithmKind::NeatCmaes, 2);
}

#[test]
fn an_edited_cmaes_state_is_refused_on_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let stopping = StopsAfter::interrupting(1);
    new_session(&dir, AlgorithmKind::Cmaes)
        .run(&stopping, &progress())
        .unwrap();
    let path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["algorithm"]["cmaes"]["settings"]["sigma0_periods"] = serde_json::json!(0.5);
    std::fs::write(&path, value.to_string()).unwrap();
    let err = Session::open(RunDir::open(&dir).unwrap(), &RunFlags::default())
        .err()
        .expect("refused");
    let message = format!("{err:#}");
    assert!(
        message.contains("checkpoint.json") && message.contains("CMA-ES settings differ"),
        "{message}"
    );
}

#[test]
fn bad_settings_are_refused_naming_the_field() {
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let plan = |p: &RunParams| {
        plan_run(p, &[SPEC.into()], std::slice::from_ref(&morphology))
            .map(|_| ())
            .map_err(anyhow::Error::from)
            .unwrap_err()
    };
    for share in [0.0, 1.0, -0.5, f64::NAN] {
        let err = format!("{:#}", plan(&params(AlgorithmKind::NeatCmaes, Some(share))));
        assert!(err.contains("neat_share"), "{share}: {err}");
    }
    let err = format!("{:#}", plan(&params(AlgorithmKind::Cmaes, Some(0.5))));
    assert!(
        err.contains("neat_share is not a setting of the cmaes designer"),
        "{err}"
    );
    let mut one = params(AlgorithmKind::NeatCmaes, None);
    one.generations = 1;
    let err = format!("{:#}", plan(&one));
    assert!(err.contains("generations"), "{err}");

    // Values of config.toml's [designer] table.
    let sim = bha_sim::SimSettings::for_profile(Profile::Paper);
    let budget = Budget {
        generations: GENERATIONS,
        simulation: &sim,
        morphologies: std::slice::from_ref(&morphology),
    };
    let mut preset = DesignerPreset::paper(AlgorithmKind::Cmaes);
    if let DesignerPreset::Cmaes(p) = &mut preset {
        p.cmaes.sigma0_periods = -1.0;
    }
    let err = preset.plan(&budget).unwrap_err().to_string();
    assert!(err.contains("cmaes.sigma0_periods"), "{err}");
    let mut preset = DesignerPreset::paper(AlgorithmKind::NeatCmaes);
    if let DesignerPreset::NeatCmaes(p) = &mut preset {
        p.cmaes.strategy.population_size = Some(1);
    }
    let err = preset.plan(&budget).unwrap_err().to_string();
    assert!(err.contains("cmaes.strategy.population_size"), "{err}");
}

#[test]
fn the_physical_profile_searches_in_radians() {
    let morphology = load_morphology(SPEC).unwrap().morphology;
    let mut p = params(AlgorithmKind::Cmaes, None);
    p.profile = Profile::Physical;
    let config = plan_run(&p, &[SPEC.into()], std::slice::from_ref(&morphology)).unwrap();
    let DesignerSettings::Cmaes(settings) = &config.designer else {
        panic!("cmaes settings");
    };
    let cmaes = &settings.cmaes;
    assert_eq!(cmaes.period, std::f64::consts::TAU);
    assert_eq!(
        cmaes.evaluations,
        u64::from(GENERATIONS) * POPULATION as u64
    );
    let designer = Designer::new(&config.designer, 1).unwrap();
    let Designer::Cmaes(search) = &designer else {
        panic!("a cmaes designer");
    };
    assert_eq!(
        search.state().strategy().sigma(),
        0.25 * std::f64::consts::TAU
    );
}

#[test]
fn both_designers_run_in_an_experiment_with_curves_on_the_budgets_axis() {
    use bha_lab::experiment::progress::MatrixProgress;
    use bha_lab::experiment::report::{write_report, RunFacts};
    use bha_lab::experiment::results::collect;
    use bha_lab::experiment::runner::{run_trials, MatrixEnding, RunOptions};
    use bha_lab::experiment::{Experiment, Spec};

    let tmp = tempfile::tempdir().unwrap();
    let spec_path = tmp.path().join("designers.toml");
    std::fs::write(
        &spec_path,
        "name = \"designers\"\nalgorithms = [\"neat\", \"cmaes\", \"neat-cmaes\"]\ntrials = 2\n\
         generations = 3\npopulation = 6\nprofile = \"paper\"\nbase_seed = 2\n\
         robustness = [\"builtin:bender\"]\n\n[[scenarios]]\nname = \"bender\"\n\
         morphologies = [\"builtin:bender\"]\n",
    )
    .unwrap();
    let spec = Spec::load(&spec_path).unwrap();
    let dir = tmp.path().join("out");
    let experiment = Experiment::prepare(spec, &dir, false, &[]).unwrap();
    let progress = Arc::new(MatrixProgress::new(experiment.selected.len(), 3));
    let ending = run_trials(
        &experiment,
        &InlineEvaluator::default(),
        &progress,
        RunOptions::default(),
    );
    assert_eq!(ending.unwrap(), MatrixEnding::Complete);
    let results = collect(&experiment, &InlineEvaluator::default()).unwrap();
    write_report(&experiment, &results, &RunFacts::default()).unwrap();

    let table2 = std::fs::read_to_string(dir.join("report/table2.csv")).unwrap();
    for algorithm in ["cmaes", "neat-cmaes"] {
        assert!(
            table2
                .lines()
                .any(|l| l.starts_with(&format!("bender,{algorithm},2,"))),
            "{algorithm}: no row of 2 trials in table2.csv:\n{table2}"
        );
        for trial in ["trial-00", "trial-01"] {
            let t = dir
                .join("trials")
                .join(algorithm)
                .join("bender")
                .join(trial);
            let summary: Summary = serde_json::from_slice(&file(&t, "summary.json")).unwrap();
            assert!(summary.evaluations <= 18, "{summary:?}");
        }
    }
    // Every designer's curve has one point per generation of the budget (3 here).
    let curves = std::fs::read_to_string(dir.join("report/curves.csv")).unwrap();
    for algorithm in ["neat", "cmaes", "neat-cmaes"] {
        let points = curves
            .lines()
            .filter(|l| l.split(',').next() == Some(algorithm))
            .count();
        assert_eq!(points, 3, "{algorithm}:\n{curves}");
    }
}
