//! Experiment specs (TOML): parsing and validation into a [`Spec`] with every morphology and
//! NEAT config loaded. Every error names the spec file and the key at fault, and comes before
//! anything runs or is written.
//!
//! ```toml
//! name = "paper"
//! algorithms = ["ga", "neat", "hyperneat"]   # any of the designers, in table order
//! trials = 20
//! generations = 200
//! population = 50
//! profile = "paper"                           # or "physical"
//! # environment = "blood_vessel"               # physical only: a preset or a table (physics §13)
//! base_seed = 0
//! robustness = ["../morphologies/catheter_1.json", "builtin:bender"]
//!
//! [settings.neat]                             # optional, per algorithm: what `evolve` takes
//! neat_config = "my_neat.ini"                 # neat-python INI or TOML (neat, hyperneat, neat-cmaes)
//! # neat_share = 0.2                          # NEAT's share of the budget (neat-cmaes)
//! # sigma0 = 0.05                             # CMA-ES's σ₀ in periods (cmaes, neat-cmaes)
//! # ga_variant = "authors"                    # the GA as the paper's authors ran it (ga)
//!
//! [[scenarios]]
//! name = "bha2"                               # [a-z0-9_-]+, unique
//! morphologies = ["../morphologies/catheter_2.json"]   # several: the fitness is their mean
//!
//! # [settings.hyperneat]
//! # substrate = { hidden = [13], activation = "tanh" }  # one substrate (hyperneat)
//! # [substrate_grid]                          # or a grid of them (algorithms = ["hyperneat"]):
//! # hidden = [[5, 3, 5], [13], [8, 8]]        # every scenario × every hidden × every activation
//! # activation = ["relu", "tanh", "sin"]      # is a cell, scenario `bha2-h13-tanh` and so on
//! ```
//!
//! Relative paths (morphologies, robustness, `neat_config`) are relative to the directory of
//! the spec file, so a spec works from any working directory; `builtin:NAME` and absolute
//! paths are taken as they are.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bha_evo::hyperneat::SubstrateActivation;
use bha_evo::NeatConfig;
use bha_sim::builtin::SPEC_PREFIX;
use bha_sim::{Environment, Morphology, Profile, SimError};
use serde::Deserialize;

use super::error::SpecError;
use crate::files::FileError;
use crate::input::{load_morphology, load_neat_config, read_text};
use crate::run::checkpoint::sha256_hex;
use crate::run::designer::AlgorithmKind;
use crate::run::plan::{DesignerOptions, OptionError, SubstrateChoice};
use crate::run::session::morphology_sha256;

/// Most trials per cell: trial directories are numbered with two digits (`trial-00` …).
pub const MAX_TRIALS: u32 = 100;

/// The spec as written (every key checked, unknown keys refused).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: String,
    algorithms: Vec<AlgorithmKind>,
    #[serde(default)]
    settings: BTreeMap<String, RawSettings>,
    scenarios: Vec<RawScenario>,
    trials: u32,
    generations: u32,
    population: u32,
    profile: Profile,
    #[serde(default)]
    environment: Environment,
    base_seed: u64,
    #[serde(default)]
    robustness: Vec<String>,
    substrate_grid: Option<RawSubstrateGrid>,
}

/// `[substrate_grid]`: the substrates every scenario is crossed with.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSubstrateGrid {
    hidden: Vec<Vec<usize>>,
    #[serde(default = "relu_only")]
    activation: Vec<SubstrateActivation>,
}

