"""Reference values for common/lab/tests/stats_reference.rs, computed by scipy and scikit-posthocs.

Run:  pip install scipy==1.17.1 scikit-posthocs==0.19.0  (statsmodels comes with it)
      python3 make_reference.py     (writes reference.json and study_example.csv beside it)

Every case records its data (so the Rust tests need no Python), the exact Python call that made
the expected values ("call"), and those values. The data are drawn from numpy's default_rng with
fixed seeds; rounding makes ties where a case needs them.
"""

import json
import pathlib

import numpy as np
import pandas as pd
import scikit_posthocs as sp
import scipy
from scipy import stats

HERE = pathlib.Path(__file__).parent


def rng(seed):
    return np.random.default_rng(seed)


def floats(a):
    return [float(v) for v in a]


# ---------------------------------------------------------------- describe
def describe_case(name, x):
    x = np.asarray(x, dtype=float)
    n = len(x)
    lo, hi = stats.t.interval(0.95, n - 1, loc=np.mean(x), scale=stats.sem(x))
    return {
        "name": name,
        "x": floats(x),
        "call": "np.mean(x), np.median(x), np.std(x, ddof=1), np.min(x), np.max(x), "
        "stats.t.interval(0.95, len(x) - 1, loc=np.mean(x), scale=stats.sem(x))",
        "n": n,
        "mean": float(np.mean(x)),
        "median": float(np.median(x)),
        "std": float(np.std(x, ddof=1)),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
        "ci95": [float(lo), float(hi)],
    }


# ---------------------------------------------------------------- shapiro
def shapiro_case(name, x):
    x = np.asarray(x, dtype=float)
    r = stats.shapiro(x)
    return {"name": name, "x": floats(x), "call": "stats.shapiro(x)", "W": float(r.statistic), "p": float(r.pvalue)}


# ---------------------------------------------------------------- wilcoxon
def wilcoxon_case(name, x, y, expect_method, method="auto"):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    r = stats.wilcoxon(x, y, method=method)
    return {
        "name": name,
        "x": floats(x),
        "y": floats(y),
        "call": "stats.wilcoxon(x, y)" if method == "auto" else f"stats.wilcoxon(x, y, method={method!r})",
        "method_arg": method,
        # With method="auto": what scipy chooses here (read from its source, _wilcoxon.py).
        "method": expect_method,
        "statistic": float(r.statistic),
        "p": float(r.pvalue),
    }


# ---------------------------------------------------------------- kruskal + dunn
def groups_case(name, groups):
    groups = [np.asarray(g, dtype=float) for g in groups]
    k = stats.kruskal(*groups)
    labels = [f"g{i}" for i in range(len(groups))]  # sort=True keeps this order for < 10 groups
    df = pd.DataFrame({"v": np.concatenate(groups), "g": np.repeat(labels, [len(g) for g in groups])})
    dunn = {}
    for adjust in [None, "bonferroni", "holm"]:
        m = sp.posthoc_dunn(df, val_col="v", group_col="g", p_adjust=adjust)
        dunn["none" if adjust is None else adjust] = [
            float(m.loc[labels[i], labels[j]]) for i in range(len(groups)) for j in range(i + 1, len(groups))
        ]
    return {
        "name": name,
        "groups": [floats(g) for g in groups],
        "call_kruskal": "stats.kruskal(*groups)",
        "call_dunn": "sp.posthoc_dunn(df, val_col='v', group_col='g', p_adjust=P) with df the melted "
        "groups labelled g0, g1, ...; P in None, 'bonferroni', 'holm'; pairs (i < j) row-major",
        "H": float(k.statistic),
        "p": float(k.pvalue),
        "dunn": dunn,
    }


