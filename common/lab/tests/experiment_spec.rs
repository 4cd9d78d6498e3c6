//! Experiment specs: bad specs are refused with the key at fault before anything is written,
//! relative paths resolve against the spec file, and trial seeds depend only on their own
//! (base seed, algorithm, scenario, trial).

mod spec_support;

use std::path::Path;

use bha_lab::experiment::progress::MatrixProgress;
use bha_lab::experiment::{Experiment, QuickSizes, Selector, Spec};

const GOOD: &str = r#"
name = "t"
algorithms = ["ga", "neat"]
trials = 2
generations = 3
population = 6
profile = "paper"
base_seed = 5
robustness = ["builtin:bender"]

[[scenarios]]
name = "a"
morphologies = ["builtin:bender"]
"#;

/// GOOD with the two CMA-ES designers.
const CMAES: &str = r#"
name = "t"
algorithms = ["cmaes", "neat-cmaes"]
trials = 1
generations = 4
population = 6
profile = "paper"
base_seed = 5

[[scenarios]]
name = "a"
morphologies = ["builtin:bender"]
"#;

/// The spec, or its error with the whole chain as the binaries print it (`{:#}`).
fn parse(text: &str) -> anyhow::Result<Spec> {
    Ok(Spec::parse(text, Path::new("specs/t.toml"))?)
}

fn error(text: &str) -> String {
    format!("{:#}", parse(text).unwrap_err())
}

