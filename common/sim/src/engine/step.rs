//! The time loop (`CVX_Sim::TimeStep` / `Integrate`, `CVXS_Voxel::EulerStep`): collisions, bond
//! forces, contact forces, then a symplectic Euler step of every voxel, then statistics and trace.

use crate::engine::actuation::{Actuation, Clock};
use crate::engine::bond::{self, BondCoeffs, BondMemory, BondOutput, End};
use crate::engine::collision::{ContactRule, Contacts};
use crate::engine::lanes::{F64x2, Lane};
use crate::engine::math::{Quat, V3};
use crate::engine::observe::StepView;
use crate::engine::outcome::{SimOutcome, TraceEntry};
use crate::engine::topology::{BondPair, Topology};
use crate::settings::{SimSettings, TipRule};

/// The reference initialises its rebuild accumulator to `FLT_MAX`, forcing a rebuild in step 1.
pub(super) const REBUILD_ACCUMULATOR_START: f64 = f32::MAX as f64;

/// Per-run voxel state, one array per quantity; per lane in the batch engine.
pub(super) struct VoxelState<L = f64> {
    pub pos: Vec<V3<L>>,
    pub lin_mom: Vec<V3<L>>,
    pub orient: Vec<Quat<L>>,
    pub ang_mom: Vec<V3<L>>,
    pub vel: Vec<V3<L>>,
    pub scale: Vec<L>,
}

impl<L: Lane> VoxelState<L> {
    /// Every voxel at rest at its nominal position and size.
    pub fn start(topo: &Topology) -> Self {
        let n = topo.len();
        let zero = [L::splat(0.0); 3];
        VoxelState {
            pos: topo.nominal_pos.iter().map(|p| p.map(L::splat)).collect(),
            lin_mom: vec![zero; n],
            orient: vec![Quat::identity(); n],
            ang_mom: vec![zero; n],
            vel: vec![zero; n],
            scale: topo.nominal_size.iter().map(|&l| L::splat(l)).collect(),
        }
    }
}

/// What the bond pass reads: the voxel state and the per-run constants.
struct BondPass<'a> {
    /// Coefficient packs indexed by [`BondPair::kinds`].
    coeffs: &'a [BondCoeffs<F64x2>],
    pos: &'a [V3],
    orient: &'a [Quat],
    scale: &'a [f64],
    damping: bool,
    max_strain: f64,
}

impl BondPass<'_> {
    /// Update the bond pairs along axis `Axis::ALL[A]`, two bonds at a time; true if one of
    /// them diverged.
    #[inline(always)]
    fn run<const A: usize>(
        &self,
        pairs: &[BondPair],
        memory: &mut [BondMemory<F64x2>],
        out: &mut [BondOutput],
    ) -> bool {
        let mut diverged = false;
        for (p, mem) in pairs.iter().zip(memory) {
            let end = |v| End::gather(self.pos, self.orient, self.scale, v);
            let mut o = BondOutput::default();
            let strain = bond::update::<F64x2, A>(
                &self.coeffs[p.kinds as usize],
                mem,
                &end(p.v1),
                &end(p.v2),
                self.damping,
                &mut o,
            );
            diverged |= bond::diverged(strain, self.max_strain);
            out[p.out[0] as usize] = o.lane(0);
            out[p.out[1] as usize] = o.lane(1);
        }
        diverged
    }
}

/// Run `steps` steps of one phase field (already validated), with the widest instruction set
/// this CPU offers (AVX2 on x86-64 when present, else the baseline). Both give bit-identical
/// outcomes: the same source, the same IEEE operations, no fused multiply-add.
pub fn run(topo: &Topology, s: &SimSettings, steps: u64, phases: &[f64]) -> SimOutcome {
    run_observed(topo, s, steps, phases, &mut |_: &StepView<'_>| {})
}

/// [`run`], calling `observe` after every step. The plain [`run`] passes a closure that does
/// nothing: the loop is monomorphised per observer, so that one compiles to the unobserved loop.
pub fn run_observed<O: FnMut(&StepView<'_>)>(
    topo: &Topology,
    s: &SimSettings,
    steps: u64,
    phases: &[f64],
    observe: &mut O,
) -> SimOutcome {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: `run_avx2` only requires the CPU to support AVX2, which was just detected.
        #[allow(unsafe_code)]
        return unsafe { run_avx2(topo, s, steps, phases, observe) };
    }
    run_steps(topo, s, steps, phases, observe)
}

