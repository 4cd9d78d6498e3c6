//! The controller designer of a run: NEAT, HyperNEAT (the same NEAT over CPPN genomes, decoded
//! through a substrate), the standard GA, CMA-ES over the phase offsets of the acting cells, or
//! NEAT → CMA-ES, behind one type the session drives, checkpoints and turns into wire genomes.
//!
//! NEAT, HyperNEAT and the GA run a fixed number of generations of a fixed size. CMA-ES and
//! NEAT → CMA-ES are bounded by a budget of evaluations instead (`generations × population`,
//! the same budget the others spend), because CMA-ES's own generation size λ is not the run's
//! population: they run as many generations as the budget allows, the last one cut to fit.

use std::fmt;

use bha_eval::{substrate_id, ControllerSpec, EvalError, TaskGenome};
use bha_evo::cmaes::{PhaseCmaes, PhaseCmaesSettings};
use bha_evo::ga::{GaConfig, GaVariant, StandardGa};
use bha_evo::hyperneat::{self, HyperNeatSettings};
use bha_evo::{
    Algorithm, ControllerSettings, Evaluation, EvoError, GenerationReport, Neat, NeatConfig,
};
use bha_sim::{Morphology, PhaseUnit, SimSettings};
use serde::{Deserialize, Serialize};

use super::neat_cmaes::{NeatCmaes, Switch};

/// The default share of the evaluation budget a NEAT → CMA-ES run gives NEAT (measured:
/// `docs/results/designers/README.md`).
pub const DEFAULT_NEAT_SHARE: f64 = 0.1;

/// Which designer a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AlgorithmKind {
    /// NEAT: a CPPN maps each cell's (x, y, z, material) to its phase offset.
    #[serde(rename = "neat")]
    Neat,
    /// HyperNEAT: a CPPN paints the weights of the substrate network, which maps the cells.
    #[serde(rename = "hyperneat")]
    HyperNeat,
    /// The standard GA over the phase offsets themselves.
    #[serde(rename = "ga")]
    Ga,
    /// CMA-ES over the phase offsets of the acting cells.
    #[serde(rename = "cmaes")]
    Cmaes,
    /// NEAT for a share of the budget, then CMA-ES from NEAT's fittest phase field.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes,
}

impl AlgorithmKind {
    /// Every designer, in the order of the documentation.
    pub const ALL: [AlgorithmKind; 5] = [
        AlgorithmKind::Ga,
        AlgorithmKind::Neat,
        AlgorithmKind::HyperNeat,
        AlgorithmKind::Cmaes,
        AlgorithmKind::NeatCmaes,
    ];

    /// The designer named `name` (`ga`, `neat`, `hyperneat`, `cmaes`, `neat-cmaes`).
    pub fn from_name(name: &str) -> Option<AlgorithmKind> {
        AlgorithmKind::ALL
            .into_iter()
            .find(|k| k.to_string() == name)
    }

    /// Whether the designer is bounded by a budget of evaluations rather than by a number of
    /// generations of the run's population size.
    pub fn is_budgeted(self) -> bool {
        matches!(self, AlgorithmKind::Cmaes | AlgorithmKind::NeatCmaes)
    }
}

impl fmt::Display for AlgorithmKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            AlgorithmKind::Neat => "neat",
            AlgorithmKind::HyperNeat => "hyperneat",
            AlgorithmKind::Ga => "ga",
            AlgorithmKind::Cmaes => "cmaes",
            AlgorithmKind::NeatCmaes => "neat-cmaes",
        })
    }
}

