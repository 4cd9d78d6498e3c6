//! Phase-offset files: one number per lattice cell, in z, y, x order (x fastest).
//!
//! Two spellings are accepted: plain numbers separated by whitespace and/or single commas
//! (`0.1, 0.2 0.3`), or one JSON array of numbers (`[0.1, 0.2, 0.3]`). The writer produces the
//! plain form, one lattice row (fixed y and z) per line and a blank line between layers, with
//! each value in Rust's shortest round-trip spelling, so reading back gives the same bits.

use thiserror::Error;

/// Why a phase-offset text cannot be read.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum OffsetsError {
    /// A token is not a number.
    #[error("value {position} (line {line}, column {column}): {token:?} is not a number")]
    NotANumber {
        position: usize,
        line: usize,
        column: usize,
        token: String,
    },
    /// Two commas with no value between them.
    #[error("line {line}, column {column}: empty value between two commas")]
    EmptyValue { line: usize, column: usize },
    /// A value is NaN or infinite.
    #[error("value {position} (line {line}, column {column}): {token:?} is not a finite number")]
    NotFinite {
        position: usize,
        line: usize,
        column: usize,
        token: String,
    },
    /// The text starts with `[` but is not a JSON array of numbers.
    #[error("JSON array: {0}")]
    Json(String),
    /// A JSON array element is not a number.
    #[error("JSON array element {position}: {found} is not a number")]
    JsonNotANumber { position: usize, found: String },
    /// The number of values differs from the number of lattice cells.
    #[error(
        "expected {expected} values (one per cell of the {nx} × {ny} × {nz} lattice, z, y, x order), \
         found {found}"
    )]
    Count {
        expected: usize,
        found: usize,
        nx: usize,
        ny: usize,
        nz: usize,
    },
}

/// Reads a phase-offset text for a lattice of `dims` (x, y, z) cells. Positions in errors count
/// values from 1; lines and columns count from 1 (columns in characters).
pub fn parse_offsets(text: &str, dims: [usize; 3]) -> Result<Vec<f64>, OffsetsError> {
    let values = if text.trim_start().starts_with('[') {
        parse_json(text)?
    } else {
        parse_plain(text)?
    };
    let expected = dims.iter().product();
    if values.len() != expected {
        let [nx, ny, nz] = dims;
        return Err(OffsetsError::Count {
            expected,
            found: values.len(),
            nx,
            ny,
            nz,
        });
    }
    Ok(values)
}

/// Writes `offsets` (one per cell of a `dims` lattice, z, y, x order) in the plain form.
///
/// A slice whose length is not a whole number of rows is written with a short last row.
pub fn write_offsets(offsets: &[f64], dims: [usize; 3]) -> String {
    let row = dims[0].max(1);
    let layer = row * dims[1].max(1);
    let mut out = String::with_capacity(offsets.len() * 12);
    for (i, value) in offsets.iter().enumerate() {
        if i > 0 {
            out.push_str(if i % layer == 0 {
                "\n\n"
            } else if i % row == 0 {
                "\n"
            } else {
                " "
            });
        }
        out.push_str(&format!("{value:?}"));
    }
    out.push('\n');
    out
}

fn parse_json(text: &str) -> Result<Vec<f64>, OffsetsError> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| OffsetsError::Json(e.to_string()))?;
    let serde_json::Value::Array(items) = value else {
        return Err(OffsetsError::Json(
            "the text is not a JSON array".to_owned(),
        ));
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            item.as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| OffsetsError::JsonNotANumber {
                    position: i + 1,
                    found: item.to_string(),
                })
        })
        .collect()
}

fn parse_plain(text: &str) -> Result<Vec<f64>, OffsetsError> {
    let mut values = Vec::new();
    for (line_index, line) in text.lines().enumerate() {
        let line_no = line_index + 1;
        let mut token_start: Option<usize> = None;
        // A comma was seen since the last value, so a second one means an empty value.
        let mut comma_pending = false;
        let chars: Vec<char> = line.chars().collect();
        for column in 0..=chars.len() {
            let c = chars.get(column).copied();
            let is_separator = c.is_none_or(|c| c == ',' || c.is_whitespace());
            match (is_separator, token_start) {
                (false, None) => token_start = Some(column),
                (true, Some(start)) => {
                    let token: String = chars[start..column].iter().collect();
                    values.push(parse_token(&token, values.len() + 1, line_no, start + 1)?);
                    token_start = None;
                    comma_pending = false;
                }
                _ => {}
            }
            if c == Some(',') {
                if comma_pending || (values.is_empty() && token_start.is_none()) {
                    return Err(OffsetsError::EmptyValue {
                        line: line_no,
                        column: column + 1,
                    });
                }
                comma_pending = true;
            }
        }
    }
    Ok(values)
}

