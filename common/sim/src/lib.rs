//! `bha-sim`: the voxel soft-body simulator of biohybrid actuators.
//!
//! * [`morphology`] — the world as plain data: lattice, material palette, boundary conditions.
//! * [`dof`] — the degrees of freedom a boundary condition fixes ([`Dof`]).
//! * [`validate`] — the checks every morphology passes before it is simulated.
//! * [`builtin`] — the project's own morphologies (`builtin:NAME`).
//! * [`settings`] — every numeric setting of a simulation in one typed struct, with the `paper`
//!   and `physical` presets.
//! * [`environment`] — the fluid, wall (with friction) and gravity around the body in the
//!   `physical` profile ([`Environment`]).
//! * [`formats`] — readers and writers: the paper's JSON, .vxa import/export, phase-offset files.
//! * [`engine`] — the Voxelyze model: [`World`] (prepared topology), [`simulate`], [`SimOutcome`].
//! * [`error`] — typed errors with messages that name the field and the problem.
//!
//! The domain crates do no I/O: parsers take `&str`, writers return `String`.

pub mod builtin;
pub mod dof;
pub mod engine;
pub mod environment;
pub mod error;
pub mod formats;
pub mod morphology;
pub mod settings;
pub mod validate;

pub use dof::Dof;
pub use engine::{simulate, BatchPath, SimOutcome, StepView, TraceEntry, World};
pub use environment::{Environment, Fluid, Wall};
pub use error::{FormatError, SimError};
pub use morphology::{BoundaryRegion, Material, Morphology};
pub use settings::{
    AmplitudeRule, ContactModel, Horizon, PhaseUnit, Profile, SimSettings, TipRule,
};
pub use validate::MorphologyError;

/// The engine's version: bumped whenever a change could alter the bits of a `paper` profile
/// result (a new phase order, another rounding, another default). Workers of another engine
/// version are refused by a server, and a run resumed on another one is refused unless asked.
pub const ENGINE_VERSION: u32 = 1;

/// The instruction-set path the batch engine takes on this CPU (`baseline`, `avx2`):
/// the paper profile's bits do not depend on it, the speed does.
pub fn engine_isa() -> &'static str {
    BatchPath::default_for_cpu().name()
}
