//! The TOML form of a NEAT config: the neat-python sections and keys, with TOML values.

use std::collections::BTreeMap;

use super::keys::Sections;
use crate::error::EvoError;

/// Parses TOML text into raw sections.
pub(crate) fn parse(text: &str) -> Result<Sections, EvoError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| EvoError::Config {
            field: "TOML".into(),
            problem: match e.span() {
                Some(_) => e.to_string(),
                // The parser gives no position for nesting beyond its recursion limit: find
                // the line where the limit is first reached.
                None => format!(
                    "{}: tables, arrays or dotted keys nest too deep, on line {}",
                    e.message().trim(),
                    line_of_unlocated_error(text)
                ),
            },
        })?;
    sections(&table)
}

/// The 1-based line of `text` on which parsing first fails with an error that has no position
/// (the parser's recursion limit): the first line whose prefix of the document fails so.
fn line_of_unlocated_error(text: &str) -> usize {
    let mut end = 0;
    let mut lines = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        end += line.len();
        lines = i + 1;
        if let Err(e) = text[..end].parse::<toml::Table>() {
            if e.span().is_none() {
                return lines;
            }
        }
    }
    lines.max(1)
}

/// Converts a parsed TOML table (one sub-table per section) into raw sections.
pub(crate) fn sections(table: &toml::Table) -> Result<Sections, EvoError> {
    let mut out: Sections = BTreeMap::new();
    for (name, value) in table {
        let toml::Value::Table(entries) = value else {
            return Err(EvoError::Config {
                field: name.clone(),
                problem: "expected a section (a TOML table)".into(),
            });
        };
        let mut section = BTreeMap::new();
        for (key, value) in entries {
            let text = match value {
                toml::Value::String(s) => s.clone(),
                toml::Value::Integer(i) => i.to_string(),
                toml::Value::Float(f) => f.to_string(),
                toml::Value::Boolean(b) => b.to_string(),
                toml::Value::Array(items) => {
                    let mut names = Vec::with_capacity(items.len());
                    for item in items {
                        match item {
                            toml::Value::String(s) => names.push(s.clone()),
                            other => {
                                return Err(EvoError::Config {
                                    field: format!("[{name}] {key}"),
                                    problem: format!("array items must be strings, got {other}"),
                                })
                            }
                        }
                    }
                    names.join(" ")
                }
                other => {
                    return Err(EvoError::Config {
                        field: format!("[{name}] {key}"),
                        problem: format!("unsupported value {other}"),
                    })
                }
            };
            section.insert(key.to_lowercase(), text);
        }
        out.insert(name.clone(), section);
    }
    Ok(out)
}
