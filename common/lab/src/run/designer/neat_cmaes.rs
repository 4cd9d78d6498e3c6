//! The NEAT → CMA-ES designer: NEAT finds the pattern of a phase field fast, CMA-ES polishes
//! it. NEAT runs its share of the evaluation budget; then its fittest controller is decoded on
//! the run's first morphology, and CMA-ES continues from that phase field (its offsets on the
//! acting cells are the initial mean, the field itself the best so far) for the rest.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::cmaes::{PhaseCmaes, PhaseCmaesSettings};
use bha_evo::ga::Elite;
use bha_evo::{Algorithm, ControllerSettings, Evaluation, GenerationReport, Neat, NeatConfig};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::cmaes::{differs, fit, generations_left};
use super::views::check_share;
use super::{AlgorithmKind, Budget, Design, DesignerError, StateView, Told};

/// The default share of the evaluation budget a NEAT → CMA-ES run gives NEAT (measured:
/// `docs/results/designers/README.md`).
pub const DEFAULT_NEAT_SHARE: f64 = 0.1;

/// NEAT → CMA-ES before planning.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// The NEAT configuration (neat-python's, paper preset); its `pop_size` is the run's
    /// population. Its fitness threshold does not end the run.
    pub neat: Box<NeatConfig>,
    /// How a CPPN becomes phase offsets.
    pub controller: ControllerSettings,
    /// Share of the evaluation budget NEAT spends, in (0, 1): NEAT runs
    /// round(neat_share × generations) generations (at least 1, at most generations − 1).
    pub neat_share: f64,
    /// The CMA-ES phase: σ₀, λ, the covariance model.
    pub cmaes: Box<PhaseCmaesSettings>,
}

/// NEAT → CMA-ES planned for a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The NEAT configuration; its `pop_size` is the run's population.
    pub neat: Box<NeatConfig>,
    /// How a CPPN becomes phase offsets.
    pub controller: ControllerSettings,
    /// Share of the evaluation budget NEAT spends, in (0, 1).
    pub neat_share: f64,
    /// NEAT's generations: round(neat_share × generations), at least 1, at most
    /// generations − 1.
    pub neat_generations: u32,
    /// The CMA-ES phase: its budget is the evaluations NEAT leaves, its cells, period and
    /// lattice are derived as for `cmaes`.
    pub cmaes: Box<PhaseCmaesSettings>,
}

impl super::Preset for Preset {
    type Plan = Settings;
    /// σ₀ = 0.01 periods, because the mean is already NEAT's fittest field: a sample moves
    /// every one of the n acting cells by about σ₀, so the field as a whole by σ₀·√n (0.25
    /// periods for BHA 2's 621 cells), and a larger σ₀ (0.05: 1.25 periods) first throws the
    /// good start away and spends more than a thousand evaluations shrinking σ back
    /// (measured: `docs/results/designers/README.md`).
    fn paper() -> Self {
        Preset {
            neat: Box::new(NeatConfig::paper()),
            controller: ControllerSettings::paper(),
            neat_share: DEFAULT_NEAT_SHARE,
            cmaes: Box::new(PhaseCmaesSettings {
                sigma0_periods: 0.01,
                ..PhaseCmaesSettings::default()
            }),
        }
    }
    fn plan(self, budget: &Budget<'_>) -> Result<Settings, DesignerError> {
        let Preset {
            neat,
            controller,
            neat_share,
            mut cmaes,
        } = self;
        check_share(neat_share)?;
        let generations = budget.generations;
        if generations < 2 {
            return Err(DesignerError::Generations {
                generations,
                problem: "NEAT → CMA-ES needs at least 2 generations of budget (one for each \
                          phase)",
            });
        }
        let share = (neat_share * f64::from(generations)).round() as u32;
        let neat_generations = share.clamp(1, generations - 1);
        let evaluations = u64::from(generations - neat_generations) * neat.pop_size as u64;
        neat.validate()?;
        controller.validate(&neat.genome)?;
        fit(
            &mut cmaes,
            AlgorithmKind::NeatCmaes,
            budget.simulation,
            budget.morphologies,
            evaluations,
        )?;
        Ok(Settings {
            neat,
            controller,
            neat_share,
            neat_generations,
            cmaes,
        })
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.neat.pop_size
    }
    fn neat_config_mut(&mut self) -> Option<&mut NeatConfig> {
        Some(&mut self.neat)
    }
    fn neat_share_mut(&mut self) -> Option<&mut f64> {
        Some(&mut self.neat_share)
    }
    fn cmaes_mut(&mut self) -> Option<&mut PhaseCmaesSettings> {
        Some(&mut self.cmaes)
    }
}

