//! The embedded font: DejaVu Sans (from the `dejavu` crate, Bitstream Vera licence), registered
//! with plotters' `ab_glyph` text renderer under the family name every figure uses. No system
//! font and no fontconfig is consulted.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// The family name the figures ask for.
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font once per process; false if the font data could not be read
/// (it is the crate's own file, so this does not happen in practice, but it is not a panic).
pub fn ensure() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        let normal =
            plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let bold = plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold());
        normal.is_ok() && bold.is_ok()
    })
}
