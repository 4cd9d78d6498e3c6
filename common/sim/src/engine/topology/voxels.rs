//! The voxels' constants, in simulation order: where each sits in the lattice, its material's
//! mass, stiffness and damping factors, and its boundary conditions.
//!
//! One array per quantity (the voxel pass reads them as slices), all of one length by
//! construction: the fields are private and [`Voxels::push`] appends to every array at once;
//! the other methods change values, never lengths.

use crate::dof::Dof;
use crate::engine::math::V3;
use crate::morphology::{BoundaryRegion, Material, Morphology};

/// Per-voxel constants of a prepared world, one array per quantity.
#[derive(Clone, Debug, Default)]
pub struct Voxels {
    /// Lattice index of each voxel (simulation order = increasing lattice index).
    lattice_index: Vec<usize>,
    /// Material id of each voxel (its cell's value).
    material: Vec<u8>,
    coords: Vec<[i32; 3]>,
    nominal_pos: Vec<V3>,
    nominal_size: Vec<f64>,
    mass: Vec<f64>,
    mass_inv: Vec<f64>,
    inertia_inv: Vec<f64>,
    e_mod: Vec<f64>,
    poisson: Vec<f64>,
    cte: Vec<f64>,
    /// Slow-damping factor 2√(m·E·L), in N·s/m.
    slow_lin: Vec<f64>,
    /// Angular momentum decay factor per step, 1 − 10·ζ_s·2√(I·E·L³)/I·dt.
    ang_mom_fact: Vec<f64>,
    dof_fixed: Vec<Dof>,
    ext_force: Vec<V3>,
    ext_torque: Vec<V3>,
    /// Voxels with all six degrees of freedom fixed.
    fully_fixed: usize,
}

impl Voxels {
    /// The voxels of a morphology's non-empty cells, in lattice order, free and unloaded (see
    /// [`Voxels::apply_boundary`]) and with no angular decay yet (see
    /// [`Voxels::set_time_step`]).
    pub fn of(m: &Morphology) -> Voxels {
        let n = m.voxel_count();
        let mut voxels = Voxels::with_capacity(n);
        for (index, &material) in m.cells.iter().enumerate() {
            if material != 0 {
                voxels.push(index, m.coords(index), material, &m.palette[&material], m);
            }
        }
        debug_assert_eq!(voxels.len(), n);
        voxels
    }

    fn with_capacity(n: usize) -> Voxels {
        Voxels {
            lattice_index: Vec::with_capacity(n),
            material: Vec::with_capacity(n),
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
            fully_fixed: 0,
        }
    }

    /// Append the voxel of lattice cell `index` (at `c`) filled with `material` (`mat`): the one
    /// place that grows the arrays, each by one.
    fn push(&mut self, index: usize, c: [usize; 3], material: u8, mat: &Material, m: &Morphology) {
        let l = m.voxel_size_m;
        self.lattice_index.push(index);
        self.material.push(material);
        self.coords.push([c[0] as i32, c[1] as i32, c[2] as i32]);
        self.nominal_pos.push([
            l * (c[0] as f64 + 0.5),
            l * (c[1] as f64 + 0.5),
            l * (c[2] as f64 + 0.5),
        ]);
        self.nominal_size.push(l);
        let mass = l * l * l * mat.density_kg_m3;
        let e = mat.youngs_modulus_pa;
        self.mass.push(mass);
        self.mass_inv.push(1.0 / mass);
        self.inertia_inv.push(1.0 / inertia(mass, l));
        self.e_mod.push(e);
        self.poisson.push(mat.poisson_ratio);
        self.cte.push(mat.cte_per_k);
        self.slow_lin.push(2.0 * (mass * e * l).sqrt());
        // The decay factor of a zero time step: none.
        self.ang_mom_fact.push(1.0);
        self.dof_fixed.push(Dof::NONE);
        self.ext_force.push([0.0; 3]);
        self.ext_torque.push([0.0; 3]);
    }

    /// Apply the boundary conditions (regions of a morphology of lattice `dims` and pitch `l`):
    /// each region fixes its degrees of freedom on the voxels it touches and shares its force
    /// and torque equally among them.
    pub fn apply_boundary(&mut self, regions: &[BoundaryRegion], dims: [usize; 3], l: f64) {
        for region in regions {
            let touched: Vec<usize> = (0..self.len())
                .filter(|&v| {
                    let c = self.coords[v];
                    region.touches(dims, l, [c[0] as usize, c[1] as usize, c[2] as usize])
                })
                .collect();
            let share = touched.len() as f64;
            for &v in &touched {
                self.dof_fixed[v] |= Dof::from_bits_truncate(region.dof_fixed);
                for a in 0..3 {
                    self.ext_force[v][a] += region.force_n[a] / share;
                    self.ext_torque[v][a] += region.torque_nm[a] / share;
                }
            }
        }
        self.fully_fixed = self.dof_fixed.iter().filter(|d| d.is_all()).count();
    }

