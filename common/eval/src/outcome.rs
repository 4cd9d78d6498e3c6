//! What an evaluation returns.

use bha_evo::Evaluation;
use serde::{Deserialize, Serialize};

use crate::EvalError;

/// One morphology's simulation result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MorphologyOutcome {
    /// Tip displacement along z, in voxel lengths.
    pub tip_dz_voxels: f64,
    /// The simulation diverged (then `tip_dz_voxels` means nothing).
    pub diverged: bool,
    /// Simulation steps taken.
    pub steps: u64,
    /// Cells whose controller output was NaN and was given phase offset 0 (a diagnostic: such a
    /// controller is valid, but a run with many of them is worth a look).
    #[serde(default)]
    pub nan_outputs: u64,
}

/// Where the time of one evaluation went (diagnostics only: not deterministic).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timings {
    /// Genome decoding, in µs.
    pub decode_us: u64,
    /// All simulations, in µs.
    pub simulate_us: u64,
}

/// The result of one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskOutcome {
    /// The fitness (mean tip displacement in voxel lengths), or why the evaluation failed.
    pub evaluation: Evaluation,
    /// One entry per morphology of the context, in context order (empty when the evaluation
    /// failed before simulating, and for probe contexts).
    pub morphologies: Vec<MorphologyOutcome>,
    /// Timings.
    pub timings: Timings,
}

impl TaskOutcome {
    /// A failed evaluation with nothing simulated.
    pub fn failed(reason: impl Into<String>) -> Self {
        TaskOutcome {
            evaluation: Evaluation::Failed {
                reason: reason.into(),
            },
            morphologies: Vec::new(),
            timings: Timings::default(),
        }
    }

    /// A failed evaluation from its typed error.
    pub fn error(error: &EvalError) -> Self {
        Self::failed(error.to_string())
    }

    /// NaN controller outputs over every morphology.
    pub fn nan_outputs(&self) -> u64 {
        self.morphologies.iter().map(|m| m.nan_outputs).sum()
    }
}

/// The aggregate fitness: the mean of the per-morphology tip displacements, summed in context
/// order (the server recomputes it the same way to check a remote worker's result).
pub fn mean_fitness(morphologies: &[MorphologyOutcome]) -> f64 {
    let sum: f64 = morphologies.iter().map(|m| m.tip_dz_voxels).sum();
    sum / morphologies.len() as f64
}
