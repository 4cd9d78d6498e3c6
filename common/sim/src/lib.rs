//! `bha-sim`: the voxel soft-body simulator of biohybrid actuators.
//!
//! * [`morphology`] — the world as plain data: lattice, material palette, boundary conditions.
//! * [`settings`] — every numeric setting of a simulation in one typed struct, with the `paper`
//!   and `physical` presets.
//!
//! The domain crates do no I/O: parsers take `&str`, writers return `String`.

pub mod morphology;
pub mod settings;

pub use morphology::{BoundaryRegion, Material, Morphology};
pub use settings::{Profile, SimSettings};
