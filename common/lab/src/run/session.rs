//! One session of a run: from a fresh start or a checkpoint to the last generation (or an
//! interruption). Asks the designer for genomes, has the coordinator evaluate them, tells the
//! designer, and writes the checkpoint and the derived files after every generation.

use std::sync::Arc;
use std::time::Instant;

use bha_eval::{EvalContext, TaskOutcome};
use bha_evo::Evaluation;
use bha_sim::Morphology;

use super::checkpoint::{sha256_hex, Checkpoint, CHECKPOINT_FORMAT};
use super::config::{profile_name, RunConfig, RunFlags};
use super::designer::{Designer, DesignerState};
use super::dir::RunDir;
use super::history::{render_csv, GenerationRow};
use super::progress::{GenerationProgress, Progress};
use super::summary::Summary;
use super::watch::BestController;
use super::{best, pictures, RunError};
use crate::evaluator::{Evaluator, EvaluatorError};
use crate::files::{write_atomic, SerialiseError};

/// A run ready to evaluate its next generation: its directory, resolved config, morphologies
/// and last checkpoint, whose designer runs with the config's designer settings.
pub struct Session {
    /// The run directory.
    pub dir: RunDir,
    /// The resolved config (as in `config.toml`).
    pub config: RunConfig,
    /// The morphologies, in config order.
    pub morphologies: Vec<Morphology>,
    /// The state after the last completed generation.
    pub checkpoint: Checkpoint<Designer>,
}

/// Why a run cannot be extended to `generations`.
#[derive(Debug, thiserror::Error)]
#[error("generations {generations}: {reason}")]
pub struct ExtendError {
    /// The generations asked for.
    pub generations: u32,
    /// Why not.
    pub reason: String,
}

/// How a session ended.
pub enum Ending {
    /// Every generation is evaluated.
    Complete(Box<Summary>),
    /// Interrupted (SIGINT/SIGTERM) after this many completed generations.
    Interrupted(u32),
}

impl Session {
    /// Starts a new run in an empty `dir`: writes the config, the morphologies and the
    /// checkpoint of generation 0 before anything is evaluated.
    pub fn create(
        dir: RunDir,
        config: RunConfig,
        morphologies: Vec<Morphology>,
        designer: Designer,
    ) -> Result<Self, RunError> {
        let config_text = config.to_toml()?;
        let morph_text =
            serde_json::to_string(&morphologies).map_err(SerialiseError::of("the morphologies"))?;
        write_atomic(&dir.morphologies(), morph_text.as_bytes())?;
        let checkpoint = Checkpoint {
            format: CHECKPOINT_FORMAT,
            config_sha256: sha256_hex(config_text.as_bytes()),
            generations_done: 0,
            history: Vec::new(),
            best_generation: None,
            evaluations: 0,
            failed: 0,
            seconds: 0.0,
            reached_threshold: false,
            designer,
        };
        checkpoint.save(&dir.checkpoint())?;
        write_atomic(&dir.generations_csv(), render_csv(&[]).as_bytes())?;
        // The config goes last: a directory with a config.toml is a complete, resumable run.
        write_atomic(&dir.config(), config_text.as_bytes())?;
        Ok(Self {
            dir,
            config,
            morphologies,
            checkpoint,
        })
    }

