//! Validation of a [`Morphology`] (and of a phase-offset field for it) before anything simulates it.
//!
//! Every parser calls [`Morphology::validate`] on what it built, so a morphology that reaches the
//! engine has a consistent lattice, a palette entry for every voxel, physically meaningful material
//! values and at least one voxel held by the boundary conditions.

use thiserror::Error;

use crate::dof::Dof;
use crate::morphology::Morphology;

/// Why a morphology (or a phase-offset field for it) cannot be simulated.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MorphologyError {
    /// A lattice dimension is zero (or the cell count overflows).
    #[error("lattice size {nx} × {ny} × {nz} is not usable: every dimension must be at least 1")]
    EmptyLattice { nx: usize, ny: usize, nz: usize },
    /// `cells` does not hold one entry per lattice cell.
    #[error(
        "lattice {nx} × {ny} × {nz} has {expected} cells, but {actual} cell values were given"
    )]
    CellCount {
        nx: usize,
        ny: usize,
        nz: usize,
        expected: usize,
        actual: usize,
    },
    /// The voxel size is zero, negative or not finite.
    #[error("voxel size {0} m must be a positive finite number")]
    VoxelSize(f64),
    /// Every cell is empty.
    #[error("no voxel: every cell of the lattice is empty")]
    NoVoxel,
    /// No voxel is fully fixed by the boundary conditions, so the body would float free.
    #[error(
        "no fixed voxel: no boundary region fixes all six degrees of freedom of any voxel \
         (the paper fixes the x = 0 face)"
    )]
    NoFixedVoxel,
    /// A cell uses a material id that the palette does not define.
    #[error("cell ({x}, {y}, {z}) has material {id}, which the palette does not define (palette ids: {known})")]
    UnknownMaterial {
        x: usize,
        y: usize,
        z: usize,
        id: u8,
        known: String,
    },
    /// The palette defines id 0, which means "empty".
    #[error("palette defines material id 0, but 0 is reserved for empty cells")]
    ReservedMaterialId,
    /// A material value is not finite or out of its physical range.
    #[error("material {id} ({name}): {field} = {value} {problem}")]
    MaterialValue {
        id: u8,
        name: String,
        field: &'static str,
        value: f64,
        problem: &'static str,
    },
    /// A boundary-region value is not finite.
    #[error("boundary region {region}: {field} = {value} must be finite")]
    BoundaryValue {
        region: usize,
        field: &'static str,
        value: f64,
    },
    /// A boundary-region DOF mask has bits beyond the six degrees of freedom.
    #[error("boundary region {region}: DofFixed {mask} has bits beyond the six degrees of freedom (0-63)")]
    DofMask { region: usize, mask: u8 },
    /// A phase-offset field does not have one value per lattice cell.
    #[error("phase offsets: expected one value per lattice cell ({expected} for {nx} × {ny} × {nz}), got {actual}")]
    PhaseCount {
        nx: usize,
        ny: usize,
        nz: usize,
        expected: usize,
        actual: usize,
    },
    /// A phase offset is NaN or infinite.
    #[error(
        "phase offsets: value {value} at cell ({x}, {y}, {z}) (position {position}) is not finite"
    )]
    PhaseValue {
        position: usize,
        x: usize,
        y: usize,
        z: usize,
        value: f64,
    },
}

/// A check of one material field: the accepted range, and how to say it.
struct FieldRule {
    field: &'static str,
    accepts: fn(f64) -> bool,
    problem: &'static str,
}

const MATERIAL_RULES: [FieldRule; 6] = [
    FieldRule {
        field: "Elastic_Mod (Pa)",
        accepts: |v| v.is_finite() && v > 0.0,
        problem: "must be positive and finite",
    },
    FieldRule {
        field: "Density (kg/m³)",
        accepts: |v| v.is_finite() && v > 0.0,
        problem: "must be positive and finite",
    },
    FieldRule {
        field: "Poissons_Ratio",
        accepts: |v| v.is_finite() && (0.0..0.5).contains(&v),
        problem: "must lie in [0, 0.5)",
    },
    FieldRule {
        field: "CTE (1/K)",
        accepts: f64::is_finite,
        problem: "must be finite",
    },
    FieldRule {
        field: "uStatic",
        accepts: |v| v.is_finite() && v >= 0.0,
        problem: "must be finite and not negative",
    },
    FieldRule {
        field: "uDynamic",
        accepts: |v| v.is_finite() && v >= 0.0,
        problem: "must be finite and not negative",
    },
];