/// The designer's settings, as written in `config.toml` (`[designer]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "algorithm")]
pub enum DesignerSettings {
    /// NEAT and the CPPN decoding of its genomes.
    #[serde(rename = "neat")]
    Neat {
        /// The NEAT configuration (neat-python's, paper preset).
        neat: Box<NeatConfig>,
        /// How a CPPN becomes phase offsets.
        controller: ControllerSettings,
    },
    /// HyperNEAT: NEAT over CPPNs that paint a substrate network.
    #[serde(rename = "hyperneat")]
    HyperNeat {
        /// The NEAT configuration of the CPPNs (paper preset: the same as NEAT's).
        neat: Box<NeatConfig>,
        /// The substrate, the weight mapping and the CPPN evaluation.
        hyperneat: Box<HyperNeatSettings>,
    },
    /// The standard GA.
    #[serde(rename = "ga")]
    Ga {
        /// GA settings.
        ga: GaConfig,
    },
    /// CMA-ES over the phase offsets of the acting cells.
    #[serde(rename = "cmaes")]
    Cmaes {
        /// Genomes per generation of the budget (`--population`): the run may make
        /// `generations × population` evaluations. CMA-ES's own generation size is
        /// `cmaes.strategy.population_size` (λ; absent: Hansen's default for the dimension).
        population: usize,
        /// The search; its `cells`, `lattice_cells`, `period` and `evaluations` are derived
        /// from the morphologies, the profile and the budget when the run is planned.
        cmaes: Box<PhaseCmaesSettings>,
    },
    /// NEAT for a share of the budget, then CMA-ES from NEAT's fittest phase field.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes {
        /// The NEAT configuration (neat-python's, paper preset); its `pop_size` is the run's
        /// population. Its fitness threshold does not end the run.
        neat: Box<NeatConfig>,
        /// How a CPPN becomes phase offsets.
        controller: ControllerSettings,
        /// Share of the evaluation budget NEAT spends, in (0, 1): NEAT runs
        /// round(neat_share × generations) generations (at least 1, at most generations − 1).
        neat_share: f64,
        /// NEAT's generations, derived from `neat_share` and the run's generations.
        neat_generations: u32,
        /// The CMA-ES phase: σ₀ (small: it starts from a good field), λ, the covariance
        /// model; its budget is the evaluations NEAT leaves, its cells, period and lattice are
        /// derived as for `cmaes`.
        cmaes: Box<PhaseCmaesSettings>,
    },
}

/// The CMA-ES settings of the `cmaes` designer: σ₀ = 0.25 periods from a zero mean (all cells
/// in phase, the best uniform field's neighbourhood), sep-CMA-ES with Hansen's λ.
fn cmaes_preset() -> PhaseCmaesSettings {
    PhaseCmaesSettings::default()
}

/// The CMA-ES settings of the `neat-cmaes` designer's second phase: σ₀ = 0.01 periods,
/// because the mean is already NEAT's fittest field: a sample moves every one of the n acting
/// cells by about σ₀, so the field as a whole by σ₀·√n (0.25 periods for BHA 2's 621 cells),
/// and a larger σ₀ (0.05: 1.25 periods) first throws the good start away and spends more
/// than a thousand evaluations shrinking σ back (measured: `docs/results/designers/README.md`).
fn neat_cmaes_preset() -> PhaseCmaesSettings {
    PhaseCmaesSettings {
        sigma0_periods: 0.01,
        ..PhaseCmaesSettings::default()
    }
}

impl DesignerSettings {
    /// The paper's settings of a designer.
    pub fn paper(kind: AlgorithmKind) -> Self {
        match kind {
            AlgorithmKind::Neat => DesignerSettings::Neat {
                neat: Box::new(NeatConfig::paper()),
                controller: ControllerSettings::paper(),
            },
            AlgorithmKind::HyperNeat => DesignerSettings::HyperNeat {
                neat: Box::new(hyperneat::paper_config()),
                hyperneat: Box::new(HyperNeatSettings::paper()),
            },
            AlgorithmKind::Ga => DesignerSettings::Ga {
                ga: GaConfig::paper(),
            },
            AlgorithmKind::Cmaes => DesignerSettings::Cmaes {
                population: GaConfig::paper().population_size,
                cmaes: Box::new(cmaes_preset()),
            },
            AlgorithmKind::NeatCmaes => DesignerSettings::NeatCmaes {
                neat: Box::new(NeatConfig::paper()),
                controller: ControllerSettings::paper(),
                neat_share: DEFAULT_NEAT_SHARE,
                neat_generations: 0,
                cmaes: Box::new(neat_cmaes_preset()),
            },
        }
    }

    /// Which designer these settings are for.
    pub fn kind(&self) -> AlgorithmKind {
        match self {
            DesignerSettings::Neat { .. } => AlgorithmKind::Neat,
            DesignerSettings::HyperNeat { .. } => AlgorithmKind::HyperNeat,
            DesignerSettings::Ga { .. } => AlgorithmKind::Ga,
            DesignerSettings::Cmaes { .. } => AlgorithmKind::Cmaes,
            DesignerSettings::NeatCmaes { .. } => AlgorithmKind::NeatCmaes,
        }
    }

