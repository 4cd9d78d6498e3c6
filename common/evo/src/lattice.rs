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
    pub fn inputs(&self) -> LatticeInputs<'_> {
        LatticeInputs {
            materials: self.materials.iter(),
            dims: self.dims,
            cell: [0; 3],
        }
    }
}

/// The iterator of [`Lattice::inputs`]: counts x, y, z along (no division per cell).
#[derive(Clone, Debug)]
pub struct LatticeInputs<'a> {
    materials: std::slice::Iter<'a, u8>,
    dims: [usize; 3],
    /// Coordinates of the next cell.
    cell: [usize; 3],
}

impl Iterator for LatticeInputs<'_> {
    type Item = [f64; 4];

    #[inline]
    fn next(&mut self) -> Option<[f64; 4]> {
        let &m = self.materials.next()?;
        let [x, y, z] = self.cell;
        self.cell[0] += 1;
        if self.cell[0] == self.dims[0] {
            self.cell[0] = 0;
            self.cell[1] += 1;
            if self.cell[1] == self.dims[1] {
                self.cell[1] = 0;
                self.cell[2] += 1;
            }
        }
        Some([x as f64, y as f64, z as f64, f64::from(m)])
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.materials.size_hint()
    }
}

impl ExactSizeIterator for LatticeInputs<'_> {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_are_raw_coordinates_and_material_in_lattice_order() {
        let lattice = Lattice {
            dims: [3, 2, 2],
            materials: (0..12).map(|i| [0, 1, 3][i % 3]).collect(),
        };
        let inputs = lattice.inputs();
        assert_eq!(inputs.len(), 12);
        for (i, q) in inputs.enumerate() {
            let (x, y, z) = (i % 3, (i / 3) % 2, i / 6);
            let m = f64::from(lattice.materials[i]);
            assert_eq!(q, [x as f64, y as f64, z as f64, m], "cell {i}");
        }
    }
}
