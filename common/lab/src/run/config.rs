//! The resolved run config, `config.toml`: every value a run depends on, written before the
//! first generation, read back by `--resume`.

use std::fmt::Display;
use std::path::Path;

use serde::{Deserialize, Serialize};

use bha_sim::{Profile, SimSettings};

use super::designer::{AlgorithmKind, DesignerSettings};
use super::{RunError, RunSetting};

/// Version of the config layout; another version is refused on resume.
pub const CONFIG_FORMAT: u32 = 1;

/// The whole resolved config of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Sizes, seed, algorithm and profile.
    pub run: RunSection,
    /// The morphologies the fitness is averaged over, in order.
    pub morphologies: Vec<MorphologyRef>,
    /// Every simulation setting (the profile's preset as resolved).
    pub simulation: SimSettings,
    /// The algorithm's settings and how its genomes are decoded into phase offsets.
    pub designer: DesignerSettings,
    /// The code and the machine that started the run; absent in runs started before it was
    /// recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
}

/// The `[run]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSection {
    /// [`CONFIG_FORMAT`] of the writer.
    pub format: u32,
    /// Version of the bha-server that started the run (informative).
    pub bha_version: String,
    /// The controller designer.
    pub algorithm: AlgorithmKind,
    /// Seed of the run's random number generator.
    pub seed: u64,
    /// Generations to evaluate.
    pub generations: u32,
    /// Genomes per generation.
    pub population: usize,
    /// Simulation profile (also inside `[simulation]`; repeated here for readers).
    pub profile: Profile,
    /// The run's `generations` before each extension (`evolve --resume DIR --generations N`),
    /// oldest first; empty (and absent from the file) for a run never extended.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extended_from: Vec<u32>,
}

/// One `[[morphologies]]` entry.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MorphologyRef {
    /// The `--morphology` value as given.
    pub spec: String,
    /// The morphology's name.
    pub name: String,
    /// SHA-256 of the loaded morphology (its JSON form in `morphologies.json`).
    pub sha256: String,
}

