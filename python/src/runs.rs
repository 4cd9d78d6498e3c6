//! Runs and studies from Python, through `bha_lab` as `bha-server evolve` and `experiment` drive
//! them (the same plan, session, directories and reports), evaluated on local threads
//! ([`LocalEvaluator`]) instead of the server's embedded workers; and the decoding of a run's
//! best genome onto any morphology (the run's own decoder, [`DesignerSettings::phase_offsets`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::Context;
use bha_eval::TaskGenome;
use bha_evo::ga::GaVariant;
use bha_lab::experiment::ledger::{self, Invocation, InvocationEnding};
use bha_lab::experiment::progress::{MatrixProgress, TrialObserver};
use bha_lab::experiment::report::{write_report, RunFacts};
use bha_lab::experiment::results::collect;
use bha_lab::experiment::runner::{run_trials, MatrixEnding, RunOptions};
use bha_lab::experiment::{Experiment, QuickSizes, Selector, Spec};
use bha_lab::input::{load_morphology, load_neat_config, read_text};
use bha_lab::run::config::{RunConfig, RunFlags};
use bha_lab::run::designer::{AlgorithmKind, Designer, DesignerSettings};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, DesignerOptions, RunParams, PAPER_GENERATIONS};
use bha_lab::run::progress::{GenerationObserver, GenerationProgress, Progress};
use bha_lab::run::session::{morphology_sha256, Ending, Session};
use bha_sim::Morphology;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guarded, input_error, value_error, BhaError, InterruptedRun};
use crate::evaluator::{interruptible, thread_count, LocalEvaluator};
use crate::problem::{designer_of, genome_from_json, paper_designer};
use crate::simulate::{morphology_of, profile_of};

/// The genome of a run's `best_genome.json` and the run's designer settings.
fn best_of(run_dir: &Path) -> anyhow::Result<(TaskGenome, DesignerSettings)> {
    // Only the two files are needed: a published run directory keeps no checkpoint.
    let config_path = run_dir.join("config.toml");
    let config = RunConfig::from_toml(&read_text(&config_path)?, &config_path)?;
    let genome_path = run_dir.join("best_genome.json");
    let text = read_text(&genome_path)?;
    let genome = genome_from_json(&text, config.designer.kind(), &config.designer)
        .with_context(|| genome_path.display().to_string())?;
    Ok((genome, config.designer))
}

/// The phase-offset field (flat, lattice order) that the best genome of the run in `run_dir`
/// gives on `morphology` (a `Morphology` or a spec): the run's own decoder, as its
/// `best_offsets.txt` was written, on any lattice.
#[pyfunction]
pub fn decode_best<'py>(
    py: Python<'py>,
    run_dir: PathBuf,
    morphology: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let morphology = morphology_of(py, morphology)?;
    let m = morphology.get().morphology();
    let values = guarded(|| {
        let (genome, designer) = best_of(&run_dir).map_err(input_error)?;
        designer
            .phase_offsets(&genome, m)
            .map_err(|e| value_error(format!("decode the best genome on {}: {e}", m.name)))
    })?;
    Ok(values.into_pyarray(py))
}

/// The phase-offset field a genome given as JSON (a `best_genome.json`, its `genome` field, or
/// a bare CPPN genome) gives on `morphology` under the paper's decoder of `encoding` ("neat",
/// "hyperneat" or "ga").
#[pyfunction]
#[pyo3(signature = (genome, morphology, encoding = "neat"))]
pub fn decode_genome<'py>(
    py: Python<'py>,
    genome: String,
    morphology: &Bound<'py, PyAny>,
    encoding: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let kind = designer_of(encoding)?;
    let morphology = morphology_of(py, morphology)?;
    let m = morphology.get().morphology();
    let values = guarded(|| {
        let designer = paper_designer(kind, std::slice::from_ref(m), bha_sim::Profile::Paper)
            .map_err(input_error)?;
        let genome = genome_from_json(&genome, kind, &designer).map_err(input_error)?;
        designer
            .phase_offsets(&genome, m)
            .map_err(|e| value_error(format!("decode the genome on {}: {e}", m.name)))
    })?;
    Ok(values.into_pyarray(py))
}

fn load_morphologies(specs: &[String]) -> anyhow::Result<Vec<Morphology>> {
    specs
        .iter()
        .map(|spec| {
            load_morphology(spec)
                .map(|loaded| loaded.morphology)
                .with_context(|| format!("--morphology {spec}"))
        })
        .collect()
}

/// `evolve`'s settings, as its flags.
struct EvolveSettings {
    morphology: Vec<String>,
    algorithm: Option<AlgorithmKind>,
    generations: Option<u32>,
    population: Option<usize>,
    seed: Option<u64>,
    profile: Option<bha_sim::Profile>,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    neat_config: Option<PathBuf>,
    neat_share: Option<f64>,
    sigma0: Option<f64>,
    ga_variant: Option<GaVariant>,
}

