//! A reader for neat-python's INI config files (Python `configparser` syntax, as neat-python
//! uses it): `[section]` headers, `key = value` or `key: value`, full-line `#`/`;` comments,
//! indented continuation lines, keys case-insensitive.

use std::collections::BTreeMap;

use super::keys::Sections;
use crate::error::EvoError;

fn syntax(line: usize, problem: impl Into<String>) -> EvoError {
    EvoError::Config {
        field: format!("line {line}"),
        problem: problem.into(),
    }
}

/// Splits the text into sections of raw string values.
pub(crate) fn parse(text: &str) -> Result<Sections, EvoError> {
    let mut sections: Sections = BTreeMap::new();
    let mut current: Option<String> = None;
    let mut last_key: Option<String> = None;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') || trimmed.starts_with(';') {
            continue;
        }
        if raw.starts_with([' ', '\t']) {
            if let (Some(section), Some(key)) = (&current, &last_key) {
                let value = sections
                    .get_mut(section)
                    .and_then(|s| s.get_mut(key))
                    .ok_or_else(|| syntax(line_no, "continuation line without a key"))?;
                if !value.is_empty() {
                    value.push(' ');
                }
                value.push_str(trimmed);
                continue;
            }
        }
        if let Some(rest) = trimmed.strip_prefix('[') {
            let name = rest
                .strip_suffix(']')
                .ok_or_else(|| syntax(line_no, format!("malformed section header {trimmed:?}")))?
                .trim()
                .to_string();
            if sections.contains_key(&name) {
                return Err(syntax(line_no, format!("section [{name}] appears twice")));
            }
            sections.insert(name.clone(), BTreeMap::new());
            current = Some(name);
            last_key = None;
            continue;
        }
        let Some(section) = &current else {
            return Err(syntax(line_no, "a key before the first [section] header"));
        };
        let split = trimmed
            .find(['=', ':'])
            .ok_or_else(|| syntax(line_no, format!("expected `key = value`, got {trimmed:?}")))?;
        let key = trimmed[..split].trim().to_lowercase();
        let value = trimmed[split + 1..].trim().to_string();
        if key.is_empty() {
            return Err(syntax(line_no, "empty key"));
        }
        let entries = sections.get_mut(section).expect("current section exists");
        if entries.insert(key.clone(), value).is_some() {
            return Err(syntax(
                line_no,
                format!("key {key} appears twice in [{section}]"),
            ));
        }
        last_key = Some(key);
    }
    Ok(sections)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_keys_comments_and_continuations() {
        let s = parse("# c\n[A]\nKey = 1\nb: two words\n  more\n; x\n[B]\nc =\n").unwrap();
        assert_eq!(s["A"]["key"], "1");
        assert_eq!(s["A"]["b"], "two words more");
        assert_eq!(s["B"]["c"], "");
    }

    #[test]
    fn syntax_errors_name_the_line() {
        let e = parse("[A]\nx = 1\nx = 2\n").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("twice"), "{e}");
        let e = parse("x = 1\n").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
        let e = parse("[A\n").unwrap_err().to_string();
        assert!(e.contains("malformed"), "{e}");
    }
}
