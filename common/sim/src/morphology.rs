//! The world as plain data: a lattice of cells, a palette of materials, boundary conditions.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::dof::Dof;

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
    /// Static friction coefficient with the floor (`uStatic`, dimensionless).
    #[serde(default = "default_static_friction")]
    pub static_friction: f64,
    /// Dynamic friction coefficient with the floor (`uDynamic`, dimensionless).
    #[serde(default = "default_dynamic_friction")]
    pub dynamic_friction: f64,
}

fn default_static_friction() -> f64 {
    1.0
}

fn default_dynamic_friction() -> f64 {
    0.5
}

impl Material {
    /// The paper's passive material (palette entry 1 of `base_controller.vxa`, "Passive_Soft").
    pub fn paper_passive() -> Self {
        Material {
            name: "Passive_Soft".to_string(),
            youngs_modulus_pa: 5.0e6,
            density_kg_m3: 1.0e6,
            poisson_ratio: 0.35,
            cte_per_k: 0.0,
            static_friction: 1.0,
            dynamic_friction: 0.5,
        }
    }

    /// The paper's contractile material (palette entry 3 of `base_controller.vxa`, "Active_+").
    pub fn paper_active() -> Self {
        Material {
            name: "Active_+".to_string(),
            cte_per_k: 0.01,
            ..Material::paper_passive()
        }
    }
}

/// A boundary-condition region, as in the .vxa `FRegion` (a box primitive).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundaryRegion {
    /// Lower corner of the box, as a fraction of the workspace size (x, y, z).
    pub corner: [f64; 3],
    /// Size of the box, as a fraction of the workspace size (x, y, z).
    pub size: [f64; 3],
    /// Fixed degrees of freedom, bit mask: bits 0-2 translation x/y/z, bits 3-5 rotation x/y/z
    /// (63 = fully fixed; see [`Dof`]).
    pub dof_fixed: u8,
    /// Total external force on the region, in N, shared equally by the voxels it touches (as
    /// VoxCAD does with an FRegion's force).
    pub force_n: [f64; 3],
    /// Total external torque on the region, in N·m, shared equally by the voxels it touches.
    pub torque_nm: [f64; 3],
}

impl BoundaryRegion {
    /// The paper's fixed end: the box x ∈ [0, 0.01] of the workspace, all 6 DOF fixed. It touches
    /// exactly the x = 0 voxels.
    pub fn fixed_x0_face() -> Self {
        BoundaryRegion {
            corner: [0.0, 0.0, 0.0],
            size: [0.01, 1.0, 1.0],
            dof_fixed: Dof::ALL.bits(),
            force_n: [0.0; 3],
            torque_nm: [0.0; 3],
        }
    }

    /// True if this region's box overlaps the nominal box of cell (x, y, z) (`CP_Box::IsTouching`):
    /// the region is given in fractions of the workspace `dims · L`.
    pub fn touches(&self, dims: [usize; 3], voxel_size_m: f64, cell: [usize; 3]) -> bool {
        (0..3).all(|a| {
            let workspace = dims[a] as f64 * voxel_size_m;
            let lo = self.corner[a] * workspace;
            let hi = (self.corner[a] + self.size[a]) * workspace;
            let centre = voxel_size_m * (cell[a] as f64 + 0.5);
            let half = voxel_size_m / 2.0;
            centre - half < hi && centre + half > lo
        })
    }

    /// True if all 6 degrees of freedom are fixed.
    pub fn fixes_all(&self) -> bool {
        Dof::from_bits_truncate(self.dof_fixed).is_all()
    }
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

    /// Number of non-empty cells (voxels).
    pub fn voxel_count(&self) -> usize {
        self.cells.iter().filter(|&&m| m != 0).count()
    }

    /// The paper's palette: 1 = passive, 3 = contractile (values of `base_controller.vxa`).
    pub fn paper_palette() -> BTreeMap<u8, Material> {
        BTreeMap::from([
            (1, Material::paper_passive()),
            (3, Material::paper_active()),
        ])
    }

    /// Cell coordinates (x, y, z) of a lattice index.
    pub fn coords(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }
}
