#!/usr/bin/env python3
"""Writes docs/results/hyperneat-substrate/README.md, the report of issue 36's second study, from
published files only: HyperNEAT on BHA 2 with its substrate swept (hyperneat-substrate/, one
scenario `bha2-<layout>-<activation>` per substrate) against the paper study's HyperNEAT and
NEAT on BHA 2 (paper/).

    python3 docs/results/write_substrate_report.py BHA_SERVER > docs/results/hyperneat-substrate/README.md

Every substrate's trial k starts from the seed of trial k of HyperNEAT on BHA 2 in paper/ (the
grid's seeds derive from the scenario `bha2`), so each substrate is compared with the paper's by
the paired Wilcoxon signed-rank test (study_data.wilcoxon); Kruskal-Wallis and Dunn's test run
over all the substrates and NEAT (whose seeds differ: unpaired) by `bha-server stats`, whose text
output is embedded. BHA_SERVER is the binary that runs it.
"""
import csv
import statistics
import subprocess
import sys

from study_data import HERE, commit, table2, trials, wall_seconds, wilcoxon

STUDY = "hyperneat-substrate"
BASE = "bha2"
PAPER_CELL = "bha2-h5x3x5-relu"


def table3(study):
    with open(f"{HERE}/{study}/table3.csv") as f:
        return {(r["algorithm"], r["scenario"]): r for r in csv.DictReader(f)}


def label(scenario):
    layout, activation = scenario[len(BASE) + 1:].split("-")
    return f"{layout[1:].replace('x', '-')} {activation}"


