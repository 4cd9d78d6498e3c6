//! `bha.Problem`: a black-box function from a parameter vector to a fitness, decoded the way the
//! project's designers decode their genomes, so a Python optimiser (pycma, nevergrad, pymoo)
//! can search it. The vector becomes a [`TaskGenome`] — the GA's per-cell phase offsets, or the
//! connection weights of a given CPPN (NEAT) or HyperNEAT CPPN — and is evaluated by
//! [`bha_eval::evaluate_batch`] in the designer's own [`bha_eval::EvalContext`]: the fitness
//! is the mean tip displacement over the morphologies, in voxel lengths.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use bha_eval::{EvalContext, TaskGenome};
use bha_evo::{Evaluation, Genome};
use bha_lab::run::designer::{
    acting_cells, AlgorithmKind, Budget, DesignerPreset, DesignerSettings, GaSettings,
    HyperNeatDesignerSettings, NeatSettings,
};
use bha_sim::{Morphology, Profile, SimSettings};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use crate::errors::{guarded, input_error, value_error};
use crate::evaluator::{evaluate_threaded, interruptible, thread_count};
use crate::offsets::ArrayArg;
use crate::simulate::{morphology_of, profile_of};

/// How a parameter vector becomes a genome.
enum Encoding {
    /// The GA's genome: one phase offset per lattice cell; with `cells`, the vector holds the
    /// offsets of those cells only (the others are 0).
    Ga {
        cell_count: usize,
        cells: Option<Vec<usize>>,
    },
    /// A CPPN's enabled connection weights, in the genome's connection order.
    Cppn { template: TaskGenome },
}

/// A genome from JSON: a run's `best_genome.json`, its `genome` field (`{"Neat": …}`,
/// `{"HyperNeat": …}`, `{"Ga": […]}`), or a bare CPPN genome decoded by `kind`.
pub fn genome_from_json(
    text: &str,
    kind: AlgorithmKind,
    settings: &DesignerSettings,
) -> anyhow::Result<TaskGenome> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| anyhow::anyhow!("the genome is not JSON: {e}"))?;
    let value = match value.get("genome") {
        Some(inner) => inner.clone(),
        None => value,
    };
    if let Ok(genome) = serde_json::from_value::<TaskGenome>(value.clone()) {
        return Ok(genome);
    }
    let cppn: Genome = serde_json::from_value(value).map_err(|e| {
        anyhow::anyhow!(
            "the genome is neither a task genome ({{\"Neat\": …}}, {{\"HyperNeat\": …}}, \
             {{\"Ga\": […]}}) nor a CPPN genome: {e}"
        )
    })?;
    match (kind, settings) {
        (AlgorithmKind::HyperNeat, DesignerSettings::HyperNeat(HyperNeatDesignerSettings { hyperneat, .. })) => {
            Ok(TaskGenome::HyperNeat {
                cppn,
                substrate: bha_eval::substrate_id(&hyperneat.substrate)?,
            })
        }
        _ => Ok(TaskGenome::Neat(cppn)),
    }
}

/// The paper's settings of designer `kind`, planned for `morphologies` in `profile` (the
/// decoder and the controller spec of a run of that designer; the budget is immaterial).
pub fn paper_designer(
    kind: AlgorithmKind,
    morphologies: &[Morphology],
    profile: Profile,
) -> anyhow::Result<DesignerSettings> {
    let simulation = SimSettings::for_profile(profile);
    let budget = Budget {
        generations: 1,
        simulation: &simulation,
        morphologies,
    };
    Ok(DesignerPreset::paper(kind).plan(&budget)?)
}

/// The designer of an encoding name.
pub fn designer_of(encoding: &str) -> PyResult<AlgorithmKind> {
    match AlgorithmKind::from_name(encoding) {
        Some(k @ (AlgorithmKind::Ga | AlgorithmKind::Neat | AlgorithmKind::HyperNeat)) => Ok(k),
        _ => Err(value_error(format!(
            "unknown encoding {encoding:?} (expected \"ga\", \"neat\" or \"hyperneat\")"
        ))),
    }
}

