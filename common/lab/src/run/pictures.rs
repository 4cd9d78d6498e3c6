//! The pictures of a run directory, drawn once when the run completes:
//!
//! * `fitness.png` — best, best-so-far and mean fitness per generation ([`figures::fitness`]);
//! * `best.png` — the best controller: its phase field on the morphology at rest (iso view)
//!   above the shape it gives after the run's last step (side view, rest outline behind), both
//!   with the front half of the beam cut away so the contractile interior shows. With several
//!   morphologies there is one per morphology, `best.<name>.png`, as for `best.<name>.vxa`.
//!
//! A run whose every evaluation failed has neither (as it has no `best_genome.json`). Drawing
//! costs one simulation per morphology and a few PNG encodings, once per run.

use std::path::PathBuf;

use bha_eval::TaskGenome;
use bha_sim::{Morphology, SimSettings};

use super::best::morphology_file_names;
use super::dir::file_stem;
use super::history::GenerationRow;
use super::session::Session;
use super::RunError;
use crate::figures::actuator::{self, Colouring, Pose, RenderOptions, View};
use crate::figures::{self, Figure, FigureError, FitnessPoint, Style};
use crate::input::spec_label;

/// Sizes and drawing settings of a run's pictures.
#[derive(Clone, Debug, PartialEq)]
pub struct PictureSettings {
    /// Width of every picture, in pixels.
    pub width_px: u32,
    /// Height of each of the two panels of `best.png`, in pixels.
    pub panel_height_px: u32,
    /// Base font size, in pixels.
    pub font_px: f64,
    /// Factor applied to the displacements drawn in `best.png`'s deformed shape (the paper's
    /// tips rise about a tenth of a voxel; the subtitle states the factor).
    pub exaggeration: f64,
}

impl Default for PictureSettings {
    /// 1200 px wide, panels of 620 px, 16 px text, displacements drawn ×10.
    fn default() -> Self {
        PictureSettings {
            width_px: 1200,
            panel_height_px: 620,
            font_px: 16.0,
            exaggeration: 10.0,
        }
    }
}

/// `fitness.png` of a run directory.
pub fn fitness_path(session: &Session) -> PathBuf {
    session.dir.root().join("fitness.png")
}

/// `best.png` (one morphology, `name` = `None`) or `best.<name>.png`.
pub fn best_path(session: &Session, name: Option<&str>) -> PathBuf {
    match name {
        None => session.dir.root().join("best.png"),
        Some(n) => session
            .dir
            .root()
            .join(format!("best.{}.png", file_stem(n))),
    }
}

/// Draws the run's pictures into its directory (each written atomically). Called once when
/// the run completes; an error names the file that could not be drawn or written.
pub fn write_pictures(session: &Session) -> Result<(), RunError> {
    write_pictures_with(session, &PictureSettings::default())
}

/// [`write_pictures`] with other sizes.
pub fn write_pictures_with(session: &Session, settings: &PictureSettings) -> Result<(), RunError> {
    let points = fitness_points(&session.checkpoint.history);
    if points.iter().any(|p| p.best.is_some()) {
        let path = fitness_path(session);
        let style = Style {
            width_px: settings.width_px,
            panel_height_px: settings.panel_height_px,
            columns: 1,
            font_px: settings.font_px,
        };
        figures::fitness(&points, &run_title(session), &style)
            .and_then(|f| f.write_png(&path))
            .map_err(|source| RunError::Draw { path, source })?;
    }
    let Some((genome, fitness)) = session.checkpoint.designer.best() else {
        return Ok(());
    };
    let names = morphology_file_names(session);
    let labels = labels(session);
    for ((morphology, name), label) in session.morphologies.iter().zip(names).zip(&labels) {
        let path = best_path(session, name.as_deref());
        let offsets = best_offsets(session, &genome, morphology)?;
        let title = format!(
            "Best of {}: {fitness:.4} voxel lengths{}{}",
            run_title(session),
            session
                .checkpoint
                .best_generation
                .map(|g| format!(", generation {g}"))
                .unwrap_or_default(),
            if session.morphologies.len() > 1 {
                format!("; on {label}")
            } else {
                String::new()
            }
        );
        controller_figure(
            morphology,
            label,
            &offsets,
            &session.config.simulation,
            &title,
            settings,
        )
        .and_then(|f| f.write_png(&path))
        .map_err(|source| RunError::Draw { path, source })?;
    }
    Ok(())
}

