//! The quick study (`experiments/quick.toml`) the end-to-end tests run, and what must be
//! identical between two runs of it: the report files that are pure functions of the trials.

use std::path::{Path, PathBuf};

/// The report files that are pure functions of the trials (report.md adds wall times).
pub const TABLES: [&str; 7] = [
    "table2.csv",
    "table2.md",
    "table3.csv",
    "curves.csv",
    "robustness.csv",
    "stats.json",
    "table3.md",
];

/// `experiments/quick.toml`: every designer, two scenarios, 2 trials × 3 generations × 6
/// genomes.
pub fn quick_spec() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml")
}

/// The [`TABLES`] of a finished study directory, by name.
///
/// # Panics
/// If one is missing.
pub fn tables(dir: &Path) -> Vec<(String, String)> {
    TABLES
        .iter()
        .map(|name| {
            let path = dir.join("report").join(name);
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            (name.to_string(), text)
        })
        .collect()
}

/// Asserts that two study directories have byte-identical [`TABLES`]; `what` names the
/// comparison in the message.
pub fn assert_same_tables(a: &Path, b: &Path, what: &str) {
    for ((name, x), (_, y)) in tables(a).into_iter().zip(tables(b)) {
        assert_eq!(x, y, "{what}: report/{name} differs");
    }
}