/// The session `bha-server evolve` would run with these flags (its `Plan::from_args`, minus
/// the workers and the dashboard): every check before anything is written.
fn session_of(s: EvolveSettings) -> anyhow::Result<Session> {
    if let Some(p) = s.population {
        anyhow::ensure!(
            p >= 2,
            "--population {p}: a population needs at least 2 genomes"
        );
    }
    anyhow::ensure!(
        s.generations != Some(0),
        "--generations 0: a run needs at least 1 generation"
    );
    if let Some(dir) = &s.resume {
        let morphologies = if s.morphology.is_empty() {
            None
        } else {
            Some(
                load_morphologies(&s.morphology)?
                    .iter()
                    .zip(&s.morphology)
                    .map(|(m, spec)| Ok((spec.clone(), morphology_sha256(m)?)))
                    .collect::<anyhow::Result<_>>()?,
            )
        };
        let flags = RunFlags {
            algorithm: s.algorithm,
            profile: s.profile,
            generations: None,
            population: s.population,
            seed: s.seed,
            morphologies,
            allow_engine_change: false,
        };
        let mut session = Session::open(RunDir::open(dir)?, &flags)?;
        if let Some(n) = s.generations {
            if session.check_extension(n)? {
                session.extend(n)?;
            }
        }
        return Ok(session);
    }
    let algorithm = s.algorithm.unwrap_or(AlgorithmKind::Neat);
    let seed = s.seed.unwrap_or(0);
    let specs = if s.morphology.is_empty() {
        vec!["builtin:bender".to_string()]
    } else {
        s.morphology.clone()
    };
    let morphologies = load_morphologies(&specs)?;
    let flag = |e: bha_lab::run::plan::OptionError| {
        anyhow::anyhow!("--{} {}", e.option.replace('_', "-"), e.problem)
    };
    let mut options = DesignerOptions {
        neat_config: None,
        neat_share: s.neat_share,
        sigma0: s.sigma0,
        ga_variant: s.ga_variant,
        substrate: None,
    };
    options.check(algorithm).map_err(flag)?;
    if let Some(path) = &s.neat_config {
        options.neat_config = Some(load_neat_config(path).context("--neat-config")?);
        options.check(algorithm).map_err(flag)?;
    }
    let params = RunParams {
        algorithm,
        seed,
        generations: s.generations.unwrap_or(PAPER_GENERATIONS),
        population: s.population,
        profile: s.profile.unwrap_or(bha_sim::Profile::Paper),
        environment: bha_sim::Environment::none(),
        options,
    };
    let config = plan_run(&params, &specs, &morphologies)?;
    let out = s
        .out
        .unwrap_or_else(|| PathBuf::from(format!("runs/{algorithm}-seed{seed}")));
    let dir = RunDir::create(&out)?;
    let designer = Designer::new(&config.designer, config.run.seed)?;
    Ok(Session::create(dir, config, morphologies, designer)?)
}

/// A generation as a dict for a Python callback (the columns of `generations.csv`).
fn generation_dict<'py>(
    py: Python<'py>,
    p: &GenerationProgress<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = p.row;
    let d = PyDict::new(py);
    d.set_item("generation", r.generation)?;
    d.set_item("total_generations", p.total_generations)?;
    d.set_item("best", r.best)?;
    d.set_item("mean", r.mean)?;
    d.set_item("median", r.median)?;
    d.set_item("std", r.std)?;
    d.set_item("best_so_far", r.best_so_far)?;
    d.set_item("species", r.species)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item("failed", r.failed)?;
    d.set_item("seconds", r.seconds)?;
    d.set_item("evaluations_per_second", p.evaluations_per_second)?;
    Ok(d)
}

