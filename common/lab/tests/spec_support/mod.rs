//! Specs shared by the spec and the quick-experiment tests.

/// A HyperNEAT study over a substrate grid (two hidden layouts × ReLU and tanh) on
/// `builtin:bender`, two trials of 2 × 6: small enough to run whole in a test.
pub const SUBSTRATE_GRID: &str = r#"
name = "t"
algorithms = ["hyperneat"]
trials = 2
generations = 2
population = 6
profile = "paper"
base_seed = 5

[[scenarios]]
name = "a"
morphologies = ["builtin:bender"]

[substrate_grid]
hidden = [[2], [3, 2]]
activation = ["relu", "tanh"]
"#;
