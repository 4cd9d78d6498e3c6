//! `bha-server morphology search`: parse (clap, in `cli.rs`) → validate into a new or resumed
//! [`SearchState`] (nothing is written when a flag or file is refused) → serve the coordinator
//! → run the search generation by generation → report the kept designs.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use bha_evo::Evaluation;
use bha_lab::input;
use bha_lab::morphology_search::config::design_neat;
use bha_lab::morphology_search::distinct::Reference;
use bha_lab::morphology_search::files::SearchDirError;
use bha_lab::morphology_search::{driver, SearchConfig, SearchError, SearchState};
use bha_lab::EvaluatorError;
use bha_sim::formats::paper_json::PAPER_DIMS;
use bha_sim::SimSettings;
use serde_json::json;

use crate::cli::{Format, MorphologySearchArgs};
use crate::serve::{Served, Workers};

/// Exit code of a search stopped by SIGINT/SIGTERM (128 + SIGINT), resumable.
const EXIT_INTERRUPTED: u8 = 130;

pub fn run(args: MorphologySearchArgs) -> anyhow::Result<ExitCode> {
    let workers = Workers::from_args(&args.workers)?;
    let (dir, mut state) = match &args.resume {
        Some(dir) => {
            refuse_settings_on_resume(&args)?;
            let state = driver::resume(dir).map_err(|e| with_flag(e, "--resume", dir))?;
            (dir.clone(), state)
        }
        None => {
            let config = config_from_args(&args)?;
            let dir = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/morphology-seed{}", config.seed)));
            let state = driver::start(&dir, config).map_err(|e| with_flag(e, "--out", &dir))?;
            (dir, state)
        }
    };
    let progress = driver::progress_for(&state);
    if state.is_complete() {
        progress.message(&format!(
            "{}: the search is already complete",
            dir.display()
        ));
    } else {
        if !state.history.is_empty() {
            progress.message(&format!(
                "resuming {} after generation {} of {}",
                dir.display(),
                state.history.len(),
                state.config.generations
            ));
        }
        let served = Served::start(&workers, &progress)?;
        let outcome = driver::run(&dir, &mut state, &served.evaluator, &progress);
        progress.finish();
        served.shutdown();
        if let Err(err) = outcome {
            if let SearchDirError::Search(SearchError::Evaluator(EvaluatorError::Interrupted)) =
                &err
            {
                eprintln!(
                    "interrupted after {} complete generations; continue with \
                     `bha-server morphology search --resume {}`",
                    state.history.len(),
                    dir.display()
                );
                return Ok(ExitCode::from(EXIT_INTERRUPTED));
            }
            return Err(err.into());
        }
    }
    report(&dir, &state, args.format)?;
    Ok(ExitCode::SUCCESS)
}

/// The search directory's error, with the flag that named the directory (`--out`, `--resume`).
fn with_flag(err: SearchDirError, flag: &str, dir: &std::path::Path) -> anyhow::Error {
    match err {
        SearchDirError::NotEmpty { .. } => anyhow::anyhow!(
            "{flag} {err}; continue a stopped search with --resume {}",
            dir.display()
        ),
        SearchDirError::Missing { .. } => anyhow::anyhow!("{flag} {err}"),
        other => other.into(),
    }
}

/// A resumed search keeps its stored settings: a search-defining flag is an error naming it.
fn refuse_settings_on_resume(args: &MorphologySearchArgs) -> anyhow::Result<()> {
    let given = [
        ("--seed", args.seed.is_some()),
        ("--generations", args.generations.is_some()),
        ("--population", args.population.is_some()),
        ("--profile", args.profile.is_some()),
        ("--phase", args.phase.is_some()),
        ("--min-voxels", args.min_voxels.is_some()),
        ("--max-voxels", args.max_voxels.is_some()),
        ("--keep", args.keep.is_some()),
        ("--min-difference", args.min_difference.is_some()),
        ("--distinct-from", !args.distinct_from.is_empty()),
        ("--name-prefix", args.name_prefix.is_some()),
        ("--first-index", args.first_index.is_some()),
    ];
    if let Some((flag, _)) = given.iter().find(|(_, given)| *given) {
        bail!(
            "{flag}: a resumed search keeps the settings stored in its checkpoint; drop the flag"
        );
    }
    Ok(())
}