    /// Set the angular momentum decay factors for time step `dt` (in s) and slow-damping ratio
    /// `slow_damping_z`.
    pub fn set_time_step(&mut self, dt: f64, slow_damping_z: f64) {
        for v in 0..self.len() {
            let (l, e) = (self.nominal_size[v], self.e_mod[v]);
            let damping = 2.0 * (self.inertia(v) * e * l * l * l).sqrt();
            self.ang_mom_fact[v] = 1.0 - 10.0 * slow_damping_z * self.inertia_inv[v] * damping * dt;
        }
    }

    /// Number of voxels.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.lattice_index.len()
    }

    /// Rotational inertia of voxel `v`, m·L²/6, in kg·m².
    pub fn inertia(&self, v: usize) -> f64 {
        inertia(self.mass[v], self.nominal_size[v])
    }

    /// First moment of mass of voxel `v`, m·L/2, in kg·m.
    pub fn first_moment(&self, v: usize) -> f64 {
        self.mass[v] * self.nominal_size[v] / 2.0
    }

    /// Number of voxels with all six degrees of freedom fixed.
    pub fn fully_fixed_count(&self) -> usize {
        self.fully_fixed
    }

    /// Lattice index of each voxel.
    #[inline(always)]
    pub fn lattice_index(&self) -> &[usize] {
        &self.lattice_index
    }

    /// Material id of each voxel.
    #[inline(always)]
    pub fn material(&self) -> &[u8] {
        &self.material
    }

    /// Lattice coordinates of each voxel.
    #[inline(always)]
    pub fn coords(&self) -> &[[i32; 3]] {
        &self.coords
    }

    /// Centre of each voxel at rest, in m.
    #[inline(always)]
    pub fn nominal_pos(&self) -> &[V3] {
        &self.nominal_pos
    }

    /// Edge length of each voxel at rest, in m.
    #[inline(always)]
    pub fn nominal_size(&self) -> &[f64] {
        &self.nominal_size
    }

    /// Mass of each voxel, in kg.
    #[inline(always)]
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// 1 / mass, in 1/kg.
    #[inline(always)]
    pub fn mass_inv(&self) -> &[f64] {
        &self.mass_inv
    }

    /// 1 / rotational inertia, in 1/(kg·m²).
    #[inline(always)]
    pub fn inertia_inv(&self) -> &[f64] {
        &self.inertia_inv
    }

    /// Young's modulus of each voxel's material, in Pa.
    #[inline(always)]
    pub fn e_mod(&self) -> &[f64] {
        &self.e_mod
    }

    /// Poisson ratio of each voxel's material.
    #[inline(always)]
    pub fn poisson(&self) -> &[f64] {
        &self.poisson
    }

    /// Coefficient of thermal expansion of each voxel's material, in 1/K.
    #[inline(always)]
    pub fn cte(&self) -> &[f64] {
        &self.cte
    }

    /// Slow-damping factor 2√(m·E·L) of each voxel, in N·s/m.
    #[inline(always)]
    pub fn slow_lin(&self) -> &[f64] {
        &self.slow_lin
    }

    /// Angular momentum decay factor per step of each voxel ([`Voxels::set_time_step`]).
    #[inline(always)]
    pub fn ang_mom_fact(&self) -> &[f64] {
        &self.ang_mom_fact
    }

    /// Fixed degrees of freedom of each voxel.
    #[inline(always)]
    pub fn dof_fixed(&self) -> &[Dof] {
        &self.dof_fixed
    }

    /// External force on each voxel, in N.
    #[inline(always)]
    pub fn ext_force(&self) -> &[V3] {
        &self.ext_force
    }

    /// External torque on each voxel, in N·m.
    #[inline(always)]
    pub fn ext_torque(&self) -> &[V3] {
        &self.ext_torque
    }
}

/// Rotational inertia of a cube of mass `mass` and edge `l`, m·L²/6.
fn inertia(mass: f64, l: f64) -> f64 {
    mass * (l * l) / 6.0
}
