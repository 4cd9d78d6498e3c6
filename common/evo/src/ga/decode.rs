//! Decoding a GA genome: the genes are the phase offsets, checked against the lattice.

use crate::{EvoError, Lattice};

use super::GaConfig;

/// The phase offsets a GA genome stands for (the genes themselves, in lattice order), after
/// checking that it fits `lattice` and `config`: one finite gene per cell within
/// ±`offset_bound`. A genome that arrived damaged (e.g. over the wire) is an error naming the
/// problem, never a silently truncated or clamped controller. GA genomes carry no key, so the
/// error's genome key is 0.
pub fn phase_offsets(
    genome: &[f64],
    config: &GaConfig,
    lattice: &Lattice,
) -> Result<Vec<f64>, EvoError> {
    let invalid = |problem: String| EvoError::InvalidGenome { genome: 0, problem };
    let cells = lattice.materials.len();
    if genome.len() != cells {
        return Err(invalid(format!(
            "GA genome has {} genes, the lattice has {cells} cells",
            genome.len()
        )));
    }
    let bound = config.offset_bound;
    if let Some((i, g)) = genome
        .iter()
        .enumerate()
        .find(|(_, g)| g.is_nan() || g.abs() > bound)
    {
        return Err(invalid(format!(
            "GA gene {i} is {g}, outside [-{bound}, {bound}]"
        )));
    }
    Ok(genome.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice() -> Lattice {
        Lattice {
            dims: [2, 1, 1],
            materials: vec![1, 3],
        }
    }

    #[test]
    fn genes_are_the_offsets() {
        let offsets = phase_offsets(&[0.5, -1.0], &GaConfig::paper(), &lattice()).unwrap();
        assert_eq!(offsets, vec![0.5, -1.0]);
    }

    #[test]
    fn wrong_length_and_bad_genes_are_named() {
        let c = GaConfig::paper();
        let e = phase_offsets(&[0.5], &c, &lattice())
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 genes") && e.contains("2 cells"), "{e}");
        let e = phase_offsets(&[0.5, f64::NAN], &c, &lattice())
            .unwrap_err()
            .to_string();
        assert!(e.contains("gene 1"), "{e}");
        let e = phase_offsets(&[7.0, 0.0], &c, &lattice())
            .unwrap_err()
            .to_string();
        assert!(e.contains("gene 0"), "{e}");
    }
}
