//! The typed NEAT configuration: every neat-python 0.93 key the paper (or neat-python's XOR
//! example) uses, validated, with the paper's values and the standard XOR values as presets.
//!
//! Sources: [`NeatConfig::from_neat_python_ini`] reads a neat-python INI file, and
//! [`NeatConfig::from_toml`] the same sections and keys written as TOML. Both go through the one
//! key table (`table.rs`: each key declared once, the readers, validator, writers and
//! [`keys_markdown`] generated from it), so they accept exactly the same keys, apply the same
//! defaults as neat-python 0.93, and name the section and key in every error.

mod ini;
pub(crate) mod keys;
mod rule;
mod table;
mod toml_format;
pub(crate) mod values;

use serde::{Deserialize, Serialize};

use crate::activation::Activation;
use crate::error::EvoError;

pub use table::{
    BoolAttributeConfig, ChoiceAttributeConfig, FloatAttributeConfig, GenomeConfig, NeatConfig,
    ReproductionConfig, SpeciesSetConfig, StagnationConfig,
};

/// The key table as Markdown: section, key, value form, neat-python default, paper value, check
/// and meaning of every key (the text of `docs/guide/neat-config-keys.md`).
pub fn keys_markdown() -> String {
    keys::markdown()
}

/// How a float attribute's initial value is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitType {
    /// `clamp(gauss(init_mean, init_stdev))`.
    Gaussian,
    /// Uniform on `[max(min, mean − 2·stdev), min(max, mean + 2·stdev)]`.
    Uniform,
}

/// The default of a boolean attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoolDefault {
    /// Always true.
    True,
    /// Always false.
    False,
    /// A coin flip.
    Random,
}

/// How a new genome is connected.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialConnection {
    /// No connections.
    Unconnected,
    /// One random input to every output.
    FsNeatNoHidden,
    /// One random input to every hidden node and output.
    FsNeatHidden,
    /// Inputs → hidden → outputs (inputs → outputs when there are no hidden nodes);
    /// neat-python's `full`.
    FullNoDirect,
    /// As `FullNoDirect`, plus inputs → outputs.
    FullDirect,
    /// A fraction of the `FullNoDirect` connections, chosen at random.
    PartialNoDirect(f64),
    /// A fraction of the `FullDirect` connections.
    PartialDirect(f64),
}

/// Whether a structural mutation that cannot happen does something else instead.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StructuralMutationSurer {
    /// Follows `single_structural_mutation`.
    Default,
    /// Add-node on a genome without connections adds a connection; add-connection of an existing
    /// key re-enables it.
    True,
    /// No fallback.
    False,
}

impl GenomeConfig {
    /// The input pin keys, −1 … −num_inputs.
    pub fn input_keys(&self) -> impl Iterator<Item = i64> + Clone {
        (1..=self.num_inputs as i64).map(|k| -k)
    }

    /// The output node keys, 0 … num_outputs−1.
    pub fn output_keys(&self) -> impl Iterator<Item = i64> + Clone {
        0..self.num_outputs as i64
    }

    /// Whether `key` is an output node.
    pub fn is_output(&self, key: i64) -> bool {
        key >= 0 && (key as usize) < self.num_outputs
    }

    /// Whether `key` is an input pin.
    pub fn is_input(&self, key: i64) -> bool {
        key < 0 && key.unsigned_abs() as usize <= self.num_inputs
    }

    /// Whether impossible structural mutations fall back to something else.
    pub fn structural_mutation_surer(&self) -> bool {
        match self.structural_mutation_surer {
            StructuralMutationSurer::Default => self.single_structural_mutation,
            StructuralMutationSurer::True => true,
            StructuralMutationSurer::False => false,
        }
    }
}

/// Which statistic of the population's fitnesses the stop test compares with the threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitnessCriterion {
    /// Best fitness.
    Max,
    /// Worst fitness.
    Min,
    /// Mean fitness.
    Mean,
}

