//! The inputs a controller is decoded on: the cells of a morphology's lattice.

use serde::{Deserialize, Serialize};

/// The lattice a controller paints phase offsets on: its size and the material id of every
/// cell (0 empty, 1 passive, 3 contractile in the paper), index `x + nx·(y + ny·z)`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Lattice {
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Material id per cell.
    pub materials: Vec<u8>,
}

impl Lattice {
    /// The controller inputs of every cell, in lattice order: raw cell coordinates and the
    /// material id as the paper feeds them, `(x, y, z, material)`.
    pub fn inputs(&self) -> impl ExactSizeIterator<Item = [f64; 4]> + '_ {
        let [nx, ny, _] = self.dims;
        self.materials.iter().enumerate().map(move |(i, &m)| {
            let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
            [x as f64, y as f64, z as f64, f64::from(m)]
        })
    }
}
