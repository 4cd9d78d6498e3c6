//! The batch engine: several phase fields of one morphology simulated in lock step, one per SIMD
//! lane ([`Pack`]: four lanes of [`F64x4`] where the CPU has AVX2, two of [`F64x2`] elsewhere, and
//! eight of [`F64x8`] with AVX-512F when asked for; [`BatchPath`]).
//!
//! Every lane runs the operations of the single run ([`step`](super::step)) in the same order:
//! the bond kernel and the voxel pass are the same generic source, instantiated for a pack
//! instead of a number, and a pack operation is the IEEE operation of each lane (no fused
//! multiply-add). Where the single run branches on its state, the lanes select. So each lane's
//! outcome is bit-identical to [`step::run`](super::step::run) on its field alone.
//!
//! What is per lane beyond the packed state: the collision list (rebuilt on the lane's own
//! displacement rule, its forces computed from the lane's positions and added to the lane's
//! voxel forces in pair order), the trace, and divergence. A lane that diverges gets its outcome
//! at that step, as the single run would stop there; the others go on, and the batch stops when
//! every lane has.

use crate::engine::actuation::Actuation;
use crate::engine::bond::{self, BondCoeffs, BondMemory, BondOutput, End};
use crate::engine::collision::{ContactRule, Contacts};
use crate::engine::lanes::{F64x2, F64x4, F64x8, Pack};
use crate::engine::math::{Trig, V3};
use crate::engine::outcome::{face_mean_z, finish, tip_position, RunEnd, SimOutcome};
use crate::engine::time_loop::{contact_rule, max_sizes, time_loop, Phases, Run, Track};
use crate::engine::topology::Topology;
use crate::engine::voxels::{stored_phases, VoxelState};
use crate::settings::SimSettings;

/// An instruction set the batch engine runs on, with its number of lanes. Every path gives the
/// same bits; they differ only in how many fields share one instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BatchPath {
    /// The target's baseline instruction set: two lanes ([`F64x2`], SSE2 on x86-64).
    Baseline,
    /// Four lanes of an AVX register ([`F64x4`], x86-64 with AVX2).
    Avx2,
    /// Eight lanes of an AVX-512 register ([`F64x8`], x86-64 with AVX-512F).
    Avx512,
}

impl BatchPath {
    /// Every path, narrowest first.
    pub const ALL: [BatchPath; 3] = [BatchPath::Baseline, BatchPath::Avx2, BatchPath::Avx512];

    /// Fields simulated at once.
    pub fn lanes(self) -> usize {
        match self {
            BatchPath::Baseline => F64x2::LANES,
            BatchPath::Avx2 => F64x4::LANES,
            BatchPath::Avx512 => F64x8::LANES,
        }
    }

    /// The name the bench command and the tests print.
    pub fn name(self) -> &'static str {
        match self {
            BatchPath::Baseline => "baseline",
            BatchPath::Avx2 => "avx2",
            BatchPath::Avx512 => "avx512",
        }
    }

    /// True if this CPU can run the path.
    pub fn is_available(self) -> bool {
        match self {
            BatchPath::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            BatchPath::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            BatchPath::Avx512 => std::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this CPU can run, narrowest first.
    pub fn available() -> Vec<BatchPath> {
        BatchPath::ALL
            .into_iter()
            .filter(|p| p.is_available())
            .collect()
    }

    /// The path [`run`] takes on this CPU: AVX2 where it has it, else the baseline. The AVX-512
    /// path is there to be chosen ([`run_on`]): on this project's machine its eight lanes were
    /// no faster per simulation than AVX2's four, and slower where many voxels touch
    /// (BENCHMARKS.md).
    pub fn default_for_cpu() -> BatchPath {
        if BatchPath::Avx2.is_available() {
            BatchPath::Avx2
        } else {
            BatchPath::Baseline
        }
    }
}

/// Lanes of the batches [`run`] runs on this CPU: 4 with AVX2 (x86-64), else 2.
pub fn lanes() -> usize {
    BatchPath::default_for_cpu().lanes()
}

/// Simulate every field (each already validated) for `steps` steps, [`lanes`] at a time with
/// this CPU's default path ([`BatchPath::default_for_cpu`]); outcomes in field order.
pub fn run(topo: &Topology, s: &SimSettings, steps: u64, fields: &[&[f64]]) -> Vec<SimOutcome> {
    run_on(BatchPath::default_for_cpu(), topo, s, steps, fields)
}

/// [`run`] on `path`, which must be available on this CPU ([`BatchPath::is_available`]; an
/// unavailable path runs the baseline, which gives the same bits).
pub fn run_on(
    path: BatchPath,
    topo: &Topology,
    s: &SimSettings,
    steps: u64,
    fields: &[&[f64]],
) -> Vec<SimOutcome> {
    // One batch of at most `path.lanes()` fields; unsafe to call on a CPU without the path's
    // instruction set.
    type Batch = unsafe fn(&Topology, &SimSettings, u64, &[&[f64]]) -> Vec<SimOutcome>;
    let batch: Batch = match path {
        #[cfg(target_arch = "x86_64")]
        BatchPath::Avx2 if path.is_available() => run_avx2,
        #[cfg(target_arch = "x86_64")]
        BatchPath::Avx512 if path.is_available() => run_avx512,
        _ => run_lanes::<F64x2>,
    };
    let lanes = if path.is_available() {
        path.lanes()
    } else {
        F64x2::LANES
    };
    fields
        .chunks(lanes)
        // SAFETY: `batch` needs only the instruction set of `path`, just detected, or none.
        .flat_map(|chunk| {
            #[allow(unsafe_code)]
            unsafe {
                batch(topo, s, steps, chunk)
            }
        })
        .collect()
}

/// Up to four fields in the lanes of an [`F64x4`], compiled with AVX2 (no FMA: it would round
/// differently from the single run).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2(topo: &Topology, s: &SimSettings, steps: u64, fields: &[&[f64]]) -> Vec<SimOutcome> {
    run_lanes::<F64x4>(topo, s, steps, fields)
}

