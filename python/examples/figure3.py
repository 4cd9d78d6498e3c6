"""Figure 3 of the paper redrawn with matplotlib from a study's results read into pandas: the
mean best fitness per generation with its 95 % confidence interval over the trials, one panel
per scenario, one line per algorithm.

    python examples/figure3.py [STUDY_DIR] [--out docs/figures/python/figure3.png]

STUDY_DIR defaults to docs/results/paper (the published study of the repository).
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import bha  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
LABELS = {"ga": "SGA", "neat": "NEAT", "hyperneat": "HyperNEAT"}
TITLES = {"bha1": "BHA 1", "bha2": "BHA 2", "bha3": "BHA 3", "set9": "set of 9"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", nargs="?", type=Path, default=REPO / "docs/results/paper")
    parser.add_argument("--out", type=Path, default=REPO / "docs/figures/python/figure3.png")
    args = parser.parse_args()
    study = bha.read_study(args.study)
    curves = study.curves
    scenarios = list(dict.fromkeys(curves["scenario"]))
    fig, axes = plt.subplots(1, len(scenarios), figsize=(4.2 * len(scenarios), 3.6), sharey=False)
    for ax, scenario in zip(axes if len(scenarios) > 1 else [axes], scenarios):
        for algorithm, frame in curves[curves["scenario"] == scenario].groupby("algorithm", sort=False):
            ax.plot(frame["generation"], frame["mean"], label=LABELS.get(algorithm, algorithm))
            ax.fill_between(frame["generation"], frame["ci_low"], frame["ci_high"], alpha=0.25)
        n = int(curves[curves["scenario"] == scenario]["n"].max())
        ax.set_title(f"{TITLES.get(scenario, scenario)} (n = {n})")
        ax.set_xlabel("generation")
        ax.grid(alpha=0.3)
    (axes[0] if len(scenarios) > 1 else axes).set_ylabel("best fitness (voxel lengths)")
    (axes[0] if len(scenarios) > 1 else axes).legend(loc="lower right")
    fig.suptitle("Best fitness per generation, mean and 95 % CI over the trials")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
