//! The resolved spec, `DIR/experiment.toml`: every value the trials depend on (sizes, seeds,
//! algorithms and the hashes of their NEAT configs, scenarios and robustness morphologies with
//! the hashes of what they load). Written before the first trial starts; a later run into the
//! same directory must resolve to the same values or grow the study (more trials, algorithms
//! or scenarios added: [`ResolvedSpec::change_to`]), or it is refused with the first key that
//! differs.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::ExperimentError;
use super::spec::{MorphologyInput, Spec};

/// One morphology: the spec as written and the hash of what it loads.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolvedMorphology {
    /// The spec as written (relative to the spec file).
    pub spec: String,
    /// SHA-256 of the loaded morphology.
    pub sha256: String,
}

/// One algorithm and its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedAlgorithm {
    /// `ga`, `neat` or `hyperneat`.
    pub name: String,
    /// The NEAT config file as written, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neat_config: Option<String>,
    /// SHA-256 of that file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neat_config_sha256: Option<String>,
    /// `settings.<algorithm>.neat_share`, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neat_share: Option<f64>,
    /// `settings.<algorithm>.sigma0`, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma0: Option<f64>,
    /// `settings.<algorithm>.substrate`, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substrate: Option<crate::run::plan::SubstrateChoice>,
    /// `settings.<algorithm>.ga_variant`, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ga_variant: Option<bha_evo::ga::GaVariant>,
}

/// One scenario.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolvedScenario {
    /// Its name.
    pub name: String,
    /// Its morphologies.
    pub morphologies: Vec<ResolvedMorphology>,
    /// Its substrate, for a scenario of the spec's substrate grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substrate: Option<crate::run::plan::SubstrateChoice>,
}

/// The contents of `experiment.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedSpec {
    /// The experiment's name.
    pub name: String,
    /// Trials per cell.
    pub trials: u32,
    /// Generations per trial.
    pub generations: u32,
    /// Genomes per generation.
    pub population: usize,
    /// `paper` or `physical`.
    pub profile: String,
    /// The world around the body; absent when none (and in files written before it existed).
    #[serde(default, skip_serializing_if = "bha_sim::Environment::is_none")]
    pub environment: bha_sim::Environment,
    /// Base seed.
    pub base_seed: u64,
    /// Algorithms in order.
    pub algorithms: Vec<ResolvedAlgorithm>,
    /// Scenarios in order.
    pub scenarios: Vec<ResolvedScenario>,
    /// The robustness set.
    pub robustness: Vec<ResolvedMorphology>,
    /// The code and the machine that wrote the file (informative: not compared when a study
    /// is continued); absent in files written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
}

fn morphologies(inputs: &[MorphologyInput]) -> Vec<ResolvedMorphology> {
    inputs
        .iter()
        .map(|m| ResolvedMorphology {
            spec: m.spec.clone(),
            sha256: m.sha256.clone(),
        })
        .collect()
}

impl ResolvedSpec {
    /// The resolved form of `spec` (after `--quick`, if given).
    pub fn of(spec: &Spec) -> ResolvedSpec {
        ResolvedSpec {
            name: spec.name.clone(),
            trials: spec.trials,
            generations: spec.generations,
            population: spec.population,
            profile: spec.profile.name().to_string(),
            environment: spec.environment,
            base_seed: spec.base_seed,
            algorithms: spec
                .algorithms
                .iter()
                .map(|a| ResolvedAlgorithm {
                    name: a.kind.to_string(),
                    neat_config: a.neat_config.as_ref().map(|c| c.path.clone()),
                    neat_config_sha256: a.neat_config.as_ref().map(|c| c.sha256.clone()),
                    neat_share: a.options.neat_share,
                    sigma0: a.options.sigma0,
                    ga_variant: a.options.ga_variant,
                    substrate: a.options.substrate.clone(),
                })
                .collect(),
            scenarios: spec
                .scenarios
                .iter()
                .map(|s| ResolvedScenario {
                    name: s.name.clone(),
                    morphologies: morphologies(&s.morphologies),
                    substrate: s.substrate.clone(),
                })
                .collect(),
            robustness: morphologies(&spec.robustness),
            provenance: None,
        }
    }

