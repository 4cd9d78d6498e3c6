"""The black-box problem: the designers' encodings, counted evaluations, bounds, and one
optimiser from PyPI (pycma) for a few hundred evaluations on builtin:bender."""

import gzip
import json

import numpy as np
import pytest

import bha


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.uint64)


def test_ga_problem_is_simulate_batch():
    p = bha.Problem("builtin:bender")
    assert p.encoding == "ga" and p.dimension == 1280
    assert (p.lower_bounds == -2 * np.pi).all() and (p.upper_bounds == 2 * np.pi).all()
    rng = np.random.default_rng(0)
    xs = rng.uniform(-1, 1, (5, p.dimension))
    want = bha.simulate_batch("builtin:bender", xs)
    assert (bits(p.batch(xs)) == bits(want)).all()
    assert bits(p(xs[0])) == bits(want[0])
    assert p.loss(xs[1]) == -want[1]
    assert p.evaluations == 7
    assert p.best_fitness == want.max()
    assert (p.best_x == xs[int(np.argmax(want))]).all()


def test_acting_only_fills_the_other_cells_with_zero():
    m = bha.load_morphology("builtin:bender")
    p = bha.Problem(m, acting_only=True)
    assert p.dimension == len(m.acting_indices) < m.cell_count
    x = np.linspace(-1, 1, p.dimension)
    field = np.zeros(m.cell_count)
    field[m.acting_indices] = x
    assert (p.offsets(x) == field).all()
    assert bits(p(x)) == bits(bha.simulate(m, field).tip_dz_voxels)


def test_several_morphologies_average():
    p = bha.Problem(["builtin:bender", "builtin:swell"])
    x = np.zeros(p.dimension)
    a = bha.simulate("builtin:bender", x).tip_dz_voxels
    b = bha.simulate("builtin:swell", x).tip_dz_voxels
    assert bits(p(x)) == bits((a + b) / 2)


def test_problem_errors():
    p = bha.Problem("builtin:bender")
    with pytest.raises(ValueError, match="dimension 1280"):
        p(np.zeros(3))
    x = np.zeros(1280)
    x[4] = np.nan
    with pytest.raises(ValueError, match="parameter 4 is NaN"):
        p(x)
    with pytest.raises(ValueError, match="unknown encoding"):
        bha.Problem("builtin:bender", encoding="sga")
    with pytest.raises(ValueError, match="needs genome=JSON"):
        bha.Problem("builtin:bender", encoding="neat")
    with pytest.raises(ValueError, match="not JSON"):
        bha.Problem("builtin:bender", encoding="neat", genome="{")
    assert p.evaluations == 0


def published_trial(repo, algorithm):
    with gzip.open(repo / "docs/results/paper/trials.jsonl.gz", "rt") as f:
        for line in f:
            row = json.loads(line)
            if row["algorithm"] == algorithm and row["scenario"] == "bha2":
                return row
    raise AssertionError(f"no {algorithm} trial")


@pytest.mark.parametrize("algorithm", ["neat", "hyperneat"])
def test_cppn_problem_reproduces_a_published_trial(repo, data, algorithm):
    row = published_trial(repo, algorithm)
    morphology = str(data / "morphologies" / "catheter_2.json")
    p = bha.Problem(morphology, encoding=algorithm, genome=json.dumps(row["genome"]))
    assert p.dimension == len(p.x0) > 0
    assert bits(p(p.x0)) == bits(row["best_fitness_voxels"])
    field = bha.decode_genome(json.dumps(row["genome"]), morphology, encoding=algorithm)
    assert (bits(p.offsets(p.x0)) == bits(field)).all()


def test_cppn_problem_on_a_builtin(repo):
    row = published_trial(repo, "neat")
    p = bha.Problem("builtin:bender", encoding="neat", genome=json.dumps(row["genome"]))
    lo, hi = p.lower_bounds, p.upper_bounds
    assert (lo < hi).all()
    x = np.clip(p.x0 * 0.5, lo, hi)
    assert np.isfinite(p(x))
    with pytest.raises(ValueError, match="needs a hyperneat genome"):
        bha.Problem("builtin:bender", encoding="hyperneat", genome=json.dumps(row["genome"]))


def test_pycma_improves_on_bender():
    cma = pytest.importorskip("cma")
    p = bha.Problem("builtin:bender", acting_only=True)
    start = p(p.x0)
    es = cma.CMAEvolutionStrategy(
        p.x0, 0.25, {"seed": 1, "popsize": 20, "maxfevals": 300, "verbose": -9,
                     "CMA_diagonal": True}
    )
    while not es.stop():
        xs = es.ask()
        es.tell(xs, list(p.batch_loss(np.array(xs))))
    assert p.evaluations >= 300 - 20
    assert p.best_fitness > start
    assert bits(p(p.best_x)) == bits(p.best_fitness)
