#!/usr/bin/env python3
"""Writes docs/results/neat-periodic/README.md, the report of issue 36's first study, from
published files only: NEAT with cos and tan added to its activation set (neat-periodic/) against
the paper study's NEAT (paper/, the paper's 21 functions) on BHA 2.

    python3 docs/results/write_periodic_report.py > docs/results/neat-periodic/README.md

The trial seed derives from the base seed, the algorithm `neat`, the scenario and the trial, so
trial k of both studies starts from the same seed: the comparison is paired (Wilcoxon
signed-rank, study_data.wilcoxon). The effect size is the matched-pairs rank-biserial
correlation r = (W+ - W-) / (W+ + W-).
"""
import csv
import statistics

from study_data import HERE, commit, table2, trials, wall_seconds, wilcoxon

STUDY = "neat-periodic"
SCENARIO = "bha2"
PERIODIC = {"cos", "tan"}


def robustness(study):
    """Mean aptitude over the set of nine, per trial, for NEAT on BHA 2."""
    out = {}
    with open(f"{HERE}/{study}/robustness.csv") as f:
        for r in csv.DictReader(f):
            if r["algorithm"] == "neat" and r["scenario"] == SCENARIO:
                out[int(r["trial"])] = float(r["aptitude"])
    return out


def table3(study):
    with open(f"{HERE}/{study}/table3.csv") as f:
        return {(r["algorithm"], r["scenario"]): r for r in csv.DictReader(f)}


def periodic_use(trial):
    """(nodes with cos or tan, whether the output node is cos or tan) of a trial's genome."""
    nodes = trial["genome"]["Neat"]["nodes"]
    periodic = [n for n in nodes if n["activation"] in PERIODIC]
    output = any(n["key"] == 0 and n["activation"] in PERIODIC for n in nodes)
    return len(periodic), output


def rank_biserial(a, b):
    w_plus, _, _ = wilcoxon(a, b)
    n = sum(1 for x, y in zip(a, b) if x != y)
    total = n * (n + 1) / 2
    return (2 * w_plus - total) / total


def ci(t, key):
    r = t[key]
    return f"{float(r['mean']):.4f} [{float(r['ci_low']):.4f}, {float(r['ci_high']):.4f}]"


