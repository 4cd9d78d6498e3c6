//! The permanent bonds of a prepared world: which voxels they link, along which axis, their
//! constants (shared per pair of materials), the lane pairs the bond pass computes together,
//! and each voxel's bond slots.

use std::collections::BTreeMap;
use std::ops::Range;

use crate::engine::lanes::Lane;
use crate::engine::math::V3;
use crate::engine::topology::voxels::Voxels;

/// Marks an empty bond slot.
pub const NO_BOND: u32 = u32::MAX;

/// Bond slot order of a voxel: +x, −x, +y, −y, +z, −z (`BD_PX` … `BD_NZ`). An odd slot means the
/// voxel is voxel 2 of that bond.
pub const SLOTS: usize = 6;

/// The lattice axis of a permanent bond.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// The three axes in slot (and bond storage) order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];
    /// Relabel a vector so that the bond axis becomes +x (`ToXDirBond`).
    #[inline(always)]
    pub fn to_x<L: Lane>(self, v: V3<L>) -> V3<L> {
        match self {
            Axis::X => v,
            Axis::Y => [v[1], v[0].neg(), v[2]],
            Axis::Z => [v[2], v[1], v[0].neg()],
        }
    }

    /// Undo [`Axis::to_x`] (`ToOrigDirBond`).
    #[inline(always)]
    pub fn to_orig<L: Lane>(self, v: V3<L>) -> V3<L> {
        match self {
            Axis::X => v,
            Axis::Y => [v[1].neg(), v[0], v[2]],
            Axis::Z => [v[2].neg(), v[1], v[0]],
        }
    }

    /// The lattice neighbour of cell `c` one step along this axis.
    fn next(self, [x, y, z]: [i32; 3]) -> [i32; 3] {
        match self {
            Axis::X => [x + 1, y, z],
            Axis::Y => [x, y + 1, z],
            Axis::Z => [x, y, z + 1],
        }
    }

    /// The slots of a bond along this axis: voxel 1's (+axis) and voxel 2's (−axis).
    fn slots(self) -> (usize, usize) {
        match self {
            Axis::X => (0, 1),
            Axis::Y => (2, 3),
            Axis::Z => (4, 5),
        }
    }
}

/// One permanent bond: its two voxels and the index of its constants in [`Bonds::kinds`].
///
/// Bond constants depend only on the two voxels' materials (every voxel has the same nominal
/// size), so a morphology has a handful of distinct constant sets however many bonds it has.
/// Sharing them keeps the per-bond record at 12 bytes, and the bond loop's constants in L1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bond {
    /// Voxel on the negative side.
    pub v1: u32,
    /// Voxel on the positive side (its axis is given by the storage order, see
    /// [`Bonds::axis_range`]).
    pub v2: u32,
    /// Index into [`Bonds::kinds`].
    pub kind: u32,
}

/// Two bonds along the same axis that the bond pass computes together, one per lane. An axis
/// with an odd bond count ends with its last bond in both lanes, lane 1 writing to the scratch
/// output [`Bonds::scratch_output`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BondPair {
    pub v1: [u32; 2],
    pub v2: [u32; 2],
    /// Output index per lane (the bond index, or the scratch output).
    pub out: [u32; 2],
    /// Index of the lanes' coefficient pack: `kind[0] · kinds + kind[1]`.
    pub kinds: u32,
}