/// Up to eight fields in the lanes of an [`F64x8`], compiled with AVX-512F. The compiler does
/// not contract a multiply and an add into an FMA on its own, so the bits are those of the
/// other paths.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn run_avx512(topo: &Topology, s: &SimSettings, steps: u64, fields: &[&[f64]]) -> Vec<SimOutcome> {
    run_lanes::<F64x8>(topo, s, steps, fields)
}

/// What is kept per lane besides the packed state.
struct LaneState {
    track: Track,
    /// The outcome once the lane has diverged.
    outcome: Option<SimOutcome>,
}

/// Lane `l` of a packed vector.
#[inline(always)]
fn lane3<P: Pack>(v: V3<P>, l: usize) -> V3 {
    [v[0].lane(l), v[1].lane(l), v[2].lane(l)]
}

/// 1 to `P::LANES` fields in the lanes of `P`; lanes past the last field repeat it and are
/// dropped from the result.
#[inline(always)]
fn run_lanes<P: Pack + 'static>(
    topo: &Topology,
    s: &SimSettings,
    steps: u64,
    fields: &[&[f64]],
) -> Vec<SimOutcome> {
    let live = fields.len().min(P::LANES);
    if live == 0 {
        return Vec::new();
    }
    let n = topo.len();
    let act = Actuation::new(s);
    let stored: Vec<Vec<f64>> = (0..P::LANES)
        .map(|l| stored_phases(topo, &act, fields[l.min(live - 1)]))
        .collect();
    let phase: Vec<P> = (0..n).map(|v| P::from_fn(|l| stored[l][v])).collect();
    // One more output than bonds: the zero that empty slots gather (`Bonds::gather_slots`).
    let mut run = Run::new(
        topo,
        s,
        &act,
        phase,
        take_forces::<P>(topo.bonds().len() + 1),
    );
    let max_size = max_sizes(topo, &act);
    let rule = contact_rule(topo, s, &max_size);
    let mut batch = Batch {
        topo,
        s,
        coeffs: topo
            .bonds()
            .kinds()
            .iter()
            .map(|c| {
                BondCoeffs::splat(&BondCoeffs::new(
                    c,
                    s.bond_damping_z,
                    topo.dt(),
                    Trig::of(s),
                ))
            })
            .collect(),
        memory: vec![BondMemory::<P>::start(); topo.bonds().len()],
        rule,
        rest: Contacts::rest_list(topo, rule, topo.voxels().nominal_pos()),
        lanes: (0..live)
            .map(|_| LaneState {
                track: Track::new(topo, s, steps),
                outcome: None,
            })
            .collect(),
        lane_pos: vec![[0.0; 3]; n],
        lane_scale: vec![0.0; n],
        // Every lane starts from the rest positions.
        ends: Ends {
            topo,
            s,
            start: (
                tip_position(topo, s.tip, |v| topo.voxels().nominal_pos()[v]),
                face_mean_z(topo, topo.voxels().nominal_pos()),
            ),
        },
        running: (1 << live) - 1,
        touch: vec![0u8; n],
    };
    let (done, t) = time_loop(&mut run, &mut batch, steps);
    let Batch {
        mut lanes,
        ends,
        memory,
        ..
    } = batch;
    let outcomes = lanes
        .iter_mut()
        .enumerate()
        .map(|(l, ls)| match ls.outcome.take() {
            Some(outcome) => outcome,
            None => ends.outcome(ls, l, &run.st, &memory, (done, t, false)),
        })
        .collect();
    give_back_forces(run.forces);
    outcomes
}

