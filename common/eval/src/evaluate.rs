//! [`evaluate`]: decodes a genome into phase offsets for each morphology of the context (on that
//! morphology's own lattice), simulates each, and returns the per-morphology tip displacements
//! and their mean as the fitness, in voxel lengths. A diverged simulation or a genome that does
//! not fit the context is a failed evaluation with its reason — never a made-up fitness.

use std::time::Instant;

use bha_evo::Evaluation;
use bha_sim::{SimError, SimOutcome, World};

use crate::decode::{lattice_of, Decoded, Decoder};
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

/// [`evaluate`] of several genomes in one context, outcomes in genome order. In a simulation
/// context the genomes' phase fields on each morphology run together through
/// [`World::run_batch`] (one field per SIMD lane): each outcome is the one `evaluate` gives
/// (timings aside), since every lane is bit-identical to the field's single run. Other contexts
/// evaluate the genomes one by one.
pub fn evaluate_batch(context: &EvalContext, genomes: &[&TaskGenome]) -> Vec<TaskOutcome> {
    match context {
        EvalContext::Simulation(sim) => evaluate_simulations(sim, genomes, World::run_batch),
        _ => genomes.iter().map(|g| evaluate(context, g)).collect(),
    }
}

/// How many genomes [`evaluate_batch`] simulates at once on this CPU: the lanes of the batch
/// engine ([`World::batch_lanes`]: 4 with AVX2, else 2).
pub fn batch_lanes() -> usize {
    World::batch_lanes()
}

/// [`evaluate_batch`] with a panic inside it caught: the genomes are then evaluated again one by
/// one with [`evaluate_caught`], so a genome that panics fails alone, as it would unbatched.
pub fn evaluate_batch_caught(
    context: &EvalContext,
    genomes: &[&TaskGenome],
) -> Vec<Result<TaskOutcome, EvalError>> {
    match catch_panic(|| evaluate_batch(context, genomes)) {
        Ok(outcomes) => outcomes.into_iter().map(Ok).collect(),
        Err(_) => genomes
            .iter()
            .map(|g| evaluate_caught(context, g))
            .collect(),
    }
}

fn evaluate_simulation(sim: &SimulationContext, genome: &TaskGenome) -> TaskOutcome {
    let one_by_one = |world: &World, fields: &[&[f64]]| -> Vec<Result<SimOutcome, SimError>> {
        fields.iter().map(|f| world.run(f)).collect()
    };
    evaluate_simulations(sim, &[genome], one_by_one)
        .pop()
        .expect("one outcome per genome")
}

/// A genome of a batch while its morphologies are simulated.
struct Pending<'a> {
    decoder: Decoder<'a>,
    morphologies: Vec<MorphologyOutcome>,
    failure: Option<EvalError>,
    timings: Timings,
}

