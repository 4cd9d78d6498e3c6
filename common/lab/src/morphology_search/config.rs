//! The resolved settings of one morphology search: everything its result depends on.

use bha_evo::NeatConfig;
use bha_sim::SimSettings;
use serde::{Deserialize, Serialize};

use super::constraints::Constraints;
use super::cppn::{Decoding, INPUTS, OUTPUTS};
use super::distinct::Reference;

/// A morphology search: a pure function of this config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// Seed of the NEAT run.
    pub seed: u64,
    /// Generations to evaluate.
    pub generations: u32,
    /// NEAT settings of the design CPPNs (4 inputs, 2 outputs, feed-forward).
    pub neat: NeatConfig,
    /// How CPPN outputs become cells.
    pub decoding: Decoding,
    /// The voxel-count bounds.
    pub constraints: Constraints,
    /// Simulation settings of the score (the profile and every numeric setting).
    pub settings: SimSettings,
    /// The uniform phase offset every voxel gets while a design is scored, in the profile's
    /// phase unit.
    pub phase: f64,
    /// Designs kept (the best distinct ones).
    pub keep: usize,
    /// Smallest fraction of differing cells between two kept designs, and between a kept design
    /// and a reference.
    pub min_difference: f64,
    /// Morphologies the designs must differ from (and whose scores are reported beside theirs).
    pub references: Vec<Reference>,
    /// Kept design `i` (from 0) is called `{name_prefix}{first_index + i}`.
    pub name_prefix: String,
    /// Number of the first kept design.
    pub first_index: usize,
}

impl SearchConfig {
    /// The defaults: 30 generations of 40 CPPNs (the paper's NEAT settings otherwise), the
    /// paper profile with uniform phase 0, 6 designs at least 10 % apart, named `design_1` ….
    pub fn new(seed: u64) -> SearchConfig {
        SearchConfig {
            seed,
            generations: 30,
            neat: design_neat(40),
            decoding: Decoding::default(),
            constraints: Constraints::default(),
            settings: SimSettings::paper(),
            phase: 0.0,
            keep: 6,
            min_difference: 0.10,
            references: Vec::new(),
            name_prefix: "design_".to_string(),
            first_index: 1,
        }
    }

    /// The name of kept design `rank` (from 0).
    pub fn design_name(&self, rank: usize) -> String {
        format!("{}{}", self.name_prefix, self.first_index + rank)
    }

    /// Checks every value; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        self.neat
            .validate()
            .map_err(|e| format!("NEAT settings: {e}"))?;
        let g = &self.neat.genome;
        if g.num_inputs != INPUTS || g.num_outputs != OUTPUTS || !g.feed_forward {
            return Err(format!(
                "NEAT settings: a design CPPN is feed-forward with {INPUTS} inputs and {OUTPUTS} \
                 outputs, the settings have {} and {} (feed_forward = {})",
                g.num_inputs, g.num_outputs, g.feed_forward
            ));
        }
        if self.generations == 0 {
            return Err("generations: must be at least 1".into());
        }
        self.constraints.validate()?;
        self.settings
            .validate()
            .map_err(|e| format!("simulation settings: {e}"))?;
        if !self.phase.is_finite() {
            return Err(format!("phase: {} is not a finite number", self.phase));
        }
        if self.keep == 0 {
            return Err("keep: must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.min_difference) {
            return Err(format!(
                "min_difference: {} is not a fraction in [0, 1]",
                self.min_difference
            ));
        }
        for d in [
            &self.decoding.presence_threshold,
            &self.decoding.contractile_threshold,
        ] {
            if !d.is_finite() {
                return Err(format!("decoding: threshold {d} is not finite"));
            }
        }
        Ok(())
    }
}

/// The paper's NEAT settings for a design CPPN of `population` genomes: 4 inputs, 2 outputs,
/// and no early stop (a morphology search has no fitness threshold).
pub fn design_neat(population: usize) -> NeatConfig {
    let mut neat = NeatConfig::paper();
    neat.pop_size = population;
    neat.no_fitness_termination = true;
    neat.genome.num_inputs = INPUTS;
    neat.genome.num_outputs = OUTPUTS;
    neat
}
