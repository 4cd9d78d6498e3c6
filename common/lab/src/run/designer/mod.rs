//! The controller designers of a run: NEAT, HyperNEAT (the same NEAT over CPPN genomes, decoded
//! through a substrate), the standard GA, CMA-ES over the phase offsets of the acting cells, and
//! NEAT → CMA-ES. Each lives in its own module and owns three types:
//!
//! * its preset ([`Preset`]): what a user sets (the paper's values, `--population`,
//!   `--neat-config`, ...), before the run is known;
//! * its settings ([`Design`]): the preset planned once for a run's budget and morphologies
//!   ([`Preset::plan`]), as written in `config.toml` (`[designer]`); every derived value (the
//!   GA's genome length, CMA-ES's cells and budget, NEAT → CMA-ES's switch) is set here;
//! * its state ([`Design::State`]): serialised whole into every checkpoint.
//!
//! A running designer ([`Running`]) holds its settings beside its state, so it is always told
//! with its own. The one table at the foot of this file names the designers: the enums the rest
//! of the crate uses ([`AlgorithmKind`], [`DesignerPreset`], [`DesignerSettings`],
//! [`DesignerState`], [`Designer`]), their serialised names, command-line values and display
//! names (`Ga = "ga" ("SGA") => ga::Settings`) all come from it. Adding a designer is one module and one line of the table.
//!
//! NEAT, HyperNEAT and the GA run a fixed number of generations of a fixed size. CMA-ES and
//! NEAT → CMA-ES are bounded by a budget of evaluations instead (`generations × population`,
//! the same budget the others spend), because CMA-ES's own generation size λ is not the run's
//! population: they run as many generations as the budget allows, the last one cut to fit.

/// [`StateView`] of a state that is one boxed [`bha_evo::Algorithm`] whose genomes travel as
/// `$wrap` (a [`TaskGenome`] variant): the GA's, NEAT's and CMA-ES's states.
macro_rules! algorithm_state_view {
    ($state:ty, $wrap:path) => {
        impl super::StateView for $state {
            fn generation(&self) -> u32 {
                bha_evo::Algorithm::generation(&**self)
            }
            fn genomes(&self) -> Vec<bha_eval::TaskGenome> {
                bha_evo::Algorithm::population(&**self)
                    .iter()
                    .cloned()
                    .map($wrap)
                    .collect()
            }
            fn best(&self) -> Option<(bha_eval::TaskGenome, f64)> {
                bha_evo::Algorithm::best(&**self).map(|(g, f)| ($wrap(g.clone()), f))
            }
        }
    };
}

mod cmaes;
mod error;
mod ga;
mod hyperneat;
mod neat;
mod neat_cmaes;
#[cfg(test)]
mod probe;
#[macro_use]
mod table;
mod views;

use std::fmt::{self, Debug};

use bha_eval::{ControllerSpec, EvalError, TaskGenome};
use bha_evo::cmaes::PhaseCmaesSettings;
use bha_evo::ga::GaVariant;
use bha_evo::hyperneat::Substrate;
use bha_evo::{Evaluation, GenerationReport, NeatConfig};
use bha_sim::{Morphology, SimSettings};
use serde::de::DeserializeOwned;
use serde::Serialize;

pub use self::cmaes::Settings as CmaesSettings;
pub use self::error::DesignerError;
pub use self::ga::Settings as GaSettings;
pub use self::hyperneat::{Settings as HyperNeatDesignerSettings, State as HyperNeatState};
pub use self::neat::Settings as NeatSettings;
pub use self::neat_cmaes::{
    NeatCmaes, Preset as NeatCmaesPreset, Settings as NeatCmaesSettings, DEFAULT_NEAT_SHARE,
};

