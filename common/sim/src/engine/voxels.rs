//! The voxels' half of a step (`CVXS_Voxel::EulerStep`): their state, one array per quantity,
//! and the pass that sums each voxel's forces and moves it by a symplectic Euler step. The same
//! source serves the single run (on numbers) and the batch (on packs of lanes).

use crate::dof::Dof;
use crate::engine::actuation::{Actuation, Clock};
use crate::engine::bond::BondOutput;
use crate::engine::lanes::Lane;
use crate::engine::math::{Quat, V3};
use crate::engine::surroundings::{Grip, WallForces};
use crate::engine::topology::Topology;
use crate::settings::SimSettings;

/// Per-run voxel state, one array per quantity; per lane in the batch engine.
pub(super) struct VoxelState<L: Lane = f64> {
    pub pos: Vec<V3<L>>,
    pub lin_mom: Vec<V3<L>>,
    pub orient: Vec<Quat<L>>,
    pub ang_mom: Vec<V3<L>>,
    pub vel: Vec<V3<L>>,
    pub scale: Vec<L>,
    /// Per voxel, held by static friction on the environment's wall (see `surroundings`):
    /// every voxel starts at rest, so stuck, and loses the flag when out of contact.
    pub stuck: Vec<L::Mask>,
}

impl<L: Lane> VoxelState<L> {
    /// Every voxel at rest at its nominal position and size.
    pub fn start(topo: &Topology) -> Self {
        let n = topo.len();
        let zero = [L::splat(0.0); 3];
        VoxelState {
            pos: topo
                .voxels()
                .nominal_pos()
                .iter()
                .map(|p| p.map(L::splat))
                .collect(),
            lin_mom: vec![zero; n],
            orient: vec![Quat::identity(); n],
            ang_mom: vec![zero; n],
            vel: vec![zero; n],
            scale: topo
                .voxels()
                .nominal_size()
                .iter()
                .map(|&l| L::splat(l))
                .collect(),
            stuck: vec![L::splat_mask(true); n],
        }
    }
}

/// Per voxel in simulation order, its phase offset as the voxel stores it.
pub(super) fn stored_phases(topo: &Topology, act: &Actuation, phases: &[f64]) -> Vec<f64> {
    let lattice_index = topo.voxels().lattice_index();
    lattice_index
        .iter()
        .map(|&index| act.stored_phase(phases[index]))
        .collect()
}

/// Per voxel, [`Actuation::prenatal`] of its nominal size.
pub(super) fn prenatals(topo: &Topology, act: &Actuation) -> Vec<f64> {
    topo.voxels()
        .nominal_size()
        .iter()
        .map(|&l| act.prenatal(l))
        .collect()
}

/// True if some voxel needs more than the paper's voxel step: gravity, drag, a floor, an
/// environment, external loads, or a partly fixed voxel.
pub(super) fn needs_general_voxel_pass(topo: &Topology, s: &SimSettings) -> bool {
    let (voxels, zero) = (topo.voxels(), [0.0; 3]);
    s.gravity
        || !s.environment.is_none()
        || s.fluid_drag_n_s_m > 0.0
        || s.floor
        || voxels.ext_force().iter().any(|f| *f != zero)
        || voxels.ext_torque().iter().any(|m| *m != zero)
        || voxels
            .dof_fixed()
            .iter()
            .any(|d| !d.is_empty() && !d.is_all())
}

/// What the voxel pass reads besides the voxel state (per lane in the batch engine).
pub(super) struct VoxelPass<'a, L: Lane = f64> {
    pub topo: &'a Topology,
    pub s: &'a SimSettings,
    pub act: &'a Actuation,
    pub clock: Clock,
    /// Per voxel, its stored phase offset.
    pub phase: &'a [L],
    pub prenatal: &'a [f64],
    /// Bond outputs by bond index, then the always-zero output of empty slots.
    pub forces: &'a [BondOutput<L>],
    pub dt: f64,
}

