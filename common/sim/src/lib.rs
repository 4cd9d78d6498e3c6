//! `bha-sim`: the voxel soft-body simulator of biohybrid actuators.
//!
//! * [`morphology`] — the world as plain data: lattice, material palette, boundary conditions.
//! * [`boundary`] — which voxels a boundary region holds.
//! * [`validate`] — the checks every morphology passes before it is simulated.
//! * [`builtin`] — the project's own morphologies (`builtin:NAME`) and the paper's materials.
//! * [`formats`] — .vxa import/export and phase-offset files.
//! * [`settings`] — every numeric setting of a simulation in one typed struct, with the `paper`
//!   and `physical` presets.
//!
//! The domain crates do no I/O: parsers take `&str`, writers return `String`.

pub mod boundary;
pub mod builtin;
pub mod formats;
pub mod morphology;
pub mod settings;
pub mod validate;

pub use morphology::{BoundaryRegion, Material, Morphology};
pub use settings::{Profile, SimSettings};
pub use validate::MorphologyError;
