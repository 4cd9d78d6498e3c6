//! `simulate` and `simulate_batch`: one field on a morphology's world as `bha-server simulate`
//! runs it ([`bha_sim::World::run`]), and many fields as the workers evaluate them
//! ([`bha_eval::evaluate_batch`]: the SIMD lanes of the batch engine, on every core). The GIL
//! is released while the engine runs.

use std::str::FromStr;

use bha_eval::TaskGenome;
use bha_evo::Evaluation;
use bha_sim::{Profile, SimOutcome, World};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guarded, input_error, value_error};
use crate::evaluator::{evaluate_threaded, interruptible, thread_count};
use crate::morphology::PyMorphology;
use crate::offsets::{self, ArrayArg};

/// A profile by its command-line name, with the engine's message for any other.
pub fn profile_of(name: &str) -> PyResult<Profile> {
    Profile::from_str(name).map_err(|e| value_error(e.to_string()))
}

/// A `Morphology`, or a spec string loaded as one.
pub fn morphology_of(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Py<PyMorphology>> {
    if let Ok(m) = arg.extract::<Py<PyMorphology>>() {
        return Ok(m);
    }
    let spec: String = arg.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "morphology: expected a bha.Morphology or a spec string (builtin:NAME, a .json or \
             .vxa path)",
        )
    })?;
    Py::new(py, PyMorphology::new(py, spec)?)
}

/// The outcome of one simulation (`bha-server simulate --format json`'s fields).
#[pyclass(name = "Outcome", module = "bha", frozen)]
pub struct PyOutcome {
    outcome: SimOutcome,
    morphology: String,
}

#[pymethods]
impl PyOutcome {
    /// z displacement of the tip, in m: the fitness in metres.
    #[getter]
    fn tip_dz_m(&self) -> f64 {
        self.outcome.tip_dz_m
    }
    /// z displacement of the tip, in voxel lengths (the paper's unit of fitness).
    #[getter]
    fn tip_dz_voxels(&self) -> f64 {
        self.outcome.tip_dz_voxels
    }
    /// Tip position at the start of the measurement, in m.
    #[getter]
    fn tip_start(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.outcome.tip_start;
        (x, y, z)
    }
    /// Tip position at the end of the measurement, in m.
    #[getter]
    fn tip_final(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.outcome.tip_final;
        (x, y, z)
    }
    /// Mean z displacement of the free-end face, in m.
    #[getter]
    fn free_end_face_mean_dz_m(&self) -> f64 {
        self.outcome.free_end_face_mean_dz_m
    }
    /// The tip trace, one row per entry: step, t (s), x, y, z (m) — the columns of
    /// `simulate --trace FILE`.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let trace = &self.outcome.trace;
        Array2::from_shape_fn((trace.len(), 5), |(i, c)| {
            let e = &trace[i];
            match c {
                0 => e.step as f64,
                1 => e.t_s,
                k => e.position_m[k - 2],
            }
        })
        .into_pyarray(py)
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.outcome.steps
    }
    /// The time step, in s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.outcome.dt_s
    }
    /// Simulated time at the end, in s.
    #[getter]
    fn t_end_s(&self) -> f64 {
        self.outcome.t_end_s
    }
    /// Number of voxels.
    #[getter]
    fn voxels(&self) -> usize {
        self.outcome.voxels
    }
    /// Number of permanent bonds.
    #[getter]
    fn bonds(&self) -> usize {
        self.outcome.bonds
    }
    /// True if a bond strain exceeded the limit: the run stopped and its displacement is not a
    /// fitness.
    #[getter]
    fn diverged(&self) -> bool {
        self.outcome.diverged
    }
    /// The profile simulated ("paper" or "physical").
    #[getter]
    fn profile(&self) -> &'static str {
        self.outcome.profile.name()
    }
    /// The morphology's name.
    #[getter]
    fn morphology(&self) -> &str {
        &self.morphology
    }
    /// The fields of `bha-server simulate --format json` (without the timing).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = &self.outcome;
        let d = PyDict::new(py);
        d.set_item("morphology", &self.morphology)?;
        d.set_item("profile", o.profile.name())?;
        d.set_item("tip_dz_m", o.tip_dz_m)?;
        d.set_item("tip_dz_voxels", o.tip_dz_voxels)?;
        d.set_item("tip_start", o.tip_start.to_vec())?;
        d.set_item("tip_final", o.tip_final.to_vec())?;
        d.set_item("free_end_face_mean_dz_m", o.free_end_face_mean_dz_m)?;
        d.set_item("steps", o.steps)?;
        d.set_item("dt_s", o.dt_s)?;
        d.set_item("t_end_s", o.t_end_s)?;
        d.set_item("voxels", o.voxels)?;
        d.set_item("bonds", o.bonds)?;
        d.set_item("diverged", o.diverged)?;
        d.set_item("trace_entries", o.trace.len())?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Outcome({}: tip dz {:.9} m = {:.6} voxel lengths, {} steps, diverged {})",
            self.morphology,
            self.outcome.tip_dz_m,
            self.outcome.tip_dz_voxels,
            self.outcome.steps,
            self.outcome.diverged
        )
    }
}