/// A black-box fitness function over a designer's encoding. Maximise `problem(x)` (tip
/// displacement in voxel lengths, the mean over the morphologies), or minimise
/// `problem.loss(x)` = −fitness. Every call is counted in `evaluations`.
///
/// `Problem(morphologies, encoding="ga")`: x is one phase offset per lattice cell (the GA's
/// genome, bounds ±2π); with `acting_only=True`, one per acting cell (the CMA-ES designer's
/// coordinates), the other cells 0. `Problem(morphologies, encoding="neat" or "hyperneat",
/// genome=JSON)`: x is the enabled connection weights of that CPPN, bounds the NEAT config's
/// weight range; `x0` is the genome's own weights.
#[pyclass(name = "Problem", module = "bha")]
pub struct PyProblem {
    context: Arc<EvalContext>,
    encoding: Encoding,
    lower: Vec<f64>,
    upper: Vec<f64>,
    x0: Vec<f64>,
    threads: usize,
    evaluations: AtomicU64,
    failures: AtomicU64,
    best: Mutex<Option<(f64, Vec<f64>)>>,
}

/// The morphologies of `arg`: one (a `Morphology` or a spec) or a list of them.
fn morphologies_of(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Vec<Morphology>> {
    if arg.extract::<String>().is_err() {
        if let Ok(list) = arg.extract::<Vec<Bound<'_, PyAny>>>() {
            if list.is_empty() {
                return Err(value_error("a problem needs at least one morphology"));
            }
            return list
                .iter()
                .map(|a| Ok(morphology_of(py, a)?.get().morphology().clone()))
                .collect();
        }
    }
    Ok(vec![morphology_of(py, arg)?.get().morphology().clone()])
}

impl PyProblem {
    fn genome(&self, x: &[f64]) -> PyResult<TaskGenome> {
        if x.len() != self.lower.len() {
            return Err(value_error(format!(
                "a parameter vector of length {}: this problem has dimension {}",
                x.len(),
                self.lower.len()
            )));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(value_error(format!(
                "parameter {i} is {}: every parameter must be finite",
                x[i]
            )));
        }
        Ok(match &self.encoding {
            Encoding::Ga { cell_count, cells } => match cells {
                None => TaskGenome::Ga(x.to_vec()),
                Some(cells) => {
                    let mut field = vec![0.0; *cell_count];
                    for (&cell, &v) in cells.iter().zip(x) {
                        field[cell] = v;
                    }
                    TaskGenome::Ga(field)
                }
            },
            Encoding::Cppn { template } => {
                let mut genome = template.clone();
                let cppn = match &mut genome {
                    TaskGenome::Neat(g) | TaskGenome::HyperNeat { cppn: g, .. } => g,
                    _ => unreachable!("a CPPN encoding holds a CPPN genome"),
                };
                for (c, &w) in cppn.connections.iter_mut().filter(|c| c.enabled).zip(x) {
                    c.weight = w;
                }
                genome
            }
        })
    }

    /// Evaluates `xs` (rows) on the problem's threads, counting them.
    fn evaluate_rows(&self, py: Python<'_>, xs: &[Vec<f64>]) -> PyResult<Vec<f64>> {
        let genomes: Vec<TaskGenome> =
            xs.iter().map(|x| self.genome(x)).collect::<PyResult<_>>()?;
        let context = &self.context;
        let threads = self.threads;
        let (outcomes, _) = interruptible(py, |stop| {
            guarded(|| {
                evaluate_threaded(context, &genomes, threads, stop, &|_| {})
                    .ok_or_else(|| PyKeyboardInterrupt::new_err("the evaluation was interrupted"))
            })
        });
        let outcomes = outcomes?;
        let mut fitness = Vec::with_capacity(outcomes.len());
        let mut best = self.best.lock().expect("never poisoned");
        for (outcome, x) in outcomes.into_iter().zip(xs) {
            let f = match outcome.evaluation {
                Evaluation::Fitness(f) => f,
                Evaluation::Failed { .. } => {
                    self.failures.fetch_add(1, Ordering::Relaxed);
                    f64::NAN
                }
            };
            if f.is_finite() && best.as_ref().is_none_or(|(b, _)| f > *b) {
                *best = Some((f, x.clone()));
            }
            fitness.push(f);
        }
        self.evaluations
            .fetch_add(xs.len() as u64, Ordering::Relaxed);
        Ok(fitness)
    }