    /// Opens a stopped run for `--resume`: reads its config, morphologies and checkpoint, and
    /// refuses an edited config, changed morphologies, or `flags` that contradict the run.
    /// Writes nothing: call [`Session::write_derived`] once every other check has passed.
    pub fn open(dir: RunDir, flags: &RunFlags) -> Result<Self, RunError> {
        let config_path = dir.config();
        let config_text = std::fs::read_to_string(&config_path).map_err(|source| RunError::Io {
            path: config_path.clone(),
            source,
        })?;
        let config = RunConfig::from_toml(&config_text, &config_path)?;
        config.check_flags(dir.root(), flags)?;
        if let Some(stored) = &config.provenance {
            crate::provenance::check_engine(
                stored,
                flags.allow_engine_change,
                &format!("the run in {}", dir.root().display()),
            )?;
        }
        let stored: Checkpoint<DesignerState> = Checkpoint::load(&dir.checkpoint())?;
        // The checkpoint holds the hash of the config the run started with; an extended run's
        // config is that one with `generations` raised and the old values listed.
        let started_with = match config.run.extended_from.first() {
            None => config_text.clone(),
            Some(&first) => {
                let mut original = config.clone();
                original.run.generations = first;
                original.run.extended_from.clear();
                original.to_toml()?
            }
        };
        if stored.config_sha256 != sha256_hex(started_with.as_bytes()) {
            return Err(RunError::Corrupt {
                path: config_path,
                problem: "changed since the run started (its SHA-256 differs from the \
                          checkpoint's); restore it or start a new run"
                    .into(),
            });
        }
        let morph_path = dir.morphologies();
        let morph_text = std::fs::read_to_string(&morph_path).map_err(|source| RunError::Io {
            path: morph_path.clone(),
            source,
        })?;
        let morphologies: Vec<Morphology> =
            serde_json::from_str(&morph_text).map_err(|e| RunError::Corrupt {
                path: morph_path.clone(),
                problem: e.to_string(),
            })?;
        let hashes_match = morphologies.len() == config.morphologies.len()
            && morphologies
                .iter()
                .zip(&config.morphologies)
                .all(|(m, r)| morphology_sha256(m).is_ok_and(|h| h == r.sha256));
        if !hashes_match {
            return Err(RunError::Corrupt {
                path: morph_path,
                problem: "does not match the [[morphologies]] hashes of config.toml".into(),
            });
        }
        // A run that stopped at the fitness threshold holds its last generation, unbred (and
        // has completed one at least: a checkpoint that says otherwise is corrupt).
        let bred = stored
            .generations_done
            .checked_sub(u32::from(stored.reached_threshold));
        if stored.designer.kind() != config.run.algorithm
            || bred != Some(stored.designer.generation())
        {
            return Err(RunError::Corrupt {
                path: dir.checkpoint(),
                problem: format!(
                    "holds a {} designer at generation {} after {} completed generations of a {} run",
                    stored.designer.kind(),
                    stored.designer.generation(),
                    stored.generations_done,
                    config.run.algorithm
                ),
            });
        }
        let checkpoint = stored
            .try_map(|state| config.designer.resume(state))
            .map_err(|problem| RunError::Corrupt {
                path: dir.checkpoint(),
                problem,
            })?;
        let budget = config.designer.budget(config.run.generations);
        if config.run.algorithm.is_budgeted() && checkpoint.evaluations > budget {
            return Err(RunError::Corrupt {
                path: dir.checkpoint(),
                problem: format!(
                    "{} evaluations done, more than the run's budget of {budget}",
                    checkpoint.evaluations
                ),
            });
        }
        if !config.run.algorithm.is_budgeted()
            && checkpoint.generations_done > config.run.generations
        {
            return Err(RunError::Corrupt {
                path: dir.checkpoint(),
                problem: format!(
                    "{} generations done, more than the run's {}",
                    checkpoint.generations_done, config.run.generations
                ),
            });
        }
        Ok(Self {
            dir,
            config,
            morphologies,
            checkpoint,
        })
    }

    /// Whether every generation has been evaluated (for CMA-ES and NEAT → CMA-ES: the budget
    /// of evaluations is spent), or the fitness threshold was met.
    pub fn is_complete(&self) -> bool {
        self.checkpoint.reached_threshold
            || self.checkpoint.designer.finished(
                self.checkpoint.generations_done,
                self.config.run.generations,
            )
    }

    /// The generations the whole run will have (more than `generations` for CMA-ES, whose
    /// generations are smaller than the run's population).
    pub fn planned_generations(&self) -> u32 {
        self.checkpoint
            .designer
            .planned_generations(self.config.run.generations)
    }

    /// Rewrites the files derived from the checkpoint (a run killed between writing the
    /// checkpoint and these files is consistent again).
    pub fn write_derived(&self) -> Result<(), RunError> {
        write_atomic(
            &self.dir.generations_csv(),
            render_csv(&self.checkpoint.history).as_bytes(),
        )?;
        best::write_best(self)?;
        Ok(())
    }