/// Decode every genome on each morphology in turn and simulate the fields of that morphology
/// together with `run` (one outcome per field, in order). A genome that fails to decode or whose
/// simulation errs is finished with that error; a diverged morphology fails the genome but its
/// other morphologies are still simulated, as in a single evaluation.
fn evaluate_simulations<'g>(
    sim: &SimulationContext,
    genomes: &[&'g TaskGenome],
    run: impl Fn(&World, &[&[f64]]) -> Vec<Result<SimOutcome, SimError>>,
) -> Vec<TaskOutcome> {
    if sim.morphologies.is_empty() {
        return genomes
            .iter()
            .map(|_| TaskOutcome::error(&EvalError::NoMorphology))
            .collect();
    }
    let mut done: Vec<Option<TaskOutcome>> = vec![None; genomes.len()];
    let mut pending: Vec<Option<Pending<'g>>> = genomes
        .iter()
        .zip(&mut done)
        .map(|(&genome, done)| {
            let t0 = Instant::now();
            let decoder = sim
                .substrate_id()
                .and_then(|substrate| Decoder::new(&sim.controller, substrate, genome));
            match decoder {
                Ok(decoder) => Some(Pending {
                    decoder,
                    morphologies: Vec::with_capacity(sim.morphologies.len()),
                    failure: None,
                    timings: Timings {
                        decode_us: micros(t0.elapsed()),
                        simulate_us: 0,
                    },
                }),
                Err(why) => {
                    *done = Some(TaskOutcome::error(&why));
                    None
                }
            }
        })
        .collect();
    for (index, morphology) in sim.morphologies.iter().enumerate() {
        let lattice = lattice_of(morphology);
        // Decode each running genome on this morphology.
        let mut fields: Vec<(usize, Decoded)> = Vec::with_capacity(genomes.len());
        for (g, slot) in pending.iter_mut().enumerate() {
            let Some(p) = slot else { continue };
            let t0 = Instant::now();
            let decoded = p.decoder.offsets(&lattice);
            p.timings.decode_us += micros(t0.elapsed());
            match decoded {
                Ok(decoded) => fields.push((g, decoded)),
                Err(why) => {
                    done[g] = Some(TaskOutcome {
                        timings: p.timings,
                        ..TaskOutcome::error(&why.on(&morphology.name))
                    });
                    *slot = None;
                }
            }
        }
        if fields.is_empty() {
            break;
        }
        let t1 = Instant::now();
        let outcomes = sim.world(index).map(|world| {
            let refs: Vec<&[f64]> = fields.iter().map(|(_, d)| d.values.as_slice()).collect();
            run(world, &refs)
        });
        // The batch's time, shared out evenly (timings are diagnostics only).
        let share = micros(t1.elapsed()) / fields.len() as u64;
        let outcomes: Vec<Result<Result<SimOutcome, SimError>, EvalError>> = match outcomes {
            Ok(outcomes) => outcomes.into_iter().map(Ok).collect(),
            Err(err) => vec![Err(err); fields.len()],
        };
        for ((g, decoded), outcome) in fields.into_iter().zip(outcomes) {
            let p = pending[g].as_mut().expect("a decoded genome is pending");
            p.timings.simulate_us += share;
            let outcome = outcome.and_then(|o| {
                o.map_err(|e| EvalError::Simulation {
                    morphology: morphology.name.clone(),
                    problem: e.to_string(),
                })
            });
            match outcome {
                Ok(out) => {
                    let tip_dz_voxels = out.tip_dz_m / morphology.voxel_size_m;
                    if p.failure.is_none() {
                        if out.diverged {
                            p.failure = Some(EvalError::Diverged {
                                morphology: morphology.name.clone(),
                                steps: out.steps,
                            });
                        } else if !tip_dz_voxels.is_finite() {
                            p.failure = Some(EvalError::NonFiniteTip {
                                morphology: morphology.name.clone(),
                            });
                        }
                    }
                    p.morphologies.push(MorphologyOutcome {
                        tip_dz_voxels,
                        diverged: out.diverged,
                        steps: out.steps,
                        nan_outputs: decoded.nan_outputs,
                    });
                }
                Err(err) => {
                    let p = pending[g].take().expect("pending");
                    done[g] = Some(TaskOutcome {
                        morphologies: p.morphologies,
                        timings: p.timings,
                        ..TaskOutcome::error(&err)
                    });
                }
            }
        }
    }
    done.into_iter()
        .zip(pending)
        .map(|(done, pending)| match (done, pending) {
            (Some(outcome), _) => outcome,
            (None, Some(p)) => TaskOutcome {
                evaluation: match p.failure {
                    Some(reason) => Evaluation::Failed {
                        reason: reason.to_string(),
                    },
                    None => Evaluation::Fitness(mean_fitness(&p.morphologies)),
                },
                morphologies: p.morphologies,
                timings: p.timings,
            },
            (None, None) => unreachable!("a genome is either pending or done"),
        })
        .collect()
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
    catch_panic(|| evaluate(context, genome))
}

/// `f()`, or its panic as [`EvalError::Panicked`] with the panic's message.
fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, EvalError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string());
        EvalError::Panicked(message)
    })
}