/// Constants of a permanent bond (`CVX_Bond::LinkVoxels` / `UpdateConstants`), shared by every
/// bond between the same ordered pair of materials.
#[derive(Clone, Debug)]
pub struct BondConst {
    /// F₂ = −F₁ exactly: a homogeneous bond (same material and modulus), or one whose two
    /// voxels have equal moduli and masses, where the reference's separate F₂ terms round to
    /// the same bits as −F₁ (so computing them is skipped).
    pub symmetric: bool,
    /// Moduli of the two voxels as `float` (the material model's argument), in Pa.
    pub e1_f32: f64,
    pub e2_f32: f64,
    /// Nominal bond length L_b, in m.
    pub length: f64,
    /// Sum of the two voxels' cross-section areas (`CSArea1 + CSArea2`), in m².
    pub cs_area_sum: f64,
    /// Axial stiffness a1 = E·A/L, in N/m.
    pub a1: f64,
    /// Torsion a2 = G·J/L, in N·m/rad.
    pub a2: f64,
    /// Lateral stiffness b1 = 12·E·I/L³, in N/m (the same about y and z for cubic voxels).
    pub b1: f64,
    /// Bending coupling b2 = 6·E·I/L², in N.
    pub b2: f64,
    /// Bending stiffness b3 = 2·E·I/L, in N·m/rad.
    pub b3: f64,
    /// Damping factors 2√(k·M) for the stiffness/mass pairs of `AddDampForces` (voxel 1, 2).
    pub d_a1_m: [f64; 2],
    pub d_a2_i: [f64; 2],
    pub d_b1_m: [f64; 2],
    pub d_b2_fm: [f64; 2],
    pub d_b3_i: [f64; 2],
}

/// Material-mixing constants shared by permanent and collision bonds.
#[derive(Clone, Copy, Debug)]
pub struct Mix {
    /// Harmonic-mean modulus, in Pa.
    pub e: f64,
    /// Mixed Poisson ratio.
    pub nu: f64,
    /// Nominal length (mean of the two sizes), in m.
    pub length: f64,
}

impl Mix {
    pub fn new(e1: f64, e2: f64, nu1: f64, nu2: f64, size1: f64, size2: f64) -> Mix {
        let e = (e1 * e2 / (e1 + e2)) * 2.0;
        let nu = if nu1 == 0.0 && nu2 == 0.0 {
            0.0
        } else {
            (nu1 * nu2 / (nu1 + nu2)) * 2.0
        };
        Mix {
            e,
            nu,
            length: (size1 + size2) * 0.5,
        }
    }

    /// Material mixing of voxels `v` and `w`.
    pub fn of(voxels: &Voxels, v: usize, w: usize) -> Mix {
        let (e, nu, size) = (voxels.e_mod(), voxels.poisson(), voxels.nominal_size());
        Mix::new(e[v], e[w], nu[v], nu[w], size[v], size[w])
    }

    /// Axial stiffness a1 = E·A/L, in N/m.
    pub fn a1(&self) -> f64 {
        let l = self.length;
        self.e * (l * l) / l
    }
}

/// The permanent bonds, stored axis by axis, with their shared constants, their lane pairs and
/// each voxel's slots. Built once by [`Bonds::link`]; the fields are private so that the
/// slot arrays keep the voxel count and the pairs the bonds.
#[derive(Clone, Debug, Default)]
pub struct Bonds {
    /// Bonds, axis by axis: those along axis `a` are `list[axis_start[a]..axis_start[a + 1]]`.
    list: Vec<Bond>,
    axis_start: [usize; 4],
    /// The bonds in lane pairs, axis by axis like `list`.
    pairs: Vec<BondPair>,
    pair_axis_start: [usize; 4],
    /// The distinct bond constant sets, indexed by [`Bond::kind`].
    kinds: Vec<BondConst>,
    /// Bond index per voxel and slot (+x, −x, +y, −y, +z, −z), [`NO_BOND`] if none.
    slots: Vec<[u32; SLOTS]>,
    /// `slots` with every empty slot pointing at index `list.len()`, where the bond loop keeps
    /// an output that is always zero: the force sum then needs no branch.
    gather_slots: Vec<[u32; SLOTS]>,
}

