//! [`Figure`]: a drawing that renders to a pixel buffer, PNG bytes, SVG text or a file. What it
//! draws is a [`Drawing`], implemented by each figure kind above this layer.

use std::path::Path;
use std::sync::Arc;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{draw_err, FigureError};
use super::{chart, font};

/// What a figure draws: each figure kind implements it ([`impl_drawing`]), so the canvas knows
/// no kind. One method per backend a figure renders to (a trait object cannot take the generic
/// backend).
pub(crate) trait Drawing: std::fmt::Debug + Send + Sync {
    /// Draws on a pixel buffer.
    fn on_bitmap(&self, area: &DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), FigureError>;
    /// Draws into an SVG document.
    fn on_svg(&self, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), FigureError>;
}

/// Implements [`Drawing`] for a type with a method
/// `fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), FigureError>`.
macro_rules! impl_drawing {
    ($kind:ty) => {
        impl $crate::figures::canvas::Drawing for $kind {
            fn on_bitmap(
                &self,
                area: &::plotters::prelude::DrawingArea<
                    ::plotters::prelude::BitMapBackend<'_>,
                    ::plotters::coord::Shift,
                >,
            ) -> Result<(), $crate::figures::FigureError> {
                self.draw(area)
            }

            fn on_svg(
                &self,
                area: &::plotters::prelude::DrawingArea<
                    ::plotters::prelude::SVGBackend<'_>,
                    ::plotters::coord::Shift,
                >,
            ) -> Result<(), $crate::figures::FigureError> {
                self.draw(area)
            }
        }
    };
}
pub(crate) use impl_drawing;

/// Figures of one width stacked top to bottom, under a title band when there is a title.
#[derive(Clone, Debug)]
struct Column {
    title: Option<(String, chart::Fonts)>,
    /// Each part's height in pixels and what it draws.
    parts: Vec<(u32, Arc<dyn Drawing>)>,
}

impl Column {
    /// Draws the title band, then each part with `part` (the backend's method of [`Drawing`]).
    fn draw_with<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        part: impl Fn(&dyn Drawing, &DrawingArea<DB, Shift>) -> Result<(), FigureError>,
    ) -> Result<(), FigureError> {
        let mut rest = match &self.title {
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
        for (height, scene) in &self.parts {
            let (area, below) = rest.split_vertically(*height);
            part(scene.as_ref(), &area)?;
            rest = below;
        }
        Ok(())
    }
}

impl Drawing for Column {
    fn on_bitmap(&self, area: &DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), FigureError> {
        self.draw_with(area, |scene, area| scene.on_bitmap(area))
    }

    fn on_svg(&self, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), FigureError> {
        self.draw_with(area, |scene, area| scene.on_svg(area))
    }
}

/// A figure ready to render: its size in pixels and what it draws.
#[derive(Clone, Debug)]
pub struct Figure {
    width: u32,
    height: u32,
    scene: Arc<dyn Drawing>,
}

impl Figure {
    pub(crate) fn new(width: u32, height: u32, scene: impl Drawing + 'static) -> Figure {
        Figure {
            width,
            height,
            scene: Arc::new(scene),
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
        Ok(Figure::new(width, height, Column { title, parts }))
    }

    /// Width and height in pixels (of the PNG; the SVG's user units).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Draws the figure on a white `root` with `scene` (the backend's method of [`Drawing`]).
    fn frame<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        scene: impl FnOnce(&DrawingArea<DB, Shift>) -> Result<(), FigureError>,
    ) -> Result<(), FigureError> {
        if !font::ensure() {
            return Err(FigureError::Font);
        }
        root.fill(&WHITE).map_err(draw_err)?;
        scene(root)?;
        root.present().map_err(draw_err)
    }

    /// The figure as 8-bit RGB pixels, row by row from the top (`3 · width · height` bytes).
    pub fn rgb(&self) -> Result<Vec<u8>, FigureError> {
        let mut buffer = vec![255u8; 3 * self.width as usize * self.height as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (self.width, self.height))
                .into_drawing_area();
            Figure::frame(&root, |area| self.scene.on_bitmap(area))?;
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
            Figure::frame(&root, |area| self.scene.on_svg(area))?;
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