/// [`run`] compiled for the target's baseline instruction set only (SSE2 on x86-64).
pub fn run_baseline(topo: &Topology, s: &SimSettings, steps: u64, phases: &[f64]) -> SimOutcome {
    run_steps(topo, s, steps, phases, &mut |_: &StepView<'_>| {})
}

/// [`run`] compiled a second time with AVX2 (VEX encoding, three-operand forms). FMA stays
/// off: it would round differently from the baseline.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<O: FnMut(&StepView<'_>)>(
    topo: &Topology,
    s: &SimSettings,
    steps: u64,
    phases: &[f64],
    observe: &mut O,
) -> SimOutcome {
    run_steps(topo, s, steps, phases, observe)
}

/// The body of [`run`]; inlined into each instruction-set variant together with everything
/// the step loop calls.
#[inline(always)]
fn run_steps<O: FnMut(&StepView<'_>)>(
    topo: &Topology,
    s: &SimSettings,
    steps: u64,
    phases: &[f64],
    observe: &mut O,
) -> SimOutcome {
    let act = Actuation::new(s);
    let phase = stored_phases(topo, &act, phases);
    let prenatal = prenatals(topo, &act);
    let mut st = VoxelState::<f64>::start(topo);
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
    let rule = ContactRule::of(s);
    let dt = topo.dt;
    let mut dt_prev = 0.0; // the reference's `dt` member is 0 until the first Integrate
    let mut t = 0.0f64;
    let mut accumulator = REBUILD_ACCUMULATOR_START;
    let mut max_vel = 0.0f64;
    let mut pairs_min_max = [usize::MAX, 0];
    let mut rebuilds = 0usize;
    // Room for every trace entry up front, so that no step allocates.
    let entries = (steps as f64 * dt / s.trace_interval_s).ceil() + 1.0;
    let mut trace: Vec<TraceEntry> = Vec::with_capacity(entries.min(steps as f64) as usize);
    let general = needs_general_voxel_pass(topo, s);
    let tip_before = tip_position(topo, s.tip, |v| st.pos[v]);
    let face_before = face_mean_z(topo, &st.pos);
    let mut diverged = false;
    let mut done = 0u64;

    for step in 1..=steps {
        // 1. Collision list.
        if s.self_collision {
            accumulator += (max_vel * dt_prev / topo.voxel_size).abs();
            if accumulator > (s.collision_horizon - 1.0) / 2.0 {
                contacts.rebuild_at(step, topo, rule, &st.pos, &st.scale);
                accumulator = 0.0;
                rebuilds += 1;
                pairs_min_max[0] = pairs_min_max[0].min(contacts.pairs.len());
                pairs_min_max[1] = pairs_min_max[1].max(contacts.pairs.len());
            }
        }
        // 3. Permanent bonds, then the divergence check.
        let pass = BondPass {
            coeffs: &pair_coeffs,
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
            contacts.compute_forces(
                s.contact_model,
                |v| st.pos[v],
                |v| st.vel[v],
                |v| st.scale[v],
            );
        }
        // 6. Voxels.
        let pass = VoxelPass {
            topo,
            s,
            act: &act,
            clock: act.clock(t),
            phase: &phase,
            prenatal: &prenatal,
            forces: &forces,
            dt,
        };
        let contact = |v: usize, f: &mut V3| {
            if s.self_collision {
                contacts.add_voxel_force(v, f);
            }
        };
        let max_vel2 = if general {
            pass.run::<true>(&mut st, contact)
        } else {
            pass.run::<false>(&mut st, contact)
        };
        // 7-8. Time, statistics, trace.
        t += dt;
        dt_prev = dt;
        done = step;
        max_vel = max_vel2.sqrt();
        if t > 0.0
            && trace
                .last()
                .is_none_or(|last| last.t_s + s.trace_interval_s <= t)
        {
            trace.push(TraceEntry {
                step,
                t_s: t,
                position_m: tip_position(topo, s.tip, |v| st.pos[v]),
            });
        }
        observe(&StepView {
            step,
            t_s: t,
            positions_m: &st.pos,
            sizes_m: &st.scale,
        });
    }

    let large_angle = large_angle_bonds(topo, &memory);
    finish(
        topo,
        s,
        RunEnd {
            trace,
            pos: &st.pos,
            start: (tip_before, face_before),
            steps: done,
            t_end: t,
            collision: (rebuilds, pairs_min_max),
            large_angle_bonds: large_angle,
            diverged,
        },
    )
}

