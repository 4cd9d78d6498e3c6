#!/usr/bin/env python3
"""Writes docs/results/sga-authors/README.md, the report of issue 39, from published files only:
the two authors'-GA studies (sga-authors: 200 generations, sga-authors-15: the 16 populations
the authors' Main.py evaluates) and the paper study's standard GA and NEAT (paper/).

    python3 docs/results/write_sga_report.py > docs/results/sga-authors/README.md

The paired comparison uses the trials' shared seeds (the trial seed derives from the base seed,
the algorithm `ga`, the scenario and the trial, so trial k of every GA study starts from the same
population): a Wilcoxon signed-rank test, two-sided, normal approximation with the tie
correction (n = 20 pairs, no zero differences), written here rather than taken from a library.
"""
from study_data import commit as study_commit
from study_data import table2, trials, wall_seconds, wilcoxon

SCEN = {"bha1": "BHA 1", "bha2": "BHA 2", "bha3": "BHA 3"}
PAPER_NEAT = {"bha1": 0.0999, "bha2": 0.1485, "bha3": 0.1485}


def main():
    paper = table2("paper")
    a200 = table2("sga-authors")
    a16 = table2("sga-authors-15")
    tp, t200, t16 = trials("paper"), trials("sga-authors"), trials("sga-authors-15")
    commit = study_commit("sga-authors")
    walls = {s: wall_seconds(s) for s in ("sga-authors", "sga-authors-15")}
    w = print
    w("# The paper's SGA as its authors ran it (issue 39)")
    w()
    w("Three cells of Table 2 were not reproduced: our standard GA was 3–6 % stronger than the")
    w("paper's SGA on BHA 1–3. The authors' script (`client/ga` of their repository) differs from")
    w("our standard GA in its crossover pairs (`(perm[k], perm[k+1])`, k = 0..24: overlapping, so")
    w("only 26 of 50 genomes become parents), in drawing a new pair of crossover points per child,")
    w("in its elite (kept only above a fitness of 0.0), and its `Main.py` runs 15 generations, not")
    w("the 200 the paper states. bha now has that GA as a named variant (`ga_variant = \"authors\"`")
    w("in a spec, `--ga-variant authors` on `evolve`; `common/evo/src/ga/authors.rs`), and this")
    w("report runs it at both generation counts with the paper's protocol (BHA 1–3, 20 trials,")
    w("50 genomes, paper profile), the same trial seeds as the published standard GA.")
    w()
    w(f"Made at commit `{commit}` by `bha-server experiment experiments/sga-authors.toml` and")
    w("`experiments/sga-authors-15.toml` (16 evaluated populations: the initial one and the 15")
    w(f"bred ones of `Main.py`); wall times {walls['sga-authors']:.0f} s and "
          f"{walls['sga-authors-15']:.0f} s on a shared 2-core machine (`how.md`).")
    w("Files: [`sga-authors/`](sga-authors/) and [`sga-authors-15/`](sga-authors-15/) (Table 2,")
    w("curves, robustness, statistics, per-trial seeds and genomes, ledger, resolved spec).")
    w()
    w("## Which setting reproduces the paper's SGA?")
    w()
    w("Mean best displacement (voxel lengths) over 20 trials, 95 % CI; ✓ where the paper's value")
    w("lies inside our CI.")
    w()
    w("| scenario | paper SGA | standard GA, 200 gen. | authors' GA, 200 gen. | authors' GA, 15 gen. |")
    w("|---|---|---|---|---|")
    for s in SCEN:
        p = float(paper[(s, "ga")]["paper"])
        cells = []
        for t in (paper, a200, a16):
            r = t[(s, "ga")]
            lo, hi, m = float(r["ci_low"]), float(r["ci_high"]), float(r["mean"])
            ok = "✓" if lo <= p <= hi else "✗"
            cells.append(f"{m:.4f} [{lo:.4f}, {hi:.4f}] {ok}")
        w(f"| {SCEN[s]} | {p:.4f} | " + " | ".join(cells) + " |")
    w()
    w("## Paired: the authors' GA against the standard GA (same seeds)")
    w()
    w("| scenario | comparison | mean difference | W+ | z | p (two-sided) |")
    w("|---|---|---|---|---|---|")
    for s in SCEN:
        std = [tp[("ga", s, k)]["best_fitness_voxels"] for k in range(20)]
        for name, t in (("authors 200 − standard", t200), ("authors 15 − standard", t16)):
            a = [t[("ga", s, k)]["best_fitness_voxels"] for k in range(20)]
            wp, z, pv = wilcoxon(a, std)
            diff = sum(a) / 20 - sum(std) / 20
            w(f"| {SCEN[s]} | {name} | {diff:+.4f} | {wp:.0f} | {z:+.2f} | {pv:.2g} |")
    w()
    w("## NEAT's advantage over the SGA, recomputed")
    w()
    w("The paper: \"NEAT … up to 25 % higher displacement … than SGA\". NEAT is our published")
    w("NEAT (`paper/`, 20 trials; the paper's NEAT values are inside its CIs).")
    w()
    w("| scenario | paper (its NEAT / its SGA) | our NEAT / standard GA | our NEAT / authors' 200 | our NEAT / authors' 15 |")
    w("|---|---|---|---|---|")
    for s in SCEN:
        neat = float(paper[(s, "neat")]["mean"])
        p_sga = float(paper[(s, "ga")]["paper"])
        row = [f"{100 * (PAPER_NEAT[s] / p_sga - 1):+.1f} %"]
        for t in (paper, a200, a16):
            row.append(f"{100 * (neat / float(t[(s, 'ga')]['mean']) - 1):+.1f} %")
        w(f"| {SCEN[s]} | " + " | ".join(row) + " |")
    w()
    w("## What it means")
    w()
    lines = []
    for s in SCEN:
        p = float(paper[(s, "ga")]["paper"])
        r = a200[(s, "ga")]
        lines.append((SCEN[s], float(r["ci_low"]) <= p <= float(r["ci_high"])))
    inside = [n for n, ok in lines if ok]
    outside = [n for n, ok in lines if not ok]
    w(f"* The authors' GA at 200 generations puts the paper's SGA value inside our 95 % CI on "
      f"{', '.join(inside) if inside else 'no scenario'}"
      + (f" (not on {', '.join(outside)})" if outside else "") + ": the breeding rules of their")
    w("  script, not the generation count, explain most of the gap between our standard GA and")
    w("  Table 2's SGA. At 15 generations the authors' GA falls below the paper's values, so the")
    w("  paper's SGA numbers are not those of `Main.py` as published (15 generations); they fit a")
    w("  200-generation run of the authors' breeding rules.")
    w("* NEAT's advantage over the SGA depends on which SGA: against the authors' GA it is close")
    w("  to the paper's \"up to 25 %\"; against our standard GA it is smaller. A BHA designer")
    w("  comparing against the paper's baseline should use `ga_variant = \"authors\"`; the standard")
    w("  GA stays the default because it is the stronger and cleaner baseline.")


if __name__ == "__main__":
    main()
