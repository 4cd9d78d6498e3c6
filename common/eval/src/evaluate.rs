//! [`evaluate`]: decodes a genome into phase offsets for each morphology of the context (on that
//! morphology's own lattice), simulates each, and returns the per-morphology tip displacements
//! and their mean as the fitness, in voxel lengths. A diverged simulation or a genome that does
//! not fit the context is a failed evaluation with its reason — never a made-up fitness.

use std::time::Instant;

use bha_evo::Evaluation;

use bha_sim::{Morphology, SimOutcome};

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
        EvalContext::Simulation(sim) => evaluate_simulations(sim, &[genome])
            .pop()
            .expect("one outcome per genome"),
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

/// One genome's evaluation on its way through the morphologies of a simulation context.
enum Slot<'g> {
    /// Decoded so far without a definitive failure (boxed: a decoder is large).
    Going(Box<Going<'g>>),
    /// Finished early: the genome does not fit, or a morphology cannot be simulated.
    Done(TaskOutcome),
}

struct Going<'g> {
    decoder: Decoder<'g>,
    morphologies: Vec<MorphologyOutcome>,
    /// The first morphology's divergence or non-finite tip: the evaluation fails with it, but
    /// every morphology is still simulated (their outcomes are diagnostics).
    failure: Option<EvalError>,
    timings: Timings,
}

impl Going<'_> {
    /// Ends the evaluation with `error`, keeping what was simulated.
    fn fail(&mut self, error: &EvalError) -> TaskOutcome {
        TaskOutcome {
            morphologies: std::mem::take(&mut self.morphologies),
            timings: self.timings,
            ..TaskOutcome::error(error)
        }
    }

    /// Adds the simulation of `morphology` with a field that had `nan_outputs` NaN cells.
    fn record(&mut self, morphology: &Morphology, out: &SimOutcome, nan_outputs: u64) {
        let tip_dz_voxels = out.tip_dz_m / morphology.voxel_size_m;
        if self.failure.is_none() {
            if out.diverged {
                self.failure = Some(EvalError::Diverged {
                    morphology: morphology.name.clone(),
                    steps: out.steps,
                });
            } else if !tip_dz_voxels.is_finite() {
                self.failure = Some(EvalError::NonFiniteTip {
                    morphology: morphology.name.clone(),
                });
            }
        }
        self.morphologies.push(MorphologyOutcome {
            tip_dz_voxels,
            diverged: out.diverged,
            steps: out.steps,
            nan_outputs,
        });
    }

    fn finish(self) -> TaskOutcome {
        let evaluation = match self.failure {
            Some(reason) => Evaluation::Failed {
                reason: reason.to_string(),
            },
            None => Evaluation::Fitness(mean_fitness(&self.morphologies)),
        };
        TaskOutcome {
            evaluation,
            morphologies: self.morphologies,
            timings: self.timings,
        }
    }
}

/// Evaluates `genomes` in a simulation context, morphology by morphology: the phase fields of
/// every genome still going are simulated together on the morphology's world, through the batch
/// engine ([`bha_sim::World::run_batch`], one field per SIMD lane) when there are several. Each outcome is
/// bit-identical to the genome's evaluation alone.
fn evaluate_simulations(sim: &SimulationContext, genomes: &[&TaskGenome]) -> Vec<TaskOutcome> {
    if sim.morphologies.is_empty() {
        return genomes
            .iter()
            .map(|_| TaskOutcome::error(&EvalError::NoMorphology))
            .collect();
    }
    let substrate = sim.substrate_id();
    let mut slots: Vec<Slot<'_>> = genomes
        .iter()
        .map(|genome| {
            let t0 = Instant::now();
            let decoder = substrate
                .clone()
                .and_then(|substrate| Decoder::new(&sim.controller, substrate, genome));
            match decoder {
                Ok(decoder) => Slot::Going(Box::new(Going {
                    decoder,
                    morphologies: Vec::with_capacity(sim.morphologies.len()),
                    failure: None,
                    timings: Timings {
                        decode_us: micros(t0.elapsed()),
                        simulate_us: 0,
                    },
                })),
                Err(why) => Slot::Done(TaskOutcome::error(&why)),
            }
        })
        .collect();
    for (index, morphology) in sim.morphologies.iter().enumerate() {
        simulate_morphology(sim, index, morphology, &mut slots);
    }
    slots
        .into_iter()
        .map(|slot| match slot {
            Slot::Going(going) => going.finish(),
            Slot::Done(outcome) => outcome,
        })
        .collect()
}