/// Simulates one phase-offset field on `morphology` (a `Morphology` or a spec) under `profile`:
/// `bha-server simulate --morphology SPEC --offsets FILE --profile PROFILE`, bit for bit.
/// `offsets` is a float64 array of the cell count (lattice order) or a grid of the
/// morphology's shape indexed [x, y, z].
#[pyfunction]
#[pyo3(signature = (morphology, offsets, profile = "paper"))]
pub fn simulate(
    py: Python<'_>,
    morphology: &Bound<'_, PyAny>,
    offsets: ArrayArg<'_>,
    profile: &str,
) -> PyResult<PyOutcome> {
    let profile = profile_of(profile)?;
    let morphology = morphology_of(py, morphology)?;
    let m = morphology.get();
    let phases = offsets::single(m.morphology(), &offsets)?;
    py.detach(|| {
        guarded(|| {
            let world = m.world(profile).map_err(input_error)?;
            let outcome = world.run(&phases).map_err(|e| value_error(e.to_string()))?;
            Ok(PyOutcome {
                outcome,
                morphology: m.morphology().name.clone(),
            })
        })
    })
}

/// Simulates many fields on `morphology` and returns their fitnesses (tip displacement in voxel
/// lengths) as a float64 array, in field order: the workers' evaluation of GA genomes
/// (`bha_eval::evaluate_batch`), `World.batch_lanes()` fields per SIMD batch, the batches spread
/// over `threads` threads (None: every core) with the GIL released. The bits are those of
/// `simulate` on each field alone, for any thread count. A field whose simulation diverged has
/// no fitness: NaN (with `return_failures=True`, also a list of each field's failure reason or
/// None).
#[pyfunction]
#[pyo3(signature = (morphology, offsets, threads = None, profile = "paper", return_failures = false))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    morphology: &Bound<'py, PyAny>,
    offsets: ArrayArg<'py>,
    threads: Option<usize>,
    profile: &str,
    return_failures: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let profile = profile_of(profile)?;
    let threads = thread_count(threads)?;
    let morphology = morphology_of(py, morphology)?;
    let m = morphology.get();
    let genomes: Vec<TaskGenome> = offsets::batch(m.morphology(), &offsets)?
        .into_iter()
        .map(TaskGenome::Ga)
        .collect();
    let (outcomes, _) = interruptible(py, |stop| {
        guarded(|| {
            let context = m.context(profile).map_err(input_error)?;
            evaluate_threaded(&context, &genomes, threads, stop, &|_| {})
                .ok_or_else(|| PyKeyboardInterrupt::new_err("simulate_batch: interrupted"))
        })
    });
    let outcomes = outcomes?;
    let mut fitness = Vec::with_capacity(outcomes.len());
    let mut failures: Vec<Option<String>> = Vec::with_capacity(outcomes.len());
    for outcome in outcomes {
        match outcome.evaluation {
            Evaluation::Fitness(f) => {
                fitness.push(f);
                failures.push(None);
            }
            Evaluation::Failed { reason } => {
                fitness.push(f64::NAN);
                failures.push(Some(reason));
            }
        }
    }
    let fitness = fitness.into_pyarray(py).into_any();
    if return_failures {
        Ok((fitness, failures).into_pyobject(py)?.into_any())
    } else {
        Ok(fitness)
    }
}

/// How many fields the batch engine simulates at once on this CPU (4 with AVX2, else 2).
#[pyfunction]
pub fn batch_lanes() -> usize {
    World::batch_lanes()
}