    fn rows(&self, xs: &ArrayArg<'_>) -> PyResult<Vec<Vec<f64>>> {
        let view = xs.as_array();
        match view.ndim() {
            1 => Ok(vec![view.iter().copied().collect()]),
            2 => Ok(view
                .outer_iter()
                .map(|row| row.iter().copied().collect())
                .collect()),
            n => Err(value_error(format!(
                "parameter vectors of rank {n}: expected one vector or one per row"
            ))),
        }
    }
}

#[pymethods]
impl PyProblem {
    #[new]
    #[pyo3(signature = (morphologies, encoding = "ga", genome = None, profile = "paper", acting_only = false, threads = None))]
    fn new(
        py: Python<'_>,
        morphologies: &Bound<'_, PyAny>,
        encoding: &str,
        genome: Option<String>,
        profile: &str,
        acting_only: bool,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let kind = designer_of(encoding)?;
        let profile = profile_of(profile)?;
        let threads = thread_count(threads)?;
        let morphologies = morphologies_of(py, morphologies)?;
        let cell_count = morphologies[0].cell_count();
        if kind == AlgorithmKind::Ga {
            if let Some(m) = morphologies.iter().find(|m| m.cell_count() != cell_count) {
                return Err(value_error(format!(
                    "the GA evolves one phase field for every morphology, so every \
                     morphology needs the same lattice; {} has {} cells, the first has \
                     {cell_count}",
                    m.name,
                    m.cell_count()
                )));
            }
        }
        let designer = paper_designer(kind, &morphologies, profile).map_err(input_error)?;
        let settings = SimSettings::for_profile(profile);
        let (encoding, lower, upper, x0) = match (&designer, genome) {
            (DesignerSettings::Ga(GaSettings { ga }), None) => {
                let cells = acting_only.then(|| {
                    let mut acting: Vec<usize> =
                        morphologies.iter().flat_map(acting_cells).collect();
                    acting.sort_unstable();
                    acting.dedup();
                    acting
                });
                let n = cells.as_ref().map_or(cell_count, Vec::len);
                (
                    Encoding::Ga { cell_count, cells },
                    vec![-ga.offset_bound; n],
                    vec![ga.offset_bound; n],
                    vec![0.0; n],
                )
            }
            (DesignerSettings::Ga(_), Some(_)) => {
                return Err(value_error(
                    "encoding \"ga\" takes no genome: its parameters are the phase offsets",
                ))
            }
            (
                DesignerSettings::Neat(NeatSettings { neat, .. })
                | DesignerSettings::HyperNeat(HyperNeatDesignerSettings { neat, .. }),
                Some(text),
            ) => {
                let template = genome_from_json(&text, kind, &designer).map_err(input_error)?;
                let cppn = match &template {
                    TaskGenome::Neat(g) if kind == AlgorithmKind::Neat => g,
                    TaskGenome::HyperNeat { cppn, .. } if kind == AlgorithmKind::HyperNeat => cppn,
                    other => {
                        return Err(value_error(format!(
                            "encoding {encoding:?} needs a {encoding} genome; this one is {}",
                            other.kind()
                        )))
                    }
                };
                let x0: Vec<f64> = cppn
                    .connections
                    .iter()
                    .filter(|c| c.enabled)
                    .map(|c| c.weight)
                    .collect();
                let w = &neat.genome.weight;
                (
                    Encoding::Cppn {
                        template: template.clone(),
                    },
                    vec![w.min_value; x0.len()],
                    vec![w.max_value; x0.len()],
                    x0,
                )
            }
            (_, None) => {
                return Err(value_error(format!(
                    "encoding {encoding:?} needs genome=JSON: the CPPN whose connection \
                     weights are the parameters"
                )))
            }
            _ => unreachable!("designer_of admits ga, neat and hyperneat only"),
        };
        let context = Arc::new(EvalContext::simulation(
            morphologies,
            settings,
            designer.controller_spec(),
        ));
        Ok(PyProblem {
            context,
            encoding,
            lower,
            upper,
            x0,
            threads,
            evaluations: AtomicU64::new(0),
            failures: AtomicU64::new(0),
            best: Mutex::new(None),
        })
    }

