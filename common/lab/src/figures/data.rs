//! The figures' input rows and their CSV parsers (`report/curves.csv`, `report/robustness.csv`,
//! a run's `generations.csv`; columns as agreed in the study formats).
//!
//! Parsers take the file's text and check the header exactly; an error names the line (from 1,
//! the header is line 1) and the column.

use std::str::FromStr;

use serde::Serialize;
use thiserror::Error;

use crate::experiment::cell::{CellId, TrialId};
use crate::run::designer::AlgorithmKind;
use crate::run::history::GenerationRow;

/// The header of `report/curves.csv`.
pub const CURVES_HEADER: &str = "algorithm,scenario,generation,n,mean,ci_low,ci_high";
/// The header of `report/robustness.csv`.
pub const ROBUSTNESS_HEADER: &str =
    "algorithm,scenario,trial,seed,morphology,tip_dz_voxels,aptitude";
/// The header of a run's `generations.csv`.
pub const GENERATIONS_HEADER: &str =
    "generation,best,mean,median,std,best_so_far,species,evaluations,failed,seconds";

/// One point of a cell's curve, a row of `report/curves.csv`: one algorithm × scenario ×
/// generation of Figure 3, the trials' best-so-far fitness after that generation.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvePoint {
    /// The cell (`neat` on `bha1`, …).
    pub cell: CellId,
    /// Generation, from 0.
    pub generation: u32,
    /// Number of trials averaged.
    pub n: u32,
    /// Mean over the trials of their best-so-far fitness, in voxel lengths.
    pub mean: f64,
    /// Lower end of the 95 % confidence interval of the mean, in voxel lengths.
    pub ci_low: f64,
    /// Upper end of the 95 % confidence interval of the mean, in voxel lengths.
    pub ci_high: f64,
}

/// One row of `report/robustness.csv`: one trial's fittest controller on one morphology.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustnessRow {
    /// The trial whose controller it is (its cell's scenario is the one it was evolved on).
    pub trial: TrialId,
    /// The trial's seed.
    pub seed: u64,
    /// The robustness morphology simulated.
    pub morphology: String,
    /// Tip displacement on that morphology, in voxel lengths.
    pub tip_dz_voxels: f64,
    /// Mean of the trial's displacements over the robustness set, in voxel lengths.
    pub aptitude: f64,
}

/// One point of a trial's curve: the part of one `generations.csv` row that the single-run
/// figure and the dashboard draw (serialized in this field order, as the dashboard's API
/// sends it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitnessPoint {
    /// Generation, from 0.
    pub generation: u32,
    /// Best fitness of the generation, in voxel lengths (`None`: every evaluation failed).
    pub best: Option<f64>,
    /// Best fitness up to this generation, in voxel lengths.
    pub best_so_far: Option<f64>,
    /// Mean fitness of the generation, in voxel lengths.
    pub mean: Option<f64>,
}

impl From<&GenerationRow> for FitnessPoint {
    fn from(row: &GenerationRow) -> FitnessPoint {
        FitnessPoint {
            generation: row.generation,
            best: row.best,
            best_so_far: row.best_so_far,
            mean: row.mean,
        }
    }
}

/// A CSV file that does not have the agreed form.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum ParseError {
    /// The file has no header line.
    #[error("empty file: expected the header {expected:?}")]
    Empty {
        /// The expected header.
        expected: &'static str,
    },
    /// The header is not the agreed one.
    #[error("line 1: header {found:?} is not the expected {expected:?}")]
    Header {
        /// The header found.
        found: String,
        /// The expected header.
        expected: &'static str,
    },
    /// A row has the wrong number of fields.
    #[error("line {line}: {found} fields, expected {expected}")]
    FieldCount {
        /// Line number, from 1.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields expected.
        expected: usize,
    },
    /// A field does not parse.
    #[error("line {line}, column {column:?}: {value:?} is not {expected}")]
    Field {
        /// Line number, from 1.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The field's text.
        value: String,
        /// What the column holds.
        expected: &'static str,
    },
}

/// The fields of one data line, read by column name with errors that name line and column.
struct Line<'a> {
    number: usize,
    columns: &'a [&'static str],
    fields: Vec<&'a str>,
}

impl<'a> Line<'a> {
    fn text(&self, column: &'static str) -> Result<&'a str, ParseError> {
        let i = self.index(column);
        let value = self.fields[i];
        if value.is_empty() {
            return Err(self.bad(column, value, "a non-empty name"));
        }
        Ok(value)
    }

    fn algorithm(&self) -> Result<AlgorithmKind, ParseError> {
        let value = self.text("algorithm")?;
        AlgorithmKind::from_name(value).ok_or_else(|| self.bad("algorithm", value, "a designer"))
    }

    fn cell(&self) -> Result<CellId, ParseError> {
        Ok(CellId::new(self.algorithm()?, self.text("scenario")?))
    }

    fn int<T: FromStr>(&self, column: &'static str) -> Result<T, ParseError> {
        let value = self.fields[self.index(column)];
        value
            .parse()
            .map_err(|_| self.bad(column, value, "a non-negative integer"))
    }

    fn real(&self, column: &'static str) -> Result<f64, ParseError> {
        self.optional_real(column)?
            .ok_or_else(|| self.bad(column, "", "a finite number"))
    }

    /// A finite number, or `None` for an empty field.
    fn optional_real(&self, column: &'static str) -> Result<Option<f64>, ParseError> {
        let value = self.fields[self.index(column)];
        if value.is_empty() {
            return Ok(None);
        }
        match value.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(self.bad(column, value, "a finite number")),
        }
    }

