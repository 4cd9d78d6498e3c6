//! CMA-ES as a controller designer: the search space is the phase offsets of the cells that act
//! (the contractile ones), a sample becomes a whole lattice's phase field (the GA's genome
//! form), and the run is bounded by a budget of evaluations.

use std::f64::consts::TAU;

use rand::distr::{Distribution, Uniform};
use serde::{Deserialize, Serialize};

use crate::algorithm::told_ranks;
use crate::ga::{gene_outside, Elite, PhaseGenome};
use crate::{generation_rng, Algorithm, Evaluation, EvoError, GenerationReport};

use super::phase::within_bound;
use super::{Cmaes, CmaesConfig};

/// Where the distribution mean of a fresh run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitialMean {
    /// Every offset 0: all cells in phase.
    Zero,
    /// Every offset drawn uniformly over one period (seeded).
    Uniform,
}

/// Settings of CMA-ES over a phase field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseCmaesSettings {
    /// The strategy's settings (population λ, covariance model).
    pub strategy: CmaesConfig,
    /// The initial step size σ₀, in periods of the actuation (converted to the profile's unit
    /// with `period`).
    pub sigma0_periods: f64,
    /// Where the mean of a fresh run starts (a NEAT → CMA-ES run starts from NEAT's best).
    pub initial_mean: InitialMean,
    /// Offsets are kept in [−offset_bound, offset_bound], in the profile's unit, by whole
    /// periods. The GA's bound: 2π.
    pub offset_bound: f64,
    /// One period of the actuation in the profile's unit: 1 (periods, the `paper` profile) or
    /// 2π (radians, `physical`). Derived from the simulation settings when a run is planned.
    pub period: f64,
    /// Cells of the lattice. Derived from the morphologies.
    pub lattice_cells: usize,
    /// The lattice indices of the cells that act (contractile in some morphology), ascending:
    /// the search's coordinates. Derived from the morphologies.
    pub cells: Vec<usize>,
    /// The budget: evaluations this search may make. Derived from the run's sizes.
    pub evaluations: u64,
}

impl Default for PhaseCmaesSettings {
    /// σ₀ = 0.25 periods from a zero mean, the GA's bound; the derived fields empty.
    fn default() -> Self {
        PhaseCmaesSettings {
            strategy: CmaesConfig::default(),
            sigma0_periods: 0.25,
            initial_mean: InitialMean::Zero,
            offset_bound: TAU,
            period: 1.0,
            lattice_cells: 0,
            cells: Vec::new(),
            evaluations: 0,
        }
    }
}

impl PhaseCmaesSettings {
    /// Checks every field (`prefix` names the table in errors).
    pub fn validate(&self, prefix: &str) -> Result<(), EvoError> {
        let bad = |field: &str, problem: String| {
            Err(EvoError::Config {
                field: format!("{prefix}.{field}"),
                problem,
            })
        };
        self.strategy.validate(&format!("{prefix}.strategy"))?;
        if !(self.sigma0_periods.is_finite() && self.sigma0_periods > 0.0) {
            return bad(
                "sigma0_periods",
                format!("must be finite and > 0, got {}", self.sigma0_periods),
            );
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return bad(
                "period",
                format!("must be finite and > 0, got {}", self.period),
            );
        }
        if !(self.offset_bound.is_finite() && self.offset_bound >= self.period / 2.0) {
            return bad(
                "offset_bound",
                format!(
                    "must be finite and at least half a period ({}), got {}",
                    self.period / 2.0,
                    self.offset_bound
                ),
            );
        }
        if self.cells.is_empty() {
            return bad("cells", "no cell acts (no contractile voxel)".into());
        }
        if self.cells.windows(2).any(|w| w[0] >= w[1])
            || self.cells.last().is_some_and(|&c| c >= self.lattice_cells)
        {
            return bad(
                "cells",
                format!(
                    "must be ascending lattice indices below lattice_cells {}",
                    self.lattice_cells
                ),
            );
        }
        if self.evaluations == 0 {
            return bad(
                "evaluations",
                "the budget must be at least 1 evaluation".into(),
            );
        }
        Ok(())
    }

    /// The lattice's phase field of a search point: its coordinates at [`Self::cells`],
    /// brought within the bound by whole periods; 0 at the cells that do not act.
    pub fn field(&self, point: &[f64]) -> PhaseGenome {
        let mut field = vec![0.0; self.lattice_cells];
        for (&cell, &x) in self.cells.iter().zip(point) {
            field[cell] = within_bound(x, self.period, self.offset_bound);
        }
        field
    }
}

/// CMA-ES over the phase offsets of the acting cells, as an ask/tell [`Algorithm`] whose
/// genomes are whole phase fields. The last generation is cut to the budget's remainder (its
/// samples are evaluated, the distribution is not updated); after it the search is
/// [`PhaseCmaes::exhausted`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PhaseCmaesState")]
pub struct PhaseCmaes {
    settings: PhaseCmaesSettings,
    strategy: Cmaes,
    /// Generations told.
    generation: u32,
    /// Evaluations told.
    evaluations: u64,
    best: Option<Elite>,
    /// The phase fields of the current generation (derived from the strategy's samples).
    #[serde(skip)]
    population: Vec<PhaseGenome>,
}

