//! Which voxels a boundary-condition region holds (the reference engine's `CP_Box::IsTouching`).
//!
//! A region is a box given as fractions of the workspace (the lattice's extent, `dims · L`). A voxel
//! belongs to it when the voxel's nominal box (centre ± L/2) overlaps the region's box with a
//! positive volume, so the paper's region x ∈ [0, 0.01] of a 1 m workspace holds exactly the
//! x = 0 voxels.

use crate::morphology::{BoundaryRegion, Morphology};

/// Bit mask of [`BoundaryRegion::dof_fixed`] that fixes all six degrees of freedom.
pub const DOF_ALL: u8 = 0b11_1111;

impl BoundaryRegion {
    /// Whether the voxel of lattice cell `cell` (x, y, z) of `morphology` lies in this region.
    pub fn holds_cell(&self, morphology: &Morphology, cell: [usize; 3]) -> bool {
        let l = morphology.voxel_size_m;
        (0..3).all(|axis| {
            let workspace = morphology.dims[axis] as f64 * l;
            let lo = self.corner[axis] * workspace;
            let hi = (self.corner[axis] + self.size[axis]) * workspace;
            let vox_lo = cell[axis] as f64 * l;
            let vox_hi = vox_lo + l;
            vox_lo < hi && lo < vox_hi
        })
    }
}

impl Morphology {
    /// The fixed degrees of freedom of the voxel at lattice index `index`: the union (bitwise or)
    /// of the `dof_fixed` masks of every region that holds it.
    pub fn dof_fixed_at(&self, index: usize) -> u8 {
        let cell = self.coords(index);
        self.boundary
            .iter()
            .filter(|region| region.holds_cell(self, cell))
            .fold(0, |mask, region| mask | region.dof_fixed)
    }

    /// Whether the voxel at lattice index `index` has all six degrees of freedom fixed.
    pub fn is_fully_fixed(&self, index: usize) -> bool {
        self.dof_fixed_at(index) & DOF_ALL == DOF_ALL
    }
}
