//! Planning a new run from its parameters: the one place where an algorithm, sizes, a seed, a
//! profile and loaded morphologies become a resolved, validated [`RunConfig`]. `bha-server
//! evolve` plans its run from flags, an experiment plans every trial from its spec.

use bha_evo::ga::GaVariant;
use bha_evo::hyperneat::{Substrate, SubstrateActivation};
use bha_evo::NeatConfig;
use bha_sim::{Environment, Morphology, Profile, SimError, SimSettings};
use serde::{Deserialize, Serialize};

use super::config::{MorphologyRef, RunConfig, RunSection, CONFIG_FORMAT};
use super::designer::{AlgorithmKind, Budget, DesignerError, DesignerPreset};
use super::session::morphology_sha256;
use crate::files::SerialiseError;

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
    /// The world around the body (the `physical` profile's; none for `paper`).
    pub environment: Environment,
    /// Settings that replace the designer's preset.
    pub options: DesignerOptions,
}

/// The designer settings a user may set over a designer's preset: `evolve`'s `--neat-config`,
/// `--neat-share`, `--sigma0` and `--ga-variant`, an experiment spec's `[settings.<algorithm>]`. `None` keeps
/// the preset's.
#[derive(Clone, Debug, Default)]
pub struct DesignerOptions {
    /// Replaces the paper's NEAT settings (NEAT, HyperNEAT and NEAT → CMA-ES only).
    pub neat_config: Option<NeatConfig>,
    /// NEAT's share of the evaluation budget, in (0, 1) (NEAT → CMA-ES only).
    pub neat_share: Option<f64>,
    /// CMA-ES's initial step size, in periods, above 0 (CMA-ES and NEAT → CMA-ES only).
    pub sigma0: Option<f64>,
    /// How the GA breeds: the standard GA or the paper's authors' script (GA only).
    pub ga_variant: Option<GaVariant>,
    /// The substrate the CPPNs paint (HyperNEAT only).
    pub substrate: Option<SubstrateChoice>,
}

/// A HyperNEAT substrate laid out as the paper's ([`Substrate::layered`]): the sizes of its
/// hidden layers and its neurons' activation. Written `{ hidden = [5, 3, 5], activation =
/// "relu" }` (the paper's) in a spec.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubstrateChoice {
    /// Neurons per hidden layer, from the inputs up.
    pub hidden: Vec<usize>,
    /// What every non-input neuron computes [default: ReLU].
    #[serde(default)]
    pub activation: SubstrateActivation,
}

impl SubstrateChoice {
    /// The substrate; the error names the bad layer.
    pub fn substrate(&self) -> Result<Substrate, DesignerError> {
        Substrate::layered(&self.hidden, self.activation)
            .map_err(|e| DesignerError::Substrate(e.to_string()))
    }

    /// A short name, `h5x3x5-relu`: hidden sizes and activation (a directory name).
    pub fn label(&self) -> String {
        let sizes: Vec<String> = self.hidden.iter().map(usize::to_string).collect();
        format!("h{}-{}", sizes.join("x"), self.activation)
    }
}

/// A [`DesignerOptions`] setting that does not fit: which one (`neat_config`, `neat_share`,
/// `sigma0`) and the problem, for the caller to name it as its user wrote it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{option} {problem}")]
pub struct OptionError {
    /// The setting.
    pub option: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

impl DesignerOptions {
    /// Sets every given option on `designer`; the first that does not fit is the error.
    pub fn apply(&self, designer: &mut DesignerPreset) -> Result<(), OptionError> {
        let named = |option| {
            move |e: DesignerError| OptionError {
                option,
                problem: e.problem(),
            }
        };
        if let Some(config) = &self.neat_config {
            designer
                .set_neat_config(config.clone())
                .map_err(named("neat_config"))?;
        }
        if let Some(share) = self.neat_share {
            designer
                .set_neat_share(share)
                .map_err(named("neat_share"))?;
        }
        if let Some(sigma0) = self.sigma0 {
            designer.set_sigma0(sigma0).map_err(named("sigma0"))?;
        }
        if let Some(variant) = self.ga_variant {
            designer
                .set_ga_variant(variant)
                .map_err(named("ga_variant"))?;
        }
        if let Some(choice) = &self.substrate {
            let substrate = choice.substrate().map_err(named("substrate"))?;
            designer
                .set_substrate(substrate)
                .map_err(named("substrate"))?;
        }
        Ok(())
    }

    /// Checks the options against the preset of `kind` (what [`DesignerOptions::apply`] would
    /// refuse), before anything is loaded or planned.
    pub fn check(&self, kind: AlgorithmKind) -> Result<(), OptionError> {
        self.apply(&mut DesignerPreset::paper(kind))
    }
}

/// Why a new run cannot be planned. Messages name the setting, never a command-line flag.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The specs and the loaded morphologies differ in number, or there are none.
    #[error("a run needs at least one morphology ({specs} specs, {morphologies} morphologies)")]
    Morphologies {
        /// Morphology specs given.
        specs: usize,
        /// Morphologies given.
        morphologies: usize,
    },
    /// `generations` is 0.
    #[error("generations 0: a run needs at least 1 generation")]
    NoGenerations,
    /// `population` is below 2.
    #[error("population {0}: a population needs at least 2 genomes")]
    Population(usize),
    /// A designer setting does not fit the designer.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// The profile's simulation settings with the environment do not validate.
    #[error("the simulation settings (the profile's with the environment)")]
    Simulation(#[source] SimError),
    /// The designer cannot be planned for the run.
    #[error("the algorithm's settings")]
    Designer(#[source] DesignerError),
    /// A morphology cannot be hashed.
    #[error(transparent)]
    Serialise(#[from] SerialiseError),
}

/// Resolves and validates the config of a new run over `morphologies`, loaded from `specs`
/// (the same length, in order; the specs are recorded as given).
pub fn plan_run(
    params: &RunParams,
    specs: &[String],
    morphologies: &[Morphology],
) -> Result<RunConfig, PlanError> {
    if specs.len() != morphologies.len() || specs.is_empty() {
        return Err(PlanError::Morphologies {
            specs: specs.len(),
            morphologies: morphologies.len(),
        });
    }
    if params.generations == 0 {
        return Err(PlanError::NoGenerations);
    }
    let mut preset = DesignerPreset::paper(params.algorithm);
    params.options.apply(&mut preset)?;
    if let Some(p) = params.population {
        if p < 2 {
            return Err(PlanError::Population(p));
        }
        preset.set_population(p);
    }
    let mut simulation = SimSettings::for_profile(params.profile);
    simulation.environment = params.environment;
    simulation.validate().map_err(PlanError::Simulation)?;
    let designer = preset
        .plan(&Budget {
            generations: params.generations,
            simulation: &simulation,
            morphologies,
        })
        .map_err(PlanError::Designer)?;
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
            .collect::<Result<_, PlanError>>()?,
        simulation,
        designer,
        provenance: Some(crate::provenance::current()),
    })
}