    /// Genomes per generation (for CMA-ES: of the budget).
    pub fn population(&self) -> usize {
        match self {
            DesignerSettings::Neat { neat, .. }
            | DesignerSettings::HyperNeat { neat, .. }
            | DesignerSettings::NeatCmaes { neat, .. } => neat.pop_size,
            DesignerSettings::Ga { ga } => ga.population_size,
            DesignerSettings::Cmaes { population, .. } => *population,
        }
    }

    /// Replaces the NEAT config of a NEAT, HyperNEAT or NEAT → CMA-ES designer; the error is
    /// the problem, for the caller to name the option.
    pub fn set_neat_config(&mut self, config: NeatConfig) -> Result<(), String> {
        match self {
            DesignerSettings::Neat { neat, .. }
            | DesignerSettings::HyperNeat { neat, .. }
            | DesignerSettings::NeatCmaes { neat, .. } => {
                **neat = config;
                Ok(())
            }
            DesignerSettings::Ga { .. } | DesignerSettings::Cmaes { .. } => Err(format!(
                "is not a setting of the {} designer (only of neat, hyperneat and neat-cmaes)",
                self.kind()
            )),
        }
    }

    /// Sets the genomes per generation (`--population`).
    pub fn set_population(&mut self, n: usize) {
        match self {
            DesignerSettings::Neat { neat, .. }
            | DesignerSettings::HyperNeat { neat, .. }
            | DesignerSettings::NeatCmaes { neat, .. } => neat.pop_size = n,
            DesignerSettings::Ga { ga } => ga.population_size = n,
            DesignerSettings::Cmaes { population, .. } => *population = n,
        }
    }

    /// Sets NEAT's share of the budget of a NEAT → CMA-ES designer, strictly between 0 and 1;
    /// the error is the problem, for the caller to name the option.
    pub fn set_neat_share(&mut self, share: f64) -> Result<(), String> {
        match self {
            DesignerSettings::NeatCmaes { neat_share, .. } => {
                if !(share.is_finite() && share > 0.0 && share < 1.0) {
                    return Err(format!(
                        "{share}: NEAT's share of the evaluation budget must lie strictly \
                         between 0 and 1"
                    ));
                }
                *neat_share = share;
                Ok(())
            }
            _ => Err(format!(
                "is not a setting of the {} designer (only of neat-cmaes)",
                self.kind()
            )),
        }
    }

    /// Sets CMA-ES's initial step size σ₀ (in periods of the actuation) of a CMA-ES or
    /// NEAT → CMA-ES designer, finite and above 0; the error is the problem, for the caller to
    /// name the option.
    pub fn set_sigma0(&mut self, sigma0: f64) -> Result<(), String> {
        match self {
            DesignerSettings::Cmaes { cmaes, .. } | DesignerSettings::NeatCmaes { cmaes, .. } => {
                if !(sigma0.is_finite() && sigma0 > 0.0) {
                    return Err(format!(
                        "{sigma0}: CMA-ES's initial step size must be finite and above 0 \
                         (in periods)"
                    ));
                }
                cmaes.sigma0_periods = sigma0;
                Ok(())
            }
            _ => Err(format!(
                "is not a setting of the {} designer (only of cmaes and neat-cmaes)",
                self.kind()
            )),
        }
    }

    /// Sets how the GA breeds (the standard GA or the authors' script); the error is the
    /// problem, for the caller to name the option.
    pub fn set_ga_variant(&mut self, variant: GaVariant) -> Result<(), String> {
        match self {
            DesignerSettings::Ga { ga } => {
                ga.variant = variant;
                Ok(())
            }
            _ => Err(format!(
                "is not a setting of the {} designer (only of ga)",
                self.kind()
            )),
        }
    }