    fn without_provenance(&self) -> ResolvedSpec {
        ResolvedSpec {
            provenance: None,
            ..self.clone()
        }
    }

    /// The TOML text of `experiment.toml`.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }

    /// Parses `experiment.toml` (`path` names it in errors).
    pub fn from_toml(text: &str, path: &Path) -> Result<ResolvedSpec, ExperimentError> {
        toml::from_str(text).map_err(|source| ExperimentError::Stored {
            path: path.to_path_buf(),
            source,
        })
    }

    /// How the spec `given` relates to `self`, the spec an experiment directory was started
    /// with: the same, grown (more trials; algorithms or scenarios added or reordered: every
    /// stored trial is a trial of `given`, with the same config and seed), or changed in a way
    /// that alters stored trials, with the first key (in key order, algorithms and scenarios
    /// named by their names) that differs.
    pub fn change_to(&self, given: &ResolvedSpec) -> SpecChange {
        // Which code wrote a spec is not part of the study.
        let (this, given) = (&self.without_provenance(), &given.without_provenance());
        let (a, b) = (flatten(this), flatten(given));
        let stored_entries: BTreeSet<String> = self
            .algorithms
            .iter()
            .map(|x| format!("{ALGORITHMS}.{}.", x.name))
            .chain(
                self.scenarios
                    .iter()
                    .map(|x| format!("{SCENARIOS}.{}.", x.name)),
            )
            .collect();
        let in_new_entry = |key: &str| {
            [ALGORITHMS, SCENARIOS]
                .iter()
                .any(|group| key.starts_with(&format!("{group}.")))
                && !stored_entries.iter().any(|entry| key.starts_with(entry))
        };
        let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        for key in keys {
            let (was, now) = (a.get(key), b.get(key));
            let allowed = match (was, now) {
                (Some(x), Some(y)) => x == y || (key == "trials" && given.trials > self.trials),
                (None, Some(_)) => in_new_entry(key),
                _ => false,
            };
            if !allowed {
                let absent = || "(absent)".to_string();
                return SpecChange::Differs {
                    key: key.clone(),
                    was: was.cloned().unwrap_or_else(absent),
                    now: now.cloned().unwrap_or_else(absent),
                };
            }
        }
        if this == given {
            SpecChange::Same
        } else {
            SpecChange::Grown
        }
    }
}

/// How a spec given for an experiment directory relates to the one stored there
/// ([`ResolvedSpec::change_to`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpecChange {
    /// The same study.
    Same,
    /// The stored study grown: its trials are kept, the new ones run.
    Grown,
    /// A change that would alter stored trials (or drop some): refused.
    Differs {
        /// The first key that differs, e.g. `generations`, `algorithms.neat.neat_share`.
        key: String,
        /// Its stored value, or `(absent)`.
        was: String,
        /// Its given value, or `(absent)`.
        now: String,
    },
}

const ALGORITHMS: &str = "algorithms";
const SCENARIOS: &str = "scenarios";

/// Every leaf of the spec as `key.path[index]` → value text, with the algorithms and the
/// scenarios keyed by their names (`algorithms.neat.neat_config`), not their positions.
fn flatten(spec: &ResolvedSpec) -> BTreeMap<String, String> {
    let mut value = toml::Value::try_from(spec).expect("a resolved spec is plain data");
    if let toml::Value::Table(table) = &mut value {
        for group in [ALGORITHMS, SCENARIOS] {
            if let Some(toml::Value::Array(items)) = table.remove(group) {
                let named = items
                    .into_iter()
                    .map(|item| {
                        let name = item
                            .get("name")
                            .and_then(toml::Value::as_str)
                            .unwrap_or_default()
                            .to_owned();
                        (name, item)
                    })
                    .collect();
                table.insert(group.to_owned(), toml::Value::Table(named));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk("", &value, &mut out);
    out
}

fn walk(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                walk(&key, v, out);
            }
        }
        toml::Value::Array(items) => {
            out.insert(format!("{prefix}.len"), items.len().to_string());
            for (i, v) in items.iter().enumerate() {
                walk(&format!("{prefix}[{i}]"), v, out);
            }
        }
        leaf => {
            out.insert(prefix.to_owned(), leaf.to_string());
        }
    }
}