impl Bonds {
    /// Link the voxels: a bond to the +x, +y and +z neighbour of each voxel, none between two
    /// fully fixed voxels. `cell_voxel(c)` is the voxel at lattice coordinates `c`, if any.
    ///
    /// Bonds are stored axis by axis (all x bonds, then y, then z) so that the bond loop can
    /// run once per axis with the axis relabelling fixed at compile time; bond order has no
    /// other effect (each bond writes only its own output). Kinds are numbered in order of
    /// first appearance, keyed by the ordered material pair.
    pub fn link(voxels: &Voxels, cell_voxel: impl Fn([i32; 3]) -> Option<usize>) -> Bonds {
        let n = voxels.len();
        let mut bonds = Bonds {
            list: Vec::with_capacity(3 * n),
            pairs: Vec::with_capacity(3 * n / 2 + 3),
            slots: vec![[NO_BOND; SLOTS]; n],
            ..Bonds::default()
        };
        let mut kinds: BTreeMap<(u8, u8), u32> = BTreeMap::new();
        let (fixed, material) = (voxels.dof_fixed(), voxels.material());
        for (a, axis) in Axis::ALL.into_iter().enumerate() {
            bonds.axis_start[a] = bonds.list.len();
            for v in 0..n {
                let Some(w) = cell_voxel(axis.next(voxels.coords()[v])) else {
                    continue;
                };
                if fixed[v].is_all() && fixed[w].is_all() {
                    continue;
                }
                let materials = (material[v], material[w]);
                let kind = *kinds.entry(materials).or_insert_with(|| {
                    bonds.kinds.push(bond_constants(voxels, v, w));
                    bonds.kinds.len() as u32 - 1
                });
                let b = bonds.list.len() as u32;
                bonds.list.push(Bond {
                    v1: v as u32,
                    v2: w as u32,
                    kind,
                });
                let (s1, s2) = axis.slots();
                bonds.slots[v][s1] = b;
                bonds.slots[w][s2] = b;
            }
        }
        bonds.axis_start[3] = bonds.list.len();
        bonds.pair();
        let zero_output = bonds.zero_output();
        bonds.gather_slots = bonds
            .slots
            .iter()
            .map(|slots| slots.map(|b| if b == NO_BOND { zero_output } else { b }))
            .collect();
        bonds
    }

    /// Group each axis's bonds in lane pairs, in storage order.
    fn pair(&mut self) {
        let kinds = self.kinds.len() as u32;
        let scratch = self.scratch_output();
        self.pairs.clear();
        for a in 0..3 {
            self.pair_axis_start[a] = self.pairs.len();
            let (start, end) = (self.axis_start[a], self.axis_start[a + 1]);
            for first in (start..end).step_by(2) {
                let (second, out) = if first + 1 < end {
                    (first + 1, first as u32 + 1)
                } else {
                    (first, scratch)
                };
                let (b0, b1) = (self.list[first], self.list[second]);
                self.pairs.push(BondPair {
                    v1: [b0.v1, b1.v1],
                    v2: [b0.v2, b1.v2],
                    out: [first as u32, out],
                    kinds: b0.kind * kinds + b1.kind,
                });
            }
        }
        self.pair_axis_start[3] = self.pairs.len();
    }

    /// Number of bonds.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// True if there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The bonds, axis by axis.
    #[inline(always)]
    pub fn list(&self) -> &[Bond] {
        &self.list
    }

    /// The indices of the bonds along axis `Axis::ALL[a]`.
    #[inline(always)]
    pub fn axis_range(&self, a: usize) -> Range<usize> {
        self.axis_start[a]..self.axis_start[a + 1]
    }

    /// The bonds in lane pairs, axis by axis.
    #[inline(always)]
    pub fn pairs(&self) -> &[BondPair] {
        &self.pairs
    }

    /// Where each axis's pairs start in [`Bonds::pairs`], and their end.
    #[inline(always)]
    pub fn pair_axis_start(&self) -> [usize; 4] {
        self.pair_axis_start
    }

    /// The distinct constant sets, by [`Bond::kind`].
    #[inline(always)]
    pub fn kinds(&self) -> &[BondConst] {
        &self.kinds
    }

    /// Bond index per voxel and slot, [`NO_BOND`] if none.
    #[inline(always)]
    pub fn slots(&self) -> &[[u32; SLOTS]] {
        &self.slots
    }

