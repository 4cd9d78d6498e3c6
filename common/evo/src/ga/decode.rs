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
    if let Some((i, g)) = gene_outside(genome, bound) {
        return Err(invalid(format!(
            "GA gene {i} is {g}, outside [-{bound}, {bound}]"
        )));
    }
    Ok(genome.to_vec())
}

/// The first gene of `genome` (its index and value) that is not a phase offset within
/// [−`bound`, `bound`] (NaN or beyond the bound), if any: the rule every phase-field designer
/// (the GA, CMA-ES) checks its genomes and restored state by.
pub fn gene_outside(genome: &[f64], bound: f64) -> Option<(usize, f64)> {
    genome
        .iter()
        .copied()
        .enumerate()
        .find(|&(_, g)| g.is_nan() || g.abs() > bound)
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

    #[test]
    fn the_bound_is_closed_and_nan_is_outside() {
        assert_eq!(gene_outside(&[-2.0, 0.0, 2.0], 2.0), None);
        assert_eq!(gene_outside(&[0.0, 2.5, -3.0], 2.0), Some((1, 2.5)));
        assert_eq!(gene_outside(&[1.0, -2.0000001], 2.0), Some((1, -2.0000001)));
        let (i, g) = gene_outside(&[0.0, f64::NAN], 2.0).unwrap();
        assert!(i == 1 && g.is_nan());
        assert_eq!(
            gene_outside(&[f64::INFINITY], 2.0),
            Some((0, f64::INFINITY))
        );
    }
}
