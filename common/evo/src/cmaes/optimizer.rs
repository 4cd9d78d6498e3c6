//! The CMA-ES state and its ask/tell steps.

use nalgebra::{DMatrix, SymmetricEigen};
use rand::distr::Distribution;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::{generation_rng, EvoError};

use super::{CmaesConfig, CovarianceModel, Parameters};

/// The adapted covariance matrix C (σ² C is the sampling covariance).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Covariance {
    /// sep-CMA-ES: the diagonal of C.
    Separable {
        /// C's diagonal.
        diagonal: Vec<f64>,
    },
    /// Full C, row-major, and its eigendecomposition C = B diag(d)² Bᵀ from the last update
    /// of the decomposition (the one the samples are drawn with).
    Full {
        /// C, n × n, row-major.
        c: Vec<f64>,
        /// The eigenvectors, as the columns of B (row-major, n × n).
        b: Vec<f64>,
        /// The square roots of the eigenvalues.
        d: Vec<f64>,
        /// Evaluations counted when the decomposition was last made.
        decomposed_at: u64,
    },
}

/// A CMA-ES run over ℝⁿ (maximising). Its whole state serialises; deserialising checks the
/// sizes and values, so a damaged checkpoint is refused instead of continuing a broken run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CmaesState")]
pub struct Cmaes {
    config: CmaesConfig,
    seed: u64,
    generation: u32,
    evaluations: u64,
    mean: Vec<f64>,
    sigma: f64,
    path_sigma: Vec<f64>,
    path_c: Vec<f64>,
    covariance: Covariance,
    samples: Vec<Vec<f64>>,
}

/// The unvalidated serialised form of [`Cmaes`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CmaesState {
    config: CmaesConfig,
    seed: u64,
    generation: u32,
    evaluations: u64,
    mean: Vec<f64>,
    sigma: f64,
    path_sigma: Vec<f64>,
    path_c: Vec<f64>,
    covariance: Covariance,
    samples: Vec<Vec<f64>>,
}

impl TryFrom<CmaesState> for Cmaes {
    type Error = EvoError;

    fn try_from(s: CmaesState) -> Result<Self, EvoError> {
        s.config.validate("cmaes state config")?;
        let n = s.mean.len();
        let bad = |field: &str, problem: String| {
            Err(EvoError::Checkpoint(format!(
                "cmaes state {field}: {problem}"
            )))
        };
        if n == 0 {
            return bad("mean", "is empty".into());
        }
        if !(s.sigma.is_finite() && s.sigma > 0.0) {
            return bad("sigma", format!("{} is not finite and > 0", s.sigma));
        }
        let mut vectors: Vec<(&str, &[f64], usize)> = vec![
            ("mean", &s.mean, n),
            ("path_sigma", &s.path_sigma, n),
            ("path_c", &s.path_c, n),
        ];
        match &s.covariance {
            Covariance::Separable { diagonal } => {
                if s.config.covariance != CovarianceModel::Separable {
                    return bad("covariance", "is separable, the config says full".into());
                }
                if diagonal.iter().any(|v| v.is_nan() || *v <= 0.0) {
                    return bad("covariance", "has a diagonal entry that is not > 0".into());
                }
                vectors.push(("covariance.diagonal", diagonal, n));
            }
            Covariance::Full { c, b, d, .. } => {
                if s.config.covariance != CovarianceModel::Full {
                    return bad("covariance", "is full, the config says separable".into());
                }
                vectors.push(("covariance.c", c, n * n));
                vectors.push(("covariance.b", b, n * n));
                vectors.push(("covariance.d", d, n));
            }
        }
        let lambda = s.config.lambda(n);
        if s.samples.len() != lambda {
            return bad(
                "samples",
                format!("holds {} samples, λ is {lambda}", s.samples.len()),
            );
        }
        vectors.extend(s.samples.iter().map(|x| ("samples", x.as_slice(), n)));
        for (field, v, len) in vectors {
            if v.len() != len {
                return bad(field, format!("has {} values, expected {len}", v.len()));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return bad(field, "holds a value that is not finite".into());
            }
        }
        Ok(Cmaes {
            config: s.config,
            seed: s.seed,
            generation: s.generation,
            evaluations: s.evaluations,
            mean: s.mean,
            sigma: s.sigma,
            path_sigma: s.path_sigma,
            path_c: s.path_c,
            covariance: s.covariance,
            samples: s.samples,
        })
    }
}

