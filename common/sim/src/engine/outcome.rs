//! What a simulation reports.

use serde::{Deserialize, Serialize};

use crate::settings::Profile;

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
    /// Bonds in large-angle mode at the end.
    pub large_angle_bonds: usize,
    /// True if a bond strain exceeded `max_strain` (or became non-finite): the run stopped there
    /// and its displacement must not be used as a fitness.
    pub diverged: bool,
    /// The profile the settings came from.
    pub profile: Profile,
}
