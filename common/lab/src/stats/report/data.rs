//! The data model: named groups of finite numbers, in the order they were written.

use super::ReportError;

/// One named sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The group's name (a CSV header cell or a JSON key).
    pub name: String,
    /// Its values, in input order.
    pub values: Vec<f64>,
}

/// Validated groups: at least one, unique non-empty names, each non-empty and finite; with
/// `paired`, all of one length (row k of every group belongs to trial k).
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    groups: Vec<Group>,
    paired: bool,
}

impl Dataset {
    /// Validates `groups` (see [`Dataset`]).
    pub fn new(groups: Vec<Group>, paired: bool) -> Result<Self, ReportError> {
        if groups.is_empty() {
            return Err(ReportError::NoGroups);
        }
        for (k, g) in groups.iter().enumerate() {
            if g.name.trim().is_empty() {
                return Err(ReportError::EmptyName { index: k + 1 });
            }
            if groups[..k].iter().any(|h| h.name == g.name) {
                return Err(ReportError::DuplicateGroup {
                    name: g.name.clone(),
                });
            }
            if g.values.is_empty() {
                return Err(ReportError::EmptyGroup {
                    name: g.name.clone(),
                });
            }
            if let Some(i) = g.values.iter().position(|v| !v.is_finite()) {
                return Err(ReportError::NonFinite {
                    name: g.name.clone(),
                    index: i + 1,
                    value: g.values[i],
                });
            }
            if paired && g.values.len() != groups[0].values.len() {
                return Err(ReportError::Ragged {
                    first: groups[0].name.clone(),
                    first_len: groups[0].values.len(),
                    name: g.name.clone(),
                    len: g.values.len(),
                });
            }
        }
        Ok(Dataset { groups, paired })
    }

    /// The groups, in input order.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// Whether the groups are paired (equal lengths, row k of each is trial k).
    pub fn paired(&self) -> bool {
        self.paired
    }

    /// The groups' names, in input order.
    pub fn names(&self) -> Vec<&str> {
        self.groups.iter().map(|g| g.name.as_str()).collect()
    }
}