fn config_from_args(args: &MorphologySearchArgs) -> anyhow::Result<SearchConfig> {
    let mut config = SearchConfig::new(args.seed.unwrap_or(0));
    if let Some(g) = args.generations {
        if g == 0 {
            bail!("--generations 0: a search needs at least 1 generation");
        }
        config.generations = g;
    }
    if let Some(p) = args.population {
        if p < 2 {
            bail!("--population {p}: a population needs at least 2 genomes");
        }
        config.neat = design_neat(p as usize);
    }
    if let Some(profile) = args.profile {
        config.settings = SimSettings::for_profile(profile);
    }
    if let Some(phase) = args.phase {
        if !phase.is_finite() {
            bail!("--phase {phase}: not a finite number");
        }
        config.phase = phase;
    }
    if let Some(min) = args.min_voxels {
        config.constraints.min_voxels = min;
    }
    if let Some(max) = args.max_voxels {
        config.constraints.max_voxels = max;
    }
    config
        .constraints
        .validate()
        .map_err(|e| anyhow::anyhow!("--min-voxels/--max-voxels: {e}"))?;
    if let Some(keep) = args.keep {
        if keep == 0 {
            bail!("--keep 0: keep at least 1 design");
        }
        config.keep = keep;
    }
    if let Some(d) = args.min_difference {
        if !(0.0..=1.0).contains(&d) {
            bail!("--min-difference {d}: not a fraction in [0, 1]");
        }
        config.min_difference = d;
    }
    if let Some(prefix) = &args.name_prefix {
        if prefix.is_empty()
            || !prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-".contains(c))
        {
            bail!("--name-prefix {prefix:?}: use letters, digits, '_' and '-' (it names files)");
        }
        config.name_prefix = prefix.clone();
    }
    if let Some(first) = args.first_index {
        config.first_index = first;
    }
    for spec in &args.distinct_from {
        let loaded =
            input::load_morphology(spec).with_context(|| format!("--distinct-from {spec}"))?;
        let m = loaded.morphology;
        if m.dims != PAPER_DIMS {
            bail!(
                "--distinct-from {spec}: a {:?} lattice; the search designs 20 x 8 x 8",
                m.dims
            );
        }
        config.references.push(Reference {
            name: m.name,
            source: spec.clone(),
            cells: m.cells,
        });
    }
    config.validate().map_err(anyhow::Error::msg)?;
    Ok(config)
}

fn report(dir: &std::path::Path, state: &SearchState, format: Format) -> anyhow::Result<()> {
    let designs: Vec<_> = state
        .archive
        .designs
        .iter()
        .enumerate()
        .map(|(rank, d)| {
            json!({
                "name": state.config.design_name(rank),
                "fitness_voxels": d.fitness,
                "generation": d.generation,
                "genome_key": d.genome_key,
                "voxels": d.cells.iter().filter(|&&c| c != 0).count(),
                "nearest_difference": state.archive.nearest(rank, &state.config.references),
            })
        })
        .collect();
    let references: Vec<_> = state
        .reference_scores
        .iter()
        .flatten()
        .map(|r| match &r.evaluation {
            Evaluation::Fitness(f) => json!({ "name": r.name, "fitness_voxels": f }),
            Evaluation::Failed { reason } => json!({ "name": r.name, "failure": reason }),
        })
        .collect();
    match format {
        Format::Json => {
            let summary = json!({
                "out": dir.display().to_string(),
                "seed": state.config.seed,
                "generations": state.history.len(),
                "population": state.config.neat.pop_size,
                "profile": state.config.settings.profile.name(),
                "phase": state.config.phase,
                "best_fitness_voxels": state.best_fitness(),
                "designs": designs,
                "references": references,
            });
            println!("{summary}");
        }
        Format::Text => {
            println!(
                "morphology search {} (seed {}, {} generations x {} CPPNs, {} profile, phase {})",
                dir.display(),
                state.config.seed,
                state.history.len(),
                state.config.neat.pop_size,
                state.config.settings.profile.name(),
                state.config.phase
            );
            for d in &designs {
                println!(
                    "  {:<12} {:.5} voxel lengths  (generation {}, {} voxels, nearest {:.3})",
                    d["name"].as_str().unwrap_or_default(),
                    d["fitness_voxels"].as_f64().unwrap_or(f64::NAN),
                    d["generation"],
                    d["voxels"],
                    d["nearest_difference"].as_f64().unwrap_or(f64::NAN)
                );
            }
            for r in &references {
                println!(
                    "  reference {}: {}",
                    r["name"].as_str().unwrap_or_default(),
                    r.get("fitness_voxels").map_or_else(
                        || format!("failed: {}", r["failure"]),
                        |f| format!("{f} voxel lengths")
                    )
                );
            }
            println!("  designs in {}", dir.join("designs").display());
        }
    }
    Ok(())
}
