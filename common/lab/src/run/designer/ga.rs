//! The standard GA over the phase offsets themselves: one offset per lattice cell.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::ga::{GaConfig, GaVariant, StandardGa};
use bha_evo::{Algorithm, Evaluation};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::{shared_lattice, AlgorithmKind, Budget, Design, DesignerError, Preset, Told};

/// The GA's settings; planning fits the genome to the morphologies' lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// GA settings.
    pub ga: GaConfig,
}

impl Preset for Settings {
    type Plan = Self;
    fn paper() -> Self {
        Settings {
            ga: GaConfig::paper(),
        }
    }
    fn plan(mut self, budget: &Budget<'_>) -> Result<Self, DesignerError> {
        self.ga.genome_length = shared_lattice(AlgorithmKind::Ga, budget.morphologies)?;
        self.ga.validate()?;
        Ok(self)
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.ga.population_size
    }
    fn ga_variant_mut(&mut self) -> Option<&mut GaVariant> {
        Some(&mut self.ga.variant)
    }
}

impl Design for Settings {
    type Preset = Self;
    type State = Box<StandardGa>;
    fn population(&self) -> usize {
        self.ga.population_size
    }
    fn start(&self, seed: u64) -> Result<Box<StandardGa>, DesignerError> {
        Ok(Box::new(StandardGa::new(self.ga.clone(), seed)?))
    }
    fn tell(
        &self,
        state: &mut Box<StandardGa>,
        evaluations: &[Evaluation],
        _morphologies: &[Morphology],
        _seed: u64,
    ) -> Result<Told, DesignerError> {
        Ok(Told::bred(state.tell(evaluations)?))
    }
    fn controller_spec(&self, _state: &Box<StandardGa>) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn controller_spec_for(&self, _genome: &TaskGenome) -> ControllerSpec {
        ControllerSpec::Ga
    }
}

algorithm_state_view!(Box<StandardGa>, TaskGenome::Ga);
