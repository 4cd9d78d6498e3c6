//! The voxel engine: [`World`] holds a prepared morphology, [`World::run`] simulates one
//! phase-offset field, [`simulate`] does both at once.
//!
//! One run is single-threaded and deterministic: the same inputs give bit-identical outcomes on
//! any thread. State is stored as arrays per quantity (positions, momenta, orientations, …), bond
//! constants are computed once in [`World::new`], and a step allocates nothing. The bond pass
//! computes two bonds at a time in the two lanes of an SSE2 register (`lanes`, `bond`), with
//! results bit-identical to one bond at a time. The step loop is compiled twice, for the
//! baseline and for AVX2, and a run takes the AVX2 variant when the CPU has it (`step::run`);
//! both give the same bits. [`World::run_batch`] simulates several fields of one world at once,
//! one per SIMD lane (`batch`), each bit-identical to its single run.

mod actuation;
mod batch;
mod bond;
mod collision;
mod lanes;
mod math;
mod observe;
mod outcome;
mod step;
mod surroundings;
mod time_loop;
mod topology;
mod trig;
mod voxels;

pub use batch::BatchPath;
pub use observe::StepView;
pub use outcome::{SimOutcome, TraceEntry};

use crate::error::SimError;
use crate::morphology::Morphology;
use crate::settings::{Horizon, SimSettings};
use topology::Topology;

/// Simulate one morphology with one phase-offset field (one value per lattice cell, x fastest).
///
/// A run that diverges returns `Ok` with `diverged = true`; bad input returns `Err`.
pub fn simulate(
    morphology: &Morphology,
    phase_offsets: &[f64],
    settings: &SimSettings,
) -> Result<SimOutcome, SimError> {
    World::new(morphology, settings)?.run(phase_offsets)
}

/// A morphology prepared for simulation under fixed settings: voxels in simulation order, bonds
/// with their constants, boundary conditions, surface voxels and nearby lists, the time step.
///
/// Immutable and `Sync`: one `World` can run many phase fields, also from several threads.
#[derive(Clone, Debug)]
pub struct World {
    topology: Topology,
    settings: SimSettings,
    cell_count: usize,
    dims: [usize; 3],
    steps: u64,
}

impl World {
    /// Validate the settings and the morphology and prepare the topology.
    pub fn new(morphology: &Morphology, settings: &SimSettings) -> Result<World, SimError> {
        settings.validate()?;
        morphology
            .validate()
            .map_err(|e| SimError::invalid_morphology(&morphology.name, e))?;
        let topology = Topology::new(morphology, settings)?;
        let steps = step_count(settings, topology.dt());
        if steps > settings.max_steps {
            return Err(SimError::TooManySteps {
                needed: steps,
                max: settings.max_steps,
            });
        }
        Ok(World {
            topology,
            settings: settings.clone(),
            cell_count: morphology.cell_count(),
            dims: morphology.dims,
            steps,
        })
    }

    /// The settings this world runs with.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Number of voxels.
    pub fn voxels(&self) -> usize {
        self.topology.len()
    }

    /// Number of permanent bonds.
    pub fn bonds(&self) -> usize {
        self.topology.bonds().len()
    }

    /// The time step, in s.
    pub fn dt_s(&self) -> f64 {
        self.topology.dt()
    }

    /// Number of steps a run takes (unless it diverges).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of lattice cells (the length a phase list must have).
    pub fn cell_count(&self) -> usize {
        self.cell_count
    }

    /// Simulate one phase-offset field (one value per lattice cell, x fastest; values at empty
    /// cells are ignored but must be finite).
    pub fn run(&self, phase_offsets: &[f64]) -> Result<SimOutcome, SimError> {
        self.check_phases(phase_offsets)?;
        Ok(step::run(
            &self.topology,
            &self.settings,
            self.steps,
            phase_offsets,
        ))
    }

