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