def main():
    describe = [
        describe_case("n2", [1.5, 2.25]),
        describe_case("n3", rng(1).normal(10, 2, 3)),
        describe_case("n20_study", rng(2).normal(0.1485, 0.004, 20)),
        describe_case("n21_ties", np.round(rng(3).normal(5, 1, 21), 0)),
        describe_case("n50", rng(4).exponential(1, 50)),
    ]
    shapiro = [
        shapiro_case("n3", rng(10).normal(0, 1, 3)),
        shapiro_case("n3_lopsided", [0.0, 0.001, 1.0]),
        shapiro_case("n4", rng(11).normal(0, 1, 4)),
        shapiro_case("n5", rng(12).uniform(0, 1, 5)),
        shapiro_case("n6", rng(13).normal(0, 1, 6)),
        shapiro_case("n8_outlier", [0.0, 0.01, 0.02, 0.015, 0.005, 0.012, 0.007, 10.0]),
        shapiro_case("n11", rng(14).exponential(1, 11)),
        shapiro_case("n12", rng(15).normal(0, 1, 12)),
        shapiro_case("n20_study", rng(2).normal(0.1485, 0.004, 20)),
        shapiro_case("n20_ties", np.round(rng(16).normal(5, 1, 20), 0)),
        shapiro_case("n50_normal", rng(17).normal(3, 2, 50)),
        shapiro_case("n50_exponential", rng(18).exponential(1, 50)),
        shapiro_case("n200_uniform", rng(19).uniform(-1, 1, 200)),
        shapiro_case("n5000_normal", rng(20).normal(0, 1, 5000)),
        shapiro_case("n5000_lognormal", rng(21).lognormal(0, 0.25, 5000)),
        shapiro_case("n5000_ties", np.round(rng(22).normal(0, 1, 5000), 1)),
    ]

    def pair(seed, n, shift=0.3, scale=1.0):
        r = rng(seed)
        x = r.normal(0, 1, n)
        return x, x - shift + scale * r.normal(0, 1, n)

    x10, y10 = pair(30, 10)
    x20, y20 = pair(31, 20, shift=0.004, scale=0.005)
    x50, y50 = pair(32, 50)
    x51, y51 = pair(33, 51)
    z12x = np.round(rng(34).normal(0, 2, 12), 1)
    z12y = z12x.copy()
    z12y[[1, 4, 7, 8, 10]] -= np.array([0.5, -1.2, 0.9, 2.0, 0.4])
    z12y[[2, 5]] += np.array([0.3, 0.6])
    t13x = np.round(rng(35).normal(0, 3, 13), 0)
    t13y = np.round(rng(36).normal(1, 3, 13), 0)
    t13y[t13y == t13x] += 1  # ties but no zeros
    t14x = np.round(rng(37).normal(0, 3, 14), 0)
    t14y = np.round(rng(38).normal(1, 3, 14), 0)
    t14y[t14y == t14x] += 1
    zt30x = np.round(rng(39).normal(0, 2, 30), 0)
    zt30y = np.round(rng(40).normal(0.5, 2, 30), 0)
    r200x = np.round(rng(41).normal(0, 1, 200), 1)
    r200y = np.round(rng(42).normal(0.1, 1, 200), 1)
    wilcoxon = [
        wilcoxon_case("n3_exact", [1.0, 2.0, 3.5], [0.5, 2.2, 1.0], "exact"),
        wilcoxon_case("n5_all_positive", [5.0, 6.0, 7.0, 8.0, 9.0], [1.0, 1.5, 2.1, 2.7, 3.6], "exact"),
        wilcoxon_case("n10_exact", x10, y10, "exact"),
        wilcoxon_case("n20_study_exact", x20, y20, "exact"),
        wilcoxon_case("n50_exact", x50, y50, "exact"),
        wilcoxon_case("n51_asymptotic", x51, y51, "asymptotic"),
        wilcoxon_case("n12_zeros_permutation", z12x, z12y, "permutation"),
        wilcoxon_case("n13_ties_permutation", t13x, t13y, "permutation"),
        wilcoxon_case("n14_ties_asymptotic", t14x, t14y, "asymptotic"),
        wilcoxon_case("n30_zeros_ties_asymptotic", zt30x, zt30y, "asymptotic"),
        wilcoxon_case("n200_ties_asymptotic", r200x, r200y, "asymptotic"),
        wilcoxon_case("n50_ties_asymptotic", np.round(x50, 0), np.round(y50, 0), "asymptotic"),
        wilcoxon_case("n13_zeros_ties_permutation", zt30x[:13], zt30y[:13], "permutation"),
        wilcoxon_case("n10_explicit_asymptotic", x10, y10, "asymptotic", method="asymptotic"),
        wilcoxon_case("n13_ties_explicit_exact", t13x, t13y, "exact", method="exact"),
        wilcoxon_case("n30_zeros_ties_explicit_exact", zt30x, zt30y, "exact", method="exact"),
    ]

    groups = [
        groups_case("three_of_20", [rng(50).normal(m, 0.01, 20) for m in (0.1485, 0.1480, 0.1188)]),
        groups_case("ties", [np.round(rng(51 + i).normal(m, 2, 15), 0) for i, m in enumerate((0, 1, 2))]),
        groups_case("unequal_sizes", [rng(55).normal(0, 1, 5), rng(56).normal(0.8, 1, 8), rng(57).normal(1.5, 1, 12)]),
        groups_case("two_groups", [rng(58).exponential(1, 10), rng(59).exponential(2, 11)]),
        groups_case("five_groups", [rng(60 + i).normal(0.2 * i, 1, 9) for i in range(5)]),
        groups_case("singletons", [[1.0], [2.0, 3.0], [4.0, 4.0, 5.0]]),
    ]

    # The README's example: study-shaped data, three algorithms × 20 paired trials.
    r = rng(2026)
    study = {
        "NEAT": np.round(r.normal(0.1485, 0.0040, 20), 5),
        "HyperNEAT": np.round(r.normal(0.1480, 0.0045, 20), 5),
        "SGA": np.round(r.normal(0.1188, 0.0060, 20), 5),
    }
    names = list(study)
    with open(HERE / "study_example.csv", "w") as f:
        f.write(",".join(names) + "\n")
        for k in range(20):
            f.write(",".join(repr(float(study[a][k])) for a in names) + "\n")
    g = groups_case("study_example", [study[a] for a in names])
    study_ref = {
        "names": names,
        "describe": [describe_case(a, study[a]) for a in names],
        "shapiro": [shapiro_case(a, study[a]) for a in names],
        "wilcoxon": [
            wilcoxon_case(f"{names[i]}-{names[j]}", study[names[i]], study[names[j]], "exact")
            for i in range(3)
            for j in range(i + 1, 3)
        ],
        "kruskal_dunn": g,
    }

    out = {
        "generated_by": "make_reference.py",
        "versions": {"scipy": scipy.__version__, "scikit-posthocs": sp.__version__, "numpy": np.__version__},
        "describe": describe,
        "shapiro": shapiro,
        "wilcoxon": wilcoxon,
        "groups": groups,
        "study_example": study_ref,
    }
    with open(HERE / "reference.json", "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
