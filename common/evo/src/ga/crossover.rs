//! Two-point crossover of two phase-offset vectors.

use rand::{Rng, RngExt};

/// Two-point crossover in place: draws two distinct points `a < b` and swaps the inclusive
/// segment `a..=b` between the parents, which become the two children. Every position keeps the
/// two parental genes, one in each child. Genomes shorter than 2 genes, or of different lengths,
/// are left unchanged (the GA's config forbids them).
pub fn two_point<R: Rng + ?Sized>(first: &mut [f64], second: &mut [f64], rng: &mut R) {
    let len = first.len();
    if len < 2 || second.len() != len {
        return;
    }
    let (a, b) = crossover_points(len, rng);
    first[a..=b].swap_with_slice(&mut second[a..=b]);
}

/// Two distinct crossover points `a < b` in `0..len`, uniformly (`len` ≥ 2): the inclusive
/// segment `a..=b` is what crosses over.
pub fn crossover_points<R: Rng + ?Sized>(len: usize, rng: &mut R) -> (usize, usize) {
    let p = rng.random_range(0..len);
    let mut q = rng.random_range(0..len - 1);
    if q >= p {
        q += 1;
    }
    (p.min(q), p.max(q))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generation_rng;

    #[test]
    fn swaps_one_contiguous_segment_of_at_least_two_genes() {
        for generation in 0..200 {
            let mut a: Vec<f64> = (0..10).map(f64::from).collect();
            let mut b: Vec<f64> = (0..10).map(|i| f64::from(i) + 100.0).collect();
            two_point(&mut a, &mut b, &mut generation_rng(1, generation));
            let swapped: Vec<usize> = (0..10).filter(|&i| a[i] >= 100.0).collect();
            assert!(swapped.len() >= 2, "{swapped:?}");
            assert_eq!(swapped.last().unwrap() - swapped[0] + 1, swapped.len());
            for i in 0..10 {
                assert_eq!(a[i] + b[i], 2.0 * i as f64 + 100.0);
            }
        }
    }

    #[test]
    fn two_genes_always_swap_both() {
        let mut a = vec![1.0, 2.0];
        let mut b = vec![3.0, 4.0];
        two_point(&mut a, &mut b, &mut generation_rng(0, 0));
        assert_eq!((a, b), (vec![3.0, 4.0], vec![1.0, 2.0]));
    }
}
