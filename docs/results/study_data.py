"""What the study reports under docs/results/ read from a published study folder: Table 2 by
(scenario, algorithm), the trials by (algorithm, scenario, trial), the ledger's wall time, and
the paired Wilcoxon signed-rank test the reports use (two-sided, normal approximation with the
tie correction, zero differences dropped; written here rather than taken from a library).
"""
import csv
import gzip
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def table2(study):
    with open(f"{HERE}/{study}/table2.csv") as f:
        return {(r["scenario"], r["algorithm"]): r for r in csv.DictReader(f)}


def trials(study):
    out = {}
    for line in gzip.open(f"{HERE}/{study}/trials.jsonl.gz", "rt"):
        if line.strip():
            t = json.loads(line)
            out[(t["algorithm"], t["scenario"], t["trial"])] = t
    return out


def wilcoxon(a, b):
    d = [x - y for x, y in zip(a, b) if x != y]
    n = len(d)
    order = sorted(range(n), key=lambda i: abs(d[i]))
    ranks = [0.0] * n
    i = 0
    ties = 0.0
    while i < n:
        j = i
        while j + 1 < n and abs(d[order[j + 1]]) == abs(d[order[i]]):
            j += 1
        r = (i + j) / 2 + 1
        for k in range(i, j + 1):
            ranks[order[k]] = r
        t = j - i + 1
        ties += t ** 3 - t
        i = j + 1
    w_plus = sum(r for r, x in zip(ranks, d) if x > 0)
    mean = n * (n + 1) / 4
    var = n * (n + 1) * (2 * n + 1) / 24 - ties / 48
    z = (w_plus - mean) / math.sqrt(var)
    return w_plus, z, math.erfc(abs(z) / math.sqrt(2))


def ledger(study):
    """The lines of the study's invocations.jsonl."""
    return [json.loads(l) for l in open(f"{HERE}/{study}/invocations.jsonl") if l.strip()]


def wall_seconds(study):
    return sum(l.get("wall_seconds", 0) for l in ledger(study))


def commit(study):
    return open(f"{HERE}/{study}/commit.txt").read().strip()
