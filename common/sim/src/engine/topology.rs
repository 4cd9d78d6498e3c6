//! The prepared world: voxels in simulation order, permanent bonds with their constants computed
//! once, boundary conditions, surface voxels and the nearby lists used by the collision rule.
//!
//! Everything here is immutable during a run, so one [`Topology`] serves any number of
//! phase-offset fields (and threads).

use crate::engine::collision::{ContactRule, ContactWorld, Contacts};
use crate::engine::lanes::Lane;
use crate::engine::math::V3;
use crate::error::SimError;
use crate::morphology::Morphology;
use crate::settings::{ContactModel, SimSettings};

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
}

/// One permanent bond: its two voxels and the index of its constants in
/// [`Topology::bond_kinds`].
///
/// Bond constants depend only on the two voxels' materials (every voxel has the same nominal
/// size), so a morphology has a handful of distinct constant sets however many bonds it has.
/// Sharing them keeps the per-bond record at 12 bytes, and the bond loop's constants in L1.
#[derive(Clone, Copy, Debug)]
pub struct Bond {
    /// Voxel on the negative side.
    pub v1: u32,
    /// Voxel on the positive side (its axis is given by the storage order, see
    /// [`Topology::bond_axis_start`]).
    pub v2: u32,
    /// Index into [`Topology::bond_kinds`].
    pub kind: u32,
}

/// Two bonds along the same axis that the bond pass computes together, one per lane. An axis
/// with an odd bond count ends with its last bond in both lanes, lane 1 writing to the scratch
/// output [`Topology::scratch_output`].
#[derive(Clone, Copy, Debug)]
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

    /// Axial stiffness a1 = E·A/L, in N/m.
    pub fn a1(&self) -> f64 {
        let l = self.length;
        self.e * (l * l) / l
    }
}

/// The prepared, immutable world.
#[derive(Clone, Debug)]
pub struct Topology {
    pub voxel_size: f64,
    /// Lattice index of each voxel (simulation order = increasing lattice index).
    pub lattice_index: Vec<usize>,
    pub coords: Vec<[i32; 3]>,
    pub nominal_pos: Vec<V3>,
    pub nominal_size: Vec<f64>,
    pub mass: Vec<f64>,
    pub mass_inv: Vec<f64>,
    pub inertia_inv: Vec<f64>,
    pub e_mod: Vec<f64>,
    pub poisson: Vec<f64>,
    pub cte: Vec<f64>,
    /// Slow-damping factor 2√(m·E·L), in N·s/m.
    pub slow_lin: Vec<f64>,
    /// Angular momentum decay factor per step, 1 − 10·ζ_s·2√(I·E·L³)/I·dt.
    pub ang_mom_fact: Vec<f64>,
    /// Fixed degrees of freedom (bits 0-2 translation, 3-5 rotation).
    pub dof_fixed: Vec<u8>,
    pub ext_force: Vec<V3>,
    pub ext_torque: Vec<V3>,
    /// Bond index per slot (+x, −x, +y, −y, +z, −z), [`NO_BOND`] if none.
    pub slots: Vec<[u32; SLOTS]>,
    /// [`Topology::slots`] with every empty slot pointing at index `bonds.len()`, where the
    /// bond loop keeps an output that is always zero: the force sum then needs no branch.
    pub gather_slots: Vec<[u32; SLOTS]>,
    /// Bonds, axis by axis: those along axis `a` are `bonds[bond_axis_start[a]..bond_axis_start[a + 1]]`.
    pub bonds: Vec<Bond>,
    pub bond_axis_start: [usize; 4],
    /// The bonds in lane pairs, axis by axis like [`Topology::bonds`]: those along axis `a` are
    /// `bond_pairs[pair_axis_start[a]..pair_axis_start[a + 1]]`.
    pub bond_pairs: Vec<BondPair>,
    pub pair_axis_start: [usize; 4],
    /// The distinct bond constant sets, indexed by [`Bond::kind`].
    pub bond_kinds: Vec<BondConst>,
    /// Voxels with at least one empty bond slot, in index order.
    pub surface: Vec<u32>,
    /// Voxels within ⌊1.5·H⌋ bond hops of each surface voxel (itself included), by surface
    /// index; CSR layout. Empty unless the reference contact rule is on.
    pub nearby_start: Vec<u32>,
    pub nearby: Vec<u32>,
    /// Voxels of the free-end face (x = max), in index order.
    pub free_end_face: Vec<u32>,
    pub fixed_count: usize,
    /// Time step, in s.
    pub dt: f64,
    /// The contact list of the voxels at rest (nominal positions and sizes), where self-collision
    /// is on: the list every run starts with ([`Contacts::rebuild_at`]).
    pub rest_contacts: Option<Contacts>,
}