/// `callback(generation)` for every finished generation, `generation` the dict of
/// [`generation_dict`] with the trial's label under "trial" when there is one (an
/// experiment's). The first exception it raises is kept in `failed` and sets `stop`, so the
/// run stops at its next checkpoint and the exception is re-raised.
fn calling(
    callback: &Py<PyAny>,
    stop: &Arc<AtomicBool>,
    failed: &Arc<Mutex<Option<PyErr>>>,
) -> impl Fn(Option<&str>, &GenerationProgress<'_>) + Send + Sync + 'static {
    let callback = Python::attach(|py| callback.clone_ref(py));
    let (stop, failed) = (Arc::clone(stop), Arc::clone(failed));
    move |trial, p| {
        Python::attach(|py| {
            let called = generation_dict(py, p).and_then(|d| {
                if let Some(label) = trial {
                    d.set_item("trial", label)?;
                }
                callback.call1(py, (d,)).map(drop)
            });
            if let Err(e) = called {
                failed.lock().expect("never poisoned").get_or_insert(e);
                stop.store(true, Ordering::Relaxed);
            }
        })
    }
}

fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Runs an evolution as `bha-server evolve` does, blocking, with the same settings (None: the
/// command line's default) and the same run directory. Progress: a bar (or one line per
/// generation) on stderr, or, with `callback`, a call `callback(generation: dict)` after each
/// generation instead (an exception in it stops the run at that checkpoint and is re-raised).
/// Ctrl-C stops at the last checkpoint and raises `bha.InterruptedRun`; continue with
/// `resume=DIR`. Evaluations run on `threads` local threads (None: every core). Returns the
/// run's summary (`summary.json`) as a dict.
#[pyfunction]
#[pyo3(signature = (morphology = None, algorithm = None, generations = None, population = None,
    seed = None, profile = None, out = None, resume = None, neat_config = None, neat_share = None,
    sigma0 = None, ga_variant = None, threads = None, callback = None))]
#[allow(clippy::too_many_arguments)]
pub fn evolve<'py>(
    py: Python<'py>,
    morphology: Option<Vec<String>>,
    algorithm: Option<&str>,
    generations: Option<u32>,
    population: Option<usize>,
    seed: Option<u64>,
    profile: Option<&str>,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    neat_config: Option<PathBuf>,
    neat_share: Option<f64>,
    sigma0: Option<f64>,
    ga_variant: Option<&str>,
    threads: Option<usize>,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let algorithm = algorithm
        .map(|a| {
            AlgorithmKind::from_name(a).ok_or_else(|| {
                value_error(format!(
                    "unknown algorithm {a:?} (expected neat, hyperneat, ga, cmaes or neat-cmaes)"
                ))
            })
        })
        .transpose()?;
    let settings = EvolveSettings {
        morphology: morphology.unwrap_or_default(),
        algorithm,
        generations,
        population,
        seed,
        profile: profile.map(profile_of).transpose()?,
        out,
        resume,
        neat_config,
        neat_share,
        sigma0,
        ga_variant: ga_variant
            .map(|v| v.parse::<GaVariant>().map_err(value_error))
            .transpose()?,
    };
    let threads = thread_count(threads)?;
    let mut session = py.detach(|| guarded(|| session_of(settings).map_err(input_error)))?;
    let callback_error: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
    let (ending, interrupted) = interruptible(py, |stop| {
        guarded(|| {
            let progress = match &callback {
                None => Progress::new(
                    session.planned_generations(),
                    session.checkpoint.generations_done,
                ),
                Some(callback) => {
                    let call = calling(callback, stop, &callback_error);
                    let observer: GenerationObserver = Arc::new(move |p| call(None, p));
                    Progress::observed("evolve", observer)
                }
            };
            if session.is_complete() {
                return Ok(Ending::Complete(Box::new(session.summary())));
            }
            session.write_derived().map_err(|e| input_error(e.into()))?;
            let evaluator = LocalEvaluator::new(threads, stop);
            let ending = session.run(&evaluator, &progress);
            progress.finish();
            ending.map_err(|e| BhaError::new_err(crate::errors::message(&e.into())))
        })
    });
    if let Some(e) = callback_error.lock().expect("never poisoned").take() {
        return Err(e);
    }
    match ending? {
        Ending::Complete(summary) => {
            let text = serde_json::to_string(&summary)
                .map_err(|e| BhaError::new_err(format!("serialise the summary: {e}")))?;
            json_to_py(py, &text)
        }
        Ending::Interrupted(done) => Err(InterruptedRun::new_err(format!(
            "interrupted after {done} complete generations{}; continue with \
             bha.evolve(resume={:?})",
            if interrupted { " (Ctrl-C)" } else { "" },
            session.dir.root().display().to_string()
        ))),
    }
}

/// Runs a study as `bha-server experiment SPEC` does, blocking: its trials (in parallel, at
/// most `trials_in_flight`), the robustness simulations, and the report (`report/` under
/// `out`, default `runs/NAME`). `quick=True` is `--quick`, `only` the `--only` selectors,
/// `resume=True` continues a stopped study. Ctrl-C stops every trial at its last checkpoint
/// and raises `bha.InterruptedRun`. Returns {"root", "report", "complete_cells", "trials"}.
#[pyfunction]
#[pyo3(signature = (spec, out = None, resume = false, quick = false, only = None, threads = None,
    trials_in_flight = None, callback = None))]