fn parse_token(
    token: &str,
    position: usize,
    line: usize,
    column: usize,
) -> Result<f64, OffsetsError> {
    let value: f64 = token.parse().map_err(|_| OffsetsError::NotANumber {
        position,
        line,
        column,
        token: token.to_owned(),
    })?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(OffsetsError::NotFinite {
            position,
            line,
            column,
            token: token.to_owned(),
        })
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    const DIMS: [usize; 3] = [3, 2, 2];

    #[test]
    fn reads_whitespace_and_comma_separated_values() {
        let text = "0 1, 2\n3,4 ,5\n\n 6\t7 8,9,10,\n-11e-1";
        let values = parse_offsets(text, DIMS).unwrap();
        let expected = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, -1.1];
        assert_eq!(values, expected);
    }

    #[test]
    fn reads_a_json_array() {
        let text = " [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, -1.5]\n";
        assert_eq!(parse_offsets(text, DIMS).unwrap()[11], -1.5);
    }

    #[test]
    fn wrong_count_names_expected_and_found() {
        let err = parse_offsets("1 2 3", DIMS).unwrap_err();
        assert_eq!(
            err,
            OffsetsError::Count {
                expected: 12,
                found: 3,
                nx: 3,
                ny: 2,
                nz: 2
            }
        );
        assert!(err.to_string().contains("expected 12 values"), "{err}");
    }

    #[test]
    fn non_number_names_its_position() {
        let err = parse_offsets("1 2 3\n4 x5 6", DIMS).unwrap_err();
        assert_eq!(
            err,
            OffsetsError::NotANumber {
                position: 5,
                line: 2,
                column: 3,
                token: "x5".to_owned()
            }
        );
    }

    #[test]
    fn non_finite_values_are_rejected() {
        for token in ["NaN", "inf", "-infinity", "1e400"] {
            let text = format!("1 2 {token} 4 5 6 7 8 9 10 11 12");
            let err = parse_offsets(&text, DIMS).unwrap_err();
            assert!(
                matches!(err, OffsetsError::NotFinite { position: 3, .. }),
                "{token}: {err}"
            );
        }
        let err = parse_offsets("[1, 2, 1e400]", DIMS).unwrap_err();
        assert!(err.to_string().contains("JSON"), "{err}");
    }

    #[test]
    fn json_elements_must_be_numbers() {
        let err = parse_offsets("[1, \"2\", 3]", DIMS).unwrap_err();
        assert_eq!(
            err,
            OffsetsError::JsonNotANumber {
                position: 2,
                found: "\"2\"".to_owned()
            }
        );
        assert!(matches!(
            parse_offsets("[1, 2", DIMS),
            Err(OffsetsError::Json(_))
        ));
    }

    #[test]
    fn doubled_commas_are_an_empty_value() {
        let err = parse_offsets("1,,2", DIMS).unwrap_err();
        assert_eq!(err, OffsetsError::EmptyValue { line: 1, column: 3 });
        assert!(matches!(
            parse_offsets(", 1", DIMS),
            Err(OffsetsError::EmptyValue { .. })
        ));
    }

    #[test]
    fn writer_lays_out_rows_and_layers() {
        let values: Vec<f64> = (0..12).map(f64::from).collect();
        assert_eq!(
            write_offsets(&values, DIMS),
            "0.0 1.0 2.0\n3.0 4.0 5.0\n\n6.0 7.0 8.0\n9.0 10.0 11.0\n"
        );
    }

    proptest! {
        #[test]
        fn write_then_parse_is_bit_exact(
            dims in (1usize..6, 1usize..4, 1usize..4),
            seed in proptest::collection::vec(any::<f64>().prop_filter("finite", |v| v.is_finite()), 72),
        ) {
            let dims = [dims.0, dims.1, dims.2];
            let n: usize = dims.iter().product();
            let values = &seed[..n];
            let back = parse_offsets(&write_offsets(values, dims), dims).unwrap();
            prop_assert_eq!(
                back.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                values.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            let json = serde_json::to_string(values).unwrap();
            // serde_json's default float parser may be one unit in the last place off.
            let from_json = parse_offsets(&json, dims).unwrap();
            for (a, b) in from_json.iter().zip(values) {
                prop_assert!((a - b).abs() <= b.abs() * 1e-15, "{} vs {}", a, b);
            }
        }
    }
}
