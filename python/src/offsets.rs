//! Phase-offset fields from numpy: a flat float64 array of the morphology's cell count (lattice
//! order, x fastest) or a grid of its shape indexed [x, y, z]; for a batch, one more leading
//! axis. Every field is checked as `simulate --offsets FILE` checks a file
//! ([`bha_sim::Morphology::validate_phase_offsets`]), with the same message.

use bha_sim::Morphology;
use numpy::ndarray::{ArrayViewD, Axis};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;

use crate::errors::value_error;

/// An array-like of float64 (lists and other dtypes are converted by numpy).
pub type ArrayArg<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    format!("({})", parts.join(", "))
}

/// One field of `view` (rank 1 or 3), flat in lattice order and validated.
fn field(morphology: &Morphology, view: &ArrayViewD<'_, f64>) -> Result<Vec<f64>, String> {
    let [nx, ny, nz] = morphology.dims;
    let values: Vec<f64> = match view.shape() {
        [_] => view.iter().copied().collect(),
        [a, b, c] if [*a, *b, *c] == morphology.dims => {
            let mut flat = Vec::with_capacity(morphology.cell_count());
            for z in 0..nz {
                for y in 0..ny {
                    for x in 0..nx {
                        flat.push(view[[x, y, z].as_slice()]);
                    }
                }
            }
            flat
        }
        other => {
            return Err(format!(
                "phase offsets of shape {}: expected ({},) (one per lattice cell) or the grid \
                 ({nx}, {ny}, {nz}) indexed [x, y, z] for morphology {:?}",
                shape_text(other),
                morphology.cell_count(),
                morphology.name
            ))
        }
    };
    morphology
        .validate_phase_offsets(&values)
        .map_err(|e| e.to_string())?;
    Ok(values)
}

/// The single field `offsets`.
pub fn single(morphology: &Morphology, offsets: &ArrayArg<'_>) -> PyResult<Vec<f64>> {
    let view = offsets.as_array();
    if !matches!(view.ndim(), 1 | 3) {
        return Err(value_error(format!(
            "phase offsets of shape {}: one field is a flat array or a grid (rank 1 or 3)",
            shape_text(view.shape())
        )));
    }
    field(morphology, &view).map_err(value_error)
}

/// The fields of `batch` (rank 2: one flat field per row; rank 4: one grid per item); an error
/// names the field at fault.
pub fn batch(morphology: &Morphology, batch: &ArrayArg<'_>) -> PyResult<Vec<Vec<f64>>> {
    let view = batch.as_array();
    if !matches!(view.ndim(), 2 | 4) {
        return Err(value_error(format!(
            "phase offsets of shape {}: a batch is one field per row, (n, {}) or (n, {}, {}, {})",
            shape_text(view.shape()),
            morphology.cell_count(),
            morphology.dims[0],
            morphology.dims[1],
            morphology.dims[2]
        )));
    }
    view.axis_iter(Axis(0))
        .enumerate()
        .map(|(i, f)| field(morphology, &f).map_err(|e| value_error(format!("field {i}: {e}"))))
        .collect()
}
