//! A run is a library call: `Session::run` over any `Evaluator`, tested here in-process with
//! fakes — an inline evaluator, one whose every evaluation fails, one that breaks down, one
//! that is interrupted mid-run (and then resumed) — with no server and no process.

mod evaluator_support;

use bha_lab::input::load_morphology;
use bha_lab::run::config::{MorphologyRef, RunConfig, RunFlags, RunSection, CONFIG_FORMAT};
use bha_lab::run::designer::{AlgorithmKind, Budget, Designer, DesignerPreset};
use bha_lab::run::dir::RunDir;
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{morphology_sha256, Ending, Session};
use bha_lab::InlineEvaluator;
use bha_sim::{Profile, SimSettings};
use evaluator_support::{Failing, StopsAfter};

const GENERATIONS: u32 = 3;
const POPULATION: usize = 6;

/// A new session of a small NEAT run on the built-in morphology, in `dir`.
fn new_session(dir: &std::path::Path) -> Session {
    let spec = "builtin:bender";
    let morphology = load_morphology(spec).unwrap().morphology;
    let mut preset = DesignerPreset::paper(AlgorithmKind::Neat);
    preset.set_population(POPULATION);
    let designer = preset
        .plan(&Budget {
            generations: GENERATIONS,
            simulation: &SimSettings::for_profile(Profile::Paper),
            morphologies: std::slice::from_ref(&morphology),
        })
        .unwrap();
    let config = RunConfig {
        run: RunSection {
            format: CONFIG_FORMAT,
            bha_version: "test".into(),
            algorithm: AlgorithmKind::Neat,
            seed: 11,
            generations: GENERATIONS,
            population: POPULATION,
            profile: Profile::Paper,
            extended_from: Vec::new(),
        },
        morphologies: vec![MorphologyRef {
            spec: spec.into(),
            name: morphology.name.clone(),
            sha256: morphology_sha256(&morphology).unwrap(),
        }],
        simulation: SimSettings::for_profile(Profile::Paper),
        designer,
        provenance: None,
    };
    let state = Designer::new(&config.designer, config.run.seed).unwrap();
    Session::create(
        RunDir::create(dir).unwrap(),
        config,
        vec![morphology],
        state,
    )
    .unwrap()
}

fn progress() -> Progress {
    Progress::new(GENERATIONS, 0)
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

#[test]
fn an_inline_run_completes_and_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut session = new_session(&dir);
    let Ending::Complete(summary) = session
        .run(&InlineEvaluator::default(), &progress())
        .unwrap()
    else {
        panic!("the run was not interrupted");
    };
    assert_eq!(summary.generations, GENERATIONS);
    assert_eq!(
        summary.evaluations,
        (GENERATIONS as u64) * POPULATION as u64
    );
    assert_eq!(summary.failed, 0);
    assert!(summary.best_fitness_voxels.is_some_and(f64::is_finite));
    for file in [
        "config.toml",
        "checkpoint.json",
        "best_genome.json",
        "best_offsets.txt",
    ] {
        assert!(dir.join(file).is_file(), "{file} is missing");
    }
    assert_eq!(
        generations_csv(&dir).lines().count(),
        1 + GENERATIONS as usize
    );
}

#[test]
fn failed_evaluations_are_counted_never_turned_into_fitness() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut session = new_session(&dir);
    let Ending::Complete(summary) = session.run(&Failing, &progress()).unwrap() else {
        panic!("the run was not interrupted");
    };
    assert_eq!(summary.failed, summary.evaluations);
    assert_eq!(summary.best_fitness_voxels, None);
    assert!(!dir.join("best_genome.json").exists());
    // Nothing to draw: no pictures, and no error.
    assert!(!dir.join("best.png").exists() && !dir.join("fitness.png").exists());
}

#[test]
fn a_broken_evaluator_stops_the_run_with_its_checkpoint_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut session = new_session(&dir);
    let broken = StopsAfter::breaking(1);
    let err = anyhow::Error::from(session.run(&broken, &progress()).err().expect("an error"));
    assert!(
        format!("{err:#}").contains("every worker is gone"),
        "{err:#}"
    );
    let reopened = Session::open(RunDir::open(&dir).unwrap(), &RunFlags::default()).unwrap();
    assert_eq!(reopened.checkpoint.generations_done, 1);
}

#[test]
fn an_interrupted_run_resumes_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    new_session(&whole)
        .run(&InlineEvaluator::default(), &progress())
        .unwrap();

    let parts = tmp.path().join("parts");
    let stopping = StopsAfter::interrupting(2);
    match new_session(&parts).run(&stopping, &progress()).unwrap() {
        Ending::Interrupted(done) => assert_eq!(done, 2),
        Ending::Complete(_) => panic!("the run should have been interrupted"),
    }
    assert!(!parts.join("summary.json").exists());
    assert!(!parts.join("best.png").exists(), "pictures come at the end");
    let mut resumed = Session::open(RunDir::open(&parts).unwrap(), &RunFlags::default()).unwrap();
    resumed.write_derived().unwrap();
    resumed
        .run(&InlineEvaluator::default(), &progress())
        .unwrap();
    assert_eq!(generations_csv(&parts), generations_csv(&whole));
    for picture in ["best.png", "fitness.png"] {
        assert!(
            parts.join(picture).is_file(),
            "the resumed run drew {picture}"
        );
    }
    assert_eq!(
        std::fs::read(parts.join("best_genome.json")).unwrap(),
        std::fs::read(whole.join("best_genome.json")).unwrap()
    );
}

#[test]
fn a_run_is_bit_identical_with_the_batch_engine_on_and_off() {
    let tmp = tempfile::tempdir().unwrap();
    let mut results = Vec::new();
    for (name, evaluator) in [
        ("one-at-a-time", InlineEvaluator::one_at_a_time()),
        ("batched", InlineEvaluator::default()),
        ("batches-of-3", InlineEvaluator::new(3)),
    ] {
        let dir = tmp.path().join(name);
        new_session(&dir).run(&evaluator, &progress()).unwrap();
        let best = std::fs::read_to_string(dir.join("best_genome.json")).unwrap();
        results.push((name, generations_csv(&dir), best));
    }
    let (_, csv, best) = &results[0];
    for (name, other_csv, other_best) in &results[1..] {
        assert_eq!(other_csv, csv, "generations.csv, {name}");
        assert_eq!(other_best, best, "best_genome.json, {name}");
    }
}
