//! The best controller of a run in three forms: the genome (`best_genome.json`), its phase
//! offsets on each morphology (`best_offsets*.txt`, readable by `simulate --offsets`), and the
//! morphology with those offsets as .vxa (`best*.vxa`, for VoxCAD).

use serde::Serialize;

use bha_eval::TaskGenome;
use bha_sim::formats::offsets::write_offsets;
use bha_sim::formats::vxa::{export_vxa, VxaSettings};

use super::designer::AlgorithmKind;
use super::session::Session;
use super::RunError;
use crate::files::{write_atomic, SerialiseError};

/// The content of `best_genome.json`.
#[derive(Serialize)]
struct BestGenome<'a> {
    /// The designer that produced it.
    algorithm: AlgorithmKind,
    /// Its fitness: mean tip displacement over the run's morphologies, in voxel lengths.
    fitness_voxels: f64,
    /// The generation in which it was evaluated.
    generation: Option<u32>,
    /// The genome (NEAT/CPPN genome, or the GA's offsets).
    genome: &'a TaskGenome,
}

/// Writes the best genome files of the session's current best, if any genome succeeded.
pub fn write_best(session: &Session) -> Result<(), RunError> {
    let Some((genome, fitness)) = session.checkpoint.designer.best() else {
        return Ok(());
    };
    let record = BestGenome {
        algorithm: session.config.run.algorithm,
        fitness_voxels: fitness,
        generation: session.checkpoint.best_generation,
        genome: &genome,
    };
    let text =
        serde_json::to_string_pretty(&record).map_err(SerialiseError::of("the best genome"))?;
    write_atomic(&session.dir.best_genome(), text.as_bytes())?;

    let vxa_settings = VxaSettings::from_sim(&session.config.simulation);
    let names = morphology_file_names(session);
    for (morphology, name) in session.morphologies.iter().zip(names) {
        let offsets = super::pictures::best_offsets(session, &genome, morphology)?;
        write_atomic(
            &session.dir.best_offsets(name.as_deref()),
            write_offsets(&offsets, morphology.dims).as_bytes(),
        )?;
        let vxa = export_vxa(morphology, Some(&offsets), &vxa_settings).map_err(|source| {
            RunError::Vxa {
                morphology: morphology.name.clone(),
                source,
            }
        })?;
        write_atomic(&session.dir.best_vxa(name.as_deref()), vxa.as_bytes())?;
    }
    Ok(())
}

/// [`file_names`] of a session's morphologies, in order.
pub(crate) fn morphology_file_names(session: &Session) -> Vec<Option<String>> {
    let names: Vec<&str> = session
        .morphologies
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    file_names(&names)
}

/// The per-morphology file name part: `None` for a single morphology, else its name, with the
/// index in front when two morphologies share a name.
pub(crate) fn file_names(names: &[&str]) -> Vec<Option<String>> {
    if names.len() == 1 {
        return vec![None];
    }
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let shared = names.iter().filter(|m| *m == n).count() > 1;
            Some(if shared {
                format!("{i}-{n}")
            } else {
                n.to_string()
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_unique() {
        assert_eq!(file_names(&["a"]), vec![None]);
        assert_eq!(
            file_names(&["a", "b", "a"]),
            vec![Some("0-a".into()), Some("b".into()), Some("2-a".into())]
        );
    }
}