impl Topology {
    /// Build the world of a morphology under the given settings (both must be valid:
    /// [`Morphology::validate`], [`SimSettings::validate`]).
    pub fn new(m: &Morphology, settings: &SimSettings) -> Result<Topology, SimError> {
        // The morphology is valid (`Morphology::validate`); the engine's own limit is that
        // lattice coordinates fit its i32 arithmetic.
        if m.dims.iter().any(|&d| d > i32::MAX as usize / 4) {
            return Err(SimError::InvalidMorphology {
                name: m.name.clone(),
                problem: format!("lattice dims {:?} are too large", m.dims),
            });
        }
        let l = m.voxel_size_m;
        let [nx, ny, nz] = m.dims;
        let mut sim_index = vec![u32::MAX; m.cells.len()];
        // Every per-voxel array has its final length: reserve it once.
        let n = m.cells.iter().filter(|&&c| c != 0).count();
        let mut t = Topology {
            voxel_size: l,
            lattice_index: Vec::with_capacity(n),
            coords: Vec::with_capacity(n),
            nominal_pos: Vec::with_capacity(n),
            nominal_size: Vec::with_capacity(n),
            mass: Vec::with_capacity(n),
            mass_inv: Vec::with_capacity(n),
            inertia_inv: Vec::with_capacity(n),
            e_mod: Vec::with_capacity(n),
            poisson: Vec::with_capacity(n),
            cte: Vec::with_capacity(n),
            slow_lin: Vec::with_capacity(n),
            ang_mom_fact: Vec::with_capacity(n),
            dof_fixed: Vec::with_capacity(n),
            ext_force: Vec::with_capacity(n),
            ext_torque: Vec::with_capacity(n),
            slots: Vec::with_capacity(n),
            gather_slots: Vec::new(),
            bonds: Vec::with_capacity(3 * n),
            bond_axis_start: [0; 4],
            bond_pairs: Vec::with_capacity(3 * n / 2 + 3),
            pair_axis_start: [0; 4],
            bond_kinds: Vec::new(),
            surface: Vec::new(),
            nearby_start: Vec::new(),
            nearby: Vec::new(),
            free_end_face: Vec::new(),
            fixed_count: 0,
            dt: 0.0,
            rest_contacts: None,
        };
        let mut inertia = Vec::with_capacity(n);
        let mut first_moment = Vec::with_capacity(n);
        for (index, &material) in m.cells.iter().enumerate() {
            if material == 0 {
                continue;
            }
            let mat = &m.palette[&material];
            let c = m.coords(index);
            sim_index[index] = t.lattice_index.len() as u32;
            t.lattice_index.push(index);
            t.coords.push([c[0] as i32, c[1] as i32, c[2] as i32]);
            t.nominal_pos.push([
                l * (c[0] as f64 + 0.5),
                l * (c[1] as f64 + 0.5),
                l * (c[2] as f64 + 0.5),
            ]);
            t.nominal_size.push(l);
            let volume = l * l * l;
            let mass = volume * mat.density_kg_m3;
            let i = mass * (l * l) / 6.0;
            t.mass.push(mass);
            t.mass_inv.push(1.0 / mass);
            t.inertia_inv.push(1.0 / i);
            inertia.push(i);
            first_moment.push(mass * l / 2.0);
            let e = mat.youngs_modulus_pa;
            t.e_mod.push(e);
            t.poisson.push(mat.poisson_ratio);
            t.cte.push(mat.cte_per_k);
            t.slow_lin.push(2.0 * (mass * e * l).sqrt());
            t.ang_mom_fact.push(2.0 * (i * e * l * l * l).sqrt());
            t.dof_fixed.push(0);
            t.ext_force.push([0.0; 3]);
            t.ext_torque.push([0.0; 3]);
            t.slots.push([NO_BOND; SLOTS]);
        }
        debug_assert_eq!(n, t.lattice_index.len());

        // Boundary conditions: each region fixes DOFs and shares its force among its voxels.
        for region in &m.boundary {
            let touched: Vec<usize> = (0..n)
                .filter(|&v| {
                    let c = t.coords[v];
                    region.touches(m.dims, l, [c[0] as usize, c[1] as usize, c[2] as usize])
                })
                .collect();
            let share = touched.len() as f64;
            for &v in &touched {
                t.dof_fixed[v] |= region.dof_fixed & 63;
                for a in 0..3 {
                    t.ext_force[v][a] += region.force_n[a] / share;
                    t.ext_torque[v][a] += region.torque_nm[a] / share;
                }
            }
        }
        t.fixed_count = t.dof_fixed.iter().filter(|&&d| d == 63).count();

        // Permanent bonds: +x, +y, +z neighbour of each voxel, none between two fixed voxels.
        // They are stored axis by axis (all x bonds, then y, then z) so that the bond loop can
        // run once per axis with the axis relabelling fixed at compile time; bond order has no
        // other effect (each bond writes only its own output).
        // Kinds are numbered in order of first appearance, keyed by the ordered material pair.
        let mut kinds: std::collections::BTreeMap<(u8, u8), u32> = Default::default();
        for (a, axis) in Axis::ALL.into_iter().enumerate() {
            t.bond_axis_start[a] = t.bonds.len();
            for v in 0..n {
                let [x, y, z] = t.coords[v];
                let (inside, c) = match axis {
                    Axis::X => (x + 1 < nx as i32, [x + 1, y, z]),
                    Axis::Y => (y + 1 < ny as i32, [x, y + 1, z]),
                    Axis::Z => (z + 1 < nz as i32, [x, y, z + 1]),
                };
                if !inside {
                    continue;
                }
                let other = sim_index[m.index(c[0] as usize, c[1] as usize, c[2] as usize)];
                if other == u32::MAX {
                    continue;
                }
                let w = other as usize;
                if t.dof_fixed[v] == 63 && t.dof_fixed[w] == 63 {
                    continue;
                }
                let b = t.bonds.len() as u32;
                let materials = (m.cells[t.lattice_index[v]], m.cells[t.lattice_index[w]]);
                let kind = match kinds.get(&materials) {
                    Some(&kind) => kind,
                    None => {
                        let kind = t.bond_kinds.len() as u32;
                        let constants = bond_constants(&t, &inertia, &first_moment, v, w, m);
                        t.bond_kinds.push(constants);
                        kinds.insert(materials, kind);
                        kind
                    }
                };
                t.bonds.push(Bond {
                    v1: v as u32,
                    v2: w as u32,
                    kind,
                });
                let (s1, s2) = match axis {
                    Axis::X => (0, 1),
                    Axis::Y => (2, 3),
                    Axis::Z => (4, 5),
                };
                t.slots[v][s1] = b;
                t.slots[w][s2] = b;
            }
        }
        t.bond_axis_start[3] = t.bonds.len();
        t.pair_bonds();
        let zero_output = t.bonds.len() as u32;
        t.gather_slots = t
            .slots
            .iter()
            .map(|slots| slots.map(|b| if b == NO_BOND { zero_output } else { b }))
            .collect();

        // Surface voxels, and their nearby lists when the reference contact rule needs them.
        t.surface = (0..n as u32)
            .filter(|&v| t.slots[v as usize].contains(&NO_BOND))
            .collect();
        t.nearby_start.push(0);
        if settings.self_collision && settings.contact_model == ContactModel::Reference {
            t.nearby_lists((settings.collision_horizon * 1.5) as usize);
        }

        let max_x = t.coords.iter().map(|c| c[0]).max().unwrap_or(0);
        t.free_end_face = (0..n as u32)
            .filter(|&v| t.coords[v as usize][0] == max_x)
            .collect();

        // Time step (`CalcMaxDt`): the fastest axial frequency over bonds and both end voxels.
        let mut max_freq2: f64 = 0.0;
        if t.bonds.is_empty() {
            for v in 0..n {
                max_freq2 = max_freq2.max(t.e_mod[v] / t.mass[v]);
            }
        } else {
            for b in &t.bonds {
                let a1 = t.bond_kinds[b.kind as usize].a1;
                for v in [b.v1, b.v2] {
                    let f2 = a1 / t.mass[v as usize];
                    if f2 > max_freq2 {
                        max_freq2 = f2;
                    }
                }
            }
        }
        let pi = if settings.reference_rounding {
            crate::engine::math::REFERENCE_PI
        } else {
            std::f64::consts::PI
        };
        let max_dt = 1.0 / (max_freq2.sqrt() * 2.0 * pi);
        t.dt = settings.dt_frac * max_dt;

        // Angular-momentum decay factor (needs dt).
        for v in 0..n {
            let c = t.ang_mom_fact[v];
            t.ang_mom_fact[v] = 1.0 - 10.0 * settings.slow_damping_z * t.inertia_inv[v] * c * t.dt;
        }
        if settings.self_collision {
            let mut rest = Contacts::default();
            rest.rebuild(
                &t,
                ContactRule::of(settings),
                &t.nominal_pos,
                &t.nominal_size,
            );
            t.rest_contacts = Some(rest);
        }
        Ok(t)
    }