/// What a preset is planned for: the run's size, simulation settings and morphologies.
#[derive(Clone, Copy, Debug)]
pub struct Budget<'a> {
    /// The run's generations (for the budgeted designers: `generations × population`
    /// evaluations).
    pub generations: u32,
    /// The simulation settings (the phase unit sets CMA-ES's period).
    pub simulation: &'a SimSettings,
    /// The morphologies the fitness is averaged over.
    pub morphologies: &'a [Morphology],
}

/// A designer's settings before a run is planned: the paper's values and what a user may set
/// over them. The accessors a designer does not have return `None`.
pub trait Preset: Clone + Debug + PartialEq {
    /// The settings this preset plans into.
    type Plan: Design;
    /// The paper's settings (or, for a designer the paper does not have, its documented
    /// defaults).
    fn paper() -> Self;
    /// Plans the run: derives every value that depends on the run and checks every value.
    fn plan(self, budget: &Budget<'_>) -> Result<Self::Plan, DesignerError>;
    /// Genomes per generation (for the budgeted designers: of the budget).
    fn population_mut(&mut self) -> &mut usize;
    /// The NEAT config (NEAT, HyperNEAT, NEAT → CMA-ES).
    fn neat_config_mut(&mut self) -> Option<&mut NeatConfig> {
        None
    }
    /// NEAT's share of the evaluation budget (NEAT → CMA-ES).
    fn neat_share_mut(&mut self) -> Option<&mut f64> {
        None
    }
    /// The CMA-ES settings (CMA-ES, NEAT → CMA-ES).
    fn cmaes_mut(&mut self) -> Option<&mut PhaseCmaesSettings> {
        None
    }
    /// How the GA breeds (GA).
    fn ga_variant_mut(&mut self) -> Option<&mut GaVariant> {
        None
    }
    /// The substrate the CPPNs paint (HyperNEAT).
    fn substrate_mut(&mut self) -> Option<&mut Substrate> {
        None
    }
}

/// A designer's settings, planned for a run ([`Preset::plan`]): what `config.toml` holds.
pub trait Design: Clone + Debug + PartialEq + Serialize + DeserializeOwned {
    /// The preset these settings are planned from.
    type Preset: Preset<Plan = Self>;
    /// The designer's state, serialised whole into every checkpoint.
    type State: StateView + Clone + Debug + Serialize + DeserializeOwned;
    /// Whether the designer is bounded by a budget of evaluations rather than by a number of
    /// generations of the run's population size.
    const BUDGETED: bool = false;
    /// Genomes per generation (for the budgeted designers: of the budget).
    fn population(&self) -> usize;
    /// A new state at generation 0.
    fn start(&self, seed: u64) -> Result<Self::State, DesignerError>;
    /// Tells the evaluations of the state's genomes and breeds the next generation.
    /// `morphologies` and `seed` are the run's.
    fn tell(
        &self,
        state: &mut Self::State,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, DesignerError>;
    /// How workers decode the state's current genomes.
    fn controller_spec(&self, state: &Self::State) -> ControllerSpec;
    /// How workers decode the genomes a run ends with (its fittest controller).
    fn final_controller_spec(&self) -> ControllerSpec;
    /// How workers decode `genome` (a genome of this designer, of any generation).
    fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec;
    /// The generations the whole run has, from `state` on (from the start when `None`):
    /// `generations` for the designers of fixed generations.
    fn planned_generations(&self, _state: Option<&Self::State>, generations: u32) -> u32 {
        generations
    }
    /// Whether a run of `generations` generations is over after `generations_done`.
    fn finished(&self, _state: &Self::State, generations_done: u32, generations: u32) -> bool {
        generations_done >= generations
    }
    /// `None` when `state` belongs to a run with these settings, else what differs.
    fn mismatch(&self, _state: &Self::State) -> Option<String> {
        None
    }
}

/// What any designer's state tells without its settings.
pub trait StateView: Debug {
    /// Index of the generation to evaluate next.
    fn generation(&self) -> u32;
    /// The current generation as wire genomes, in population order.
    fn genomes(&self) -> Vec<TaskGenome>;
    /// The best genome seen so far, as a wire genome, and its fitness.
    fn best(&self) -> Option<(TaskGenome, f64)>;
}

/// A designer at work: its settings and its state, told together.
#[derive(Clone, Debug)]
pub struct Running<D: Design> {
    settings: D,
    state: D::State,
}

impl<D: Design> Running<D> {
    /// The settings the state runs with.
    pub fn settings(&self) -> &D {
        &self.settings
    }

