//! The evaluation context: everything a worker needs besides the genome. Sent once per worker
//! and cached by its content hash (the wire's `context_id`).

use std::sync::OnceLock;

use bha_evo::hyperneat::HyperNeatSettings;
use bha_evo::ControllerSettings;
use bha_sim::{Morphology, SimSettings, World};
use serde::{Deserialize, Serialize};

use crate::{substrate_id, EvalError, MorphologyContext};

/// What a task is evaluated in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EvalContext {
    /// Decode the genome, simulate every morphology, average the tip displacements.
    Simulation(Box<SimulationContext>),
    /// No simulation: the fitness is a cheap pure function of the genome
    /// ([`crate::probe_fitness`]). Measures the dispatcher itself (`bench dispatch`, load tests).
    Probe,
    /// As [`EvalContext::Probe`], after waiting `wait_us` µs without computing: an evaluation of
    /// known duration, to measure how many workers one coordinator keeps busy (`bench dispatch
    /// --eval-ms`).
    TimedProbe {
        /// How long each evaluation waits, in µs.
        wait_us: u64,
    },
    /// Score the morphology each task carries ([`crate::TaskGenome::Morphology`]) under a fixed
    /// uniform-phase controller: a morphology search.
    Morphology(Box<MorphologyContext>),
}

impl EvalContext {
    /// A simulation context ([`SimulationContext::new`]).
    pub fn simulation(
        morphologies: Vec<Morphology>,
        settings: SimSettings,
        controller: ControllerSpec,
    ) -> Self {
        EvalContext::Simulation(Box::new(SimulationContext::new(
            morphologies,
            settings,
            controller,
        )))
    }

    /// How many per-morphology results one task of this context returns: the context's
    /// morphologies, 1 for a morphology-scoring context, 0 for a probe.
    pub fn morphologies_per_task(&self) -> usize {
        match self {
            EvalContext::Simulation(sim) => sim.morphologies.len(),
            EvalContext::Morphology(_) => 1,
            EvalContext::Probe | EvalContext::TimedProbe { .. } => 0,
        }
    }
}

/// The context of a real evaluation.
#[derive(Debug, Serialize, Deserialize)]
pub struct SimulationContext {
    /// The fitness is the mean tip displacement over these (several: the paper's robustness
    /// setting). At least one.
    pub morphologies: Vec<Morphology>,
    /// Simulation settings (profile and every numeric setting).
    pub settings: SimSettings,
    /// How a genome becomes phase offsets.
    pub controller: ControllerSpec,
    /// The morphologies prepared for simulation under `settings`, built on first use and shared
    /// by every evaluation of this context (a generation simulates many controllers on the same
    /// morphologies: their topology is built once, not once per genome).
    #[serde(skip)]
    worlds: OnceLock<Vec<Result<World, String>>>,
    /// [`substrate_id`] of a HyperNEAT controller's substrate, computed on first use.
    #[serde(skip)]
    substrate: OnceLock<Result<Option<String>, EvalError>>,
}

impl SimulationContext {
    /// A context; its worlds are prepared when the first genome is evaluated.
    pub fn new(
        morphologies: Vec<Morphology>,
        settings: SimSettings,
        controller: ControllerSpec,
    ) -> Self {
        SimulationContext {
            morphologies,
            settings,
            controller,
            worlds: OnceLock::new(),
            substrate: OnceLock::new(),
        }
    }

    /// The id of the substrate HyperNEAT genomes must name (`None` for other controllers).
    pub fn substrate_id(&self) -> Result<Option<&str>, EvalError> {
        self.substrate
            .get_or_init(|| match &self.controller {
                ControllerSpec::HyperNeat(settings) => substrate_id(&settings.substrate).map(Some),
                ControllerSpec::Ga | ControllerSpec::Neat(_) => Ok(None),
            })
            .as_ref()
            .map(Option::as_deref)
            .map_err(Clone::clone)
    }

    /// The prepared world of morphology `index` (or why it cannot be simulated).
    pub fn world(&self, index: usize) -> Result<&World, EvalError> {
        let worlds = self.worlds.get_or_init(|| {
            self.morphologies
                .iter()
                .map(|m| World::new(m, &self.settings).map_err(|e| e.to_string()))
                .collect()
        });
        worlds[index]
            .as_ref()
            .map_err(|problem| EvalError::Simulation {
                morphology: self.morphologies[index].name.clone(),
                problem: problem.clone(),
            })
    }
}

impl Clone for SimulationContext {
    /// A copy of the content; the copy prepares its own worlds.
    fn clone(&self) -> Self {
        SimulationContext::new(
            self.morphologies.clone(),
            self.settings.clone(),
            self.controller.clone(),
        )
    }
}

impl PartialEq for SimulationContext {
    /// Equal content (the prepared worlds are derived from it).
    fn eq(&self, other: &Self) -> bool {
        self.morphologies == other.morphologies
            && self.settings == other.settings
            && self.controller == other.controller
    }
}

/// How genomes are decoded into phase offsets; must match the genome kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ControllerSpec {
    /// GA genomes are the offsets themselves, one per lattice cell.
    Ga,
    /// NEAT genomes are CPPNs queried once per cell with (x, y, z, material).
    Neat(ControllerSettings),
    /// HyperNEAT genomes are CPPNs that paint the weights of a substrate network, which is then
    /// queried once per cell.
    #[serde(rename = "hyperneat")]
    HyperNeat(Box<HyperNeatSettings>),
}

impl ControllerSpec {
    /// The genome kind this controller decodes, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerSpec::Ga => "ga",
            ControllerSpec::Neat(_) => "neat",
            ControllerSpec::HyperNeat(_) => "hyperneat",
        }
    }
}
