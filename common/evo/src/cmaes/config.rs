//! The settings of CMA-ES and the strategy parameters they imply (Hansen's defaults).

use serde::{Deserialize, Serialize};

use crate::EvoError;

/// Which covariance matrix the strategy adapts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CovarianceModel {
    /// The full n × n matrix, sampled through its symmetric eigendecomposition: learns any
    /// rotation of the problem, at O(n²) memory and time per sample and O(n³) per
    /// decomposition, and with learning rates c₁, c_μ of order 1/n², so it needs of order n²
    /// evaluations to learn the shape.
    Full,
    /// sep-CMA-ES: the diagonal only, O(n) per sample, with the learning rates scaled up by
    /// (n + 2)/3, so it learns per-coordinate scales in of order n evaluations. For
    /// phase offsets of hundreds of cells under a budget of about 10⁴ evaluations this is the
    /// one that adapts at all.
    Separable,
}

/// Settings of CMA-ES.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// Samples per generation (λ); absent: Hansen's default 4 + ⌊3 ln n⌋ ([`default_population`]).
    /// At least 2.
    pub population_size: Option<usize>,
    /// Which covariance matrix is adapted.
    pub covariance: CovarianceModel,
}

impl Default for CmaesConfig {
    /// Hansen's default population, the separable covariance (see [`CovarianceModel`]).
    fn default() -> Self {
        CmaesConfig {
            population_size: None,
            covariance: CovarianceModel::Separable,
        }
    }
}

impl CmaesConfig {
    /// λ for a problem of dimension `n`.
    pub fn lambda(&self, n: usize) -> usize {
        self.population_size
            .unwrap_or_else(|| default_population(n))
    }

    /// Checks every field (`prefix` names the table in errors, e.g. `cmaes`).
    pub fn validate(&self, prefix: &str) -> Result<(), EvoError> {
        if let Some(l) = self.population_size {
            if l < 2 {
                return Err(EvoError::Config {
                    field: format!("{prefix}.population_size"),
                    problem: format!("must be at least 2, got {l}"),
                });
            }
        }
        Ok(())
    }
}

/// Hansen's default population size, 4 + ⌊3 ln n⌋ (n ≥ 1).
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
}

/// The strategy parameters of Hansen's tutorial (table 1, positive weights only) for dimension
/// `n` and population λ, with sep-CMA-ES's scaled learning rates for the diagonal model. A
/// pure function of (n, λ, model): it is recomputed, never stored.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    /// Dimension.
    pub n: usize,
    /// Samples per generation.
    pub lambda: usize,
    /// Parents, ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights w₁ ≥ … ≥ w_μ > 0, summing to 1.
    pub weights: Vec<f64>,
    /// Variance-effective selection mass, 1/Σwᵢ².
    pub mu_eff: f64,
    /// Learning rate of the step-size path.
    pub c_sigma: f64,
    /// Damping of the step size.
    pub d_sigma: f64,
    /// Learning rate of the rank-one path.
    pub c_c: f64,
    /// Rank-one learning rate.
    pub c_1: f64,
    /// Rank-μ learning rate.
    pub c_mu: f64,
    /// E‖N(0, I)‖.
    pub chi_n: f64,
}

impl Parameters {
    /// The parameters for dimension `n` ≥ 1 and λ ≥ 2.
    pub fn new(n: usize, lambda: usize, model: CovarianceModel) -> Self {
        let nf = n as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let mut c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let mut c_mu = 2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff);
        if model == CovarianceModel::Separable {
            // Ros and Hansen 2008: c_cov,sep = (n + 2)/3 · c_cov.
            c_1 *= (nf + 2.0) / 3.0;
            c_mu *= (nf + 2.0) / 3.0;
        }
        let c_1 = c_1.min(1.0);
        let c_mu = c_mu.min(1.0 - c_1);
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Parameters {
            n,
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_tutorial_for_n_10() {
        // Hansen's tutorial, n = 10: λ = 10, μ = 5, μ_eff ≈ 3.17.
        let p = Parameters::new(10, default_population(10), CovarianceModel::Full);
        assert_eq!((p.lambda, p.mu), (10, 5));
        assert!((p.weights.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(p.weights.windows(2).all(|w| w[0] > w[1]));
        // Values computed by hand from the tutorial's formulas.
        assert!((p.mu_eff - 3.1672).abs() < 1e-3, "{}", p.mu_eff);
        assert!((p.c_sigma - 5.1672 / 18.1672).abs() < 1e-3);
        assert!((p.c_1 - 2.0 / (11.3f64.powi(2) + p.mu_eff)).abs() < 1e-12);
        assert!((p.chi_n - 3.0847).abs() < 1e-3, "{}", p.chi_n);
    }

    #[test]
    fn separable_rates_are_scaled() {
        let full = Parameters::new(100, 17, CovarianceModel::Full);
        let sep = Parameters::new(100, 17, CovarianceModel::Separable);
        assert!((sep.c_1 / full.c_1 - 34.0).abs() < 1e-9);
        assert!((sep.c_mu / full.c_mu - 34.0).abs() < 1e-9);
    }

    #[test]
    fn population_is_validated_and_toml_defaults_apply() {
        let c = CmaesConfig {
            population_size: Some(1),
            ..CmaesConfig::default()
        };
        assert!(c
            .validate("cmaes")
            .unwrap_err()
            .to_string()
            .contains("cmaes.population_size"));
        let c: CmaesConfig = toml::from_str("covariance = \"full\"").unwrap();
        assert_eq!(c.covariance, CovarianceModel::Full);
        assert_eq!(c.lambda(621), 23);
        assert!(toml::from_str::<CmaesConfig>("lambda = 3").is_err());
    }
}