fn relu_only() -> Vec<SubstrateActivation> {
    vec![SubstrateActivation::Relu]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSettings {
    neat_config: Option<String>,
    neat_share: Option<f64>,
    sigma0: Option<f64>,
    ga_variant: Option<String>,
    substrate: Option<SubstrateChoice>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    morphologies: Vec<String>,
}

/// A morphology named by a spec, loaded.
#[derive(Clone, Debug)]
pub struct MorphologyInput {
    /// The spec as written in the experiment file.
    pub spec: String,
    /// The spec resolved against the spec file's directory (what is loaded, and what trial
    /// configs record).
    pub resolved: String,
    /// The morphology.
    pub morphology: Morphology,
    /// SHA-256 of the morphology's JSON form ([`morphology_sha256`]).
    pub sha256: String,
}

impl MorphologyInput {
    /// A short label for tables: the built-in name, or the file name without its extension
    /// (`../shared/morphologies/catheter_2.json` → `catheter_2`).
    pub fn label(&self) -> String {
        if let Some(name) = self.spec.strip_prefix(SPEC_PREFIX) {
            return name.to_owned();
        }
        Path::new(&self.spec)
            .file_stem()
            .map_or_else(|| self.spec.clone(), |s| s.to_string_lossy().into_owned())
    }
}

/// A NEAT config file named by `neat_config`, loaded.
#[derive(Clone, Debug)]
pub struct NeatConfigInput {
    /// The path as written.
    pub path: String,
    /// SHA-256 of the file's bytes.
    pub sha256: String,
    /// The config.
    pub config: NeatConfig,
}

/// One algorithm of the study with its settings.
#[derive(Clone, Debug)]
pub struct AlgorithmSpec {
    /// The designer.
    pub kind: AlgorithmKind,
    /// `settings.<algorithm>.neat_config`, as loaded.
    pub neat_config: Option<NeatConfigInput>,
    /// Every `settings.<algorithm>` value, checked against the designer (`neat_config` the
    /// loaded file's).
    pub options: DesignerOptions,
}

/// One scenario: a named set of morphologies (several: the fitness is their mean).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name (a directory name under `trials/<algorithm>/`).
    pub name: String,
    /// Its morphologies, in order.
    pub morphologies: Vec<MorphologyInput>,
    /// The HyperNEAT substrate of its cells, for a scenario of the spec's `substrate_grid`
    /// (none: the designer's).
    pub substrate: Option<SubstrateChoice>,
    /// The scenario name its trial seeds derive from: its own, or for a scenario of the
    /// substrate grid that of the scenario it was crossed from, so that every substrate starts
    /// from the same seeds (the comparison is paired, and the paper's substrate repeats the
    /// trials of a spec without the grid).
    pub seed_name: String,
}

/// A validated experiment spec.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The spec file.
    pub path: PathBuf,
    /// The spec file's text, as read.
    pub text: String,
    /// The experiment's name.
    pub name: String,
    /// The algorithms, in spec order.
    pub algorithms: Vec<AlgorithmSpec>,
    /// The scenarios, in spec order.
    pub scenarios: Vec<Scenario>,
    /// Trials per algorithm × scenario.
    pub trials: u32,
    /// Generations per trial.
    pub generations: u32,
    /// Genomes per generation.
    pub population: usize,
    /// Simulation profile.
    pub profile: Profile,
    /// The world around the body (`physical` profile only; none by default).
    pub environment: Environment,
    /// The seed every trial seed derives from ([`super::seed::trial_seed`]).
    pub base_seed: u64,
    /// The morphologies every trial's fittest controller is simulated on afterwards.
    pub robustness: Vec<MorphologyInput>,
}

/// The sizes of `--quick`: the whole pipeline in a few minutes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QuickSizes {
    /// Trials per cell.
    pub trials: u32,
    /// Generations per trial.
    pub generations: u32,
    /// Genomes per generation.
    pub population: usize,
}

impl QuickSizes {
    /// 2 trials × 3 generations × 6 genomes.
    pub const DEFAULT: QuickSizes = QuickSizes {
        trials: 2,
        generations: 3,
        population: 6,
    };
}

