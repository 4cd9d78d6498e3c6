//! Settings of the standard GA, with the paper's values as the preset.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::EvoError;

/// Settings of the standard GA (the paper's baseline): a population of phase-offset vectors,
/// binary tournament selection, two-point crossover, single-gene mutation and elitism 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// Individuals per generation. Paper: 50.
    pub population_size: usize,
    /// Genes per genome: one phase offset per lattice cell, in lattice order. Paper: 1280
    /// (20 × 8 × 8). At least 2, so that two distinct crossover points exist.
    pub genome_length: usize,
    /// Genes are drawn from, and stay in, [−offset_bound, offset_bound], in radians. Paper: 2π.
    pub offset_bound: f64,
    /// Probability that a pair of parents is recombined by two-point crossover instead of
    /// being copied. Paper: 0.9.
    pub crossover_probability: f64,
    /// Probability, per individual, that one random gene is replaced by a fresh uniform value.
    /// Paper: 0.1.
    pub mutation_probability: f64,
    /// Elitism 1: the best individual seen so far is copied unchanged into every new
    /// generation. Paper: true.
    pub keep_best: bool,
    /// How a generation is bred: the project's standard GA, or the paper's authors' script
    /// (`client/ga`, see [`GaVariant::Authors`]). Default: standard. Written to a file only when
    /// it is not the default, so the standard GA's configs and checkpoints keep their bytes.
    #[serde(skip_serializing_if = "GaVariant::is_standard")]
    pub variant: GaVariant,
}

/// The breeding rules of the GA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GaVariant {
    /// The project's standard GA: the mating pool shuffled into disjoint pairs, each pair's two
    /// children from one shared pair of crossover points, and the best individual seen so far
    /// (any finite fitness) copied into slot 0.
    #[default]
    Standard,
    /// The GA exactly as the paper's authors ran it (their `client/ga/Population.py`):
    /// - pairs overlap: for k = 0..n/2 the parents are `perm[k]` and `perm[k + 1]` of a random
    ///   permutation of the mating pool, so only `perm[0..=n/2]` (26 of 50) ever become parents;
    /// - each child draws its own two crossover points (the first child is the first parent with
    ///   the second's inclusive segment, the second child the reverse, with other points);
    /// - the elite is tracked with a strict `>` starting from a fitness of 0.0, so a fitness
    ///   ≤ 0 is never kept. Until a positive fitness has been seen the authors' script puts an
    ///   empty genotype (a default `Individual`) into slot 0; bha cannot evaluate an empty
    ///   phase field, so it leaves the bred child in slot 0 until then (tested).
    ///
    /// The tournament (genome i against `perm[i]`, i survives a tie) and the mutation are the
    /// same in both variants.
    Authors,
}

impl std::str::FromStr for GaVariant {
    type Err = String;

    /// `standard` or `authors`, the names specs and checkpoints use.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "standard" => Ok(GaVariant::Standard),
            "authors" => Ok(GaVariant::Authors),
            other => Err(format!(
                "unknown GA variant {other:?} (expected \"standard\" or \"authors\")"
            )),
        }
    }
}

impl GaVariant {
    /// Whether this is the default, standard GA.
    pub fn is_standard(&self) -> bool {
        *self == GaVariant::Standard
    }
}

impl GaConfig {
    /// The paper's settings (`client/ga` of the paper's code, with non-overlapping pairs).
    pub fn paper() -> Self {
        GaConfig {
            population_size: 50,
            genome_length: 20 * 8 * 8,
            offset_bound: TAU,
            crossover_probability: 0.9,
            mutation_probability: 0.1,
            keep_best: true,
            variant: GaVariant::Standard,
        }
    }

    /// The paper's settings bred the way the authors' script breeds ([`GaVariant::Authors`]).
    /// The generation count is the run's: the authors' `Main.py` evaluates 16 populations (the
    /// initial one and 15 bred ones), the paper states 200.
    pub fn authors() -> Self {
        GaConfig {
            variant: GaVariant::Authors,
            ..GaConfig::paper()
        }
    }

