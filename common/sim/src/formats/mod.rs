//! Readers and writers of morphology and phase-offset formats. Parsers take `&str`; writers
//! return `String`; every morphology parser's result is validated.

pub mod offsets;
pub mod paper_json;
pub mod vxa;
