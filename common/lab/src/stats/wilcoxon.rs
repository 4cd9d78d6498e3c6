//! The paired, two-sided Wilcoxon signed-rank test.

use statrs::distribution::{ContinuousCDF, Normal};

use super::{check, rank, StatsError};

/// Largest number of pairs for which scipy's `method="auto"` considers an exact p-value.
pub const WILCOXON_EXACT_MAX_N: usize = 50;
/// Largest number of pairs for which scipy's `method="auto"` runs a complete permutation test
/// when there are ties or zero differences (2¹³ sign patterns fit its 9999 resamples).
pub const WILCOXON_PERMUTATION_MAX_N: usize = 13;

/// How the p-value of [`wilcoxon_with`] is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WilcoxonMethod {
    /// scipy's default choice: [`Exact`](Self::Exact) for n ≤ 50 with no ties and no zero
    /// differences, [`Permutation`](Self::Permutation) for n ≤ 13 otherwise, else
    /// [`Asymptotic`](Self::Asymptotic) (n counts every pair, zeros included).
    Auto,
    /// The exact null distribution of the positive rank sum (scipy's `method="exact"`; with ties,
    /// scipy's conservative rounding of the statistic).
    Exact,
    /// Every sign pattern of the non-zero differences with their actual (tied) ranks: what
    /// scipy's `PermutationMethod()` enumerates completely when 2ⁿ ≤ 9999.
    Permutation,
    /// The normal approximation with the tie correction, no continuity correction (scipy's
    /// `method="asymptotic"`, `correction=False`).
    Asymptotic,
}

/// The result of [`wilcoxon`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wilcoxon {
    /// The smaller of the positive and negative rank sums.
    pub statistic: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// The method that produced `p` (never [`WilcoxonMethod::Auto`]).
    pub method: WilcoxonMethod,
    /// Number of non-zero differences (those that were ranked).
    pub n_ranked: usize,
    /// Number of zero differences (dropped).
    pub n_zero: usize,
}

/// Paired two-sided Wilcoxon signed-rank test of `x - y`, scipy 1.17's defaults.
///
/// Follows `scipy.stats.wilcoxon(x, y)`: `zero_method="wilcox"` (zero differences are dropped
/// before ranking), `correction=False`, `alternative="two-sided"`, `method="auto"` (see
/// [`WilcoxonMethod::Auto`]). The statistic is min(R⁺, R⁻) as scipy reports it.
pub fn wilcoxon(x: &[f64], y: &[f64]) -> Result<Wilcoxon, StatsError> {
    wilcoxon_with(x, y, WilcoxonMethod::Auto)
}

/// [`wilcoxon`] with the p-value method chosen by the caller.
pub fn wilcoxon_with(x: &[f64], y: &[f64], method: WilcoxonMethod) -> Result<Wilcoxon, StatsError> {
    check::finite_sample(x, 0)?;
    check::finite_sample(y, 1)?;
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    if let Some(index) = d.iter().position(|v| !v.is_finite()) {
        // Two finite values whose difference overflows.
        return Err(StatsError::NonFinite {
            sample: 0,
            index,
            value: d[index],
        });
    }
    let nonzero: Vec<f64> = d.iter().copied().filter(|&v| v != 0.0).collect();
    let n_zero = d.len() - nonzero.len();
    if nonzero.is_empty() {
        return Err(StatsError::AllZeroDifferences);
    }
    let magnitudes: Vec<f64> = nonzero.iter().map(|v| v.abs()).collect();
    let (ranks, ties) = rank::average_ranks(&magnitudes);
    // Folded from +0.0: an empty f64 `sum()` is −0.0, which would print as a statistic of "-0".
    let rank_sum = |positive: bool| -> f64 {
        nonzero
            .iter()
            .zip(&ranks)
            .filter(|(v, _)| (**v > 0.0) == positive)
            .fold(0.0, |s, (_, r)| s + r)
    };
    let (r_plus, r_minus) = (rank_sum(true), rank_sum(false));
    let has_ties = ties.iter().any(|&t| t > 1);
    let method = match method {
        WilcoxonMethod::Auto if d.len() > WILCOXON_EXACT_MAX_N => WilcoxonMethod::Asymptotic,
        WilcoxonMethod::Auto if !has_ties && n_zero == 0 => WilcoxonMethod::Exact,
        WilcoxonMethod::Auto if d.len() <= WILCOXON_PERMUTATION_MAX_N => {
            WilcoxonMethod::Permutation
        }
        WilcoxonMethod::Auto => WilcoxonMethod::Asymptotic,
        chosen => chosen,
    };
    let p = match method {
        WilcoxonMethod::Exact => exact_p(ranks.len(), r_plus),
        WilcoxonMethod::Permutation => permutation_p(&ranks, r_plus),
        _ => asymptotic_p(ranks.len(), rank::tie_sum(&ties), r_plus),
    };
    Ok(Wilcoxon {
        statistic: r_plus.min(r_minus),
        p: p.clamp(0.0, 1.0),
        method,
        n_ranked: ranks.len(),
        n_zero,
    })
}

