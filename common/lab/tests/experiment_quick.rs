//! The quick experiment (`experiments/quick.toml`) end to end, in process with the inline
//! evaluator: the report's files and their contents, robustness rows that re-simulate to the
//! stored values, and an experiment stopped (after some trials, and in the middle of trials)
//! and continued whose tables are byte-identical to an uninterrupted run's, with a different
//! number of trials in flight; a study grown (trials, an algorithm, a scenario added) that runs
//! only its new trials and whose tables are byte-identical to the larger study's from scratch.

mod evaluator_support;
mod spec_support;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use bha_eval::TaskGenome;
use bha_lab::experiment::progress::MatrixProgress;
use bha_lab::experiment::report::{write_report, RunFacts};
use bha_lab::experiment::results::collect;
use bha_lab::experiment::runner::{run_trials, MatrixEnding, RunOptions};
use bha_lab::experiment::{Experiment, Selector, Spec};
use bha_lab::run::config::RunConfig;
use bha_lab::{Evaluator, InlineEvaluator};
use evaluator_support::{Counting, StopsAfter};

const TABLES: [&str; 6] = [
    "table2.csv",
    "table3.csv",
    "curves.csv",
    "robustness.csv",
    "stats.json",
    "table2.md",
];

fn quick_spec() -> Spec {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/quick.toml");
    Spec::load(&path).expect("experiments/quick.toml is valid")
}

/// Runs the selected trials and, when they all complete, writes the report.
fn run(
    dir: &Path,
    only: &[&str],
    evaluator: &dyn Evaluator,
    in_flight: usize,
) -> (Experiment, MatrixEnding) {
    run_spec(quick_spec(), dir, only, evaluator, in_flight)
}

/// [`run`] with another spec; `evaluator` runs the trials, the report's robustness is
/// simulated inline.
fn run_spec(
    spec: Spec,
    dir: &Path,
    only: &[&str],
    evaluator: &dyn Evaluator,
    in_flight: usize,
) -> (Experiment, MatrixEnding) {
    let only: Vec<Selector> = only
        .iter()
        .map(|o| Selector::parse(o, &spec).unwrap())
        .collect();
    let experiment = Experiment::prepare(spec, dir, false, &only).unwrap();
    let progress = Arc::new(MatrixProgress::new(
        experiment.selected.len(),
        experiment.spec.generations,
    ));
    let options = RunOptions {
        max_in_flight: Some(in_flight),
    };
    let ending = run_trials(&experiment, evaluator, &progress, options).unwrap();
    if ending == MatrixEnding::Complete {
        let results = collect(&experiment, &InlineEvaluator::default()).unwrap();
        write_report(&experiment, &results, &RunFacts::default()).unwrap();
    }
    (experiment, ending)
}

/// The quick spec with its text changed by `edit` (paths stay relative to experiments/).
fn edited_spec(edit: impl Fn(String) -> String) -> Spec {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/quick.toml");
    Spec::parse(&edit(quick_spec().text), &path).unwrap()
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join("report").join(name))
        .unwrap_or_else(|e| panic!("{}/report/{name}: {e}", dir.display()))
}

/// The data rows of a CSV as maps from column to field.
fn rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, column: &str) -> f64 {
    row[column]
        .parse()
        .unwrap_or_else(|_| panic!("{column}: {:?}", row[column]))
}

/// Tip displacement of `dir`'s fittest controller on `morphology_spec`, recomputed from the
/// trial's own files: `best_genome.json` decoded with the run's controller spec, simulated
/// with the run's settings by `bha_sim::simulate` (not the evaluator the report used).
fn resimulate(trial_dir: &Path, morphology_spec: &str) -> f64 {
    let config_path = trial_dir.join("config.toml");
    let config = RunConfig::from_toml(
        &std::fs::read_to_string(&config_path).unwrap(),
        &config_path,
    )
    .unwrap();
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(trial_dir.join("best_genome.json")).unwrap())
            .unwrap();
    let genome: TaskGenome = serde_json::from_value(best["genome"].clone()).unwrap();
    let morphology = bha_lab::input::load_morphology(morphology_spec)
        .unwrap()
        .morphology;
    let offsets =
        bha_eval::decode::phase_offsets(&config.designer.controller_spec(), &genome, &morphology)
            .unwrap();
    let out = bha_sim::simulate(&morphology, &offsets, &config.simulation).unwrap();
    assert!(!out.diverged);
    out.tip_dz_m / morphology.voxel_size_m
}