    /// The state, as checkpointed.
    pub fn state(&self) -> &D::State {
        &self.state
    }
}

/// What telling a generation gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Told {
    /// The statistics of the evaluated generation.
    pub report: GenerationReport,
    /// The fitness threshold is met: the run ends with this generation.
    pub reached_threshold: bool,
}

impl Told {
    /// A generation told, the next bred.
    pub fn bred(report: GenerationReport) -> Self {
        Told {
            report,
            reached_threshold: false,
        }
    }
}

impl AlgorithmKind {
    /// The designer named `name` (`ga`, `neat`, `hyperneat`, `cmaes`, `neat-cmaes`).
    pub fn from_name(name: &str) -> Option<AlgorithmKind> {
        AlgorithmKind::ALL
            .iter()
            .copied()
            .find(|k| k.name() == name)
    }

    /// Every designer's name, in the order of the table (for messages).
    pub fn names() -> String {
        let names: Vec<&str> = AlgorithmKind::ALL.iter().map(|k| k.name()).collect();
        names.join(", ")
    }
}

impl fmt::Display for AlgorithmKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The command line's `--algorithm` values: the table's names, its lines as help.
#[cfg(feature = "clap")]
impl clap::ValueEnum for AlgorithmKind {
    fn value_variants<'a>() -> &'a [Self] {
        AlgorithmKind::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.summary()))
    }
}

impl DesignerSettings {
    /// The evaluations a run of `generations` generations may make.
    pub fn budget(&self, generations: u32) -> u64 {
        u64::from(generations) * self.population() as u64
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

impl Designer {
    /// The best fitness seen so far, in voxel lengths.
    pub fn best_fitness(&self) -> Option<f64> {
        self.best().map(|(_, f)| f)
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

/// The cells of the one lattice every morphology shares (the GA's and CMA-ES's genome is one
/// phase field for all of them); `designer` names who needs it in the error.
fn shared_lattice(
    designer: AlgorithmKind,
    morphologies: &[Morphology],
) -> Result<usize, DesignerError> {
    let cells = morphologies.first().map_or(0, Morphology::cell_count);
    match morphologies.iter().find(|m| m.cell_count() != cells) {
        Some(m) => Err(DesignerError::Lattice {
            designer,
            name: m.name.clone(),
            cells: m.cell_count(),
            first: cells,
        }),
        None => Ok(cells),
    }
}

designers! {
    /// The standard GA over the phase offsets themselves.
    Ga = "ga" ("SGA") => ga::Settings,
    /// NEAT: a CPPN maps each cell's (x, y, z, material) to its phase offset.
    Neat = "neat" ("NEAT") => neat::Settings,
    /// HyperNEAT: a CPPN paints the weights of the 4-13-1 substrate network, which maps the
    /// cells.
    HyperNeat = "hyperneat" ("HyperNEAT") => hyperneat::Settings,
    /// CMA-ES (sep-CMA-ES by default) over the phase offsets of the acting cells.
    Cmaes = "cmaes" ("CMA-ES") => cmaes::Settings,
    /// NEAT for a share of the evaluation budget, then CMA-ES from NEAT's fittest phase field.
    NeatCmaes = "neat-cmaes" ("NEAT → CMA-ES") => neat_cmaes::Settings,
    #[cfg(test)]
    /// A test-only designer: the GA's genome, every offset the same, one step per generation.
    Probe = "probe" ("probe") => probe::Settings,
}
