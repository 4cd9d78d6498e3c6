//! Binary tournament selection.

use rand::seq::SliceRandom;
use rand::Rng;

use crate::algorithm::fitness_rank;
use crate::Evaluation;

/// Whether `a` ranks strictly above `b`; a failed evaluation (or a non-finite fitness, see
/// [`fitness_rank`]) ranks below every fitness and two failed evaluations tie.
pub fn ranks_above(a: &Evaluation, b: &Evaluation) -> bool {
    match (fitness_rank(a), fitness_rank(b)) {
        (Some(fa), Some(fb)) => fa > fb,
        (Some(_), None) => true,
        (None, _) => false,
    }
}

/// Binary tournament: individual `i` meets individual `perm[i]` of a random permutation and the
/// strictly better one wins slot `i` (on a tie, `i`). Returns the winners' indices, one per
/// individual, so the mating pool has the population's size.
pub fn binary_tournament<R: Rng + ?Sized>(evaluations: &[Evaluation], rng: &mut R) -> Vec<usize> {
    let mut opponents: Vec<usize> = (0..evaluations.len()).collect();
    opponents.shuffle(rng);
    opponents
        .into_iter()
        .enumerate()
        .map(|(i, j)| {
            if ranks_above(&evaluations[j], &evaluations[i]) {
                j
            } else {
                i
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generation_rng;

    fn failed() -> Evaluation {
        Evaluation::Failed {
            reason: "diverged".into(),
        }
    }

    #[test]
    fn failed_and_non_finite_rank_below_every_fitness() {
        let low = Evaluation::Fitness(-1e300);
        assert!(ranks_above(&low, &failed()));
        assert!(!ranks_above(&failed(), &low));
        assert!(!ranks_above(&failed(), &failed()));
        assert!(ranks_above(&low, &Evaluation::Fitness(f64::NAN)));
        assert!(ranks_above(&low, &Evaluation::Fitness(f64::INFINITY)));
        assert!(!ranks_above(
            &Evaluation::Fitness(1.0),
            &Evaluation::Fitness(1.0)
        ));
    }

    #[test]
    fn the_best_always_wins_its_tournaments_and_the_worst_never_wins() {
        let evaluations: Vec<Evaluation> = (0..10)
            .map(|i| {
                if i == 3 {
                    failed()
                } else {
                    Evaluation::Fitness(i as f64)
                }
            })
            .collect();
        for generation in 0..20 {
            let winners = binary_tournament(&evaluations, &mut generation_rng(7, generation));
            assert_eq!(winners.len(), 10);
            assert_eq!(winners[9], 9, "the best keeps its own slot");
            assert!(!winners.contains(&3) || winners[3] == 3);
            for (i, &w) in winners.iter().enumerate() {
                assert!(!ranks_above(&evaluations[i], &evaluations[w]));
            }
        }
    }
}
