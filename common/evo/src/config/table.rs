//! The one table of NEAT config keys. Each key is declared here once: its struct field and doc,
//! its type, its neat-python 0.93 default (or `required`), its rule and its value in
//! [`NeatConfig::paper()`]. The INI and TOML readers, the validator, both writers and the
//! Markdown key table (`docs/guide/neat-config-keys.md`) are generated from it (`keys.rs`).
//!
//! A key is written `name: Type = paper => key(required | default(value), rule)`; see
//! `config_structs!` for the other field kinds.

use serde::{Deserialize, Serialize};

use super::keys::{config_structs, err, At, REPRODUCTION};
use super::keys::{GENOME, SPECIES, STAGNATION};
use super::rule::*;
use super::values::Choice;
use super::*;
use crate::activation::{Activation, Aggregation};
use crate::error::EvoError;

config_structs! {
    /// A float gene attribute (bias, response, weight): initial distribution, bounds and mutation.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct FloatAttributeConfig, relate bounds_ordered {
        /// Mean of the initial value.
        init_mean: f64 => key(required, finite()),
        /// Standard deviation of the initial value (≥ 0).
        init_stdev: f64 => key(required, non_negative()),
        /// Distribution of the initial value.
        init_type: InitType => key(default(InitType::Gaussian), unchecked()),
        /// Lower bound; every value is clamped to `[min_value, max_value]`.
        min_value: f64 => key(required, finite()),
        /// Upper bound.
        max_value: f64 => key(required, finite()),
        /// Probability per mutation call of perturbing by `gauss(0, mutate_power)`.
        mutate_rate: f64 => key(required, probability()),
        /// Standard deviation of a perturbation.
        mutate_power: f64 => key(required, non_negative()),
        /// Probability per mutation call of replacing by a fresh initial value.
        replace_rate: f64 => key(required, probability()),
    }

    /// A boolean gene attribute (a connection's `enabled`).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct BoolAttributeConfig {
        /// Initial value.
        default: BoolDefault => key(required, unchecked()),
        /// Probability per mutation call of re-drawing the value as a coin flip (so the effective
        /// flip rate is half of it, as in neat-python).
        mutate_rate: f64 => key(required, probability()),
        /// Added to `mutate_rate` when the value is false.
        rate_to_true_add: f64 => key(default(0.0), probability()),
        /// Added to `mutate_rate` when the value is true.
        rate_to_false_add: f64 => key(default(0.0), probability()),
    }

    /// A gene attribute chosen from a list (activation, aggregation).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct ChoiceAttributeConfig<T: Choice> {
        /// Initial value; `None` means a uniform choice from `options` (neat-python's `random`).
        default: Option<T> => key(default(None), unchecked()),
        /// The values a mutation (or a random default) draws from, uniformly.
        options: Vec<T> => key(required, non_empty()),
        /// Probability per mutation call of re-drawing from `options` (possibly the same value).
        mutate_rate: f64 => key(required, probability()),
    }

    /// The genome section (neat-python's `[DefaultGenome]`).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct GenomeConfig: paper {
        /// Input pins (keys −1 … −num_inputs).
        num_inputs: usize = 4 => key(required, at_least_one()),
        /// Output nodes (keys 0 … num_outputs−1).
        num_outputs: usize = 1 => key(required, at_least_one()),
        /// Hidden nodes of a new genome.
        num_hidden: usize = 0 => key(required, unchecked()),
        /// Forbid cycles (no self-loops at start, add-connection never closes a cycle). The
        /// paper's own file says False; the preset corrects it (docs/design/evolution.md §14).
        feed_forward: bool = true => key(required, unchecked()),
        /// How new genomes are connected.
        initial_connection: InitialConnection = InitialConnection::FullNoDirect
            => key(default(InitialConnection::Unconnected), connection_fraction()),
        /// Distance weight of a disjoint or excess gene.
        compatibility_disjoint_coefficient: f64 = 1.0 => key(required, non_negative()),
        /// Distance weight of attribute differences of homologous genes.
        compatibility_weight_coefficient: f64 = 0.5 => key(required, non_negative()),
        /// Probability per child of the add-connection mutation.
        conn_add_prob: f64 = 0.2 => key(required, probability()),
        /// Probability per child of the delete-connection mutation.
        conn_delete_prob: f64 = 0.1 => key(required, probability()),
        /// Probability per child of the add-node mutation.
        node_add_prob: f64 = 0.2 => key(required, probability()),
        /// Probability per child of the delete-node mutation.
        node_delete_prob: f64 = 0.1 => key(required, probability()),
        /// At most one structural mutation per child (otherwise four independent trials).
        single_structural_mutation: bool = false => key(default(false), unchecked()),
        /// Fallbacks of impossible structural mutations.
        structural_mutation_surer: StructuralMutationSurer = StructuralMutationSurer::Default
            => key(default(StructuralMutationSurer::Default), unchecked()),
        /// Node bias.
        bias: FloatAttributeConfig = FloatAttributeConfig {
            init_mean: 0.0,
            init_stdev: 1.0,
            init_type: InitType::Gaussian,
            min_value: -30.0,
            max_value: 30.0,
            mutate_rate: 0.3,
            mutate_power: 0.5,
            replace_rate: 0.3,
        } => attribute(),
        /// Node response (multiplies the aggregated input).
        response: FloatAttributeConfig = FloatAttributeConfig {
            init_mean: 1.0,
            init_stdev: 0.0,
            init_type: InitType::Gaussian,
            min_value: -3.0,
            max_value: 3.0,
            mutate_rate: 0.0,
            mutate_power: 0.0,
            replace_rate: 0.0,
        } => attribute(),
        /// Connection weight.
        weight: FloatAttributeConfig = FloatAttributeConfig {
            init_mean: 0.0,
            init_stdev: 1.0,
            init_type: InitType::Gaussian,
            min_value: -30.0,
            max_value: 30.0,
            mutate_rate: 0.8,
            mutate_power: 0.5,
            replace_rate: 0.1,
        } => attribute(),
        /// Connection enabled flag.
        enabled: BoolAttributeConfig = BoolAttributeConfig {
            default: BoolDefault::True,
            mutate_rate: 0.5,
            rate_to_true_add: 0.0,
            rate_to_false_add: 0.0,
        } => attribute(),
        /// Node activation function.
        activation: ChoiceAttributeConfig<Activation> = ChoiceAttributeConfig {
            default: None,
            options: Activation::ALL.to_vec(),
            mutate_rate: 0.4,
        } => attribute(),
        /// Node aggregation function.
        aggregation: ChoiceAttributeConfig<Aggregation> = ChoiceAttributeConfig {
            default: Some(Aggregation::Sum),
            options: vec![Aggregation::Sum],
            mutate_rate: 0.0,
        } => attribute(),
    }

    /// neat-python's `[DefaultSpeciesSet]`.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct SpeciesSetConfig: paper {
        /// A genome joins a species when its distance to the representative is strictly below this.
        compatibility_threshold: f64 = 3.0 => key(required, positive()),
    }

    /// neat-python's `[DefaultStagnation]`.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct StagnationConfig: paper {
        /// Species fitness used to detect improvement.
        species_fitness_func: SpeciesFitnessFunction = SpeciesFitnessFunction::Max
            => key(default(SpeciesFitnessFunction::Mean), unchecked()),
        /// Generations without improvement after which a species is stagnant.
        max_stagnation: u32 = 25 => key(default(15), at_least_one()),
        /// The best this many species are never stagnant.
        species_elitism: usize = 2 => key(default(0), unchecked()),
    }

    /// neat-python's `[DefaultReproduction]`.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct ReproductionConfig: paper {
        /// Best members of each species copied unchanged into the next generation.
        elitism: usize = 1 => key(default(0), unchecked()),
        /// Fraction of each species (best first) allowed to be parents.
        survival_threshold: f64 = 0.2 => key(default(0.2), open_unit()),
        /// Smallest number of offspring a species is allotted (at least `elitism`).
        min_species_size: usize = 1 => key(default(1), unchecked()),
    }

    /// A whole NEAT configuration (neat-python's config file).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct NeatConfig: paper, relate species_size {
        /// Genomes per generation; kept exact every generation (see `reproduction`).
        pop_size: usize = 50 => key(required, at_least_one()),
        /// Statistic compared with `fitness_threshold`.
        fitness_criterion: FitnessCriterion = FitnessCriterion::Max => key(required, unchecked()),
        /// A run is solved when the criterion reaches this value.
        fitness_threshold: f64 = 0.5 => key(required, finite_threshold()),
        /// Ignore the threshold (run for the configured number of generations).
        no_fitness_termination: bool = false => key(default(false), unchecked()),
        /// On complete extinction start a fresh population instead of failing.
        reset_on_extinction: bool = false => key(required, unchecked()),
        /// Genome structure, attributes and mutation rates.
        genome: GenomeConfig = GenomeConfig::paper_values() => section(GENOME),
        /// Speciation.
        species_set: SpeciesSetConfig = SpeciesSetConfig::paper_values() => section(SPECIES),
        /// Stagnation.
        stagnation: StagnationConfig = StagnationConfig::paper_values() => section(STAGNATION),
        /// Reproduction.
        reproduction: ReproductionConfig = ReproductionConfig::paper_values()
            => section(REPRODUCTION),
    }
}

/// An attribute's bounds are ordered.
fn bounds_ordered(a: &FloatAttributeConfig, at: &At) -> Result<(), EvoError> {
    if a.min_value <= a.max_value {
        Ok(())
    } else {
        Err(err(
            at.section,
            &at.key("min_value"),
            format!(
                "{} exceeds {} {}",
                a.min_value,
                at.key("max_value"),
                a.max_value
            ),
        ))
    }
}

/// Every species can be given offspring, and the smallest allotment fits the population.
fn species_size(c: &NeatConfig, _: &At) -> Result<(), EvoError> {
    let min_size = c.reproduction.min_species_size.max(c.reproduction.elitism);
    if min_size < 1 {
        return Err(err(
            REPRODUCTION,
            "min_species_size",
            "min_species_size and elitism are both 0: a species could get no offspring",
        ));
    }
    if min_size > c.pop_size {
        return Err(err(
            REPRODUCTION,
            "min_species_size",
            format!(
                "max(min_species_size, elitism) = {min_size} exceeds [NEAT] pop_size {}",
                c.pop_size
            ),
        ));
    }
    Ok(())
}
