//! The time loop (`CVX_Sim::TimeStep` / `Integrate`) in its one order: collision lists and
//! contact forces, the permanent bonds (then the divergence check), the voxels' symplectic Euler
//! step, then time, statistics and trace. The single run ([`step`](super::step)) and the batch
//! ([`batch`](super::batch)) differ only in the phases of [`Phases`] (bonds two at a time or one
//! field per lane, one collision list or one per lane); the order, the clock and the voxel pass
//! are this module's, for both.

use crate::engine::actuation::Actuation;
use crate::engine::bond::BondOutput;
use crate::engine::collision::{ContactRule, Contacts, REBUILD_ACCUMULATOR_START};
use crate::engine::lanes::Lane;
use crate::engine::math::V3;
use crate::engine::outcome::TraceEntry;
use crate::engine::topology::Topology;
use crate::engine::voxels::{needs_general_voxel_pass, prenatals, VoxelPass, VoxelState};
use crate::settings::SimSettings;

/// What both engines keep per run, in numbers (`L = f64`) or packs of lanes.
pub(super) struct Run<'a, L: Lane> {
    pub topo: &'a Topology,
    pub s: &'a SimSettings,
    pub act: &'a Actuation,
    /// Per voxel, its stored phase offset ([`super::voxels::stored_phases`]).
    pub phase: Vec<L>,
    /// Per voxel, [`Actuation::prenatal`] of its nominal size.
    pub prenatal: Vec<f64>,
    pub st: VoxelState<L>,
    /// Bond outputs by bond index, then the always-zero output of empty slots (and whatever
    /// scratch outputs the engine's bond pass needs after it).
    pub forces: Vec<BondOutput<L>>,
    /// Whether the voxel pass needs its general branches ([`needs_general_voxel_pass`]).
    general: bool,
}

impl<'a, L: Lane> Run<'a, L> {
    /// Every voxel at rest, with these stored phases and bond outputs.
    pub fn new(
        topo: &'a Topology,
        s: &'a SimSettings,
        act: &'a Actuation,
        phase: Vec<L>,
        forces: Vec<BondOutput<L>>,
    ) -> Self {
        Run {
            topo,
            s,
            act,
            phase,
            prenatal: prenatals(topo, act),
            st: VoxelState::start(topo),
            forces,
            general: needs_general_voxel_pass(topo, s),
        }
    }
}

/// Per voxel, the largest size it reaches in a run ([`Actuation::max_size`]), for the contact
/// rule's reach ([`contact_rule`]).
pub(super) fn max_sizes(topo: &Topology, act: &Actuation) -> Vec<f64> {
    (topo.voxels().cte().iter().zip(topo.voxels().nominal_size()))
        .map(|(&cte, &nominal)| act.max_size(cte, nominal))
        .collect()
}

/// The contact rule of a run on `topo`: the settings' rule with the physical model's reach for
/// voxels of sizes up to `max_size` ([`max_sizes`], [`ContactRule::with_reach`]).
pub(super) fn contact_rule<'a>(
    topo: &Topology,
    s: &SimSettings,
    max_size: &'a [f64],
) -> ContactRule<'a> {
    ContactRule::with_reach(s, max_size, topo.voxel_size())
}

/// What one simulation keeps besides its voxel state (per lane in the batch engine): its
/// collision list with the rebuild rule's accumulator and statistics, and its tip trace.
pub(super) struct Track {
    pub contacts: Contacts,
    accumulator: f64,
    /// The largest voxel speed of the last step.
    pub max_vel: f64,
    /// The smallest and largest collision list length seen.
    pairs_min_max: [usize; 2],
    rebuilds: usize,
    /// Listed and computed contact pairs summed over the steps.
    pair_steps: [u64; 2],
    pub trace: Vec<TraceEntry>,
}

impl Track {
    /// Before the first of `steps` steps, with room for every trace entry (no step allocates).
    pub fn new(topo: &Topology, s: &SimSettings, steps: u64) -> Track {
        let entries = (steps as f64 * topo.dt() / s.trace_interval_s).ceil() + 1.0;
        Track {
            contacts: Contacts::default(),
            accumulator: REBUILD_ACCUMULATOR_START,
            max_vel: 0.0,
            pairs_min_max: [usize::MAX, 0],
            rebuilds: 0,
            pair_steps: [0; 2],
            trace: Vec::with_capacity(entries.min(steps as f64) as usize),
        }
    }

    /// Adds the last step's largest displacement (in voxel lengths) to the rebuild rule's
    /// accumulator; true if the collision list is due for a rebuild.
    #[inline(always)]
    pub fn rebuild_due(&mut self, topo: &Topology, s: &SimSettings, dt_prev: f64) -> bool {
        self.accumulator += (self.max_vel * dt_prev / topo.voxel_size()).abs();
        self.accumulator > (s.collision_horizon - 1.0) / 2.0
    }

