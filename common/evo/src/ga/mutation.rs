//! Single-gene uniform mutation.

use rand::distr::{Distribution, Uniform};
use rand::{Rng, RngExt};

/// Replaces one uniformly chosen gene with a fresh value from `values`. An empty genome is left
/// unchanged.
pub fn replace_one_gene<R: Rng + ?Sized>(genome: &mut [f64], values: &Uniform<f64>, rng: &mut R) {
    if genome.is_empty() {
        return;
    }
    let i = rng.random_range(0..genome.len());
    genome[i] = values.sample(rng);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generation_rng;

    #[test]
    fn changes_exactly_one_gene_within_the_range() {
        let values = Uniform::new_inclusive(-1.0, 1.0).unwrap();
        for generation in 0..100 {
            let mut genome = vec![5.0; 16];
            replace_one_gene(&mut genome, &values, &mut generation_rng(3, generation));
            let changed: Vec<f64> = genome.iter().copied().filter(|&g| g != 5.0).collect();
            assert_eq!(changed.len(), 1);
            assert!((-1.0..=1.0).contains(&changed[0]));
        }
    }
}