    /// Derives the budget of the budgeted designers from the run's sizes and the phase unit
    /// from the simulation settings (no-op for the others). Call before
    /// [`DesignerSettings::validate`], after the population is set.
    pub fn set_budget(
        &mut self,
        generations: u32,
        simulation: &SimSettings,
    ) -> Result<(), EvoError> {
        let period = match simulation.phase_unit {
            PhaseUnit::Periods => 1.0,
            PhaseUnit::Radians => std::f64::consts::TAU,
        };
        match self {
            DesignerSettings::Cmaes { population, cmaes } => {
                cmaes.period = period;
                cmaes.evaluations = u64::from(generations) * *population as u64;
            }
            DesignerSettings::NeatCmaes {
                neat,
                neat_share,
                neat_generations,
                cmaes,
                ..
            } => {
                if !(neat_share.is_finite() && *neat_share > 0.0 && *neat_share < 1.0) {
                    return Err(EvoError::Config {
                        field: "neat_share".into(),
                        problem: format!("must lie strictly between 0 and 1, got {neat_share}"),
                    });
                }
                if generations < 2 {
                    return Err(EvoError::Config {
                        field: "generations".into(),
                        problem: format!(
                            "NEAT → CMA-ES needs at least 2 generations of budget (one for \
                             each phase), got {generations}"
                        ),
                    });
                }
                let share = (*neat_share * f64::from(generations)).round() as u32;
                *neat_generations = share.clamp(1, generations - 1);
                cmaes.period = period;
                cmaes.evaluations =
                    u64::from(generations - *neat_generations) * neat.pop_size as u64;
            }
            _ => {}
        }
        Ok(())
    }

    /// The generations a run of `generations` generations has: as many for the designers of
    /// fixed generations; for the budgeted ones as many as their budget allows (CMA-ES's
    /// generations have λ samples, the last one cut to the budget). For progress lines.
    pub fn planned_generations(&self, generations: u32) -> u32 {
        let cmaes_generations = |s: &PhaseCmaesSettings| {
            let lambda = s.strategy.lambda(s.cells.len()).max(1) as u64;
            u32::try_from(s.evaluations.div_ceil(lambda)).unwrap_or(u32::MAX)
        };
        match self {
            DesignerSettings::Cmaes { cmaes, .. } => cmaes_generations(cmaes),
            DesignerSettings::NeatCmaes {
                neat_generations,
                cmaes,
                ..
            } => neat_generations.saturating_add(cmaes_generations(cmaes)),
            _ => generations,
        }
    }

    /// The evaluations a run of `generations` generations may make.
    pub fn budget(&self, generations: u32) -> u64 {
        u64::from(generations) * self.population() as u64
    }
    /// Fits the settings to the morphologies (the GA's genome is one offset per lattice cell)
    /// and checks every value.
    pub fn validate(&mut self, morphologies: &[Morphology]) -> Result<(), EvoError> {
        match self {
            DesignerSettings::Neat { neat, controller } => {
                neat.validate()?;
                controller.validate(&neat.genome)
            }
            DesignerSettings::HyperNeat { neat, hyperneat } => {
                neat.validate()?;
                hyperneat.validate(&neat.genome)
            }
            DesignerSettings::Ga { ga } => {
                let cells = morphologies.first().map_or(0, Morphology::cell_count);
                if let Some(m) = morphologies.iter().find(|m| m.cell_count() != cells) {
                    return Err(EvoError::Config {
                        field: "--morphology".into(),
                        problem: format!(
                            "the GA evolves one offset per lattice cell, so every morphology \
                             needs the same lattice; {} has {} cells, the first has {cells}",
                            m.name,
                            m.cell_count()
                        ),
                    });
                }
                ga.genome_length = cells;
                ga.validate()
            }
            DesignerSettings::Cmaes { cmaes, .. } => {
                fit_cells(cmaes, morphologies)?;
                cmaes.validate("cmaes")
            }
            DesignerSettings::NeatCmaes {
                neat,
                controller,
                neat_share,
                neat_generations,
                cmaes,
            } => {
                neat.validate()?;
                controller.validate(&neat.genome)?;
                if !(neat_share.is_finite() && *neat_share > 0.0 && *neat_share < 1.0) {
                    return Err(EvoError::Config {
                        field: "neat_share".into(),
                        problem: format!("must lie strictly between 0 and 1, got {neat_share}"),
                    });
                }
                if *neat_generations == 0 {
                    return Err(EvoError::Config {
                        field: "neat_generations".into(),
                        problem: "NEAT needs at least 1 generation (the budget is not set)".into(),
                    });
                }
                fit_cells(cmaes, morphologies)?;
                cmaes.validate("cmaes")
            }
        }
    }

