//! The operations of the designer enums, written once over the traits every designer
//! implements: each enum hands out its variant as a trait object ([`super::table`]), and the
//! methods here call it.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::cmaes::PhaseCmaesSettings;
use bha_evo::ga::GaVariant;
use bha_evo::hyperneat::Substrate;
use bha_evo::{Evaluation, NeatConfig};
use bha_sim::Morphology;

use super::{
    AlgorithmKind, Design, Designer, DesignerError, DesignerPreset, DesignerSettings,
    DesignerState, Preset, Running, StateView, Told,
};

/// The settings of a preset a user may set, whichever designer's.
pub trait PresetAccess {
    /// [`Preset::population_mut`].
    fn population(&mut self) -> &mut usize;
    /// [`Preset::neat_config_mut`].
    fn neat_config(&mut self) -> Option<&mut NeatConfig>;
    /// [`Preset::neat_share_mut`].
    fn neat_share(&mut self) -> Option<&mut f64>;
    /// [`Preset::cmaes_mut`].
    fn cmaes(&mut self) -> Option<&mut PhaseCmaesSettings>;
    /// [`Preset::ga_variant_mut`].
    fn ga_variant(&mut self) -> Option<&mut GaVariant>;
    /// [`Preset::substrate_mut`].
    fn substrate(&mut self) -> Option<&mut Substrate>;
}

impl<P: Preset> PresetAccess for P {
    fn population(&mut self) -> &mut usize {
        self.population_mut()
    }
    fn neat_config(&mut self) -> Option<&mut NeatConfig> {
        self.neat_config_mut()
    }
    fn neat_share(&mut self) -> Option<&mut f64> {
        self.neat_share_mut()
    }
    fn cmaes(&mut self) -> Option<&mut PhaseCmaesSettings> {
        self.cmaes_mut()
    }
    fn ga_variant(&mut self) -> Option<&mut GaVariant> {
        self.ga_variant_mut()
    }
    fn substrate(&mut self) -> Option<&mut Substrate> {
        self.substrate_mut()
    }
}

/// Planned settings, whichever designer's.
pub trait SettingsView {
    /// [`Design::population`].
    fn population(&self) -> usize;
    /// [`Design::planned_generations`] from the start.
    fn planned_generations(&self, generations: u32) -> u32;
    /// [`Design::controller_spec_for`].
    fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec;
    /// [`Design::final_controller_spec`].
    fn final_controller_spec(&self) -> ControllerSpec;
}

impl<D: Design> SettingsView for D {
    fn population(&self) -> usize {
        Design::population(self)
    }
    fn planned_generations(&self, generations: u32) -> u32 {
        Design::planned_generations(self, None, generations)
    }
    fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec {
        Design::controller_spec_for(self, genome)
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        Design::final_controller_spec(self)
    }
}