impl Spec {
    /// Reads and validates the spec file at `path`.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let text = read_text(path)?;
        Spec::parse(&text, path)
    }

    /// Validates spec `text`; `path` names the file in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Spec, SpecError> {
        let raw: RawSpec = toml::from_str(text).map_err(|source| SpecError::Toml {
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        let err = key_error(path);

        if raw.name.trim().is_empty() {
            return Err(err("name", "is empty".into()));
        }
        if raw.algorithms.is_empty() {
            return Err(err("algorithms", "lists no algorithm".into()));
        }
        for (i, kind) in raw.algorithms.iter().enumerate() {
            if raw.algorithms[..i].contains(kind) {
                return Err(err(
                    &format!("algorithms[{i}]"),
                    format!("{:?} is listed twice", kind.name()),
                ));
            }
        }
        for key in raw.settings.keys() {
            if !raw.algorithms.iter().any(|k| k.name() == key) {
                return Err(err(
                    &format!("settings.{key}"),
                    "names an algorithm that is not in `algorithms`".into(),
                ));
            }
        }
        let mut algorithms = Vec::new();
        for &kind in &raw.algorithms {
            let name = kind.name();
            let settings = raw.settings.get(name);
            let setting_error =
                |e: OptionError| err(&format!("settings.{name}.{}", e.option), e.problem);
            let mut options =
                DesignerOptions {
                    // The paper's config stands in for the file until it is loaded: whether the
                    // designer takes a NEAT config at all is checked before the file is read.
                    neat_config: settings
                        .and_then(|s| s.neat_config.as_ref())
                        .map(|_| NeatConfig::paper()),
                    neat_share: settings.and_then(|s| s.neat_share),
                    sigma0: settings.and_then(|s| s.sigma0),
                    ga_variant: match settings.and_then(|s| s.ga_variant.as_deref()) {
                        None => None,
                        Some(variant) => Some(variant.parse().map_err(|problem| {
                            err(&format!("settings.{name}.ga_variant"), problem)
                        })?),
                    },
                    substrate: settings.and_then(|s| s.substrate.clone()),
                };
            options.check(kind).map_err(setting_error)?;
            let neat_config = match settings.and_then(|s| s.neat_config.as_ref()) {
                None => None,
                Some(file) => {
                    let input = |source| SpecError::Input {
                        path: path.to_path_buf(),
                        key: format!("settings.{name}.neat_config"),
                        source: Box::new(source),
                    };
                    let resolved = resolve(base, file);
                    let config = load_neat_config(Path::new(&resolved)).map_err(input)?;
                    let bytes = std::fs::read(&resolved).map_err(|e| {
                        input(FileError::new(Path::new(&resolved), "cannot read", e).into())
                    })?;
                    Some(NeatConfigInput {
                        path: file.clone(),
                        sha256: sha256_hex(&bytes),
                        config,
                    })
                }
            };
            options.neat_config = neat_config.as_ref().map(|c| c.config.clone());
            algorithms.push(AlgorithmSpec {
                kind,
                neat_config,
                options,
            });
        }

        let scenarios = scenarios(&raw, path, &algorithms)?;

        if raw.trials == 0 || raw.trials > MAX_TRIALS {
            return Err(err(
                "trials",
                format!("{} is outside 1..={MAX_TRIALS}", raw.trials),
            ));
        }
        if raw.generations == 0 {
            return Err(err(
                "generations",
                "a trial needs at least 1 generation".into(),
            ));
        }
        if raw.population < 2 {
            return Err(err(
                "population",
                format!("{}: a population needs at least 2 genomes", raw.population),
            ));
        }
        let profile = raw.profile;
        raw.environment.validate(profile).map_err(|e| match e {
            SimError::InvalidSettings { field, problem } => err(field, problem),
            source => SpecError::Environment {
                path: path.to_path_buf(),
                source,
            },
        })?;
        let robustness = load_all(path, &raw.robustness, "robustness")?;
        if let Some((i, _)) = robustness
            .iter()
            .enumerate()
            .find(|(i, m)| robustness[..*i].iter().any(|o| o.sha256 == m.sha256))
        {
            return Err(err(
                &format!("robustness[{i}]"),
                "the same morphology is listed twice".into(),
            ));
        }
        if let Some((i, m)) = robustness
            .iter()
            .enumerate()
            .find(|(i, m)| robustness[..*i].iter().any(|o| o.label() == m.label()))
        {
            return Err(err(
                &format!("robustness[{i}]"),
                format!(
                    "another robustness morphology has the same name {:?} (robustness.csv names \
                     them by file name)",
                    m.label()
                ),
            ));
        }
        Ok(Spec {
            path: path.to_path_buf(),
            text: text.to_owned(),
            name: raw.name,
            algorithms,
            scenarios,
            trials: raw.trials,
            generations: raw.generations,
            population: raw.population as usize,
            profile,
            environment: raw.environment,
            base_seed: raw.base_seed,
            robustness,
        })
    }

    /// This spec at most at the `--quick` sizes.
    pub fn quick(mut self, sizes: QuickSizes) -> Spec {
        self.trials = self.trials.min(sizes.trials);
        self.generations = self.generations.min(sizes.generations);
        self.population = self.population.min(sizes.population);
        self
    }

    /// The scenario named `name`.
    pub fn scenario(&self, name: &str) -> Option<&Scenario> {
        self.scenarios.iter().find(|s| s.name == name)
    }
}