    /// [`Bonds::slots`] with empty slots at [`Bonds::zero_output`].
    #[inline(always)]
    pub fn gather_slots(&self) -> &[[u32; SLOTS]] {
        &self.gather_slots
    }

    /// Index of the always-zero output that empty slots gather: after the bonds' outputs.
    #[inline(always)]
    pub fn zero_output(&self) -> u32 {
        self.list.len() as u32
    }

    /// Index of the output that padding lanes write to: after the bonds' outputs and the
    /// always-zero one that empty slots gather.
    #[inline(always)]
    pub fn scratch_output(&self) -> u32 {
        self.list.len() as u32 + 1
    }

    /// The voxel across each slot of each voxel (`u32::MAX` if none).
    pub fn neighbours(&self) -> Vec<[u32; SLOTS]> {
        self.slots
            .iter()
            .map(|slots| {
                std::array::from_fn(|slot| match slots[slot] {
                    NO_BOND => u32::MAX,
                    b if slot % 2 == 1 => self.list[b as usize].v1,
                    b => self.list[b as usize].v2,
                })
            })
            .collect()
    }
}

/// The constants of a bond from voxel `v` to voxel `w` (they depend only on the two materials).
fn bond_constants(voxels: &Voxels, v: usize, w: usize) -> BondConst {
    let mix = Mix::of(voxels, v, w);
    let e = mix.e;
    let nu = mix.nu;
    let l = mix.length;
    let (ly, lz, lx) = (l, l, l);
    let g = e / (2.0 * (1.0 + nu));
    let a = ly * lz;
    let iy = lz * ly * ly * ly / 12.0;
    let iz = ly * lz * lz * lz / 12.0;
    let j = ly * lz * (ly * ly + lz * lz) / 12.0;
    let a1 = e * a / lx;
    let a2 = g * j / lx;
    let b1y = 12.0 * e * iy / (lx * lx * lx);
    let b1z = 12.0 * e * iz / (lx * lx * lx);
    let b2y = 6.0 * e * iy / (lx * lx);
    let b2z = 6.0 * e * iz / (lx * lx);
    let b3y = 2.0 * e * iy / lx;
    let b3z = 2.0 * e * iz / lx;
    // Cubic voxels: the y and z constants are computed the same way from equal sizes, so they
    // are bit-identical and one copy serves both axes.
    debug_assert!(b1y == b1z && b2y == b2z && b3y == b3z);
    let (m1, m2) = (voxels.mass()[v], voxels.mass()[w]);
    let (fm1, fm2) = (voxels.first_moment(v), voxels.first_moment(w));
    let (i1, i2) = (voxels.inertia(v), voxels.inertia(w));
    let d = |k: f64, mm: f64| 2.0 * (k * mm).sqrt();
    let (e_v, e_w) = (voxels.e_mod()[v], voxels.e_mod()[w]);
    let homogeneous = voxels.material()[v] == voxels.material()[w] && e_v == e_w;
    let same_stress = (e_v as f32) == (e_w as f32);
    let same_damping =
        d(a1, m1) == d(a1, m2) && d(b1y, m1) == d(b1y, m2) && d(b2y, fm1) == d(b2y, fm2);
    BondConst {
        symmetric: homogeneous || (same_stress && same_damping),
        e1_f32: e_v as f32 as f64,
        e2_f32: e_w as f32 as f64,
        length: l,
        // CSArea1 = CSArea2 = L_b² (`CVXS_Bond::UpdateConstants`).
        cs_area_sum: l * l + l * l,
        a1,
        a2,
        b1: b1y,
        b2: b2y,
        b3: b3y,
        d_a1_m: [d(a1, m1), d(a1, m2)],
        d_a2_i: [d(a2, i1), d(a2, i2)],
        d_b1_m: [d(b1y, m1), d(b1y, m2)],
        d_b2_fm: [d(b2y, fm1), d(b2y, fm2)],
        d_b3_i: [d(b3y, i1), d(b3y, i2)],
    }
}