    fn index(&self, column: &'static str) -> usize {
        self.columns
            .iter()
            .position(|&c| c == column)
            .expect("columns are the parser's own header")
    }

    fn bad(&self, column: &'static str, value: &str, expected: &'static str) -> ParseError {
        ParseError::Field {
            line: self.number,
            column,
            value: value.to_string(),
            expected,
        }
    }
}

/// Splits `text` into data lines after checking its header; blank lines are skipped.
fn lines<'a>(
    text: &'a str,
    header: &'static str,
    columns: &'a mut Vec<&'static str>,
) -> Result<Vec<Line<'a>>, ParseError> {
    let mut all = text.lines().enumerate();
    let (_, first) = all.next().ok_or(ParseError::Empty { expected: header })?;
    let first = first.trim_end_matches('\r');
    if first != header {
        return Err(ParseError::Header {
            found: first.to_string(),
            expected: header,
        });
    }
    *columns = header.split(',').collect();
    let columns: &'a [&'static str] = columns;
    let mut out = Vec::new();
    for (i, raw) in all {
        let raw = raw.trim_end_matches('\r');
        if raw.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = raw.split(',').collect();
        if fields.len() != columns.len() {
            return Err(ParseError::FieldCount {
                line: i + 1,
                found: fields.len(),
                expected: columns.len(),
            });
        }
        out.push(Line {
            number: i + 1,
            columns,
            fields,
        });
    }
    Ok(out)
}

/// Parses `report/curves.csv`.
pub fn parse_curves(text: &str) -> Result<Vec<CurvePoint>, ParseError> {
    let mut columns = Vec::new();
    lines(text, CURVES_HEADER, &mut columns)?
        .iter()
        .map(|l| {
            Ok(CurvePoint {
                cell: l.cell()?,
                generation: l.int("generation")?,
                n: l.int("n")?,
                mean: l.real("mean")?,
                ci_low: l.real("ci_low")?,
                ci_high: l.real("ci_high")?,
            })
        })
        .collect()
}

/// Parses `report/robustness.csv`.
pub fn parse_robustness(text: &str) -> Result<Vec<RobustnessRow>, ParseError> {
    let mut columns = Vec::new();
    lines(text, ROBUSTNESS_HEADER, &mut columns)?
        .iter()
        .map(|l| {
            Ok(RobustnessRow {
                trial: l.cell()?.trial(l.int("trial")?),
                seed: l.int("seed")?,
                morphology: l.text("morphology")?.to_string(),
                tip_dz_voxels: l.real("tip_dz_voxels")?,
                aptitude: l.real("aptitude")?,
            })
        })
        .collect()
}

/// Parses a run's `generations.csv` into the points of its fitness figure (the other columns
/// are checked for their header only).
pub fn parse_generations(text: &str) -> Result<Vec<FitnessPoint>, ParseError> {
    let mut columns = Vec::new();
    lines(text, GENERATIONS_HEADER, &mut columns)?
        .iter()
        .map(|l| {
            Ok(FitnessPoint {
                generation: l.int("generation")?,
                best: l.optional_real("best")?,
                mean: l.optional_real("mean")?,
                best_so_far: l.optional_real("best_so_far")?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_round_trip_a_row() {
        let text = format!("{CURVES_HEADER}\nneat,bha1,3,20,0.1,0.09,0.11\n");
        let rows = parse_curves(&text).unwrap();
        assert_eq!(
            rows,
            vec![CurvePoint {
                cell: CellId::new(AlgorithmKind::Neat, "bha1"),
                generation: 3,
                n: 20,
                mean: 0.1,
                ci_low: 0.09,
                ci_high: 0.11,
            }]
        );
    }

    #[test]
    fn errors_name_line_and_column() {
        let text = format!("{CURVES_HEADER}\nneat,bha1,0,20,0.1,0.09,0.11\nneat,bha1,1,20,x,0,0\n");
        let err = parse_curves(&text).unwrap_err();
        assert_eq!(
            err.to_string(),
            "line 3, column \"mean\": \"x\" is not a finite number"
        );
        let err = parse_robustness("algorithm,scenario\n").unwrap_err();
        assert!(matches!(err, ParseError::Header { .. }), "{err}");
        let text = format!("{ROBUSTNESS_HEADER}\nga,set9,0,7,m1,0.1\n");
        let err = parse_robustness(&text).unwrap_err();
        assert_eq!(err.to_string(), "line 2: 6 fields, expected 7");
        assert!(matches!(parse_curves(""), Err(ParseError::Empty { .. })));
        let text = format!("{CURVES_HEADER}\nsga,bha1,0,20,0.1,0.09,0.11\n");
        let err = parse_curves(&text).unwrap_err();
        assert_eq!(
            err.to_string(),
            "line 2, column \"algorithm\": \"sga\" is not a designer"
        );
    }

    #[test]
    fn generations_keep_missing_values() {
        let text = format!(
            "{GENERATIONS_HEADER}\n0,,,,,,1,20,20,0.5\n1,0.2,0.1,0.1,0.05,0.2,1,20,0,0.4\n"
        );
        let rows = parse_generations(&text).unwrap();
        assert_eq!(rows[0].best, None);
        assert_eq!(rows[1].best_so_far, Some(0.2));
        assert_eq!(rows[1].mean, Some(0.1));
    }
}
