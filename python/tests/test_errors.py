"""Bad input becomes a Python exception with the command line's message, never a crash; a Rust
panic becomes ``bha.BhaError``."""

import subprocess

import numpy as np
import pytest

import bha


@pytest.fixture(scope="module")
def bender():
    return bha.load_morphology("builtin:bender")


def test_wrong_length(bender):
    with pytest.raises(ValueError, match=r"1280|phase"):
        bha.simulate(bender, np.zeros(160))


def test_wrong_shape(bender):
    with pytest.raises(ValueError, match=r"shape \(8, 8, 20\)"):
        bha.simulate(bender, np.zeros((8, 8, 20)))
    with pytest.raises(ValueError, match=r"rank 1 or 3"):
        bha.simulate(bender, np.zeros((2, 640)))
    with pytest.raises(ValueError, match=r"a batch is one field per row"):
        bha.simulate_batch(bender, np.zeros(1280))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite(bender, bad):
    phases = np.zeros(bender.cell_count)
    phases[1279] = bad
    with pytest.raises(ValueError, match=r"19, 7, 7|1279"):
        bha.simulate(bender, phases)
    fields = np.zeros((3, bender.cell_count))
    fields[2, 1279] = bad
    with pytest.raises(ValueError, match=r"^field 2: "):
        bha.simulate_batch(bender, fields)


def test_unknown_profile(bender):
    with pytest.raises(ValueError, match=r'unknown profile "wobbly"'):
        bha.simulate(bender, np.zeros(bender.cell_count), profile="wobbly")
    with pytest.raises(ValueError, match=r'unknown profile "wobbly"'):
        bha.simulate_batch(bender, np.zeros((1, bender.cell_count)), profile="wobbly")


def test_morphology_that_does_not_parse(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"x": ["12"]}')
    with pytest.raises(ValueError, match=str(bad)):
        bha.load_morphology(str(bad))
    garbage = tmp_path / "garbage"
    garbage.write_text("hello")
    with pytest.raises(ValueError, match="cannot tell the morphology format"):
        bha.load_morphology(str(garbage))
    with pytest.raises(ValueError, match="unknown built-in morphology"):
        bha.load_morphology("builtin:nope")


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read"):
        bha.load_morphology(str(tmp_path / "absent.json"))
    with pytest.raises(FileNotFoundError):
        bha.decode_best(tmp_path / "no-run", "builtin:bender")


def test_wrong_argument_types(bender):
    with pytest.raises(TypeError):
        bha.simulate(42, np.zeros(1280))
    with pytest.raises(ValueError, match="threads 0"):
        bha.simulate_batch(bender, np.zeros((1, 1280)), threads=0)


def test_panic_becomes_bha_error():
    with pytest.raises(bha.BhaError, match="internal error .*: boom"):
        bha._bha._panic_for_test("boom")
    # The interpreter and the engine go on after it.
    assert bha.simulate("builtin:bender", np.zeros(1280)).steps > 0


def cli_error(server, *args):
    run = subprocess.run([str(server), *args], capture_output=True, text=True)
    assert run.returncode != 0
    line = [l for l in run.stderr.splitlines() if l.startswith("error: ")][-1]
    return line[len("error: "):]


def test_messages_equal_the_command_line(server, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"x": ["12"]}')
    for spec in [str(bad), str(tmp_path / "absent.json"), "builtin:nope"]:
        cli = cli_error(server, "simulate", "--morphology", spec, "--phase", "0")
        with pytest.raises((ValueError, FileNotFoundError)) as caught:
            bha.load_morphology(spec)
        # The CLI names the flag for a built-in (`--morphology SPEC: ...`); the rest is equal.
        assert str(caught.value) in cli or cli in str(caught.value), (cli, str(caught.value))
    nan = tmp_path / "nan.txt"
    nan.write_text(" ".join(["0"] * 1279 + ["nan"]))
    cli = cli_error(server, "simulate", "--morphology", "builtin:bender", "--offsets", str(nan))
    phases = np.zeros(1280)
    phases[-1] = np.nan
    with pytest.raises(ValueError) as caught:
        bha.simulate("builtin:bender", phases)
    # The command line rejects "nan" while reading the text file, Python a NaN in the array:
    # different stages, so the texts differ; both name the value and say it is not finite.
    assert "1280" in cli and "not a finite number" in cli, cli
    assert "position 1279" in str(caught.value) and "not finite" in str(caught.value), str(
        caught.value
    )
