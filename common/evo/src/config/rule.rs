//! The checks a key's value must pass (a key's `rule` in the table): the test itself, its
//! description for the key table, and an out-of-range text the key test feeds each key.

use super::*;

/// A check on one key's typed value.
pub(crate) struct Rule<T> {
    /// Ok, or the problem (without the key; the validator adds `[Section] key`).
    pub(crate) test: fn(&T) -> Result<(), String>,
    /// What the rule requires, for the key table ("" when anything the type reads is valid).
    pub(crate) doc: &'static str,
    /// A text the type reads but the rule (or the reader's own range) rejects, if there is one.
    pub(crate) bad: Option<&'static str>,
}

/// Any value the type reads.
pub(crate) fn unchecked<T>() -> Rule<T> {
    Rule {
        test: |_| Ok(()),
        doc: "",
        bad: None,
    }
}

/// A probability: in [0, 1].
pub(crate) fn probability() -> Rule<f64> {
    Rule {
        test: |&v| in_unit(v),
        doc: "in [0, 1]",
        bad: Some("1.5"),
    }
}

fn in_unit(v: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(format!("{v} is outside [0, 1]"))
    }
}

/// A finite number (the readers never produce another; configs built in code may).
pub(crate) fn finite() -> Rule<f64> {
    Rule {
        test: |&v| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{v} is not finite"))
            }
        },
        doc: "finite",
        bad: Some("inf"),
    }
}

/// The fitness threshold: finite.
pub(crate) fn finite_threshold() -> Rule<f64> {
    Rule {
        test: |v| {
            if v.is_finite() {
                Ok(())
            } else {
                Err("must be finite".into())
            }
        },
        ..finite()
    }
}

/// A finite number ≥ 0.
pub(crate) fn non_negative() -> Rule<f64> {
    Rule {
        test: |&v| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{v} must be finite and ≥ 0"))
            }
        },
        doc: "finite, ≥ 0",
        bad: Some("-0.5"),
    }
}

/// A finite number > 0.
pub(crate) fn positive() -> Rule<f64> {
    Rule {
        test: |&t| {
            if t > 0.0 && t.is_finite() {
                Ok(())
            } else {
                Err(format!("{t} must be finite and > 0"))
            }
        },
        doc: "finite, > 0",
        bad: Some("-1"),
    }
}

/// A fraction in (0, 1].
pub(crate) fn open_unit() -> Rule<f64> {
    Rule {
        test: |&s| {
            if s > 0.0 && s <= 1.0 {
                Ok(())
            } else {
                Err(format!("{s} is outside (0, 1]"))
            }
        },
        doc: "in (0, 1]",
        bad: Some("0"),
    }
}

/// A count of at least 1.
pub(crate) fn at_least_one<T: Copy + PartialOrd + From<u8>>() -> Rule<T> {
    Rule {
        test: |&v| {
            if v >= T::from(1) {
                Ok(())
            } else {
                Err("must be at least 1".into())
            }
        },
        doc: "≥ 1",
        bad: Some("0"),
    }
}

/// A non-empty list.
pub(crate) fn non_empty<T>() -> Rule<Vec<T>> {
    Rule {
        test: |v| {
            if v.is_empty() {
                Err("needs at least one option".into())
            } else {
                Ok(())
            }
        },
        doc: "at least one",
        bad: Some(""),
    }
}

/// A partial scheme's fraction is a probability.
pub(crate) fn connection_fraction() -> Rule<InitialConnection> {
    Rule {
        test: |c| c.fraction().map_or(Ok(()), in_unit),
        doc: "fraction F in [0, 1]",
        bad: Some("partial_direct 1.5"),
    }
}
