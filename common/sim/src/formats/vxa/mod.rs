//! VoxCAD/Voxelyze `.vxa` worlds: import and export.
//!
//! A .vxa file holds the simulator and environment settings, the boundary conditions, the
//! material palette, the lattice, and the structure: one `<Layer>` of material characters per
//! z layer (`ASCII_READABLE`: character x + X·y of layer z is material `char − '0'`, `'0'` empty)
//! and, optionally, one `<PhaseOffset>` layer per z of X·Y comma-separated values in the same
//! order. The phase list keeps an entry for every cell, empty ones included; the engine uses only
//! the entries of non-empty cells, which is the reference engine's compaction (physics.md §1).
//!
//! * [`import_vxa`] reads a complete world (morphology, phase offsets, settings).
//! * [`import_template`] reads only the settings, palette, boundary conditions and voxel size of a
//!   file such as the paper's `base_controller.vxa`, which has no structure (`X_Voxels` 0).
//! * [`export_vxa`] writes a world that the paper's engine runs (`voxelyze -f FILE.vxa`, with the
//!   elements of the authors' template, features the model lacks written as off), that VoxCAD
//!   opens, and that [`import_vxa`] reads back exactly.
//!
//! The importer is strict: every element must be known. A setting the engine does not model must
//! be off, settings must not contradict each other, and values must be finite and in range; the
//! errors name the element path and line.

mod convert;
mod export;
mod import;
mod schema;
mod tree;

use std::collections::BTreeMap;

use thiserror::Error;

use crate::morphology::{BoundaryRegion, Material, Morphology};
use crate::validate::MorphologyError;

pub use export::{export_vxa, ENGINE_FITNESS_FILE};
pub use import::{import_template, import_vxa};

/// The `Name` of the palette entries the export writes for material ids the morphology does not
/// define. The paper's engine and VoxCAD take the n-th `<Material>` as material n (they do not
/// read the `ID` attribute), so a palette must list ids 1, 2, 3, … without gaps; the importer
/// drops an entry of this name that no voxel uses, so the morphology reads back unchanged.
pub const PALETTE_GAP_NAME: &str = "Unused_Id";

/// The simulator and environment settings of a .vxa world that the engine models, with the file's
/// names and units. Settings the engine does not model are not kept: the importer requires them
/// to be off.
#[derive(Clone, Debug, PartialEq)]
pub struct VxaSettings {
    /// `DtFrac`: the time step as a fraction of the stability-limited optimal step (0, 1].
    pub dt_frac: f64,
    /// `BondDampingZ`: damping ratio of the internal bonds.
    pub bond_damping_z: f64,
    /// `ColDampingZ`: damping ratio of floor contacts (the floor is not modelled; kept for export).
    pub col_damping_z: f64,
    /// `SlowDampingZ`: damping ratio of the damping of every voxel to ground.
    pub slow_damping_z: f64,
    /// `SelfColEnabled`: whether voxels collide with each other (surface-horizon system).
    pub self_collisions: bool,
    /// `CollisionHorizon`: the collision horizon, in voxel lengths.
    pub collision_horizon: f64,
    /// `StopConditionValue` with `StopConditionType` 2: the simulated time, in s.
    pub stop_time_s: f64,
    /// `InitCmTime`: the time before which no trace entry is recorded, in s.
    pub init_cm_time_s: f64,
    /// `ActuationStartTime`: actuation starts at this time, in s.
    pub actuation_start_s: f64,
    /// `MinTempFact`: the smallest voxel scale factor actuation may reach.
    pub min_temp_fact: f64,
    /// `GravEnabled`: whether gravity acts.
    pub gravity: bool,
    /// `GravAcc`: the gravitational acceleration along z, in m/s² (negative is down).
    pub grav_acc_m_s2: f64,
    /// `TempAmp`: the actuation temperature amplitude as written (°C).
    pub temp_amp: f64,
    /// `TempBase`: the base temperature (°C); the paper's engine actuates with TempAmp − TempBase.
    pub temp_base: f64,
    /// `TempPeriod`: the actuation period, in s.
    pub temp_period_s: f64,
    /// `TimeBetweenTraces`: the interval between tip-trace entries, in s.
    pub time_between_traces_s: f64,
}

impl VxaSettings {
    /// The settings of the paper's `base_controller.vxa`.
    pub fn paper() -> Self {
        Self {
            dt_frac: 0.9,
            bond_damping_z: 1.0,
            col_damping_z: 0.8,
            slow_damping_z: 0.01,
            self_collisions: true,
            collision_horizon: 2.0,
            stop_time_s: 0.07,
            init_cm_time_s: 0.0,
            actuation_start_s: 0.0,
            min_temp_fact: 0.1,
            gravity: false,
            grav_acc_m_s2: 0.0,
            temp_amp: 39.4714242553,
            temp_base: 25.0,
            temp_period_s: 0.25,
            time_between_traces_s: 0.01,
        }
    }
}

impl Default for VxaSettings {
    fn default() -> Self {
        Self::paper()
    }
}

/// A complete .vxa world.
#[derive(Clone, Debug, PartialEq)]
pub struct VxaWorld {
    /// The morphology (validated).
    pub morphology: Morphology,
    /// The file's phase offsets, one per lattice cell in z, y, x order, if it has a
    /// `<PhaseOffset>` section.
    pub phase_offsets: Option<Vec<f64>>,
    /// The simulator and environment settings.
    pub settings: VxaSettings,
}

