#!/usr/bin/env python3
"""Writes docs/results/STUDY/README.md, the report of one of issue 38's studies (the paper's
protocol in another model: `physical` in vacuum, `physical-blood` in the blood-vessel
environment), side by side with the paper's model (docs/results/paper/), from published files
only.

    python3 docs/results/write_model_report.py physical > docs/results/physical/README.md

Both studies use the paper study's algorithm and scenario names and base seed, so trial k of a
cell starts from the same seed in both models; the models differ, so the comparison is of the
cells' distributions (means with their 95 % CIs, the ratio of the means), not of paired trials.
The generations each trial ran are in the study's trial_generations.csv (publish.sh writes it
from the trials' checkpoints): the paper's NEAT configuration stops a run at a best fitness of
0.5 voxel lengths, which no trial of the paper's model reaches.
"""
import csv
import json
import statistics
import sys
import tomllib

from study_data import HERE, commit, ledger, table2, trials, wall_seconds

SCEN = {"bha1": "BHA 1", "bha2": "BHA 2", "bha3": "BHA 3"}
ALGS = {"ga": "SGA", "neat": "NEAT", "hyperneat": "HyperNEAT"}
PAIRS = ("SGA-NEAT", "SGA-HyperNEAT", "NEAT-HyperNEAT")
MODEL = {
    "physical": ("the `physical` profile in vacuum", "in vacuum"),
    "physical-blood": ("the `physical` profile in blood against a vessel wall", "in blood"),
}


def rows(study, name):
    with open(f"{HERE}/{study}/{name}") as f:
        return list(csv.DictReader(f))


def stats(study):
    with open(f"{HERE}/{study}/stats.json") as f:
        return json.load(f)


def spec(study):
    with open(f"{HERE}/{study}/experiment.toml", "rb") as f:
        return tomllib.load(f)


def ci(r):
    return f"{float(r['mean']):.4f} [{float(r['ci_low']):.4f}, {float(r['ci_high']):.4f}]"


def aptitudes(study):
    """Mean aptitude over the set of nine per (algorithm, scenario), one value per trial."""
    per = {}
    for r in rows(study, "robustness.csv"):
        per.setdefault((r["algorithm"], r["scenario"]), {})[int(r["trial"])] = float(r["aptitude"])
    return {k: list(v.values()) for k, v in per.items()}


def p_text(p):
    return f"{p:.2g}"


def ranking_cells(s, scenario):
    st = s[scenario]
    holm = st["dunn"]["holm"]
    return (f"{st['ranking']} | H = {st['kruskal']['H']:.1f}, p = {p_text(st['kruskal']['p'])} | "
            + " | ".join(p_text(holm[pair]) for pair in PAIRS))


def order(s, scenario):
    groups = s[scenario]["groups"]
    return " > ".join(sorted(groups, key=lambda g: -groups[g]["mean"]))


