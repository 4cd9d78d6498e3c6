//! [`evaluate`]: decodes a genome into phase offsets for each morphology of the context (on that
//! morphology's own lattice), simulates each, and returns the per-morphology tip displacements
//! and their mean as the fitness, in voxel lengths. A diverged simulation or a genome that does
//! not fit the context is a failed evaluation with its reason — never a made-up fitness.

use std::time::Instant;

use bha_evo::Evaluation;

use crate::decode::{lattice_of, Decoder};
use crate::morphology::evaluate_morphology;
use crate::{
    mean_fitness, EvalContext, EvalError, MorphologyOutcome, SimulationContext, TaskGenome,
    TaskOutcome, Timings,
};

/// Evaluates one genome in a context. Pure and deterministic: the same inputs give the same
/// outcome bit for bit (timings aside), on any worker.
pub fn evaluate(context: &EvalContext, genome: &TaskGenome) -> TaskOutcome {
    match context {
        EvalContext::Probe => TaskOutcome {
            evaluation: Evaluation::Fitness(probe_fitness(genome)),
            morphologies: Vec::new(),
            timings: Timings::default(),
        },
        EvalContext::TimedProbe { wait_us } => {
            let t0 = Instant::now();
            std::thread::sleep(std::time::Duration::from_micros(*wait_us));
            TaskOutcome {
                evaluation: Evaluation::Fitness(probe_fitness(genome)),
                morphologies: Vec::new(),
                // The wait as measured (the sleep may overrun): what the worker was busy for.
                timings: Timings {
                    decode_us: 0,
                    simulate_us: t0.elapsed().as_micros() as u64,
                },
            }
        }
        EvalContext::Simulation(sim) => evaluate_simulation(sim, genome),
        EvalContext::Morphology(context) => match genome {
            TaskGenome::Morphology(morphology) => evaluate_morphology(context, morphology),
            other => TaskOutcome::error(&EvalError::KindMismatch {
                genome: other.kind(),
                controller: "uniform-phase morphology",
            }),
        },
    }
}

/// The fitness of a genome in a [`EvalContext::Probe`] context: a cheap, finite, deterministic
/// function of the genome (the mean of the finite GA offsets, of the CPPN's finite
/// connection weights, or of a morphology's material ids).
pub fn probe_fitness(genome: &TaskGenome) -> f64 {
    match genome {
        TaskGenome::Neat(g) | TaskGenome::HyperNeat { cppn: g, .. } => {
            finite_mean(g.connections.iter().map(|c| c.weight))
        }
        TaskGenome::Ga(offsets) => finite_mean(offsets.iter().copied()),
        TaskGenome::Morphology(m) => finite_mean(m.cells.iter().map(|&c| f64::from(c))),
    }
}

fn finite_mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .filter(|v| v.is_finite())
        .fold((0.0, 0u64), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

fn evaluate_simulation(sim: &SimulationContext, genome: &TaskGenome) -> TaskOutcome {
    if sim.morphologies.is_empty() {
        return TaskOutcome::error(&EvalError::NoMorphology);
    }
    let mut timings = Timings::default();
    let mut morphologies = Vec::with_capacity(sim.morphologies.len());
    let mut failure: Option<EvalError> = None;
    let t0 = Instant::now();
    let decoder = sim
        .substrate_id()
        .and_then(|substrate| Decoder::new(&sim.controller, substrate, genome));
    let mut decoder = match decoder {
        Ok(d) => d,
        Err(why) => return TaskOutcome::error(&why),
    };
    timings.decode_us += micros(t0.elapsed());
    for (index, morphology) in sim.morphologies.iter().enumerate() {
        let t0 = Instant::now();
        let decoded = match decoder.offsets(&lattice_of(morphology)) {
            Ok(decoded) => decoded,
            Err(why) => {
                return TaskOutcome {
                    timings,
                    ..TaskOutcome::error(&why.on(&morphology.name))
                }
            }
        };
        let t1 = Instant::now();
        timings.decode_us += micros(t1 - t0);
        let outcome = sim.world(index).and_then(|world| {
            world
                .run(&decoded.values)
                .map_err(|e| EvalError::Simulation {
                    morphology: morphology.name.clone(),
                    problem: e.to_string(),
                })
        });
        timings.simulate_us += micros(t1.elapsed());
        match outcome {
            Ok(out) => {
                let tip_dz_voxels = out.tip_dz_m / morphology.voxel_size_m;
                if failure.is_none() {
                    if out.diverged {
                        failure = Some(EvalError::Diverged {
                            morphology: morphology.name.clone(),
                            steps: out.steps,
                        });
                    } else if !tip_dz_voxels.is_finite() {
                        failure = Some(EvalError::NonFiniteTip {
                            morphology: morphology.name.clone(),
                        });
                    }
                }
                morphologies.push(MorphologyOutcome {
                    tip_dz_voxels,
                    diverged: out.diverged,
                    steps: out.steps,
                    nan_outputs: decoded.nan_outputs,
                });
            }
            Err(err) => {
                return TaskOutcome {
                    morphologies,
                    timings,
                    ..TaskOutcome::error(&err)
                }
            }
        }
    }
    let evaluation = match failure {
        Some(reason) => Evaluation::Failed {
            reason: reason.to_string(),
        },
        None => Evaluation::Fitness(mean_fitness(&morphologies)),
    };
    TaskOutcome {
        evaluation,
        morphologies,
        timings,
    }
}

fn micros(d: std::time::Duration) -> u64 {
    u64::try_from(d.as_micros()).unwrap_or(u64::MAX)
}

/// [`evaluate`], with a panic inside it (a defect) caught and returned as
/// [`EvalError::Panicked`] with its message, so a worker thread survives it and the server can
/// count the attempt as failed and re-dispatch the task.
pub fn evaluate_caught(
    context: &EvalContext,
    genome: &TaskGenome,
) -> Result<TaskOutcome, EvalError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| evaluate(context, genome))).map_err(
        |payload| {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            EvalError::Panicked(message)
        },
    )
}