/// A running designer, whichever it is.
pub trait RunningView {
    /// Its state.
    fn state_view(&self) -> &dyn StateView;
    /// [`Design::finished`].
    fn finished(&self, generations_done: u32, generations: u32) -> bool;
    /// [`Design::planned_generations`] from the current state.
    fn planned_generations(&self, generations: u32) -> u32;
    /// [`Design::controller_spec`].
    fn controller_spec(&self) -> ControllerSpec;
    /// [`Design::tell`].
    fn tell(
        &mut self,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, DesignerError>;
}

impl<D: Design> RunningView for Running<D> {
    fn state_view(&self) -> &dyn StateView {
        &self.state
    }
    fn finished(&self, generations_done: u32, generations: u32) -> bool {
        self.settings
            .finished(&self.state, generations_done, generations)
    }
    fn planned_generations(&self, generations: u32) -> u32 {
        self.settings
            .planned_generations(Some(&self.state), generations)
    }
    fn controller_spec(&self) -> ControllerSpec {
        self.settings.controller_spec(&self.state)
    }
    fn tell(
        &mut self,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, DesignerError> {
        self.settings
            .tell(&mut self.state, evaluations, morphologies, seed)
    }
}

/// A designer of `settings` at generation 0.
pub fn running<D: Design>(settings: D, seed: u64) -> Result<Running<D>, DesignerError> {
    let state = settings.start(seed)?;
    Ok(Running { settings, state })
}

/// A designer of `settings` continuing from a checkpoint's `state`, unless the state is not
/// one of a run with these settings.
pub fn resumed<D: Design>(settings: D, state: D::State) -> Result<Running<D>, String> {
    match settings.mismatch(&state) {
        Some(problem) => Err(problem),
        None => Ok(Running { settings, state }),
    }
}

/// The designers whose preset has a setting (`has` finds it), for messages.
fn having(has: impl Fn(&mut dyn PresetAccess) -> bool) -> String {
    let names: Vec<&str> = AlgorithmKind::ALL
        .iter()
        .filter(|&&k| has(DesignerPreset::paper(k).access()))
        .map(|k| k.name())
        .collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => names.join(""),
    }
}

impl DesignerPreset {
    /// Genomes per generation (for the budgeted designers: of the budget).
    pub fn population(&self) -> usize {
        *self.clone().access().population()
    }

    /// Sets the genomes per generation.
    pub fn set_population(&mut self, n: usize) {
        *self.access().population() = n;
    }

    /// The error of a setting this designer does not have.
    fn not_a_setting(
        &self,
        setting: &'static str,
        has: impl Fn(&mut dyn PresetAccess) -> bool,
    ) -> DesignerError {
        DesignerError::NotASetting {
            setting,
            designer: self.kind(),
            accepted: having(has),
        }
    }

    /// Replaces the NEAT config (NEAT, HyperNEAT, NEAT → CMA-ES).
    pub fn set_neat_config(&mut self, config: NeatConfig) -> Result<(), DesignerError> {
        match self.access().neat_config() {
            Some(c) => {
                *c = config;
                Ok(())
            }
            None => Err(self.not_a_setting("neat_config", |p| p.neat_config().is_some())),
        }
    }

    /// Sets NEAT's share of the evaluation budget, strictly between 0 and 1 (NEAT → CMA-ES).
    pub fn set_neat_share(&mut self, share: f64) -> Result<(), DesignerError> {
        match self.access().neat_share() {
            Some(s) => {
                check_share(share)?;
                *s = share;
                Ok(())
            }
            None => Err(self.not_a_setting("neat_share", |p| p.neat_share().is_some())),
        }
    }

    /// Sets CMA-ES's initial step size σ₀ in periods of the actuation, finite and above 0
    /// (CMA-ES, NEAT → CMA-ES).
    pub fn set_sigma0(&mut self, sigma0: f64) -> Result<(), DesignerError> {
        match self.access().cmaes() {
            Some(c) => {
                if !(sigma0.is_finite() && sigma0 > 0.0) {
                    return Err(DesignerError::OutOfRange {
                        setting: "sigma0",
                        value: sigma0.to_string(),
                        problem: "CMA-ES's initial step size must be finite and above 0 \
                                  (in periods)",
                    });
                }
                c.sigma0_periods = sigma0;
                Ok(())
            }
            None => Err(self.not_a_setting("sigma0", |p| p.cmaes().is_some())),
        }
    }

    /// Sets how the GA breeds: the standard GA or the paper's authors' script (GA).
    pub fn set_ga_variant(&mut self, variant: GaVariant) -> Result<(), DesignerError> {
        match self.access().ga_variant() {
            Some(v) => {
                *v = variant;
                Ok(())
            }
            None => Err(self.not_a_setting("ga_variant", |p| p.ga_variant().is_some())),
        }
    }

