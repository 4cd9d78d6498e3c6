//! The trials of a study can be checked from `report/trials.jsonl` alone (issue 25): every
//! line's genome, decoded and simulated with its trial's settings, gets the line's best fitness
//! bit for bit.
//!
//! * The quick experiment (`experiments/quick.toml`, built-in morphologies): run in process,
//!   every line of its `trials.jsonl` re-simulated.
//! * The published paper study (`docs/results/paper/trials.jsonl.gz`, made by
//!   `experiments/paper.toml`): a sample of trials from every cell re-simulated, so that a
//!   change that alters the published numbers fails here unless the results are made again.
//!   It needs the paper's data (skipped without it, see the README).

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use bha_lab::experiment::progress::MatrixProgress;
use bha_lab::experiment::report::trials::{parse_trials_jsonl, resimulate, TrialLine};
use bha_lab::experiment::report::{write_report, RunFacts};
use bha_lab::experiment::results::collect;
use bha_lab::experiment::runner::{run_trials, MatrixEnding, RunOptions};
use bha_lab::experiment::{Experiment, Spec};
use bha_lab::InlineEvaluator;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// The lines of a published, gzip-packed `trials.jsonl`.
fn published_lines(path: &Path) -> Vec<TrialLine> {
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    parse_trials_jsonl(&text).unwrap()
}

/// Re-simulates `lines` under the plan of `spec` and checks each fitness bit for bit.
fn check(spec: Spec, lines: &[TrialLine]) {
    let tmp = tempfile::tempdir().unwrap();
    let experiment = Experiment::prepare(spec, &tmp.path().join("plan"), false, &[]).unwrap();
    let evaluator = InlineEvaluator::new(4);
    for line in lines {
        let now = resimulate(&experiment, line, &evaluator).unwrap();
        assert_eq!(
            now.to_bits(),
            line.best_fitness_voxels.to_bits(),
            "{}/{}/trial {}: {now:e} now, {:e} published",
            line.algorithm,
            line.scenario,
            line.trial,
            line.best_fitness_voxels
        );
    }
}

#[test]
fn every_trial_of_the_quick_experiment_resimulates_to_its_best_fitness() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = Spec::load(&repo("experiments/quick.toml")).unwrap();
    let experiment = Experiment::prepare(spec, &tmp.path().join("quick"), false, &[]).unwrap();
    let evaluator = InlineEvaluator::new(2);
    let progress = Arc::new(MatrixProgress::new(
        experiment.selected.len(),
        experiment.spec.generations,
    ));
    let ending = run_trials(&experiment, &evaluator, &progress, RunOptions::default()).unwrap();
    assert_eq!(ending, MatrixEnding::Complete);
    let results = collect(&experiment, &evaluator).unwrap();
    write_report(&experiment, &results, &RunFacts::default()).unwrap();
    let text = std::fs::read_to_string(experiment.report_dir().join("trials.jsonl")).unwrap();
    let lines = parse_trials_jsonl(&text).unwrap();
    assert_eq!(lines.len(), experiment.trials.len());
    for (line, plan) in lines.iter().zip(&experiment.trials) {
        assert_eq!((line.trial, line.seed), (plan.id.trial, plan.seed));
    }
    check(Spec::load(&repo("experiments/quick.toml")).unwrap(), &lines);
}

#[test]
fn a_sample_of_every_cell_of_the_published_study_resimulates_to_its_best_fitness() {
    let published = repo("docs/results/paper/trials.jsonl.gz");
    if !published.is_file() {
        eprintln!(
            "SKIPPED: {} is not there (the paper study is not published at this commit)",
            published.display()
        );
        return;
    }
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    let lines = published_lines(&published);
    let spec = Spec::load(&repo("experiments/paper.toml")).unwrap();
    let cells = spec.algorithms.len() * spec.scenarios.len();
    // Every published cell holds all its trials; a cell missing from the file is one the
    // published summary lists as not complete yet.
    let mut per_cell: std::collections::BTreeMap<(String, String), u32> = Default::default();
    for l in &lines {
        *per_cell
            .entry((l.algorithm.to_string(), l.scenario.to_string()))
            .or_default() += 1;
    }
    for (cell, n) in &per_cell {
        assert_eq!(*n, spec.trials, "{cell:?}: every trial of a published cell");
    }
    let summary = repo("docs/results/paper/summary.json");
    let incomplete = match std::fs::read_to_string(&summary) {
        Ok(text) => {
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            v["incomplete_cells"].as_array().map_or(0, Vec::len)
        }
        Err(_) => 0,
    };
    assert_eq!(
        per_cell.len() + incomplete,
        cells,
        "every cell is published or listed as not complete in {}",
        summary.display()
    );
    // Three trials of every cell: the first, the middle and the last.
    let last = spec.trials - 1;
    let sample: Vec<TrialLine> = lines
        .into_iter()
        .filter(|l| [0, last / 2, last].contains(&l.trial))
        .collect();
    assert_eq!(sample.len(), 3 * per_cell.len());
    check(spec, &sample);
}

/// A sample of every cell of the studies beyond the paper resimulates to its published best
/// fitness: the authors'-GA studies (issue 39, `docs/results/sga-authors*/`) and the periodic
/// activations and HyperNEAT's substrate (issue 36, `docs/results/neat-periodic/`,
/// `docs/results/hyperneat-substrate/`), each made by `experiments/<study>.toml`.
#[test]
fn a_sample_of_every_cell_of_the_further_studies_resimulates_to_its_best_fitness() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    for study in [
        "sga-authors",
        "sga-authors-15",
        "neat-periodic",
        "hyperneat-substrate",
    ] {
        let published = repo(&format!("docs/results/{study}/trials.jsonl.gz"));
        let lines = published_lines(&published);
        let spec = Spec::load(&repo(&format!("experiments/{study}.toml"))).unwrap();
        let cells = spec.algorithms.len() * spec.scenarios.len();
        assert_eq!(
            lines.len(),
            spec.trials as usize * cells,
            "{study}: every trial of every cell is published"
        );
        let last = spec.trials - 1;
        let sample: Vec<TrialLine> = lines
            .into_iter()
            .filter(|l| [0, last].contains(&l.trial))
            .collect();
        assert_eq!(sample.len(), 2 * cells, "{study}");
        check(spec, &sample);
    }
}
