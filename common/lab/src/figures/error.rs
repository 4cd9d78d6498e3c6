//! [`FigureError`], beneath every figure module (the canvas, the charts, the figure kinds).

use thiserror::Error;

/// Something that went wrong while drawing or writing a figure.
#[derive(Debug, Error)]
pub enum FigureError {
    /// The input holds nothing to draw (no rows, no scenario, …).
    #[error("nothing to draw: {0}")]
    NoData(String),
    /// The input is inconsistent (e.g. a phase list of the wrong length).
    #[error("invalid input: {0}")]
    Invalid(String),
    /// The simulation rejected its input (morphology, settings, phase field).
    #[error(transparent)]
    Sim(#[from] bha_sim::SimError),
    /// The embedded font could not be registered.
    #[error("the embedded font could not be loaded")]
    Font,
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG or GIF encoding failed.
    #[error("encoding failed: {0}")]
    Encode(String),
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The output path has an extension other than `.png` or `.svg`.
    #[error("{0}: the output must end in .png or .svg")]
    Extension(String),
}

/// Converts a plotters error into a [`FigureError`].
pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> FigureError {
    FigureError::Draw(e.to_string())
}
