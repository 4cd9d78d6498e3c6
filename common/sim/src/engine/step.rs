//! The time loop (`CVX_Sim::TimeStep` / `Integrate`, `CVXS_Voxel::EulerStep`): collisions, bond
//! forces, contact forces, then a symplectic Euler step of every voxel, then statistics and trace.

use crate::engine::actuation::Actuation;
use crate::engine::bond::{
    self, AngleThresholds, BondCoeffs, BondMemory, BondOutput, End, Orientation,
};
use crate::engine::collision::{ContactRule, Contacts};
use crate::engine::lanes::F64x2;
use crate::engine::math::{Quat, V3};
use crate::engine::outcome::{SimOutcome, TraceEntry};
use crate::engine::topology::{BondPair, Topology};
use crate::settings::{SimSettings, TipRule};

/// The reference initialises its rebuild accumulator to `FLT_MAX`, forcing a rebuild in step 1.
const REBUILD_ACCUMULATOR_START: f64 = f32::MAX as f64;

/// Per-run voxel state, one array per quantity (the orientation keeps the quaternion and its
/// matrix together because every bond end reads both).
struct VoxelState {
    pos: Vec<V3>,
    lin_mom: Vec<V3>,
    orient: Vec<Orientation>,
    ang_mom: Vec<V3>,
    vel: Vec<V3>,
    scale: Vec<f64>,
}

/// What the bond pass reads: the voxel state and the per-run constants.
struct BondPass<'a> {
    /// Coefficient packs indexed by [`BondPair::kinds`].
    coeffs: &'a [BondCoeffs<F64x2>],
    thresholds: AngleThresholds,
    pos: &'a [V3],
    orient: &'a [Orientation],
    scale: &'a [f64],
    damping: bool,
    max_strain: f64,
}

impl BondPass<'_> {
    /// Update the bond pairs along axis `Axis::ALL[A]`, two bonds at a time; true if one of
    /// them diverged.
    fn run<const A: usize>(
        &self,
        pairs: &[BondPair],
        memory: &mut [BondMemory<F64x2>],
        out: &mut [BondOutput],
    ) -> bool {
        let mut diverged = false;
        for (p, mem) in pairs.iter().zip(memory) {
            let end = |v| End::gather(self.pos, self.orient, self.scale, v);
            let (o, strain) = bond::update::<F64x2, A>(
                &self.coeffs[p.kinds as usize],
                mem,
                self.thresholds,
                &end(p.v1),
                &end(p.v2),
                self.damping,
            );
            diverged |= bond::diverged(strain, self.max_strain);
            out[p.out[0] as usize] = o.lane(0);
            out[p.out[1] as usize] = o.lane(1);
        }
        diverged
    }
}