    /// The fitness of `x` (tip displacement in voxel lengths; NaN if the simulation failed).
    fn __call__(&self, py: Python<'_>, x: ArrayArg<'_>) -> PyResult<f64> {
        let x: Vec<f64> = x.as_array().iter().copied().collect();
        Ok(self.evaluate_rows(py, &[x])?[0])
    }

    /// −fitness of `x`, for minimisers (a failed simulation: +inf).
    fn loss(&self, py: Python<'_>, x: ArrayArg<'_>) -> PyResult<f64> {
        let f = self.__call__(py, x)?;
        Ok(if f.is_nan() { f64::INFINITY } else { -f })
    }

    /// The fitnesses of the rows of `xs`, evaluated together (SIMD batches on every thread).
    fn batch<'py>(
        &self,
        py: Python<'py>,
        xs: ArrayArg<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let rows = self.rows(&xs)?;
        Ok(self.evaluate_rows(py, &rows)?.into_pyarray(py))
    }

    /// −fitness of the rows of `xs` (failed: +inf), for minimisers that ask for a population.
    fn batch_loss<'py>(
        &self,
        py: Python<'py>,
        xs: ArrayArg<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let rows = self.rows(&xs)?;
        let losses: Vec<f64> = self
            .evaluate_rows(py, &rows)?
            .into_iter()
            .map(|f| if f.is_nan() { f64::INFINITY } else { -f })
            .collect();
        Ok(losses.into_pyarray(py))
    }

    /// The phase-offset field `x` gives on the problem's morphology `index` (flat, lattice
    /// order): the workers' decoder.
    #[pyo3(signature = (x, index = 0))]
    fn offsets<'py>(
        &self,
        py: Python<'py>,
        x: ArrayArg<'py>,
        index: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x: Vec<f64> = x.as_array().iter().copied().collect();
        let genome = self.genome(&x)?;
        let EvalContext::Simulation(sim) = &*self.context else {
            unreachable!("a problem's context is a simulation context")
        };
        let morphology = sim.morphologies.get(index).ok_or_else(|| {
            value_error(format!(
                "morphology {index}: the problem has {}",
                sim.morphologies.len()
            ))
        })?;
        let values = guarded(|| {
            bha_eval::decode::phase_offsets(&sim.controller, &genome, morphology)
                .map_err(|e| value_error(e.to_string()))
        })?;
        Ok(values.into_pyarray(py))
    }

    /// Number of parameters.
    #[getter]
    fn dimension(&self) -> usize {
        self.lower.len()
    }
    /// Lower bound of each parameter.
    #[getter]
    fn lower_bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.lower.clone().into_pyarray(py)
    }
    /// Upper bound of each parameter.
    #[getter]
    fn upper_bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.upper.clone().into_pyarray(py)
    }
    /// A starting point: the genome's own weights (CPPN), or zeros (all cells in phase).
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.x0.clone().into_pyarray(py)
    }
    /// Parameter vectors evaluated so far.
    #[getter]
    fn evaluations(&self) -> u64 {
        self.evaluations.load(Ordering::Relaxed)
    }
    /// Evaluations that failed (a diverged simulation, a genome that does not decode).
    #[getter]
    fn failures(&self) -> u64 {
        self.failures.load(Ordering::Relaxed)
    }
    /// The best fitness seen so far (None before a successful evaluation).
    #[getter]
    fn best_fitness(&self) -> Option<f64> {
        self.best
            .lock()
            .expect("never poisoned")
            .as_ref()
            .map(|b| b.0)
    }
    /// The parameter vector of `best_fitness`.
    #[getter]
    fn best_x<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        let best = self.best.lock().expect("never poisoned");
        best.as_ref().map(|b| b.1.clone().into_pyarray(py))
    }
    /// The designer's encoding: "ga", "neat" or "hyperneat".
    #[getter]
    fn encoding(&self) -> &'static str {
        match &self.encoding {
            Encoding::Ga { .. } => "ga",
            Encoding::Cppn { template } => template.kind(),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem({}, dimension {}, {} evaluations)",
            self.encoding(),
            self.dimension(),
            self.evaluations()
        )
    }
}