/// Probabilities of R⁺ = 0 … n(n+1)/2 when each of the ranks 1 … n is positive with chance ½.
fn null_distribution(n: usize) -> Vec<f64> {
    let mut pmf = vec![1.0];
    for k in 1..=n {
        let mut next = vec![0.0; pmf.len() + k];
        for (s, &p) in pmf.iter().enumerate() {
            next[s] += 0.5 * p;
            next[s + k] += 0.5 * p;
        }
        pmf = next;
    }
    pmf
}

/// Exact two-sided p: 2 min(P(R⁺ ≥ ⌊r⌋), P(R⁺ ≤ ⌈r⌉)).
fn exact_p(n: usize, r_plus: f64) -> f64 {
    let pmf = null_distribution(n);
    let upper = r_plus.floor() as usize;
    let lower = (r_plus.ceil() as usize).min(pmf.len() - 1);
    let mean = n as f64 * (n as f64 + 1.0) / 4.0;
    // Sum the shorter tail, as scipy does, and take the complement for the other side.
    let cdf = |k: usize| -> f64 {
        if k as f64 <= mean {
            pmf[..=k].iter().sum()
        } else {
            1.0 - pmf[k + 1..].iter().sum::<f64>()
        }
    };
    let sf = |k: usize| -> f64 {
        if k as f64 <= mean {
            pmf[k..].iter().sum()
        } else {
            1.0 - pmf[..k].iter().sum::<f64>()
        }
    };
    2.0 * sf(upper).min(cdf(lower))
}

/// Two-sided p over all 2ⁿ sign patterns of the (possibly tied) ranks: ranks are multiples of
/// ½, so the rank sums are counted exactly on a grid of halves.
fn permutation_p(ranks: &[f64], r_plus: f64) -> f64 {
    let doubled: Vec<usize> = ranks.iter().map(|r| (2.0 * r).round() as usize).collect();
    let total: usize = doubled.iter().sum();
    let mut counts = vec![0.0_f64; total + 1];
    counts[0] = 1.0;
    let mut reach = 0;
    for &r in &doubled {
        for s in (0..=reach).rev() {
            let c = counts[s];
            counts[s + r] += c;
        }
        reach += r;
    }
    let observed = (2.0 * r_plus).round() as usize;
    let all: f64 = counts.iter().sum();
    let at_most: f64 = counts[..=observed].iter().sum();
    let at_least: f64 = counts[observed..].iter().sum();
    2.0 * at_most.min(at_least) / all
}

/// Normal approximation with the tie correction: z = (R⁺ − n(n+1)/4) / σ.
fn asymptotic_p(n: usize, tie_sum: f64, r_plus: f64) -> f64 {
    let nf = n as f64;
    let mean = nf * (nf + 1.0) / 4.0;
    let sigma = ((nf * (nf + 1.0) * (2.0 * nf + 1.0) - tie_sum / 2.0) / 24.0).sqrt();
    let z = (r_plus - mean) / sigma;
    let normal = Normal::new(0.0, 1.0).expect("the standard normal is valid");
    2.0 * normal.sf(z.abs())
}
