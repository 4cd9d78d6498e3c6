//! The controller designer of a run: NEAT, HyperNEAT (the same NEAT over CPPN genomes, decoded
//! through a substrate), the standard GA, CMA-ES over the phase offsets of the acting cells, or
//! NEAT followed by CMA-ES from NEAT's fittest controller, behind one type the session drives,
//! checkpoints and turns into wire genomes.
//!
//! Budgets: NEAT, HyperNEAT and the GA evaluate `generations × population` genomes in
//! `generations` generations. The CMA-ES designers are given the same number of evaluations
//! and spend it in generations of their own size λ (the last one cut to what is left), so
//! "10 000 evaluations" means the same for every designer.

use std::fmt;

use bha_eval::{substrate_id, ControllerSpec, EvalError, TaskGenome};
use bha_evo::cmaes::{PhaseCmaes, PhaseCmaesSettings};
use bha_evo::ga::{Elite, GaConfig, StandardGa};
use bha_evo::hyperneat::{self, HyperNeatSettings};
use bha_evo::{
    Algorithm, ControllerSettings, Evaluation, EvoError, GenerationReport, Neat, NeatConfig,
};
use bha_sim::{Morphology, PhaseUnit, SimSettings};
use serde::{Deserialize, Serialize};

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
    /// CMA-ES over the phase offsets of the contractile cells.
    #[serde(rename = "cmaes")]
    Cmaes,
    /// NEAT for a first share of the budget, then CMA-ES from its fittest controller.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes,
}

impl AlgorithmKind {
    /// Every designer, in the order the CLI lists them.
    pub const ALL: [AlgorithmKind; 5] = [
        AlgorithmKind::Neat,
        AlgorithmKind::HyperNeat,
        AlgorithmKind::Ga,
        AlgorithmKind::Cmaes,
        AlgorithmKind::NeatCmaes,
    ];

    /// The name used in configs, specs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AlgorithmKind::Neat => "neat",
            AlgorithmKind::HyperNeat => "hyperneat",
            AlgorithmKind::Ga => "ga",
            AlgorithmKind::Cmaes => "cmaes",
            AlgorithmKind::NeatCmaes => "neat-cmaes",
        }
    }

    /// The designer of that name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl fmt::Display for AlgorithmKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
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
        /// The run's budget is `generations × population` evaluations (the paper's
        /// population, 50, unless `--population`); CMA-ES spends it λ samples at a time.
        population: usize,
        /// The search's settings.
        cmaes: Box<PhaseCmaesSettings>,
    },
    /// NEAT for the first `neat_share` of the budget, then CMA-ES started from the fittest
    /// NEAT controller's phase field.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes {
        /// The NEAT configuration (paper preset); its `pop_size` is the budget's population.
        neat: Box<NeatConfig>,
        /// How a CPPN becomes phase offsets.
        controller: ControllerSettings,
        /// The share of the budget NEAT spends, in (0, 1): NEAT breeds generations until its
        /// evaluations reach `neat_share × budget`, CMA-ES spends the rest.
        neat_share: f64,
        /// The CMA-ES settings (its mean is NEAT's fittest controller).
        cmaes: Box<PhaseCmaesSettings>,
    },
}

/// The measured default of `neat_share` (README, "Designers").
pub const NEAT_SHARE: f64 = 0.25;

/// The default σ₀ of CMA-ES started from a NEAT controller, in periods: a polish of a good
/// field, not a new search (README, "Designers").
pub const POLISH_SIGMA0_PERIODS: f64 = 0.05;

/// The period of the actuation in the profile's unit of phase offset.
pub fn phase_period(simulation: &SimSettings) -> f64 {
    match simulation.phase_unit {
        PhaseUnit::Periods => 1.0,
        PhaseUnit::Radians => std::f64::consts::TAU,
    }
}

