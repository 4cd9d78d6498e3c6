//! The per-generation statistics of a run and their CSV form (`generations.csv`).

use serde::{Deserialize, Serialize};

use bha_evo::GenerationReport;

/// One row of `generations.csv`: the statistics of one evaluated generation.
///
/// Every column except `seconds` is a pure function of the run's config and seed; `seconds` is
/// wall time, so it is the last column and comparisons of runs leave it out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    /// Index of the evaluated generation, from 0.
    pub generation: u32,
    /// Best fitness of this generation, in voxel lengths (`None` if every evaluation failed).
    pub best: Option<f64>,
    /// Mean fitness over the successful evaluations, in voxel lengths.
    pub mean: Option<f64>,
    /// Median fitness over the successful evaluations, in voxel lengths.
    pub median: Option<f64>,
    /// Population standard deviation of the successful fitnesses, in voxel lengths.
    pub std: Option<f64>,
    /// Best fitness of the run up to and including this generation, in voxel lengths.
    pub best_so_far: Option<f64>,
    /// Number of species (1 for the GA).
    pub species: usize,
    /// Evaluations made this generation.
    pub evaluations: usize,
    /// Failed evaluations this generation (diverged, or failed on several workers).
    pub failed: usize,
    /// Wall time of this generation (evaluation and breeding), in s.
    pub seconds: f64,
}

impl GenerationRow {
    /// The row of a generation the algorithm has just reported on.
    pub fn new(report: &GenerationReport, best_so_far: Option<f64>, seconds: f64) -> Self {
        Self {
            generation: report.generation,
            best: report.best,
            mean: report.mean,
            median: report.median,
            std: report.std,
            best_so_far,
            species: report.species,
            evaluations: report.evaluations,
            failed: report.failed,
            seconds,
        }
    }
}

/// The header line of `generations.csv`.
pub const CSV_HEADER: &str =
    "generation,best,mean,median,std,best_so_far,species,evaluations,failed,seconds";

/// Renders the rows as CSV. Fitness values use Rust's shortest round-trip form, so a value
/// read back is bit-identical; a missing value (every evaluation failed) is an empty field.
pub fn render_csv(rows: &[GenerationRow]) -> String {
    let mut out = String::with_capacity(64 * (rows.len() + 1));
    out.push_str(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{:.3}\n",
            r.generation,
            opt(r.best),
            opt(r.mean),
            opt(r.median),
            opt(r.std),
            opt(r.best_so_far),
            r.species,
            r.evaluations,
            r.failed,
            r.seconds
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn row(generation: u32, best: Option<f64>) -> GenerationRow {
        GenerationRow {
            generation,
            best,
            mean: best.map(|b| b / 2.0),
            median: best.map(|b| b / 3.0),
            std: Some(0.25),
            best_so_far: best,
            species: 3,
            evaluations: 20,
            failed: 1,
            seconds: 1.23456,
        }
    }

    #[test]
    fn header_and_one_line_per_generation() {
        let csv = render_csv(&[row(0, Some(0.5)), row(1, None)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(
            lines[1],
            "0,0.5,0.25,0.16666666666666666,0.25,0.5,3,20,1,1.235"
        );
        assert_eq!(lines[2], "1,,,,0.25,,3,20,1,1.235");
        assert_eq!(lines.len(), 3);
    }

    proptest! {
        #[test]
        fn fitness_fields_round_trip_bit_for_bit(best in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO) {
            let csv = render_csv(&[row(7, Some(best))]);
            let field = csv.lines().nth(1).unwrap().split(',').nth(1).unwrap();
            let back: f64 = field.parse().unwrap();
            prop_assert_eq!(back.to_bits(), best.to_bits());
        }
    }
}
