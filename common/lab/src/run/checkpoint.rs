//! The checkpoint written after every generation: the serialised designer (its population,
//! species, innovation counters, best genome, seed) plus the run's history, which is all a
//! resumed run needs to continue exactly as the uninterrupted one would have.

use std::path::Path;

pub use bha_eval::sha256_hex;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::history::GenerationRow;
use super::RunError;
use crate::files::{write_atomic, SerialiseError};

/// Version of the checkpoint layout; a checkpoint of another version is refused. Version 2:
/// rand 0.10 (every random stream changed, so a version-1 run cannot be continued identically).
pub const CHECKPOINT_FORMAT: u32 = 2;

/// The state of a run after its last completed generation. `S` is the designer's state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint<S> {
    /// [`CHECKPOINT_FORMAT`] of the writer.
    pub format: u32,
    /// SHA-256 of the run's `config.toml` text: a resume refuses an edited config.
    pub config_sha256: String,
    /// Generations evaluated and told to the algorithm so far.
    pub generations_done: u32,
    /// One row per completed generation.
    pub history: Vec<GenerationRow>,
    /// Generation in which the best genome so far was evaluated.
    pub best_generation: Option<u32>,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Failed evaluations so far.
    pub failed: u64,
    /// Wall time spent so far, summed over every session of the run, in s.
    pub seconds: f64,
    /// The last generation met the NEAT fitness threshold: the run is complete, and the
    /// algorithm still holds that generation (nothing was bred after it).
    #[serde(default)]
    pub reached_threshold: bool,
    /// The designer's whole state, ready to breed the next generation (`algorithm` in the
    /// file, as checkpoints have always called it).
    #[serde(rename = "algorithm")]
    pub designer: S,
}

impl<S> Checkpoint<S> {
    /// The same checkpoint around another form of the designer's state (`f` converts it).
    pub fn try_map<T, E>(self, f: impl FnOnce(S) -> Result<T, E>) -> Result<Checkpoint<T>, E> {
        Ok(Checkpoint {
            format: self.format,
            config_sha256: self.config_sha256,
            generations_done: self.generations_done,
            history: self.history,
            best_generation: self.best_generation,
            evaluations: self.evaluations,
            failed: self.failed,
            seconds: self.seconds,
            reached_threshold: self.reached_threshold,
            designer: f(self.designer)?,
        })
    }
}

impl<S: Serialize> Checkpoint<S> {
    /// Writes the checkpoint atomically as JSON.
    pub fn save(&self, path: &Path) -> Result<(), RunError> {
        let text = serde_json::to_string(self).map_err(SerialiseError::of(format!(
            "the checkpoint {}",
            path.display()
        )))?;
        Ok(write_atomic(path, text.as_bytes())?)
    }
}

impl<S: DeserializeOwned> Checkpoint<S> {
    /// Reads a checkpoint, refusing another format version or a malformed file.
    pub fn load(path: &Path) -> Result<Self, RunError> {
        let text = std::fs::read_to_string(path).map_err(|source| RunError::Io {
            path: path.into(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses a checkpoint's text (`path` names the file in errors), refusing another format
    /// version or a malformed file.
    pub fn parse(text: &str, path: &Path) -> Result<Self, RunError> {
        let corrupt = |problem: String| RunError::Corrupt {
            path: path.into(),
            problem,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| corrupt(format!("not JSON: {e}")))?;
        match value.get("format").and_then(serde_json::Value::as_u64) {
            Some(f) if f == u64::from(CHECKPOINT_FORMAT) => {}
            Some(f) => {
                return Err(corrupt(format!(
                    "checkpoint format {f}, this bha-server reads format {CHECKPOINT_FORMAT}"
                )))
            }
            None => return Err(corrupt("no checkpoint `format` field".into())),
        }
        let checkpoint: Self = serde_json::from_str(text)
            .map_err(|e| corrupt(format!("malformed checkpoint: {e}")))?;
        if checkpoint.history.len() != checkpoint.generations_done as usize {
            return Err(corrupt(format!(
                "{} history rows for {} completed generations",
                checkpoint.history.len(),
                checkpoint.generations_done
            )));
        }
        Ok(checkpoint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint<Vec<f64>> {
        Checkpoint {
            format: CHECKPOINT_FORMAT,
            config_sha256: sha256_hex(b"config"),
            generations_done: 0,
            history: vec![],
            best_generation: None,
            evaluations: 0,
            failed: 0,
            seconds: 0.5,
            reached_threshold: false,
            // Values whose shortest decimal form is long: they must come back bit for bit.
            designer: vec![0.1 + 0.2, std::f64::consts::PI, 1e-310, -2.0 / 3.0],
        }
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("checkpoint.json");
        let c = sample();
        c.save(&path).unwrap();
        let back: Checkpoint<Vec<f64>> = Checkpoint::load(&path).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.designer), bits(&c.designer));
        assert_eq!(back.config_sha256, c.config_sha256);
    }

    #[test]
    fn refuses_torn_or_foreign_files_with_the_file_name() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("checkpoint.json");
        std::fs::write(&path, "{\"format\": 1, \"config_sha").unwrap();
        let err = Checkpoint::<Vec<f64>>::load(&path).unwrap_err().to_string();
        assert!(
            err.contains("checkpoint.json") && err.contains("not JSON"),
            "{err}"
        );
        std::fs::write(&path, "{\"format\": 99}").unwrap();
        let err = Checkpoint::<Vec<f64>>::load(&path).unwrap_err().to_string();
        assert!(err.contains("format 99"), "{err}");
        // A version-1 checkpoint (rand 0.8 streams) cannot continue a run identically.
        std::fs::write(&path, "{\"format\": 1}").unwrap();
        let err = Checkpoint::<Vec<f64>>::load(&path).unwrap_err().to_string();
        assert!(err.contains("format 1"), "{err}");
        std::fs::write(&path, format!("{{\"format\": {CHECKPOINT_FORMAT}}}")).unwrap();
        let err = Checkpoint::<Vec<f64>>::load(&path).unwrap_err().to_string();
        assert!(err.contains("malformed checkpoint"), "{err}");
    }
}
