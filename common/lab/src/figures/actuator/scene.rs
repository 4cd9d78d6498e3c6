//! Drawing an actuator scene: title, the wall, the rest outline, the shaded faces, a legend.

use bha_sim::PhaseUnit;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::projection::{Face, View};
use super::Colouring;
use crate::figures::canvas::impl_drawing;
use crate::figures::chart::Fonts;
use crate::figures::error::{draw_err, FigureError};
use crate::figures::palette;

/// Share of the width kept for the legend on the right.
const LEGEND_SHARE: f64 = 0.24;
/// Segments of the phase colour bar.
const BAR_SEGMENTS: usize = 96;

/// What the legend explains.
#[derive(Clone, Debug)]
pub(crate) struct Legend {
    pub colouring: Colouring,
    pub phase_unit: PhaseUnit,
    pub rest_shown: bool,
    pub view: View,
}

/// One picture of an actuator, in screen voxel lengths, with fixed bounds (so that the frames
/// of an animation line up).
#[derive(Clone, Debug)]
pub(crate) struct Scene {
    pub title: String,
    pub subtitle: String,
    pub wall: Vec<Face>,
    pub outline: Vec<[(f64, f64); 4]>,
    pub faces: Vec<Face>,
    /// [x0, x1, y0, y1] of the drawing, in screen voxel lengths.
    pub bounds: [f64; 4],
    pub legend: Legend,
    pub fonts: Fonts,
}

/// Maps screen voxel lengths to pixels: equal scale on both axes, y up, centred.
struct Viewport {
    scale: f64,
    origin: (f64, f64),
}

impl Viewport {
    fn new(bounds: [f64; 4], area: (i32, i32, i32, i32)) -> Viewport {
        let (left, top, width, height) = area;
        let (w, h) = (
            (bounds[1] - bounds[0]).max(1e-9),
            (bounds[3] - bounds[2]).max(1e-9),
        );
        let scale = (f64::from(width) / w).min(f64::from(height) / h);
        let pad_x = (f64::from(width) - w * scale) / 2.0;
        let pad_y = (f64::from(height) - h * scale) / 2.0;
        Viewport {
            scale,
            origin: (
                f64::from(left) + pad_x - bounds[0] * scale,
                f64::from(top) + pad_y + bounds[3] * scale,
            ),
        }
    }

    fn px(&self, p: (f64, f64)) -> (i32, i32) {
        (
            (self.origin.0 + p.0 * self.scale).round() as i32,
            (self.origin.1 - p.1 * self.scale).round() as i32,
        )
    }

    fn quad(&self, corners: &[(f64, f64); 4]) -> Vec<(i32, i32)> {
        corners.iter().map(|&c| self.px(c)).collect()
    }
}

impl_drawing!(Scene);

