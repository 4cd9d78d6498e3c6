//! Text formats of morphologies and phase offsets. Parsers take `&str`, writers return `String`;
//! every morphology parser validates what it builds.

pub mod offsets;
pub mod vxa;
