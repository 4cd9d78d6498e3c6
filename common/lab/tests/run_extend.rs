//! Extending a run (`evolve --resume DIR --generations N`, issue 28): a run of 2 generations,
//! finished, then extended to 4, is bit-identical to a run started with 4 (NEAT, HyperNEAT, GA);
//! CMA-ES and NEAT → CMA-ES refuse with a reason; a run is never shortened; the config and the
//! summary record the extension, and the extended run opens again.

mod run_support;

use bha_lab::run::config::RunFlags;
use bha_lab::run::designer::AlgorithmKind;
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{DesignerOptions, RunParams};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{Ending, Session};
use bha_lab::InlineEvaluator;
use bha_sim::Profile;

const SPEC: &str = "builtin:bender";

fn new_session(dir: &std::path::Path, algorithm: AlgorithmKind, generations: u32) -> Session {
    let params = RunParams {
        algorithm,
        seed: 5,
        generations,
        population: Some(6),
        profile: Profile::Paper,
        environment: bha_sim::Environment::none(),
        options: DesignerOptions::default(),
    };
    run_support::planned_session(dir, SPEC, &params)
}

fn run(session: &mut Session) {
    let progress = Progress::new(session.planned_generations(), 0);
    match session.run(&InlineEvaluator::default(), &progress).unwrap() {
        Ending::Complete(_) => {}
        Ending::Interrupted(_) => panic!("interrupted"),
    }
}

fn open(dir: &std::path::Path) -> Session {
    Session::open(RunDir::open(dir).unwrap(), &RunFlags::default()).unwrap()
}

/// `generations.csv` without its wall-time column, and `best_genome.json`.
fn results(dir: &std::path::Path) -> (String, String) {
    let csv = std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect::<Vec<_>>()
        .join("\n");
    (
        csv,
        std::fs::read_to_string(dir.join("best_genome.json")).unwrap(),
    )
}

#[test]
fn an_extended_run_is_bit_identical_to_a_longer_one() {
    for algorithm in [
        AlgorithmKind::Neat,
        AlgorithmKind::HyperNeat,
        AlgorithmKind::Ga,
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let (short, long) = (tmp.path().join("short"), tmp.path().join("long"));
        run(&mut new_session(&short, algorithm, 2));
        run(&mut new_session(&long, algorithm, 4));

        let mut session = open(&short);
        assert!(session.is_complete());
        assert!(session.check_extension(4).unwrap());
        session.extend(4).unwrap();
        assert!(!session.is_complete());
        run(&mut session);
        assert_eq!(results(&short), results(&long), "{algorithm}");

        // The config and the summary record it; the extended run opens again (complete).
        let config = std::fs::read_to_string(short.join("config.toml")).unwrap();
        assert!(config.contains("generations = 4"), "{config}");
        assert!(config.contains("extended_from = [2]"), "{config}");
        let summary = std::fs::read_to_string(short.join("summary.json")).unwrap();
        assert!(summary.contains("\"extended_from\""), "{summary}");
        let reopened = open(&short);
        assert!(reopened.is_complete());
        assert!(!reopened.check_extension(4).unwrap(), "nothing to do at 4");
        let e = reopened.check_extension(3).unwrap_err().to_string();
        assert!(e.contains("not shortened"), "{e}");
    }
}

#[test]
fn budgeted_designers_refuse_an_extension_with_the_reason() {
    for algorithm in [AlgorithmKind::Cmaes, AlgorithmKind::NeatCmaes] {
        let tmp = tempfile::tempdir().unwrap();
        let session = new_session(tmp.path(), algorithm, 2);
        let e = session.check_extension(4).unwrap_err().to_string();
        assert!(
            e.contains("cannot be extended") && e.contains("budget"),
            "{e}"
        );
    }
}
