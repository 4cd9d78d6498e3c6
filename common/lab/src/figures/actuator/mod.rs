//! The actuator itself: a morphology drawn as shaded cubes ([`render`]) — passive voxels blue,
//! contractile voxels red or coloured by their phase offset on a cyclic map, the fixed end
//! (x = 0) marked — at rest or deformed at a step of its simulation with the rest outline
//! behind, and the whole simulation as an animated GIF ([`animate`]).
//!
//! Deformed shapes come from [`World::run_observed`]: the voxel centres and sizes after each
//! step. Each lattice vertex is drawn at the mean of the corners of the voxels that share it
//! (their small rotations are not drawn), so the surface stays closed; faces are painted back
//! to front.

mod animate;
mod model;
pub mod projection;
mod scene;

pub use animate::{animate, AnimateOptions, MAX_FRAMES};
pub use projection::View;
pub(crate) use scene::Scene;

use bha_sim::{Morphology, PhaseUnit, SimOutcome, SimSettings, World};

use super::canvas::Figure;
use super::FigureError;
use model::{Model, Shape};

/// Which shape to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pose {
    /// The undeformed lattice.
    Rest,
    /// The shape after step N (1-based; at most the run's step count).
    Step(u64),
    /// The shape after the run's last step.
    Final,
}

/// How the contractile voxels are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Colouring {
    /// By material only: passive blue, contractile red (the paper's Figure 1).
    Material,
    /// Contractile voxels by their phase offset on a cyclic colour map; passive blue.
    Phase,
}

/// Everything [`render`] needs besides the morphology and the phase field.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// The camera.
    pub view: View,
    /// Rest, or deformed at a step.
    pub pose: Pose,
    /// Colour by material or by phase.
    pub colouring: Colouring,
    /// Draw the rest shape's outline behind a deformed shape.
    pub show_rest: bool,
    /// Leave out the voxels of the first N layers along y (y < N): a section that shows the
    /// inside of the beam from the front (0 = the whole beam).
    pub cut_front_layers: usize,
    /// Factor applied to every voxel's displacement from rest before drawing (1 = true scale;
    /// the paper's displacements are a tenth of a voxel, so ×10 makes them visible). Shown in
    /// the subtitle when not 1.
    pub exaggeration: f64,
    /// The simulation settings (profile) of deformed shapes; also the phase unit of the map.
    pub settings: SimSettings,
    /// Width of the picture in pixels.
    pub width_px: u32,
    /// Height of the picture in pixels.
    pub height_px: u32,
    /// Base font size in pixels.
    pub font_px: f64,
    /// The morphology's name in the title, as the user knows it (its file's name or its
    /// `builtin:` spec); `None`: the name inside the morphology (the authors' files carry
    /// internal names such as "HyperNEAT", the algorithm that designed them).
    pub label: Option<String>,
}

impl Default for RenderOptions {
    /// Iso view at rest, phase colouring, true scale, the paper profile, 1600 × 900 px.
    fn default() -> Self {
        RenderOptions {
            view: View::Iso,
            pose: Pose::Rest,
            colouring: Colouring::Phase,
            show_rest: true,
            cut_front_layers: 0,
            exaggeration: 1.0,
            settings: SimSettings::paper(),
            width_px: 1600,
            height_px: 900,
            font_px: 20.0,
            label: None,
        }
    }
}

/// Draws `morphology` with the phase field `offsets` (one value per lattice cell, z, y, x order
/// with x fastest; units as `options.settings.phase_unit`) as `options` say. A deformed pose
/// simulates the field with `options.settings`; bad input (a wrong number of offsets, an
/// invalid morphology, a step past the run's end) is an error before anything is drawn.
pub fn render(
    morphology: &Morphology,
    offsets: &[f64],
    options: &RenderOptions,
) -> Result<Figure, FigureError> {
    check_options(options)?;
    let world = World::new(morphology, &options.settings)?;
    let model = Model::new(morphology, &world, offsets, options)?;
    let shape = match options.pose {
        Pose::Rest => None,
        Pose::Step(n) if n == 0 || n > world.steps() => {
            return Err(FigureError::Invalid(format!(
                "step {n} is outside the run's steps 1..={}",
                world.steps()
            )))
        }
        Pose::Step(n) => Some(simulate_at(&world, offsets, morphology, |s| s == n)?),
        Pose::Final => Some(simulate_at(&world, offsets, morphology, |_| true)?),
    };
    // The fitness belongs to the run's last step only.
    let fitness = match &shape {
        Some((Some(s), outcome)) if s.step == world.steps() && !outcome.diverged => {
            Some(outcome.tip_dz_m / morphology.voxel_size_m)
        }
        _ => None,
    };
    let shape = match shape.map(|(s, _)| s) {
        Some(Some(shape)) => Some(shape),
        Some(None) => {
            return Err(FigureError::Invalid(
                "the simulation diverged before the requested step".into(),
            ))
        }
        None => None,
    };
    let bounds = model.bounds(shape.iter(), options);
    let scene = model.scene(shape.as_ref(), bounds, world.steps(), fitness, options);
    Ok(Figure::new(options.width_px, options.height_px, scene))
}

/// Runs the simulation and keeps the last shape for which `keep(step)` is true; returns it with
/// the run's outcome.
fn simulate_at(
    world: &World,
    offsets: &[f64],
    morphology: &Morphology,
    keep: impl Fn(u64) -> bool,
) -> Result<(Option<Shape>, SimOutcome), FigureError> {
    let l = morphology.voxel_size_m;
    let mut kept = None;
    let outcome = world.run_observed(offsets, &mut |view| {
        if keep(view.step) {
            kept = Some(Shape::from_view(view, l));
        }
    })?;
    Ok((kept, outcome))
}

fn check_options(options: &RenderOptions) -> Result<(), FigureError> {
    if !(options.exaggeration.is_finite() && options.exaggeration > 0.0) {
        return Err(FigureError::Invalid(format!(
            "exaggeration {} must be a positive number",
            options.exaggeration
        )));
    }
    if options.width_px < 200 || options.height_px < 150 {
        return Err(FigureError::Invalid(format!(
            "{} × {} px is too small (at least 200 × 150)",
            options.width_px, options.height_px
        )));
    }
    Ok(())
}

/// One period of phase in the settings' unit (1 for periods, 2π for radians).
fn period(unit: PhaseUnit) -> f64 {
    match unit {
        PhaseUnit::Periods => 1.0,
        PhaseUnit::Radians => std::f64::consts::TAU,
    }
}
