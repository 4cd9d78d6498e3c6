//! Figures of a study, of a run and of an actuator, drawn with plotters as PNG and SVG.
//!
//! * [`figure3`] — best-so-far fitness per generation, mean over trials with its 95 % CI band,
//!   one panel per scenario (from `report/curves.csv`, [`CurvePoint`]).
//! * [`fitness`] — one run's best and mean fitness per generation (from its `generations.csv`,
//!   [`FitnessPoint`]).
//! * [`figure4`] — violins of the robustness data with the NEAT/HyperNEAT close-up (from
//!   `report/robustness.csv`, [`RobustnessRow`]).
//! * [`actuator`] — a morphology as shaded cubes, its phase field, at rest or deformed at a step
//!   of its simulation, and the whole simulation as an animated GIF.
//!
//! Every function takes plain data and returns a [`Figure`], which renders to PNG bytes, SVG
//! text, or a file (written to a temporary file, then renamed). Text uses the embedded DejaVu
//! Sans font (from the `dejavu` crate), so figures render the same on a machine with no system fonts.

pub mod actuator;
mod canvas;
mod chart;
mod curves;
pub mod data;
mod error;
mod font;
pub mod kde;
pub mod palette;
mod violins;

pub use canvas::{write_atomically, Figure};
pub use curves::{figure3, fitness};
pub use data::{
    parse_curves, parse_generations, parse_robustness, CurvePoint, FitnessPoint, ParseError,
    RobustnessRow,
};
pub use error::FigureError;
pub use violins::figure4;

/// Size and text scale of a chart figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Width of the PNG in pixels (the SVG uses the same user units).
    pub width_px: u32,
    /// Height of one row of panels in pixels.
    pub panel_height_px: u32,
    /// Panels per row (Figure 3 wraps its scenarios after this many).
    pub columns: usize,
    /// Font size of tick labels and legends in pixels; titles and axis labels scale from it.
    pub font_px: f64,
}

impl Default for Style {
    /// 1600 px wide, two panels per row of 560 px, 20 px text: readable when shown at half size.
    fn default() -> Self {
        Style {
            width_px: 1600,
            panel_height_px: 560,
            columns: 2,
            font_px: 20.0,
        }
    }
}
