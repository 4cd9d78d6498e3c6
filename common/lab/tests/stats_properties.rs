//! Invariants of the tests on random data: p-values are probabilities, the tests ignore the
//! order of groups and a common shift, Holm never exceeds Bonferroni, and the exact and normal
//! Wilcoxon p-values meet for large n. Data lie on a grid of sixteenths so that shifts are exact.

use bha_lab::stats::{
    describe, dunn, kruskal, p_adjust, shapiro, wilcoxon, wilcoxon_with, PAdjust, WilcoxonMethod,
};
use proptest::prelude::*;

/// Values k/16 for |k| ≤ 4000: exact in f64 under integer shifts, with ties likely.
fn grid(len: std::ops::Range<usize>) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-4000i32..=4000).prop_map(|k| f64::from(k) / 16.0), len)
}

fn groups() -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(grid(1..25), 2..6).prop_filter("not all values identical", |g| {
        let first = g[0][0];
        g.iter().flatten().any(|&v| v != first)
    })
}

fn unit(p: f64) -> bool {
    (0.0..=1.0).contains(&p)
}

fn refs(g: &[Vec<f64>]) -> Vec<&[f64]> {
    g.iter().map(Vec::as_slice).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn p_values_are_probabilities(g in groups(), x in grid(3..200), pairs in grid(1..60)) {
        if let Ok(s) = shapiro(&x) {
            prop_assert!(unit(s.p) && s.w > 0.0 && s.w <= 1.0, "{s:?}");
        }
        let y: Vec<f64> = pairs.iter().rev().copied().collect();
        if let Ok(w) = wilcoxon(&pairs, &y) {
            prop_assert!(unit(w.p), "{w:?}");
        }
        let k = kruskal(&refs(&g)).unwrap();
        prop_assert!(unit(k.p) && k.h >= -1e-9, "{k:?}");
        let d = dunn(&refs(&g)).unwrap();
        for m in PAdjust::ALL {
            prop_assert!(d.adjusted(m).into_iter().all(unit));
        }
    }

    #[test]
    fn kruskal_and_dunn_ignore_the_order_of_groups(g in groups(), seed in any::<u64>()) {
        let k = g.len();
        // A permutation of the groups from the seed.
        let mut perm: Vec<usize> = (0..k).collect();
        let mut s = seed;
        for i in (1..k).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            perm.swap(i, (s >> 33) as usize % (i + 1));
        }
        let shuffled: Vec<Vec<f64>> = perm.iter().map(|&i| g[i].clone()).collect();
        let (a, b) = (kruskal(&refs(&g)).unwrap(), kruskal(&refs(&shuffled)).unwrap());
        prop_assert!((a.h - b.h).abs() <= 1e-9 * a.h.abs().max(1.0) && (a.p - b.p).abs() <= 1e-12);
        let (da, db) = (dunn(&refs(&g)).unwrap(), dunn(&refs(&shuffled)).unwrap());
        let holm_a = da.adjusted(PAdjust::Holm);
        let holm_b = db.adjusted(PAdjust::Holm);
        for (pa, ha) in da.pairs.iter().zip(&holm_a) {
            // Group i of g is group inv[i] of shuffled.
            let inv = |i: usize| perm.iter().position(|&p| p == i).unwrap();
            let (bi, bj) = (inv(pa.i).min(inv(pa.j)), inv(pa.i).max(inv(pa.j)));
            let k = db.pairs.iter().position(|p| p.i == bi && p.j == bj).unwrap();
            prop_assert!((pa.p - db.pairs[k].p).abs() <= 1e-12);
            prop_assert!((ha - holm_b[k]).abs() <= 1e-12);
        }
    }

    #[test]
    fn a_common_shift_changes_no_test(g in groups(), x in grid(3..120), shift in -5000i32..5000) {
        let c = f64::from(shift);
        let moved: Vec<Vec<f64>> = g.iter().map(|v| v.iter().map(|a| a + c).collect()).collect();
        prop_assert_eq!(kruskal(&refs(&g)), kruskal(&refs(&moved)));
        prop_assert_eq!(dunn(&refs(&g)), dunn(&refs(&moved)));
        let xm: Vec<f64> = x.iter().map(|a| a + c).collect();
        prop_assert_eq!(shapiro(&x), shapiro(&xm));
        let y: Vec<f64> = x.iter().rev().copied().collect();
        let ym: Vec<f64> = y.iter().map(|a| a + c).collect();
        prop_assert_eq!(wilcoxon(&x, &y), wilcoxon(&xm, &ym));
        let (d, dm) = (describe(&x).unwrap(), describe(&xm).unwrap());
        prop_assert!((d.std - dm.std).abs() <= 1e-9 * d.std.max(1.0));
        prop_assert!((d.mean + c - dm.mean).abs() <= 1e-9 * dm.mean.abs().max(1.0));
        prop_assert_eq!(d.median + c, dm.median);
    }

    #[test]
    fn holm_lies_between_raw_and_bonferroni(p in prop::collection::vec(0.0f64..=1.0, 1..30)) {
        let holm = p_adjust(&p, PAdjust::Holm);
        let bonf = p_adjust(&p, PAdjust::Bonferroni);
        for ((raw, h), b) in p.iter().zip(&holm).zip(&bonf) {
            prop_assert!(raw <= h && h <= b && *b <= 1.0, "{raw} {h} {b}");
        }
    }

    #[test]
    fn wilcoxon_is_symmetric_in_its_arguments(x in grid(1..40), y in grid(1..40)) {
        let n = x.len().min(y.len());
        let (x, y) = (&x[..n], &y[..n]);
        match (wilcoxon(x, y), wilcoxon(y, x)) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(a.statistic, b.statistic);
                prop_assert!((a.p - b.p).abs() <= 1e-12);
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

/// Distinct magnitudes 1..=n (no ties, no zeros) with random signs, as paired data against 0.
fn signed_ranks(min: usize, max: usize) -> impl Strategy<Value = Vec<f64>> {
    (min..max).prop_flat_map(|n| {
        prop::collection::vec(any::<bool>(), n).prop_map(|signs| {
            signs
                .iter()
                .enumerate()
                .map(|(i, &s)| if s { i as f64 + 1.0 } else { -(i as f64) - 1.0 })
                .collect()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn exact_and_normal_wilcoxon_agree_for_large_n(d in signed_ranks(60, 160)) {
        let zero = vec![0.0; d.len()];
        let exact = wilcoxon_with(&d, &zero, WilcoxonMethod::Exact).unwrap();
        let normal = wilcoxon_with(&d, &zero, WilcoxonMethod::Asymptotic).unwrap();
        prop_assert_eq!(exact.statistic, normal.statistic);
        prop_assert!((exact.p - normal.p).abs() < 0.01, "exact {} normal {}", exact.p, normal.p);
    }

    #[test]
    fn permutation_equals_exact_without_ties(d in signed_ranks(1, 40)) {
        let zero = vec![0.0; d.len()];
        let exact = wilcoxon_with(&d, &zero, WilcoxonMethod::Exact).unwrap();
        let perm = wilcoxon_with(&d, &zero, WilcoxonMethod::Permutation).unwrap();
        prop_assert!((exact.p - perm.p).abs() <= 1e-12, "exact {} permutation {}", exact.p, perm.p);
    }
}