/// The run-defining settings given to continue a run (a command line's flags, an experiment's
/// spec), each `None` when it was not given; each given one must match the stored config.
#[derive(Clone, Debug, Default)]
pub struct RunFlags {
    /// `--algorithm`.
    pub algorithm: Option<AlgorithmKind>,
    /// `--profile`.
    pub profile: Option<Profile>,
    /// `--generations`.
    pub generations: Option<u32>,
    /// `--population`.
    pub population: Option<usize>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--morphology` values with the SHA-256 of what they load, when given.
    pub morphologies: Option<Vec<(String, String)>>,
    /// `--allow-engine-change`: continue a run that another engine version started.
    pub allow_engine_change: bool,
}

impl RunConfig {
    /// The TOML text of `config.toml`.
    pub fn to_toml(&self) -> Result<String, RunError> {
        toml::to_string(self).map_err(|e| RunError::Corrupt {
            path: "config.toml".into(),
            problem: format!("cannot serialise the run config: {e}"),
        })
    }

    /// Parses `config.toml` (`path` names the file in errors).
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, RunError> {
        let corrupt = |problem: String| RunError::Corrupt {
            path: path.into(),
            problem,
        };
        let config: Self = toml::from_str(text).map_err(|e| corrupt(e.to_string()))?;
        if config.run.format != CONFIG_FORMAT {
            return Err(corrupt(format!(
                "[run] format {} is not the format {CONFIG_FORMAT} this bha-server reads",
                config.run.format
            )));
        }
        if config.designer.kind() != config.run.algorithm {
            return Err(corrupt(format!(
                "[run] algorithm is {} but [designer] holds {} settings",
                config.run.algorithm,
                config.designer.kind()
            )));
        }
        if config.designer.population() != config.run.population {
            return Err(corrupt(format!(
                "[run] population is {} but the [designer] settings say {}",
                config.run.population,
                config.designer.population()
            )));
        }
        if config.morphologies.is_empty() {
            return Err(corrupt("no [[morphologies]] entry".into()));
        }
        Ok(config)
    }

    /// Checks that every setting given to continue the run agrees with this stored config.
    pub fn check_flags(&self, dir: &Path, flags: &RunFlags) -> Result<(), RunError> {
        fn check<T: PartialEq + Display>(
            dir: &Path,
            setting: RunSetting,
            stored: &T,
            given: Option<&T>,
        ) -> Result<(), RunError> {
            match given {
                Some(g) if g != stored => Err(RunError::Mismatch {
                    dir: dir.into(),
                    setting,
                    stored: stored.to_string(),
                    given: g.to_string(),
                }),
                _ => Ok(()),
            }
        }
        let r = &self.run;
        check(
            dir,
            RunSetting::Algorithm,
            &r.algorithm,
            flags.algorithm.as_ref(),
        )?;
        check(dir, RunSetting::Profile, &r.profile, flags.profile.as_ref())?;
        check(
            dir,
            RunSetting::Generations,
            &r.generations,
            flags.generations.as_ref(),
        )?;
        check(
            dir,
            RunSetting::Population,
            &r.population,
            flags.population.as_ref(),
        )?;
        check(dir, RunSetting::Seed, &r.seed, flags.seed.as_ref())?;
        if let Some(given) = &flags.morphologies {
            let stored_specs = self.specs();
            let given_specs = given
                .iter()
                .map(|(s, _)| s.as_str())
                .collect::<Vec<_>>()
                .join(" ");
            let same = given.len() == self.morphologies.len()
                && given
                    .iter()
                    .zip(&self.morphologies)
                    .all(|((_, hash), m)| *hash == m.sha256);
            if !same {
                return Err(RunError::Mismatch {
                    dir: dir.into(),
                    setting: RunSetting::Morphologies,
                    stored: stored_specs,
                    given: format!("{given_specs} (different contents)"),
                });
            }
        }
        Ok(())
    }

    /// The morphology specs, space separated (for messages).
    pub fn specs(&self) -> String {
        self.morphologies
            .iter()
            .map(|m| m.spec.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// `paper` or `physical`.
pub fn profile_name(p: Profile) -> String {
    p.name().into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::designer::{Budget, DesignerPreset};

    fn config(kind: AlgorithmKind) -> RunConfig {
        let bender = bha_sim::builtin::builtin("bender").unwrap();
        let designer = DesignerPreset::paper(kind)
            .plan(&Budget {
                generations: 5,
                simulation: &SimSettings::for_profile(Profile::Paper),
                morphologies: &[bender],
            })
            .unwrap();
        RunConfig {
            run: RunSection {
                format: CONFIG_FORMAT,
                bha_version: "0.1.0".into(),
                algorithm: kind,
                seed: 7,
                generations: 5,
                population: designer.population(),
                profile: Profile::Paper,
                extended_from: Vec::new(),
            },
            morphologies: vec![MorphologyRef {
                spec: "builtin:bender".into(),
                name: "bender".into(),
                sha256: "ab".repeat(32),
            }],
            simulation: SimSettings::for_profile(Profile::Paper),
            designer,
            provenance: None,
        }
    }

    #[test]
    fn every_designer_round_trips_through_toml_exactly() {
        for &kind in AlgorithmKind::ALL {
            let mut c = config(kind);
            let cmaes = match &mut c.designer {
                DesignerSettings::Cmaes(s) => Some(&mut s.cmaes),
                DesignerSettings::NeatCmaes(s) => Some(&mut s.cmaes),
                _ => None,
            };
            if let Some(cmaes) = cmaes {
                // Derived from a morphology when a run is planned; values that need the
                // shortest round-trip form, as σ₀ does.
                cmaes.lattice_cells = 1280;
                cmaes.cells = vec![3, 70, 1279];
                cmaes.sigma0_periods = 0.1 + 0.2;
            }
            let text = c.to_toml().unwrap();
            let back = RunConfig::from_toml(&text, Path::new("config.toml")).unwrap();
            assert_eq!(back, c, "{kind}:\n{text}");
            assert!(text.contains("[run]"), "{text}");
        }
    }

    #[test]
    fn malformed_configs_are_refused_with_the_file_name() {
        let path = Path::new("runs/x/config.toml");
        let err = RunConfig::from_toml("[run]\nseed = \"x\"", path)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("runs/x/config.toml:"), "{err}");
        let mut c = config(AlgorithmKind::Ga);
        c.run.algorithm = AlgorithmKind::Neat;
        let err = RunConfig::from_toml(&c.to_toml().unwrap(), path)
            .unwrap_err()
            .to_string();
        assert!(err.contains("[designer] holds ga settings"), "{err}");
    }

    #[test]
    fn flags_that_contradict_the_run_are_named() {
        let c = config(AlgorithmKind::Ga);
        let dir = Path::new("runs/x");
        assert!(c.check_flags(dir, &RunFlags::default()).is_ok());
        let same = RunFlags {
            seed: Some(7),
            algorithm: Some(AlgorithmKind::Ga),
            generations: Some(5),
            ..RunFlags::default()
        };
        assert!(c.check_flags(dir, &same).is_ok());
        let err = c
            .check_flags(
                dir,
                &RunFlags {
                    population: Some(3),
                    ..RunFlags::default()
                },
            )
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("population 3 does not match the run's population 50"),
            "{err}"
        );
        let err = c
            .check_flags(
                dir,
                &RunFlags {
                    profile: Some(Profile::Physical),
                    ..RunFlags::default()
                },
            )
            .unwrap_err()
            .to_string();
        assert!(err.contains("profile physical"), "{err}");
        let err = c
            .check_flags(
                dir,
                &RunFlags {
                    morphologies: Some(vec![("other.json".into(), "cd".repeat(32))]),
                    ..RunFlags::default()
                },
            )
            .unwrap_err()
            .to_string();
        assert!(err.contains("morphologies other.json"), "{err}");
        let ok = RunFlags {
            morphologies: Some(vec![("./bender.vxa".into(), "ab".repeat(32))]),
            ..RunFlags::default()
        };
        assert!(
            c.check_flags(dir, &ok).is_ok(),
            "same contents, other spelling"
        );
    }
}