    /// Index of the output that padding lanes write to: after the bonds' outputs and the
    /// always-zero one that empty slots gather.
    pub fn scratch_output(&self) -> u32 {
        self.bonds.len() as u32 + 1
    }

    /// Group each axis's bonds in lane pairs, in storage order.
    fn pair_bonds(&mut self) {
        let kinds = self.bond_kinds.len() as u32;
        let scratch = self.scratch_output();
        self.bond_pairs.clear();
        for a in 0..3 {
            self.pair_axis_start[a] = self.bond_pairs.len();
            let (start, end) = (self.bond_axis_start[a], self.bond_axis_start[a + 1]);
            for first in (start..end).step_by(2) {
                let (second, out) = if first + 1 < end {
                    (first + 1, first as u32 + 1)
                } else {
                    (first, scratch)
                };
                let (b0, b1) = (self.bonds[first], self.bonds[second]);
                self.bond_pairs.push(BondPair {
                    v1: [b0.v1, b1.v1],
                    v2: [b0.v2, b1.v2],
                    out: [first as u32, out],
                    kinds: b0.kind * kinds + b1.kind,
                });
            }
        }
        self.pair_axis_start[3] = self.bond_pairs.len();
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.lattice_index.len()
    }

    /// Fill the nearby list of every surface voxel: the voxels within `hops` permanent bonds
    /// (breadth-first), itself included, in the order they are reached.
    fn nearby_lists(&mut self, hops: usize) {
        // The voxel across each slot (`u32::MAX` if none): one load per neighbour in the search.
        let neighbours: Vec<[u32; SLOTS]> = self
            .slots
            .iter()
            .map(|slots| {
                std::array::from_fn(|slot| match slots[slot] {
                    NO_BOND => u32::MAX,
                    b if slot % 2 == 1 => self.bonds[b as usize].v1,
                    b => self.bonds[b as usize].v2,
                })
            })
            .collect();
        let mut seen = vec![u32::MAX; self.len()];
        // Each list is built in place at the end of `nearby`.
        let list = &mut self.nearby;
        list.reserve(self.surface.len() * 8);
        self.nearby_start.reserve(self.surface.len());
        for (i, &v) in self.surface.iter().enumerate() {
            let stamp = i as u32;
            let base = list.len();
            list.push(v);
            seen[v as usize] = stamp;
            let (mut start, mut stop) = (base, base + 1);
            for _ in 0..hops {
                for j in start..stop {
                    for &other in &neighbours[list[j] as usize] {
                        if let Some(mark) = seen.get_mut(other as usize) {
                            if *mark != stamp {
                                *mark = stamp;
                                list.push(other);
                            }
                        }
                    }
                }
                start = stop;
                stop = list.len();
            }
            self.nearby_start.push(list.len() as u32);
        }
    }

