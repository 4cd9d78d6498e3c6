"""Simulation from Python: the same bits as the engine's single run, the batch path and the
command line, on the built-in morphologies (no paper data needed)."""

import json
import subprocess

import numpy as np
import pytest

import bha


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.uint64)


@pytest.fixture(scope="module")
def bender():
    return bha.load_morphology("builtin:bender")


def test_builtin_names_load():
    names = bha.builtin_names()
    assert "bender" in names
    for name in names:
        m = bha.load_morphology(f"builtin:{name}")
        assert m.cells.shape == m.shape
        assert m.cell_count == int(np.prod(m.shape))
        assert m.voxel_count == int((m.cells != 0).sum())


def test_morphology_arrays(bender):
    nx, ny, nz = bender.shape
    assert bender.voxel_size_m > 0
    # Acting cells are the contractile ones (material 3 in the paper's palette).
    assert (bender.active == (bender.cells == 3)).all()
    flat_active = np.flatnonzero(bender.active.transpose(2, 1, 0).reshape(-1))
    assert list(bender.acting_indices) == list(flat_active)
    assert bender.index(1, 2, 3) == 1 + nx * (2 + ny * 3)
    assert bender.phase_offsets is None


def test_outcome_fields(bender):
    out = bha.simulate(bender, np.zeros(bender.cell_count))
    assert out.profile == "paper"
    assert not out.diverged
    assert out.steps > 0
    assert out.trace.shape[1] == 5
    assert out.trace[-1, 0] <= out.steps
    assert out.tip_dz_voxels == out.tip_dz_m / bender.voxel_size_m
    assert out.tip_final[2] - out.tip_start[2] == pytest.approx(out.tip_dz_m)
    d = out.to_dict()
    assert d["tip_dz_m"] == out.tip_dz_m and d["trace_entries"] == len(out.trace)


def test_spec_string_and_grid_are_the_same_field(bender):
    rng = np.random.default_rng(1)
    grid = rng.uniform(-1, 1, bender.shape)
    flat = grid.transpose(2, 1, 0).reshape(-1)  # [x, y, z] → lattice order (x fastest)
    a = bha.simulate(bender, grid)
    b = bha.simulate("builtin:bender", flat)
    c = bha.simulate(bender, list(flat))
    assert bits(a.tip_dz_m) == bits(b.tip_dz_m) == bits(c.tip_dz_m)
    assert (bits(a.trace) == bits(b.trace)).all()


def test_simulate_is_deterministic(bender):
    phases = np.linspace(0, 1, bender.cell_count)
    a = bha.simulate(bender, phases)
    b = bha.simulate(bender, phases)
    assert (bits(a.trace) == bits(b.trace)).all()


@pytest.mark.parametrize("name", ["bender", "swell", "bha_4"])
def test_batch_equals_single_runs(name):
    if name not in bha.builtin_names():
        pytest.skip(f"no builtin:{name}")
    m = bha.load_morphology(f"builtin:{name}")
    rng = np.random.default_rng(7)
    # Not a multiple of the lanes: a last, partial batch too.
    fields = rng.uniform(-2 * np.pi, 2 * np.pi, (2 * bha.batch_lanes() + 1, m.cell_count))
    single = np.array([bha.simulate(m, f).tip_dz_voxels for f in fields])
    for threads in (1, 2, 3):
        batch = bha.simulate_batch(m, fields, threads=threads)
        assert batch.dtype == np.float64 and batch.shape == (len(fields),)
        assert (bits(batch) == bits(single)).all(), threads
    grids = fields.reshape(len(fields), *m.shape[::-1]).transpose(0, 3, 2, 1)
    assert (bits(bha.simulate_batch(m, grids)) == bits(single)).all()


def test_batch_failures_and_empty(bender):
    fit, failures = bha.simulate_batch(bender, np.zeros((3, bender.cell_count)), return_failures=True)
    assert failures == [None, None, None]
    assert len(set(bits(fit).tolist())) == 1
    assert bha.simulate_batch(bender, np.zeros((0, bender.cell_count))).shape == (0,)


def test_physical_profile(bender):
    out = bha.simulate(bender, np.zeros(bender.cell_count), profile="physical")
    assert out.profile == "physical"
    batch = bha.simulate_batch(bender, np.zeros((1, bender.cell_count)), profile="physical")
    assert bits(batch[0]) == bits(out.tip_dz_voxels)


def test_equals_the_command_line(server, bender, tmp_path):
    rng = np.random.default_rng(3)
    phases = rng.uniform(0, 1, bender.cell_count)
    path = tmp_path / "offsets.txt"
    path.write_text("\n".join(repr(float(p)) for p in phases))
    run = subprocess.run(
        [str(server), "simulate", "--morphology", "builtin:bender", "--offsets", str(path),
         "--format", "json"],
        capture_output=True, text=True, check=True,
    )
    cli = json.loads(run.stdout)
    out = bha.simulate(bender, phases)
    assert bits(cli["tip_dz_m"]) == bits(out.tip_dz_m)
    assert bits(cli["tip_dz_voxels"]) == bits(out.tip_dz_voxels)
    assert cli["steps"] == out.steps and cli["diverged"] == out.diverged
    assert list(bits(cli["tip_final"])) == list(bits(out.tip_final))


def test_a_vxa_written_by_the_command_line_loads(server, tmp_path):
    """A .vxa with voxels (the one `simulate --export-vxa` writes for VoxCAD) loads as the same
    lattice, and the offsets it carries simulate to the command line's bits."""
    m = bha.load_morphology("builtin:bender")
    rng = np.random.default_rng(5)
    phases = rng.uniform(0, 1, m.cell_count)
    offsets = tmp_path / "offsets.txt"
    offsets.write_text("\n".join(repr(float(p)) for p in phases))
    vxa = tmp_path / "bender.vxa"
    run = subprocess.run(
        [str(server), "simulate", "--morphology", "builtin:bender", "--offsets", str(offsets),
         "--export-vxa", str(vxa), "--format", "json"],
        capture_output=True, text=True, check=True,
    )
    cli = json.loads(run.stdout)
    loaded = bha.load_morphology(str(vxa))
    assert loaded.shape == m.shape and loaded.cell_count == m.cell_count
    assert loaded.voxel_size_m == m.voxel_size_m
    assert (loaded.active == m.active).all()
    assert (loaded.acting_indices == m.acting_indices).all()
    carried = loaded.phase_offsets
    assert carried is not None and bits(carried).tolist() == bits(phases).tolist()
    out = bha.simulate(loaded, carried)
    assert bits(out.tip_dz_voxels) == bits(cli["tip_dz_voxels"])
