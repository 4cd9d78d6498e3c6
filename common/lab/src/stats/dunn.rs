//! Dunn's post-hoc test: pairwise comparisons of mean ranks after Kruskal–Wallis.

use statrs::distribution::{ContinuousCDF, Normal};

use super::{check, rank, StatsError};

/// How the pairwise p-values of [`dunn`] are adjusted for multiple comparisons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PAdjust {
    /// Unadjusted.
    None,
    /// p · m, capped at 1 (m = number of comparisons).
    Bonferroni,
    /// Holm's step-down: the i-th smallest p times (m − i + 1), made monotone, capped at 1.
    Holm,
}

impl PAdjust {
    /// All methods, in the order the report lists them.
    pub const ALL: [PAdjust; 3] = [PAdjust::None, PAdjust::Bonferroni, PAdjust::Holm];

    /// The name scikit-posthocs / statsmodels use (`"none"` for no adjustment).
    pub fn name(self) -> &'static str {
        match self {
            PAdjust::None => "none",
            PAdjust::Bonferroni => "bonferroni",
            PAdjust::Holm => "holm",
        }
    }
}

/// One comparison of groups `i` < `j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DunnPair {
    /// Index of the first group.
    pub i: usize,
    /// Index of the second group.
    pub j: usize,
    /// (mean rank of i − mean rank of j) / its standard error (signed; p uses |z|).
    pub z: f64,
    /// Unadjusted two-sided p-value.
    pub p: f64,
}

/// The result of [`dunn`].
#[derive(Debug, Clone, PartialEq)]
pub struct Dunn {
    /// Mean rank of each group in the pooled ranking (higher = larger values).
    pub mean_ranks: Vec<f64>,
    /// Every pair i < j, in the order (0,1), (0,2), …, (1,2), …
    pub pairs: Vec<DunnPair>,
}

impl Dunn {
    /// The pairs' p-values adjusted by `method`, in the order of [`Dunn::pairs`].
    pub fn adjusted(&self, method: PAdjust) -> Vec<f64> {
        let raw: Vec<f64> = self.pairs.iter().map(|p| p.p).collect();
        p_adjust(&raw, method)
    }
}

/// Dunn's test over two or more non-empty groups of finite values.
///
/// Follows scikit-posthocs 0.19 `posthoc_dunn(groups, p_adjust=None)`: z = |R̄ᵢ − R̄ⱼ| /
/// √((N(N+1)/12 − Σ(t³ − t)/(12(N − 1))) (1/nᵢ + 1/nⱼ)) over the average ranks of the pooled data,
/// p = 2 `norm.sf(|z|)`. Adjust with [`Dunn::adjusted`]. All values identical (where
/// scikit-posthocs divides by zero) is [`StatsError::Constant`].
pub fn dunn(groups: &[&[f64]]) -> Result<Dunn, StatsError> {
    check::groups(groups, "dunn")?;
    let pooled: Vec<f64> = groups.iter().flat_map(|g| g.iter().copied()).collect();
    let (ranks, ties) = rank::average_ranks(&pooled);
    let n = pooled.len() as f64;
    let variance = n * (n + 1.0) / 12.0 - rank::tie_sum(&ties) / (12.0 * (n - 1.0));
    if variance <= 0.0 {
        return Err(StatsError::Constant { test: "dunn" });
    }
    let mut start = 0;
    let mean_ranks: Vec<f64> = groups
        .iter()
        .map(|g| {
            let mean = ranks[start..start + g.len()].iter().sum::<f64>() / g.len() as f64;
            start += g.len();
            mean
        })
        .collect();
    let normal = Normal::new(0.0, 1.0).expect("the standard normal is valid");
    let mut pairs = Vec::new();
    for i in 0..groups.len() {
        for j in i + 1..groups.len() {
            let se =
                (variance * (1.0 / groups[i].len() as f64 + 1.0 / groups[j].len() as f64)).sqrt();
            let z = (mean_ranks[i] - mean_ranks[j]) / se;
            let p = (2.0 * normal.sf(z.abs())).clamp(0.0, 1.0);
            pairs.push(DunnPair { i, j, z, p });
        }
    }
    Ok(Dunn { mean_ranks, pairs })
}

/// Adjusts p-values for multiple comparisons, as statsmodels' `multipletests(p, method)[1]`
/// (which scikit-posthocs calls): Bonferroni min(p·m, 1); Holm: sort ascending, multiply the
/// i-th (0-based) by m − i, take the running maximum, cap at 1, restore the input order.
pub fn p_adjust(p: &[f64], method: PAdjust) -> Vec<f64> {
    let m = p.len() as f64;
    match method {
        PAdjust::None => p.to_vec(),
        PAdjust::Bonferroni => p.iter().map(|v| (v * m).min(1.0)).collect(),
        PAdjust::Holm => {
            let mut order: Vec<usize> = (0..p.len()).collect();
            order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
            let mut out = vec![0.0; p.len()];
            let mut running: f64 = 0.0;
            for (rank, &i) in order.iter().enumerate() {
                running = running.max(p[i] * (m - rank as f64));
                out[i] = running.min(1.0);
            }
            out
        }
    }
}