/// Run `steps` steps of one phase field (already validated).
pub fn run(topo: &Topology, s: &SimSettings, steps: u64, phases: &[f64]) -> SimOutcome {
    let n = topo.len();
    let act = Actuation::new(s);
    let thresholds = AngleThresholds::new();
    let phase: Vec<f64> = (0..n)
        .map(|v| act.stored_phase(phases[topo.lattice_index[v]]))
        .collect();
    let prenatal: Vec<f64> = topo.nominal_size.iter().map(|&l| act.prenatal(l)).collect();
    let mut st = VoxelState {
        pos: topo.nominal_pos.clone(),
        lin_mom: vec![[0.0; 3]; n],
        orient: vec![Orientation::IDENTITY; n],
        ang_mom: vec![[0.0; 3]; n],
        vel: vec![[0.0; 3]; n],
        scale: topo.nominal_size.clone(),
    };
    let coeffs: Vec<BondCoeffs> = topo
        .bond_kinds
        .iter()
        .map(|c| BondCoeffs::new(c, s.bond_damping_z, topo.dt))
        .collect();
    let pair_coeffs: Vec<BondCoeffs<F64x2>> = coeffs
        .iter()
        .flat_map(|a| coeffs.iter().map(|b| BondCoeffs::lanes(a, b)))
        .collect();
    let mut memory = vec![BondMemory::start(); topo.bond_pairs.len()];
    // Two more outputs than bonds: the zero that empty slots gather (`Topology::gather_slots`)
    // and the scratch output of padding lanes (`Topology::scratch_output`).
    let mut forces = vec![BondOutput::default(); topo.bonds.len() + 2];
    let mut contacts = Contacts::default();
    let rule = ContactRule {
        model: s.contact_model,
        horizon: s.collision_horizon,
        damping_z: s.col_damping_z,
    };
    let dt = topo.dt;
    let mut dt_prev = 0.0; // the reference's `dt` member is 0 until the first Integrate
    let mut t = 0.0f64;
    let mut accumulator = REBUILD_ACCUMULATOR_START;
    let mut max_vel = 0.0f64;
    let mut pairs_min_max = [usize::MAX, 0];
    let mut rebuilds = 0usize;
    let mut trace: Vec<TraceEntry> = Vec::new();
    let tip_before = tip_position(topo, s.tip, &st.pos);
    let face_before = face_mean_z(topo, &st.pos);
    let mut diverged = false;
    let mut done = 0u64;

    for step in 1..=steps {
        // 1. Collision list.
        if s.self_collision {
            accumulator += (max_vel * dt_prev / topo.voxel_size).abs();
            if accumulator > (s.collision_horizon - 1.0) / 2.0 {
                contacts.rebuild(topo, rule, &st.pos, &st.scale);
                accumulator = 0.0;
                rebuilds += 1;
                pairs_min_max[0] = pairs_min_max[0].min(contacts.pairs.len());
                pairs_min_max[1] = pairs_min_max[1].max(contacts.pairs.len());
            }
        }
        // 3. Permanent bonds, then the divergence check.
        let pass = BondPass {
            coeffs: &pair_coeffs,
            thresholds,
            pos: &st.pos,
            orient: &st.orient,
            scale: &st.scale,
            // dt_prev is 0 only in step 1, and then dt_prev = dt: the coefficients use dt.
            damping: dt_prev != 0.0,
            max_strain: s.max_strain,
        };
        let [x0, y0, z0, end] = topo.pair_axis_start;
        let pairs = &topo.bond_pairs;
        let (mem_x, rest) = memory.split_at_mut(y0 - x0);
        let (mem_y, mem_z) = rest.split_at_mut(z0 - y0);
        diverged |= pass.run::<0>(&pairs[x0..y0], mem_x, &mut forces);
        diverged |= pass.run::<1>(&pairs[y0..z0], mem_y, &mut forces);
        diverged |= pass.run::<2>(&pairs[z0..end], mem_z, &mut forces);
        if diverged {
            break;
        }
        // 4. Contacts.
        if s.self_collision {
            contacts.compute_forces(s.contact_model, &st.pos, &st.vel, &st.scale);
        }
        // 6. Voxels.
        for v in 0..n {
            euler_step(topo, s, &forces, &contacts, &mut st, v, dt);
            st.scale[v] = act.new_scale(
                t,
                topo.cte[v],
                phase[v],
                topo.nominal_size[v],
                prenatal[v],
                st.scale[v],
            );
            let mi = topo.mass_inv[v];
            let p = st.lin_mom[v];
            st.vel[v] = [p[0] * mi, p[1] * mi, p[2] * mi];
        }
        // 7-8. Time, statistics, trace.
        t += dt;
        dt_prev = dt;
        done = step;
        let mut max_vel2 = 0.0f64;
        for vel in &st.vel {
            let v2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2];
            if v2 > max_vel2 {
                max_vel2 = v2;
            }
        }
        max_vel = max_vel2.sqrt();
        if t > 0.0
            && trace
                .last()
                .is_none_or(|last| last.t_s + s.trace_interval_s <= t)
        {
            trace.push(TraceEntry {
                step,
                t_s: t,
                position_m: tip_position(topo, s.tip, &st.pos),
            });
        }
    }

    let (tip_start, tip_final) = match s.tip {
        TipRule::LastVoxel => match (trace.first(), trace.last()) {
            (Some(a), Some(b)) => (a.position_m, b.position_m),
            _ => (tip_before, tip_before),
        },
        TipRule::FreeEndFaceMean => (tip_before, tip_position(topo, s.tip, &st.pos)),
    };
    let face_dz = face_mean_z(topo, &st.pos) - face_before;
    let tip_dz = tip_final[2] - tip_start[2];
    SimOutcome {
        tip_dz_m: tip_dz,
        tip_dz_voxels: tip_dz / topo.voxel_size,
        tip_start,
        tip_final,
        free_end_face_mean_dz_m: face_dz,
        trace,
        steps: done,
        dt_s: dt,
        t_end_s: t,
        voxels: n,
        bonds: topo.bonds.len(),
        fixed_voxels: topo.fixed_count,
        surface_voxels: topo.surface.len(),
        collision_pairs_min_max: if rebuilds == 0 { [0, 0] } else { pairs_min_max },
        collision_rebuilds: rebuilds,
        large_angle_bonds: large_angle_bonds(topo, &memory),
        diverged,
        profile: s.profile,
    }
}