impl Morphology {
    /// Checks that the morphology can be simulated: a non-empty lattice with one cell value per
    /// cell, a positive finite voxel size, at least one voxel, a palette entry (with finite,
    /// physical values) for every material used, finite boundary regions, and at least one voxel
    /// that the boundary conditions fix completely.
    pub fn validate(&self) -> Result<(), MorphologyError> {
        let [nx, ny, nz] = self.dims;
        let expected = nx
            .checked_mul(ny)
            .and_then(|n| n.checked_mul(nz))
            .filter(|&n| n > 0)
            .ok_or(MorphologyError::EmptyLattice { nx, ny, nz })?;
        if self.cells.len() != expected {
            return Err(MorphologyError::CellCount {
                nx,
                ny,
                nz,
                expected,
                actual: self.cells.len(),
            });
        }
        if !(self.voxel_size_m.is_finite() && self.voxel_size_m > 0.0) {
            return Err(MorphologyError::VoxelSize(self.voxel_size_m));
        }
        self.validate_palette()?;
        self.validate_boundary()?;
        if self.cells.iter().all(|&id| id == 0) {
            return Err(MorphologyError::NoVoxel);
        }
        for (index, &id) in self.cells.iter().enumerate() {
            if id != 0 && !self.palette.contains_key(&id) {
                let [x, y, z] = self.coords(index);
                let known = self
                    .palette
                    .keys()
                    .map(u8::to_string)
                    .collect::<Vec<_>>()
                    .join(", ");
                return Err(MorphologyError::UnknownMaterial { x, y, z, id, known });
            }
        }
        let any_fixed =
            (0..expected).any(|index| self.cells[index] != 0 && self.is_fully_fixed(index));
        if !any_fixed {
            return Err(MorphologyError::NoFixedVoxel);
        }
        Ok(())
    }

    /// Checks a phase-offset field for this morphology: one finite value per lattice cell, in
    /// lattice order (z, y, x with x fastest). Values at empty cells must be finite too, although
    /// the engine ignores them.
    pub fn validate_phase_offsets(&self, offsets: &[f64]) -> Result<(), MorphologyError> {
        let [nx, ny, nz] = self.dims;
        let expected = self.cell_count();
        if offsets.len() != expected {
            return Err(MorphologyError::PhaseCount {
                nx,
                ny,
                nz,
                expected,
                actual: offsets.len(),
            });
        }
        if let Some(position) = offsets.iter().position(|v| !v.is_finite()) {
            let [x, y, z] = self.coords(position);
            return Err(MorphologyError::PhaseValue {
                position,
                x,
                y,
                z,
                value: offsets[position],
            });
        }
        Ok(())
    }

    /// Whether the voxel at lattice index `index` has all six degrees of freedom fixed by the
    /// union of the regions that touch it (the engine's rule).
    pub(crate) fn is_fully_fixed(&self, index: usize) -> bool {
        let cell = self.coords(index);
        let mask = self
            .boundary
            .iter()
            .filter(|region| region.touches(self.dims, self.voxel_size_m, cell))
            .fold(Dof::NONE, |mask, region| {
                mask | Dof::from_bits_truncate(region.dof_fixed)
            });
        mask.is_all()
    }

    fn validate_palette(&self) -> Result<(), MorphologyError> {
        if self.palette.contains_key(&0) {
            return Err(MorphologyError::ReservedMaterialId);
        }
        for (&id, material) in &self.palette {
            let values = [
                material.youngs_modulus_pa,
                material.density_kg_m3,
                material.poisson_ratio,
                material.cte_per_k,
                material.static_friction,
                material.dynamic_friction,
            ];
            for (rule, value) in MATERIAL_RULES.iter().zip(values) {
                if !(rule.accepts)(value) {
                    return Err(MorphologyError::MaterialValue {
                        id,
                        name: material.name.clone(),
                        field: rule.field,
                        value,
                        problem: rule.problem,
                    });
                }
            }
        }
        Ok(())
    }

