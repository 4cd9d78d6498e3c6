//! The end-of-run summary: `--format json` prints it on stdout, and it is saved as
//! `summary.json` in the run directory.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// What a completed run reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// `neat`, `hyperneat` or `ga`.
    pub algorithm: String,
    /// Simulation profile, `paper` or `physical`.
    pub profile: String,
    /// Seed of the run.
    pub seed: u64,
    /// Best fitness of the run (mean tip displacement over the morphologies), in voxel lengths;
    /// `None` if every evaluation failed.
    pub best_fitness_voxels: Option<f64>,
    /// Generation in which the best genome was evaluated.
    pub best_generation: Option<u32>,
    /// Generations evaluated.
    pub generations: u32,
    /// Population size.
    pub population: usize,
    /// Evaluations made.
    pub evaluations: u64,
    /// Failed evaluations.
    pub failed: u64,
    /// Wall time of the whole run, summed over resumed sessions, in s.
    pub seconds: f64,
    /// Evaluations per second of wall time.
    pub evaluations_per_second: f64,
    /// The run directory.
    pub out: PathBuf,
    /// The run ended before its last generation because the NEAT fitness threshold was met.
    #[serde(default)]
    pub reached_threshold: bool,
    /// The run's generations before each extension (`--resume --generations N`), oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extended_from: Vec<u32>,
    /// The code and the machine that wrote the summary (that ran the run's last session);
    /// absent in summaries written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
}

impl Summary {
    /// The human-readable form printed with `--format text`.
    pub fn text(&self) -> String {
        let best = self
            .best_fitness_voxels
            .map(|b| format!("{b:.6} voxel lengths"))
            .unwrap_or_else(|| "none (every evaluation failed)".into());
        let at = self
            .best_generation
            .map(|g| format!(" (generation {g})"))
            .unwrap_or_default();
        let stop = if self.reached_threshold {
            " (stopped: the fitness threshold is met)"
        } else {
            ""
        };
        format!(
            "{} on the {} profile, seed {}: {} generations x {} genomes{stop}\n\
             best fitness: {best}{at}\n\
             evaluations: {} ({} failed) in {:.1} s, {:.1} per second\n\
             run directory: {}",
            self.algorithm,
            self.profile,
            self.seed,
            self.generations,
            self.population,
            self.evaluations,
            self.failed,
            self.seconds,
            self.evaluations_per_second,
            self.out.display()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_has_the_documented_fields() {
        let s = Summary {
            algorithm: "neat".into(),
            profile: "paper".into(),
            seed: 1,
            best_fitness_voxels: Some(0.125),
            best_generation: Some(3),
            generations: 5,
            population: 20,
            evaluations: 100,
            failed: 2,
            seconds: 4.0,
            evaluations_per_second: 25.0,
            out: "runs/x".into(),
            reached_threshold: false,
            extended_from: Vec::new(),
            provenance: None,
        };
        let v: serde_json::Value = serde_json::to_value(&s).unwrap();
        for key in [
            "best_fitness_voxels",
            "generations",
            "evaluations",
            "failed",
            "seconds",
            "out",
            "reached_threshold",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert!(s
            .text()
            .contains("best fitness: 0.125000 voxel lengths (generation 3)"));
    }
}