/// One voxel's symplectic Euler step (`CVXS_Voxel::EulerStep`, without the size update).
#[inline]
fn euler_step(
    topo: &Topology,
    s: &SimSettings,
    forces: &[BondOutput],
    contacts: &Contacts,
    st: &mut VoxelState,
    v: usize,
    dt: f64,
) {
    let fixed = topo.dof_fixed[v];
    if fixed == 63 {
        st.lin_mom[v] = [0.0; 3];
        st.pos[v] = topo.nominal_pos[v];
        st.ang_mom[v] = [0.0; 3];
        st.orient[v] = Orientation::IDENTITY;
        return;
    }
    // Force: slow damping to ground, bonds in slot order, contacts, gravity, external, drag.
    // Moments enter with a minus sign (`CalcTotalMoment`). An odd slot (−x, −y, −z) means the
    // voxel is voxel 2 of that bond; an empty slot reads the always-zero output.
    let vel = st.vel[v];
    let zs = -s.slow_damping_z;
    let c = topo.slow_lin[v];
    let mut f = [zs * vel[0] * c, zs * vel[1] * c, zs * vel[2] * c];
    let mut m = [0.0f64; 3];
    for (slot, &b) in topo.gather_slots[v].iter().enumerate() {
        let out = &forces[b as usize];
        let (bf, bm) = (out.force[slot & 1], out.moment[slot & 1]);
        f = [f[0] + bf[0], f[1] + bf[1], f[2] + bf[2]];
        m = [m[0] - bm[0], m[1] - bm[1], m[2] - bm[2]];
    }
    if s.self_collision {
        contacts.add_voxel_force(v, &mut f);
    }
    if s.gravity {
        f[2] += topo.mass[v] * s.grav_acc_m_s2;
    }
    let ext = topo.ext_force[v];
    f = [f[0] + ext[0], f[1] + ext[1], f[2] + ext[2]];
    if s.fluid_drag_n_s_m > 0.0 {
        let d = s.fluid_drag_n_s_m;
        f = [f[0] - d * vel[0], f[1] - d * vel[1], f[2] - d * vel[2]];
    }
    if s.floor {
        let penetration = 0.5 * st.scale[v] - st.pos[v][2];
        if penetration > 0.0 {
            let stiffness = 2.0 * topo.e_mod[v] * topo.nominal_size[v];
            f[2] += stiffness * penetration;
            f[2] -= s.col_damping_z * c * vel[2];
        }
    }

    // Translation.
    let p = st.lin_mom[v];
    let p = [p[0] + f[0] * dt, p[1] + f[1] * dt, p[2] + f[2] * dt];
    let k = dt * topo.mass_inv[v];
    let x = st.pos[v];
    let mut x = [x[0] + p[0] * k, x[1] + p[1] * k, x[2] + p[2] * k];
    let mut p = p;
    for a in 0..3 {
        if fixed & (1 << a) != 0 {
            x[a] = topo.nominal_pos[v][a];
            p[a] = 0.0;
        }
    }
    st.pos[v] = x;
    st.lin_mom[v] = p;

    // Rotation.
    let torque = topo.ext_torque[v];
    m = [m[0] + torque[0], m[1] + torque[1], m[2] + torque[2]];
    for (a, component) in m.iter_mut().enumerate() {
        if fixed & (8 << a) != 0 {
            *component = 0.0;
        }
    }
    let h = st.ang_mom[v];
    let fact = topo.ang_mom_fact[v];
    let h = [
        (h[0] + m[0] * dt) * fact,
        (h[1] + m[1] * dt) * fact,
        (h[2] + m[2] * dt) * fact,
    ];
    let ii = topo.inertia_inv[v];
    let w = [h[0] * ii, h[1] * ii, h[2] * ii];
    let q = st.orient[v].q;
    let spin = Quat::new(0.0 * 0.5, w[0] * 0.5, w[1] * 0.5, w[2] * 0.5).mul(q);
    let d = spin.scaled(dt);
    let q = Quat::new(q.w + d.w, q.x + d.x, q.y + d.y, q.z + d.z).normalize_fast();
    if fixed & 56 == 56 {
        st.orient[v] = Orientation::IDENTITY;
        st.ang_mom[v] = [0.0; 3];
    } else {
        st.orient[v] = Orientation::new(q);
        st.ang_mom[v] = h;
    }
}

/// Bonds in large-angle mode (padding lanes not counted).
fn large_angle_bonds(topo: &Topology, memory: &[BondMemory<F64x2>]) -> usize {
    let scratch = topo.scratch_output();
    let mut count = 0;
    for (p, m) in topo.bond_pairs.iter().zip(memory) {
        let small = m.small_angle.mask_lanes();
        count += usize::from(!small[0]);
        count += usize::from(!small[1] && p.out[1] != scratch);
    }
    count
}

fn tip_position(topo: &Topology, rule: TipRule, pos: &[V3]) -> V3 {
    match rule {
        TipRule::LastVoxel => pos[topo.len() - 1],
        TipRule::FreeEndFaceMean => {
            let mut sum = [0.0; 3];
            for &v in &topo.free_end_face {
                let p = pos[v as usize];
                sum = [sum[0] + p[0], sum[1] + p[1], sum[2] + p[2]];
            }
            let k = topo.free_end_face.len() as f64;
            [sum[0] / k, sum[1] / k, sum[2] / k]
        }
    }
}

fn face_mean_z(topo: &Topology, pos: &[V3]) -> f64 {
    let sum: f64 = topo.free_end_face.iter().map(|&v| pos[v as usize][2]).sum();
    sum / topo.free_end_face.len() as f64
}
