//! Evaluation results on the wire, checked against the context they belong to.

use bha_eval::{MorphologyOutcome, TaskOutcome, Timings};
use bha_evo::Evaluation;

use super::{finite, invalid, WireError};
use crate::v1 as pb;

/// The wire form of an outcome.
pub fn outcome_to_wire(task_id: u64, outcome: &TaskOutcome) -> pb::TaskResult {
    let (fitness_voxels, failure) = match &outcome.evaluation {
        Evaluation::Fitness(f) => (Some(*f), String::new()),
        Evaluation::Failed { reason } => (None, reason.clone()),
    };
    pb::TaskResult {
        task_id,
        outcome: Some(pb::task_result::Outcome::Evaluated(pb::Evaluated {
            morphologies: outcome
                .morphologies
                .iter()
                .map(|m| pb::MorphologyResult {
                    tip_dz_voxels: m.tip_dz_voxels,
                    diverged: m.diverged,
                    steps: m.steps,
                    nan_outputs: m.nan_outputs,
                })
                .collect(),
            fitness_voxels,
            failure,
        })),
        timings: Some(pb::Timings {
            decode_us: outcome.timings.decode_us,
            simulate_us: outcome.timings.simulate_us,
        }),
    }
}

/// An evaluated outcome from the wire, checked against what the context implies: one entry per
/// morphology (`expected_morphologies`), finite values, and — for simulation contexts — a
/// fitness that is exactly the mean of the entries, as [`bha_eval::mean_fitness`] computes it.
pub fn outcome_from_wire(
    evaluated: pb::Evaluated,
    timings: Option<pb::Timings>,
    expected_morphologies: usize,
) -> Result<TaskOutcome, WireError> {
    let n = evaluated.morphologies.len();
    let morphologies: Vec<MorphologyOutcome> = evaluated
        .morphologies
        .into_iter()
        .map(|m| MorphologyOutcome {
            tip_dz_voxels: m.tip_dz_voxels,
            diverged: m.diverged,
            steps: m.steps,
            nan_outputs: m.nan_outputs,
        })
        .collect();
    let evaluation = match (evaluated.fitness_voxels, evaluated.failure.is_empty()) {
        (Some(_), false) => {
            return Err(invalid(
                "result.evaluated",
                "both a fitness and a failure reason",
            ))
        }
        (None, true) => {
            return Err(invalid(
                "result.evaluated",
                "neither a fitness nor a failure reason",
            ))
        }
        (None, false) => Evaluation::Failed {
            reason: evaluated.failure,
        },
        (Some(f), true) => {
            finite("result.evaluated.fitness_voxels", f)?;
            if n != expected_morphologies {
                return Err(invalid(
                    "result.evaluated.morphologies",
                    format!("{n} entries, the context has {expected_morphologies} morphologies"),
                ));
            }
            for (i, m) in morphologies.iter().enumerate() {
                finite(
                    &format!("result.evaluated.morphologies[{i}].tip_dz_voxels"),
                    m.tip_dz_voxels,
                )?;
                if m.diverged {
                    return Err(invalid(
                        format!("result.evaluated.morphologies[{i}].diverged"),
                        "a diverged simulation cannot have a fitness",
                    ));
                }
            }
            if n > 0 {
                let mean = bha_eval::mean_fitness(&morphologies);
                if mean.to_bits() != f.to_bits() {
                    return Err(invalid(
                        "result.evaluated.fitness_voxels",
                        format!("{f} is not the mean of the morphologies' values ({mean})"),
                    ));
                }
            }
            Evaluation::Fitness(f)
        }
    };
    if n > expected_morphologies {
        return Err(invalid(
            "result.evaluated.morphologies",
            format!("{n} entries, the context has {expected_morphologies} morphologies"),
        ));
    }
    let timings = timings.unwrap_or_default();
    Ok(TaskOutcome {
        evaluation,
        morphologies,
        timings: Timings {
            decode_us: timings.decode_us,
            simulate_us: timings.simulate_us,
        },
    })
}