    /// How workers decode this designer's genomes.
    pub fn controller_spec(&self) -> ControllerSpec {
        match self {
            DesignerSettings::Neat { controller, .. } => ControllerSpec::Neat(controller.clone()),
            DesignerSettings::HyperNeat { hyperneat, .. } => {
                ControllerSpec::HyperNeat(hyperneat.clone())
            }
            DesignerSettings::Ga { .. }
            | DesignerSettings::Cmaes { .. }
            | DesignerSettings::NeatCmaes { .. } => ControllerSpec::Ga,
        }
    }

    /// How workers decode `genome`: [`DesignerSettings::controller_spec`], except for the
    /// CPPNs of a NEAT → CMA-ES run's first phase.
    pub fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec {
        match (self, genome) {
            (DesignerSettings::NeatCmaes { controller, .. }, TaskGenome::Neat(_)) => {
                ControllerSpec::Neat(controller.clone())
            }
            _ => self.controller_spec(),
        }
    }

    /// The phase offsets a genome of this designer gives on `morphology`: the workers' own
    /// decoding ([`bha_eval::decode::phase_offsets`]), for the best-controller files.
    pub fn phase_offsets(
        &self,
        genome: &TaskGenome,
        morphology: &Morphology,
    ) -> Result<Vec<f64>, EvalError> {
        bha_eval::decode::phase_offsets(&self.controller_spec_for(genome), genome, morphology)
    }
}

/// The lattice indices of the cells whose material acts (a non-zero thermal expansion
/// coefficient) in `morphology`, ascending.
pub fn acting_cells(morphology: &Morphology) -> Vec<usize> {
    morphology
        .cells
        .iter()
        .enumerate()
        .filter(|(_, id)| {
            morphology
                .palette
                .get(id)
                .is_some_and(|m| m.cte_per_k != 0.0)
        })
        .map(|(i, _)| i)
        .collect()
}

/// Fits CMA-ES's coordinates to the morphologies: one phase field for all of them (the same
/// lattice, as for the GA), searched on the cells that act in any of them.
fn fit_cells(cmaes: &mut PhaseCmaesSettings, morphologies: &[Morphology]) -> Result<(), EvoError> {
    let cells = morphologies.first().map_or(0, Morphology::cell_count);
    if let Some(m) = morphologies.iter().find(|m| m.cell_count() != cells) {
        return Err(EvoError::Config {
            field: "--morphology".into(),
            problem: format!(
                "CMA-ES evolves one phase field for every morphology, so every morphology \
                 needs the same lattice; {} has {} cells, the first has {cells}",
                m.name,
                m.cell_count()
            ),
        });
    }
    let mut acting: Vec<usize> = morphologies.iter().flat_map(acting_cells).collect();
    acting.sort_unstable();
    acting.dedup();
    cmaes.lattice_cells = cells;
    cmaes.cells = acting;
    Ok(())
}

/// What telling a generation gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Told {
    /// The statistics of the evaluated generation.
    pub report: GenerationReport,
    /// The fitness threshold is met: the run ends with this generation.
    pub reached_threshold: bool,
}

/// The state of a run's designer: serialised whole into every checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Designer {
    /// NEAT.
    #[serde(rename = "neat")]
    Neat(Box<Neat>),
    /// HyperNEAT: the same NEAT, over CPPNs that paint the substrate.
    #[serde(rename = "hyperneat")]
    HyperNeat {
        /// NEAT over the CPPNs.
        neat: Box<Neat>,
        /// [`substrate_id`] of the substrate the CPPNs paint, named by every genome sent.
        substrate: String,
    },
    /// The standard GA.
    #[serde(rename = "ga")]
    Ga(Box<StandardGa>),
    /// CMA-ES over the acting cells' offsets.
    #[serde(rename = "cmaes")]
    Cmaes(Box<PhaseCmaes>),
    /// NEAT, then CMA-ES from NEAT's fittest phase field.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes(Box<NeatCmaes>),
}