fn is_dir_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
}

/// A morphology spec or file path resolved against the spec file's directory.
fn resolve(base: &Path, spec: &str) -> String {
    if spec.starts_with(SPEC_PREFIX) || Path::new(spec).is_absolute() {
        spec.to_owned()
    } else {
        base.join(spec).to_string_lossy().into_owned()
    }
}

/// The closure that makes a [`SpecError::Key`] of the spec file at `path`.
fn key_error(path: &Path) -> impl Fn(&str, String) -> SpecError + '_ {
    move |key: &str, problem: String| SpecError::Key {
        path: path.to_path_buf(),
        key: key.to_owned(),
        problem,
    }
}

/// The morphologies `specs` of the list `key` of the spec file at `path`, loaded.
fn load_all(path: &Path, specs: &[String], key: &str) -> Result<Vec<MorphologyInput>, SpecError> {
    let base = path.parent().unwrap_or(Path::new(""));
    specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let resolved = resolve(base, spec);
            let morphology = load_morphology(&resolved)
                .map_err(|source| SpecError::Input {
                    path: path.to_path_buf(),
                    key: format!("{key}[{i}] {spec:?}"),
                    source: Box::new(source),
                })?
                .morphology;
            let sha256 = morphology_sha256(&morphology)?;
            Ok(MorphologyInput {
                spec: spec.clone(),
                resolved,
                morphology,
                sha256,
            })
        })
        .collect()
}

/// The spec's scenarios, loaded and checked, crossed with its substrate grid if it has one.
fn scenarios(
    raw: &RawSpec,
    path: &Path,
    algorithms: &[AlgorithmSpec],
) -> Result<Vec<Scenario>, SpecError> {
    let err = key_error(path);
    if raw.scenarios.is_empty() {
        return Err(err("scenarios", "lists no scenario".into()));
    }
    let mut scenarios: Vec<Scenario> = Vec::new();
    for (i, s) in raw.scenarios.iter().enumerate() {
        let key = format!("scenarios[{i}]");
        if !is_dir_name(&s.name) {
            return Err(err(
                &format!("{key}.name"),
                format!(
                    "{:?} is not a name of lower-case letters, digits, '-' and '_'",
                    s.name
                ),
            ));
        }
        if scenarios.iter().any(|t| t.name == s.name) {
            return Err(err(
                &format!("{key}.name"),
                format!("scenario {:?} is defined twice", s.name),
            ));
        }
        if s.morphologies.is_empty() {
            return Err(err(
                &format!("{key}.morphologies"),
                "lists no morphology".into(),
            ));
        }
        let morphologies = load_all(path, &s.morphologies, &format!("{key}.morphologies"))?;
        scenarios.push(Scenario {
            name: s.name.clone(),
            morphologies,
            substrate: None,
            seed_name: s.name.clone(),
        });
    }
    if let Some(grid) = &raw.substrate_grid {
        scenarios = cross_with_substrates(scenarios, grid, algorithms)
            .map_err(|(key, problem)| err(&key, problem))?;
    }
    Ok(scenarios)
}