impl Scene {
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), FigureError> {
        let fonts = self.fonts;
        let (w, h) = root.dim_in_pixel();
        let (w, h) = (w as i32, h as i32);
        let line = (fonts.base * 1.5) as i32;
        root.draw(&Text::new(
            self.title.clone(),
            (line / 2, line / 3),
            fonts.title(),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new(
            self.subtitle.clone(),
            (line / 2, line / 3 + (fonts.base * 2.0) as i32),
            fonts.label(),
        ))
        .map_err(draw_err)?;
        let top = (fonts.base * 4.5) as i32;
        let legend_w = (f64::from(w) * LEGEND_SHARE) as i32;
        let margin = (fonts.base * 1.5) as i32;
        let view = Viewport::new(
            self.bounds,
            (
                margin,
                top + margin,
                w - legend_w - 2 * margin,
                h - top - 2 * margin,
            ),
        );
        for f in &self.wall {
            root.draw(&Polygon::new(view.quad(&f.corners), f.colour.filled()))
                .map_err(draw_err)?;
        }
        let outline_style = palette::REST_OUTLINE.stroke_width(2);
        for q in &self.outline {
            let mut path = view.quad(q);
            path.push(path[0]);
            root.draw(&PathElement::new(path, outline_style))
                .map_err(draw_err)?;
        }
        let edge = BLACK.mix(0.25).stroke_width(1);
        for f in &self.faces {
            let quad = view.quad(&f.corners);
            root.draw(&Polygon::new(quad.clone(), f.colour.filled()))
                .map_err(draw_err)?;
            let mut path = quad;
            path.push(path[0]);
            root.draw(&PathElement::new(path, edge)).map_err(draw_err)?;
        }
        self.draw_legend(root, (w - legend_w, top + margin), legend_w - margin)
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        at: (i32, i32),
        width: i32,
    ) -> Result<(), FigureError> {
        let fonts = self.fonts;
        let step = (fonts.base * 1.8) as i32;
        let sw = (fonts.base * 1.1) as i32;
        let (x, mut y) = at;
        let swatch = |y: i32, colour: RGBColor, label: &str, hollow: bool| {
            let rect = [(x, y), (x + sw, y + sw)];
            if hollow {
                root.draw(&Rectangle::new(rect, colour.stroke_width(2)))
            } else {
                root.draw(&Rectangle::new(rect, colour.filled()))
            }
            .and_then(|_| {
                root.draw(&Text::new(
                    label.to_string(),
                    (x + sw + sw / 2, y + sw / 8),
                    fonts.label(),
                ))
            })
            .map_err(draw_err)
        };
        swatch(y, palette::PASSIVE, "passive voxel", false)?;
        y += step;
        if self.legend.colouring == Colouring::Material {
            swatch(y, palette::CONTRACTILE, "contractile voxel", false)?;
            y += step;
        }
        if self.legend.rest_shown {
            swatch(y, palette::REST_OUTLINE, "rest shape", true)?;
            y += step;
        }
        swatch(y, palette::WALL, "fixed end (x = 0)", false)?;
        y += step;
        if self.legend.colouring == Colouring::Phase {
            y += step / 2;
            self.draw_phase_bar(root, (x, y), width)?;
            y += step * 4;
        }
        let axes = match self.legend.view {
            View::Side => "seen from the front: x right, z up",
            View::Top => "seen from above: x right, y up",
            View::Iso => "seen from front, above and free end",
        };
        root.draw(&Text::new(
            axes,
            (x, y),
            fonts.label().color(&BLACK.mix(0.7)),
        ))
        .map_err(draw_err)
    }

    /// The cyclic colour map of contractile voxels: a bar over one period with ticks.
    fn draw_phase_bar<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        at: (i32, i32),
        width: i32,
    ) -> Result<(), FigureError> {
        let fonts = self.fonts;
        let (x, y) = at;
        root.draw(&Text::new(
            "contractile voxel: phase offset",
            (x, y),
            fonts.label(),
        ))
        .map_err(draw_err)?;
        let bar_top = y + (fonts.base * 1.5) as i32;
        let bar_h = (fonts.base * 1.2) as i32;
        let bar_w = (width - (fonts.base * 1.5) as i32).max(BAR_SEGMENTS as i32);
        for i in 0..BAR_SEGMENTS {
            let x0 = x + bar_w * i as i32 / BAR_SEGMENTS as i32;
            let x1 = x + bar_w * (i as i32 + 1) / BAR_SEGMENTS as i32;
            let colour = palette::cyclic((i as f64 + 0.5) / BAR_SEGMENTS as f64);
            root.draw(&Rectangle::new(
                [(x0, bar_top), (x1, bar_top + bar_h)],
                colour.filled(),
            ))
            .map_err(draw_err)?;
        }
        root.draw(&Rectangle::new(
            [(x, bar_top), (x + bar_w, bar_top + bar_h)],
            BLACK.mix(0.5).stroke_width(1),
        ))
        .map_err(draw_err)?;
        let ticks: [&str; 5] = match self.legend.phase_unit {
            PhaseUnit::Periods => ["0", "1/4", "1/2", "3/4", "1"],
            PhaseUnit::Radians => ["0", "\u{3c0}/2", "\u{3c0}", "3\u{3c0}/2", "2\u{3c0}"],
        };
        let style = fonts.label().pos(Pos::new(HPos::Center, VPos::Top));
        for (i, tick) in ticks.iter().enumerate() {
            let tx = x + bar_w * i as i32 / 4;
            root.draw(&PathElement::new(
                vec![(tx, bar_top + bar_h), (tx, bar_top + bar_h + 5)],
                BLACK.stroke_width(1),
            ))
            .map_err(draw_err)?;
            root.draw(&Text::new(
                tick.to_string(),
                (tx, bar_top + bar_h + 6),
                style.clone(),
            ))
            .map_err(draw_err)?;
        }
        let unit = match self.legend.phase_unit {
            PhaseUnit::Periods => "(periods; cyclic)",
            PhaseUnit::Radians => "(radians; cyclic)",
        };
        root.draw(&Text::new(
            unit,
            (x, bar_top + bar_h + (fonts.base * 1.6) as i32),
            fonts.label(),
        ))
        .map_err(draw_err)
    }
}
