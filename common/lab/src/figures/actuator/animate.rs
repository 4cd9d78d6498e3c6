//! The whole simulation as an animated GIF: one frame per step (or every N steps), all frames
//! in the same screen bounds so that the tip's motion shows.

use bha_sim::{Morphology, World};

use super::model::{Model, Shape};
use super::{check_options, RenderOptions};
use crate::figures::canvas::Figure;
use crate::figures::FigureError;

/// Most frames one animation may hold.
pub const MAX_FRAMES: usize = 2000;

/// Everything [`animate`] needs besides the morphology and the phase field.
#[derive(Clone, Debug)]
pub struct AnimateOptions {
    /// View, colouring, rest outline, exaggeration, settings and frame size (the pose is
    /// ignored: every frame is a step).
    pub render: RenderOptions,
    /// A frame every this many steps (1 = every step); the last step is always a frame.
    pub every_steps: u64,
    /// Start with a frame of the rest shape.
    pub rest_frame: bool,
    /// Time each frame is shown, in hundredths of a second.
    pub frame_delay_cs: u16,
}

impl Default for AnimateOptions {
    /// Every step, a rest frame first, 0.1 s per frame, 960 × 540 px iso view.
    fn default() -> Self {
        AnimateOptions {
            render: RenderOptions {
                width_px: 960,
                height_px: 540,
                font_px: 14.0,
                ..RenderOptions::default()
            },
            every_steps: 1,
            rest_frame: true,
            frame_delay_cs: 10,
        }
    }
}

/// Simulates `offsets` on `morphology` and returns the animated GIF (looping forever) of its
/// shapes. Bad input is an error before anything is encoded; a run that diverges ends the
/// animation at its last good step.
pub fn animate(
    morphology: &Morphology,
    offsets: &[f64],
    options: &AnimateOptions,
) -> Result<Vec<u8>, FigureError> {
    let ro = &options.render;
    check_options(ro)?;
    if options.every_steps == 0 {
        return Err(FigureError::Invalid(
            "every_steps must be at least 1".into(),
        ));
    }
    let (w, h) = (ro.width_px, ro.height_px);
    if w > u32::from(u16::MAX) || h > u32::from(u16::MAX) {
        return Err(FigureError::Invalid(format!(
            "{w} × {h} px is too large for a GIF"
        )));
    }
    let world = World::new(morphology, &ro.settings)?;
    let frames = world.steps().div_ceil(options.every_steps) as usize + 1;
    if frames > MAX_FRAMES {
        return Err(FigureError::Invalid(format!(
            "{} steps make {frames} frames, more than {MAX_FRAMES}: raise every_steps",
            world.steps()
        )));
    }
    let model = Model::new(morphology, &world, offsets, ro)?;
    let (l, last) = (morphology.voxel_size_m, world.steps());
    let mut shapes: Vec<Shape> = Vec::new();
    world.run_observed(offsets, &mut |view| {
        if view.step % options.every_steps == 0 || view.step == last {
            shapes.push(Shape::from_view(view, l));
        }
    })?;
    let bounds = model.bounds(shapes.iter(), ro);
    let mut scenes = Vec::with_capacity(shapes.len() + 1);
    if options.rest_frame {
        scenes.push(model.scene(None, bounds, last, None, ro));
    }
    scenes.extend(
        shapes
            .iter()
            .map(|s| model.scene(Some(s), bounds, last, None, ro)),
    );
    encode(&scenes, w as u16, h as u16, options.frame_delay_cs)
}

/// Encodes scenes as the frames of a looping GIF.
fn encode(scenes: &[super::Scene], w: u16, h: u16, delay_cs: u16) -> Result<Vec<u8>, FigureError> {
    let err = |e: gif::EncodingError| FigureError::Encode(e.to_string());
    let mut out = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut out, w, h, &[]).map_err(err)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(err)?;
        for scene in scenes {
            let figure = Figure::new(u32::from(w), u32::from(h), scene.clone());
            let rgb = figure.rgb()?;
            let mut frame = gif::Frame::from_rgb_speed(w, h, &rgb, 10);
            frame.delay = delay_cs;
            encoder.write_frame(&frame).map_err(err)?;
        }
    }
    Ok(out)
}
