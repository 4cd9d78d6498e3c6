//! The one-line ranking statement of a study, e.g. "NEAT > HyperNEAT > SGA (Dunn, Holm, p < 0.01)".

use crate::stats::{Dunn, PAdjust};

/// Significance level of the ranking statement.
pub const RANKING_ALPHA: f64 = 0.05;

/// Round bounds quoted for the significant steps ("p < 0.01"); α itself is the last resort.
const P_BOUNDS: [f64; 3] = [0.001, 0.01, 0.05];

/// Two neighbours in the ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct RankStep {
    /// The group with the higher mean rank.
    pub higher: String,
    /// The next group down.
    pub lower: String,
    /// Holm-adjusted Dunn p-value of the two (adjusted over all pairs, not only neighbours).
    pub p_holm: f64,
    /// Whether `p_holm` < α.
    pub significant: bool,
}

/// Groups ordered by mean rank, highest first, with the tests between neighbours.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// Group names, highest mean rank (largest values) first; equal mean ranks keep input order.
    pub order: Vec<String>,
    /// `order[k]` against `order[k + 1]`.
    pub steps: Vec<RankStep>,
    /// The significance level used.
    pub alpha: f64,
    /// The largest Holm p-value among the significant steps, if any.
    pub largest_significant_p: Option<f64>,
    /// The smallest Holm p-value among the steps that are not significant, if any.
    pub smallest_insignificant_p: Option<f64>,
    /// One line: names joined by `>` (significant) or `~` (not), then the evidence, e.g.
    /// `NEAT > HyperNEAT > SGA (Dunn, Holm, p < 0.01)` or
    /// `NEAT ~ HyperNEAT > SGA (Dunn, Holm, >: p < 0.01, ~: p >= 0.41)`.
    pub statement: String,
}

/// Ranks the groups `names` (the order `dunn` was run in) by Dunn's mean ranks and tests each
/// neighbouring pair with its Holm-adjusted p-value at level `alpha`. Larger values rank higher.
///
/// # Panics
/// If `names` has fewer entries than `dunn` has groups (a caller's bug, not bad data).
pub fn ranking(names: &[&str], dunn: &Dunn, alpha: f64) -> Ranking {
    let mut order: Vec<usize> = (0..dunn.mean_ranks.len()).collect();
    order.sort_by(|&a, &b| dunn.mean_ranks[b].total_cmp(&dunn.mean_ranks[a]));
    let holm = dunn.adjusted(PAdjust::Holm);
    let p_of = |a: usize, b: usize| -> f64 {
        let (i, j) = (a.min(b), a.max(b));
        dunn.pairs
            .iter()
            .zip(&holm)
            .find(|(p, _)| p.i == i && p.j == j)
            .map_or(1.0, |(_, &p)| p)
    };
    let steps: Vec<RankStep> = order
        .windows(2)
        .map(|w| {
            let p_holm = p_of(w[0], w[1]);
            RankStep {
                higher: names[w[0]].to_string(),
                lower: names[w[1]].to_string(),
                p_holm,
                significant: p_holm < alpha,
            }
        })
        .collect();
    let p_where = |significant: bool| {
        steps
            .iter()
            .filter(move |s| s.significant == significant)
            .map(|s| s.p_holm)
    };
    let largest_significant_p = p_where(true).reduce(f64::max);
    let smallest_insignificant_p = p_where(false).reduce(f64::min);
    let mut line = names[order[0]].to_string();
    for s in &steps {
        line.push_str(if s.significant { " > " } else { " ~ " });
        line.push_str(&s.lower);
    }
    let below = largest_significant_p.map(|p| {
        let bound = P_BOUNDS
            .into_iter()
            .find(|&b| p < b && b <= alpha)
            .unwrap_or(alpha);
        format!("p < {bound}")
    });
    // Rounded down, so that the bound stays true.
    let above =
        smallest_insignificant_p.map(|p| format!("p >= {:.2}", (p * 100.0).floor() / 100.0));
    let evidence = match (below, above) {
        (Some(b), None) => b,
        (None, Some(a)) => format!("no step significant at {alpha}, {a}"),
        (Some(b), Some(a)) => format!(">: {b}, ~: {a}"),
        (None, None) => "one group".to_string(),
    };
    Ranking {
        order: order.iter().map(|&k| names[k].to_string()).collect(),
        steps,
        alpha,
        largest_significant_p,
        smallest_insignificant_p,
        statement: format!("{line} (Dunn, Holm, {evidence})"),
    }
}