impl Designer {
    /// A new designer at generation 0.
    pub fn new(settings: &DesignerSettings, seed: u64) -> Result<Self, EvoError> {
        Ok(match settings {
            DesignerSettings::Neat { neat, .. } => {
                Designer::Neat(Box::new(Neat::new(NeatConfig::clone(neat), seed)?))
            }
            DesignerSettings::HyperNeat { neat, hyperneat } => Designer::HyperNeat {
                neat: Box::new(Neat::new(NeatConfig::clone(neat), seed)?),
                substrate: substrate_id(&hyperneat.substrate).map_err(|e| EvoError::Config {
                    field: "substrate".into(),
                    problem: e.to_string(),
                })?,
            },
            DesignerSettings::Ga { ga } => {
                Designer::Ga(Box::new(StandardGa::new(ga.clone(), seed)?))
            }
            DesignerSettings::Cmaes { cmaes, .. } => Designer::Cmaes(Box::new(PhaseCmaes::new(
                PhaseCmaesSettings::clone(cmaes),
                None,
                None,
                seed,
            )?)),
            DesignerSettings::NeatCmaes { neat, .. } => Designer::NeatCmaes(Box::new(
                NeatCmaes::Neat(Box::new(Neat::new(NeatConfig::clone(neat), seed)?)),
            )),
        })
    }

    /// Which designer this is.
    pub fn kind(&self) -> AlgorithmKind {
        match self {
            Designer::Neat(_) => AlgorithmKind::Neat,
            Designer::HyperNeat { .. } => AlgorithmKind::HyperNeat,
            Designer::Ga(_) => AlgorithmKind::Ga,
            Designer::Cmaes(_) => AlgorithmKind::Cmaes,
            Designer::NeatCmaes(_) => AlgorithmKind::NeatCmaes,
        }
    }

