//! `bha-server experiment SPEC.toml`: validate the spec and the experiment directory (nothing
//! is written or started before), start the coordinator, run the selected trials several at a
//! time, then simulate the fittest controllers on the robustness set and write the report.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use bha_lab::experiment::ledger::{self, Invocation, InvocationEnding};
use bha_lab::experiment::progress::MatrixProgress;
use bha_lab::experiment::report::content::Content;
use bha_lab::experiment::report::{tables, write_report, RunFacts};
use bha_lab::experiment::results::collect;
use bha_lab::experiment::runner::{run_trials, MatrixEnding, RunOptions};
use bha_lab::experiment::{Experiment, ExperimentError, QuickSizes, Selector, Spec};
use bha_lab::input::spec_label;
use bha_lab::run::progress::Progress;
use bha_lab::run::RunError;
use bha_lab::Evaluator;
use bha_server::dashboard::{Board, RunInfo, TrialPlan as BoardTrial};
use bha_sim::Morphology;
use serde_json::json;

use crate::cli::{ExperimentArgs, Format};
use crate::serve::{Served, Workers};

/// Exit code of an experiment stopped by SIGINT/SIGTERM (128 + SIGINT), resumable.
const EXIT_INTERRUPTED: u8 = 130;

pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let workers = Workers::from_args(&args.workers)?;
    let dashboard = args.dashboard.settings()?;
    if args.trials_in_flight == Some(0) {
        anyhow::bail!("--trials-in-flight 0: at least one trial must run");
    }
    let mut spec = Spec::load(&args.spec)?;
    if args.quick {
        spec = spec.quick(QuickSizes::DEFAULT);
    }
    let only = args
        .only
        .iter()
        .map(|o| Selector::parse(o, &spec).with_context(|| format!("--only {o}")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(if args.quick {
            format!("{}-quick", spec.name)
        } else {
            spec.name.clone()
        })
    });
    let mut experiment = Experiment::prepare(spec, &out, args.resume, &only).map_err(with_flags)?;
    experiment.allow_engine_change = args.allow_engine_change;

    let mut progress = MatrixProgress::for_experiment(&experiment);
    let server_messages = Progress::observed("experiment", Arc::new(|_| {}));
    let served = Served::start(&workers, &server_messages)?;
    if let Some(settings) = &dashboard {
        let board = Arc::new(board_of(&experiment));
        served.serve_dashboard(
            settings,
            Arc::clone(&board),
            experiment.trials[0].config.simulation.clone(),
            &|m| progress.message(m),
        )?;
        progress = progress.watched(board);
    }
    let progress = Arc::new(progress);
    progress.message(&format!(
        "experiment {}: {} of {} trials selected, into {}",
        experiment.spec.name,
        experiment.selected.len(),
        experiment.trials.len(),
        out.display()
    ));
    let provenance = bha_lab::provenance::current();
    let continued_from_commit =
        ledger::commit_change(&ledger::read(&experiment.root)?, &provenance);
    if let Some(was) = &continued_from_commit {
        progress.message(&format!(
            "the study continues on commit {} (its last invocation ran at {was}); the ledger \
             records it",
            provenance.commit_label()
        ));
    }
    let options = RunOptions {
        max_in_flight: args.trials_in_flight,
    };
    let ending = run_trials(&experiment, &served.evaluator, &progress, options);
    progress.finish();
    let invocation = |ending: InvocationEnding, workers: usize| Invocation {
        ending,
        wall_seconds: started.elapsed().as_secs_f64(),
        workers,
        trials_selected: experiment.selected.len(),
        command: command.clone(),
        provenance: Some(provenance.clone()),
        continued_from_commit: continued_from_commit.clone(),
    };
    let ending = match ending {
        Ok(e) => e,
        Err(e) => {
            let workers = served.evaluator.workers();
            served.shutdown();
            record(&experiment, &invocation(InvocationEnding::Failed, workers));
            return Err(with_flags(e));
        }
    };
    if ending == MatrixEnding::Interrupted {
        let workers = served.evaluator.workers();
        served.shutdown();
        record(
            &experiment,
            &invocation(InvocationEnding::Interrupted, workers),
        );
        eprintln!(
            "interrupted; every trial keeps its last checkpoint: continue with \
             `bha-server experiment {} --out {}`",
            args.spec.display(),
            out.display()
        );
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    progress.message("simulating the fittest controllers on the robustness set");
    let results = collect(&experiment, &served.evaluator);
    let worker_count = served.evaluator.workers();
    served.shutdown();
    let this = invocation(
        if results.is_ok() {
            InvocationEnding::Complete
        } else {
            InvocationEnding::Failed
        },
        worker_count,
    );
    ledger::append(&experiment.root, &this)?;
    let results = results.map_err(with_flags)?;
    let facts = RunFacts {
        command,
        wall_seconds: this.wall_seconds,
        workers: worker_count,
        invocations: ledger::read(&experiment.root)?,
    };
    let content = write_report(&experiment, &results, &facts)?;
    report(&experiment, &content, &facts, args.format)?;
    Ok(ExitCode::SUCCESS)
}

