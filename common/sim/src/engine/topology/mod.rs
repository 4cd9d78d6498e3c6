//! The prepared world: voxels in simulation order, permanent bonds with their constants computed
//! once, boundary conditions, surface voxels and the nearby lists used by the collision rule.
//!
//! Everything here is immutable during a run, so one [`Topology`] serves any number of
//! phase-offset fields (and threads). It is built in named steps ([`Topology::new`]), one part
//! per concern: [`Voxels`] (per-voxel constants and boundary conditions), [`Bonds`] (permanent
//! bonds, their constants, lane pairs and slots), [`SurfaceLists`] (what the collision rule
//! searches), and the time step.

mod bonds;
mod surface;
mod voxels;

pub use bonds::{Axis, BondConst, BondPair, Bonds, Mix};
pub use surface::SurfaceLists;
pub use voxels::Voxels;

use crate::engine::collision::{ContactRule, ContactWorld, Contacts};
use crate::engine::surroundings::Surroundings;
use crate::error::SimError;
use crate::morphology::Morphology;
use crate::settings::{ContactModel, SimSettings};

/// The prepared, immutable world.
#[derive(Clone, Debug)]
pub struct Topology {
    /// Lattice pitch L, in m.
    voxel_size: f64,
    voxels: Voxels,
    bonds: Bonds,
    surface: SurfaceLists,
    /// Voxels of the free-end face (x = max), in index order.
    free_end_face: Vec<u32>,
    /// Time step, in s.
    dt: f64,
    /// The contact list of the voxels at rest (nominal positions and sizes), where self-collision
    /// is on: the list every run starts with ([`Contacts::rebuild_at`]).
    rest_contacts: Option<Contacts>,
    /// The environment's constants (fluid coefficients, the wall's unit normal).
    surroundings: Surroundings,
}

impl Topology {
    /// Build the world of a morphology under the given settings (both must be valid:
    /// [`Morphology::validate`], [`SimSettings::validate`]).
    pub fn new(m: &Morphology, settings: &SimSettings) -> Result<Topology, SimError> {
        check_dims(m)?;
        let mut voxels = Voxels::of(m);
        voxels.apply_boundary(&m.boundary, m.dims, m.voxel_size_m);
        let bonds = link(m, &voxels);
        let surface = SurfaceLists::find(&bonds, nearby_hops(settings));
        let dt = time_step(&voxels, &bonds, settings);
        voxels.set_time_step(dt, settings.slow_damping_z);
        let mut t = Topology {
            voxel_size: m.voxel_size_m,
            free_end_face: free_end_face(&voxels),
            voxels,
            bonds,
            surface,
            dt,
            rest_contacts: None,
            surroundings: Surroundings::of(settings),
        };
        if settings.self_collision {
            t.rest_contacts = Some(rest_contacts(&t, settings));
        }
        Ok(t)
    }

    /// Number of voxels.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.voxels.len()
    }

    /// The voxels' constants and boundary conditions.
    #[inline(always)]
    pub fn voxels(&self) -> &Voxels {
        &self.voxels
    }

    /// The permanent bonds.
    #[inline(always)]
    pub fn bonds(&self) -> &Bonds {
        &self.bonds
    }

    /// The surface voxels and their nearby lists.
    #[inline(always)]
    pub fn surface_lists(&self) -> &SurfaceLists {
        &self.surface
    }

    /// Voxels of the free-end face (x = max), in index order.
    #[inline(always)]
    pub fn free_end_face(&self) -> &[u32] {
        &self.free_end_face
    }

    /// The environment's constants.
    #[inline(always)]
    pub fn surroundings(&self) -> &Surroundings {
        &self.surroundings
    }

    /// Time step, in s.
    #[inline(always)]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Lattice pitch L, in m.
    #[inline(always)]
    pub fn voxel_size(&self) -> f64 {
        self.voxel_size
    }

    /// Index of the output that padding lanes write to ([`Bonds::scratch_output`]).
    #[inline(always)]
    pub fn scratch_output(&self) -> u32 {
        self.bonds.scratch_output()
    }

    /// Material mixing of two voxels (used for collision bonds).
    pub fn mix(&self, v: usize, w: usize) -> Mix {
        Mix::of(&self.voxels, v, w)
    }
}

/// The engine's own limit on a valid morphology: lattice coordinates fit its i32 arithmetic.
fn check_dims(m: &Morphology) -> Result<(), SimError> {
    if m.dims.iter().any(|&d| d > i32::MAX as usize / 4) {
        return Err(SimError::InvalidMorphology {
            name: m.name.clone(),
            problem: format!("lattice dims {:?} are too large", m.dims),
        });
    }
    Ok(())
}

/// The permanent bonds between the voxels of `m` ([`Bonds::link`]).
fn link(m: &Morphology, voxels: &Voxels) -> Bonds {
    let mut voxel_of_cell = vec![u32::MAX; m.cells.len()];
    for (v, &index) in voxels.lattice_index().iter().enumerate() {
        voxel_of_cell[index] = v as u32;
    }
    let [nx, ny, nz] = m.dims.map(|d| d as i32);
    Bonds::link(voxels, |[x, y, z]| {
        if x >= nx || y >= ny || z >= nz {
            return None;
        }
        let v = voxel_of_cell[m.index(x as usize, y as usize, z as usize)];
        (v != u32::MAX).then_some(v as usize)
    })
}

/// The bond hops of the reference contact rule's nearby lists (⌊1.5·H⌋), where it is on.
fn nearby_hops(settings: &SimSettings) -> Option<usize> {
    (settings.self_collision && settings.contact_model == ContactModel::Reference)
        .then_some((settings.collision_horizon * 1.5) as usize)
}

/// The voxels of the face x = max.
fn free_end_face(voxels: &Voxels) -> Vec<u32> {
    let coords = voxels.coords();
    let max_x = coords.iter().map(|c| c[0]).max().unwrap_or(0);
    (0..coords.len() as u32)
        .filter(|&v| coords[v as usize][0] == max_x)
        .collect()
}

/// The time step (`CalcMaxDt`): `dt_frac` of the period of the fastest axial frequency over
/// bonds and both end voxels (over voxels alone where there are no bonds).
fn time_step(voxels: &Voxels, bonds: &Bonds, settings: &SimSettings) -> f64 {
    let mass = voxels.mass();
    let mut max_freq2: f64 = 0.0;
    if bonds.is_empty() {
        for (e, m) in voxels.e_mod().iter().zip(mass) {
            max_freq2 = max_freq2.max(e / m);
        }
    } else {
        for b in bonds.list() {
            let a1 = bonds.kinds()[b.kind as usize].a1;
            for v in [b.v1, b.v2] {
                let f2 = a1 / mass[v as usize];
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
    settings.dt_frac * max_dt
}

/// The contact list of the voxels at rest, where every run starts.
fn rest_contacts(t: &Topology, settings: &SimSettings) -> Contacts {
    let mut rest = Contacts::default();
    let voxels = t.voxels();
    rest.rebuild(
        t,
        ContactRule::of(settings),
        voxels.nominal_pos(),
        voxels.nominal_size(),
    );
    rest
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
        self.surface.surface()
    }

    #[inline(always)]
    fn nearby_of_surface(&self, i: usize) -> &[u32] {
        self.surface.nearby_of_surface(i)
    }

    #[inline(always)]
    fn coords_of(&self, v: usize) -> [i32; 3] {
        self.voxels.coords()[v]
    }

    #[inline(always)]
    fn mass_of(&self, v: usize) -> f64 {
        self.voxels.mass()[v]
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

#[cfg(test)]
mod tests;
