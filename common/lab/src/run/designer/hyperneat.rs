//! HyperNEAT: NEAT over CPPNs that paint the weights of a substrate network, which maps each
//! cell's (x, y, z, material) to its phase offset.

use bha_eval::{substrate_id, ControllerSpec, TaskGenome};
use bha_evo::hyperneat::{self, HyperNeatSettings, Substrate};
use bha_evo::{Algorithm, Evaluation, Neat, NeatConfig};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::neat::tell_to_threshold;
use super::{Budget, Design, DesignerError, Preset, StateView, Told};

/// HyperNEAT's settings: the same before and after planning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The NEAT configuration of the CPPNs (paper preset: the same as NEAT's).
    pub neat: Box<NeatConfig>,
    /// The substrate, the weight mapping and the CPPN evaluation.
    pub hyperneat: Box<HyperNeatSettings>,
}

/// HyperNEAT's state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    /// NEAT over the CPPNs.
    pub neat: Box<Neat>,
    /// [`substrate_id`] of the substrate the CPPNs paint, named by every genome sent.
    pub substrate: String,
}

impl Preset for Settings {
    type Plan = Self;
    fn paper() -> Self {
        Settings {
            neat: Box::new(hyperneat::paper_config()),
            hyperneat: Box::new(HyperNeatSettings::paper()),
        }
    }
    fn plan(self, _budget: &Budget<'_>) -> Result<Self, DesignerError> {
        self.neat.validate()?;
        self.hyperneat.validate(&self.neat.genome)?;
        Ok(self)
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.neat.pop_size
    }
    fn neat_config_mut(&mut self) -> Option<&mut NeatConfig> {
        Some(&mut self.neat)
    }
    fn substrate_mut(&mut self) -> Option<&mut Substrate> {
        Some(&mut self.hyperneat.substrate)
    }
}

impl Design for Settings {
    type Preset = Self;
    type State = State;
    fn population(&self) -> usize {
        self.neat.pop_size
    }
    fn start(&self, seed: u64) -> Result<State, DesignerError> {
        Ok(State {
            neat: Box::new(Neat::new(NeatConfig::clone(&self.neat), seed)?),
            substrate: substrate_id(&self.hyperneat.substrate)
                .map_err(|e| DesignerError::Substrate(e.to_string()))?,
        })
    }
    fn tell(
        &self,
        state: &mut State,
        evaluations: &[Evaluation],
        _morphologies: &[Morphology],
        _seed: u64,
    ) -> Result<Told, DesignerError> {
        tell_to_threshold(&mut state.neat, evaluations)
    }
    fn controller_spec(&self, _state: &State) -> ControllerSpec {
        ControllerSpec::HyperNeat(self.hyperneat.clone())
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::HyperNeat(self.hyperneat.clone())
    }
    fn controller_spec_for(&self, _genome: &TaskGenome) -> ControllerSpec {
        ControllerSpec::HyperNeat(self.hyperneat.clone())
    }
}

impl StateView for State {
    fn generation(&self) -> u32 {
        Algorithm::generation(&*self.neat)
    }
    fn genomes(&self) -> Vec<TaskGenome> {
        self.neat
            .population()
            .iter()
            .map(|g| TaskGenome::HyperNeat {
                cppn: g.clone(),
                substrate: self.substrate.clone(),
            })
            .collect()
    }
    fn best(&self) -> Option<(TaskGenome, f64)> {
        Algorithm::best(&*self.neat).map(|(g, f)| {
            (
                TaskGenome::HyperNeat {
                    cppn: g.clone(),
                    substrate: self.substrate.clone(),
                },
                f,
            )
        })
    }
}