#[test]
fn bad_specs_name_the_file_and_the_key() {
    assert!(parse(GOOD).is_ok());
    let cases = [
        (
            GOOD.replace("base_seed = 5", "base_seed = 5\nseeds = 3"),
            "unknown field `seeds`",
        ),
        (
            GOOD.replace("trials = 2", "trials = 0"),
            "trials: 0 is outside",
        ),
        (
            GOOD.replace("population = 6", "population = 1"),
            "population: 1",
        ),
        (
            GOOD.replace("generations = 3", "generations = 0"),
            "generations:",
        ),
        (
            GOOD.replace("\"ga\", \"neat\"", "\"ga\", \"ga\""),
            "algorithms[1]",
        ),
        (
            GOOD.replace("\"ga\", \"neat\"", "\"sga\""),
            "unknown variant `sga`, expected one of `ga`, `neat`",
        ),
        (
            GOOD.replace("profile = \"paper\"", "profile = \"fast\""),
            "unknown variant `fast`, expected `paper` or `physical`",
        ),
        (
            format!("{GOOD}\n[[scenarios]]\nname = \"a\"\nmorphologies = [\"builtin:swell\"]\n"),
            "scenarios[1].name: scenario \"a\" is defined twice",
        ),
        (
            GOOD.replace(
                "morphologies = [\"builtin:bender\"]",
                "morphologies = [\"missing.json\"]",
            ),
            "scenarios[0].morphologies[0] \"missing.json\"",
        ),
        (
            GOOD.replace(
                "robustness = [\"builtin:bender\"]",
                "robustness = [\"builtin:nope\"]",
            ),
            "robustness[0]",
        ),
        (
            GOOD.replace(
                "robustness = [\"builtin:bender\"]",
                "robustness = [\"builtin:bender\", \"builtin:bender\"]",
            ),
            "robustness[1]: the same morphology is listed twice",
        ),
        (
            format!("{GOOD}\n[settings.ga]\nneat_config = \"x.ini\"\n"),
            "settings.ga.neat_config: is not a setting of the ga designer",
        ),
        (
            format!("{GOOD}\n[settings.neat]\nsigma0 = 0.1\n"),
            "settings.neat.sigma0: is not a setting of the neat designer (only of cmaes and \
             neat-cmaes)",
        ),
        (
            format!("{GOOD}\n[settings.ga]\nneat_share = 0.5\n"),
            "settings.ga.neat_share: is not a setting of the ga designer (only of neat-cmaes)",
        ),
        (
            format!("{GOOD}\n[settings.ga]\nmutation = 0.5\n"),
            "unknown field `mutation`",
        ),
        (
            format!("{CMAES}\n[settings.neat-cmaes]\nneat_share = 1.5\n"),
            "settings.neat-cmaes.neat_share: 1.5: NEAT's share of the evaluation budget must lie \
             strictly between 0 and 1",
        ),
        (
            format!("{CMAES}\n[settings.cmaes]\nsigma0 = -0.1\n"),
            "settings.cmaes.sigma0: -0.1: CMA-ES's initial step size must be finite and above 0",
        ),
        (
            format!("{GOOD}\n[settings.hyperneat]\nneat_config = \"x.ini\"\n"),
            "settings.hyperneat: names an algorithm that is not in `algorithms`",
        ),
        (
            format!("{GOOD}\n[settings.neat]\nneat_config = \"x.ini\"\n"),
            "settings.neat.neat_config",
        ),
        (
            GOOD.replace(
                "base_seed = 5",
                "base_seed = 5\nenvironment = \"blood_vessel\"",
            ),
            "environment: the paper profile reproduces the reference engine",
        ),
        (
            GOOD.replace(
                "profile = \"paper\"",
                "profile = \"physical\"\nenvironment = \"lake\"",
            ),
            "unknown preset \"lake\"",
        ),
        (
            GOOD.replace(
                "profile = \"paper\"",
                "profile = \"physical\"\nenvironment = { fluid = { density_kg_m3 = -1.0, \
                 viscosity_pa_s = 1e-3 } }",
            ),
            "environment.fluid.density_kg_m3: must be finite and ≥ 0",
        ),
        (
            GOOD.replace(
                "profile = \"paper\"",
                "profile = \"physical\"\nenvironment = { wall = { point_m = [0.0, 0.0, 0.0], \
                 normal = [0.0, 0.0, 1.0], mu_static = 0.1, mu_kinetic = 0.2 } }",
            ),
            "environment.wall.mu_kinetic: must not exceed mu_static",
        ),
        (
            GRID.replace("[\"hyperneat\"]", "[\"hyperneat\", \"ga\"]"),
            "substrate_grid: only hyperneat paints a substrate",
        ),
        (
            GRID.replace("[[2], [3, 2]]", "[[2], [2]]"),
            "substrate_grid.hidden[1]: [2] is listed twice",
        ),
        (
            GRID.replace("[[2], [3, 2]]", "[[2], [3, 0]]"),
            "substrate_grid.hidden[1]",
        ),
        (
            GRID.replace("[[2], [3, 2]]", "[]"),
            "substrate_grid.hidden: lists no hidden layout",
        ),
        (
            GRID.replace("\"relu\", \"tanh\"", "\"relu\", \"softplus\""),
            "unknown variant `softplus`",
        ),
        (
            GRID.replace(
                "[substrate_grid]",
                "[settings.hyperneat]\nsubstrate = { hidden = [4] }\n\n[substrate_grid]",
            ),
            "substrate_grid: settings.hyperneat.substrate sets the substrate too",
        ),
        (
            format!("{GOOD}\n[settings.neat]\nsubstrate = {{ hidden = [4] }}\n"),
            "settings.neat.substrate: is not a setting of the neat designer (only of hyperneat)",
        ),
    ];
    for (text, expected) in cases {
        let err = error(&text);
        assert!(err.starts_with("specs/t.toml"), "{err}");
        assert!(err.contains(expected), "expected {expected:?} in {err}");
    }
}

#[test]
fn missing_files_resolve_relative_to_the_spec_and_nothing_is_written() {
    let temp = tempfile::tempdir().unwrap();
    let spec_path = temp.path().join("sub/t.toml");
    let text = GOOD.replace(
        "morphologies = [\"builtin:bender\"]",
        "morphologies = [\"m/x.json\"]",
    );
    let err = format!(
        "{:#}",
        anyhow::Error::from(Spec::parse(&text, &spec_path).unwrap_err())
    );
    let expected = temp.path().join("sub/m/x.json");
    assert!(err.contains(&expected.display().to_string()), "{err}");
    assert!(!temp.path().join("out").exists());
}

