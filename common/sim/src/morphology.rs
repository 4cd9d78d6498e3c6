//! The world as plain data: a lattice of cells, a palette of materials, boundary conditions.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A voxel material (one palette entry of a .vxa file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Human-readable name ("Passive", "Active", ...).
    pub name: String,
    /// Young's modulus E, in Pa.
    pub youngs_modulus_pa: f64,
    /// Density ρ, in kg/m³.
    pub density_kg_m3: f64,
    /// Poisson ratio ν (dimensionless).
    pub poisson_ratio: f64,
    /// Coefficient of thermal expansion α, in 1/K (in the paper's model, strain per unit of
    /// actuation amplitude: 0 for passive, 0.01 for contractile voxels).
    pub cte_per_k: f64,
}

/// A boundary-condition region, as in the .vxa `FRegion` (a box primitive).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundaryRegion {
    /// Lower corner of the box, as a fraction of the workspace size (x, y, z).
    pub corner: [f64; 3],
    /// Size of the box, as a fraction of the workspace size (x, y, z).
    pub size: [f64; 3],
    /// Fixed degrees of freedom, bit mask: bits 0-2 translation x/y/z, bits 3-5 rotation x/y/z
    /// (63 = fully fixed).
    pub dof_fixed: u8,
    /// External force applied to each voxel in the region, in N.
    pub force_n: [f64; 3],
    /// External torque applied to each voxel in the region, in N·m.
    pub torque_nm: [f64; 3],
}

/// A BHA morphology: which material fills each cell of an `nx × ny × nz` lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Morphology {
    /// Name (e.g. the key of the paper's JSON file, or `builtin:NAME`).
    pub name: String,
    /// Lattice size in cells (x, y, z).
    pub dims: [usize; 3],
    /// Nominal voxel edge length L, in m.
    pub voxel_size_m: f64,
    /// Material id per cell, 0 = empty; cell (x, y, z) is at index `x + nx·(y + ny·z)`.
    pub cells: Vec<u8>,
    /// The materials by id (ids ≥ 1).
    pub palette: BTreeMap<u8, Material>,
    /// Boundary conditions (the paper: the x = 0 face fully fixed).
    pub boundary: Vec<BoundaryRegion>,
}

impl Morphology {
    /// Number of lattice cells (`nx·ny·nz`).
    pub fn cell_count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Lattice index of cell (x, y, z).
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    /// Cell coordinates (x, y, z) of a lattice index.
    pub fn coords(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }
}