    /// Counts the rebuild of `contacts` just made.
    pub fn rebuilt(&mut self) {
        self.accumulator = 0.0;
        self.rebuilds += 1;
        let len = self.contacts.listed();
        self.pairs_min_max = [
            self.pairs_min_max[0].min(len),
            self.pairs_min_max[1].max(len),
        ];
    }

    /// Counts the pairs of the list a step computes the contact forces of.
    #[inline(always)]
    pub fn count_pairs(&mut self) {
        self.pair_steps[0] += self.contacts.listed() as u64;
        self.pair_steps[1] += self.contacts.pairs.len() as u64;
    }

    /// Listed and computed contact pairs summed over the steps so far
    /// ([`super::outcome::RunEnd::pair_steps`]).
    pub fn pair_steps(&self) -> [u64; 2] {
        self.pair_steps
    }

    /// Adds the tip position after step `step` (time `t`) to the trace.
    pub fn trace_tip(&mut self, step: u64, t: f64, position_m: V3) {
        self.trace.push(TraceEntry {
            step,
            t_s: t,
            position_m,
        });
    }

    /// Collision list rebuilds, and the smallest and largest list length seen
    /// ([`super::outcome::RunEnd::collision`]).
    pub fn collision(&self) -> (usize, [usize; 2]) {
        (self.rebuilds, self.pairs_min_max)
    }
}

/// The phases of a step that the engines implement each in their own way.
pub(super) trait Phases<L: Lane> {
    /// 1 and 4: the collision lists where due (the rebuild rule reads the previous step's time
    /// step `dt_prev`, 0 before the first step), then the contact forces, from the state before
    /// the step (the bond pass does not change what they read).
    fn contacts(&mut self, step: u64, dt_prev: f64, st: &VoxelState<L>);

    /// 3: the permanent bonds' outputs into `forces` (`damping` is false in step 1, see
    /// [`super::bond::update`]); true if the run ends here, because it (every lane) diverged.
    /// `at` is `(done, t)`: the last step completed and the time after it.
    fn bonds(
        &mut self,
        st: &VoxelState<L>,
        forces: &mut [BondOutput<L>],
        damping: bool,
        at: (u64, f64),
    ) -> bool;

    /// Adds the contact forces on voxel `v` to `f`, in pair order (during the voxel pass).
    fn add_contacts(&self, v: usize, f: &mut V3<L>);

    /// 7–8: statistics after step `step`, which ended at time `t`, and a trace entry where
    /// `trace` says (the trace's schedule, one clock for every lane); `max_vel2` is the largest
    /// squared voxel speed.
    fn stepped(&mut self, step: u64, t: f64, trace: bool, st: &VoxelState<L>, max_vel2: L);
}

/// Run up to `steps` steps; the last step completed and the time after it.
#[inline(always)]
pub(super) fn time_loop<L: Lane, P: Phases<L>>(
    run: &mut Run<'_, L>,
    phases: &mut P,
    steps: u64,
) -> (u64, f64) {
    let dt = run.topo.dt();
    let mut dt_prev = 0.0; // the reference's `dt` member is 0 until the first Integrate
    let mut t = 0.0f64;
    let mut done = 0u64;
    let mut last_trace_t: Option<f64> = None;
    for step in 1..=steps {
        phases.contacts(step, dt_prev, &run.st);
        // dt_prev is 0 only in step 1, and then dt_prev = dt: the coefficients use dt.
        if phases.bonds(&run.st, &mut run.forces, dt_prev != 0.0, (done, t)) {
            break;
        }
        // 6. Voxels.
        let pass = VoxelPass {
            topo: run.topo,
            s: run.s,
            act: run.act,
            clock: run.act.clock(t),
            phase: &run.phase,
            prenatal: &run.prenatal,
            forces: &run.forces,
            dt,
        };
        let contacts = &*phases;
        let contact = |v: usize, f: &mut V3<L>| contacts.add_contacts(v, f);
        let max_vel2 = if run.general {
            pass.run::<true>(&mut run.st, contact)
        } else {
            pass.run::<false>(&mut run.st, contact)
        };
        // 7-8. Time, statistics, trace.
        t += dt;
        dt_prev = dt;
        done = step;
        let trace = t > 0.0 && last_trace_t.is_none_or(|last| last + run.s.trace_interval_s <= t);
        if trace {
            last_trace_t = Some(t);
        }
        phases.stepped(step, t, trace, &run.st, max_vel2);
    }
    (done, t)
}
