//! Input validation shared by every test: non-empty samples of finite numbers.

use super::StatsError;

/// Checks that sample number `sample` is non-empty and holds finite numbers only.
pub(crate) fn finite_sample(values: &[f64], sample: usize) -> Result<(), StatsError> {
    if values.is_empty() {
        return Err(StatsError::Empty { sample });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(StatsError::NonFinite {
            sample,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Checks every group with [`finite_sample`] and that there are at least two of them.
pub(crate) fn groups(groups: &[&[f64]], test: &'static str) -> Result<(), StatsError> {
    if groups.len() < 2 {
        return Err(StatsError::TooFewGroups {
            test,
            need: 2,
            got: groups.len(),
        });
    }
    groups
        .iter()
        .enumerate()
        .try_for_each(|(i, g)| finite_sample(g, i))
}