/// The settings part of a .vxa file: everything but the structure.
#[derive(Clone, Debug, PartialEq)]
pub struct VxaTemplate {
    /// The simulator and environment settings.
    pub settings: VxaSettings,
    /// The material palette, by id.
    pub palette: BTreeMap<u8, Material>,
    /// The boundary conditions.
    pub boundary: Vec<BoundaryRegion>,
    /// `Lattice_Dim`: the voxel size, in m.
    pub voxel_size_m: f64,
}

impl VxaTemplate {
    /// A morphology of `dims` cells with this template's palette, boundary and voxel size,
    /// validated.
    pub fn morphology(
        &self,
        name: &str,
        dims: [usize; 3],
        cells: Vec<u8>,
    ) -> Result<Morphology, MorphologyError> {
        let palette = without_unused_gaps(&self.palette, &cells);
        let morphology = Morphology {
            name: name.to_owned(),
            dims,
            voxel_size_m: self.voxel_size_m,
            cells,
            palette,
            boundary: self.boundary.clone(),
        };
        morphology.validate()?;
        Ok(morphology)
    }
}

/// `palette` without the placeholders ([`PALETTE_GAP_NAME`]) that no cell uses.
fn without_unused_gaps(palette: &BTreeMap<u8, Material>, cells: &[u8]) -> BTreeMap<u8, Material> {
    palette
        .iter()
        .filter(|(id, material)| material.name != PALETTE_GAP_NAME || cells.contains(id))
        .map(|(&id, material)| (id, material.clone()))
        .collect()
}

/// Why a .vxa text cannot be imported or exported. `line` is 1-based; `path` is the element path
/// from the root, e.g. `VXA/Simulator/Integration/DtFrac`.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum VxaError {
    /// The text is not well-formed XML.
    #[error("XML syntax error at line {line}: {message}")]
    Xml { line: usize, message: String },
    /// The root element is not `<VXA>`.
    #[error("not a .vxa world: the root element is <{0}>, expected <VXA>")]
    NotVxa(String),
    /// An element the importer does not know.
    #[error("line {line}: unknown setting {path}")]
    Unknown { line: usize, path: String },
    /// A required element is absent.
    #[error("missing {path}")]
    Missing { path: String },
    /// An element that may appear once appears again.
    #[error("line {line}: {path} appears more than once")]
    Duplicate { line: usize, path: String },
    /// A value is not a number.
    #[error("line {line}: {path} = {value:?} is not a number")]
    NotANumber {
        line: usize,
        path: String,
        value: String,
    },
    /// A value is NaN or infinite.
    #[error("line {line}: {path} = {value:?} is not a finite number")]
    NotFinite {
        line: usize,
        path: String,
        value: String,
    },
    /// A value outside its range.
    #[error("line {line}: {path} = {value} {problem}")]
    OutOfRange {
        line: usize,
        path: String,
        value: String,
        problem: &'static str,
    },
    /// A setting the engine does not model is turned on (or has an unsupported value).
    #[error("line {line}: {path} = {value} is not supported: {reason}")]
    Unsupported {
        line: usize,
        path: String,
        value: String,
        reason: String,
    },
    /// Settings that contradict each other.
    #[error("contradictory settings: {0}")]
    Contradictory(String),
    /// The file has no structure (a settings template such as base_controller.vxa).
    #[error(
        "no structure: X_Voxels × Y_Voxels × Z_Voxels is {nx} × {ny} × {nz}, so this .vxa is a settings \
         template without voxels (like base_controller.vxa); give a morphology (paper JSON, .vxa with \
         voxels, or builtin:NAME) and use this file only as a template"
    )]
    NoStructure { nx: String, ny: String, nz: String },
    /// Wrong number of `<Layer>` elements.
    #[error(
        "{section}: expected {expected} <Layer> elements (one per z, Z_Voxels), found {found}"
    )]
    LayerCount {
        section: &'static str,
        expected: usize,
        found: usize,
    },
    /// A layer of the wrong length.
    #[error(
        "{section} layer z = {z}: expected {expected} {unit} (X_Voxels × Y_Voxels), found {found}"
    )]
    LayerLength {
        section: &'static str,
        z: usize,
        expected: usize,
        found: usize,
        unit: &'static str,
    },
    /// A Data character that is no palette material.
    #[error(
        "Data layer z = {z}, character {index} (x = {x}, y = {y}): {found:?} is not a material of the \
         palette (palette ids: {known}; '0' is empty)"
    )]
    UnknownMaterialChar {
        z: usize,
        index: usize,
        x: usize,
        y: usize,
        found: char,
        known: String,
    },
    /// A phase offset that is not a finite number.
    #[error("PhaseOffset layer z = {z}, value {index} (x = {x}, y = {y}): {token:?} is not a finite number")]
    PhaseValue {
        z: usize,
        index: usize,
        x: usize,
        y: usize,
        token: String,
    },
    /// A material id that ASCII_READABLE data cannot hold.
    #[error("material id {0} cannot be written as ASCII_READABLE Data (ids 1-9 only)")]
    UnwritableMaterialId(u8),
    /// The morphology (or its phase offsets) failed validation.
    #[error("{0}")]
    Morphology(#[from] MorphologyError),
}

#[cfg(test)]
mod tests;