impl Cmaes {
    /// A run from `mean` (its length is the dimension) with step size `sigma` and C = I;
    /// draws generation 0.
    pub fn new(
        config: CmaesConfig,
        mean: Vec<f64>,
        sigma: f64,
        seed: u64,
    ) -> Result<Self, EvoError> {
        config.validate("cmaes")?;
        let n = mean.len();
        let bad = |field: &str, problem: String| {
            Err(EvoError::Config {
                field: format!("cmaes {field}"),
                problem,
            })
        };
        if n == 0 {
            return bad("mean", "a search needs at least one dimension".into());
        }
        if let Some(i) = mean.iter().position(|x| !x.is_finite()) {
            return bad("mean", format!("coordinate {i} is {}", mean[i]));
        }
        if !(sigma.is_finite() && sigma > 0.0) {
            return bad("sigma0", format!("must be finite and > 0, got {sigma}"));
        }
        let covariance = match config.covariance {
            CovarianceModel::Separable => Covariance::Separable {
                diagonal: vec![1.0; n],
            },
            CovarianceModel::Full => {
                let mut identity = vec![0.0; n * n];
                for i in 0..n {
                    identity[i * n + i] = 1.0;
                }
                Covariance::Full {
                    c: identity.clone(),
                    b: identity,
                    d: vec![1.0; n],
                    decomposed_at: 0,
                }
            }
        };
        let mut cmaes = Cmaes {
            config,
            seed,
            generation: 0,
            evaluations: 0,
            mean,
            sigma,
            path_sigma: vec![0.0; n],
            path_c: vec![0.0; n],
            covariance,
            samples: Vec::new(),
        };
        cmaes.samples = cmaes.draw();
        Ok(cmaes)
    }

    /// The dimension n.
    pub fn dimension(&self) -> usize {
        self.mean.len()
    }

    /// Samples per generation, λ.
    pub fn lambda(&self) -> usize {
        self.config.lambda(self.dimension())
    }

    /// The settings.
    pub fn config(&self) -> &CmaesConfig {
        &self.config
    }

    /// The strategy parameters in use.
    pub fn parameters(&self) -> Parameters {
        Parameters::new(self.dimension(), self.lambda(), self.config.covariance)
    }

    /// Index of the current generation, from 0.
    pub fn generation(&self) -> u32 {
        self.generation
    }

    /// Samples told so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The distribution mean m.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The largest standard deviation of a coordinate, σ·√max Cᵢᵢ: how far the search still
    /// spreads.
    pub fn max_std(&self) -> f64 {
        let n = self.dimension();
        let max_c = match &self.covariance {
            Covariance::Separable { diagonal } => diagonal.iter().copied().fold(0.0, f64::max),
            Covariance::Full { c, .. } => (0..n).map(|i| c[i * n + i]).fold(0.0, f64::max),
        };
        self.sigma * max_c.sqrt()
    }

    /// The current generation's λ candidates, in a fixed order.
    pub fn samples(&self) -> &[Vec<f64>] {
        &self.samples
    }

    /// Tells the fitness ranks of [`Cmaes::samples`] (higher is better; `None`, a failed
    /// evaluation, ranks below every fitness; ties keep sample order), updates the
    /// distribution and draws the next generation.
    pub fn tell(&mut self, ranks: &[Option<f64>]) -> Result<(), EvoError> {
        let lambda = self.samples.len();
        if ranks.len() != lambda {
            return Err(EvoError::EvaluationCount {
                expected: lambda,
                got: ranks.len(),
            });
        }
        let p = self.parameters();
        let n = p.n;
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&a, &b| match (ranks[a], ranks[b]) {
            (Some(fa), Some(fb)) => fb.total_cmp(&fa),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        });
        // y_i = (x_i − m)/σ of the μ best, and their weighted mean.
        let steps: Vec<Vec<f64>> = order[..p.mu]
            .iter()
            .map(|&i| {
                self.samples[i]
                    .iter()
                    .zip(&self.mean)
                    .map(|(x, m)| (x - m) / self.sigma)
                    .collect()
            })
            .collect();
        let mut step = vec![0.0; n];
        for (w, y) in p.weights.iter().zip(&steps) {
            for (s, yi) in step.iter_mut().zip(y) {
                *s += w * yi;
            }
        }
        for (m, s) in self.mean.iter_mut().zip(&step) {
            *m += self.sigma * s;
        }
        self.evaluations += lambda as u64;
        // Step-size path: p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ)μ_eff) C^{−1/2} ⟨y⟩.
        let whitened = self.inverse_sqrt_times(&step);
        let a = (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt();
        for (ps, w) in self.path_sigma.iter_mut().zip(&whitened) {
            *ps = (1.0 - p.c_sigma) * *ps + a * w;
        }
        let norm_ps = norm(&self.path_sigma);
        let g = f64::from(self.generation) + 1.0;
        let h_sigma = norm_ps / (1.0 - (1.0 - p.c_sigma).powf(2.0 * g)).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let a = h * (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt();
        for (pc, s) in self.path_c.iter_mut().zip(&step) {
            *pc = (1.0 - p.c_c) * *pc + a * s;
        }
        // C ← (1 − c₁ − c_μ + (1 − h) c₁ c_c(2 − c_c)) C + c₁ p_c p_cᵀ + c_μ Σ wᵢ yᵢ yᵢᵀ.
        let keep = 1.0 - p.c_1 - p.c_mu + (1.0 - h) * p.c_1 * p.c_c * (2.0 - p.c_c);
        match &mut self.covariance {
            Covariance::Separable { diagonal } => {
                for (j, cj) in diagonal.iter_mut().enumerate() {
                    let rank_mu: f64 = p
                        .weights
                        .iter()
                        .zip(&steps)
                        .map(|(w, y)| w * y[j] * y[j])
                        .sum();
                    *cj = keep * *cj + p.c_1 * self.path_c[j] * self.path_c[j] + p.c_mu * rank_mu;
                }
            }
            Covariance::Full { c, .. } => {
                let path_c = &self.path_c;
                for (r, &pr) in path_c.iter().enumerate() {
                    for (col, &pcol) in path_c.iter().enumerate().skip(r) {
                        let rank_mu: f64 = p
                            .weights
                            .iter()
                            .zip(&steps)
                            .map(|(w, y)| w * y[r] * y[col])
                            .sum();
                        let v = keep * c[r * n + col] + p.c_1 * pr * pcol + p.c_mu * rank_mu;
                        c[r * n + col] = v;
                        c[col * n + r] = v;
                    }
                }
            }
        }
        self.sigma *= ((p.c_sigma / p.d_sigma) * (norm_ps / p.chi_n - 1.0)).exp();
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(EvoError::Config {
                field: "cmaes sigma".into(),
                problem: format!(
                    "the step size became {} in generation {}",
                    self.sigma, self.generation
                ),
            });
        }
        self.decompose(&p);
        self.generation += 1;
        self.samples = self.draw();
        Ok(())
    }