    fn validate_boundary(&self) -> Result<(), MorphologyError> {
        for (region, bc) in self.boundary.iter().enumerate() {
            let fields = [
                ("corner", bc.corner),
                ("size", bc.size),
                ("force (N)", bc.force_n),
                ("torque (N·m)", bc.torque_nm),
            ];
            for (field, vector) in fields {
                if let Some(&value) = vector.iter().find(|v| !v.is_finite()) {
                    return Err(MorphologyError::BoundaryValue {
                        region,
                        field,
                        value,
                    });
                }
            }
            if Dof::from_bits(bc.dof_fixed).is_none() {
                return Err(MorphologyError::DofMask {
                    region,
                    mask: bc.dof_fixed,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::builtin;
    use crate::morphology::{BoundaryRegion, Material};

    fn bender() -> Morphology {
        builtin::builtin("bender").unwrap()
    }

    #[test]
    fn lattice_and_cell_count() {
        let m = Morphology {
            dims: [20, 0, 8],
            ..bender()
        };
        assert_eq!(
            m.validate(),
            Err(MorphologyError::EmptyLattice {
                nx: 20,
                ny: 0,
                nz: 8
            })
        );
        let mut m = bender();
        m.cells.pop();
        let err = m.validate().unwrap_err();
        assert_eq!(
            err,
            MorphologyError::CellCount {
                nx: 20,
                ny: 8,
                nz: 8,
                expected: 1280,
                actual: 1279
            }
        );
        assert!(err.to_string().contains("1280 cells"), "{err}");
        let m = Morphology {
            dims: [usize::MAX, 2, 1],
            ..bender()
        };
        assert!(matches!(
            m.validate(),
            Err(MorphologyError::EmptyLattice { .. })
        ));
    }

    #[test]
    fn voxel_size_must_be_positive_and_finite() {
        for size in [0.0, -0.05, f64::NAN, f64::INFINITY] {
            let m = Morphology {
                voxel_size_m: size,
                ..bender()
            };
            assert!(
                matches!(m.validate(), Err(MorphologyError::VoxelSize(_))),
                "{size}"
            );
        }
    }

    #[test]
    fn materials_need_palette_entries_with_physical_values() {
        let mut m = bender();
        let index = m.index(3, 2, 1);
        m.cells[index] = 7;
        let err = m.validate().unwrap_err();
        assert_eq!(
            err,
            MorphologyError::UnknownMaterial {
                x: 3,
                y: 2,
                z: 1,
                id: 7,
                known: "1, 3".into()
            }
        );

        let mut m = bender();
        m.palette.insert(0, Material::paper_passive());
        assert_eq!(m.validate(), Err(MorphologyError::ReservedMaterialId));

        type Corruption = (fn(&mut Material), &'static str);
        let cases: [Corruption; 5] = [
            (|mat| mat.youngs_modulus_pa = -1.0, "Elastic_Mod"),
            (|mat| mat.density_kg_m3 = f64::NAN, "Density"),
            (|mat| mat.poisson_ratio = 0.5, "Poissons_Ratio"),
            (|mat| mat.poisson_ratio = -0.1, "Poissons_Ratio"),
            (|mat| mat.cte_per_k = f64::INFINITY, "CTE"),
        ];
        for (corrupt, field) in cases {
            let mut m = bender();
            corrupt(m.palette.get_mut(&3).unwrap());
            let err = m.validate().unwrap_err().to_string();
            assert!(
                err.contains("material 3 (Active_+)") && err.contains(field),
                "{err}"
            );
        }
    }

    #[test]
    fn boundary_values_and_fixing() {
        let mut m = bender();
        m.boundary[0].force_n[1] = f64::NAN;
        assert!(matches!(
            m.validate(),
            Err(MorphologyError::BoundaryValue { region: 0, .. })
        ));
        let mut m = bender();
        m.boundary[0].dof_fixed = 64;
        assert_eq!(
            m.validate(),
            Err(MorphologyError::DofMask {
                region: 0,
                mask: 64
            })
        );
        let mut m = bender();
        m.boundary.clear();
        assert_eq!(m.validate(), Err(MorphologyError::NoFixedVoxel));
        // The region holds only empty cells.
        let mut m = bender();
        for y in 0..8 {
            for z in 0..8 {
                let i = m.index(0, y, z);
                m.cells[i] = 0;
            }
        }
        assert_eq!(m.validate(), Err(MorphologyError::NoFixedVoxel));
    }

    #[test]
    fn phase_offsets_need_one_finite_value_per_cell() {
        let m = bender();
        assert!(m.validate_phase_offsets(&[0.25; 1280]).is_ok());
        let err = m.validate_phase_offsets(&[0.25; 160]).unwrap_err();
        assert_eq!(
            err,
            MorphologyError::PhaseCount {
                nx: 20,
                ny: 8,
                nz: 8,
                expected: 1280,
                actual: 160
            }
        );
        let mut phases = vec![0.0; 1280];
        phases[1279] = f64::NEG_INFINITY;
        let err = m.validate_phase_offsets(&phases).unwrap_err();
        assert!(
            matches!(
                err,
                MorphologyError::PhaseValue {
                    position: 1279,
                    x: 19,
                    y: 7,
                    z: 7,
                    ..
                }
            ),
            "{err}"
        );
    }

    proptest! {
        /// Any lattice of palette materials with one voxel in the fixed x = 0 face is valid, and
        /// removing every voxel of that face makes it invalid.
        #[test]
        fn fixed_face_decides_validity(nx in 1usize..6, ny in 1usize..4, nz in 1usize..4, seed in proptest::collection::vec(0u8..3, 72)) {
            let ids = [0, builtin::PASSIVE_ID, builtin::ACTIVE_ID];
            let n = nx * ny * nz;
            let mut m = Morphology {
                name: "p".into(),
                dims: [nx, ny, nz],
                voxel_size_m: 0.05,
                cells: seed[..n].iter().map(|&k| ids[usize::from(k)]).collect(),
                palette: Morphology::paper_palette(),
                boundary: vec![BoundaryRegion::fixed_x0_face()],
            };
            m.boundary[0].size[0] = 0.5 / nx as f64;
            m.cells[0] = builtin::PASSIVE_ID;
            prop_assert_eq!(m.validate(), Ok(()));
            for i in 0..n {
                if m.coords(i)[0] == 0 {
                    m.cells[i] = 0;
                }
            }
            let has_voxel = m.cells.iter().any(|&c| c != 0);
            let expected = if has_voxel { MorphologyError::NoFixedVoxel } else { MorphologyError::NoVoxel };
            prop_assert_eq!(m.validate(), Err(expected));
        }
    }
}