/// What a run leaves for its outcome (per simulation; the batch engine fills one per lane).
pub(super) struct RunEnd<'a> {
    pub trace: Vec<TraceEntry>,
    /// Voxel positions at the end, in simulation order.
    pub pos: &'a [V3],
    /// The tip position and the free-end face's mean z before the first step.
    pub start: (V3, f64),
    pub steps: u64,
    pub t_end: f64,
    /// Collision list rebuilds, and the smallest and largest list length seen.
    pub collision: (usize, [usize; 2]),
    pub large_angle_bonds: usize,
    pub diverged: bool,
}

/// The outcome of a run from its end state.
pub(super) fn finish(topo: &Topology, s: &SimSettings, end: RunEnd<'_>) -> SimOutcome {
    let (tip_before, face_before) = end.start;
    let (tip_start, tip_final) = match s.tip {
        TipRule::LastVoxel => match (end.trace.first(), end.trace.last()) {
            (Some(a), Some(b)) => (a.position_m, b.position_m),
            _ => (tip_before, tip_before),
        },
        TipRule::FreeEndFaceMean => (tip_before, tip_position(topo, s.tip, |v| end.pos[v])),
    };
    let face_dz = face_mean_z(topo, end.pos) - face_before;
    let tip_dz = tip_final[2] - tip_start[2];
    let (rebuilds, pairs_min_max) = end.collision;
    SimOutcome {
        tip_dz_m: tip_dz,
        tip_dz_voxels: tip_dz / topo.voxel_size,
        tip_start,
        tip_final,
        free_end_face_mean_dz_m: face_dz,
        trace: end.trace,
        steps: end.steps,
        dt_s: topo.dt,
        t_end_s: end.t_end,
        voxels: topo.len(),
        bonds: topo.bonds.len(),
        fixed_voxels: topo.fixed_count,
        surface_voxels: topo.surface.len(),
        collision_pairs_min_max: if rebuilds == 0 { [0, 0] } else { pairs_min_max },
        collision_rebuilds: rebuilds,
        large_angle_bonds: end.large_angle_bonds,
        diverged: end.diverged,
        profile: s.profile,
    }
}

/// Per voxel in simulation order, its phase offset as the voxel stores it.
pub(super) fn stored_phases(topo: &Topology, act: &Actuation, phases: &[f64]) -> Vec<f64> {
    (0..topo.len())
        .map(|v| act.stored_phase(phases[topo.lattice_index[v]]))
        .collect()
}

/// Per voxel, [`Actuation::prenatal`] of its nominal size.
pub(super) fn prenatals(topo: &Topology, act: &Actuation) -> Vec<f64> {
    topo.nominal_size.iter().map(|&l| act.prenatal(l)).collect()
}