/// The lattice indices of the cells that act (a material with a nonzero CTE) in some
/// morphology, ascending; every morphology must have the same lattice.
fn acting_cells(
    morphologies: &[Morphology],
    designer: &str,
) -> Result<(usize, Vec<usize>), EvoError> {
    let cells = morphologies.first().map_or(0, Morphology::cell_count);
    if let Some(m) = morphologies.iter().find(|m| m.cell_count() != cells) {
        return Err(EvoError::Config {
            field: "--morphology".into(),
            problem: format!(
                "{designer} evolves one offset per lattice cell, so every morphology \
                 needs the same lattice; {} has {} cells, the first has {cells}",
                m.name,
                m.cell_count()
            ),
        });
    }
    let acts = |m: &Morphology, i: usize| {
        m.palette
            .get(&m.cells[i])
            .is_some_and(|material| material.cte_per_k != 0.0)
    };
    let acting = (0..cells)
        .filter(|&i| morphologies.iter().any(|m| acts(m, i)))
        .collect();
    Ok((cells, acting))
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
                cmaes: Box::default(),
            },
            AlgorithmKind::NeatCmaes => DesignerSettings::NeatCmaes {
                neat: Box::new(NeatConfig::paper()),
                controller: ControllerSettings::paper(),
                neat_share: NEAT_SHARE,
                cmaes: Box::new(PhaseCmaesSettings {
                    sigma0_periods: POLISH_SIGMA0_PERIODS,
                    ..PhaseCmaesSettings::default()
                }),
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

    /// Genomes per generation (for the CMA-ES designers: the budget's population, see
    /// [`DesignerSettings::Cmaes`]).
    pub fn population(&self) -> usize {
        match self {
            DesignerSettings::Neat { neat, .. }
            | DesignerSettings::HyperNeat { neat, .. }
            | DesignerSettings::NeatCmaes { neat, .. } => neat.pop_size,
            DesignerSettings::Ga { ga } => ga.population_size,
            DesignerSettings::Cmaes { population, .. } => *population,
        }
    }

    /// Replaces the NEAT config of a NEAT or HyperNEAT designer (`--neat-config`).
    pub fn set_neat_config(&mut self, config: NeatConfig) -> Result<(), EvoError> {
        match self {
            DesignerSettings::Neat { neat, .. }
            | DesignerSettings::HyperNeat { neat, .. }
            | DesignerSettings::NeatCmaes { neat, .. } => {
                **neat = config;
                Ok(())
            }
            DesignerSettings::Ga { .. } | DesignerSettings::Cmaes { .. } => Err(EvoError::Config {
                field: "--neat-config".into(),
                problem: format!(
                    "{} has no NEAT config (use it with --algorithm neat, hyperneat or neat-cmaes)",
                    self.kind()
                ),
            }),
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

    /// Sets the share of the budget NEAT spends in `neat-cmaes` (`--neat-share`).
    pub fn set_neat_share(&mut self, share: f64) -> Result<(), EvoError> {
        match self {
            DesignerSettings::NeatCmaes { neat_share, .. } => {
                check_share(share)?;
                *neat_share = share;
                Ok(())
            }
            _ => Err(EvoError::Config {
                field: "--neat-share".into(),
                problem: format!(
                    "{} has no NEAT share (use it with --algorithm neat-cmaes)",
                    self.kind()
                ),
            }),
        }
    }

    /// Fits the settings to the morphologies (the GA's genome is one offset per lattice cell,
    /// CMA-ES searches the acting cells), the profile's phase unit and the budget of
    /// `generations ×` [`DesignerSettings::population`] evaluations, and checks every value.
    pub fn validate(
        &mut self,
        morphologies: &[Morphology],
        simulation: &SimSettings,
        generations: u32,
    ) -> Result<(), EvoError> {
        let budget = u64::from(generations) * self.population() as u64;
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
            DesignerSettings::Cmaes { population, cmaes } => {
                if *population < 2 {
                    return Err(EvoError::Config {
                        field: "designer.population".into(),
                        problem: format!("must be at least 2, got {population}"),
                    });
                }
                fit_search(cmaes, morphologies, simulation, budget, "CMA-ES")?;
                cmaes.validate("designer.cmaes")
            }
            DesignerSettings::NeatCmaes {
                neat,
                controller,
                neat_share,
                cmaes,
            } => {
                neat.validate()?;
                controller.validate(&neat.genome)?;
                check_share(*neat_share)?;
                fit_search(cmaes, morphologies, simulation, budget, "NEAT → CMA-ES")?;
                cmaes.validate("designer.cmaes")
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

    /// How workers decode `genome` of this designer: as [`DesignerSettings::controller_spec`],
    /// except that NEAT → CMA-ES sends CPPNs in its NEAT phase.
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

fn check_share(share: f64) -> Result<(), EvoError> {
    if share > 0.0 && share < 1.0 {
        Ok(())
    } else {
        Err(EvoError::Config {
            field: "designer.neat_share".into(),
            problem: format!("must lie strictly between 0 and 1, got {share}"),
        })
    }
}

/// Fills the derived fields of a phase search: the acting cells, the period, the budget.
fn fit_search(
    search: &mut PhaseCmaesSettings,
    morphologies: &[Morphology],
    simulation: &SimSettings,
    budget: u64,
    designer: &str,
) -> Result<(), EvoError> {
    let (lattice_cells, cells) = acting_cells(morphologies, designer)?;
    search.lattice_cells = lattice_cells;
    search.cells = cells;
    search.period = phase_period(simulation);
    search.evaluations = budget;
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
    /// NEAT, then CMA-ES.
    #[serde(rename = "neat-cmaes")]
    NeatCmaes(Box<NeatThenCmaes>),
}

/// NEAT → CMA-ES: its settings and the phase it is in.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeatThenCmaes {
    /// How NEAT's CPPNs become phase offsets.
    controller: ControllerSettings,
    /// The share of the budget NEAT spends.
    neat_share: f64,
    /// The CMA-ES settings, with the whole run's budget.
    cmaes: PhaseCmaesSettings,
    /// The run's seed (the CMA-ES phase derives its own, see [`CMAES_SEED_SALT`]).
    seed: u64,
    /// The phase the run is in.
    phase: NeatCmaesPhase,
}

/// Where a NEAT → CMA-ES run is.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum NeatCmaesPhase {
    /// NEAT is breeding.
    Neat {
        /// NEAT's state.
        neat: Box<Neat>,
        /// Evaluations told to NEAT.
        evaluations: u64,
    },
    /// CMA-ES polishes NEAT's fittest controller.
    Cmaes {
        /// Generations NEAT ran.
        neat_generations: u32,
        /// Evaluations NEAT made.
        neat_evaluations: u64,
        /// The search, with the rest of the budget; its best starts as NEAT's best.
        search: Box<PhaseCmaes>,
    },
}

/// XORed into the run's seed for the CMA-ES phase of NEAT → CMA-ES, so that its samples do
/// not reuse the random streams NEAT drew from (the fractional bits of the golden ratio).
pub const CMAES_SEED_SALT: u64 = 0x9E37_79B9_7F4A_7C15;

impl NeatThenCmaes {
    /// Evaluations of the whole run so far.
    fn evaluations(&self) -> u64 {
        match &self.phase {
            NeatCmaesPhase::Neat { evaluations, .. } => *evaluations,
            NeatCmaesPhase::Cmaes {
                neat_evaluations,
                search,
                ..
            } => neat_evaluations + search.evaluations(),
        }
    }

    /// Tells NEAT a generation and, once its share is spent, starts CMA-ES from its fittest
    /// controller, decoded on `morphologies` by the workers' own decoder.
    fn tell(
        &mut self,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
    ) -> Result<GenerationReport, EvoError> {
        let (report, switch) = match &mut self.phase {
            NeatCmaesPhase::Cmaes { search, .. } => return search.tell(evaluations),
            NeatCmaesPhase::Neat {
                neat,
                evaluations: told,
            } => {
                let report = neat.tell(evaluations)?;
                *told += evaluations.len() as u64;
                let budget = self.cmaes.evaluations;
                let switch = *told as f64 >= self.neat_share * budget as f64 && *told < budget;
                (report, switch)
            }
        };
        if switch {
            self.start_cmaes(morphologies)?;
        }
        Ok(report)
    }

    fn start_cmaes(&mut self, morphologies: &[Morphology]) -> Result<(), EvoError> {
        let NeatCmaesPhase::Neat { neat, evaluations } = &self.phase else {
            return Ok(());
        };
        let mut settings = self.cmaes.clone();
        settings.evaluations -= evaluations;
        let (mean, best) = match neat.best() {
            None => (None, None),
            Some((genome, fitness)) => {
                let mean = neat_offsets(genome, &self.controller, &settings.cells, morphologies)?;
                let best = Elite {
                    genome: settings.field(&mean),
                    fitness,
                };
                (Some(mean), Some(best))
            }
        };
        let search = PhaseCmaes::new(settings, mean, best, self.seed ^ CMAES_SEED_SALT)?;
        self.phase = NeatCmaesPhase::Cmaes {
            neat_generations: neat.generation(),
            neat_evaluations: *evaluations,
            search: Box::new(search),
        };
        Ok(())
    }
}

/// The offsets a NEAT CPPN gives the acting `cells`: each from the first morphology in which
/// the cell is contractile (the CPPN's input there is that material).
fn neat_offsets(
    genome: &bha_evo::Genome,
    controller: &ControllerSettings,
    cells: &[usize],
    morphologies: &[Morphology],
) -> Result<Vec<f64>, EvoError> {
    let spec = ControllerSpec::Neat(controller.clone());
    let task = TaskGenome::Neat(genome.clone());
    let fields = morphologies
        .iter()
        .map(|m| bha_eval::decode::phase_offsets(&spec, &task, m))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| EvoError::InvalidGenome {
            genome: genome.key,
            problem: format!("the fittest NEAT controller does not decode: {e}"),
        })?;
    cells
        .iter()
        .map(|&cell| {
            morphologies
                .iter()
                .zip(&fields)
                .find(|(m, _)| {
                    m.palette
                        .get(&m.cells[cell])
                        .is_some_and(|material| material.cte_per_k != 0.0)
                })
                .map(|(_, field)| field[cell])
                .ok_or_else(|| EvoError::Config {
                    field: "designer.cmaes.cells".into(),
                    problem: format!("cell {cell} is contractile in no morphology"),
                })
        })
        .collect()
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
            DesignerSettings::NeatCmaes {
                neat,
                controller,
                neat_share,
                cmaes,
            } => {
                check_share(*neat_share)?;
                cmaes.validate("designer.cmaes")?;
                Designer::NeatCmaes(Box::new(NeatThenCmaes {
                    controller: controller.clone(),
                    neat_share: *neat_share,
                    cmaes: PhaseCmaesSettings::clone(cmaes),
                    seed,
                    phase: NeatCmaesPhase::Neat {
                        neat: Box::new(Neat::new(NeatConfig::clone(neat), seed)?),
                        evaluations: 0,
                    },
                }))
            }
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

    /// Index of the generation to evaluate next (generations told so far).
    pub fn generation(&self) -> u32 {
        match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => a.generation(),
            Designer::Ga(a) => a.generation(),
            Designer::Cmaes(a) => a.generation(),
            Designer::NeatCmaes(a) => match &a.phase {
                NeatCmaesPhase::Neat { neat, .. } => neat.generation(),
                NeatCmaesPhase::Cmaes {
                    neat_generations,
                    search,
                    ..
                } => neat_generations + search.generation(),
            },
        }
    }

    /// The budget in evaluations of a designer that counts them (the CMA-ES designers), or
    /// `None` for one that runs a number of generations.
    pub fn budget(&self) -> Option<u64> {
        match self {
            Designer::Neat(_) | Designer::HyperNeat { .. } | Designer::Ga(_) => None,
            Designer::Cmaes(a) => Some(a.settings().evaluations),
            Designer::NeatCmaes(a) => Some(a.cmaes.evaluations),
        }
    }

    /// Whether the run is over after `generations_done` of `generations` generations with
    /// `evaluations` made: the generations for NEAT, HyperNEAT and the GA, the budget of
    /// evaluations for the CMA-ES designers.
    pub fn is_done(&self, generations_done: u32, generations: u32, evaluations: u64) -> bool {
        match self.budget() {
            Some(budget) => evaluations >= budget,
            None => generations_done >= generations,
        }
    }

    /// The number of generations the run will have once done (for progress): `generations`,
    /// or for the CMA-ES designers the generations their budget makes.
    pub fn planned_generations(&self, generations: u32) -> u32 {
        let cmaes_generations = |search: &PhaseCmaes| {
            let lambda = search.strategy().lambda() as u64;
            let left = search.settings().evaluations - search.evaluations();
            search.generation() + u32::try_from(left.div_ceil(lambda)).unwrap_or(u32::MAX)
        };
        match self {
            Designer::Neat(_) | Designer::HyperNeat { .. } | Designer::Ga(_) => generations,
            Designer::Cmaes(a) => cmaes_generations(a),
            Designer::NeatCmaes(a) => match &a.phase {
                NeatCmaesPhase::Cmaes {
                    neat_generations,
                    search,
                    ..
                } => neat_generations + cmaes_generations(search),
                NeatCmaesPhase::Neat { neat, .. } => {
                    let per_generation = neat.population().len().max(1) as f64;
                    let neat_generations =
                        (a.neat_share * a.cmaes.evaluations as f64 / per_generation).ceil();
                    let left = a.cmaes.evaluations as f64 - neat_generations * per_generation;
                    let lambda = a.cmaes.strategy.lambda(a.cmaes.cells.len()) as f64;
                    (neat_generations + (left.max(0.0) / lambda).ceil()) as u32
                }
            },
        }
    }

    /// How workers decode the current generation's genomes.
    pub fn controller_spec(&self, settings: &DesignerSettings) -> ControllerSpec {
        match (self, settings) {
            (Designer::NeatCmaes(a), DesignerSettings::NeatCmaes { controller, .. })
                if matches!(a.phase, NeatCmaesPhase::Neat { .. }) =>
            {
                ControllerSpec::Neat(controller.clone())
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
            Designer::NeatCmaes(a) => match &a.phase {
                NeatCmaesPhase::Neat { neat, .. } => neat
                    .population()
                    .iter()
                    .cloned()
                    .map(TaskGenome::Neat)
                    .collect(),
                NeatCmaesPhase::Cmaes { search, .. } => search
                    .population()
                    .iter()
                    .cloned()
                    .map(TaskGenome::Ga)
                    .collect(),
            },
        }
    }

    /// Tells the evaluations of [`Designer::genomes`]. NEAT and HyperNEAT stop as neat-python
    /// does when the evaluations meet the config's `fitness_criterion`/`fitness_threshold`
    /// (unless `no_fitness_termination`): the generation is recorded, nothing is bred, and
    /// [`Told::reached_threshold`] is set. Otherwise the next generation is bred. NEAT →
    /// CMA-ES spends its budget whatever the fitness, and decodes NEAT's fittest controller
    /// on `morphologies` (the run's) when it turns to CMA-ES.
    pub fn tell(
        &mut self,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
    ) -> Result<Told, EvoError> {
        let report = match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => {
                if a.reaches_threshold(evaluations) {
                    return Ok(Told {
                        report: a.conclude(evaluations)?,
                        reached_threshold: true,
                    });
                }
                a.tell(evaluations)?
            }
            Designer::Ga(a) => a.tell(evaluations)?,
            Designer::Cmaes(a) => a.tell(evaluations)?,
            Designer::NeatCmaes(a) => a.tell(evaluations, morphologies)?,
        };
        Ok(Told {
            report,
            reached_threshold: false,
        })
    }

    /// Evaluations told so far, as the designer counts them (`None` for the designers that
    /// count generations).
    pub fn evaluations(&self) -> Option<u64> {
        match self {
            Designer::Neat(_) | Designer::HyperNeat { .. } | Designer::Ga(_) => None,
            Designer::Cmaes(a) => Some(a.evaluations()),
            Designer::NeatCmaes(a) => Some(a.evaluations()),
        }
    }

    /// The best fitness seen so far, in voxel lengths.
    pub fn best_fitness(&self) -> Option<f64> {
        self.best().map(|(_, f)| f)
    }

    /// The best genome seen so far, as a wire genome, and its fitness.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        let neat = |a: &Neat| a.best().map(|(g, f)| (TaskGenome::Neat(g.clone()), f));
        let phase = |a: &PhaseCmaes| a.best().map(|(g, f)| (TaskGenome::Ga(g.clone()), f));
        match self {
            Designer::Neat(a) => neat(a),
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
            Designer::Cmaes(a) => phase(a),
            Designer::NeatCmaes(a) => match &a.phase {
                NeatCmaesPhase::Neat { neat: n, .. } => neat(n),
                NeatCmaesPhase::Cmaes { search, .. } => phase(search),
            },
        }
    }
}
