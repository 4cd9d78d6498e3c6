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

use anyhow::{bail, Context};

use super::resolved::{ResolvedSpec, SpecChange};
use super::seed::trial_seed;
use super::spec::{Selector, Spec};
use crate::files::write_atomic;
use crate::run::config::{RunConfig, RunFlags};
use crate::run::plan::{plan_run, RunParams};

/// One trial of the matrix.
#[derive(Clone, Debug)]
pub struct TrialPlan {
    /// Index of its algorithm in the spec.
    pub algorithm: usize,
    /// Index of its scenario in the spec.
    pub scenario: usize,
    /// Trial number, from 0.
    pub trial: u32,
    /// Its seed ([`trial_seed`]).
    pub seed: u64,
    /// Its run directory.
    pub dir: PathBuf,
    /// The config its run gets.
    pub config: RunConfig,
    /// `algorithm/scenario/trial-NN`, for messages.
    pub label: String,
}

impl TrialPlan {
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
    ) -> anyhow::Result<Experiment> {
        let resolved = ResolvedSpec::of(&spec);
        let stored_path = root.join("experiment.toml");
        let existing = stored_path.is_file();
        let mut grown = false;
        if existing {
            let text = std::fs::read_to_string(&stored_path)
                .with_context(|| format!("{}", stored_path.display()))?;
            let stored = ResolvedSpec::from_toml(&text, &stored_path)?;
            match stored.change_to(&resolved) {
                SpecChange::Same => {}
                SpecChange::Grown => grown = true,
                SpecChange::Differs { key, was, now } => bail!(
                    "{}: the experiment there was started with a different spec: key `{key}` \
                     is {was} there but {now} in {}{}; a study may grow (more trials, \
                     algorithms or scenarios added) but not otherwise change: use the same \
                     spec (and --quick if it was used) to continue it, or choose another --out",
                    root.display(),
                    spec.path.display(),
                    if key.ends_with("sha256") {
                        " (a file's contents changed)"
                    } else {
                        ""
                    }
                ),
            }
        } else if resume {
            bail!(
                "--resume {}: no experiment there (experiment.toml is missing)",
                root.display()
            );
        } else if root.exists() {
            let non_empty = !root.is_dir()
                || std::fs::read_dir(root)
                    .with_context(|| format!("{}", root.display()))?
                    .next()
                    .is_some();
            if non_empty {
                bail!(
                    "{}: is not empty and holds no experiment; choose an empty or new --out",
                    root.display()
                );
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
                for trial in 0..spec.trials {
                    let name = algorithm.kind.to_string();
                    let seed = trial_seed(spec.base_seed, &name, &scenario.name, trial);
                    let params = RunParams {
                        algorithm: algorithm.kind,
                        seed,
                        generations: spec.generations,
                        population: Some(spec.population),
                        profile: spec.profile,
                        options: algorithm.options.clone(),
                    };
                    let config = plan_run(&params, &specs, &morphologies).with_context(|| {
                        format!(
                            "{}: algorithm {name} on scenario {}",
                            spec.path.display(),
                            scenario.name
                        )
                    })?;
                    config.to_toml()?;
                    let dir_name = trial_dir_name(trial);
                    trials.push(TrialPlan {
                        algorithm: a,
                        scenario: s,
                        trial,
                        seed,
                        dir: root
                            .join("trials")
                            .join(&name)
                            .join(&scenario.name)
                            .join(&dir_name),
                        config,
                        label: format!("{name}/{}/{dir_name}", scenario.name),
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
                            &spec.algorithms[t.algorithm].kind.to_string(),
                            &spec.scenarios[t.scenario].name,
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
    pub fn start(&self) -> anyhow::Result<()> {
        if self.existing && !self.grown {
            return Ok(());
        }
        std::fs::create_dir_all(&self.root)
            .with_context(|| format!("{}: cannot create", self.root.display()))?;
        write_atomic(&self.root.join("spec.toml"), self.spec.text.as_bytes())?;
        // experiment.toml goes last: a directory with it is an experiment. It records the
        // code and machine that started (or grew) the study.
        let mut resolved = self.resolved.clone();
        resolved.provenance = Some(crate::provenance::current());
        write_atomic(
            &self.root.join("experiment.toml"),
            resolved.to_toml()?.as_bytes(),
        )
    }

    /// The report directory.
    pub fn report_dir(&self) -> PathBuf {
        self.root.join("report")
    }

    /// The algorithm name of a trial.
    pub fn algorithm_name(&self, trial: &TrialPlan) -> String {
        self.spec.algorithms[trial.algorithm].kind.to_string()
    }

    /// The scenario name of a trial.
    pub fn scenario_name(&self, trial: &TrialPlan) -> &str {
        &self.spec.scenarios[trial.scenario].name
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