    /// Checks every field; the error names the field and what is wrong with it.
    pub fn validate(&self) -> Result<(), EvoError> {
        let bad = |field: &str, problem: String| {
            Err(EvoError::Config {
                field: format!("ga.{field}"),
                problem,
            })
        };
        if self.population_size < 2 {
            return bad(
                "population_size",
                format!("must be at least 2, got {}", self.population_size),
            );
        }
        if self.genome_length < 2 {
            return bad(
                "genome_length",
                format!(
                    "must be at least 2 (two-point crossover), got {}",
                    self.genome_length
                ),
            );
        }
        if !(self.offset_bound.is_finite() && self.offset_bound > 0.0) {
            return bad(
                "offset_bound",
                format!("must be finite and > 0 radians, got {}", self.offset_bound),
            );
        }
        for (field, p) in [
            ("crossover_probability", self.crossover_probability),
            ("mutation_probability", self.mutation_probability),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(field, format!("must be a probability in [0, 1], got {p}"));
            }
        }
        Ok(())
    }
}

impl Default for GaConfig {
    /// The paper's settings.
    fn default() -> Self {
        GaConfig::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid_and_matches_the_paper() {
        let c = GaConfig::paper();
        c.validate().unwrap();
        assert_eq!(c.population_size, 50);
        assert_eq!(c.genome_length, 1280);
        assert_eq!(c.offset_bound.to_bits(), TAU.to_bits());
        assert_eq!(c.crossover_probability, 0.9);
        assert_eq!(c.mutation_probability, 0.1);
        assert!(c.keep_best);
        assert_eq!(c.variant, GaVariant::Standard);
    }

    #[test]
    fn the_variant_is_written_only_when_it_is_not_standard() {
        let standard = toml::to_string(&GaConfig::paper()).unwrap();
        assert!(!standard.contains("variant"), "{standard}");
        let authors = toml::to_string(&GaConfig::authors()).unwrap();
        assert!(authors.contains("variant = \"authors\""), "{authors}");
        assert_eq!(
            toml::from_str::<GaConfig>(&authors).unwrap(),
            GaConfig::authors()
        );
        let err = toml::from_str::<GaConfig>("variant = \"author\"").unwrap_err();
        assert!(err.to_string().contains("author"), "{err}");
    }

    #[test]
    fn errors_name_the_field() {
        let cases: Vec<(GaConfig, &str)> = vec![
            (
                GaConfig {
                    population_size: 1,
                    ..GaConfig::paper()
                },
                "ga.population_size",
            ),
            (
                GaConfig {
                    genome_length: 1,
                    ..GaConfig::paper()
                },
                "ga.genome_length",
            ),
            (
                GaConfig {
                    offset_bound: f64::NAN,
                    ..GaConfig::paper()
                },
                "ga.offset_bound",
            ),
            (
                GaConfig {
                    crossover_probability: 1.5,
                    ..GaConfig::paper()
                },
                "ga.crossover_probability",
            ),
            (
                GaConfig {
                    mutation_probability: -0.1,
                    ..GaConfig::paper()
                },
                "ga.mutation_probability",
            ),
        ];
        for (config, field) in cases {
            let message = config.validate().unwrap_err().to_string();
            assert!(message.contains(field), "{message} should name {field}");
        }
    }

    #[test]
    fn toml_with_missing_keys_takes_the_paper_values_and_rejects_unknown_keys() {
        let c: GaConfig = toml::from_str("population_size = 20").unwrap();
        assert_eq!(c.population_size, 20);
        assert_eq!(c.genome_length, 1280);
        let err = toml::from_str::<GaConfig>("populaton_size = 20").unwrap_err();
        assert!(err.to_string().contains("populaton_size"));
    }
}
