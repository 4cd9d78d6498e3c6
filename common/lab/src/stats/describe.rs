//! Descriptive statistics of one sample with the 95 % confidence interval of its mean.

use statrs::distribution::{ContinuousCDF, StudentsT};

use super::{check, StatsError};

/// Confidence level of [`Describe::ci95`].
pub const CI_LEVEL: f64 = 0.95;

/// Summary of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Describe {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (mean of the two middle values when `n` is even).
    pub median: f64,
    /// Sample standard deviation (divisor n − 1).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// 95 % confidence interval of the mean, Student t with n − 1 degrees of freedom.
    pub ci95: (f64, f64),
}

/// Describes a sample of at least two finite values.
///
/// Follows scipy 1.17: `np.mean`, `np.median`, `np.std(ddof=1)`, `np.min`, `np.max`, and
/// `scipy.stats.t.interval(0.95, n - 1, loc=mean, scale=scipy.stats.sem(x))` (the quantile from
/// `statrs`' Student t). Two values are the minimum because the standard deviation needs n − 1 > 0.
pub fn describe(x: &[f64]) -> Result<Describe, StatsError> {
    check::finite_sample(x, 0)?;
    let n = x.len();
    if n < 2 {
        return Err(StatsError::TooFew {
            test: "describe",
            need: 2,
            got: n,
        });
    }
    let nf = n as f64;
    let mean = x.iter().sum::<f64>() / nf;
    let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    };
    let t = StudentsT::new(0.0, 1.0, nf - 1.0)
        .expect("n >= 2 gives positive degrees of freedom")
        .inverse_cdf(0.5 + CI_LEVEL / 2.0);
    let half = t * std / nf.sqrt();
    Ok(Describe {
        n,
        mean,
        median,
        std,
        min: sorted[0],
        max: sorted[n - 1],
        ci95: (mean - half, mean + half),
    })
}
