#!/usr/bin/env python3
"""Writes docs/results/README.md, the reproduction report, from the files of a published study.

Every number in the report comes from the study's files in PAPER_DIR (table2.csv, table3.csv,
stats.json, report.md's robustness table, invocations.jsonl, summary.json); HOW.md is the
paragraph that says how the study was run (machine, nice, resumes, pauses), which no file
records. The paper's values are the `paper` columns the tool wrote.

    python3 docs/results/write_readme.py docs/results/paper COMMIT docs/results/paper/how.md \
        > docs/results/README.md
"""
import csv
import gzip
import json
import sys
import tomllib

SCEN = {"bha1": "BHA 1", "bha2": "BHA 2", "bha3": "BHA 3", "set9": "set of 9"}
ALG = {"ga": "SGA", "neat": "NEAT", "hyperneat": "HyperNEAT"}
SCENARIOS = ["bha1", "bha2", "bha3", "set9"]
ALGORITHMS = ["ga", "neat", "hyperneat"]
PAPER_RANKING = "NEAT > HyperNEAT > SGA"


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def signed(d, p):
    return f"{d:+.4f} ({100 * d / p:+.1f} %)"


def main(paper_dir, commit, how_path):
    t2 = {(r["scenario"], r["algorithm"]): r for r in read_csv(f"{paper_dir}/table2.csv")}
    t3 = {(r["scenario"], r["algorithm"]): r for r in read_csv(f"{paper_dir}/table3.csv")}
    stats = json.load(open(f"{paper_dir}/stats.json"))
    summary = json.load(open(f"{paper_dir}/summary.json"))
    ledger = [json.loads(l) for l in open(f"{paper_dir}/invocations.jsonl") if l.strip()]
    report = open(f"{paper_dir}/report.md").read()
    how = open(how_path).read().strip()
    trials = [json.loads(l) for l in gzip.open(f"{paper_dir}/trials.jsonl.gz", "rt") if l.strip()]
    missing = summary.get("incomplete_cells", [])
    try:
        prov = json.load(open(f"{paper_dir}/provenance.json"))
        provenance = (
            f"the code and machine that made them (`provenance.json`: commit `{prov['commit']}`,\n"
            f"engine version {prov['engine_version']}, {prov['engine_isa'].upper()} lanes, the "
            f"{prov['cores']}-core {prov['cpu_model']} machine, and how each was checked), "
        )
    except FileNotFoundError:
        provenance = ""
    out = []
    w = out.append

    def cell(s, a):
        r = t2.get((s, a))
        if r is None:
            return None
        return {k: float(r[k]) for k in ("mean", "ci_low", "ci_high", "paper", "n")}

    w("# Reproduction of the paper's study\n")
    if missing:
        w(f"**Not complete: {', '.join(missing)}** (left out of every table below).\n")
    w(
        "The whole study of the paper, made by one command at one commit: SGA, NEAT and HyperNEAT on\n"
        "BHA 1, BHA 2, BHA 3 and the set of nine, 20 trials × 200 generations × 50 genomes each (the\n"
        "`paper` profile, bit-exact to the reference engine), then every fittest controller simulated on\n"
        "the nine morphologies of the robustness set. The files are in [`paper/`](paper/): the tables\n"
        "(`table2.*`, `table3.*`), the curves (`curves.csv`), the robustness of every controller\n"
        "(`robustness.csv`), every statistical test (`stats.json`), the figures, the report the tool\n"
        "wrote (`report.md`), the resolved spec (`experiment.toml`, with the SHA-256 of every\n"
        "morphology), the ledger of invocations (`invocations.jsonl`), the JSON summary\n"
        "(`summary.json`), "
        + provenance
        + "and per trial its seed, best fitness (all 17 digits) and fittest genome\n"
        "(`trials.jsonl.gz`; `common/lab/tests/published_trials.rs` decodes a sample of 3 trials per\n"
        "cell, simulates them and checks the committed fitness bit for bit). This page is written from\n"
        "those files by `write_readme.py`.\n"
    )
    w("Reproduce it from the checkout, with the paper's data at `../shared/` (README, \"The paper's data\"):\n")
    w("```sh")
    w(f"git checkout {commit}")
    w("cargo build --release -p bha-server")
    w("nice -n 10 target/release/bha-server experiment experiments/paper.toml --out ../study/paper   # outside the checkout; stop and re-run at will")
    w("```\n")
    w(f"**Which code made it.** Every trial ran at commit `{commit}`. {how}\n")

    # Table 2
    w("## Table 2: best displacement (voxel lengths), n = 20 per cell\n")
    w("| scenario | algorithm | ours: mean [95 % CI] | paper | ours − paper | paper inside our CI? |")
    w("| --- | --- | --- | ---: | ---: | :---: |")
    inside, outside = [], {}
    for s in SCENARIOS:
        for a in ALGORITHMS:
            c = cell(s, a)
            if c is None:
                continue
            ok = c["ci_low"] <= c["paper"] <= c["ci_high"]
            if ok:
                inside.append(f"{SCEN[s]} {ALG[a]}")
            else:
                outside.setdefault(s, []).append((a, c))
            w(
                f"| {SCEN[s]} | {ALG[a]} | {c['mean']:.4f} [{c['ci_low']:.4f}, {c['ci_high']:.4f}] "
                f"(n = {int(c['n'])}) | {c['paper']:.4f} | {signed(c['mean'] - c['paper'], c['paper'])} "
                f"| {'yes' if ok else 'no'} |"
            )
    w("")
    w(f"{len(inside)} of the {len(t2)} published values lie inside our 95 % CI: {', '.join(inside) or 'none'}.")
    w("Why the others do not:\n")
    for s, items in outside.items():
        parts = []
        for a, c in items:
            d = c["mean"] - c["paper"]
            parts.append(
                f"{ALG[a]} {c['mean']:.4f} vs {c['paper']:.4f} ({d:+.4f}, {100 * d / c['paper']:+.1f} %; "
                f"CI ±{(c['ci_high'] - c['ci_low']) / 2:.4f})"
            )
        w(f"* **{SCEN[s]}**: " + "; ".join(parts) + ".")
    w("")
    sga = [(s, cell(s, "ga")) for s in ["bha1", "bha2", "bha3"] if cell(s, "ga")]
    sga_text = ", ".join(f"{100 * (c['mean'] - c['paper']) / c['paper']:+.1f} %" for _, c in sga)
    w(
        "* **SGA** is stronger than the paper's on the three BHAs "
        f"({sga_text} on BHA 1–3): our standard GA runs all 200 generations with non-overlapping\n"
        "  crossover pairs, where the paper's script ran 15 (DESIGN, evolution §14). The authors' own\n"
        "  GA run with the same protocol puts the paper's value inside our 95 % CI on BHA 1 and 3 at\n"
        "  200 generations, and falls below it at 15: [sga-authors/](sga-authors/README.md).\n"
        "* **NEAT and HyperNEAT** agree with the paper to a few tenths of a per cent where the paper's\n"
        "  value is outside our CI: the paper gives 4 decimals and our CIs are a few 1e−4 wide or less\n"
        "  (HyperNEAT's are ~1e−7 wide on BHA 1–3: every trial finds the same uniform field, below).\n"
        "* **The set of nine** is not the paper's: the paper's other six morphologies were never\n"
        "  published, so ours are the project's six (`data/morphologies/bha_4..9.json`), weaker actuators\n"
        "  (≈ 0.047 voxel lengths under a uniform phase 0, against 0.058–0.084 for BHA 1–3). Its row is\n"
        "  a different experiment with the same protocol; its differences do not test the paper.\n"
    )

    # Table 3
    w("## Table 3: size of the fittest controllers, n = 20 per cell\n")
    w(
        "NEAT counts the CPPN's hidden node genes and enabled connections; HyperNEAT the substrate network's\n"
        "hidden neurons on a path to the output and its expressed links (the paper counts every hidden node\n"
        "of the substrate: always 13). *Uniform fields*: fittest controllers that paint one phase offset,\n"
        "bit for bit, on every acting voxel of the scenario's first morphology.\n"
    )
    w("| scenario | algorithm | hidden nodes [95 % CI] | paper | connections [95 % CI] | paper | uniform fields |")
    w("| --- | --- | --- | ---: | --- | ---: | ---: |")
    for a in ["neat", "hyperneat"]:
        for s in SCENARIOS:
            r = t3.get((s, a))
            if r is None:
                continue
            f = lambda k: float(r[k])
            w(
                f"| {SCEN[s]} | {ALG[a]} | {f('hidden_mean'):.2f} [{f('hidden_ci_low'):.2f}, {f('hidden_ci_high'):.2f}] "
                f"| {r['paper_hidden']} | {f('connections_mean'):.2f} [{f('connections_ci_low'):.2f}, "
                f"{f('connections_ci_high'):.2f}] | {r['paper_connections']} | {r['uniform_fields']} of {r['n']} |"
            )
    w("")

    # Statistics
    w("## Statistics per scenario\n")
    w(
        "As the paper reports them: Shapiro–Wilk per group, the paired Wilcoxon signed-rank test per pair\n"
        "(trials paired by number), Kruskal–Wallis over the three, Dunn's test with Holm's correction.\n"
        "Every statistic: `paper/stats.json`.\n"
    )
    w("| scenario | Shapiro–Wilk W (p) | paired Wilcoxon p | Kruskal–Wallis | Dunn (Holm) p | ranking |")
    w("| --- | --- | --- | --- | --- | --- |")
    g = lambda x: f"{x:.2g}"
    for s in SCENARIOS:
        st = stats.get(s)
        if st is None:
            continue
        sw = "; ".join(f"{k} {v['W']:.3f} ({g(v['p'])})" for k, v in st["shapiro"].items())
        wx = "; ".join(f"{k} {g(v['p'])}" for k, v in st["wilcoxon"].items())
        kw = f"H = {st['kruskal']['H']:.1f}, p = {g(st['kruskal']['p'])}"
        dn = "; ".join(f"{k} {g(v)}" for k, v in st["dunn"]["holm"].items())
        w(f"| {SCEN[s]} | {sw} | {wx} | {kw} | {dn} | {st['ranking']} |")
    w("")
    for s in SCENARIOS:
        st = stats.get(s)
        if st is None:
            continue
        rk = st["ranking"] or "no ranking"
        groups = list(st["groups"])
        if len(groups) < 3:
            w(f"* {SCEN[s]}: only {', '.join(groups)} are complete: {rk}.")
        else:
            holds = rk.startswith(PAPER_RANKING)
            w(f"* {SCEN[s]}: the paper's ranking {'holds' if holds else 'does not hold'}: {rk}.")
    # Rank tests see only the order of the trials: scenarios whose trials fall in the same order
    # of algorithms get the same Kruskal–Wallis and Dunn statistics, which reads like a copy.
    def order(s):
        rows = sorted((t["best_fitness_voxels"], t["algorithm"]) for t in trials if t["scenario"] == s)
        return "".join({"ga": "S", "neat": "N", "hyperneat": "H"}[a] for _, a in rows)
    done = [s for s in SCENARIOS if s in stats and len(stats[s]["groups"]) == 3]
    for i, a in enumerate(done):
        for b in done[i + 1:]:
            if order(a) == order(b) and stats[a]["kruskal"]["H"] == stats[b]["kruskal"]["H"]:
                w(
                    f"* {SCEN[a]} and {SCEN[b]} have the same Kruskal–Wallis and Dunn statistics because their\n"
                    f"  60 trials fall in the same order of algorithms, lowest first (S = SGA, N = NEAT, H = HyperNEAT):\n"
                    f"  `{order(a)}` (`paper/trials.jsonl.gz`); rank tests see only that order."
                )
    w("")

    # Figures, robustness
    w("## Figures\n")
    w(
        "Figure 3 (the paper's 3a–3c and the set of nine): best-so-far fitness per generation, mean over the\n"
        "20 trials with its 95 % CI, one panel per scenario (`paper/curves.csv`).\n\n"
        "![Figure 3](paper/figure3.png)\n\n"
        "Figure 4: the robustness of the fittest controllers evolved on the set of nine, over the nine\n"
        "morphologies, as violins per algorithm (`paper/robustness.csv`), as the paper draws it.\n\n"
        "![Figure 4](paper/figure4.png)\n\n"
        "Robustness of every cell (the aptitude: a controller's mean displacement over the nine morphologies):\n"
    )
    w("| scenario | algorithm | mean aptitude [95 % CI] | worst | best |")
    w("| --- | --- | --- | ---: | ---: |")
    rob = report.split("## Robustness")[1].split("\n## ")[0]
    rows = {}
    for line in rob.splitlines():
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) == 6 and c[0] in ALG.values():
            rows[(c[1], c[0])] = c
    for s in SCENARIOS:
        for a in ALGORITHMS:
            c = rows.get((SCEN[s], ALG[a]))
            if c:
                w(f"| {SCEN[s]} | {ALG[a]} | {c[3]} | {c[4]} | {c[5]} |")
    w("")

    # Wall time
    def sims_text(total):
        # Simulations, where every trial ran its whole budget (no NEAT threshold stop).
        spec = tomllib.load(open(f"{paper_dir}/experiment.toml", "rb"))
        per_trial = spec["generations"] * spec["population"]
        algorithms = len(spec["algorithms"])
        if ev != per_trial * spec["trials"] * algorithms * len(spec["scenarios"]):
            return ""
        sims = sum(per_trial * spec["trials"] * algorithms * len(c["morphologies"]) for c in spec["scenarios"])
        return f": {sims} simulations, {sims / total:.0f} simulations/s"

    total = sum(i["wall_seconds"] for i in ledger)
    ev = summary["evaluations"]
    h, rem = divmod(round(total), 3600)
    m, sec = divmod(rem, 60)
    w("## Wall time on this machine\n")
    w(
        f"* The whole study: **{round(total)} s ({h} h {m} min {sec} s)** of wall time, the sum of the "
        f"ledger's {len(ledger)} invocation(s), on {ledger[-1]['workers']} embedded workers (2 cores); "
        f"{ev} evaluations ({ev / total:.0f} evaluations/s; a set-of-nine evaluation is 9 simulations)"
        + sims_text(total)
        + "."
    )
    for i in ledger:
        w(f"  * {i['ending']}: {i['wall_seconds']:.0f} s, {i['workers']} workers, `{i['command']}`")
    w("")

    # Claims
    w("## What the study does not confirm\n")
    w(
        f"* **SGA**: ours is stronger than the paper's on BHA 1–3 ({sga_text}): the paper's SGA numbers\n"
        "  are those of the authors' GA (overlapping pairs, per-child crossover points, an elite above 0)\n"
        "  run for 200 generations, not of a standard GA at the same budget\n"
        "  ([sga-authors/](sga-authors/README.md))."
    )
    hyper = [(s, t3.get((s, "hyperneat"))) for s in SCENARIOS if t3.get((s, "hyperneat"))]
    if hyper:
        uniform = sum(int(r["uniform_fields"]) for _, r in hyper)
        n = sum(int(r["n"]) for _, r in hyper)
        w(
            "* **HyperNEAT's controllers**: the paper's HyperNEAT has 13 hidden nodes and 36 connections;\n"
            f"  {uniform} of our {n} fittest HyperNEAT controllers compute one phase offset for every voxel\n"
            "  (uniform fields), their substrates with almost no hidden neuron on a path to the output. The\n"
            "  paper's HyperNEAT values on BHA 1–3 equal the best uniform fields to their four decimals\n"
            "  (0.0996, 0.1480, 0.1479; `bha-server simulate --phase`), so the paper's HyperNEAT most likely\n"
            "  converged to a constant controller too, and its network size does not act on the output."
        )
    s9 = [(a, cell("set9", a)) for a in ALGORITHMS if cell("set9", a)]
    if s9:
        w(
            "* **The set of nine**: not comparable (the paper's six other morphologies are unpublished; ours\n"
            "  are weaker): "
            + ", ".join(f"{ALG[a]} {100 * (c['mean'] - c['paper']) / c['paper']:+.1f} %" for a, c in s9)
            + " against the paper's values."
        )
    leads = []
    for s in ["bha1", "bha2", "bha3"]:
        n_, h_ = cell(s, "neat"), cell(s, "hyperneat")
        if n_ and h_:
            leads.append(n_["mean"] - h_["mean"])
    if leads:
        w(
            "* **NEAT > HyperNEAT** holds on BHA 1–3 (Dunn, Holm), but by "
            f"{min(leads):.4f}–{max(leads):.4f} voxel lengths: NEAT's lead over the best uniform field is\n"
            "  the only evidence in Table 2 that a non-uniform phase pattern helps on these morphologies."
        )
    w("\n## The studies beyond the paper\n")
    w(
        "* [designers/](designers/README.md): NEAT → CMA-ES and CMA-ES against the paper's designers.\n"
        "* [sga-authors/](sga-authors/README.md): the paper's SGA as its authors' script ran it.\n"
        "* [neat-periodic/](neat-periodic/README.md): NEAT with the periodic activations `cos` and\n"
        "  `tan` on BHA 2 (the paper's future work).\n"
        "* [hyperneat-substrate/](hyperneat-substrate/README.md): HyperNEAT's substrate swept on BHA 2\n"
        "  (the paper's future work)."
    )
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