/// Every scenario crossed with every substrate of `grid` (hidden sizes × activations, in that
/// order), named `<scenario>-<substrate label>`; the error is the key at fault and the problem.
fn cross_with_substrates(
    scenarios: Vec<Scenario>,
    grid: &RawSubstrateGrid,
    algorithms: &[AlgorithmSpec],
) -> Result<Vec<Scenario>, (String, String)> {
    let key = |k: &str| format!("substrate_grid.{k}");
    if algorithms
        .iter()
        .any(|a| a.kind != AlgorithmKind::HyperNeat)
    {
        let names: Vec<String> = algorithms.iter().map(|a| a.kind.to_string()).collect();
        return Err((
            "substrate_grid".into(),
            format!(
                "only hyperneat paints a substrate: `algorithms` must be [\"hyperneat\"], got {names:?}"
            ),
        ));
    }
    if algorithms.iter().any(|a| a.options.substrate.is_some()) {
        return Err((
            "substrate_grid".into(),
            "settings.hyperneat.substrate sets the substrate too: give one or the other".into(),
        ));
    }
    if grid.hidden.is_empty() {
        return Err((key("hidden"), "lists no hidden layout".into()));
    }
    if grid.activation.is_empty() {
        return Err((key("activation"), "lists no activation".into()));
    }
    for (i, hidden) in grid.hidden.iter().enumerate() {
        if grid.hidden[..i].contains(hidden) {
            return Err((
                key(&format!("hidden[{i}]")),
                format!("{hidden:?} is listed twice"),
            ));
        }
        let choice = SubstrateChoice {
            hidden: hidden.clone(),
            activation: SubstrateActivation::Relu,
        };
        choice
            .substrate()
            .map_err(|e| (key(&format!("hidden[{i}]")), e.to_string()))?;
    }
    for (i, activation) in grid.activation.iter().enumerate() {
        if grid.activation[..i].contains(activation) {
            return Err((
                key(&format!("activation[{i}]")),
                format!("{activation} is listed twice"),
            ));
        }
    }
    let mut crossed = Vec::new();
    for scenario in scenarios {
        for hidden in &grid.hidden {
            for &activation in &grid.activation {
                let choice = SubstrateChoice {
                    hidden: hidden.clone(),
                    activation,
                };
                crossed.push(Scenario {
                    name: format!("{}-{}", scenario.name, choice.label()),
                    morphologies: scenario.morphologies.clone(),
                    substrate: Some(choice),
                    seed_name: scenario.seed_name.clone(),
                });
            }
        }
    }
    Ok(crossed)
}

/// A cell selector `ALGORITHM/SCENARIO` (the command line's `--only`): one cell of the matrix, or all of a row or column with `*`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Selector {
    /// Algorithm name, or `None` for `*`.
    pub algorithm: Option<String>,
    /// Scenario name, or `None` for `*`.
    pub scenario: Option<String>,
}

impl Selector {
    /// Parses `ALGORITHM/SCENARIO` (either may be `*`) and checks both against `spec`.
    pub fn parse(text: &str, spec: &Spec) -> Result<Selector, SpecError> {
        let Some((a, s)) = text.split_once('/') else {
            return Err(SpecError::SelectorForm {
                selector: text.to_owned(),
            });
        };
        let algorithm = (a != "*").then(|| a.to_owned());
        let scenario = (s != "*").then(|| s.to_owned());
        if let Some(a) = &algorithm {
            let known = AlgorithmKind::from_name(a)
                .is_some_and(|k| spec.algorithms.iter().any(|x| x.kind == k));
            if !known {
                return Err(SpecError::SelectorAlgorithm {
                    selector: text.to_owned(),
                    algorithm: a.clone(),
                });
            }
        }
        if let Some(s) = &scenario {
            if spec.scenario(s).is_none() {
                return Err(SpecError::SelectorScenario {
                    selector: text.to_owned(),
                    scenario: s.clone(),
                });
            }
        }
        Ok(Selector {
            algorithm,
            scenario,
        })
    }

    /// Whether the cell (algorithm, scenario) is selected.
    pub fn matches(&self, algorithm: &str, scenario: &str) -> bool {
        self.algorithm.as_deref().is_none_or(|a| a == algorithm)
            && self.scenario.as_deref().is_none_or(|s| s == scenario)
    }
}