    /// Index of the generation to evaluate next.
    pub fn generation(&self) -> u32 {
        match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => a.generation(),
            Designer::Ga(a) => a.generation(),
            Designer::Cmaes(a) => a.generation(),
            Designer::NeatCmaes(a) => a.generation(),
        }
    }

    /// Whether a run of `generations` generations (the run's size) is over after
    /// `generations_done`: for the budgeted designers, when their budget is spent.
    pub fn finished(&self, generations_done: u32, generations: u32) -> bool {
        match self {
            Designer::Cmaes(a) => a.exhausted(),
            Designer::NeatCmaes(a) => a.exhausted(),
            _ => generations_done >= generations,
        }
    }

    /// The generations the whole run will have, `generations` for the designers of fixed
    /// generations; for the budgeted ones as many as their budget allows (for progress).
    pub fn planned_generations(&self, settings: &DesignerSettings, generations: u32) -> u32 {
        let cmaes_generations = |s: &PhaseCmaesSettings, done: u64| {
            let lambda = s.strategy.lambda(s.cells.len()).max(1) as u64;
            let left = s.evaluations.saturating_sub(done);
            u32::try_from(left.div_ceil(lambda)).unwrap_or(u32::MAX)
        };
        match (self, settings) {
            (Designer::Cmaes(a), _) => a
                .generation()
                .saturating_add(cmaes_generations(a.settings(), a.evaluations())),
            (Designer::NeatCmaes(a), _) if a.search().is_some() => {
                let s = a.search().expect("checked");
                a.generation()
                    .saturating_add(cmaes_generations(s.settings(), s.evaluations()))
            }
            (
                Designer::NeatCmaes(_),
                DesignerSettings::NeatCmaes {
                    neat_generations,
                    cmaes,
                    ..
                },
            ) => neat_generations.saturating_add(cmaes_generations(cmaes, 0)),
            _ => generations,
        }
    }

    /// How workers decode the current generation's genomes.
    pub fn controller_spec(&self, settings: &DesignerSettings) -> ControllerSpec {
        match (self, settings) {
            (Designer::NeatCmaes(a), DesignerSettings::NeatCmaes { controller, .. }) => {
                a.controller_spec(controller)
            }
            _ => settings.controller_spec(),
        }
    }

    /// The current generation as wire genomes, in population order.
    pub fn genomes(&self) -> Vec<TaskGenome> {
        match self {
            Designer::Neat(a) => a
                .population()
                .iter()
                .cloned()
                .map(TaskGenome::Neat)
                .collect(),
            Designer::HyperNeat { neat, substrate } => neat
                .population()
                .iter()
                .map(|g| TaskGenome::HyperNeat {
                    cppn: g.clone(),
                    substrate: substrate.clone(),
                })
                .collect(),
            Designer::Ga(a) => a.population().iter().cloned().map(TaskGenome::Ga).collect(),
            Designer::Cmaes(a) => a.population().iter().cloned().map(TaskGenome::Ga).collect(),
            Designer::NeatCmaes(a) => a.genomes(),
        }
    }

    /// Tells the evaluations of [`Designer::genomes`]. NEAT and HyperNEAT stop as neat-python
    /// does when the evaluations meet the config's `fitness_criterion`/`fitness_threshold`
    /// (unless `no_fitness_termination`): the generation is recorded, nothing is bred, and
    /// [`Told::reached_threshold`] is set. Otherwise the next generation is bred. `settings`
    /// and `morphologies` are the run's: NEAT → CMA-ES decodes NEAT's fittest genome on the
    /// first morphology when it switches to CMA-ES.
    pub fn tell(
        &mut self,
        evaluations: &[Evaluation],
        settings: &DesignerSettings,
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, EvoError> {
        match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => {
                if a.reaches_threshold(evaluations) {
                    Ok(Told {
                        report: a.conclude(evaluations)?,
                        reached_threshold: true,
                    })
                } else {
                    Ok(Told {
                        report: a.tell(evaluations)?,
                        reached_threshold: false,
                    })
                }
            }
            Designer::Ga(a) => Ok(Told {
                report: a.tell(evaluations)?,
                reached_threshold: false,
            }),
            Designer::Cmaes(a) => Ok(Told {
                report: a.tell(evaluations)?,
                reached_threshold: false,
            }),
            Designer::NeatCmaes(a) => {
                let DesignerSettings::NeatCmaes {
                    neat_generations,
                    controller,
                    cmaes,
                    ..
                } = settings
                else {
                    return Err(EvoError::Config {
                        field: "designer".into(),
                        problem: format!(
                            "a neat-cmaes designer told with {} settings",
                            settings.kind()
                        ),
                    });
                };
                let switch = Switch {
                    neat_generations: *neat_generations,
                    controller,
                    cmaes,
                    morphologies,
                    seed,
                };
                Ok(Told {
                    report: a.tell(evaluations, &switch)?,
                    reached_threshold: false,
                })
            }
        }
    }

    /// The best fitness seen so far, in voxel lengths.
    pub fn best_fitness(&self) -> Option<f64> {
        self.best().map(|(_, f)| f)
    }

    /// The best genome seen so far, as a wire genome, and its fitness.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        match self {
            Designer::Neat(a) => a.best().map(|(g, f)| (TaskGenome::Neat(g.clone()), f)),
            Designer::HyperNeat { neat, substrate } => neat.best().map(|(g, f)| {
                (
                    TaskGenome::HyperNeat {
                        cppn: g.clone(),
                        substrate: substrate.clone(),
                    },
                    f,
                )
            }),
            Designer::Ga(a) => a.best().map(|(g, f)| (TaskGenome::Ga(g.clone()), f)),
            Designer::Cmaes(a) => a.best().map(|(g, f)| (TaskGenome::Ga(g.clone()), f)),
            Designer::NeatCmaes(a) => a.best(),
        }
    }

    /// Checks that the state belongs to a run with `settings` (a checkpoint's CMA-ES settings
    /// must be the config's): `None` when it does, else what differs.
    pub fn mismatch(&self, settings: &DesignerSettings) -> Option<String> {
        let search = match self {
            Designer::Cmaes(a) => Some(a.settings()),
            Designer::NeatCmaes(a) => a.search().map(PhaseCmaes::settings),
            _ => None,
        }?;
        let expected = match settings {
            DesignerSettings::Cmaes { cmaes, .. } | DesignerSettings::NeatCmaes { cmaes, .. } => {
                cmaes
            }
            _ => return Some(format!("{} settings for a CMA-ES state", settings.kind())),
        };
        (search != &**expected)
            .then(|| "its CMA-ES settings differ from config.toml's [designer.cmaes]".into())
    }
}
