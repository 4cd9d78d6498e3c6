//! A morphology search (`bha-server morphology search`): CPPN-NEAT designs BHA morphologies
//! inside the constraints the paper's published BHAs share, scored by their tip displacement
//! under a fixed uniform-phase controller, evaluated through the same [`crate::Evaluator`] (the
//! coordinator and its workers) as controller evolution; the best distinct designs are kept.
//!
//! * [`constraints`] — what every design satisfies (lattice, passive shell, fixed end,
//!   connectivity, voxel count), and its check.
//! * [`cppn`] — genome → design: the CPPN queried at every interior cell.
//! * [`distinct`] — the difference measure and the archive of the best distinct designs.
//! * [`config`] — [`SearchConfig`], the resolved settings.
//! * [`search`] — [`SearchState`]: one generation at a time, serialisable (the checkpoint).
//! * [`files`] — the search directory.
//! * [`driver`] — start, resume and run a search in a directory, with progress.

pub mod config;
pub mod constraints;
pub mod cppn;
pub mod distinct;
pub mod driver;
pub mod files;
pub mod search;

pub use config::SearchConfig;
pub use constraints::Constraints;
pub use search::{SearchError, SearchState};
