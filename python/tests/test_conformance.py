"""The paper profile from Python reproduces the reference engine's output
(``reference/conformance.json``) bit for bit, through ``simulate`` and through the batch path,
as the Rust conformance test does. Needs the paper's data (BHA_PAPER_DATA)."""

import json

import numpy as np
import pytest

import bha


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.uint64)


def test_reference_cases(data):
    reference = json.loads((data / "reference" / "conformance.json").read_text())
    cases = reference["cases"]
    assert len(cases) == 6
    for case in cases:
        m = bha.load_morphology(str(data / case["morphology"]))
        phase = case["phase_offset_all_voxels"]
        label = f"{case['morphology']} phase {phase}"
        out = bha.simulate(m, np.full(m.cell_count, phase))
        assert bits(out.tip_dz_m) == bits(case["expected_tip_dz_m"]), label
        assert out.steps == case["steps"], label
        assert bits(out.dt_s) == bits(case["dt_s"]), label
        assert (out.voxels, out.bonds) == (case["voxels"], case["bonds"]), label
        assert out.diverged is False
        trace = case["trace"]
        assert len(out.trace) == len(trace), label
        want = np.array([[e["step"], e["t"], e["x"], e["y"], e["z"]] for e in trace])
        assert (bits(out.trace) == bits(want)).all(), label
        batch = bha.simulate_batch(m, np.full((3, m.cell_count), phase))
        assert (bits(batch) == bits(out.tip_dz_voxels)).all(), label


def test_paper_json_and_vxa_load(data):
    m = bha.load_morphology(str(data / "morphologies" / "catheter_2.json"))
    assert m.shape == (20, 8, 8)
    assert m.cell_count == 1280
    # The reference's .vxa is a settings template without voxels: refused with the CLI's reason.
    with pytest.raises(ValueError, match="no structure: .* a settings template"):
        bha.load_morphology(str(data / "reference" / "base_controller.vxa"))