#[test]
fn an_occupied_directory_is_refused_before_anything_is_written() {
    let temp = tempfile::tempdir().unwrap();
    std::fs::write(temp.path().join("stray.txt"), "x").unwrap();
    let err = Experiment::prepare(parse(GOOD).unwrap(), temp.path(), false, &[])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("is not empty and holds no experiment"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(temp.path()).unwrap().count(), 1);
}

#[test]
fn adding_a_scenario_or_an_algorithm_changes_no_other_trial_seed() {
    let temp = tempfile::tempdir().unwrap();
    let seeds = |text: &str| {
        let e =
            Experiment::prepare(parse(text).unwrap(), &temp.path().join("e"), false, &[]).unwrap();
        e.trials
            .iter()
            .map(|t| (t.label(), t.seed))
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    let base = seeds(GOOD);
    let more = seeds(
        &format!("{GOOD}\n[[scenarios]]\nname = \"b\"\nmorphologies = [\"builtin:swell\"]\n")
            .replace("\"ga\", \"neat\"", "\"hyperneat\", \"ga\", \"neat\""),
    );
    assert_eq!(base.len(), 4);
    assert_eq!(more.len(), 12);
    for (label, seed) in &base {
        assert_eq!(more[label], *seed, "{label}");
    }
    let distinct: std::collections::BTreeSet<_> = more.values().collect();
    assert_eq!(distinct.len(), more.len());
}

#[test]
fn quick_shrinks_and_only_selects_cells() {
    let text = GOOD
        .replace("trials = 2", "trials = 20")
        .replace("population = 6", "population = 50");
    let spec = parse(&text).unwrap().quick(QuickSizes::DEFAULT);
    assert_eq!((spec.trials, spec.generations, spec.population), (2, 3, 6));
    let temp = tempfile::tempdir().unwrap();
    let only = [Selector::parse("neat/*", &spec).unwrap()];
    let e = Experiment::prepare(spec.clone(), &temp.path().join("e"), false, &only).unwrap();
    let labels: Vec<String> = e.selected.iter().map(|&i| e.trials[i].label()).collect();
    assert_eq!(labels, ["neat/a/trial-00", "neat/a/trial-01"]);
    let err = Selector::parse("neat/zzz", &spec).unwrap_err().to_string();
    assert!(err.contains("no scenario \"zzz\""), "{err}");
    let err = Selector::parse("neat", &spec).unwrap_err().to_string();
    assert!(err.contains("expected ALGORITHM/SCENARIO"), "{err}");
}

#[test]
fn per_algorithm_settings_reach_every_trial_config_and_the_resolved_spec() {
    let text = format!(
        "{CMAES}\n[settings.cmaes]\nsigma0 = 0.125\n\n[settings.neat-cmaes]\nneat_share = 0.5\n\
         sigma0 = 0.0625\n"
    );
    let temp = tempfile::tempdir().unwrap();
    let e = Experiment::prepare(parse(&text).unwrap(), &temp.path().join("e"), false, &[]).unwrap();
    for trial in &e.trials {
        let config = trial.config.to_toml().unwrap();
        let expected: &[&str] = match trial.id.cell.algorithm.to_string().as_str() {
            "cmaes" => &["sigma0_periods = 0.125"],
            _ => &[
                "sigma0_periods = 0.0625",
                "neat_share = 0.5",
                "neat_generations = 2",
            ],
        };
        for line in expected {
            assert!(config.contains(line), "{}: {line} in {config}", trial.id);
        }
    }
    let resolved = e.resolved.to_toml().unwrap();
    assert!(resolved.contains("sigma0 = 0.125"), "{resolved}");
    assert!(resolved.contains("neat_share = 0.5"), "{resolved}");
    // Without settings, the presets.
    let e = Experiment::prepare(parse(CMAES).unwrap(), &temp.path().join("f"), false, &[]).unwrap();
    let config = e.trials[0].config.to_toml().unwrap();
    assert!(config.contains("sigma0_periods = 0.25"), "{config}");
}

/// A spec's environment reaches every trial's simulation settings, the resolved spec and the
/// report's header.
#[test]
fn the_environment_reaches_every_trial_and_the_resolved_spec() {
    let text = GOOD
        .replace("profile = \"paper\"", "profile = \"physical\"")
        .replace(
            "base_seed = 5",
            "base_seed = 5\nenvironment = \"blood_vessel\"",
        );
    let spec = parse(&text).unwrap();
    assert_eq!(
        spec.environment,
        bha_sim::Environment::named("blood_vessel").unwrap()
    );
    let temp = tempfile::tempdir().unwrap();
    let e = Experiment::prepare(spec, &temp.path().join("e"), false, &[]).unwrap();
    for trial in &e.trials {
        assert_eq!(trial.config.simulation.environment, e.spec.environment);
    }
    let resolved = e.resolved.to_toml().unwrap();
    assert!(
        resolved.contains("environment = \"blood_vessel\""),
        "{resolved}"
    );
    // Without one, nothing is written: a spec from before environments resolves as it did.
    let e = Experiment::prepare(parse(GOOD).unwrap(), &temp.path().join("f"), false, &[]).unwrap();
    assert!(!e.resolved.to_toml().unwrap().contains("environment"));
}

/// HyperNEAT on one scenario, with a grid of 2 hidden layouts × 2 activations.
const GRID: &str = spec_support::SUBSTRATE_GRID;

/// A substrate grid makes one cell per (scenario, hidden layout, activation), each trial of
/// which has that substrate, with the seeds of the scenario it was crossed from (paired).
#[test]
fn a_substrate_grid_makes_one_cell_per_substrate_with_paired_seeds() {
    let temp = tempfile::tempdir().unwrap();
    let e = Experiment::prepare(parse(GRID).unwrap(), &temp.path().join("e"), false, &[]).unwrap();
    let names: Vec<&str> = e.spec.scenarios.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        ["a-h2-relu", "a-h2-tanh", "a-h3x2-relu", "a-h3x2-tanh"]
    );
    assert_eq!(e.trials.len(), 8);
    let plain = Experiment::prepare(
        parse(&GRID[..GRID.find("[substrate_grid]").unwrap()]).unwrap(),
        &temp.path().join("f"),
        false,
        &[],
    )
    .unwrap();
    for trial in &e.trials {
        let config = trial.config.to_toml().unwrap();
        let scenario = trial.id.cell.scenario.as_str();
        assert_eq!(
            config.contains("activation = \"tanh\""),
            scenario.ends_with("tanh"),
            "{scenario}: {config}"
        );
        // Two hidden layers put the output at y = 2, one at y = 1.
        let output_y = if scenario.contains("h3x2") {
            "y = 2.0"
        } else {
            "y = 1.0"
        };
        assert!(config.contains(output_y), "{scenario}: {config}");
        let same_trial = &plain.trials[trial.id.trial as usize];
        assert_eq!(
            trial.seed, same_trial.seed,
            "{scenario}: paired with scenario a"
        );
    }
    let resolved = e.resolved.to_toml().unwrap();
    assert!(resolved.contains("hidden = [3, 2]"), "{resolved}");
}

#[test]
fn the_time_left_is_counted_in_simulations_not_generations() {
    // Two trials of two algorithms on "a" (one morphology) and on "b" (three): each of their
    // 3 generations weighs its simulations per genome.
    let text = format!(
        "{GOOD}\n[[scenarios]]\nname = \"b\"\nmorphologies = [\"builtin:bender\", \
         \"builtin:swell\", \"builtin:bha_4\"]\n"
    );
    let temp = tempfile::tempdir().unwrap();
    let e = Experiment::prepare(parse(&text).unwrap(), &temp.path().join("e"), false, &[]).unwrap();
    let (generations, work) = MatrixProgress::for_experiment(&e).totals();
    assert_eq!(generations, 2 * 2 * 2 * 3);
    assert_eq!(work, 2 * 2 * 3 * (1 + 3));
    let only = [Selector::parse("*/a", &e.spec).unwrap()];
    let e = Experiment::prepare(e.spec.clone(), &temp.path().join("f"), false, &only).unwrap();
    assert_eq!(MatrixProgress::for_experiment(&e).totals(), (12, 12));
}
