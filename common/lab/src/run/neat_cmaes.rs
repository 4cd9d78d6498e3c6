//! The NEAT → CMA-ES designer: NEAT finds the pattern of a phase field fast, CMA-ES polishes
//! it. NEAT runs its share of the evaluation budget; then its fittest controller is decoded on
//! the run's first morphology, and CMA-ES continues from that phase field (its offsets on the
//! acting cells are the initial mean, the field itself the best so far) for the rest.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::cmaes::{PhaseCmaes, PhaseCmaesSettings};
use bha_evo::ga::Elite;
use bha_evo::{Algorithm, ControllerSettings, Evaluation, EvoError, GenerationReport, Neat};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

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

/// What the switch from NEAT to CMA-ES needs besides the NEAT state.
pub struct Switch<'a> {
    /// NEAT generations before the switch.
    pub neat_generations: u32,
    /// How NEAT's genomes are decoded.
    pub controller: &'a ControllerSettings,
    /// The CMA-ES settings (budget: the evaluations NEAT leaves).
    pub cmaes: &'a PhaseCmaesSettings,
    /// The run's morphologies; NEAT's best is decoded on the first (the CMA-ES genome is one
    /// phase field for all of them, as the GA's).
    pub morphologies: &'a [Morphology],
    /// The run's seed.
    pub seed: u64,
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

    /// How workers decode the current generation.
    pub fn controller_spec(&self, controller: &ControllerSettings) -> ControllerSpec {
        match self {
            NeatCmaes::Neat(_) => ControllerSpec::Neat(controller.clone()),
            NeatCmaes::Cmaes { .. } => ControllerSpec::Ga,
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
        switch: &Switch<'_>,
    ) -> Result<GenerationReport, EvoError> {
        match self {
            NeatCmaes::Neat(neat) => {
                let report = neat.tell(evaluations)?;
                if neat.generation() >= switch.neat_generations {
                    let search = start_cmaes(neat, switch)?;
                    *self = NeatCmaes::Cmaes {
                        neat_generations: switch.neat_generations,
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
            NeatCmaes::Neat(neat) => neat.best().map(|(g, f)| (TaskGenome::Neat(g.clone()), f)),
            NeatCmaes::Cmaes { search, .. } => {
                search.best().map(|(g, f)| (TaskGenome::Ga(g.clone()), f))
            }
        }
    }
}

/// CMA-ES from NEAT's fittest controller: its decoded phase field is the best so far (bit for
/// bit the field NEAT's fitness was measured on), and its offsets on the acting cells are the
/// initial mean. When every NEAT evaluation failed there is nothing to continue from and the
/// search starts from the settings' initial mean.
fn start_cmaes(neat: &Neat, switch: &Switch<'_>) -> Result<PhaseCmaes, EvoError> {
    let Some((genome, fitness)) = neat.best() else {
        return PhaseCmaes::new(switch.cmaes.clone(), None, None, switch.seed);
    };
    let morphology = switch
        .morphologies
        .first()
        .ok_or_else(|| EvoError::Config {
            field: "--morphology".into(),
            problem: "a NEAT → CMA-ES run needs a morphology to decode NEAT's best on".into(),
        })?;
    let field = bha_eval::decode::phase_offsets(
        &ControllerSpec::Neat(switch.controller.clone()),
        &TaskGenome::Neat(genome.clone()),
        morphology,
    )
    .map_err(|e| EvoError::Config {
        field: "neat-cmaes switch".into(),
        problem: format!("NEAT's best genome does not decode: {e}"),
    })?;
    let mean = switch.cmaes.cells.iter().map(|&c| field[c]).collect();
    PhaseCmaes::new(
        switch.cmaes.clone(),
        Some(mean),
        Some(Elite {
            genome: field,
            fitness,
        }),
        switch.seed,
    )
}