/// Decodes every going slot's field on morphology `index` and simulates them together.
fn simulate_morphology(
    sim: &SimulationContext,
    index: usize,
    morphology: &Morphology,
    slots: &mut [Slot<'_>],
) {
    let lattice = lattice_of(morphology);
    let mut fields: Vec<(usize, Decoded)> = Vec::with_capacity(slots.len());
    for (i, slot) in slots.iter_mut().enumerate() {
        let Slot::Going(going) = slot else { continue };
        let t0 = Instant::now();
        let decoded = going.decoder.offsets(&lattice);
        going.timings.decode_us += micros(t0.elapsed());
        match decoded {
            Ok(decoded) => fields.push((i, decoded)),
            Err(why) => {
                let timings = going.timings;
                *slot = Slot::Done(TaskOutcome {
                    timings,
                    ..TaskOutcome::error(&why.on(&morphology.name))
                });
            }
        }
    }
    if fields.is_empty() {
        return;
    }
    let t0 = Instant::now();
    let outcomes: Vec<Result<SimOutcome, EvalError>> = match sim.world(index) {
        Err(err) => fields.iter().map(|_| Err(err.clone())).collect(),
        Ok(world) => {
            let values: Vec<&[f64]> = fields.iter().map(|(_, d)| d.values.as_slice()).collect();
            let runs = match values.as_slice() {
                [one] => vec![world.run(one)],
                many => world.run_batch(many),
            };
            runs.into_iter()
                .map(|run| {
                    run.map_err(|e| EvalError::Simulation {
                        morphology: morphology.name.clone(),
                        problem: e.to_string(),
                    })
                })
                .collect()
        }
    };
    // The batch's time, shared evenly among its fields.
    let share = micros(t0.elapsed()) / fields.len() as u64;
    for ((i, decoded), outcome) in fields.into_iter().zip(outcomes) {
        let Slot::Going(going) = &mut slots[i] else {
            unreachable!("only going slots were decoded")
        };
        going.timings.simulate_us += share;
        match outcome {
            Ok(out) => going.record(morphology, &out, decoded.nan_outputs),
            Err(err) => {
                let done = going.fail(&err);
                slots[i] = Slot::Done(done);
            }
        }
    }
}

/// Evaluates several genomes in one context: the outcomes of [`evaluate`] on each genome, bit
/// for bit (timings aside), in genome order. In a simulation context the genomes' phase fields
/// are simulated [`bha_sim::World::batch_lanes`] at a time in the SIMD lanes of the batch engine, so a
/// worker holding several tasks of one context runs them faster than one after the other.
pub fn evaluate_batch(context: &EvalContext, genomes: &[&TaskGenome]) -> Vec<TaskOutcome> {
    match context {
        EvalContext::Simulation(sim) => evaluate_simulations(sim, genomes),
        _ => genomes.iter().map(|g| evaluate(context, g)).collect(),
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
    caught(|| evaluate(context, genome))
}

/// [`evaluate_batch`] with panics caught: when the batch panics, each genome is evaluated again
/// alone ([`evaluate_caught`]), so only a genome whose own evaluation panics gets
/// [`EvalError::Panicked`] and the others their outcomes.
pub fn evaluate_batch_caught(
    context: &EvalContext,
    genomes: &[&TaskGenome],
) -> Vec<Result<TaskOutcome, EvalError>> {
    match caught(|| evaluate_batch(context, genomes)) {
        Ok(outcomes) => outcomes.into_iter().map(Ok).collect(),
        Err(_) if genomes.len() > 1 => genomes
            .iter()
            .map(|genome| evaluate_caught(context, genome))
            .collect(),
        Err(panicked) => vec![Err(panicked)],
    }
}

fn caught<T>(f: impl FnOnce() -> T) -> Result<T, EvalError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string());
        EvalError::Panicked(message)
    })
}

/// Evaluates tasks that may belong to different contexts, each run of consecutive tasks of one
/// context (the same `Arc`) as one [`evaluate_batch_caught`]: what a worker holding a handful
/// of leased tasks does. Results in task order.
pub fn evaluate_grouped(
    tasks: &[(&std::sync::Arc<EvalContext>, &TaskGenome)],
) -> Vec<Result<TaskOutcome, EvalError>> {
    let mut results = Vec::with_capacity(tasks.len());
    for run in tasks.chunk_by(|a, b| std::sync::Arc::ptr_eq(a.0, b.0)) {
        let genomes: Vec<&TaskGenome> = run.iter().map(|(_, genome)| *genome).collect();
        results.extend(evaluate_batch_caught(run[0].0, &genomes));
    }
    results
}
