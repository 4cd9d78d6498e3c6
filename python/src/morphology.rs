//! `bha.Morphology`: a morphology loaded from a spec the way the command line loads one
//! ([`bha_lab::input::load_morphology`]), with the simulation contexts it was used in kept for
//! the next call (preparing a world is done once per profile, as a run does).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use bha_eval::{ControllerSpec, EvalContext, SimulationContext};
use bha_lab::input::{load_morphology as lab_load, LoadedMorphology};
use bha_lab::run::designer::acting_cells;
use bha_sim::builtin::BUILTINS;
use bha_sim::{Morphology, Profile, SimSettings, World};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::prelude::*;

use crate::errors::{guarded, input_error};

/// A voxel morphology: a lattice of cells (0 empty, 1 passive, 3 contractile in the paper's
/// palette), its voxel size and boundary conditions. Load one with `bha.load_morphology(spec)`.
///
/// Arrays over the lattice are indexed `[x, y, z]` and have the shape `shape` (20, 8, 8 for
/// the paper's actuators); a flat array is in lattice order, z, y, x (x fastest).
#[pyclass(name = "Morphology", module = "bha", frozen)]
pub struct PyMorphology {
    /// The spec it was loaded from.
    pub spec: String,
    /// The loaded morphology and what its file carried.
    pub loaded: LoadedMorphology,
    /// A GA simulation context per profile: its world is prepared on first use.
    contexts: Mutex<HashMap<Profile, Arc<EvalContext>>>,
    /// The world `simulate` runs, per profile.
    worlds: Mutex<HashMap<Profile, Arc<World>>>,
}

impl PyMorphology {
    /// Loads `spec` (`builtin:NAME`, a paper JSON or a .vxa file).
    pub fn load(spec: &str) -> anyhow::Result<Self> {
        Ok(PyMorphology {
            spec: spec.to_string(),
            loaded: lab_load(spec)?,
            contexts: Mutex::new(HashMap::new()),
            worlds: Mutex::new(HashMap::new()),
        })
    }

    /// The morphology.
    pub fn morphology(&self) -> &Morphology {
        &self.loaded.morphology
    }

    /// The settings of `profile` with a .vxa's own settings applied, validated: what
    /// `bha-server simulate` runs this morphology with.
    pub fn settings(&self, profile: Profile) -> anyhow::Result<SimSettings> {
        let preset = SimSettings::for_profile(profile);
        let settings = match &self.loaded.vxa_settings {
            Some(file) => file.apply_to(&preset),
            None => preset,
        };
        settings
            .validate()
            .with_context(|| format!("simulation settings of {}", self.spec))?;
        Ok(settings)
    }

    /// The GA evaluation context of this morphology under `profile` (made once, then shared).
    pub fn context(&self, profile: Profile) -> anyhow::Result<Arc<EvalContext>> {
        let mut contexts = self
            .contexts
            .lock()
            .expect("never poisoned: no panic holds it");
        if let Some(context) = contexts.get(&profile) {
            return Ok(Arc::clone(context));
        }
        let context = Arc::new(EvalContext::Simulation(Box::new(SimulationContext::new(
            vec![self.morphology().clone()],
            self.settings(profile)?,
            ControllerSpec::Ga,
        ))));
        contexts.insert(profile, Arc::clone(&context));
        Ok(context)
    }

    /// The world of this morphology under `profile`, prepared as `bha-server simulate`
    /// prepares it (made once, then shared).
    pub fn world(&self, profile: Profile) -> anyhow::Result<Arc<World>> {
        let mut worlds = self
            .worlds
            .lock()
            .expect("never poisoned: no panic holds it");
        if let Some(world) = worlds.get(&profile) {
            return Ok(Arc::clone(world));
        }
        let settings = self.settings(profile)?;
        let world =
            Arc::new(World::new(self.morphology(), &settings).with_context(|| self.spec.clone())?);
        worlds.insert(profile, Arc::clone(&world));
        Ok(world)
    }

    fn grid<T: Clone>(&self, value: impl Fn(usize) -> T) -> Array3<T> {
        let [nx, ny, nz] = self.morphology().dims;
        let m = self.morphology();
        Array3::from_shape_fn((nx, ny, nz), |(x, y, z)| value(m.index(x, y, z)))
    }
}

#[pymethods]
impl PyMorphology {
    /// Loads a morphology: `builtin:NAME`, a file in the paper's JSON format, or a .vxa file.
    #[new]
    pub fn new(py: Python<'_>, spec: String) -> PyResult<Self> {
        py.detach(|| guarded(|| PyMorphology::load(&spec).map_err(input_error)))
    }

    /// The spec it was loaded from.
    #[getter]
    fn spec(&self) -> &str {
        &self.spec
    }

    /// The morphology's name (the file's own name for the paper's JSON).
    #[getter]
    fn name(&self) -> &str {
        &self.morphology().name
    }

    /// The lattice size (nx, ny, nz).
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let [nx, ny, nz] = self.morphology().dims;
        (nx, ny, nz)
    }

    /// Edge length of a voxel, in m.
    #[getter]
    fn voxel_size_m(&self) -> f64 {
        self.morphology().voxel_size_m
    }

    /// Number of lattice cells: the length of a flat phase-offset field.
    #[getter]
    fn cell_count(&self) -> usize {
        self.morphology().cell_count()
    }

    /// Number of non-empty cells (voxels).
    #[getter]
    fn voxel_count(&self) -> usize {
        self.morphology().voxel_count()
    }

    /// The material id of every cell, shape `shape`, indexed [x, y, z] (0 = empty).
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let cells = &self.morphology().cells;
        self.grid(|i| cells[i]).into_pyarray(py)
    }

    /// Whether each cell acts (its material has a non-zero expansion coefficient), shape `shape`.
    #[getter]
    fn active<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<bool>> {
        let mut acting = vec![false; self.morphology().cell_count()];
        for i in acting_cells(self.morphology()) {
            acting[i] = true;
        }
        self.grid(|i| acting[i]).into_pyarray(py)
    }

    /// The lattice indices of the acting cells, ascending (what the CMA-ES designer searches).
    #[getter]
    fn acting_indices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<usize>> {
        acting_cells(self.morphology()).into_pyarray(py)
    }

    /// The .vxa file's own phase offsets (its PhaseOffset section), flat; None otherwise.
    #[getter]
    fn phase_offsets<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.loaded
            .phase_offsets
            .clone()
            .map(|v| v.into_pyarray(py))
    }

    /// The flat lattice index of cell (x, y, z).
    fn index(&self, x: usize, y: usize, z: usize) -> PyResult<usize> {
        let [nx, ny, nz] = self.morphology().dims;
        if x >= nx || y >= ny || z >= nz {
            return Err(crate::errors::value_error(format!(
                "cell ({x}, {y}, {z}) is outside the {nx} × {ny} × {nz} lattice"
            )));
        }
        Ok(self.morphology().index(x, y, z))
    }

    fn __repr__(&self) -> String {
        let [nx, ny, nz] = self.morphology().dims;
        format!(
            "Morphology({:?}: {} voxels on {nx} × {ny} × {nz}, {} acting)",
            self.spec,
            self.morphology().voxel_count(),
            acting_cells(self.morphology()).len()
        )
    }
}

/// Loads a morphology: `builtin:NAME`, a paper JSON file or a .vxa file (as `--morphology`).
#[pyfunction]
pub fn load_morphology(py: Python<'_>, spec: String) -> PyResult<PyMorphology> {
    PyMorphology::new(py, spec)
}

/// The names of the built-in morphologies (`builtin:NAME`).
#[pyfunction]
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.name).collect()
}