impl Design for Settings {
    type Preset = Preset;
    type State = Box<NeatCmaes>;
    const BUDGETED: bool = true;
    fn population(&self) -> usize {
        self.neat.pop_size
    }
    fn start(&self, seed: u64) -> Result<Box<NeatCmaes>, DesignerError> {
        let neat = Neat::new(NeatConfig::clone(&self.neat), seed)?;
        Ok(Box::new(NeatCmaes::Neat(Box::new(neat))))
    }
    fn tell(
        &self,
        state: &mut Box<NeatCmaes>,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, DesignerError> {
        Ok(Told::bred(state.tell(
            evaluations,
            self,
            morphologies,
            seed,
        )?))
    }
    fn controller_spec(&self, state: &Box<NeatCmaes>) -> ControllerSpec {
        match **state {
            NeatCmaes::Neat(_) => ControllerSpec::Neat(self.controller.clone()),
            NeatCmaes::Cmaes { .. } => ControllerSpec::Ga,
        }
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec {
        match genome {
            TaskGenome::Neat(_) => ControllerSpec::Neat(self.controller.clone()),
            _ => ControllerSpec::Ga,
        }
    }
    fn planned_generations(&self, state: Option<&Box<NeatCmaes>>, _generations: u32) -> u32 {
        match state.and_then(|s| s.search().map(|search| (s, search))) {
            Some((s, search)) => s
                .generation()
                .saturating_add(generations_left(search.settings(), search.evaluations())),
            None => self
                .neat_generations
                .saturating_add(generations_left(&self.cmaes, 0)),
        }
    }
    fn finished(&self, state: &Box<NeatCmaes>, _done: u32, _generations: u32) -> bool {
        state.exhausted()
    }
    fn mismatch(&self, state: &Box<NeatCmaes>) -> Option<String> {
        state
            .search()
            .and_then(|search| differs(&self.cmaes, search))
    }
}

impl StateView for Box<NeatCmaes> {
    fn generation(&self) -> u32 {
        NeatCmaes::generation(self)
    }
    fn genomes(&self) -> Vec<TaskGenome> {
        NeatCmaes::genomes(self)
    }
    fn best(&self) -> Option<(TaskGenome, f64)> {
        NeatCmaes::best(self)
    }
}

/// The state of a NEAT → CMA-ES run: in its NEAT phase or in its CMA-ES phase.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum NeatCmaes {
    /// NEAT, until it has run its generations.
    #[serde(rename = "neat")]
    Neat(Box<Neat>),
    /// CMA-ES from NEAT's fittest controller.
    #[serde(rename = "cmaes")]
    Cmaes {
        /// Generations NEAT ran before the switch.
        neat_generations: u32,
        /// The search.
        search: Box<PhaseCmaes>,
    },
}

impl NeatCmaes {
    /// Index of the generation to evaluate next, counted over both phases.
    pub fn generation(&self) -> u32 {
        match self {
            NeatCmaes::Neat(neat) => neat.generation(),
            NeatCmaes::Cmaes {
                neat_generations,
                search,
            } => neat_generations + search.generation(),
        }
    }