/// The unvalidated serialised form of [`PhaseCmaes`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PhaseCmaesState {
    settings: PhaseCmaesSettings,
    strategy: Cmaes,
    generation: u32,
    evaluations: u64,
    best: Option<Elite>,
}

impl TryFrom<PhaseCmaesState> for PhaseCmaes {
    type Error = EvoError;

    fn try_from(s: PhaseCmaesState) -> Result<Self, EvoError> {
        s.settings.validate("cmaes state settings")?;
        let bad = |problem: String| Err(EvoError::Checkpoint(format!("cmaes state: {problem}")));
        if s.strategy.dimension() != s.settings.cells.len() {
            return bad(format!(
                "the strategy has {} dimensions, settings.cells {}",
                s.strategy.dimension(),
                s.settings.cells.len()
            ));
        }
        if s.evaluations > s.settings.evaluations {
            return bad(format!(
                "{} evaluations told, more than the budget of {}",
                s.evaluations, s.settings.evaluations
            ));
        }
        if let Some(e) = &s.best {
            let bound = s.settings.offset_bound;
            if e.genome.len() != s.settings.lattice_cells
                || gene_outside(&e.genome, bound).is_some()
                || !e.fitness.is_finite()
            {
                return bad("best is not a finite phase field within the bound".into());
            }
        }
        let mut search = PhaseCmaes {
            settings: s.settings,
            strategy: s.strategy,
            generation: s.generation,
            evaluations: s.evaluations,
            best: s.best,
            population: Vec::new(),
        };
        search.population = search.fields();
        Ok(search)
    }
}

impl PhaseCmaes {
    /// A new search with `settings` (validated), from `mean` (one value per acting cell, in
    /// the profile's unit) or, when `None`, from the settings' initial mean; its best so far
    /// starts as `best` (e.g. the controller it continues from).
    pub fn new(
        settings: PhaseCmaesSettings,
        mean: Option<Vec<f64>>,
        best: Option<Elite>,
        seed: u64,
    ) -> Result<Self, EvoError> {
        settings.validate("cmaes")?;
        let n = settings.cells.len();
        let mean = match mean {
            Some(m) => m,
            None => match settings.initial_mean {
                InitialMean::Zero => vec![0.0; n],
                InitialMean::Uniform => {
                    let half = settings.period / 2.0;
                    let values =
                        Uniform::new_inclusive(-half, half).map_err(|e| EvoError::Config {
                            field: "cmaes.period".into(),
                            problem: e.to_string(),
                        })?;
                    // A stream no generation uses (generations use streams 1, 2, ...).
                    let mut rng = generation_rng(seed, u32::MAX);
                    (0..n).map(|_| values.sample(&mut rng)).collect()
                }
            },
        };
        if mean.len() != n {
            return Err(EvoError::Config {
                field: "cmaes mean".into(),
                problem: format!("has {} values for {n} acting cells", mean.len()),
            });
        }
        let sigma = settings.sigma0_periods * settings.period;
        let strategy = Cmaes::new(settings.strategy.clone(), mean, sigma, seed)?;
        let mut search = PhaseCmaes {
            settings,
            strategy,
            generation: 0,
            evaluations: 0,
            best,
            population: Vec::new(),
        };
        search.population = search.fields();
        Ok(search)
    }

    /// The settings.
    pub fn settings(&self) -> &PhaseCmaesSettings {
        &self.settings
    }

    /// The strategy's state.
    pub fn strategy(&self) -> &Cmaes {
        &self.strategy
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Whether the budget is spent.
    pub fn exhausted(&self) -> bool {
        self.evaluations >= self.settings.evaluations
    }

    /// The current generation's fields: the strategy's samples, cut to the budget left.
    fn fields(&self) -> Vec<PhaseGenome> {
        let left = self.settings.evaluations.saturating_sub(self.evaluations);
        self.strategy
            .samples()
            .iter()
            .take(usize::try_from(left).unwrap_or(usize::MAX))
            .map(|x| self.settings.field(x))
            .collect()
    }
}

impl Algorithm for PhaseCmaes {
    type Genome = PhaseGenome;

    fn population(&self) -> &[PhaseGenome] {
        &self.population
    }

    fn generation(&self) -> u32 {
        self.generation
    }

    fn tell(&mut self, evaluations: &[Evaluation]) -> Result<GenerationReport, EvoError> {
        let ranks = told_ranks(self.population.len(), evaluations)?;
        let report = GenerationReport::from_ranks(self.generation, &ranks, 1);
        Elite::keep_best(&mut self.best, &self.population, &ranks);
        self.evaluations += ranks.len() as u64;
        self.generation += 1;
        if ranks.len() == self.strategy.lambda() {
            self.strategy.tell(&ranks)?;
        }
        self.population = self.fields();
        Ok(report)
    }

    fn best(&self) -> Option<(&PhaseGenome, f64)> {
        self.best.as_ref().map(|e| (&e.genome, e.fitness))
    }
}
