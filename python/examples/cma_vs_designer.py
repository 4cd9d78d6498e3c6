"""pycma on the GA encoding of BHA 2 beside the project's own CMA-ES designer, on the paper's
budget of 10 000 evaluations and the same seeds.

Both search the phase offsets of BHA 2's acting cells (the other cells stay 0) from the same
start (all cells in phase, mean 0) with the same step size (σ₀ = 0.25 periods) and the separable
(diagonal) covariance; pycma with its own default population, the designer with its own. The
fitness is the tip displacement in voxel lengths (the paper's Table 2 unit).

    python examples/cma_vs_designer.py --seeds 1 2 3 --budget 10000 --out runs/cma-vs-designer

Needs the paper's catheter_2.json (BHA_PAPER_DATA, else ../shared beside the checkout).
"""

import argparse
import os
import time
from pathlib import Path

import numpy as np

import bha

REPO = Path(__file__).resolve().parents[2]


def catheter_2() -> str:
    root = Path(os.environ.get("BHA_PAPER_DATA", REPO.parent / "shared"))
    path = root / "morphologies" / "catheter_2.json"
    if not path.exists():
        raise SystemExit(f"{path}: missing; set BHA_PAPER_DATA to the paper's data")
    return str(path)


def run_pycma(morphology: str, seed: int, budget: int, sigma0: float) -> tuple[float, int, float]:
    import cma

    problem = bha.Problem(morphology, acting_only=True)
    started = time.perf_counter()
    es = cma.CMAEvolutionStrategy(
        problem.x0,
        sigma0,
        {"seed": seed, "maxfevals": budget, "CMA_diagonal": True, "verbose": -9},
    )
    while not es.stop() and problem.evaluations < budget:
        xs = es.ask()
        xs = xs[: budget - problem.evaluations]
        losses = problem.batch_loss(np.array(xs))
        if len(xs) == es.popsize:
            es.tell(xs, list(losses))
    return problem.best_fitness, problem.evaluations, time.perf_counter() - started


def run_designer(morphology: str, seed: int, budget: int, out: Path) -> tuple[float, int, float]:
    population = 50  # the paper's: 50 genomes x 200 generations = 10 000 evaluations
    started = time.perf_counter()
    summary = bha.evolve(
        morphology=[morphology],
        algorithm="cmaes",
        generations=budget // population,
        population=population,
        seed=seed,
        out=out / f"cmaes-seed{seed}",
        callback=lambda generation: None,
    )
    run = bha.read_run(out / f"cmaes-seed{seed}")
    evaluations = int(run.generations["evaluations"].sum())
    return run.best_fitness, evaluations, time.perf_counter() - started


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--budget", type=int, default=10_000)
    parser.add_argument("--sigma0", type=float, default=0.25)
    parser.add_argument("--out", type=Path, default=Path("runs/cma-vs-designer"))
    args = parser.parse_args()
    morphology = catheter_2()
    rows = []
    for seed in args.seeds:
        p = run_pycma(morphology, seed, args.budget, args.sigma0)
        d = run_designer(morphology, seed, args.budget, args.out)
        rows.append((seed, p, d))
        print(f"seed {seed}: pycma {p[0]:.4f} ({p[1]} evals, {p[2]:.0f} s) | "
              f"bha cmaes {d[0]:.4f} ({d[1]} evals, {d[2]:.0f} s)", flush=True)
    print("\n| seed | pycma (sep-CMA, bha.Problem) | bha-lab `cmaes` designer |")
    print("| ---: | ---: | ---: |")
    for seed, p, d in rows:
        print(f"| {seed} | {p[0]:.4f} | {d[0]:.4f} |")
    pm = np.mean([p[0] for _, p, _ in rows])
    dm = np.mean([d[0] for _, _, d in rows])
    print(f"| mean | {pm:.4f} | {dm:.4f} |")


if __name__ == "__main__":
    main()
