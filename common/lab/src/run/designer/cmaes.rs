//! CMA-ES over the phase offsets of the acting cells, bounded by a budget of evaluations.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::cmaes::{PhaseCmaes, PhaseCmaesSettings};
use bha_evo::ga::GaConfig;
use bha_evo::{Algorithm, Evaluation};
use bha_sim::{Morphology, PhaseUnit, SimSettings};
use serde::{Deserialize, Serialize};

use super::{
    acting_cells, shared_lattice, AlgorithmKind, Budget, Design, DesignerError, Preset, StateView,
    Told,
};

/// CMA-ES's settings. Planning derives the search's `cells`, `lattice_cells`, `period` and
/// `evaluations` from the morphologies, the profile and the budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Genomes per generation of the budget: the run may make `generations × population`
    /// evaluations. CMA-ES's own generation size is `cmaes.strategy.population_size` (λ;
    /// absent: Hansen's default for the dimension).
    pub population: usize,
    /// The search.
    pub cmaes: Box<PhaseCmaesSettings>,
}

impl Preset for Settings {
    type Plan = Self;
    /// σ₀ = 0.25 periods from a zero mean (all cells in phase, the best uniform field's
    /// neighbourhood), sep-CMA-ES with Hansen's λ; the GA's population for the budget.
    fn paper() -> Self {
        Settings {
            population: GaConfig::paper().population_size,
            cmaes: Box::new(PhaseCmaesSettings::default()),
        }
    }
    fn plan(mut self, budget: &Budget<'_>) -> Result<Self, DesignerError> {
        let evaluations = u64::from(budget.generations) * self.population as u64;
        fit(
            &mut self.cmaes,
            AlgorithmKind::Cmaes,
            budget.simulation,
            budget.morphologies,
            evaluations,
        )?;
        Ok(self)
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.population
    }
    fn cmaes_mut(&mut self) -> Option<&mut PhaseCmaesSettings> {
        Some(&mut self.cmaes)
    }
}

impl Design for Settings {
    type Preset = Self;
    type State = Box<PhaseCmaes>;
    const BUDGETED: bool = true;
    fn population(&self) -> usize {
        self.population
    }
    fn start(&self, seed: u64) -> Result<Box<PhaseCmaes>, DesignerError> {
        Ok(Box::new(PhaseCmaes::new(
            PhaseCmaesSettings::clone(&self.cmaes),
            None,
            None,
            seed,
        )?))
    }
    fn tell(
        &self,
        state: &mut Box<PhaseCmaes>,
        evaluations: &[Evaluation],
        _morphologies: &[Morphology],
        _seed: u64,
    ) -> Result<Told, DesignerError> {
        Ok(Told::bred(state.tell(evaluations)?))
    }
    fn controller_spec(&self, _state: &Box<PhaseCmaes>) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn controller_spec_for(&self, _genome: &TaskGenome) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn planned_generations(&self, state: Option<&Box<PhaseCmaes>>, _generations: u32) -> u32 {
        match state {
            Some(s) => s
                .generation()
                .saturating_add(generations_left(s.settings(), s.evaluations())),
            None => generations_left(&self.cmaes, 0),
        }
    }
    fn finished(&self, state: &Box<PhaseCmaes>, _done: u32, _generations: u32) -> bool {
        state.exhausted()
    }
    fn mismatch(&self, state: &Box<PhaseCmaes>) -> Option<String> {
        differs(&self.cmaes, state)
    }
}

algorithm_state_view!(Box<PhaseCmaes>, TaskGenome::Ga);

/// The generations of λ samples a search of `settings` has left after `done` evaluations,
/// the last one cut to the budget.
pub fn generations_left(settings: &PhaseCmaesSettings, done: u64) -> u32 {
    let lambda = settings.strategy.lambda(settings.cells.len()).max(1) as u64;
    let left = settings.evaluations.saturating_sub(done);
    u32::try_from(left.div_ceil(lambda)).unwrap_or(u32::MAX)
}

/// Fits a search to the run: one phase field for all morphologies (the same lattice, as for
/// the GA), searched on the cells that act in any of them, in the profile's phase unit, with
/// `evaluations` to spend; then checks it.
pub fn fit(
    cmaes: &mut PhaseCmaesSettings,
    designer: AlgorithmKind,
    simulation: &SimSettings,
    morphologies: &[Morphology],
    evaluations: u64,
) -> Result<(), DesignerError> {
    cmaes.period = match simulation.phase_unit {
        PhaseUnit::Periods => 1.0,
        PhaseUnit::Radians => std::f64::consts::TAU,
    };
    cmaes.evaluations = evaluations;
    cmaes.lattice_cells = shared_lattice(designer, morphologies)?;
    let mut acting: Vec<usize> = morphologies.iter().flat_map(acting_cells).collect();
    acting.sort_unstable();
    acting.dedup();
    cmaes.cells = acting;
    cmaes.validate("cmaes")?;
    Ok(())
}

/// `None` when a checkpoint's search has the config's settings, else what differs.
pub fn differs(expected: &PhaseCmaesSettings, search: &PhaseCmaes) -> Option<String> {
    (search.settings() != expected)
        .then(|| "its CMA-ES settings differ from config.toml's [designer.cmaes]".into())
}
