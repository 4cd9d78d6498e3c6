//! CMA-ES, the covariance matrix adaptation evolution strategy, as Hansen's tutorial states it
//! ("The CMA Evolution Strategy: A Tutorial", 2016, table 1 and appendix A: positive
//! recombination weights, cumulative step-size adaptation, rank-one and rank-μ updates), with
//! the full covariance (its symmetric eigendecomposition by nalgebra) or the diagonal one of
//! sep-CMA-ES (Ros and Hansen, "A simple modification in CMA-ES achieving linear time and space
//! complexity", PPSN 2008).
//!
//! The optimiser is a plain ask/tell library over ℝⁿ, higher fitness better (the convention of
//! [`crate::Evaluation`]): [`Cmaes::samples`] are the candidates of the current generation,
//! [`Cmaes::tell`] takes their fitness ranks and moves to the next generation. Generation `g`
//! draws its samples from [`crate::generation_rng`]`(seed, g)`, so a run is a pure function of
//! (config, initial mean, σ₀, seed), and the whole state serialises for checkpoints.
//!
//! [`PhaseCmaes`] is the controller designer built on it: the search runs over the phase
//! offsets of the acting cells and hands out whole phase fields, within a budget of
//! evaluations. [`phase`] maps a sample to phase offsets within a bound by whole periods, which changes
//! no fitness (the actuation is periodic in the offset).

mod config;
mod designer;
mod optimizer;
pub mod phase;

pub use config::{default_population, CmaesConfig, CovarianceModel, Parameters};
pub use designer::{InitialMean, PhaseCmaes, PhaseCmaesSettings};
pub use optimizer::Cmaes;
