//! Planning a new run from its parameters: the one place where an algorithm, sizes, a seed, a
//! profile and loaded morphologies become a resolved, validated [`RunConfig`]. `bha-server
//! evolve` plans its run from flags, an experiment plans every trial from its spec.

use anyhow::Context;
use bha_evo::NeatConfig;
use bha_sim::{Morphology, Profile, SimSettings};

use super::config::{MorphologyRef, RunConfig, RunSection, CONFIG_FORMAT};
use super::designer::{AlgorithmKind, DesignerSettings};
use super::session::morphology_sha256;

/// The paper's number of generations, when none is given.
pub const PAPER_GENERATIONS: u32 = 200;

/// What defines a new run besides its morphologies.
#[derive(Clone, Debug)]
pub struct RunParams {
    /// The controller designer.
    pub algorithm: AlgorithmKind,
    /// Seed of the run's random number generator.
    pub seed: u64,
    /// Generations to evaluate.
    pub generations: u32,
    /// Genomes per generation; `None` keeps the designer's (the paper's 50, or the NEAT
    /// config's `pop_size`).
    pub population: Option<usize>,
    /// Simulation profile.
    pub profile: Profile,
    /// Replaces the paper's NEAT settings (NEAT, HyperNEAT and NEAT → CMA-ES only).
    pub neat_config: Option<NeatConfig>,
    /// NEAT's share of the evaluation budget (NEAT → CMA-ES only); `None` keeps the default.
    pub neat_share: Option<f64>,
}

/// Resolves and validates the config of a new run over `morphologies`, loaded from `specs`
/// (the same length, in order; the specs are recorded as given).
pub fn plan_run(
    params: &RunParams,
    specs: &[String],
    morphologies: &[Morphology],
) -> anyhow::Result<RunConfig> {
    anyhow::ensure!(
        specs.len() == morphologies.len() && !specs.is_empty(),
        "a run needs at least one morphology ({} specs, {} morphologies)",
        specs.len(),
        morphologies.len()
    );
    anyhow::ensure!(
        params.generations > 0,
        "generations 0: a run needs at least 1 generation"
    );
    let mut designer = DesignerSettings::paper(params.algorithm);
    if let Some(config) = &params.neat_config {
        designer.set_neat_config(config.clone())?;
    }
    if let Some(p) = params.population {
        anyhow::ensure!(
            p >= 2,
            "population {p}: a population needs at least 2 genomes"
        );
        designer.set_population(p);
    }
    if let Some(share) = params.neat_share {
        designer.set_neat_share(share)?;
    }
    let simulation = SimSettings::for_profile(params.profile);
    designer
        .set_budget(params.generations, &simulation)
        .context("the algorithm's settings")?;
    designer
        .validate(morphologies)
        .context("the algorithm's settings")?;
    Ok(RunConfig {
        run: RunSection {
            format: CONFIG_FORMAT,
            bha_version: env!("CARGO_PKG_VERSION").into(),
            algorithm: params.algorithm,
            seed: params.seed,
            generations: params.generations,
            population: designer.population(),
            profile: params.profile,
            extended_from: Vec::new(),
        },
        morphologies: specs
            .iter()
            .zip(morphologies)
            .map(|(spec, m)| {
                Ok(MorphologyRef {
                    spec: spec.clone(),
                    name: m.name.clone(),
                    sha256: morphology_sha256(m)?,
                })
            })
            .collect::<anyhow::Result<_>>()?,
        simulation,
        designer,
    })
}
