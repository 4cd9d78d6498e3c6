//! The resolved spec, `DIR/experiment.toml`: every value the trials depend on (sizes, seeds,
//! algorithms and the hashes of their NEAT configs, scenarios and robustness morphologies with
//! the hashes of what they load). Written before the first trial starts; a later run into the
//! same directory must resolve to the same values, or it is refused with the first key that
//! differs.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::spec::{MorphologyInput, Spec};
use crate::run::config::profile_name;

/// One morphology: the spec as written and the hash of what it loads.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolvedMorphology {
    /// The spec as written (relative to the spec file).
    pub spec: String,
    /// SHA-256 of the loaded morphology.
    pub sha256: String,
}

/// One algorithm and its settings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolvedAlgorithm {
    /// `ga`, `neat` or `hyperneat`.
    pub name: String,
    /// The NEAT config file as written, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neat_config: Option<String>,
    /// SHA-256 of that file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neat_config_sha256: Option<String>,
}

/// One scenario.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolvedScenario {
    /// Its name.
    pub name: String,
    /// Its morphologies.
    pub morphologies: Vec<ResolvedMorphology>,
}

/// The contents of `experiment.toml`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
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
    /// Base seed.
    pub base_seed: u64,
    /// Algorithms in order.
    pub algorithms: Vec<ResolvedAlgorithm>,
    /// Scenarios in order.
    pub scenarios: Vec<ResolvedScenario>,
    /// The robustness set.
    pub robustness: Vec<ResolvedMorphology>,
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
            profile: profile_name(spec.profile),
            base_seed: spec.base_seed,
            algorithms: spec
                .algorithms
                .iter()
                .map(|a| ResolvedAlgorithm {
                    name: a.kind.to_string(),
                    neat_config: a.neat_config.as_ref().map(|c| c.path.clone()),
                    neat_config_sha256: a.neat_config.as_ref().map(|c| c.sha256.clone()),
                })
                .collect(),
            scenarios: spec
                .scenarios
                .iter()
                .map(|s| ResolvedScenario {
                    name: s.name.clone(),
                    morphologies: morphologies(&s.morphologies),
                })
                .collect(),
            robustness: morphologies(&spec.robustness),
        }
    }

    /// The TOML text of `experiment.toml`.
    pub fn to_toml(&self) -> anyhow::Result<String> {
        Ok(toml::to_string(self)?)
    }

    /// Parses `experiment.toml` (`path` names it in errors).
    pub fn from_toml(text: &str, path: &Path) -> anyhow::Result<ResolvedSpec> {
        toml::from_str(text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// The first key (in key order) whose value differs between `self` (stored) and `other`
    /// (given), with both values; `None` when they are the same.
    pub fn first_difference(&self, other: &ResolvedSpec) -> Option<(String, String, String)> {
        let a = flatten(self);
        let b = flatten(other);
        let keys: std::collections::BTreeSet<String> = a.keys().chain(b.keys()).cloned().collect();
        let missing = || "(absent)".to_string();
        let found = keys.into_iter().find_map(|k| {
            let (x, y) = (a.get(&k), b.get(&k));
            (x != y).then(|| {
                (
                    k.clone(),
                    x.cloned().unwrap_or_else(missing),
                    y.cloned().unwrap_or_else(missing),
                )
            })
        });
        found
    }
}

/// Every leaf of the spec as `key.path[index]` → value text.
fn flatten(spec: &ResolvedSpec) -> BTreeMap<String, String> {
    let value = toml::Value::try_from(spec).expect("a resolved spec is plain data");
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