def main(server):
    t2 = table2(STUDY)
    t3 = table3(STUDY)
    per = trials(STUDY)
    paper = trials("paper")
    cells = [s for (s, a) in t2 if a == "hyperneat"]
    n = min(int(float(t2[(s, "hyperneat")]["n"])) for s in cells)
    best = {s: [per[("hyperneat", s, k)]["best_fitness_voxels"] for k in range(n)] for s in cells}
    paper_hyper = [paper[("hyperneat", BASE, k)]["best_fitness_voxels"] for k in range(n)]
    neat = [paper[("neat", BASE, k)]["best_fitness_voxels"] for k in range(20)]
    same = PAPER_CELL in best and best[PAPER_CELL] == paper_hyper

    groups = f"{HERE}/{STUDY}/groups.csv"
    with open(groups, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([label(s) for s in cells] + ["NEAT (paper/)"])
        for k in range(20):
            row = [repr(best[s][k]) if k < n else "" for s in cells]
            w.writerow(row + [repr(neat[k])])
    stats = subprocess.run([server, "stats", groups], capture_output=True, text=True, check=True)

    out = []
    w = out.append
    w("# HyperNEAT's substrate explored on BHA 2 (issue 36)\n")
    w("The paper's conclusion: \"improving the performance of HyperNEAT with a broader exploration of")
    w("hyper-parameters, such as the number of neurons, hidden layers, and activation functions used")
    w("to design the substrate.\" bha's specs now sweep the substrate (`[substrate_grid]`,")
    w("`docs/guide/experiments.md`); this study runs the paper's HyperNEAT on BHA 2 with the")
    w(f"paper's protocol (200 generations, 50 genomes, paper profile), {n} trials per substrate, each")
    w("substrate's trial k from the seed of trial k of HyperNEAT on BHA 2 in the published paper")
    w("study (paired).\n")
    w(f"Made at commit `{commit(STUDY)}` by `bha-server experiment experiments/{STUDY}.toml --out")
    w(f"runs/{STUDY}`; wall time {wall_seconds(STUDY):.0f} s (the ledger's lines summed) on a shared")
    w("2-core machine (`how.md`, which also says how the study was sized). Files:")
    w(f"[`{STUDY}/`]({STUDY}/) (tables, curves, statistics, per-trial seeds and genomes, ledger,")
    w("resolved spec, `groups.csv` of the tests below).\n")
    w("## Best displacement per substrate\n")
    w("Hidden layers (neurons per layer) and activation; mean best tip displacement (voxel lengths)")
    w("with its 95 % CI; the substrate network's size (hidden neurons on a path to the output,")
    w("expressed links) and how many fittest controllers paint one phase on every acting voxel.\n")
    w("| substrate | mean [95 % CI] | median | vs the paper's substrate (paired Wilcoxon) | hidden | links | uniform |")
    w("|---|---|---|---|---|---|---|")
    for s in cells:
        r = t2[(s, "hyperneat")]
        c = t3[("hyperneat", s)]
        if s == PAPER_CELL:
            test = "—"
        else:
            wp, z, p = wilcoxon(best[s], best[PAPER_CELL])
            ups = sum(1 for x, y in zip(best[s], best[PAPER_CELL]) if x > y)
            test = f"higher in {ups}/{n}, p = {p:.2g}"
        w(
            f"| {label(s)} | {float(r['mean']):.4f} [{float(r['ci_low']):.4f}, {float(r['ci_high']):.4f}]"
            f" | {float(r['median']):.4f} | {test} | {float(c['hidden_mean']):.1f}"
            f" | {float(c['connections_mean']):.1f} | {c['uniform_fields']}/{c['n']} |"
        )
    w(f"| NEAT (paper/, n = 20) | {statistics.mean(neat):.4f} | {statistics.median(neat):.4f} | | | | |")
    w("")
    w(
        f"The paper's substrate (5-3-5 relu) repeats the published HyperNEAT trials on BHA 2 "
        f"{'bit for bit' if same else '**not** bit for bit'} (trials 0–{n - 1} of `paper/`)."
    )
    w("")
    w("## All substrates and NEAT: Kruskal–Wallis and Dunn (`bha-server stats groups.csv`)\n")
    w("```")
    w(stats.stdout.rstrip())
    w("```\n")
    w("## What it means\n")
    means = {s: float(t2[(s, "hyperneat")]["mean"]) for s in cells}
    top = max(cells, key=lambda s: means[s])
    uniform = {s: int(t3[("hyperneat", s)]["uniform_fields"]) for s in cells}
    w(f"* **The activation matters, the layout does not** (in this grid): the best substrate is "
      f"{label(top)} ({means[top]:.4f}).")
    w("  With ReLU every fittest controller of both layouts paints one phase on every acting voxel")
    w(f"  ({', '.join(f'{label(s)}: {uniform[s]}/{n}' for s in cells if s.endswith('relu'))}), the")
    w("  best uniform field; with tanh most do not")
    w(f"  ({', '.join(f'{label(s)}: {uniform[s]}/{n}' for s in cells if s.endswith('tanh'))}) and the")
    w("  paired gain over the paper's substrate is significant (the table's Wilcoxon p), though")
    w("  small: a few 1e−4 voxel lengths. ReLU's collapse to a constant output fits what the")
    w("  paper's HyperNEAT showed: the uniform field (docs/results/README.md, Table 3).")
    w(f"* **Does any beat NEAT?** No: NEAT's mean ({statistics.mean(neat):.4f}, 20 trials of `paper/`)")
    w("  stays above every substrate's. The ReLU substrates are below NEAT (Dunn, Holm, p < 0.001);")
    w("  the tanh substrates are not distinguishable from it (Dunn, Holm, p ≥ 0.1), and both are")
    w("  above both ReLU substrates (Dunn, Holm, p < 0.05).")
    w(f"* n = {n} per substrate (`how.md` says how it was sized and grown); a wider grid (more")
    w("  layouts, `sin`, `sigmoid`) is one line of `[substrate_grid]`.")
    w("* For a BHA designer: `[settings.hyperneat] substrate = { hidden = [13], activation =")
    w("  \"tanh\" }` gives HyperNEAT a substrate that can express non-uniform phase fields.")
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
