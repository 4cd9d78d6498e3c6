//! Scoring a morphology instead of a controller: the task carries the morphology
//! ([`TaskGenome::Morphology`]) and the context a fixed controller ([`MorphologyContext`]): every
//! voxel actuated with the same phase offset. The fitness is the tip displacement, in voxel
//! lengths, as for a controller — what a morphology search ranks designs by.

use std::time::Instant;

use bha_evo::Evaluation;
use bha_sim::{Morphology, SimSettings, World};
use serde::{Deserialize, Serialize};

use crate::{EvalError, MorphologyOutcome, TaskOutcome, Timings};

/// The context of a morphology-scoring task: the simulation settings and the uniform phase
/// offset every voxel gets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MorphologyContext {
    /// Simulation settings (profile and every numeric setting).
    pub settings: SimSettings,
    /// The phase offset of every voxel, in the profile's phase unit (periods for `paper`,
    /// radians for `physical`). Must be finite.
    pub phase: f64,
}

/// Simulates `morphology` under `context`'s uniform controller: one [`MorphologyOutcome`], the
/// fitness its tip displacement. An invalid morphology, a diverged run or a non-finite tip is a
/// failed evaluation with its reason.
pub(crate) fn evaluate_morphology(
    context: &MorphologyContext,
    morphology: &Morphology,
) -> TaskOutcome {
    if !context.phase.is_finite() {
        return TaskOutcome::failed(format!(
            "the uniform phase offset {} is not finite",
            context.phase
        ));
    }
    let t0 = Instant::now();
    let simulation = |problem: String| EvalError::Simulation {
        morphology: morphology.name.clone(),
        problem,
    };
    let outcome = World::new(morphology, &context.settings)
        .and_then(|world| world.run(&vec![context.phase; morphology.cell_count()]))
        .map_err(|e| simulation(e.to_string()));
    let timings = Timings {
        decode_us: 0,
        simulate_us: u64::try_from(t0.elapsed().as_micros()).unwrap_or(u64::MAX),
    };
    let out = match outcome {
        Ok(out) => out,
        Err(why) => {
            return TaskOutcome {
                timings,
                ..TaskOutcome::error(&why)
            }
        }
    };
    let tip_dz_voxels = out.tip_dz_m / morphology.voxel_size_m;
    let evaluation = if out.diverged {
        Evaluation::Failed {
            reason: EvalError::Diverged {
                morphology: morphology.name.clone(),
                steps: out.steps,
            }
            .to_string(),
        }
    } else if !tip_dz_voxels.is_finite() {
        Evaluation::Failed {
            reason: EvalError::NonFiniteTip {
                morphology: morphology.name.clone(),
            }
            .to_string(),
        }
    } else {
        Evaluation::Fitness(tip_dz_voxels)
    };
    TaskOutcome {
        evaluation,
        morphologies: vec![MorphologyOutcome {
            tip_dz_voxels,
            diverged: out.diverged,
            steps: out.steps,
            nan_outputs: 0,
        }],
        timings,
    }
}
