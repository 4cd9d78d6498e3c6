//! The single run: one phase field, its bonds two at a time in the lanes of an SSE2 register
//! (bit-identical to one at a time), one collision list, the tip trace and an observer, on the
//! time loop of [`time_loop`](super::time_loop) that the batch engine shares.

use crate::engine::actuation::Actuation;
use crate::engine::bond::{self, BondCoeffs, BondMemory, BondOutput, End};
use crate::engine::collision::{ContactRule, Contacts};
use crate::engine::lanes::F64x2;
use crate::engine::math::{Quat, Trig, V3};
use crate::engine::observe::StepView;
use crate::engine::outcome::{face_mean_z, finish, tip_position, RunEnd, SimOutcome};
use crate::engine::time_loop::{contact_rule, max_sizes, time_loop, Phases, Run, Track};
use crate::engine::topology::{BondPair, Topology};
use crate::engine::voxels::{stored_phases, VoxelState};
use crate::settings::SimSettings;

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
    // Two more outputs than bonds: the zero that empty slots gather (`Bonds::gather_slots`)
    // and the scratch output of padding lanes (`Bonds::scratch_output`).
    let forces = vec![BondOutput::default(); topo.bonds().len() + 2];
    let mut run = Run::new(topo, s, &act, stored_phases(topo, &act, phases), forces);
    let coeffs: Vec<BondCoeffs> = topo
        .bonds()
        .kinds()
        .iter()
        .map(|c| BondCoeffs::new(c, s.bond_damping_z, topo.dt(), Trig::of(s)))
        .collect();
    let max_size = max_sizes(topo, &act);
    let rule = contact_rule(topo, s, &max_size);
    let mut single = Single {
        topo,
        s,
        pair_coeffs: coeffs
            .iter()
            .flat_map(|a| coeffs.iter().map(|b| BondCoeffs::lanes(a, b)))
            .collect(),
        memory: vec![BondMemory::start(); topo.bonds().pairs().len()],
        rule,
        rest: Contacts::rest_list(topo, rule, topo.voxels().nominal_pos()),
        track: Track::new(topo, s, steps),
        diverged: false,
        observe,
    };
    let tip_before = tip_position(topo, s.tip, |v| run.st.pos[v]);
    let face_before = face_mean_z(topo, &run.st.pos);
    let (done, t) = time_loop(&mut run, &mut single, steps);
    finish(
        topo,
        s,
        RunEnd {
            collision: single.track.collision(),
            pair_steps: single.track.pair_steps(),
            trace: single.track.trace,
            pos: &run.st.pos,
            start: (tip_before, face_before),
            steps: done,
            t_end: t,
            large_angle_bonds: large_angle_bonds(topo, &single.memory),
            diverged: single.diverged,
        },
    )
}

/// The single run's own phases: its bonds two at a time, its one collision list, its trace and
/// observer.
struct Single<'a, O> {
    topo: &'a Topology,
    s: &'a SimSettings,
    /// Coefficient packs indexed by [`BondPair::kinds`].
    pair_coeffs: Vec<BondCoeffs<F64x2>>,
    /// Per bond pair (`Bonds::pairs`).
    memory: Vec<BondMemory<F64x2>>,
    rule: ContactRule<'a>,
    /// The list a run starts from ([`Contacts::rest_list`]).
    rest: Option<std::borrow::Cow<'a, Contacts>>,
    track: Track,
    diverged: bool,
    observe: &'a mut O,
}

impl<O: FnMut(&StepView<'_>)> Phases<f64> for Single<'_, O> {
    #[inline(always)]
    fn contacts(&mut self, step: u64, dt_prev: f64, st: &VoxelState) {
        let (topo, s) = (self.topo, self.s);
        if !s.self_collision {
            return;
        }
        let track = &mut self.track;
        if track.rebuild_due(topo, s, dt_prev) {
            track.contacts.rebuild_at(
                step,
                self.rest.as_deref(),
                topo,
                self.rule,
                &st.pos,
                &st.scale,
            );
            track.rebuilt();
        }
        track.count_pairs();
        track.contacts.compute_forces(
            s.contact_model,
            |v| st.pos[v],
            |v| st.vel[v],
            |v| st.scale[v],
        );
    }

    #[inline(always)]
    fn bonds(
        &mut self,
        st: &VoxelState,
        forces: &mut [BondOutput],
        damping: bool,
        _: (u64, f64),
    ) -> bool {
        let pass = BondPass {
            coeffs: &self.pair_coeffs,
            pos: &st.pos,
            orient: &st.orient,
            scale: &st.scale,
            damping,
            max_strain: self.s.max_strain,
        };
        let [x0, y0, z0, end] = self.topo.bonds().pair_axis_start();
        let pairs = self.topo.bonds().pairs();
        let (mem_x, rest) = self.memory.split_at_mut(y0 - x0);
        let (mem_y, mem_z) = rest.split_at_mut(z0 - y0);
        let mut diverged = pass.run::<0>(&pairs[x0..y0], mem_x, forces);
        diverged |= pass.run::<1>(&pairs[y0..z0], mem_y, forces);
        diverged |= pass.run::<2>(&pairs[z0..end], mem_z, forces);
        self.diverged = diverged;
        diverged
    }

    #[inline(always)]
    fn add_contacts(&self, v: usize, f: &mut V3) {
        if self.s.self_collision {
            self.track.contacts.add_voxel_force(v, f);
        }
    }

    #[inline(always)]
    fn stepped(&mut self, step: u64, t: f64, trace: bool, st: &VoxelState, max_vel2: f64) {
        self.track.max_vel = max_vel2.sqrt();
        if trace {
            let tip = tip_position(self.topo, self.s.tip, |v| st.pos[v]);
            self.track.trace_tip(step, t, tip);
        }
        (self.observe)(&StepView {
            step,
            t_s: t,
            positions_m: &st.pos,
            sizes_m: &st.scale,
        });
    }
}

/// Bonds in large-angle mode (padding lanes not counted).
fn large_angle_bonds(topo: &Topology, memory: &[BondMemory<F64x2>]) -> usize {
    let scratch = topo.scratch_output();
    let mut count = 0;
    for (p, m) in topo.bonds().pairs().iter().zip(memory) {
        let small = m.small_angle.mask_lanes();
        count += usize::from(!small[0]);
        count += usize::from(!small[1] && p.out[1] != scratch);
    }
    count
}