def main():
    study = sys.argv[1] if len(sys.argv) > 1 else "physical"
    title, where = MODEL.get(study, (f"the `{study}` study", "in this model"))
    sp = spec(study)
    threshold_runs = {(r["algorithm"], r["scenario"], int(r["trial"])): r
                      for r in rows(study, "trial_generations.csv")}
    paper_t2, t2 = table2("paper"), table2(study)
    paper_t3 = {(r["algorithm"], r["scenario"]): r for r in rows("paper", "table3.csv")}
    t3 = {(r["algorithm"], r["scenario"]): r for r in rows(study, "table3.csv")}
    paper_s, s = stats("paper"), stats(study)
    paper_apt, apt = aptitudes("paper"), aptitudes(study)
    tr = trials(study)
    inv = ledger(study)
    n = sp["trials"]
    w = print
    w(f"# The paper's question in {title} (issue 38)")
    w()
    w("The paper drew its conclusions (NEAT > HyperNEAT > SGA; NEAT's controllers are the")
    w("smaller) in its own model, whose artefacts the `physical` profile removes (phase offsets in")
    w("radians, the full actuation amplitude, a horizon of two whole actuation periods instead of")
    w("0.07 s, the tip as the mean of the free end face: `docs/design/physics.md` §11). This study")
    w(f"runs the paper's protocol {where}: SGA, NEAT and HyperNEAT on BHA 1–3, {n} trials per cell,")
    w(f"{sp['generations']} generations × {sp['population']} genomes, the paper's configurations, "
      "robustness over the set of nine,")
    w("the paper's statistics; the algorithm and scenario names and the base seed are the paper")
    w("study's, so trial k of a cell starts from the seed of trial k in [`paper/`](../paper/).")
    w()
    # Every invocation but the publishing one (publish.sh's `--resume --format json`) ran trials.
    parts = [l for l in inv if "--format json" not in l["command"]]
    commits = sorted({l.get("provenance", {}).get("commit", "?") for l in inv})
    w(f"Made at commit `{commit(study)}` (every invocation's provenance: {', '.join(commits)}) by")
    w(f"`bha-server experiment experiments/{study}.toml`, run in {len(parts)} part(s) across sessions")
    w("(stopped with SIGINT at a session's end, continued on the next machine from the saved")
    w(f"parts; [`how.md`](how.md)); wall time {wall_seconds(study) / 3600:.1f} h summed over the")
    w(f"{len(inv)} invocations of the ledger ([`invocations.jsonl`](invocations.jsonl)), on 2")
    w("cores at `nice 10`, builds and tests beside it. Files: Tables 2–3, Figures 3–4, curves,")
    w("robustness, statistics, per-trial seeds and genomes, the resolved spec.")
    w()
    w("## Displacement: both models side by side")
    w()
    w("Best tip displacement (voxel lengths), mean over the trials [95 % CI]; the paper's model is")
    w("bha's reproduction (`paper/`, 20 trials, equal to the paper's Table 2 within 0.0001 for")
    w("NEAT and HyperNEAT).")
    w()
    w(f"| scenario | algorithm | paper's model | {where} | ratio |")
    w("|---|---|---|---|---:|")
    ratios = {}
    for sc in SCEN:
        for a in ALGS:
            p, q = paper_t2[(sc, a)], t2[(sc, a)]
            ratios[(a, sc)] = float(q["mean"]) / float(p["mean"])
            w(f"| {SCEN[sc]} | {ALGS[a]} | {ci(p)} | {ci(q)} | {ratios[(a, sc)]:.2f}× |")
    w()
    w("## Does the ranking hold?")
    w()
    w("Per scenario, Kruskal–Wallis over the three algorithms and Dunn's test with Holm's")
    w("correction (`stats.json`; the ranking as the tool states it).")
    w()
    w("| scenario | model | ranking | Kruskal–Wallis | Dunn–Holm SGA–NEAT | SGA–HyperNEAT | NEAT–HyperNEAT |")
    w("|---|---|---|---|---|---|---|")
    for sc in SCEN:
        w(f"| {SCEN[sc]} | paper's | {ranking_cells(paper_s, sc)} |")
        w(f"| {SCEN[sc]} | {where} | {ranking_cells(s, sc)} |")
    w()
    w("## Generations to the paper's fitness threshold")
    w()
    w("The paper's NEAT and HyperNEAT configurations end a run when its best fitness reaches")
    w("`fitness_threshold = 0.5` voxel lengths; in the paper's model no trial comes near (all ran")
    w("200 generations). A trial that stops holds its best to the last generation in Figure 3.")
    w()
    w("| scenario | algorithm | trials that reached 0.5 | generations run: min, median, max |")
    w("|---|---|---:|---|")
    for sc in SCEN:
        for a in ALGS:
            runs = [threshold_runs[(a, sc, k)] for k in range(n)]
            gens = [int(r["generations"]) for r in runs]
            reached = sum(1 for r in runs if r["reached_threshold"] == "true")
            w(f"| {SCEN[sc]} | {ALGS[a]} | {reached} of {n} | {min(gens)}, "
              f"{statistics.median(gens):g}, {max(gens)} |")
    w()
    w("## Robustness over the set of nine")
    w()
    w("The aptitude of every fittest controller (its mean displacement over the nine")
    w("morphologies, `robustness.csv`), mean over the trials.")
    w()
    w(f"| scenario | algorithm | paper's model | {where} | ratio |")
    w("|---|---|---:|---:|---:|")
    for sc in SCEN:
        for a in ALGS:
            p, q = statistics.mean(paper_apt[(a, sc)]), statistics.mean(apt[(a, sc)])
            w(f"| {SCEN[sc]} | {ALGS[a]} | {p:.4f} | {q:.4f} | {q / p:.2f}× |")
    w()
    w("## Are NEAT's controllers still smaller? (Table 3)")
    w()
    w("NEAT counts its CPPN (hidden nodes, enabled connections), HyperNEAT the substrate network")
    w("its CPPN expresses (hidden neurons on a path to the output, expressed links); mean [95 % CI].")
    w()
    w("| scenario | algorithm | model | hidden nodes | connections | uniform phase fields |")
    w("|---|---|---|---|---|---:|")
    smaller = {}
    for sc in SCEN:
        for a in ("neat", "hyperneat"):
            for model, t in (("paper's", paper_t3), (where, t3)):
                r = t[(a, sc)]
                w(f"| {SCEN[sc]} | {ALGS[a]} | {model} | {float(r['hidden_mean']):.2f} "
                  f"[{float(r['hidden_ci_low']):.2f}, {float(r['hidden_ci_high']):.2f}] | "
                  f"{float(r['connections_mean']):.2f} [{float(r['connections_ci_low']):.2f}, "
                  f"{float(r['connections_ci_high']):.2f}] | {r['uniform_fields']} of {r['n']} |")
        smaller[sc] = (float(t3[("neat", sc)]["connections_mean"]),
                       float(t3[("hyperneat", sc)]["connections_mean"]))
    w()
    best = max(tr.values(), key=lambda t: t["best_fitness_voxels"])
    run = f"trials/{best['algorithm']}/{best['scenario']}/trial-{best['trial']:02d}"
    w("## The fittest controller")
    w()
    w(f"The study's fittest controller is {ALGS[best['algorithm']]}'s on {SCEN[best['scenario']]}, "
      f"trial {best['trial']} (seed {best['seed']}):")
    w(f"{best['best_fitness_voxels']:.4f} voxel lengths. Drawn from its run directory with the")
    w("study's binary:")
    w()
    w("```sh")
    w(f"bha-server render --run STUDY_DIR/{run} --view side --cut 4 --step final --out docs/results/{study}/fittest.png")
    w(f"bha-server render --run STUDY_DIR/{run} --view side --cut 4 --animate docs/results/{study}/fittest.gif --every 4")
    w("```")
    w()
    w("![The fittest controller after the last step](fittest.png)")
    w()
    w("![The fittest controller's bending, every fourth step](fittest.gif)")
    w()
    w("## What it means")
    w()
    held = [sc for sc in SCEN if order(s, sc) == order(paper_s, sc)]
    changed = [sc for sc in SCEN if sc not in held]
    w(f"* **The ranking.** The order of the means is the paper's model's on "
      f"{', '.join(SCEN[x] for x in held) or 'no scenario'}"
      + (f"; it differs on {', '.join(f'{SCEN[x]} ({order(s, x)})' for x in changed)}" if changed else "")
      + ". Where a Dunn–Holm p above 0.05 stands in the table, that pair is not separated.")
    for a in ALGS:
        rs = [ratios[(a, sc)] for sc in SCEN]
        w(f"* **{ALGS[a]}** reaches {min(rs):.2f}–{max(rs):.2f}× its displacement in the paper's model.")
    small = [sc for sc in SCEN if smaller[sc][0] < smaller[sc][1]]
    w(f"* **Size.** NEAT's fittest CPPNs have fewer connections than HyperNEAT's expressed substrate"
      f" on {', '.join(SCEN[x] for x in small) or 'no scenario'} of the three.")
    def gaps(t):
        return [max(float(t[(sc, a)]["mean"]) for a in ALGS) - min(float(t[(sc, a)]["mean"]) for a in ALGS)
                for sc in SCEN]
    g_paper, g_model = gaps(paper_t2), gaps(t2)
    w(f"* **The designer's weight.** Between the best and the worst designer per scenario the mean")
    w(f"  displacement differs by {min(g_model):.3f}–{max(g_model):.3f} voxel lengths {where}, against")
    w(f"  {min(g_paper):.3f}–{max(g_paper):.3f} in the paper's model.")
    w("* **For a BHA designer.** " + (
        f"The paper's choice of designer carries over to {where.removeprefix('in ')} on "
        f"{', '.join(SCEN[x] for x in held)}" if held else
        "The paper's choice of designer does not carry over to this model on any scenario")
      + "; the displacements, and the controllers' sizes, are those of this model, not the")
    w("  paper's, and are what a design decision for a real actuator should start from.")

if __name__ == "__main__":
    main()
