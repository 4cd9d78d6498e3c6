//! The typed NEAT configuration: every neat-python 0.93 key the paper (or neat-python's XOR
//! example) uses, validated, with the paper's values and the standard XOR values as presets.
//!
//! Sources: [`NeatConfig::from_neat_python_ini`] reads a neat-python INI file, and
//! [`NeatConfig::from_toml`] the same sections and keys written as TOML. Both go through one key
//! table ([`keys`]), so they accept exactly the same keys, apply the same defaults as neat-python
//! 0.93, and name the section and key in every error.

mod ini;
pub(crate) mod keys;
mod toml_format;

use serde::{Deserialize, Serialize};

use crate::activation::{Activation, Aggregation};
use crate::error::EvoError;

/// How a float attribute's initial value is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitType {
    /// `clamp(gauss(init_mean, init_stdev))`.
    Gaussian,
    /// Uniform on `[max(min, mean − 2·stdev), min(max, mean + 2·stdev)]`.
    Uniform,
}

/// A float gene attribute (bias, response, weight): initial distribution, bounds and mutation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloatAttributeConfig {
    /// Mean of the initial value.
    pub init_mean: f64,
    /// Standard deviation of the initial value (≥ 0).
    pub init_stdev: f64,
    /// Distribution of the initial value.
    pub init_type: InitType,
    /// Lower bound; every value is clamped to `[min_value, max_value]`.
    pub min_value: f64,
    /// Upper bound.
    pub max_value: f64,
    /// Probability per mutation call of perturbing by `gauss(0, mutate_power)`.
    pub mutate_rate: f64,
    /// Standard deviation of a perturbation.
    pub mutate_power: f64,
    /// Probability per mutation call of replacing by a fresh initial value.
    pub replace_rate: f64,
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

/// A boolean gene attribute (a connection's `enabled`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoolAttributeConfig {
    /// Initial value.
    pub default: BoolDefault,
    /// Probability per mutation call of re-drawing the value as a coin flip (so the effective
    /// flip rate is half of it, as in neat-python).
    pub mutate_rate: f64,
    /// Added to `mutate_rate` when the value is false.
    pub rate_to_true_add: f64,
    /// Added to `mutate_rate` when the value is true.
    pub rate_to_false_add: f64,
}

/// A gene attribute chosen from a list (activation, aggregation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChoiceAttributeConfig<T> {
    /// Initial value; `None` means a uniform choice from `options` (neat-python's `random`).
    pub default: Option<T>,
    /// The values a mutation (or a random default) draws from, uniformly.
    pub options: Vec<T>,
    /// Probability per mutation call of re-drawing from `options` (possibly the same value).
    pub mutate_rate: f64,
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

/// The genome section (neat-python's `[DefaultGenome]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenomeConfig {
    /// Input pins (keys −1 … −num_inputs).
    pub num_inputs: usize,
    /// Output nodes (keys 0 … num_outputs−1).
    pub num_outputs: usize,
    /// Hidden nodes of a new genome.
    pub num_hidden: usize,
    /// Forbid cycles (no self-loops at start, add-connection never closes a cycle).
    pub feed_forward: bool,
    /// How new genomes are connected.
    pub initial_connection: InitialConnection,
    /// Distance weight of a disjoint or excess gene.
    pub compatibility_disjoint_coefficient: f64,
    /// Distance weight of attribute differences of homologous genes.
    pub compatibility_weight_coefficient: f64,
    /// Probability per child of the add-connection mutation.
    pub conn_add_prob: f64,
    /// Probability per child of the delete-connection mutation.
    pub conn_delete_prob: f64,
    /// Probability per child of the add-node mutation.
    pub node_add_prob: f64,
    /// Probability per child of the delete-node mutation.
    pub node_delete_prob: f64,
    /// At most one structural mutation per child (otherwise four independent trials).
    pub single_structural_mutation: bool,
    /// Fallbacks of impossible structural mutations.
    pub structural_mutation_surer: StructuralMutationSurer,
    /// Node bias.
    pub bias: FloatAttributeConfig,
    /// Node response (multiplies the aggregated input).
    pub response: FloatAttributeConfig,
    /// Connection weight.
    pub weight: FloatAttributeConfig,
    /// Connection enabled flag.
    pub enabled: BoolAttributeConfig,
    /// Node activation function.
    pub activation: ChoiceAttributeConfig<Activation>,
    /// Node aggregation function.
    pub aggregation: ChoiceAttributeConfig<Aggregation>,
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

/// neat-python's `[DefaultSpeciesSet]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeciesSetConfig {
    /// A genome joins a species when its distance to the representative is strictly below this.
    pub compatibility_threshold: f64,
}