/// The batch's own phases: its bonds one field per lane, a collision list and a trace per
/// lane, and the lanes that still run.
struct Batch<'a, P: Pack> {
    topo: &'a Topology,
    s: &'a SimSettings,
    /// Coefficient packs by bond kind.
    coeffs: Vec<BondCoeffs<P>>,
    /// Per bond.
    memory: Vec<BondMemory<P>>,
    rule: ContactRule<'a>,
    /// The list every lane starts from ([`Contacts::rest_list`]).
    rest: Option<std::borrow::Cow<'a, Contacts>>,
    lanes: Vec<LaneState>,
    /// Scratch copies of one lane's positions and sizes for a rebuild of its collision list.
    lane_pos: Vec<V3>,
    lane_scale: Vec<f64>,
    ends: Ends<'a>,
    /// Bit l set while lane l runs.
    running: u32,
    /// Per voxel, bit l set where lane l's collision list has contacts on it (kept with the
    /// lists, so that the voxel pass tests one byte per voxel).
    touch: Vec<u8>,
}

impl<P: Pack> Phases<P> for Batch<'_, P> {
    /// Lane by lane. A rebuild after step 1 reads a copy of the lane's positions and sizes; the
    /// forces read the lane in place.
    #[inline(always)]
    fn contacts(&mut self, step: u64, dt_prev: f64, st: &VoxelState<P>) {
        let (topo, s) = (self.topo, self.s);
        if !s.self_collision {
            return;
        }
        for (l, ls) in self.lanes.iter_mut().enumerate() {
            if self.running & (1 << l) == 0 {
                continue;
            }
            let track = &mut ls.track;
            if track.rebuild_due(topo, s, dt_prev) {
                if let Some(rest) = self.rest.as_deref().filter(|_| step == 1) {
                    track.contacts.clone_from(rest);
                } else {
                    for v in 0..topo.len() {
                        self.lane_pos[v] = lane3(st.pos[v], l);
                        self.lane_scale[v] = st.scale[v].lane(l);
                    }
                    track
                        .contacts
                        .rebuild(topo, self.rule, &self.lane_pos, &self.lane_scale);
                }
                track.rebuilt();
                let bit = 1u8 << l;
                let starts = track.contacts.voxel_start.windows(2);
                for (t, w) in self.touch.iter_mut().zip(starts) {
                    *t = if w[0] != w[1] { *t | bit } else { *t & !bit };
                }
            }
            track.count_pairs();
            track.contacts.compute_forces(
                s.contact_model,
                |v| lane3(st.pos[v], l),
                |v| lane3(st.vel[v], l),
                |v| st.scale[v].lane(l),
            );
        }
    }

    /// The divergence check per lane: a lane that diverged gets its outcome here.
    #[inline(always)]
    fn bonds(
        &mut self,
        st: &VoxelState<P>,
        forces: &mut [BondOutput<P>],
        damping: bool,
        (done, t): (u64, f64),
    ) -> bool {
        let pass = BondPass {
            topo: self.topo,
            coeffs: &self.coeffs,
            st,
            damping,
            max_strain: self.s.max_strain,
        };
        let diverged = P::or(
            P::or(
                pass.run::<0>(&mut self.memory, forces),
                pass.run::<1>(&mut self.memory, forces),
            ),
            pass.run::<2>(&mut self.memory, forces),
        );
        let stopped = P::mask_bits(diverged) & self.running;
        for (l, ls) in self.lanes.iter_mut().enumerate() {
            if stopped & (1 << l) != 0 {
                ls.outcome = Some(self.ends.outcome(ls, l, st, &self.memory, (done, t, true)));
            }
        }
        self.running &= !stopped;
        self.running == 0
    }

    /// The test inline, the rare work out of line (so the voxel pass keeps its registers).
    #[inline(always)]
    fn add_contacts(&self, v: usize, f: &mut V3<P>) {
        let bits = u32::from(self.touch[v]) & self.running;
        if bits != 0 {
            add_contacts(&self.lanes, bits, v, f);
        }
    }

    #[inline(always)]
    fn stepped(&mut self, step: u64, t: f64, trace: bool, st: &VoxelState<P>, max_vel2: P) {
        for (l, ls) in self.lanes.iter_mut().enumerate() {
            if self.running & (1 << l) == 0 {
                continue;
            }
            ls.track.max_vel = max_vel2.lane(l).sqrt();
            if trace {
                let tip = tip_position(self.topo, self.s.tip, |v| lane3(st.pos[v], l));
                ls.track.trace_tip(step, t, tip);
            }
        }
    }
}