    /// [`World::run`], calling `observer` with a read-only [`StepView`] of every voxel after
    /// each step (for pictures and animations). The outcome is bit-identical to `run`'s; the
    /// observer only reads.
    pub fn run_observed(
        &self,
        phase_offsets: &[f64],
        observer: &mut impl FnMut(&StepView<'_>),
    ) -> Result<SimOutcome, SimError> {
        self.check_phases(phase_offsets)?;
        Ok(step::run_observed(
            &self.topology,
            &self.settings,
            self.steps,
            phase_offsets,
            observer,
        ))
    }

    /// The lattice index of each voxel, in simulation order (the order of a [`StepView`]'s
    /// slices).
    pub fn voxel_cells(&self) -> &[usize] {
        self.topology.voxels().lattice_index()
    }

    /// Each voxel's centre at rest, in m, in simulation order.
    pub fn rest_positions_m(&self) -> &[[f64; 3]] {
        self.topology.voxels().nominal_pos()
    }

    /// [`World::run`] on the target's baseline instruction set (SSE2 on x86-64), never the
    /// AVX2 variant that `run` picks when the CPU has it. The outcome is bit-identical to
    /// `run`'s; this is the reference that shows it, and the slower path of `bench` figures.
    pub fn run_baseline(&self, phase_offsets: &[f64]) -> Result<SimOutcome, SimError> {
        self.check_phases(phase_offsets)?;
        Ok(step::run_baseline(
            &self.topology,
            &self.settings,
            self.steps,
            phase_offsets,
        ))
    }

    /// Simulate several phase-offset fields on this world, [`World::batch_lanes`] at a time in
    /// lock step, one field per SIMD lane (the batch engine); results in field order.
    ///
    /// Each outcome is bit-identical to [`World::run`] on its field alone, also for a field whose
    /// run diverges (the other lanes go on). A field that fails validation gets its error and
    /// takes no lane; a last, partial batch runs with its lanes that have fields.
    pub fn run_batch(&self, fields: &[&[f64]]) -> Vec<Result<SimOutcome, SimError>> {
        self.run_batch_with(fields, batch::run)
    }

    /// [`World::run_batch`] on a given instruction set ([`BatchPath`]), `path.lanes()` fields at
    /// a time; bit-identical to `run_batch` on every path. A path this CPU cannot run
    /// ([`BatchPath::is_available`]) runs the baseline.
    pub fn run_batch_on(
        &self,
        path: BatchPath,
        fields: &[&[f64]],
    ) -> Vec<Result<SimOutcome, SimError>> {
        self.run_batch_with(fields, |topo, s, steps, fields| {
            batch::run_on(path, topo, s, steps, fields)
        })
    }

    /// How many fields [`World::run_batch`] simulates at once on this CPU: 4 with AVX2, else 2
    /// ([`BatchPath::default_for_cpu`]; eight lanes of AVX-512F only through
    /// [`World::run_batch_on`]).
    pub fn batch_lanes() -> usize {
        batch::lanes()
    }

    fn run_batch_with(
        &self,
        fields: &[&[f64]],
        engine: impl Fn(&Topology, &SimSettings, u64, &[&[f64]]) -> Vec<SimOutcome>,
    ) -> Vec<Result<SimOutcome, SimError>> {
        let checked: Vec<Result<(), SimError>> =
            fields.iter().map(|f| self.check_phases(f)).collect();
        let valid: Vec<&[f64]> = fields
            .iter()
            .zip(&checked)
            .filter(|(_, c)| c.is_ok())
            .map(|(f, _)| *f)
            .collect();
        let mut outcomes = engine(&self.topology, &self.settings, self.steps, &valid).into_iter();
        checked
            .into_iter()
            .map(|c| {
                c.map(|()| {
                    outcomes
                        .next()
                        .expect("the batch engine returns one outcome per field")
                })
            })
            .collect()
    }

    fn check_phases(&self, phases: &[f64]) -> Result<(), SimError> {
        if phases.len() != self.cell_count {
            return Err(SimError::PhaseLength {
                expected: self.cell_count,
                got: phases.len(),
            });
        }
        if let Some((index, &value)) = phases.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let [nx, ny, _] = self.dims;
            return Err(SimError::NonFinitePhase {
                index,
                cell: [index % nx, (index / nx) % ny, index / (nx * ny)],
                value,
            });
        }
        Ok(())
    }
}

/// Steps of a run: the reference steps while t ≤ stop time; a horizon in periods takes the whole
/// number of steps nearest to count·T.
fn step_count(settings: &SimSettings, dt: f64) -> u64 {
    match settings.horizon {
        Horizon::StopTime { seconds } => {
            // Replay the reference's accumulation of t so the count matches it exactly.
            let estimate = (seconds / dt).floor();
            if !estimate.is_finite() || estimate > 1e12 {
                return u64::MAX;
            }
            let mut t = 0.0f64;
            let mut steps = 0u64;
            while t <= seconds {
                t += dt;
                steps += 1;
                if steps > settings.max_steps {
                    break;
                }
            }
            steps
        }
        Horizon::Periods { count } => {
            let steps = (f64::from(count) * settings.temp_period_s / dt).round();
            if steps.is_finite() && steps < 1e15 {
                (steps as u64).max(1)
            } else {
                u64::MAX
            }
        }
    }
}