impl<'a, L: Lane> VoxelPass<'a, L> {
    /// Every voxel's symplectic Euler step (`CVXS_Voxel::EulerStep`), its new size and velocity;
    /// returns the largest squared speed. `contact(v, f)` adds the contact forces on voxel `v`
    /// to `f` in pair order. `GENERAL` adds gravity, drag, floor, external loads and partly
    /// fixed voxels (see [`needs_general_voxel_pass`]); without it those branches are compiled
    /// out of the loop. Branches on a voxel's constants stay branches; branches on its state
    /// are per-lane selections.
    #[inline(always)]
    pub fn run<const GENERAL: bool>(
        &self,
        st: &mut VoxelState<L>,
        mut contact: impl FnMut(usize, &mut V3<L>),
    ) -> L {
        let (topo, s, dt) = (self.topo, self.s, self.dt);
        let c = L::splat;
        let n = topo.len();
        // Slices of length n, so that indexing by v < n needs no bounds checks.
        let pos = &mut st.pos[..n];
        let lin_mom = &mut st.lin_mom[..n];
        let orient = &mut st.orient[..n];
        let ang_mom = &mut st.ang_mom[..n];
        let vel = &mut st.vel[..n];
        let scale = &mut st.scale[..n];
        let stuck = &mut st.stuck[..n];
        let voxels = topo.voxels();
        let dof_fixed = &voxels.dof_fixed()[..n];
        let nominal_pos = &voxels.nominal_pos()[..n];
        let slow_lin = &voxels.slow_lin()[..n];
        let gather_slots = &topo.bonds().gather_slots()[..n];
        let mass_inv = &voxels.mass_inv()[..n];
        let inertia_inv = &voxels.inertia_inv()[..n];
        let ang_mom_fact = &voxels.ang_mom_fact()[..n];
        let (cte, nominal_size) = (&voxels.cte()[..n], &voxels.nominal_size()[..n]);
        let (phase, prenatal) = (&self.phase[..n], &self.prenatal[..n]);
        let zs = c(-s.slow_damping_z);
        let zero = [c(0.0); 3];
        let dt_l = c(dt);
        let mut max_vel2 = c(0.0);
        for v in 0..n {
            let fixed = dof_fixed[v];
            if fixed.is_all() {
                lin_mom[v] = zero;
                pos[v] = nominal_pos[v].map(c);
                ang_mom[v] = zero;
                orient[v] = Quat::identity();
            } else {
                // Force: slow damping to ground, bonds in slot order, contacts, gravity,
                // external, drag. Moments enter with a minus sign (`CalcTotalMoment`). An odd
                // slot (−x, −y, −z) means the voxel is voxel 2 of that bond; an empty slot
                // reads the always-zero output.
                let u = vel[v];
                let sl = c(slow_lin[v]);
                let mut f = [zs * u[0] * sl, zs * u[1] * sl, zs * u[2] * sl];
                let mut m = zero;
                let mut add = |b: u32, end: usize| {
                    let out = &self.forces[b as usize];
                    let (bf, bm) = (&out.force[end], &out.moment[end]);
                    f = [f[0] + bf[0], f[1] + bf[1], f[2] + bf[2]];
                    m = [m[0] - bm[0], m[1] - bm[1], m[2] - bm[2]];
                };
                // Slots in order, each pair (+a, −a) with a constant end, read in place.
                for pair in gather_slots[v].chunks_exact(2) {
                    add(pair[0], 0);
                    add(pair[1], 1);
                }
                contact(v, &mut f);
                let grip = if GENERAL {
                    self.general_forces(v, u, scale[v], pos[v], stuck[v], &mut f)
                } else {
                    None
                };

                // Translation.
                let p = lin_mom[v];
                let mut p = [p[0] + f[0] * dt_l, p[1] + f[1] * dt_l, p[2] + f[2] * dt_l];
                if let (true, Some((wall, grip))) = (GENERAL, &grip) {
                    (p, stuck[v]) = wall.hold(grip, p);
                }
                let k = c(dt * mass_inv[v]);
                let x = pos[v];
                let mut x = [x[0] + p[0] * k, x[1] + p[1] * k, x[2] + p[2] * k];
                if GENERAL {
                    for a in 0..3 {
                        if fixed.intersects(Dof::translation(a)) {
                            x[a] = c(nominal_pos[v][a]);
                            p[a] = c(0.0);
                        }
                    }
                }
                pos[v] = x;
                lin_mom[v] = p;

                // Rotation.
                if GENERAL {
                    let torque = voxels.ext_torque()[v].map(c);
                    m = [m[0] + torque[0], m[1] + torque[1], m[2] + torque[2]];
                    for (a, component) in m.iter_mut().enumerate() {
                        if fixed.intersects(Dof::rotation(a)) {
                            *component = c(0.0);
                        }
                    }
                }
                let h = ang_mom[v];
                let fact = c(ang_mom_fact[v]);
                let h = [
                    (h[0] + m[0] * dt_l) * fact,
                    (h[1] + m[1] * dt_l) * fact,
                    (h[2] + m[2] * dt_l) * fact,
                ];
                let ii = c(inertia_inv[v]);
                let w = [h[0] * ii, h[1] * ii, h[2] * ii];
                let q = orient[v];
                let half = c(0.5);
                let spin = Quat::new(c(0.0 * 0.5), w[0] * half, w[1] * half, w[2] * half).mul(q);
                let d = spin.scaled(dt_l);
                let q = Quat::new(q.w + d.w, q.x + d.x, q.y + d.y, q.z + d.z).normalize_fast();
                if GENERAL && fixed.contains(Dof::ROTATION) {
                    orient[v] = Quat::identity();
                    ang_mom[v] = zero;
                } else {
                    orient[v] = q;
                    ang_mom[v] = h;
                }
            }
            scale[v] = self.act.new_scale(
                &self.clock,
                cte[v],
                phase[v],
                nominal_size[v],
                prenatal[v],
                scale[v],
            );
            let mi = c(mass_inv[v]);
            let p = lin_mom[v];
            let u = [p[0] * mi, p[1] * mi, p[2] * mi];
            vel[v] = u;
            let v2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            max_vel2 = L::select(v2.gt(max_vel2), v2, max_vel2);
        }
        max_vel2
    }

