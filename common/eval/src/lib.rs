//! `bha-eval`: what a worker does with a task. Pure, synchronous, no RNG and no I/O: one code
//! path for the server's embedded workers and for remote `bha-worker` processes, so a result
//! never depends on where it was computed.
//!
//! * [`context`] — [`EvalContext`]: the morphologies, the simulation settings and how genomes
//!   are decoded ([`ControllerSpec`]); sent once per worker and cached by its content hash.
//! * [`genome`] — [`TaskGenome`]: a NEAT CPPN, a HyperNEAT CPPN with its substrate id, or GA
//!   offsets, or a morphology to score.
//! * [`morphology`] — [`MorphologyContext`]: a morphology search's task, a morphology scored
//!   under a uniform-phase controller.
//! * [`decode`] — the one decoder from a genome to phase offsets ([`decode::phase_offsets`]),
//!   used by the workers and by a run's best-controller files.
//! * [`evaluate()`] — decode, simulate every morphology, average: a [`TaskOutcome`].
//! * [`hash`] — [`sha256_hex`], the content hash of contexts, substrates and run files.

pub mod context;
pub mod decode;
pub mod error;
mod evaluate;
pub mod genome;
pub mod hash;
pub mod morphology;
pub mod outcome;

pub use context::{ControllerSpec, EvalContext, SimulationContext};
pub use decode::{lattice_of, Decoded, Decoder};
pub use error::EvalError;
pub use evaluate::{
    evaluate, evaluate_batch, evaluate_batch_caught, evaluate_caught, evaluate_grouped,
    probe_fitness,
};
pub use genome::TaskGenome;
pub use hash::{sha256_hex, substrate_id};
pub use morphology::MorphologyContext;
pub use outcome::{mean_fitness, MorphologyOutcome, TaskOutcome, Timings};
