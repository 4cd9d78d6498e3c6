//! The breeding of the paper's authors' GA script (`client/ga/Population.py`), the
//! [`GaVariant::Authors`](super::GaVariant::Authors) of the GA: overlapping crossover pairs, one
//! pair of crossover points per child, mutation as in the standard GA.

use rand::distr::Uniform;
use rand::seq::SliceRandom;
use rand::{Rng, RngExt};

use super::crossover::crossover_points;
use super::mutation::replace_one_gene;
use super::standard::PhaseGenome;

/// The parent pairs of the authors' crossover, as slots of the mating pool: for k = 0..n/2 the
/// pair `(perm[k], perm[k + 1])`. The pairs overlap, so only `perm[0..=n/2]` are ever parents.
pub fn overlapping_pairs(perm: &[usize]) -> Vec<(usize, usize)> {
    (0..perm.len() / 2)
        .map(|k| (perm[k], perm[k + 1]))
        .collect()
}

/// A child of the authors' crossover: `receiver` with the inclusive segment between two distinct
/// random points taken from `donor`. Genomes shorter than 2 genes or of different lengths give a
/// copy of `receiver` (the GA's config forbids them).
pub fn segment_child<R: Rng + ?Sized>(receiver: &[f64], donor: &[f64], rng: &mut R) -> PhaseGenome {
    let mut child = receiver.to_vec();
    if receiver.len() >= 2 && donor.len() == receiver.len() {
        let (a, b) = crossover_points(receiver.len(), rng);
        child[a..=b].copy_from_slice(&donor[a..=b]);
    }
    child
}

/// Breeds the next population from the mating pool (the tournament's winners, one per slot) the
/// way the authors' script does: a random permutation of the pool; for each of its n/2
/// overlapping pairs, with probability `crossover_probability` two children by
/// [`segment_child`] (first parent receiving, then second), else copies of both; the children
/// fill slots 0, 1, 2, … (an odd pool keeps its last tournament winner in the last slot); then
/// each individual, with probability `mutation_probability`, gets one gene redrawn from `values`.
pub fn breed<R: Rng + ?Sized>(
    pool: &[&PhaseGenome],
    crossover_probability: f64,
    mutation_probability: f64,
    values: &Uniform<f64>,
    rng: &mut R,
) -> Vec<PhaseGenome> {
    let mut perm: Vec<usize> = (0..pool.len()).collect();
    perm.shuffle(rng);
    let mut next: Vec<PhaseGenome> = pool.iter().map(|g| (*g).clone()).collect();
    for (k, (mother, father)) in overlapping_pairs(&perm).into_iter().enumerate() {
        let (mother, father) = (pool[mother], pool[father]);
        let (first, second) = if rng.random_bool(crossover_probability) {
            (
                segment_child(mother, father, rng),
                segment_child(father, mother, rng),
            )
        } else {
            (mother.clone(), father.clone())
        };
        next[2 * k] = first;
        next[2 * k + 1] = second;
    }
    for child in &mut next {
        if rng.random_bool(mutation_probability) {
            replace_one_gene(child, values, rng);
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generation_rng;

    /// The authors' loop: `for index in range(0, int(50 / 2))`, mother `crossover_aux[index]`,
    /// father `crossover_aux[index + 1]`.
    #[test]
    fn pairs_overlap_and_only_the_first_26_of_50_slots_of_the_permutation_are_parents() {
        let perm: Vec<usize> = (0..50).rev().collect();
        let pairs = overlapping_pairs(&perm);
        assert_eq!(pairs.len(), 25);
        assert_eq!(pairs[0], (49, 48));
        assert_eq!(pairs[1], (48, 47));
        assert_eq!(pairs[24], (25, 24));
        let mut parents: Vec<usize> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        parents.sort_unstable();
        parents.dedup();
        assert_eq!(parents, (24..50).collect::<Vec<_>>());
        // Every parent but the two ends of the chain mates twice.
        for slot in 25..49 {
            let times = pairs
                .iter()
                .filter(|&&(a, b)| a == slot || b == slot)
                .count();
            assert_eq!(times, 2, "slot {slot}");
        }
    }

    #[test]
    fn an_odd_pool_makes_one_child_fewer_than_its_size() {
        assert_eq!(overlapping_pairs(&[0, 1, 2, 3, 4]), vec![(0, 1), (1, 2)]);
    }

    /// `__recombine_arrays(child, receiver, heritage)`: two distinct sorted points, the inclusive
    /// segment from `heritage`, the rest from `receiver`.
    #[test]
    fn a_child_is_its_receiver_with_one_inclusive_segment_of_at_least_two_donor_genes() {
        let receiver: Vec<f64> = (0..12).map(f64::from).collect();
        let donor: Vec<f64> = (0..12).map(|i| 100.0 + f64::from(i)).collect();
        for generation in 0..300 {
            let child = segment_child(&receiver, &donor, &mut generation_rng(5, generation));
            let from_donor: Vec<usize> = (0..12).filter(|&i| child[i] >= 100.0).collect();
            assert!(from_donor.len() >= 2, "{from_donor:?}");
            assert_eq!(
                from_donor.last().unwrap() - from_donor[0] + 1,
                from_donor.len()
            );
            for i in 0..12 {
                assert!(child[i] == receiver[i] || child[i] == donor[i]);
            }
        }
    }

    /// The script calls `__recombine_arrays` once per child, so the two children of one pair
    /// usually cross at different points (unlike the standard GA's segment swap).
    #[test]
    fn the_two_children_of_a_pair_draw_their_own_points() {
        let a: Vec<f64> = vec![0.0; 40];
        let b: Vec<f64> = vec![1.0; 40];
        let values = Uniform::new_inclusive(-1.0, 1.0).unwrap();
        let mut differ = 0;
        for generation in 0..50 {
            let next = breed(
                &[&a, &b],
                1.0,
                0.0,
                &values,
                &mut generation_rng(9, generation),
            );
            let (first, second) = (&next[0], &next[1]);
            let complementary = (0..40).all(|i| first[i] + second[i] == 1.0);
            differ += usize::from(!complementary);
        }
        assert!(
            differ > 40,
            "children complementary in {} of 50 pairs",
            50 - differ
        );
    }

    #[test]
    fn without_crossover_or_mutation_the_children_are_the_chains_parents() {
        let pool: Vec<PhaseGenome> = (0..6).map(|i| vec![f64::from(i); 4]).collect();
        let refs: Vec<&PhaseGenome> = pool.iter().collect();
        let values = Uniform::new_inclusive(-1.0, 1.0).unwrap();
        let next = breed(&refs, 0.0, 0.0, &values, &mut generation_rng(2, 3));
        // Slots 2k and 2k+1 hold perm[k] and perm[k+1]: a chain of 4 distinct genomes.
        let ids: Vec<f64> = next.iter().map(|g| g[0]).collect();
        assert_eq!(ids[1], ids[2]);
        assert_eq!(ids[3], ids[4]);
        let mut distinct = ids.clone();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        assert_eq!(distinct.len(), 4, "{ids:?}");
    }
}