    /// Gravity, external force, drag, floor contact and the environment's forces on free voxel
    /// `v` (velocity `u`, size `scale`, position `pos`, static-friction flag `stuck`); the
    /// wall's grip, where there is a wall, for the momentum update ([`WallForces::hold`]).
    #[inline(always)]
    fn general_forces(
        &self,
        v: usize,
        u: V3<L>,
        scale: L,
        pos: V3<L>,
        stuck: L::Mask,
        f: &mut V3<L>,
    ) -> Option<(&'a WallForces, Grip<L>)> {
        let (voxels, s) = (self.topo.voxels(), self.s);
        let c = L::splat;
        if s.gravity_on() {
            f[2] = f[2] + c(voxels.mass()[v] * s.grav_acc_m_s2);
        }
        let ext = voxels.ext_force()[v].map(c);
        *f = [f[0] + ext[0], f[1] + ext[1], f[2] + ext[2]];
        if s.fluid_drag_n_s_m > 0.0 {
            let d = c(s.fluid_drag_n_s_m);
            *f = [f[0] - d * u[0], f[1] - d * u[1], f[2] - d * u[2]];
        }
        if s.floor {
            let penetration = c(0.5) * scale - pos[2];
            let stiffness = c(2.0 * voxels.e_mod()[v] * voxels.nominal_size()[v]);
            let pushed = f[2] + stiffness * penetration;
            let damped = pushed - c(s.col_damping_z * voxels.slow_lin()[v]) * u[2];
            f[2] = L::select(penetration.gt(c(0.0)), damped, f[2]);
        }
        let surroundings = self.topo.surroundings();
        let exposed = self.topo.surface_lists().exposed_faces()[v];
        surroundings.add_fluid(exposed, scale, u, f);
        // The wall last: static friction balances the tangential part of every other force.
        surroundings.wall().map(|wall| {
            let stiffness = 2.0 * voxels.e_mod()[v] * voxels.nominal_size()[v];
            let damping = s.col_damping_z * voxels.slow_lin()[v];
            (
                wall,
                wall.add_contact(stiffness, damping, scale, pos, u, stuck, f),
            )
        })
    }
}