    /// The nearby list of surface voxel `surface[i]` (unordered).
    #[inline]
    pub fn nearby_of_surface(&self, i: usize) -> &[u32] {
        let s = self.nearby_start[i] as usize;
        let e = self.nearby_start[i + 1] as usize;
        &self.nearby[s..e]
    }

    /// Material mixing of two voxels (used for collision bonds).
    pub fn mix(&self, v: usize, w: usize) -> Mix {
        Mix::new(
            self.e_mod[v],
            self.e_mod[w],
            self.poisson[v],
            self.poisson[w],
            self.nominal_size[v],
            self.nominal_size[w],
        )
    }
}

impl ContactWorld for Topology {
    #[inline(always)]
    fn voxel_count(&self) -> usize {
        self.len()
    }

    #[inline(always)]
    fn voxel_size(&self) -> f64 {
        self.voxel_size
    }

    #[inline(always)]
    fn surface(&self) -> &[u32] {
        &self.surface
    }

    #[inline(always)]
    fn nearby_of_surface(&self, i: usize) -> &[u32] {
        Topology::nearby_of_surface(self, i)
    }

    #[inline(always)]
    fn coords_of(&self, v: usize) -> [i32; 3] {
        self.coords[v]
    }

    #[inline(always)]
    fn mass_of(&self, v: usize) -> f64 {
        self.mass[v]
    }

