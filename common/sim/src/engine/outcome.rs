//! What a simulation reports.

use serde::{Deserialize, Serialize};

use crate::engine::math::V3;
use crate::engine::topology::Topology;
use crate::settings::{Profile, SimSettings, TipRule};

/// One entry of the tip trace.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceEntry {
    /// The step after which the entry was taken (1-based).
    pub step: u64,
    /// Simulated time after that step, in s.
    pub t_s: f64,
    /// Tip position (see `TipRule`), in m.
    pub position_m: [f64; 3],
}

/// The result of one simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimOutcome {
    /// z displacement of the tip, in m: `tip_final[2] − tip_start[2]`. The fitness.
    pub tip_dz_m: f64,
    /// `tip_dz_m` in voxel lengths.
    pub tip_dz_voxels: f64,
    /// Tip position at the start of the measurement, in m (paper: the first trace entry;
    /// physical: before the first step).
    pub tip_start: [f64; 3],
    /// Tip position at the end of the measurement, in m (paper: the last trace entry;
    /// physical: after the last step).
    pub tip_final: [f64; 3],
    /// Mean z displacement of the free-end face (x = max) from before the first step to after
    /// the last step, in m (a bending measure free of the corner voxel's local swelling).
    pub free_end_face_mean_dz_m: f64,
    /// Tip positions every `trace_interval_s`.
    pub trace: Vec<TraceEntry>,
    /// Steps taken.
    pub steps: u64,
    /// Time step, in s.
    pub dt_s: f64,
    /// Simulated time at the end, in s.
    pub t_end_s: f64,
    /// Number of voxels.
    pub voxels: usize,
    /// Number of permanent bonds.
    pub bonds: usize,
    /// Number of fully fixed voxels.
    pub fixed_voxels: usize,
    /// Number of surface voxels (at least one empty bond slot).
    pub surface_voxels: usize,
    /// Smallest and largest collision-pair count over the list rebuilds ([0, 0] without
    /// self-collision).
    pub collision_pairs_min_max: [usize; 2],
    /// Number of collision-list rebuilds.
    pub collision_rebuilds: usize,
    /// The collision list's length (the candidates the contact rule lists) summed over the
    /// steps: divided by `steps`, the pairs per step.
    #[serde(default)]
    pub collision_pair_steps: u64,
    /// The pairs whose contact forces were computed, summed over the steps: the listed pairs
    /// less those a list leaves out as out of reach (physical contact model).
    #[serde(default)]
    pub contact_pair_steps: u64,
    /// Bonds in large-angle mode at the end.
    pub large_angle_bonds: usize,
    /// True if a bond strain exceeded `max_strain` (or became non-finite): the run stopped there
    /// and its displacement must not be used as a fitness.
    pub diverged: bool,
    /// The profile the settings came from.
    pub profile: Profile,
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
    /// Listed and computed contact pairs summed over the steps ([`SimOutcome::collision_pair_steps`],
    /// [`SimOutcome::contact_pair_steps`]).
    pub pair_steps: [u64; 2],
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
        tip_dz_voxels: tip_dz / topo.voxel_size(),
        tip_start,
        tip_final,
        free_end_face_mean_dz_m: face_dz,
        trace: end.trace,
        steps: end.steps,
        dt_s: topo.dt(),
        t_end_s: end.t_end,
        voxels: topo.len(),
        bonds: topo.bonds().len(),
        fixed_voxels: topo.voxels().fully_fixed_count(),
        surface_voxels: topo.surface_lists().surface().len(),
        collision_pairs_min_max: if rebuilds == 0 { [0, 0] } else { pairs_min_max },
        collision_rebuilds: rebuilds,
        collision_pair_steps: end.pair_steps[0],
        contact_pair_steps: end.pair_steps[1],
        large_angle_bonds: end.large_angle_bonds,
        diverged: end.diverged,
        profile: s.profile,
    }
}

/// The tip's position under `rule`, from voxel positions by voxel index.
pub(super) fn tip_position(topo: &Topology, rule: TipRule, pos: impl Fn(usize) -> V3) -> V3 {
    match rule {
        TipRule::LastVoxel => pos(topo.len() - 1),
        TipRule::FreeEndFaceMean => {
            let mut sum = [0.0; 3];
            for &v in topo.free_end_face() {
                let p = pos(v as usize);
                sum = [sum[0] + p[0], sum[1] + p[1], sum[2] + p[2]];
            }
            let k = topo.free_end_face().len() as f64;
            [sum[0] / k, sum[1] / k, sum[2] / k]
        }
    }
}

pub(super) fn face_mean_z(topo: &Topology, pos: &[V3]) -> f64 {
    let face = topo.free_end_face();
    let sum: f64 = face.iter().map(|&v| pos[v as usize][2]).sum();
    sum / face.len() as f64
}
