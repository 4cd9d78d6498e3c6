#!/usr/bin/env python3
"""The trials of a study directory (its resolved experiment.toml and trials/ folder), each with
its checkpoint, for parts.sh and publish.sh:

    python3 docs/results/study_trials.py status DIR       # per cell: finished, generations, best
    python3 docs/results/study_trials.py generations DIR  # trial_generations.csv of a whole study
"""
import json
import pathlib
import statistics
import sys
import tomllib


def trials(root):
    """(spec, algorithm, scenario, trial, checkpoint or None) in spec order."""
    spec = tomllib.loads((root / "experiment.toml").read_text())
    for algorithm in [a["name"] for a in spec["algorithms"]]:
        for scenario in [s["name"] for s in spec["scenarios"]]:
            for k in range(spec["trials"]):
                path = root / "trials" / algorithm / scenario / f"trial-{k:02d}" / "checkpoint.json"
                yield spec, algorithm, scenario, k, json.loads(path.read_text()) if path.is_file() else None


def finished(spec, c):
    return c["generations_done"] >= spec["generations"] or c.get("reached_threshold")


def status(root):
    print("| cell | trials finished | generations of each (finished) | best fitness, voxel lengths: min, median, max (finished) | unfinished: generations done |")
    print("| --- | ---: | --- | --- | --- |")
    cells = {}
    for spec, algorithm, scenario, _, c in trials(root):
        cell = cells.setdefault((algorithm, scenario), (spec["trials"], [], [], []))
        if c is None:
            continue
        if finished(spec, c):
            cell[1].append(c["generations_done"])
            cell[2].append(c["history"][-1]["best_so_far"])
        else:
            cell[3].append(c["generations_done"])
    for (algorithm, scenario), (n, gens, best, partial) in cells.items():
        if not (gens or partial):
            continue
        fitness = f"{min(best):.4f}, {statistics.median(best):.4f}, {max(best):.4f}" if best else "-"
        print(f"| {algorithm}/{scenario} | {len(gens)} of {n} | {', '.join(map(str, gens)) or '-'} | {fitness} | {', '.join(map(str, partial)) or '-'} |")


def generations(root):
    print("algorithm,scenario,trial,generations,reached_threshold,evaluations")
    for spec, algorithm, scenario, k, c in trials(root):
        if c is None or not finished(spec, c):
            sys.exit(f"{root}: trial {algorithm}/{scenario}/{k} is not finished")
        reached = "true" if c.get("reached_threshold") else "false"
        print(f"{algorithm},{scenario},{k},{c['generations_done']},{reached},{c['evaluations']}")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("status", "generations"):
        sys.exit(__doc__)
    {"status": status, "generations": generations}[sys.argv[1]](pathlib.Path(sys.argv[2]))