    /// Replaces the substrate the CPPNs paint (HyperNEAT).
    pub fn set_substrate(&mut self, substrate: Substrate) -> Result<(), DesignerError> {
        match self.access().substrate() {
            Some(s) => {
                *s = substrate;
                Ok(())
            }
            None => Err(self.not_a_setting("substrate", |p| p.substrate().is_some())),
        }
    }
}

/// Checks NEAT's share of the evaluation budget: strictly between 0 and 1.
pub fn check_share(share: f64) -> Result<(), DesignerError> {
    if share.is_finite() && share > 0.0 && share < 1.0 {
        Ok(())
    } else {
        Err(DesignerError::OutOfRange {
            setting: "neat_share",
            value: share.to_string(),
            problem: "NEAT's share of the evaluation budget must lie strictly between 0 and 1",
        })
    }
}

impl DesignerSettings {
    /// Genomes per generation (for the budgeted designers: of the budget).
    pub fn population(&self) -> usize {
        self.view().population()
    }

    /// The generations a run of `generations` generations has: as many for the designers of
    /// fixed generations; for the budgeted ones as many as their budget allows. For progress.
    pub fn planned_generations(&self, generations: u32) -> u32 {
        self.view().planned_generations(generations)
    }

    /// How workers decode the genomes a run ends with (its fittest controller, as the
    /// robustness set and the published trials re-evaluate it).
    pub fn controller_spec(&self) -> ControllerSpec {
        self.view().final_controller_spec()
    }

    /// How workers decode `genome`, a genome of this designer.
    pub fn controller_spec_for(&self, genome: &TaskGenome) -> ControllerSpec {
        self.view().controller_spec_for(genome)
    }
}

impl DesignerState {
    /// Index of the generation to evaluate next.
    pub fn generation(&self) -> u32 {
        self.view().generation()
    }

    /// The current generation as wire genomes, in population order.
    pub fn genomes(&self) -> Vec<TaskGenome> {
        self.view().genomes()
    }

    /// The best genome seen so far, as a wire genome, and its fitness.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        self.view().best()
    }
}

impl Designer {
    /// A new designer of `settings` at generation 0.
    pub fn new(settings: &DesignerSettings, seed: u64) -> Result<Self, DesignerError> {
        settings.start(seed)
    }

    /// Index of the generation to evaluate next.
    pub fn generation(&self) -> u32 {
        self.view().state_view().generation()
    }

    /// The current generation as wire genomes, in population order.
    pub fn genomes(&self) -> Vec<TaskGenome> {
        self.view().state_view().genomes()
    }

    /// The best genome seen so far, as a wire genome, and its fitness.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        self.view().state_view().best()
    }

    /// Whether a run of `generations` generations (the run's size) is over after
    /// `generations_done`: for the budgeted designers, when their budget is spent.
    pub fn finished(&self, generations_done: u32, generations: u32) -> bool {
        self.view().finished(generations_done, generations)
    }

    /// The generations the whole run will have, `generations` for the designers of fixed
    /// generations; for the budgeted ones as many as their budget allows (for progress).
    pub fn planned_generations(&self, generations: u32) -> u32 {
        self.view().planned_generations(generations)
    }

    /// How workers decode the current generation's genomes.
    pub fn controller_spec(&self) -> ControllerSpec {
        self.view().controller_spec()
    }

    /// Tells the evaluations of [`Designer::genomes`] and breeds the next generation. NEAT
    /// and HyperNEAT stop as neat-python does when the evaluations meet the config's
    /// `fitness_criterion`/`fitness_threshold` (unless `no_fitness_termination`): the
    /// generation is recorded, nothing is bred, and [`Told::reached_threshold`] is set.
    /// `morphologies` and `seed` are the run's: NEAT → CMA-ES decodes NEAT's fittest genome on
    /// the first morphology when it switches to CMA-ES.
    pub fn tell(
        &mut self,
        evaluations: &[Evaluation],
        morphologies: &[Morphology],
        seed: u64,
    ) -> Result<Told, DesignerError> {
        self.view_mut().tell(evaluations, morphologies, seed)
    }
}