    /// Evaluates the remaining generations with `evaluator`, reporting to `progress`. Stops
    /// early, keeping the last checkpoint, when the evaluator reports
    /// [`EvaluatorError::Interrupted`].
    pub fn run(
        &mut self,
        evaluator: &dyn Evaluator,
        progress: &Progress,
    ) -> Result<Ending, RunError> {
        let context_for = |spec| {
            Arc::new(EvalContext::simulation(
                self.morphologies.clone(),
                self.config.simulation.clone(),
                spec,
            ))
        };
        let mut spec = self.checkpoint.designer.controller_spec();
        let mut context = context_for(spec.clone());
        while !self.is_complete() {
            let start = Instant::now();
            // NEAT → CMA-ES changes its genome kind (CPPNs, then phase fields) once.
            let now = self.checkpoint.designer.controller_spec();
            if now != spec {
                spec = now;
                context = context_for(spec.clone());
            }
            let genomes = self.checkpoint.designer.genomes();
            let count = genomes.len();
            let outcomes = match evaluator.evaluate(&context, genomes, &|p| {
                progress.tasks(p.finished, p.total, p.workers)
            }) {
                Ok(outcomes) => outcomes,
                Err(EvaluatorError::Interrupted) => {
                    return Ok(Ending::Interrupted(self.checkpoint.generations_done));
                }
                Err(e) => return Err(RunError::Evaluate(e)),
            };
            if outcomes.len() != count {
                return Err(RunError::Outcomes {
                    outcomes: outcomes.len(),
                    genomes: count,
                });
            }
            let nan_outputs: u64 = outcomes.iter().map(TaskOutcome::nan_outputs).sum();
            if nan_outputs > 0 {
                progress.message(&format!(
                    "generation {}: {nan_outputs} controller output(s) were NaN and got phase \
                     offset 0",
                    self.checkpoint.generations_done + 1
                ));
            }
            let evaluations: Vec<Evaluation> = outcomes.into_iter().map(|o| o.evaluation).collect();
            let mut failures = evaluations.iter().filter_map(|e| match e {
                Evaluation::Failed { reason } => Some(reason),
                Evaluation::Fitness(_) => None,
            });
            if let Some(first) = failures.next() {
                progress.message(&format!(
                    "generation {}: {} failed evaluation(s), the first: {first}",
                    self.checkpoint.generations_done + 1,
                    1 + failures.count()
                ));
            }
            let previous_best = self.checkpoint.designer.best_fitness();
            let told = self.checkpoint.designer.tell(
                &evaluations,
                &self.morphologies,
                self.config.run.seed,
            )?;
            let report = told.report;
            let best_now = self.checkpoint.designer.best_fitness();
            let improved = match (previous_best, best_now) {
                (None, Some(_)) => true,
                (Some(p), Some(b)) => b > p,
                _ => false,
            };
            if improved {
                self.checkpoint.best_generation = Some(report.generation);
            }
            let seconds = start.elapsed().as_secs_f64();
            let row = GenerationRow::new(&report, best_now, seconds);
            let c = &mut self.checkpoint;
            c.generations_done += 1;
            c.evaluations += report.evaluations as u64;
            c.failed += report.failed as u64;
            c.seconds += seconds;
            c.reached_threshold = told.reached_threshold;
            c.history.push(row.clone());
            c.save(&self.dir.checkpoint())?;
            write_atomic(
                &self.dir.generations_csv(),
                render_csv(&self.checkpoint.history).as_bytes(),
            )?;
            if improved {
                best::write_best(self)?;
            }
            let watched_best = if improved && progress.is_watched() {
                self.best_controller()?
            } else {
                None
            };
            progress.generation(&GenerationProgress {
                row: &row,
                total_generations: self.planned_generations(),
                evaluations_per_second: count as f64 / seconds.max(1e-9),
                workers: evaluator.workers(),
                best: watched_best.as_ref(),
            });
            if told.reached_threshold {
                progress.message(&format!(
                    "generation {}: the fitness threshold of the NEAT config is met; the run \
                     ends here, as neat-python's does",
                    self.checkpoint.generations_done
                ));
            }
        }
        let summary = self.summary();
        let text =
            serde_json::to_string_pretty(&summary).map_err(SerialiseError::of("the summary"))?;
        write_atomic(&self.dir.summary(), text.as_bytes())?;
        super::pictures::write_pictures(self)?;
        Ok(Ending::Complete(Box::new(summary)))
    }

