//! The Kruskal–Wallis H test: do k independent samples come from one distribution?

use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::{check, rank, StatsError};

/// The result of [`kruskal`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kruskal {
    /// The H statistic, corrected for ties.
    pub h: f64,
    /// Upper tail of χ² with `df` degrees of freedom at `h`.
    pub p: f64,
    /// Degrees of freedom: number of groups − 1.
    pub df: usize,
}

/// Kruskal–Wallis H test over two or more non-empty groups of finite values.
///
/// Follows `scipy.stats.kruskal(*groups)` 1.17: H = 12/(N(N+1)) Σ Rᵢ²/nᵢ − 3(N+1) over the
/// average ranks of the pooled data, divided by 1 − Σ(t³ − t)/(N³ − N), and p = `chi2.sf(H, k − 1)`.
/// All values identical (where scipy divides by zero) is [`StatsError::Constant`].
pub fn kruskal(groups: &[&[f64]]) -> Result<Kruskal, StatsError> {
    check::groups(groups, "kruskal")?;
    let pooled: Vec<f64> = groups.iter().flat_map(|g| g.iter().copied()).collect();
    let (ranks, ties) = rank::average_ranks(&pooled);
    let n = pooled.len() as f64;
    let correction = 1.0 - rank::tie_sum(&ties) / (n.powi(3) - n);
    if correction <= 0.0 {
        return Err(StatsError::Constant { test: "kruskal" });
    }
    let mut start = 0;
    let mut ssbn = 0.0;
    for g in groups {
        let sum: f64 = ranks[start..start + g.len()].iter().sum();
        ssbn += sum * sum / g.len() as f64;
        start += g.len();
    }
    let h = (12.0 / (n * (n + 1.0)) * ssbn - 3.0 * (n + 1.0)) / correction;
    let df = groups.len() - 1;
    let chi2 = ChiSquared::new(df as f64).expect("df >= 1");
    Ok(Kruskal {
        h,
        p: chi2.sf(h).clamp(0.0, 1.0),
        df,
    })
}