/// How a species' fitness is computed from its members' (for stagnation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeciesFitnessFunction {
    /// Best member.
    Max,
    /// Worst member.
    Min,
    /// Mean of the members.
    Mean,
    /// Median of the members.
    Median,
}

impl NeatConfig {
    /// The paper's NEAT controller configuration (Table 1 and `paper_controller_NEAT.cfg`), with
    /// one deliberate correction (docs/design/evolution.md §14): `feed_forward = true`, so no genome
    /// has a cycle or a self-loop and no controller silently outputs a constant 0. The paper's
    /// own file says `feed_forward = False`; loading it with
    /// [`NeatConfig::from_neat_python_ini`] keeps that value.
    pub fn paper() -> NeatConfig {
        NeatConfig::paper_values()
    }

    /// neat-python's standard XOR settings (`examples/xor/config-feedforward`, the same values as
    /// `reference/xor_neat_python.cfg`): 2 inputs, 1 sigmoid output, population 150.
    pub fn xor_standard() -> NeatConfig {
        let mut c = NeatConfig::paper();
        c.pop_size = 150;
        c.fitness_threshold = 3.9;
        let g = &mut c.genome;
        g.num_inputs = 2;
        g.num_outputs = 1;
        g.feed_forward = true;
        g.initial_connection = InitialConnection::FullDirect;
        g.conn_add_prob = 0.5;
        g.conn_delete_prob = 0.5;
        g.node_add_prob = 0.2;
        g.node_delete_prob = 0.2;
        g.bias.mutate_rate = 0.7;
        g.bias.replace_rate = 0.1;
        g.response.min_value = -30.0;
        g.response.max_value = 30.0;
        g.enabled.mutate_rate = 0.01;
        g.activation = ChoiceAttributeConfig {
            default: Some(Activation::Sigmoid),
            options: vec![Activation::Sigmoid],
            mutate_rate: 0.0,
        };
        c.stagnation.max_stagnation = 20;
        c.reproduction.elitism = 2;
        c.reproduction.min_species_size = 2;
        c
    }

    /// Checks every value; the error names the neat-python section and key.
    pub fn validate(&self) -> Result<(), EvoError> {
        keys::validate(self)
    }

    /// Reads a neat-python INI config file's text (`[NEAT]`, `[DefaultGenome]`,
    /// `[DefaultSpeciesSet]`, `[DefaultStagnation]`, `[DefaultReproduction]`), with neat-python
    /// 0.93's defaults for omitted optional keys. Unknown sections or keys, missing required keys
    /// and bad values are errors naming the section and key.
    pub fn from_neat_python_ini(text: &str) -> Result<NeatConfig, EvoError> {
        let sections = ini::parse(text)?;
        keys::from_sections(sections)
    }

    /// Reads the same sections and keys written as TOML (`[NEAT]`, `[DefaultGenome]`, ...), with
    /// TOML values (`activation_options` may be a string of space-separated names or an array).
    pub fn from_toml(text: &str) -> Result<NeatConfig, EvoError> {
        let sections = toml_format::parse(text)?;
        keys::from_sections(sections)
    }

    /// Reads the sections from an already parsed TOML table (for a NEAT table nested in a larger
    /// experiment file).
    pub fn from_toml_table(table: &toml::Table) -> Result<NeatConfig, EvoError> {
        let sections = toml_format::sections(table)?;
        keys::from_sections(sections)
    }

    /// Writes this configuration as TOML in the layout [`NeatConfig::from_toml`] reads.
    pub fn to_toml(&self) -> String {
        keys::to_toml(self)
    }

    /// Writes this configuration as a neat-python INI file.
    pub fn to_neat_python_ini(&self) -> String {
        keys::to_ini(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        NeatConfig::paper().validate().unwrap();
        NeatConfig::xor_standard().validate().unwrap();
    }
}