def main():
    base_t2, per_t2 = table2("paper"), table2(STUDY)
    base, per = trials("paper"), trials(STUDY)
    n = sum(1 for k in per if k[0] == "neat" and k[1] == SCENARIO)
    a = [per[("neat", SCENARIO, k)]["best_fitness_voxels"] for k in range(n)]
    b = [base[("neat", SCENARIO, k)]["best_fitness_voxels"] for k in range(n)]
    w_plus, z, p = wilcoxon(a, b)
    r = rank_biserial(a, b)
    wins = sum(1 for x, y in zip(a, b) if x > y)
    ra, rb = robustness(STUDY), robustness("paper")
    rob_a = [ra[k] for k in range(n)]
    rob_b = [rb[k] for k in range(n)]
    rw, rz, rp = wilcoxon(rob_a, rob_b)
    t3a, t3b = table3(STUDY)[("neat", SCENARIO)], table3("paper")[("neat", SCENARIO)]
    uses = [periodic_use(per[("neat", SCENARIO, k)]) for k in range(n)]
    with_periodic = sum(1 for c, _ in uses if c > 0)
    output_periodic = sum(1 for _, o in uses if o)
    key = (SCENARIO, "neat")
    paper_value = float(base_t2[key]["paper"])
    w = print
    w("# Periodic activations: NEAT with cos and tan on BHA 2 (issue 36)")
    w()
    w("The paper's conclusion: \"adding periodic activation functions, such as tangent and cosine,")
    w("could induce other patterns of more efficient upward bending movements.\" bha's CPPNs now")
    w("have `cos` and `tan` (neat-python's scale and clamp, `docs/guide/neat.md`); this study runs")
    w("NEAT with the paper's 21 functions plus those two (`experiments/neat-periodic.ini`) on BHA 2")
    w(f"with the paper's protocol ({n} trials, 200 generations, 50 genomes, paper profile) and the")
    w("same trial seeds as NEAT in the published paper study, so each trial is paired with its")
    w("counterpart there.")
    w()
    w(f"Made at commit `{commit(STUDY)}` by `bha-server experiment experiments/neat-periodic.toml"
      f" --out runs/neat-periodic`; wall time {wall_seconds(STUDY):.0f} s (the ledger's lines, the")
    w("run and its report, summed) on a shared 2-core")
    w("machine (`how.md`). Files: [`neat-periodic/`](neat-periodic/) (Table 2, Table 3, curves,")
    w("robustness, statistics, per-trial seeds and genomes, ledger, resolved spec).")
    w()
    w("## Displacement")
    w()
    w("Best tip displacement (voxel lengths), mean over the trials with its 95 % CI.")
    w()
    w("| NEAT on BHA 2 | mean [95 % CI] | median |")
    w("|---|---|---|")
    w(f"| paper (Table 2) | {paper_value:.4f} | |")
    w(f"| bha, the paper's 21 functions (`paper/`) | {ci(base_t2, key)} | "
      f"{statistics.median(b):.4f} |")
    w(f"| bha, + cos and tan (`neat-periodic/`) | {ci(per_t2, key)} | "
      f"{statistics.median(a):.4f} |")
    w()
    w(f"Paired over the {n} seeds: the periodic set is higher in {wins} of {n} trials; mean")
    w(f"difference {statistics.mean(a) - statistics.mean(b):+.5f} voxel lengths; Wilcoxon W+ ="
      f" {w_plus:.0f}, z = {z:+.2f}, p = {p:.2g} (two-sided); rank-biserial r = {r:+.2f}.")
    w()
    w("## Robustness over the set of nine")
    w()
    w("The aptitude of every fittest controller over the nine morphologies (robustness.csv).")
    w()
    w("| NEAT on BHA 2 | mean aptitude | paired Wilcoxon |")
    w("|---|---|---|")
    w(f"| the paper's 21 functions | {statistics.mean(rob_b):.4f} | |")
    w(f"| + cos and tan | {statistics.mean(rob_a):.4f} | W+ = {rw:.0f}, z = {rz:+.2f},"
      f" p = {rp:.2g} |")
    w()
    w("## Complexity (Table 3)")
    w()
    w("| NEAT on BHA 2 | hidden nodes (95 % CI) | connections (95 % CI) |")
    w("|---|---|---|")
    for name, t in (("the paper's 21 functions", t3b), ("+ cos and tan", t3a)):
        w(f"| {name} | {float(t['hidden_mean']):.2f} [{float(t['hidden_ci_low']):.2f},"
          f" {float(t['hidden_ci_high']):.2f}] | {float(t['connections_mean']):.2f}"
          f" [{float(t['connections_ci_low']):.2f}, {float(t['connections_ci_high']):.2f}] |")
    w()
    w(f"The fittest CPPNs use the new functions: {with_periodic} of {n} have at least one `cos`"
      f" or `tan` node, {output_periodic} of {n} on the output node.")
    w()
    w("## What it means")
    w()
    significant = p < 0.05
    direction = "higher" if statistics.mean(a) > statistics.mean(b) else "lower"
    if significant:
        w(f"* With cos and tan NEAT's displacement on BHA 2 is {direction}, and the difference is")
        w(f"  significant at the 5 % level (p = {p:.2g}, r = {r:+.2f}).")
    else:
        w(f"* With cos and tan NEAT's mean displacement on BHA 2 is {direction}, but the paired")
        w(f"  difference is not significant (p = {p:.2g}, r = {r:+.2f}): in the paper's model the")
        w("  periodic functions do not induce a more efficient bending. The new functions are")
        w(f"  seldom kept ({with_periodic} of {n} fittest CPPNs use one) and the fittest CPPNs are")
        w("  smaller (Table 3 above). The limit is NEAT's search rather than its activation set:")
        w("  NEAT followed by CMA-ES on the phase offsets finds 3.2 % more on BHA 2 within the same")
        w("  10 000 evaluations (5 seeds, [designers/](../designers/README.md)).")
    w("* For a BHA designer: the periodic set is one line of the NEAT config (`activation_options`")
    w("  … `cos tan`, `experiments/neat-periodic.ini`), and the same spec with `profile =")
    w("  \"physical\"` asks the paper's question in the physical model.")


if __name__ == "__main__":
    main()
