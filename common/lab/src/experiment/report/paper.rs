//! The paper's published numbers, to print beside ours: Table 2 (mean best displacement in
//! voxel lengths, per scenario and algorithm) and Table 3 (the fittest controllers' size).
//! Scenarios are matched by name (`bha1`, `bha2`, `bha3`, `set9`), algorithms by `ga`, `neat`,
//! `hyperneat`; other names have no paper value.

/// The paper's Table 2 value of `algorithm` on `scenario`.
pub fn table2(scenario: &str, algorithm: &str) -> Option<f64> {
    let row = match scenario {
        "bha1" => [0.0896, 0.0999, 0.0996],
        "bha2" => [0.1188, 0.1485, 0.1480],
        "bha3" => [0.1202, 0.1485, 0.1479],
        "set9" => [0.0957, 0.1186, 0.1182],
        _ => return None,
    };
    match algorithm {
        "ga" => Some(row[0]),
        "neat" => Some(row[1]),
        "hyperneat" => Some(row[2]),
        _ => None,
    }
}

/// The paper's Table 3: (hidden nodes, connections) of the fittest controller of `algorithm`.
pub fn table3(algorithm: &str) -> Option<(u32, u32)> {
    match algorithm {
        "neat" => Some((2, 3)),
        "hyperneat" => Some((13, 36)),
        _ => None,
    }
}

/// The paper's ranking of the algorithms (Section 4: Kruskal–Wallis and Dunn).
pub const RANKING: &str = "NEAT > HyperNEAT > SGA";