    /// The fittest controller so far, with its phase offsets on the first morphology (`None`
    /// until a genome succeeded).
    pub fn best_controller(&self) -> Result<Option<BestController>, RunError> {
        let Some((genome, fitness)) = self.checkpoint.designer.best() else {
            return Ok(None);
        };
        let offsets = pictures::best_offsets(self, &genome, &self.morphologies[0])?;
        Ok(Some(BestController {
            genome,
            fitness,
            generation: self.checkpoint.best_generation.unwrap_or(0),
            offsets,
        }))
    }

    /// The summary of the run so far.
    pub fn summary(&self) -> Summary {
        let c = &self.checkpoint;
        Summary {
            algorithm: self.config.run.algorithm.to_string(),
            profile: profile_name(self.config.run.profile),
            seed: self.config.run.seed,
            best_fitness_voxels: c.designer.best_fitness(),
            best_generation: c.best_generation,
            generations: c.generations_done,
            population: self.config.run.population,
            evaluations: c.evaluations,
            failed: c.failed,
            seconds: c.seconds,
            evaluations_per_second: if c.seconds > 0.0 {
                c.evaluations as f64 / c.seconds
            } else {
                0.0
            },
            out: self.dir.root().to_path_buf(),
            reached_threshold: c.reached_threshold,
            extended_from: self.config.run.extended_from.clone(),
            provenance: Some(crate::provenance::current()),
        }
    }

    /// Whether the run can be extended to `generations` (`evolve --resume DIR --generations N`):
    /// `Ok(false)` when it has that many already (nothing to do), `Ok(true)` when it can, an
    /// error naming the reason when it cannot. Checks only; [`Session::extend`] writes.
    pub fn check_extension(&self, generations: u32) -> Result<bool, ExtendError> {
        let stored = self.config.run.generations;
        let dir = self.dir.root().display();
        let refuse = |reason: String| {
            Err(ExtendError {
                generations,
                reason,
            })
        };
        if generations == stored {
            return Ok(false);
        }
        if generations < stored {
            return refuse(format!(
                "the run in {dir} has {stored}; a run can be extended, not shortened"
            ));
        }
        if self.config.run.algorithm.is_budgeted() {
            return refuse(format!(
                "a {} run cannot be extended: its budget of evaluations (generations x \
                 population) sets its schedule from the start (CMA-ES's step size and \
                 restarts, NEAT -> CMA-ES's switch point), so a larger budget is another run; \
                 start a new one with {generations} generations",
                self.config.run.algorithm
            ));
        }
        if self.checkpoint.reached_threshold {
            return refuse(format!(
                "the run in {dir} stopped at the NEAT config's fitness threshold; a longer run \
                 stops there too"
            ));
        }
        Ok(true)
    }

    /// Extends the run to `generations` (after [`Session::check_extension`] said it can):
    /// `config.toml` records it (`generations`, and the old value in `extended_from`). The
    /// designer's state after generation k does not depend on how many generations the run
    /// has, so the extended run is bit-identical to one started with `generations`.
    pub fn extend(&mut self, generations: u32) -> Result<(), RunError> {
        if !self.check_extension(generations)? {
            return Ok(());
        }
        let run = &mut self.config.run;
        run.extended_from.push(run.generations);
        run.generations = generations;
        write_atomic(&self.dir.config(), self.config.to_toml()?.as_bytes())?;
        Ok(())
    }
}

/// SHA-256 of a morphology's JSON form: what `config.toml` records to recognise it.
pub fn morphology_sha256(morphology: &Morphology) -> Result<String, SerialiseError> {
    let json = serde_json::to_string(morphology).map_err(SerialiseError::of(format!(
        "morphology {} for its hash",
        morphology.name
    )))?;
    Ok(sha256_hex(json.as_bytes()))
}