#[test]
fn quick_experiment_writes_the_tables_and_resumes_to_the_same_bytes() {
    let temp = tempfile::tempdir().unwrap();
    let whole: PathBuf = temp.path().join("whole");
    let (experiment, ending) = run(&whole, &[], &InlineEvaluator::default(), 4);
    assert_eq!(ending, MatrixEnding::Complete);
    let spec = &experiment.spec;

    // Table 2: one row per scenario × algorithm, n = trials, CIs that contain their means.
    let table2 = rows(&read(&whole, "table2.csv"));
    assert_eq!(table2.len(), spec.scenarios.len() * spec.algorithms.len());
    for s in &spec.scenarios {
        for a in &spec.algorithms {
            let row = table2
                .iter()
                .find(|r| r["scenario"] == s.name && r["algorithm"] == a.kind.to_string())
                .unwrap_or_else(|| panic!("no table 2 row for {}/{}", a.kind, s.name));
            assert_eq!(num(row, "n"), f64::from(spec.trials));
            let (lo, mean, hi) = (num(row, "ci_low"), num(row, "mean"), num(row, "ci_high"));
            assert!(lo <= mean && mean <= hi, "{row:?}");
            assert!(num(row, "min") <= num(row, "median") && num(row, "median") <= num(row, "max"));
        }
    }

    // Table 3: NEAT and HyperNEAT only, n = trials.
    let table3 = rows(&read(&whole, "table3.csv"));
    assert_eq!(table3.len(), 2 * spec.scenarios.len());
    assert!(table3.iter().all(|r| r["algorithm"] != "ga"));
    assert!(table3.iter().all(|r| num(r, "n") == f64::from(spec.trials)));
    assert!(table3
        .iter()
        .all(|r| (0.0..=f64::from(spec.trials)).contains(&num(r, "uniform_fields"))));

    // Curves: one row per cell × generation.
    let curves = rows(&read(&whole, "curves.csv"));
    assert_eq!(
        curves.len(),
        spec.scenarios.len() * spec.algorithms.len() * spec.generations as usize
    );

    // Robustness: one row per trial × morphology, each re-simulating to its stored value; the
    // aptitude is the mean of the trial's rows.
    let robustness = rows(&read(&whole, "robustness.csv"));
    let cells = spec.scenarios.len() * spec.algorithms.len();
    assert_eq!(
        robustness.len(),
        cells * spec.trials as usize * spec.robustness.len()
    );
    for row in &robustness {
        let trial_dir = whole
            .join("trials")
            .join(&row["algorithm"])
            .join(&row["scenario"])
            .join(format!("trial-{:02}", num(row, "trial") as u32));
        let morphology = spec
            .robustness
            .iter()
            .find(|m| m.label() == row["morphology"])
            .unwrap();
        let again = resimulate(&trial_dir, &morphology.resolved);
        assert_eq!(
            again.to_bits(),
            num(row, "tip_dz_voxels").to_bits(),
            "{row:?}"
        );
        let same_trial: Vec<f64> = robustness
            .iter()
            .filter(|r| {
                r["algorithm"] == row["algorithm"]
                    && r["scenario"] == row["scenario"]
                    && r["trial"] == row["trial"]
            })
            .map(|r| num(r, "tip_dz_voxels"))
            .collect();
        let mean = same_trial.iter().sum::<f64>() / same_trial.len() as f64;
        assert_eq!(mean.to_bits(), num(row, "aptitude").to_bits());
    }

    // stats.json: every scenario with one group per algorithm, and the ranking.
    let stats_text = read(&whole, "stats.json");
    let stats: serde_json::Value = serde_json::from_str(&stats_text).unwrap();
    for s in &spec.scenarios {
        let groups = stats[&s.name]["groups"].as_object().unwrap();
        assert_eq!(
            groups.keys().cloned().collect::<Vec<_>>(),
            ["HyperNEAT", "NEAT", "SGA"]
        );
        assert_eq!(groups["NEAT"]["n"], spec.trials);
        assert!(stats[&s.name]["ranking"].is_string());
    }
    // Groups in spec order (ga, neat, hyperneat) in the file itself.
    let at = |name: &str| stats_text.find(&format!("\"{name}\"")).unwrap();
    assert!(at("SGA") < at("NEAT") && at("NEAT") < at("HyperNEAT"));
    // Figure 4 of every scenario: the last one's is `figure4` (the paper's), the others'
    // `figure4-<scenario>`.
    for figure in [
        "figure3.png",
        "figure3.svg",
        "figure4.png",
        "figure4.svg",
        "figure4-bender.png",
        "figure4-bender.svg",
    ] {
        assert!(whole.join("report").join(figure).is_file(), "{figure}");
    }
    let report = read(&whole, "report.md");
    assert!(report.contains("## Table 2"));
    assert!(report.contains("](figure4-bender.png)") && report.contains("](figure4.png)"));

    // Stopped after some trials (--only), then stopped again inside trials (an interrupted
    // evaluator), then continued: the same tables, byte for byte, with one trial at a time.
    let resumed = temp.path().join("resumed");
    let (_, ending) = run(&resumed, &["ga/*"], &InlineEvaluator::default(), 1);
    assert_eq!(ending, MatrixEnding::Complete);
    let stop = StopsAfter::interrupting(4);
    let (_, ending) = run(&resumed, &[], &stop, 2);
    assert_eq!(ending, MatrixEnding::Interrupted);
    let partial = ["bender", "pair"].iter().any(|scenario| {
        (0..spec.trials).any(|t| {
            let csv = resumed
                .join("trials/neat")
                .join(scenario)
                .join(format!("trial-{t:02}/generations.csv"));
            let done = std::fs::read_to_string(csv).map_or(0, |c| c.lines().count() - 1);
            done > 0 && done < spec.generations as usize
        })
    });
    assert!(
        partial,
        "the stop left no trial between its first and last generation"
    );
    let (_, ending) = run(&resumed, &[], &InlineEvaluator::default(), 1);
    assert_eq!(ending, MatrixEnding::Complete);
    for name in TABLES {
        assert_eq!(read(&resumed, name), read(&whole, name), "{name}");
    }
}

