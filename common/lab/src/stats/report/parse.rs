//! Reading a table of groups from CSV or JSON text (the caller reads the file).

use std::fmt;

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};

use super::{Dataset, Group, ReportError};

/// The format of an input table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputFormat {
    /// A header of group names, then one column of numbers per group. Cells are separated by
    /// commas and may be double-quoted; blank cells are skipped (an error when paired); empty
    /// lines are ignored.
    Csv,
    /// `{"groups": {"NAME": [numbers], ...}}`, groups in the order written.
    Json,
}

impl InputFormat {
    /// The format named by a file's extension (`.csv` or `.json`, any case).
    pub fn from_path(file: &str) -> Result<Self, ReportError> {
        let ext = file.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Ok(InputFormat::Csv),
            Some("json") => Ok(InputFormat::Json),
            _ => Err(ReportError::UnknownFormat {
                file: file.to_string(),
            }),
        }
    }
}

/// Parses `text` as `format` into a validated [`Dataset`].
pub fn parse(text: &str, format: InputFormat, paired: bool) -> Result<Dataset, ReportError> {
    match format {
        InputFormat::Csv => parse_csv(text, paired),
        InputFormat::Json => parse_json(text, paired),
    }
}

/// Parses the CSV form (see [`InputFormat::Csv`]).
pub fn parse_csv(text: &str, paired: bool) -> Result<Dataset, ReportError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = lines.next() else {
        return Err(ReportError::NoGroups);
    };
    let mut groups: Vec<Group> = split_fields(header, header_line)?
        .into_iter()
        .map(|name| Group {
            name,
            values: Vec::new(),
        })
        .collect();
    for (line, row) in lines {
        let cells = split_fields(row, line)?;
        if cells.len() > groups.len() {
            return Err(ReportError::Csv {
                line,
                column: groups.len() + 1,
                message: format!(
                    "{} cells in a row, but the header names {} groups",
                    cells.len(),
                    groups.len()
                ),
            });
        }
        for (c, group) in groups.iter_mut().enumerate() {
            let cell = cells.get(c).map(String::as_str).unwrap_or("");
            let at = |message: String| ReportError::Csv {
                line,
                column: c + 1,
                message,
            };
            if cell.is_empty() {
                if paired {
                    return Err(at(format!(
                        "blank cell in group {:?}: paired groups need a value in every row",
                        group.name
                    )));
                }
                continue;
            }
            let value: f64 = cell.parse().map_err(|_| {
                at(format!(
                    "{cell:?} in group {:?} is not a number",
                    group.name
                ))
            })?;
            if !value.is_finite() {
                return Err(at(format!(
                    "{cell:?} in group {:?} is not a finite number",
                    group.name
                )));
            }
            group.values.push(value);
        }
    }
    Dataset::new(groups, paired)
}

/// Splits one CSV line into trimmed cells; a cell may be "quoted" with "" for a quote.
fn split_fields(line: &str, line_no: usize) -> Result<Vec<String>, ReportError> {
    let mut cells = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
        let mut cell = String::new();
        if chars.next_if_eq(&'"').is_some() {
            loop {
                match chars.next() {
                    Some('"') if chars.next_if_eq(&'"').is_some() => cell.push('"'),
                    Some('"') => break,
                    Some(c) => cell.push(c),
                    None => {
                        return Err(ReportError::Csv {
                            line: line_no,
                            column: cells.len() + 1,
                            message: "unterminated quoted cell".into(),
                        })
                    }
                }
            }
            while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
            if chars.peek().is_some_and(|c| *c != ',') {
                return Err(ReportError::Csv {
                    line: line_no,
                    column: cells.len() + 1,
                    message: "text after a closing quote".into(),
                });
            }
        } else {
            while let Some(c) = chars.next_if(|c| *c != ',') {
                cell.push(c);
            }
            cell = cell.trim().to_string();
        }
        cells.push(cell);
        if chars.next().is_none() {
            return Ok(cells);
        }
    }
}

/// Parses the JSON form (see [`InputFormat::Json`]).
pub fn parse_json(text: &str, paired: bool) -> Result<Dataset, ReportError> {
    let file: GroupsFile = serde_json::from_str(text).map_err(|e| {
        let place = format!(" at line {} column {}", e.line(), e.column());
        let message = e.to_string();
        ReportError::Json {
            line: e.line(),
            column: e.column(),
            message: message.strip_suffix(&place).unwrap_or(&message).to_string(),
        }
    })?;
    Dataset::new(file.groups.0, paired)
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupsFile {
    groups: OrderedGroups,
}

/// The `groups` object, keeping its keys in the order written (serde_json's map would sort).
struct OrderedGroups(Vec<Group>);

impl<'de> Deserialize<'de> for OrderedGroups {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct GroupsVisitor;
        impl<'de> Visitor<'de> for GroupsVisitor {
            type Value = OrderedGroups;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object mapping group names to arrays of numbers")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut groups = Vec::new();
                while let Some((name, values)) = map.next_entry::<String, Vec<f64>>()? {
                    groups.push(Group { name, values });
                }
                Ok(OrderedGroups(groups))
            }
        }
        deserializer.deserialize_map(GroupsVisitor)
    }
}
