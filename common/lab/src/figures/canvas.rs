//! [`Figure`]: a drawing that renders to a pixel buffer, PNG bytes, SVG text or a file.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use super::{actuator, chart, curves, font, violins};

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

/// What a figure draws (one variant per figure kind).
#[derive(Clone, Debug)]
pub(crate) enum Scene {
    Curves(curves::Panels),
    Violins(violins::Violins),
    Actuator(actuator::Scene),
    /// Figures stacked top to bottom under an optional title.
    Column(Column),
}

/// Figures of one width stacked top to bottom, under a title band when there is a title.
#[derive(Clone, Debug)]
pub(crate) struct Column {
    title: Option<(String, chart::Fonts)>,
    /// Each part's height in pixels and what it draws.
    parts: Vec<(u32, Scene)>,
}

impl Scene {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        match self {
            Scene::Curves(p) => p.draw(area),
            Scene::Violins(v) => v.draw(area),
            Scene::Actuator(a) => a.draw(area),
            Scene::Column(c) => {
                let mut rest = match &c.title {
                    Some((title, fonts)) => {
                        let (band, below) = area.split_vertically(fonts.title_px());
                        let margin = fonts.title_margin() as i32;
                        band.draw(&Text::new(
                            title.clone(),
                            (margin, margin),
                            chart::fitted_title(&band, title, *fonts),
                        ))
                        .map_err(draw_err)?;
                        below
                    }
                    None => area.clone(),
                };
                for (height, scene) in &c.parts {
                    let (part, below) = rest.split_vertically(*height);
                    scene.draw(&part)?;
                    rest = below;
                }
                Ok(())
            }
        }
    }
}

/// A figure ready to render: its size in pixels and what it draws.
#[derive(Clone, Debug)]
pub struct Figure {
    width: u32,
    height: u32,
    scene: Scene,
}

impl Figure {
    pub(crate) fn new(width: u32, height: u32, scene: Scene) -> Figure {
        Figure {
            width,
            height,
            scene,
        }
    }

    /// Stacks `parts` top to bottom in one figure, under `title` (a band of `font_px`-based
    /// text) when given. Every part must have the same width.
    pub fn column(
        title: Option<&str>,
        font_px: f64,
        parts: Vec<Figure>,
    ) -> Result<Figure, FigureError> {
        let Some(width) = parts.first().map(|p| p.width) else {
            return Err(FigureError::NoData("a column of no figures".into()));
        };
        if let Some(p) = parts.iter().find(|p| p.width != width) {
            return Err(FigureError::Invalid(format!(
                "a column of figures {width} and {} px wide",
                p.width
            )));
        }
        let fonts = chart::Fonts { base: font_px };
        let title = title.map(|t| (t.to_string(), fonts));
        let height = title.as_ref().map_or(0, |_| fonts.title_px())
            + parts.iter().map(|p| p.height).sum::<u32>();
        let parts = parts.into_iter().map(|p| (p.height, p.scene)).collect();
        Ok(Figure::new(
            width,
            height,
            Scene::Column(Column { title, parts }),
        ))
    }

    /// Width and height in pixels (of the PNG; the SVG's user units).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        if !font::ensure() {
            return Err(FigureError::Font);
        }
        root.fill(&WHITE).map_err(draw_err)?;
        self.scene.draw(root)?;
        root.present().map_err(draw_err)
    }

    /// The figure as 8-bit RGB pixels, row by row from the top (`3 · width · height` bytes).
    pub fn rgb(&self) -> Result<Vec<u8>, FigureError> {
        let mut buffer = vec![255u8; 3 * self.width as usize * self.height as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (self.width, self.height))
                .into_drawing_area();
            self.draw(&root)?;
        }
        Ok(buffer)
    }

    /// The figure as PNG bytes (8-bit RGB).
    pub fn png(&self) -> Result<Vec<u8>, FigureError> {
        encode_png(&self.rgb()?, self.width, self.height)
    }

    /// The figure as an SVG document (text as `<text>` elements in the font family
    /// `sans-serif`).
    pub fn svg(&self) -> Result<String, FigureError> {
        let mut out = String::new();
        {
            let root =
                SVGBackend::with_string(&mut out, (self.width, self.height)).into_drawing_area();
            self.draw(&root)?;
        }
        Ok(out)
    }

    /// Writes the PNG to `path` (through a temporary file beside it, then a rename).
    pub fn write_png(&self, path: &Path) -> Result<(), FigureError> {
        write_atomically(path, &self.png()?)
    }

    /// Writes the SVG to `path` (through a temporary file beside it, then a rename).
    pub fn write_svg(&self, path: &Path) -> Result<(), FigureError> {
        write_atomically(path, self.svg()?.as_bytes())
    }

    /// Writes a PNG or an SVG, as the extension of `path` says (`.png`, `.svg`).
    pub fn write(&self, path: &Path) -> Result<(), FigureError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("png") => self.write_png(path),
            Some(e) if e.eq_ignore_ascii_case("svg") => self.write_svg(path),
            _ => Err(FigureError::Extension(path.display().to_string())),
        }
    }
}

/// Encodes 8-bit RGB pixels as PNG.
pub(crate) fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder
            .write_header()
            .map_err(|e| FigureError::Encode(e.to_string()))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| FigureError::Encode(e.to_string()))?;
    }
    Ok(out)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it: no partial output file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    crate::files::write_atomic(path, bytes).map_err(|e| FigureError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(format!("{e:#}")),
    })
}