/// The experiment's error, with the flags a user changes to get past it.
fn with_flags(err: ExperimentError) -> anyhow::Error {
    match err {
        ExperimentError::Differs { .. } => anyhow::anyhow!(
            "{err}: use the same spec (and --quick if it was used) to continue it, or choose \
             another --out"
        ),
        ExperimentError::Missing { .. } => anyhow::anyhow!("--resume {err}"),
        ExperimentError::Occupied { .. } => {
            anyhow::anyhow!("{err}; choose an empty or new --out")
        }
        ExperimentError::Trial { id, source } => match *source {
            RunError::EngineChange(e) => {
                super::engine_change_error(e).context(format!("trial {id}"))
            }
            source => ExperimentError::Trial {
                id,
                source: Box::new(source),
            }
            .into(),
        },
        other => other.into(),
    }
}

/// The dashboard's board of the selected trials.
fn board_of(experiment: &Experiment) -> Board {
    let spec = &experiment.spec;
    let info = RunInfo {
        command: "experiment".into(),
        name: spec.name.clone(),
        algorithms: spec.algorithms.iter().map(|a| a.kind).collect(),
        morphologies: spec
            .scenarios
            .iter()
            .map(|s| match s.morphologies.as_slice() {
                [one] => format!("{}: {}", s.name, spec_label(&one.spec)),
                several => format!("{} ({} morphologies)", s.name, several.len()),
            })
            .collect(),
        profile: spec.profile,
        seed: spec.base_seed,
        population: spec.population,
    };
    let drawn_on: Vec<Arc<Morphology>> = spec
        .scenarios
        .iter()
        .map(|s| {
            Arc::new(Morphology {
                name: spec_label(&s.morphologies[0].spec),
                ..s.morphologies[0].morphology.clone()
            })
        })
        .collect();
    let plans = experiment
        .selected
        .iter()
        .map(|&i| {
            let t = &experiment.trials[i];
            BoardTrial {
                label: t.label(),
                cell: t.id.cell.clone(),
                seed: t.seed,
                generations: t.planned_generations(),
                simulations_per_genome: t.weight(),
                morphology: Arc::clone(&drawn_on[t.scenario]),
            }
        })
        .collect();
    Board::new(info, plans)
}

/// Appends an interrupted or failed invocation to the ledger; a failure to do so is logged,
/// not raised, so that it cannot hide the reason the invocation ended.
fn record(experiment: &Experiment, invocation: &Invocation) {
    if let Err(e) = ledger::append(&experiment.root, invocation) {
        tracing::warn!("{e:#}");
    }
}

fn report(
    experiment: &Experiment,
    content: &Content,
    facts: &RunFacts,
    format: Format,
) -> anyhow::Result<()> {
    let report_dir = experiment.report_dir();
    let complete_cells = content.table2.len();
    match format {
        Format::Text => {
            println!(
                "experiment {}: {} complete cells, report in {}",
                experiment.spec.name,
                complete_cells,
                report_dir.display()
            );
            if !content.incomplete.is_empty() {
                let incomplete: Vec<String> =
                    content.incomplete.iter().map(ToString::to_string).collect();
                println!("not complete yet: {}", incomplete.join(", "));
            }
            print!("{}", tables::table2_md(content));
        }
        Format::Json => {
            let rows: Vec<_> = content
                .table2
                .iter()
                .map(|row| {
                    let s = &row.fitness;
                    json!({
                        "scenario": row.cell.scenario,
                        "algorithm": row.cell.algorithm,
                        "n": s.n,
                        "mean": s.mean,
                        "ci95": [s.ci.0, s.ci.1],
                        "paper": row.paper,
                    })
                })
                .collect();
            let object = json!({
                "name": experiment.spec.name,
                "out": experiment.root,
                "report": report_dir,
                "trials": experiment.trials.len(),
                "complete_cells": complete_cells,
                "incomplete_cells": content
                    .incomplete
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>(),
                "evaluations": content.evaluations,
                "wall_seconds": facts.wall_seconds,
                "wall_seconds_all_invocations": ledger::total_wall_seconds(&facts.invocations),
                "invocations": facts.invocations.len(),
                "workers": facts.workers,
                "table2": rows,
            });
            println!(
                "{}",
                serde_json::to_string(&object).context("serialise the summary")?
            );
        }
    }
    Ok(())
}
