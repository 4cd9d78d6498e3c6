//! The one error type of the statistical tests: bad input is a value, never a panic or a NaN.

/// Why a statistical test could not be computed on its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// A sample (or a group) has no values.
    #[error("sample {sample} is empty")]
    Empty {
        /// Index of the sample among the test's inputs (0 for a one-sample test).
        sample: usize,
    },
    /// A value is NaN or infinite.
    #[error("sample {sample}, value {index}: {value} is not a finite number")]
    NonFinite {
        /// Index of the sample among the test's inputs.
        sample: usize,
        /// Index of the value inside its sample (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Fewer values than the test needs.
    #[error("{test} needs at least {need} values, got {got}")]
    TooFew {
        /// The test that refused.
        test: &'static str,
        /// The minimum it needs.
        need: usize,
        /// What it got.
        got: usize,
    },
    /// More values than the test's approximation covers.
    #[error("{test} is defined for at most {max} values, got {got}")]
    TooMany {
        /// The test that refused.
        test: &'static str,
        /// The maximum it accepts.
        max: usize,
        /// What it got.
        got: usize,
    },
    /// Every value is the same, so the statistic is undefined (0/0).
    #[error("{test} is undefined when all values are identical")]
    Constant {
        /// The test that refused.
        test: &'static str,
    },
    /// The two samples of a paired test differ in length.
    #[error("paired samples differ in length: {x} and {y}")]
    LengthMismatch {
        /// Length of the first sample.
        x: usize,
        /// Length of the second sample.
        y: usize,
    },
    /// Every paired difference is zero: nothing is left to rank.
    #[error("wilcoxon: every paired difference is zero")]
    AllZeroDifferences,
    /// A multi-sample test got too few samples.
    #[error("{test} needs at least {need} groups, got {got}")]
    TooFewGroups {
        /// The test that refused.
        test: &'static str,
        /// The minimum number of groups.
        need: usize,
        /// What it got.
        got: usize,
    },
}