thread_local! {
    /// The last batch's bond outputs on this thread, for the next batch to reuse.
    static SCRATCH: std::cell::Cell<Option<Box<dyn std::any::Any>>> = const {
        std::cell::Cell::new(None)
    };
}

/// The bond-output buffer of a batch, of `len` outputs whose last is zero, reused from the
/// thread's previous batch of the same pack type ([`give_back_forces`]): a batch writes every
/// bond's output before the voxel pass reads it, so only the last entry (the zero of empty slots)
/// needs a value, and a buffer of a megabyte is not cleared for every four simulations.
fn take_forces<P: Pack + 'static>(len: usize) -> Vec<BondOutput<P>> {
    let reused = SCRATCH
        .take()
        .and_then(|b| b.downcast::<Vec<BondOutput<P>>>().ok());
    let mut forces = reused.map(|b| *b).unwrap_or_default();
    forces.resize(len, BondOutput::default());
    forces[len - 1] = BondOutput::default();
    forces
}

/// Keep `forces` for the thread's next batch ([`take_forces`]).
fn give_back_forces<P: Pack + 'static>(forces: Vec<BondOutput<P>>) {
    SCRATCH.set(Some(Box::new(forces)));
}

/// What the bond pass reads: the world, the coefficient packs by bond kind, the voxel state.
struct BondPass<'a, P: Pack> {
    topo: &'a Topology,
    coeffs: &'a [BondCoeffs<P>],
    st: &'a VoxelState<P>,
    /// False in step 1 (see [`bond::update`]).
    damping: bool,
    max_strain: f64,
}

impl<P: Pack> BondPass<'_, P> {
    /// Update the bonds along axis `Axis::ALL[A]` (one loop per axis, so that the axis is a
    /// constant in it); the lanes where one of them diverged.
    #[inline(always)]
    fn run<const A: usize>(&self, memory: &mut [BondMemory<P>], forces: &mut [BondOutput<P>]) -> P {
        let range = self.topo.bonds().axis_range(A);
        let bonds = &self.topo.bonds().list()[range.clone()];
        let (memory, forces) = (&mut memory[range.clone()], &mut forces[range]);
        // Slices of one length: one bounds check per voxel index.
        let n = self.topo.len();
        let (pos, orient, scale) = (&self.st.pos[..n], &self.st.orient[..n], &self.st.scale[..n]);
        let end = |v: u32| {
            let v = v as usize;
            End {
                pos: pos[v],
                q: orient[v],
                scale: scale[v],
            }
        };
        let mut diverged = P::splat_mask(false);
        for ((b, mem), out) in bonds.iter().zip(memory).zip(forces) {
            let k = &self.coeffs[b.kind as usize];
            let (e1, e2) = (end(b.v1), end(b.v2));
            let strain = bond::update::<P, A>(k, mem, &e1, &e2, self.damping, out);
            diverged = P::or(diverged, bond::diverged_lanes(strain, self.max_strain));
        }
        diverged
    }
}

/// Add to `f` the contact forces on voxel `v` of every lane whose bit is set in `lanes_bits`, in
/// each lane's pair order.
#[inline(never)]
fn add_contacts<P: Pack>(lanes: &[LaneState], lanes_bits: u32, v: usize, f: &mut V3<P>) {
    for (l, ls) in lanes.iter().enumerate() {
        if lanes_bits & (1 << l) != 0 {
            let mut total = lane3(*f, l);
            ls.track.contacts.add_voxel_force(v, &mut total);
            *f = [0, 1, 2].map(|a| f[a].with_lane(l, total[a]));
        }
    }
}

/// What every lane's outcome shares: the world and the start of the run.
struct Ends<'a> {
    topo: &'a Topology,
    s: &'a SimSettings,
    /// The tip position and the free-end face's mean z before the first step.
    start: (V3, f64),
}

impl Ends<'_> {
    /// Lane `l`'s outcome from the packed state; `(steps, t, diverged)` of its end.
    fn outcome<P: Pack>(
        &self,
        ls: &mut LaneState,
        l: usize,
        st: &VoxelState<P>,
        memory: &[BondMemory<P>],
        (steps, t_end, diverged): (u64, f64, bool),
    ) -> SimOutcome {
        let pos: Vec<V3> = st.pos.iter().map(|&p| lane3(p, l)).collect();
        let large_angle_bonds = memory
            .iter()
            .filter(|m| P::mask_bits(m.small_angle) & (1 << l) == 0)
            .count();
        finish(
            self.topo,
            self.s,
            RunEnd {
                trace: std::mem::take(&mut ls.track.trace),
                pos: &pos,
                start: self.start,
                steps,
                t_end,
                collision: ls.track.collision(),
                pair_steps: ls.track.pair_steps(),
                large_angle_bonds,
                diverged,
            },
        )
    }
}