#[test]
fn a_changed_spec_is_refused_with_the_key_that_differs() {
    let temp = tempfile::tempdir().unwrap();
    let dir = temp.path().join("exp");
    let (_, ending) = run(&dir, &["ga/bender"], &InlineEvaluator::default(), 2);
    assert_eq!(ending, MatrixEnding::Complete);
    let refusals = [
        // Fewer trials, or an algorithm or a scenario left out, would drop stored trials.
        (
            edited_spec(|t| t.replace("trials = 2", "trials = 1")),
            "key `trials` is 2 there but 1",
        ),
        (
            edited_spec(|t| t.replace("\"ga\", ", "")),
            "key `algorithms.ga.name` is \"ga\" there but (absent)",
        ),
        (
            edited_spec(|t| {
                t.split("[[scenarios]]\nname = \"pair\"")
                    .next()
                    .unwrap()
                    .into()
            }),
            "key `scenarios.pair.morphologies.len` is 2 there but (absent)",
        ),
        // A changed value of a stored trial's config.
        (
            edited_spec(|t| t.replace("generations = 3", "generations = 4")),
            "key `generations` is 3 there but 4",
        ),
        (
            edited_spec(|t| t.replace("base_seed = 1", "base_seed = 2")),
            "key `base_seed` is 1 there but 2",
        ),
    ];
    for (spec, expected) in refusals {
        let err = Experiment::prepare(spec, &dir, false, &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains(expected), "expected {expected:?} in {err}");
        assert!(err.contains("may grow"), "{err}");
    }
    let err = Experiment::prepare(quick_spec(), &temp.path().join("none"), true, &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("experiment.toml is missing"), "{err}");
}

