//! `bha._bha`: the Rust half of the Python package `bha`, a thin binding over the project's
//! crates. Each function resolves its Python arguments into the crates' own types, calls the
//! function the command line or a worker calls, and converts the result back; it has no
//! simulation, decoding or evolution logic of its own.
//!
//! * [`morphology`] — `Morphology`: a loaded, validated morphology (`bha_lab::input`).
//! * [`simulate`] — `simulate` (`bha-server simulate`'s `World::run`) and `simulate_batch`
//!   (the workers' `bha_eval::evaluate_batch`, on every core with the GIL released).
//! * [`problem`] — `Problem`: a parameter vector → fitness, the designers' decoding.
//! * [`runs`] — a run's best genome decoded, `evolve` and `experiment` through `bha_lab`.
//! * [`errors`] — the one mapping from the crates' errors and panics to Python exceptions.

use pyo3::prelude::*;

mod errors;
mod evaluator;
mod morphology;
mod offsets;
mod problem;
mod runs;
mod simulate;

/// The extension module `bha._bha` (re-exported by the package `bha`).
#[pymodule]
fn _bha(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("BhaError", py.get_type::<errors::BhaError>())?;
    m.add("InterruptedRun", py.get_type::<errors::InterruptedRun>())?;
    m.add_class::<morphology::PyMorphology>()?;
    m.add_class::<simulate::PyOutcome>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_function(wrap_pyfunction!(morphology::load_morphology, m)?)?;
    m.add_function(wrap_pyfunction!(morphology::builtin_names, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::batch_lanes, m)?)?;
    m.add_function(wrap_pyfunction!(runs::decode_best, m)?)?;
    m.add_function(wrap_pyfunction!(runs::decode_genome, m)?)?;
    m.add_function(wrap_pyfunction!(runs::evolve, m)?)?;
    m.add_function(wrap_pyfunction!(runs::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(errors::_panic_for_test, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