/// The phase offsets of the run's best genome `genome` on `morphology`, decoded with the run's
/// controller settings (the one decoder, [`bha_eval::decode::phase_offsets`]).
pub fn best_offsets(
    session: &Session,
    genome: &TaskGenome,
    morphology: &Morphology,
) -> Result<Vec<f64>, RunError> {
    session
        .config
        .designer
        .phase_offsets(genome, morphology)
        .map_err(|source| RunError::Decode {
            morphology: morphology.name.clone(),
            source,
        })
}

/// How a controller's phase field is drawn (`best.png`'s upper panel, the dashboard): iso view
/// at rest, phase colouring, the front half of `morphology` cut away, in `width_px` ×
/// `height_px` with `font_px` text, titled with `label`.
pub fn phase_field_options(
    morphology: &Morphology,
    simulation: &SimSettings,
    (width_px, height_px, font_px): (u32, u32, f64),
    label: &str,
) -> RenderOptions {
    RenderOptions {
        view: View::Iso,
        pose: Pose::Rest,
        colouring: Colouring::Phase,
        show_rest: true,
        cut_front_layers: morphology.dims[1] / 2,
        exaggeration: 1.0,
        settings: simulation.clone(),
        width_px,
        height_px,
        font_px,
        label: Some(label.to_string()),
    }
}

/// The picture of `best.png`: `offsets` on `morphology` at rest in the iso view, above the
/// shape after the last step of `simulation` in the side view, the front half cut away.
pub fn controller_figure(
    morphology: &Morphology,
    label: &str,
    offsets: &[f64],
    simulation: &SimSettings,
    title: &str,
    settings: &PictureSettings,
) -> Result<Figure, FigureError> {
    let field = RenderOptions {
        exaggeration: settings.exaggeration,
        ..phase_field_options(
            morphology,
            simulation,
            (
                settings.width_px,
                settings.panel_height_px,
                settings.font_px,
            ),
            label,
        )
    };
    let shape = RenderOptions {
        view: View::Side,
        pose: Pose::Final,
        ..field.clone()
    };
    Figure::column(
        Some(title),
        settings.font_px,
        vec![
            actuator::render(morphology, offsets, &field)?,
            actuator::render(morphology, offsets, &shape)?,
        ],
    )
}

/// The algorithm, the morphologies (their number when more than three) and the seed of the
/// run, e.g. `neat on builtin:bender, seed 0`.
fn run_title(session: &Session) -> String {
    let labels = labels(session);
    let names: Vec<&str> = labels.iter().map(String::as_str).collect();
    let on = match names.len() {
        1..=3 => names.join(" + "),
        n => format!("{n} morphologies"),
    };
    format!(
        "{} on {on}, seed {}",
        session.config.run.algorithm, session.config.run.seed
    )
}

/// The run's morphologies by the names a user knows them by ([`spec_label`]).
fn labels(session: &Session) -> Vec<String> {
    session
        .config
        .morphologies
        .iter()
        .map(|m| spec_label(&m.spec))
        .collect()
}

/// The points of the fitness figure, from the run's history (the rows of `generations.csv`).
fn fitness_points(history: &[GenerationRow]) -> Vec<FitnessPoint> {
    history
        .iter()
        .map(|r| FitnessPoint {
            generation: r.generation,
            best: r.best,
            mean: r.mean,
            best_so_far: r.best_so_far,
        })
        .collect()
}