#[test]
fn a_grown_study_runs_only_its_new_trials_and_equals_the_larger_study() {
    let temp = tempfile::tempdir().unwrap();
    let scratch = temp.path().join("scratch");
    let whole = Counting::default();
    let (_, ending) = run(&scratch, &[], &whole, 2);
    assert_eq!(ending, MatrixEnding::Complete);

    // One algorithm, one scenario, one trial; then more trials and a second algorithm (listed
    // after the first, unlike the full spec); then the full spec: every algorithm, both
    // scenarios, in the full spec's order.
    let grown = temp.path().join("grown");
    let small = edited_spec(|t| {
        t.replace("[\"ga\", \"neat\", \"hyperneat\"]", "[\"neat\"]")
            .replace("trials = 2", "trials = 1")
            .split("[[scenarios]]\nname = \"pair\"")
            .next()
            .unwrap()
            .into()
    });
    let middle = edited_spec(|t| {
        t.replace("[\"ga\", \"neat\", \"hyperneat\"]", "[\"neat\", \"ga\"]")
            .split("[[scenarios]]\nname = \"pair\"")
            .next()
            .unwrap()
            .into()
    });
    let mut evaluated = 0;
    for (step, spec) in [small, middle, quick_spec()].into_iter().enumerate() {
        let counting = Counting::default();
        let (experiment, ending) = run_spec(spec, &grown, &[], &counting, 2);
        assert_eq!(ending, MatrixEnding::Complete);
        assert_eq!(experiment.grown, step > 0, "step {step}");
        let stored = std::fs::read_to_string(grown.join("experiment.toml")).unwrap();
        // The stored file also records the build and machine that wrote it.
        let stored = stored.split("\n[provenance]\n").next().unwrap();
        assert_eq!(
            stored,
            experiment.resolved.to_toml().unwrap(),
            "step {step}"
        );
        assert_eq!(
            experiment.trials.len(),
            [1, 4, 12][step],
            "step {step}: the matrix"
        );
        assert!(counting.genomes() > 0, "step {step}");
        evaluated += counting.genomes();
    }
    // Every trial ran once: the three steps evaluated what the study from scratch did, no
    // stored trial again.
    assert_eq!(evaluated, whole.genomes());
    for name in TABLES {
        assert_eq!(read(&grown, name), read(&scratch, name), "{name}");
    }
    // Back to a smaller spec after growing: refused, the stored spec is the larger one.
    let err = Experiment::prepare(
        edited_spec(|t| t.replace("trials = 2", "trials = 1")),
        &grown,
        false,
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("key `trials` is 2 there but 1"), "{err}");
}

/// A substrate sweep run whole in a quick spec: one cell per hidden layout × activation, each
/// with its trials run, and Table 2 with one row per combination.
#[test]
fn a_substrate_sweep_runs_and_reports_one_row_per_substrate() {
    let text = spec_support::SUBSTRATE_GRID;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/sweep.toml");
    let spec = Spec::parse(text, &path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let (_, ending) = run_spec(spec, &dir, &[], &InlineEvaluator::default(), 2);
    assert_eq!(ending, MatrixEnding::Complete);
    let table2 = rows(&read(&dir, "table2.csv"));
    let mut scenarios: Vec<&str> = table2.iter().map(|r| r["scenario"].as_str()).collect();
    scenarios.sort_unstable();
    assert_eq!(
        scenarios,
        ["a-h2-relu", "a-h2-tanh", "a-h3x2-relu", "a-h3x2-tanh"]
    );
    for row in &table2 {
        assert_eq!(row["algorithm"], "hyperneat", "{row:?}");
        assert_eq!(num(row, "n"), 2.0, "{row:?}");
        assert!(num(row, "mean").is_finite(), "{row:?}");
    }
}
