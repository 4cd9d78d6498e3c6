//! The trial matrix of an experiment directory: every (algorithm, scenario, trial) with its
//! seed, run directory and planned run config, and the checks that a directory may hold (or
//! already holds) this experiment. Nothing here writes, except [`Experiment::start`].
//!
//! ```text
//! DIR/experiment.toml                             the resolved spec (see `resolved`)
//! DIR/spec.toml                                   the spec file as given
//! DIR/trials/<algorithm>/<scenario>/trial-NN/     one ordinary run directory per trial
//! DIR/report/                                     tables, statistics, figures, report.md
//! ```

use std::path::{Path, PathBuf};

use super::cell::{CellId, TrialId};
use super::error::{Cause, ExperimentError};
use super::resolved::{ResolvedSpec, SpecChange};
use super::seed::trial_seed;
use super::spec::{Selector, Spec};
use crate::files::{write_atomic, FileError};
use crate::run::config::{RunConfig, RunFlags};
use crate::run::plan::{plan_run, RunParams};

/// One trial of the matrix.
#[derive(Clone, Debug)]
pub struct TrialPlan {
    /// Index of its algorithm in the spec.
    pub algorithm: usize,
    /// Index of its scenario in the spec.
    pub scenario: usize,
    /// Its cell and number; displayed `algorithm/scenario/trial-NN`, for messages.
    pub id: TrialId,
    /// Its seed ([`trial_seed`]).
    pub seed: u64,
    /// Its run directory.
    pub dir: PathBuf,
    /// The config its run gets.
    pub config: RunConfig,
}

impl TrialPlan {
    /// `algorithm/scenario/trial-NN`, for messages.
    pub fn label(&self) -> String {
        self.id.to_string()
    }

    /// The generations its run has ([`crate::run::designer::DesignerSettings::planned_generations`]).
    pub fn planned_generations(&self) -> u32 {
        self.config
            .designer
            .planned_generations(self.config.run.generations)
    }

    /// Simulations per genome (its scenario's morphologies): the weight of one of its
    /// generations in the experiment's estimate of the time left.
    pub fn weight(&self) -> u64 {
        self.config.morphologies.len() as u64
    }
}

/// An experiment ready to run in its directory.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The validated spec (after `--quick`).
    pub spec: Spec,
    /// Its resolved form (`experiment.toml`).
    pub resolved: ResolvedSpec,
    /// The experiment directory.
    pub root: PathBuf,
    /// Every trial of the matrix, algorithm-major, then scenario, then trial number.
    pub trials: Vec<TrialPlan>,
    /// Indices into `trials` of those this invocation runs (`--only`; all by default).
    pub selected: Vec<usize>,
    /// Whether `root` already held this experiment.
    pub existing: bool,
    /// Whether `root` held a smaller form of it (fewer trials, algorithms or scenarios):
    /// [`Experiment::start`] records the larger spec, and only the new trials run.
    pub grown: bool,
    /// `--allow-engine-change`: continue trials that another engine version started (false
    /// unless set after [`Experiment::prepare`]).
    pub allow_engine_change: bool,
}

/// `trial-NN`.
pub fn trial_dir_name(trial: u32) -> String {
    format!("trial-{trial:02}")
}