    #[inline(always)]
    fn contact_a1(&self, v: usize, w: usize) -> f64 {
        self.mix(v, w).a1()
    }

    #[inline(always)]
    fn rest_contacts(&self) -> Option<&Contacts> {
        self.rest_contacts.as_ref()
    }
}

/// The constants of a bond from voxel `v` to voxel `w` (they depend only on the two materials).
fn bond_constants(
    t: &Topology,
    inertia: &[f64],
    first_moment: &[f64],
    v: usize,
    w: usize,
    m: &Morphology,
) -> BondConst {
    let mix = t.mix(v, w);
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
    let (m1, m2) = (t.mass[v], t.mass[w]);
    let (fm1, fm2) = (first_moment[v], first_moment[w]);
    let (i1, i2) = (inertia[v], inertia[w]);
    let d = |k: f64, mm: f64| 2.0 * (k * mm).sqrt();
    let mat_v = m.cells[t.lattice_index[v]];
    let mat_w = m.cells[t.lattice_index[w]];
    let homogeneous = mat_v == mat_w && t.e_mod[v] == t.e_mod[w];
    let same_stress = (t.e_mod[v] as f32) == (t.e_mod[w] as f32);
    let same_damping =
        d(a1, m1) == d(a1, m2) && d(b1y, m1) == d(b1y, m2) && d(b2y, fm1) == d(b2y, fm2);
    BondConst {
        symmetric: homogeneous || (same_stress && same_damping),
        e1_f32: t.e_mod[v] as f32 as f64,
        e2_f32: t.e_mod[w] as f32 as f64,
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