    /// Renews B and D from C when the lazy-update interval of the tutorial (λ/((c₁ + c_μ)·n·10)
    /// evaluations) has passed; eigenvalues below 10⁻²⁰ of the largest are raised to it, so
    /// C^{−1/2} stays finite.
    fn decompose(&mut self, p: &Parameters) {
        let n = p.n;
        let evaluations = self.evaluations;
        let Covariance::Full {
            c,
            b,
            d,
            decomposed_at,
        } = &mut self.covariance
        else {
            return;
        };
        let interval = p.lambda as f64 / ((p.c_1 + p.c_mu) * n as f64 * 10.0);
        if ((evaluations - *decomposed_at) as f64) < interval {
            return;
        }
        let eigen = SymmetricEigen::new(DMatrix::from_row_slice(n, n, c));
        let largest = eigen.eigenvalues.iter().copied().fold(0.0, f64::max);
        let floor = largest * 1e-20;
        for (di, &e) in d.iter_mut().zip(eigen.eigenvalues.iter()) {
            *di = e.max(floor).sqrt();
        }
        for r in 0..n {
            for col in 0..n {
                b[r * n + col] = eigen.eigenvectors[(r, col)];
            }
        }
        *decomposed_at = evaluations;
    }

    /// C^{−1/2} v = B diag(1/d) Bᵀ v (full), or v/√diag(C) (separable).
    fn inverse_sqrt_times(&self, v: &[f64]) -> Vec<f64> {
        let n = v.len();
        match &self.covariance {
            Covariance::Separable { diagonal } => {
                v.iter().zip(diagonal).map(|(x, c)| x / c.sqrt()).collect()
            }
            Covariance::Full { b, d, .. } => {
                let coefficients: Vec<f64> = (0..n)
                    .map(|k| (0..n).map(|r| b[r * n + k] * v[r]).sum::<f64>() / d[k])
                    .collect();
                (0..n)
                    .map(|r| (0..n).map(|k| b[r * n + k] * coefficients[k]).sum())
                    .collect()
            }
        }
    }

    /// The λ samples of the current generation: x = m + σ B D z, z ~ N(0, I), drawn from the
    /// generation's own RNG stream.
    fn draw(&self) -> Vec<Vec<f64>> {
        let n = self.dimension();
        let mut rng = generation_rng(self.seed, self.generation);
        (0..self.lambda())
            .map(|_| {
                let z: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
                let y: Vec<f64> = match &self.covariance {
                    Covariance::Separable { diagonal } => z
                        .iter()
                        .zip(diagonal)
                        .map(|(zi, c)| zi * c.sqrt())
                        .collect(),
                    Covariance::Full { b, d, .. } => (0..n)
                        .map(|r| (0..n).map(|k| b[r * n + k] * d[k] * z[k]).sum())
                        .collect(),
                };
                self.mean
                    .iter()
                    .zip(&y)
                    .map(|(m, yi)| m + self.sigma * yi)
                    .collect()
            })
            .collect()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
