//! The fuzz targets' shared code: [`checks`] (the properties, also replayed by the ordinary
//! test suite) and [`hostile`] (structure-aware inputs built with `arbitrary`).

pub mod checks;
pub mod hostile;
