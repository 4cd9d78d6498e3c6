//! The paper's published numbers, to print beside ours: Table 2 (mean best displacement in
//! voxel lengths, per scenario and algorithm) and Table 3 (the fittest controllers' size).
//! Scenarios are matched by name (`bha1`, `bha2`, `bha3`, `set9`); the paper's designers are
//! the GA, NEAT and HyperNEAT; other cells have no paper value.

use crate::experiment::cell::CellId;
use crate::run::designer::AlgorithmKind;

/// The paper's Table 2 value of a cell.
pub fn table2(cell: &CellId) -> Option<f64> {
    let row = match cell.scenario.as_str() {
        "bha1" => [0.0896, 0.0999, 0.0996],
        "bha2" => [0.1188, 0.1485, 0.1480],
        "bha3" => [0.1202, 0.1485, 0.1479],
        "set9" => [0.0957, 0.1186, 0.1182],
        _ => return None,
    };
    match cell.algorithm {
        AlgorithmKind::Ga => Some(row[0]),
        AlgorithmKind::Neat => Some(row[1]),
        AlgorithmKind::HyperNeat => Some(row[2]),
        // The paper ran only these three.
        _ => None,
    }
}

/// The paper's Table 3: (hidden nodes, connections) of the fittest controller of `algorithm`.
pub fn table3(algorithm: AlgorithmKind) -> Option<(u32, u32)> {
    match algorithm {
        AlgorithmKind::Neat => Some((2, 3)),
        AlgorithmKind::HyperNeat => Some((13, 36)),
        // The paper counts no other designer's controllers.
        _ => None,
    }
}

/// The paper's ranking of the algorithms (Section 4: Kruskal–Wallis and Dunn).
pub const RANKING: &str = "NEAT > HyperNEAT > SGA";