/// neat-python's `[DefaultStagnation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StagnationConfig {
    /// Species fitness used to detect improvement.
    pub species_fitness_func: SpeciesFitnessFunction,
    /// Generations without improvement after which a species is stagnant.
    pub max_stagnation: u32,
    /// The best this many species are never stagnant.
    pub species_elitism: usize,
}

/// neat-python's `[DefaultReproduction]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReproductionConfig {
    /// Best members of each species copied unchanged into the next generation.
    pub elitism: usize,
    /// Fraction of each species (best first) allowed to be parents.
    pub survival_threshold: f64,
    /// Smallest number of offspring a species is allotted (at least `elitism`).
    pub min_species_size: usize,
}

/// A whole NEAT configuration (neat-python's config file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NeatConfig {
    /// Genomes per generation; kept exact every generation (see `reproduction`).
    pub pop_size: usize,
    /// Statistic compared with `fitness_threshold`.
    pub fitness_criterion: FitnessCriterion,
    /// A run is solved when the criterion reaches this value.
    pub fitness_threshold: f64,
    /// Ignore the threshold (run for the configured number of generations).
    pub no_fitness_termination: bool,
    /// On complete extinction start a fresh population instead of failing.
    pub reset_on_extinction: bool,
    /// Genome structure, attributes and mutation rates.
    pub genome: GenomeConfig,
    /// Speciation.
    pub species_set: SpeciesSetConfig,
    /// Stagnation.
    pub stagnation: StagnationConfig,
    /// Reproduction.
    pub reproduction: ReproductionConfig,
}

impl NeatConfig {
    /// The paper's NEAT controller configuration (Table 1 and `paper_controller_NEAT.cfg`), with
    /// one deliberate correction (design/evolution.md §14): `feed_forward = true`, so no genome
    /// has a cycle or a self-loop and no controller silently outputs a constant 0. The paper's
    /// own file says `feed_forward = False`; loading it with
    /// [`NeatConfig::from_neat_python_ini`] keeps that value.
    pub fn paper() -> NeatConfig {
        NeatConfig {
            pop_size: 50,
            fitness_criterion: FitnessCriterion::Max,
            fitness_threshold: 0.5,
            no_fitness_termination: false,
            reset_on_extinction: false,
            genome: GenomeConfig {
                num_inputs: 4,
                num_outputs: 1,
                num_hidden: 0,
                feed_forward: true,
                initial_connection: InitialConnection::FullNoDirect,
                compatibility_disjoint_coefficient: 1.0,
                compatibility_weight_coefficient: 0.5,
                conn_add_prob: 0.2,
                conn_delete_prob: 0.1,
                node_add_prob: 0.2,
                node_delete_prob: 0.1,
                single_structural_mutation: false,
                structural_mutation_surer: StructuralMutationSurer::Default,
                bias: FloatAttributeConfig {
                    init_mean: 0.0,
                    init_stdev: 1.0,
                    init_type: InitType::Gaussian,
                    min_value: -30.0,
                    max_value: 30.0,
                    mutate_rate: 0.3,
                    mutate_power: 0.5,
                    replace_rate: 0.3,
                },
                response: FloatAttributeConfig {
                    init_mean: 1.0,
                    init_stdev: 0.0,
                    init_type: InitType::Gaussian,
                    min_value: -3.0,
                    max_value: 3.0,
                    mutate_rate: 0.0,
                    mutate_power: 0.0,
                    replace_rate: 0.0,
                },
                weight: FloatAttributeConfig {
                    init_mean: 0.0,
                    init_stdev: 1.0,
                    init_type: InitType::Gaussian,
                    min_value: -30.0,
                    max_value: 30.0,
                    mutate_rate: 0.8,
                    mutate_power: 0.5,
                    replace_rate: 0.1,
                },
                enabled: BoolAttributeConfig {
                    default: BoolDefault::True,
                    mutate_rate: 0.5,
                    rate_to_true_add: 0.0,
                    rate_to_false_add: 0.0,
                },
                activation: ChoiceAttributeConfig {
                    default: None,
                    options: Activation::ALL.to_vec(),
                    mutate_rate: 0.4,
                },
                aggregation: ChoiceAttributeConfig {
                    default: Some(Aggregation::Sum),
                    options: vec![Aggregation::Sum],
                    mutate_rate: 0.0,
                },
            },
            species_set: SpeciesSetConfig {
                compatibility_threshold: 3.0,
            },
            stagnation: StagnationConfig {
                species_fitness_func: SpeciesFitnessFunction::Max,
                max_stagnation: 25,
                species_elitism: 2,
            },
            reproduction: ReproductionConfig {
                elitism: 1,
                survival_threshold: 0.2,
                min_species_size: 1,
            },
        }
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
