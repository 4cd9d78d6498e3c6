//! NEAT: a CPPN maps each cell's (x, y, z, material) to its phase offset.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::{Algorithm, ControllerSettings, Evaluation, Neat, NeatConfig};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::{Budget, Design, DesignerError, Preset, Told};

/// NEAT's settings: the same before and after planning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The NEAT configuration (neat-python's, paper preset).
    pub neat: Box<NeatConfig>,
    /// How a CPPN becomes phase offsets.
    pub controller: ControllerSettings,
}

impl Preset for Settings {
    type Plan = Self;
    fn paper() -> Self {
        Settings {
            neat: Box::new(NeatConfig::paper()),
            controller: ControllerSettings::paper(),
        }
    }
    fn plan(self, _budget: &Budget<'_>) -> Result<Self, DesignerError> {
        self.neat.validate()?;
        self.controller.validate(&self.neat.genome)?;
        Ok(self)
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.neat.pop_size
    }
    fn neat_config_mut(&mut self) -> Option<&mut NeatConfig> {
        Some(&mut self.neat)
    }
}

impl Design for Settings {
    type Preset = Self;
    type State = Box<Neat>;
    fn population(&self) -> usize {
        self.neat.pop_size
    }
    fn start(&self, seed: u64) -> Result<Box<Neat>, DesignerError> {
        Ok(Box::new(Neat::new(NeatConfig::clone(&self.neat), seed)?))
    }
    fn tell(
        &self,
        state: &mut Box<Neat>,
        evaluations: &[Evaluation],
        _morphologies: &[Morphology],
        _seed: u64,
    ) -> Result<Told, DesignerError> {
        tell_to_threshold(state, evaluations)
    }
    fn controller_spec(&self, _state: &Box<Neat>) -> ControllerSpec {
        ControllerSpec::Neat(self.controller.clone())
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Neat(self.controller.clone())
    }
    fn controller_spec_for(&self, _genome: &TaskGenome) -> ControllerSpec {
        ControllerSpec::Neat(self.controller.clone())
    }
}

algorithm_state_view!(Box<Neat>, TaskGenome::Neat);

/// Tells NEAT a generation, stopping as neat-python does when the evaluations meet the
/// config's fitness threshold: the generation is recorded and nothing is bred.
pub fn tell_to_threshold(
    neat: &mut Neat,
    evaluations: &[Evaluation],
) -> Result<Told, DesignerError> {
    if neat.reaches_threshold(evaluations) {
        Ok(Told {
            report: neat.conclude(evaluations)?,
            reached_threshold: true,
        })
    } else {
        Ok(Told::bred(neat.tell(evaluations)?))
    }
}