    /// The current generation as wire genomes: CPPNs, then whole phase fields.
    pub fn genomes(&self) -> Vec<TaskGenome> {
        match self {
            NeatCmaes::Neat(neat) => neat
                .population()
                .iter()
                .cloned()
                .map(TaskGenome::Neat)
                .collect(),
            NeatCmaes::Cmaes { search, .. } => search
                .population()
                .iter()
                .cloned()
                .map(TaskGenome::Ga)
                .collect(),
        }
    }

    /// Whether the whole budget is spent.
    pub fn exhausted(&self) -> bool {
        match self {
            NeatCmaes::Neat(_) => false,
            NeatCmaes::Cmaes { search, .. } => search.exhausted(),
        }
    }

    /// The CMA-ES search, once it has started.
    pub fn search(&self) -> Option<&PhaseCmaes> {
        match self {
            NeatCmaes::Neat(_) => None,
            NeatCmaes::Cmaes { search, .. } => Some(search),
        }
    }

    /// Tells the evaluations of [`NeatCmaes::genomes`]. NEAT's fitness threshold does not end
    /// this run (its budget does); after NEAT's last generation the run switches to CMA-ES.
    pub fn tell(
        &mut self,
        evaluations: &[Evaluation],
        settings: &Settings,
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<GenerationReport, DesignerError> {
        match self {
            NeatCmaes::Neat(neat) => {
                let report = neat.tell(evaluations)?;
                if neat.generation() >= settings.neat_generations {
                    let search = start_cmaes(neat, settings, morphologies, seed)?;
                    *self = NeatCmaes::Cmaes {
                        neat_generations: settings.neat_generations,
                        search: Box::new(search),
                    };
                }
                Ok(report)
            }
            NeatCmaes::Cmaes {
                neat_generations,
                search,
            } => {
                // The run's generation index continues NEAT's.
                let mut report = search.tell(evaluations)?;
                report.generation += *neat_generations;
                Ok(report)
            }
        }
    }

    /// The best genome so far and its fitness: a CPPN in the NEAT phase, a phase field after.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        match self {
            NeatCmaes::Neat(neat) => {
                Algorithm::best(&**neat).map(|(g, f)| (TaskGenome::Neat(g.clone()), f))
            }
            NeatCmaes::Cmaes { search, .. } => {
                Algorithm::best(&**search).map(|(g, f)| (TaskGenome::Ga(g.clone()), f))
            }
        }
    }
}

/// CMA-ES from NEAT's fittest controller: its decoded phase field is the best so far (bit for
/// bit the field NEAT's fitness was measured on), and its offsets on the acting cells are the
/// initial mean. When every NEAT evaluation failed there is nothing to continue from and the
/// search starts from the settings' initial mean.
fn start_cmaes(
    neat: &Neat,
    settings: &Settings,
    morphologies: &[Morphology],
    seed: u64,
) -> Result<PhaseCmaes, DesignerError> {
    let cmaes = PhaseCmaesSettings::clone(&settings.cmaes);
    let Some((genome, fitness)) = neat.best() else {
        return Ok(PhaseCmaes::new(cmaes, None, None, seed)?);
    };
    let morphology = morphologies
        .first()
        .ok_or(DesignerError::NoMorphology(AlgorithmKind::NeatCmaes))?;
    let field = bha_eval::decode::phase_offsets(
        &ControllerSpec::Neat(settings.controller.clone()),
        &TaskGenome::Neat(genome.clone()),
        morphology,
    )
    .map_err(|source| DesignerError::Decode {
        designer: AlgorithmKind::NeatCmaes,
        source,
    })?;
    let mean = cmaes.cells.iter().map(|&c| field[c]).collect();
    Ok(PhaseCmaes::new(
        cmaes,
        Some(mean),
        Some(Elite {
            genome: field,
            fitness,
        }),
        seed,
    )?)
}
