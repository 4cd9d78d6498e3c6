//! The constraints every design of the search satisfies: the properties the paper's three
//! published BHAs share (`../shared/morphologies/`).
//!
//! * The paper's 20 × 8 × 8 lattice, voxel size 0.05 m, palette (1 passive, 3 contractile) and
//!   fixed end: the x = 0 face, all six degrees of freedom (`BoundaryRegion::fixed_x0_face`).
//! * The passive enclosure: every cell of the outer shell (x, y or z on the lattice's border) is
//!   present and passive — in all three published files the 632 shell cells are exactly their
//!   632 passive voxels. Only the 6 × 6 × 18 interior is designed.
//! * One connected body: every voxel is face-connected to the fixed x = 0 face (no floating
//!   voxels; the decoder drops interior voxels that are not).
//! * A voxel count within `[min_voxels, max_voxels]` (the published three have 900, 1253, 1063).

use bha_sim::builtin::{ACTIVE_ID, PASSIVE_ID};
use bha_sim::formats::paper_json::{PAPER_DIMS, PAPER_VOXEL_SIZE_M};
use bha_sim::{BoundaryRegion, Morphology};
use serde::{Deserialize, Serialize};

/// The voxel-count bounds of a design (the rest of the constraints are fixed, see the module).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Constraints {
    /// Fewest voxels a design may have (the shell alone has 632).
    pub min_voxels: usize,
    /// Most voxels a design may have (the full lattice has 1280).
    pub max_voxels: usize,
}

impl Default for Constraints {
    /// 800 … 1260 voxels: around the published three's 900 … 1253, excluding the bare shell and
    /// the solid block.
    fn default() -> Self {
        Constraints {
            min_voxels: 800,
            max_voxels: 1260,
        }
    }
}

/// Whether cell (x, y, z) of the paper lattice is on its outer shell.
pub fn on_shell([x, y, z]: [usize; 3]) -> bool {
    let [nx, ny, nz] = PAPER_DIMS;
    x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1
}

/// Lattice cells of the paper's shell.
pub fn shell_cells() -> usize {
    let [nx, ny, nz] = PAPER_DIMS;
    nx * ny * nz - (nx - 2) * (ny - 2) * (nz - 2)
}

/// A paper-lattice morphology named `name` with these cells (z, y, x order), the paper's
/// palette, voxel size and fixed x = 0 face.
pub fn paper_morphology(name: &str, cells: Vec<u8>) -> Morphology {
    Morphology {
        name: name.to_string(),
        dims: PAPER_DIMS,
        voxel_size_m: PAPER_VOXEL_SIZE_M,
        cells,
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}

/// Clears every voxel of `cells` (paper lattice) that is not face-connected to a voxel of the
/// x = 0 face; returns how many were cleared.
pub fn drop_floating(cells: &mut [u8]) -> usize {
    let [nx, ny, nz] = PAPER_DIMS;
    let index = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
    let mut reached = vec![false; cells.len()];
    let mut stack: Vec<[usize; 3]> = Vec::new();
    for z in 0..nz {
        for y in 0..ny {
            if cells[index(0, y, z)] != 0 {
                reached[index(0, y, z)] = true;
                stack.push([0, y, z]);
            }
        }
    }
    while let Some([x, y, z]) = stack.pop() {
        let neighbours = [
            (x > 0).then(|| [x - 1, y, z]),
            (x + 1 < nx).then(|| [x + 1, y, z]),
            (y > 0).then(|| [x, y - 1, z]),
            (y + 1 < ny).then(|| [x, y + 1, z]),
            (z > 0).then(|| [x, y, z - 1]),
            (z + 1 < nz).then(|| [x, y, z + 1]),
        ];
        for [a, b, c] in neighbours.into_iter().flatten() {
            let i = index(a, b, c);
            if cells[i] != 0 && !reached[i] {
                reached[i] = true;
                stack.push([a, b, c]);
            }
        }
    }
    let mut dropped = 0;
    for (cell, reached) in cells.iter_mut().zip(reached) {
        if *cell != 0 && !reached {
            *cell = 0;
            dropped += 1;
        }
    }
    dropped
}

/// A broken constraint, with what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ConstraintError {
    /// Not the paper's lattice, voxel size, palette or fixed end.
    #[error("{0}")]
    Frame(String),
    /// A shell cell that is not a passive voxel.
    #[error("shell cell ({x}, {y}, {z}) holds material {id}, the shell is passive (1)")]
    Shell {
        /// Cell coordinates.
        x: usize,
        /// Cell coordinates.
        y: usize,
        /// Cell coordinates.
        z: usize,
        /// The material id found.
        id: u8,
    },
    /// An interior cell with a material other than empty, passive or contractile.
    #[error("cell ({x}, {y}, {z}) holds material {id}; allowed are 0, 1 and 3")]
    Material {
        /// Cell coordinates.
        x: usize,
        /// Cell coordinates.
        y: usize,
        /// Cell coordinates.
        z: usize,
        /// The material id found.
        id: u8,
    },
    /// Voxels not connected to the fixed end.
    #[error("{0} voxels are not face-connected to the fixed x = 0 face")]
    Floating(usize),
    /// Too few or too many voxels.
    #[error("{voxels} voxels, outside the allowed {min} ..= {max}")]
    Count {
        /// Voxels of the design.
        voxels: usize,
        /// The lower bound.
        min: usize,
        /// The upper bound.
        max: usize,
    },
}

impl Constraints {
    /// Checks every constraint of the module on `m`.
    pub fn check(&self, m: &Morphology) -> Result<(), ConstraintError> {
        let frame = paper_morphology(&m.name, m.cells.clone());
        if m.dims != frame.dims
            || m.voxel_size_m.to_bits() != frame.voxel_size_m.to_bits()
            || m.palette != frame.palette
            || m.boundary != frame.boundary
        {
            return Err(ConstraintError::Frame(format!(
                "{}: not the paper's 20 x 8 x 8 lattice, 0.05 m voxels, palette and fixed x = 0 \
                 face",
                m.name
            )));
        }
        for (i, &id) in m.cells.iter().enumerate() {
            let [x, y, z] = m.coords(i);
            if on_shell([x, y, z]) && id != PASSIVE_ID {
                return Err(ConstraintError::Shell { x, y, z, id });
            }
            if ![0, PASSIVE_ID, ACTIVE_ID].contains(&id) {
                return Err(ConstraintError::Material { x, y, z, id });
            }
        }
        let mut cells = m.cells.clone();
        let floating = drop_floating(&mut cells);
        if floating > 0 {
            return Err(ConstraintError::Floating(floating));
        }
        self.check_count(m.voxel_count())
    }

    /// Checks the voxel count alone.
    pub fn check_count(&self, voxels: usize) -> Result<(), ConstraintError> {
        if voxels < self.min_voxels || voxels > self.max_voxels {
            return Err(ConstraintError::Count {
                voxels,
                min: self.min_voxels,
                max: self.max_voxels,
            });
        }
        Ok(())
    }

    /// Checks the bounds themselves: `shell ≤ min ≤ max ≤ lattice cells`.
    pub fn validate(&self) -> Result<(), String> {
        let cells = PAPER_DIMS.iter().product::<usize>();
        let shell = shell_cells();
        if self.min_voxels < shell || self.min_voxels > self.max_voxels || self.max_voxels > cells {
            return Err(format!(
                "the voxel bounds {} ..= {} must satisfy {shell} (the shell) <= min <= max <= \
                 {cells}",
                self.min_voxels, self.max_voxels
            ));
        }
        Ok(())
    }
}