#[allow(clippy::too_many_arguments)]
pub fn experiment<'py>(
    py: Python<'py>,
    spec: PathBuf,
    out: Option<PathBuf>,
    resume: bool,
    quick: bool,
    only: Option<Vec<String>>,
    threads: Option<usize>,
    trials_in_flight: Option<usize>,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let started = Instant::now();
    let threads = thread_count(threads)?;
    if trials_in_flight == Some(0) {
        return Err(value_error(
            "--trials-in-flight 0: at least one trial must run",
        ));
    }
    let command = format!("python: bha.experiment({:?})", spec.display().to_string());
    let experiment = py.detach(|| {
        guarded(|| {
            let prepared = || -> anyhow::Result<Experiment> {
                let mut loaded = Spec::load(&spec)?;
                if quick {
                    loaded = loaded.quick(QuickSizes::DEFAULT);
                }
                let only = only
                    .unwrap_or_default()
                    .iter()
                    .map(|o| Selector::parse(o, &loaded).with_context(|| format!("only={o:?}")))
                    .collect::<anyhow::Result<Vec<_>>>()?;
                let root = out.clone().unwrap_or_else(|| {
                    PathBuf::from("runs").join(if quick {
                        format!("{}-quick", loaded.name)
                    } else {
                        loaded.name.clone()
                    })
                });
                Ok(Experiment::prepare(loaded, &root, resume, &only)?)
            };
            prepared().map_err(input_error)
        })
    })?;
    let callback_error: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
    let (ending, _) = interruptible(py, |stop| {
        guarded(|| {
            let mut progress = MatrixProgress::for_experiment(&experiment);
            if let Some(callback) = &callback {
                let call = calling(callback, stop, &callback_error);
                let observer: TrialObserver = Arc::new(move |trial, p| call(Some(trial), p));
                progress = progress.observed(observer);
            }
            let progress = Arc::new(progress);
            progress.message(&format!(
                "experiment {}: {} of {} trials selected, into {}",
                experiment.spec.name,
                experiment.selected.len(),
                experiment.trials.len(),
                experiment.root.display()
            ));
            let evaluator = LocalEvaluator::new(threads, stop);
            let options = RunOptions {
                max_in_flight: trials_in_flight,
            };
            fn fail<E: Into<anyhow::Error>>(e: E) -> PyErr {
                BhaError::new_err(crate::errors::message(&e.into()))
            }
            let provenance = bha_lab::provenance::current();
            let continued_from_commit = bha_lab::experiment::ledger::commit_change(
                &bha_lab::experiment::ledger::read(&experiment.root).map_err(fail)?,
                &provenance,
            );
            let invocation = |ending| Invocation {
                ending,
                wall_seconds: started.elapsed().as_secs_f64(),
                workers: threads,
                trials_selected: experiment.selected.len(),
                command: command.clone(),
                provenance: Some(provenance.clone()),
                continued_from_commit: continued_from_commit.clone(),
            };
            let ending = run_trials(&experiment, &evaluator, &progress, options);
            progress.finish();
            match ending {
                Err(e) => {
                    let _ = ledger::append(&experiment.root, &invocation(InvocationEnding::Failed));
                    return Err(fail(e));
                }
                Ok(MatrixEnding::Interrupted) => {
                    ledger::append(&experiment.root, &invocation(InvocationEnding::Interrupted))
                        .map_err(fail)?;
                    return Ok(None);
                }
                Ok(_) => {}
            }
            progress.message("simulating the fittest controllers on the robustness set");
            let results = collect(&experiment, &evaluator);
            let this = invocation(if results.is_ok() {
                InvocationEnding::Complete
            } else {
                InvocationEnding::Failed
            });
            ledger::append(&experiment.root, &this).map_err(fail)?;
            let results = results.map_err(fail)?;
            let facts = RunFacts {
                command: command.clone(),
                wall_seconds: this.wall_seconds,
                workers: threads,
                invocations: ledger::read(&experiment.root).map_err(fail)?,
            };
            let content = write_report(&experiment, &results, &facts).map_err(fail)?;
            Ok(Some(content.table2.len()))
        })
    });
    if let Some(e) = callback_error.lock().expect("never poisoned").take() {
        return Err(e);
    }
    match ending? {
        None => Err(InterruptedRun::new_err(format!(
            "interrupted; every trial keeps its last checkpoint: continue with \
             bha.experiment({:?}, out={:?}, resume=True)",
            spec.display().to_string(),
            experiment.root.display().to_string()
        ))),
        Some(cells) => {
            let d = PyDict::new(py);
            d.set_item("root", experiment.root.display().to_string())?;
            d.set_item("report", experiment.report_dir().display().to_string())?;
            d.set_item("complete_cells", cells)?;
            d.set_item("trials", experiment.selected.len())?;
            Ok(d)
        }
    }
}
