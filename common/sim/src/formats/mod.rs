//! Readers and writers of morphology formats. Parsers take `&str`; writers return `String`.

pub mod paper_json;
