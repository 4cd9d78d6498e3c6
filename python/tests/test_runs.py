"""Runs, studies and their files from Python: evolve through bha-lab, the run directory read
into pandas, the best genome decoded, the published study read."""

import json

import numpy as np
import pytest

import bha


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.uint64)


def test_evolve_callback_and_files(tmp_path):
    seen = []
    out = tmp_path / "run"
    summary = bha.evolve(morphology=["builtin:bender"], algorithm="ga", generations=3,
                         population=6, seed=4, out=out, threads=2, callback=seen.append)
    assert [g["generation"] for g in seen] == [0, 1, 2]
    assert summary["algorithm"] == "ga"
    run = bha.read_run(out)
    assert list(run.generations["generation"]) == [0, 1, 2]
    assert run.generations["best_so_far"].iloc[-1] == run.best_fitness
    field = bha.decode_best(out, "builtin:bender")
    assert (bits(field) == bits(run.best_offsets[""])).all()
    # The best genome's field gives its recorded fitness.
    assert bits(bha.simulate("builtin:bender", field).tip_dz_voxels) == bits(run.best_fitness)


def test_evolve_same_bits_for_any_thread_count(tmp_path):
    a = bha.evolve(morphology=["builtin:bender"], algorithm="neat", generations=2,
                   population=8, seed=2, out=tmp_path / "a", threads=1, callback=lambda g: None)
    b = bha.evolve(morphology=["builtin:bender"], algorithm="neat", generations=2,
                   population=8, seed=2, out=tmp_path / "b", threads=3, callback=lambda g: None)
    ga = bha.read_generations(tmp_path / "a")
    gb = bha.read_generations(tmp_path / "b")
    assert (bits(ga["best"]) == bits(gb["best"])).all()
    assert a["algorithm"] == b["algorithm"] == "neat"
    assert (tmp_path / "a/best_genome.json").read_text() == (tmp_path / "b/best_genome.json").read_text()


def test_callback_error_stops_at_a_checkpoint_and_resumes(tmp_path):
    out = tmp_path / "run"

    def stop_after_first(g):
        if g["generation"] == 0:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        bha.evolve(morphology=["builtin:bender"], algorithm="ga", generations=3, population=6,
                   seed=5, out=out, callback=stop_after_first)
    assert len(bha.read_generations(out)) == 1
    bha.evolve(resume=out, callback=lambda g: None)
    resumed = bha.read_generations(out)
    straight = tmp_path / "straight"
    bha.evolve(morphology=["builtin:bender"], algorithm="ga", generations=3, population=6,
               seed=5, out=straight, callback=lambda g: None)
    assert (bits(resumed["best"]) == bits(bha.read_generations(straight)["best"])).all()


def test_evolve_errors(tmp_path):
    with pytest.raises(ValueError, match="--population 1"):
        bha.evolve(population=1, out=tmp_path / "x")
    with pytest.raises(ValueError, match="unknown algorithm"):
        bha.evolve(algorithm="sgd", out=tmp_path / "x")
    with pytest.raises(ValueError, match="--generations 0"):
        bha.evolve(generations=0, out=tmp_path / "x")


def test_read_published_study(repo):
    study = bha.read_study(repo / "docs/results/paper")
    assert set(study.table2["algorithm"]) == {"ga", "neat", "hyperneat"}
    assert {"bha1", "bha2", "bha3"} <= set(study.table2["scenario"])
    assert len(study.trials) == 240
    assert set(study.trials["genome"].iloc[0]) <= {"Ga", "Neat", "HyperNeat"}
    assert {"mean", "ci_low", "ci_high"} <= set(study.curves.columns)
    assert "tip_dz_voxels" in study.robustness.columns
    assert study.table3 is not None


def test_decode_a_published_run(repo):
    run_dir = repo / "docs/results/designers/bha2-neat-cmaes-s4"
    run = bha.read_run(run_dir)
    field = bha.decode_best(run_dir, "builtin:bender")
    assert (bits(field) == bits(run.best_offsets[""])).all()


def test_experiment_quick(repo, tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(
        'name = "tiny"\nalgorithms = ["ga", "neat"]\ntrials = 2\ngenerations = 2\n'
        'population = 4\nprofile = "paper"\nbase_seed = 1\nrobustness = ["builtin:bender"]\n'
        '[[scenarios]]\nname = "bender"\nmorphologies = ["builtin:bender"]\n'
    )
    seen = []
    result = bha.experiment(spec, out=tmp_path / "study", threads=2,
                            callback=lambda g: seen.append((g["trial"], g["generation"])))
    assert result["trials"] == 4
    study = bha.read_study(tmp_path / "study")
    assert set(study.table2["algorithm"]) == {"ga", "neat"}
    assert len(study.generations) == 4 * 2
    # One call per generation of every trial, each trial's in order.
    labels = {f"{a}/bender/trial-{k:02}" for a in ("ga", "neat") for k in range(2)}
    assert {t for t, _ in seen} == labels
    for label in labels:
        assert [g for t, g in seen if t == label] == [0, 1]


def test_experiment_callback_error_stops_the_study(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(
        'name = "tiny"\nalgorithms = ["ga"]\ntrials = 1\ngenerations = 3\n'
        'population = 4\nprofile = "paper"\nbase_seed = 1\n'
        '[[scenarios]]\nname = "bender"\nmorphologies = ["builtin:bender"]\n'
    )

    def stop(g):
        raise RuntimeError(f"stop at {g['trial']} generation {g['generation']}")

    with pytest.raises(RuntimeError, match="stop at ga/bender/trial-00 generation 0"):
        bha.experiment(spec, out=tmp_path / "study", threads=1, callback=stop)
    # The study stopped at a checkpoint: resuming completes it.
    result = bha.experiment(spec, out=tmp_path / "study", resume=True, threads=1)
    assert result["trials"] == 1