impl Experiment {
    /// Plans `spec` in `root`: every trial config is resolved and validated, and `root` is
    /// checked (empty or new; or holding this very experiment, which is continued, or a
    /// smaller form of it, which is grown: see [`ResolvedSpec::change_to`]). With
    /// `resume`, `root` must hold the experiment. `only` restricts the trials run (an empty
    /// list selects all). Writes nothing.
    pub fn prepare(
        spec: Spec,
        root: &Path,
        resume: bool,
        only: &[Selector],
    ) -> Result<Experiment, ExperimentError> {
        let resolved = ResolvedSpec::of(&spec);
        let stored_path = root.join("experiment.toml");
        let existing = stored_path.is_file();
        let mut grown = false;
        if existing {
            let text = std::fs::read_to_string(&stored_path)
                .map_err(FileError::at(&stored_path, "cannot read"))?;
            let stored = ResolvedSpec::from_toml(&text, &stored_path)?;
            match stored.change_to(&resolved) {
                SpecChange::Same => {}
                SpecChange::Grown => grown = true,
                SpecChange::Differs { key, was, now } => {
                    return Err(ExperimentError::Differs {
                        root: root.to_path_buf(),
                        spec: spec.path.clone(),
                        key,
                        was,
                        now,
                    })
                }
            }
        } else if resume {
            return Err(ExperimentError::Missing {
                root: root.to_path_buf(),
            });
        } else if root.exists() {
            let non_empty = !root.is_dir()
                || std::fs::read_dir(root)
                    .map_err(FileError::at(root, "cannot read the directory"))?
                    .next()
                    .is_some();
            if non_empty {
                return Err(ExperimentError::Occupied {
                    root: root.to_path_buf(),
                });
            }
        }

        let mut trials = Vec::new();
        for (a, algorithm) in spec.algorithms.iter().enumerate() {
            for (s, scenario) in spec.scenarios.iter().enumerate() {
                let specs: Vec<String> = scenario
                    .morphologies
                    .iter()
                    .map(|m| m.resolved.clone())
                    .collect();
                let morphologies: Vec<_> = scenario
                    .morphologies
                    .iter()
                    .map(|m| m.morphology.clone())
                    .collect();
                let cell = CellId::new(algorithm.kind, scenario.name.as_str());
                for trial in 0..spec.trials {
                    let name = algorithm.kind.to_string();
                    let seed = trial_seed(spec.base_seed, &name, &scenario.seed_name, trial);
                    let mut options = algorithm.options.clone();
                    if let Some(substrate) = &scenario.substrate {
                        options.substrate = Some(substrate.clone());
                    }
                    let params = RunParams {
                        algorithm: algorithm.kind,
                        seed,
                        generations: spec.generations,
                        population: Some(spec.population),
                        profile: spec.profile,
                        environment: spec.environment,
                        options,
                    };
                    let refused = |e: Cause| ExperimentError::Plan {
                        spec: spec.path.clone(),
                        algorithm: algorithm.kind,
                        scenario: scenario.name.clone(),
                        source: e,
                    };
                    let config =
                        plan_run(&params, &specs, &morphologies).map_err(|e| refused(e.into()))?;
                    config.to_toml().map_err(|e| refused(e.into()))?;
                    trials.push(TrialPlan {
                        algorithm: a,
                        scenario: s,
                        id: cell.trial(trial),
                        seed,
                        dir: root
                            .join("trials")
                            .join(&name)
                            .join(&scenario.name)
                            .join(trial_dir_name(trial)),
                        config,
                    });
                }
            }
        }
        let selected = trials
            .iter()
            .enumerate()
            .filter(|(_, t)| {
                only.is_empty()
                    || only.iter().any(|o| {
                        o.matches(
                            &t.id.cell.algorithm.to_string(),
                            t.id.cell.scenario.as_str(),
                        )
                    })
            })
            .map(|(i, _)| i)
            .collect();
        Ok(Experiment {
            spec,
            resolved,
            root: root.to_path_buf(),
            trials,
            selected,
            existing,
            grown,
            allow_engine_change: false,
        })
    }

    /// Writes `experiment.toml` and `spec.toml` into a new experiment directory, or over a
    /// grown one's (nothing when it already holds the experiment).
    pub fn start(&self) -> Result<(), ExperimentError> {
        if self.existing && !self.grown {
            return Ok(());
        }
        std::fs::create_dir_all(&self.root).map_err(FileError::at(&self.root, "cannot create"))?;
        write_atomic(&self.root.join("spec.toml"), self.spec.text.as_bytes())?;
        // experiment.toml goes last: a directory with it is an experiment. It records the
        // code and machine that started (or grew) the study.
        let mut resolved = self.resolved.clone();
        resolved.provenance = Some(crate::provenance::current());
        write_atomic(
            &self.root.join("experiment.toml"),
            resolved.to_toml()?.as_bytes(),
        )?;
        Ok(())
    }

    /// The report directory.
    pub fn report_dir(&self) -> PathBuf {
        self.root.join("report")
    }

    /// The flags a trial's stored run must agree with when it is continued.
    pub fn flags(&self, trial: &TrialPlan) -> RunFlags {
        let r = &trial.config.run;
        RunFlags {
            algorithm: Some(r.algorithm),
            profile: Some(r.profile),
            generations: Some(r.generations),
            population: Some(r.population),
            seed: Some(r.seed),
            morphologies: Some(
                trial
                    .config
                    .morphologies
                    .iter()
                    .map(|m| (m.spec.clone(), m.sha256.clone()))
                    .collect(),
            ),
            allow_engine_change: self.allow_engine_change,
        }
    }
}
