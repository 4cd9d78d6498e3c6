//! Every statistic and p-value against scipy 1.17.1 / scikit-posthocs 0.19.0 (values and the
//! calls that made them in `tests/data/reference.json`, written by `tests/data/make_reference.py`).

mod stats_support;

use bha_lab::stats::{
    describe, dunn, kruskal, shapiro, wilcoxon, wilcoxon_with, PAdjust, WilcoxonMethod,
};
use stats_support::{close, reference};

#[test]
fn reference_file_is_from_the_versions_the_docs_name() {
    let r = reference();
    assert_eq!(r.versions["scipy"], "1.17.1");
    assert_eq!(r.versions["scikit-posthocs"], "0.19.0");
}

#[test]
fn describe_matches_numpy_and_scipy_t_interval() {
    let cases = reference().describe;
    assert!(cases.len() >= 5);
    for c in cases {
        let d = describe(&c.x).unwrap();
        assert_eq!(d.n, c.n, "{}", c.name);
        close(&format!("{} mean", c.name), d.mean, c.mean);
        close(&format!("{} median", c.name), d.median, c.median);
        close(&format!("{} std", c.name), d.std, c.std);
        close(&format!("{} min", c.name), d.min, c.min);
        close(&format!("{} max", c.name), d.max, c.max);
        close(&format!("{} ci low", c.name), d.ci95.0, c.ci95[0]);
        close(&format!("{} ci high", c.name), d.ci95.1, c.ci95[1]);
    }
}

#[test]
fn shapiro_matches_scipy_from_n3_to_n5000() {
    let cases = reference().shapiro;
    let sizes: Vec<usize> = cases.iter().map(|c| c.x.len()).collect();
    for n in [3, 50, 5000] {
        assert!(sizes.contains(&n), "the reference covers n = {n}");
    }
    for c in cases {
        let s = shapiro(&c.x).unwrap();
        close(&format!("{} W", c.name), s.w, c.w);
        close(&format!("{} p", c.name), s.p, c.p);
    }
}

#[test]
fn wilcoxon_matches_scipy_with_ties_zeros_and_every_method() {
    let cases = reference().wilcoxon;
    for method in ["exact", "permutation", "asymptotic"] {
        assert!(
            cases.iter().any(|c| c.method == method),
            "a case uses {method}"
        );
    }
    for c in cases {
        let w = match c.method_arg.as_str() {
            "auto" => wilcoxon(&c.x, &c.y),
            "exact" => wilcoxon_with(&c.x, &c.y, WilcoxonMethod::Exact),
            "asymptotic" => wilcoxon_with(&c.x, &c.y, WilcoxonMethod::Asymptotic),
            other => panic!("no such scipy method {other}"),
        }
        .unwrap();
        let method = match w.method {
            WilcoxonMethod::Exact => "exact",
            WilcoxonMethod::Permutation => "permutation",
            WilcoxonMethod::Asymptotic => "asymptotic",
            WilcoxonMethod::Auto => "auto",
        };
        assert_eq!(
            method, c.method,
            "{}: the method scipy's auto picks",
            c.name
        );
        close(&format!("{} statistic", c.name), w.statistic, c.statistic);
        close(&format!("{} p", c.name), w.p, c.p);
    }
}

#[test]
fn wilcoxon_reference_includes_zero_differences() {
    let cases = reference().wilcoxon;
    let zeros = cases
        .iter()
        .filter(|c| wilcoxon(&c.x, &c.y).unwrap().n_zero > 0)
        .count();
    assert!(zeros >= 2, "{zeros} cases with zero differences");
}

#[test]
fn kruskal_matches_scipy() {
    for c in reference().groups {
        let groups: Vec<&[f64]> = c.groups.iter().map(Vec::as_slice).collect();
        let k = kruskal(&groups).unwrap();
        assert_eq!(k.df, groups.len() - 1);
        close(&format!("{} H", c.name), k.h, c.h);
        close(&format!("{} p", c.name), k.p, c.p);
    }
}

#[test]
fn dunn_matches_scikit_posthocs_for_every_adjustment() {
    for c in reference().groups {
        let groups: Vec<&[f64]> = c.groups.iter().map(Vec::as_slice).collect();
        let d = dunn(&groups).unwrap();
        let k = groups.len();
        assert_eq!(d.pairs.len(), k * (k - 1) / 2);
        for (method, want) in [
            (PAdjust::None, &c.dunn.none),
            (PAdjust::Bonferroni, &c.dunn.bonferroni),
            (PAdjust::Holm, &c.dunn.holm),
        ] {
            let got = d.adjusted(method);
            assert_eq!(got.len(), want.len());
            for (pair, (g, w)) in d.pairs.iter().zip(got.iter().zip(want)) {
                close(
                    &format!("{} {} ({},{})", c.name, method.name(), pair.i, pair.j),
                    *g,
                    *w,
                );
            }
        }
    }
}
