//! Errors of reading a table of groups: each names the place in the input.

/// Why a table of groups could not be read or analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// The file name does not say CSV or JSON.
    #[error("{file}: unknown format (expected a .csv or .json file)")]
    UnknownFormat {
        /// The file name as given.
        file: String,
    },
    /// An output format other than `text` or `json`.
    #[error("unknown output format {0:?} (expected text or json)")]
    UnknownOutput(String),
    /// A CSV cell or row is wrong.
    #[error("line {line}, column {column}: {message}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// 1-based column (field) number.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The JSON is malformed or has the wrong shape.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line number.
        line: usize,
        /// 1-based column (character) number.
        column: usize,
        /// What is wrong (serde_json's message).
        message: String,
    },
    /// There is no group at all.
    #[error("no groups: the input needs at least one named column of numbers")]
    NoGroups,
    /// A group name is empty.
    #[error("group {index} has an empty name")]
    EmptyName {
        /// 1-based position of the group.
        index: usize,
    },
    /// Two groups share a name.
    #[error("group {name:?} appears twice")]
    DuplicateGroup {
        /// The repeated name.
        name: String,
    },
    /// A group has no values.
    #[error("group {name:?} has no values")]
    EmptyGroup {
        /// The group.
        name: String,
    },
    /// A value is NaN or infinite.
    #[error("group {name:?}, value {index}: {value} is not a finite number")]
    NonFinite {
        /// The group.
        name: String,
        /// 1-based position of the value in its group.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Paired groups of different lengths.
    #[error("paired groups must have equal length: {first:?} has {first_len} values, {name:?} has {len}")]
    Ragged {
        /// The first group.
        first: String,
        /// Its length.
        first_len: usize,
        /// The group whose length differs.
        name: String,
        /// Its length.
        len: usize,
    },
}
