//! The statistics row of one evaluated generation.

use crate::{Evaluation, GenerationReport};

use crate::neat::fitness_rank;

/// Summarises one generation's evaluations. Statistics cover the successful evaluations only;
/// failed ones (and non-finite fitnesses) are counted in `failed`.
pub fn summarize(generation: u32, evaluations: &[Evaluation], species: usize) -> GenerationReport {
    let mut fitnesses: Vec<f64> = evaluations.iter().filter_map(fitness_rank).collect();
    fitnesses.sort_by(f64::total_cmp);
    let n = fitnesses.len();
    let mean = (n > 0).then(|| fitnesses.iter().sum::<f64>() / n as f64);
    let median = (n > 0).then(|| {
        if n % 2 == 1 {
            fitnesses[n / 2]
        } else {
            (fitnesses[n / 2 - 1] + fitnesses[n / 2]) / 2.0
        }
    });
    let std =
        mean.map(|m| (fitnesses.iter().map(|f| (f - m) * (f - m)).sum::<f64>() / n as f64).sqrt());
    GenerationReport {
        generation,
        best: fitnesses.last().copied(),
        mean,
        median,
        std,
        species,
        evaluations: evaluations.len(),
        failed: evaluations.len() - n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_skip_failed_evaluations() {
        let evaluations = vec![
            Evaluation::Fitness(3.0),
            Evaluation::Failed {
                reason: "diverged".into(),
            },
            Evaluation::Fitness(1.0),
            Evaluation::Fitness(f64::NAN),
        ];
        let r = summarize(4, &evaluations, 1);
        assert_eq!(r.generation, 4);
        assert_eq!(r.best, Some(3.0));
        assert_eq!(r.mean, Some(2.0));
        assert_eq!(r.median, Some(2.0));
        assert_eq!(r.std, Some(1.0));
        assert_eq!((r.evaluations, r.failed, r.species), (4, 2, 1));
    }

    #[test]
    fn all_failed_gives_no_statistics() {
        let r = summarize(0, &[Evaluation::Failed { reason: "x".into() }], 1);
        assert_eq!((r.best, r.mean, r.median, r.std), (None, None, None, None));
        assert_eq!(r.failed, 1);
    }
}
