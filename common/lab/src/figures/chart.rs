//! Drawing helpers shared by the chart figures: text styles, axis ranges, series lines.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{draw_err, FigureError};
use super::font::FAMILY;

/// Text styles derived from one base size in pixels.
#[derive(Clone, Copy, Debug)]
pub struct Fonts {
    /// Tick labels and legends.
    pub base: f64,
}

impl Fonts {
    /// Tick labels and legend entries.
    pub fn label(&self) -> TextStyle<'static> {
        (FAMILY, self.base).into_font().color(&BLACK)
    }

    /// Axis descriptions.
    pub fn axis(&self) -> TextStyle<'static> {
        (FAMILY, self.base * 1.1).into_font().color(&BLACK)
    }

    /// Panel captions.
    pub fn caption(&self) -> TextStyle<'static> {
        (FAMILY, self.base * 1.25)
            .into_font()
            .style(FontStyle::Bold)
            .color(&BLACK)
    }

    /// The title of a whole figure.
    pub fn title(&self) -> TextStyle<'static> {
        Fonts::title_sized(self.title_size())
    }

    /// The title's font size in pixels.
    fn title_size(&self) -> f64 {
        self.base * 1.5
    }

    /// The title's bold face at `size` pixels.
    fn title_sized(size: f64) -> TextStyle<'static> {
        (FAMILY, size)
            .into_font()
            .style(FontStyle::Bold)
            .color(&BLACK)
    }

    /// Pixels between a figure's edge and its title's text.
    pub fn title_margin(&self) -> f64 {
        self.base * 0.75
    }

    /// Pixels reserved for a figure title.
    pub fn title_px(&self) -> u32 {
        (self.base * 3.0) as u32
    }
}

/// `[lo, hi]` widened by `pad` of its span on both sides (a unit span around a single value).
pub fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let half = if lo == 0.0 { 0.5 } else { lo.abs() * 0.1 };
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// Draws the figure title in the top band of `root` and returns the area below it.
pub fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    fonts: Fonts,
) -> Result<DrawingArea<DB, Shift>, FigureError> {
    root.titled(title, fitted_title(root, title, fonts))
        .map_err(draw_err)
}

/// The title style for `title` drawn across `area`: the figure title's font, made smaller when
/// the text would not fit the width with a margin on both sides (a long title, e.g. one naming
/// a run's seed, would otherwise be cut off at the edges).
pub fn fitted_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    fonts: Fonts,
) -> TextStyle<'static> {
    let room = f64::from(area.dim_in_pixel().0) - 2.0 * fonts.title_margin();
    let style = fonts.title();
    match area.estimate_text_size(title, &style) {
        Ok((width, _)) if f64::from(width) > room && room > 0.0 => {
            Fonts::title_sized(fonts.title_size() * room / f64::from(width))
        }
        _ => style,
    }
}

/// Splits a list of optional points into runs of consecutive present values (a missing value
/// breaks the line instead of being drawn as zero).
pub fn segments(points: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in points {
        match y {
            Some(y) => out.last_mut().expect("never empty").push((x, y)),
            None if !out.last().expect("never empty").is_empty() => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_break_lines() {
        let s = segments(&[
            (0.0, Some(1.0)),
            (1.0, None),
            (2.0, Some(2.0)),
            (3.0, Some(3.0)),
        ]);
        assert_eq!(s, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn padding_handles_flat_ranges() {
        assert_eq!(padded(0.0, 1.0, 0.1), (-0.1, 1.1));
        assert_eq!(padded(0.0, 0.0, 0.1), (-0.5, 0.5));
        assert_eq!(padded(f64::NAN, 1.0, 0.1), (0.0, 1.0));
    }
}