/// True if some voxel needs more than the paper's voxel step: gravity, drag, a floor, external
/// loads, or a partly fixed voxel.
pub(super) fn needs_general_voxel_pass(topo: &Topology, s: &SimSettings) -> bool {
    let zero = [0.0; 3];
    s.gravity
        || s.fluid_drag_n_s_m > 0.0
        || s.floor
        || topo.ext_force.iter().any(|f| *f != zero)
        || topo.ext_torque.iter().any(|m| *m != zero)
        || topo.dof_fixed.iter().any(|&d| d != 0 && d != 63)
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

impl<L: Lane> VoxelPass<'_, L> {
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
        let dof_fixed = &topo.dof_fixed[..n];
        let nominal_pos = &topo.nominal_pos[..n];
        let slow_lin = &topo.slow_lin[..n];
        let gather_slots = &topo.gather_slots[..n];
        let mass_inv = &topo.mass_inv[..n];
        let inertia_inv = &topo.inertia_inv[..n];
        let ang_mom_fact = &topo.ang_mom_fact[..n];
        let (cte, nominal_size) = (&topo.cte[..n], &topo.nominal_size[..n]);
        let (phase, prenatal) = (&self.phase[..n], &self.prenatal[..n]);
        let zs = c(-s.slow_damping_z);
        let zero = [c(0.0); 3];
        let dt_l = c(dt);
        let mut max_vel2 = c(0.0);
        for v in 0..n {
            let fixed = dof_fixed[v];
            if fixed == 63 {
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
                if GENERAL {
                    self.general_forces(v, u, scale[v], pos[v], &mut f);
                }

                // Translation.
                let p = lin_mom[v];
                let mut p = [p[0] + f[0] * dt_l, p[1] + f[1] * dt_l, p[2] + f[2] * dt_l];
                let k = c(dt * mass_inv[v]);
                let x = pos[v];
                let mut x = [x[0] + p[0] * k, x[1] + p[1] * k, x[2] + p[2] * k];
                if GENERAL {
                    for a in 0..3 {
                        if fixed & (1 << a) != 0 {
                            x[a] = c(nominal_pos[v][a]);
                            p[a] = c(0.0);
                        }
                    }
                }
                pos[v] = x;
                lin_mom[v] = p;

                // Rotation.
                if GENERAL {
                    let torque = topo.ext_torque[v].map(c);
                    m = [m[0] + torque[0], m[1] + torque[1], m[2] + torque[2]];
                    for (a, component) in m.iter_mut().enumerate() {
                        if fixed & (8 << a) != 0 {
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
                if GENERAL && fixed & 56 == 56 {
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

    /// Gravity, external force, drag and floor contact on free voxel `v` (velocity `u`, size
    /// `scale`, position `pos`).
    #[inline(always)]
    fn general_forces(&self, v: usize, u: V3<L>, scale: L, pos: V3<L>, f: &mut V3<L>) {
        let (topo, s) = (self.topo, self.s);
        let c = L::splat;
        if s.gravity {
            f[2] = f[2] + c(topo.mass[v] * s.grav_acc_m_s2);
        }
        let ext = topo.ext_force[v].map(c);
        *f = [f[0] + ext[0], f[1] + ext[1], f[2] + ext[2]];
        if s.fluid_drag_n_s_m > 0.0 {
            let d = c(s.fluid_drag_n_s_m);
            *f = [f[0] - d * u[0], f[1] - d * u[1], f[2] - d * u[2]];
        }
        if s.floor {
            let penetration = c(0.5) * scale - pos[2];
            let stiffness = c(2.0 * topo.e_mod[v] * topo.nominal_size[v]);
            let pushed = f[2] + stiffness * penetration;
            let damped = pushed - c(s.col_damping_z * topo.slow_lin[v]) * u[2];
            f[2] = L::select(penetration.gt(c(0.0)), damped, f[2]);
        }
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

/// The tip's position under `rule`, from voxel positions by voxel index.
pub(super) fn tip_position(topo: &Topology, rule: TipRule, pos: impl Fn(usize) -> V3) -> V3 {
    match rule {
        TipRule::LastVoxel => pos(topo.len() - 1),
        TipRule::FreeEndFaceMean => {
            let mut sum = [0.0; 3];
            for &v in &topo.free_end_face {
                let p = pos(v as usize);
                sum = [sum[0] + p[0], sum[1] + p[1], sum[2] + p[2]];
            }
            let k = topo.free_end_face.len() as f64;
            [sum[0] / k, sum[1] / k, sum[2] / k]
        }
    }
}

pub(super) fn face_mean_z(topo: &Topology, pos: &[V3]) -> f64 {
    let sum: f64 = topo.free_end_face.iter().map(|&v| pos[v as usize][2]).sum();
    sum / topo.free_end_face.len() as f64
}
