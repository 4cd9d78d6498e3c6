"""Shared fixtures: the repository root, the paper's data (BHA_PAPER_DATA, else ../shared beside
the checkout; tests that need it are skipped with a message when it is missing), and the
``bha-server`` binary when one is built (BHA_SERVER, else target/release or target/debug)."""

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def paper_data():
    env = os.environ.get("BHA_PAPER_DATA")
    for root in ([Path(env)] if env else []) + [REPO.parent / "shared"]:
        if (root / "reference" / "conformance.json").exists() and (root / "morphologies").is_dir():
            return root
    return None


@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def data():
    root = paper_data()
    if root is None:
        pytest.skip(
            "the paper's data is missing: set BHA_PAPER_DATA to a folder with morphologies/ "
            "and reference/ (not in the repository: no licence)"
        )
    return root


def server_binary():
    env = os.environ.get("BHA_SERVER")
    if env and Path(env).exists():
        return Path(env)
    for candidate in [
        os.environ.get("CARGO_TARGET_DIR", ""),
        str(REPO / "target"),
    ]:
        for profile in ("release", "debug"):
            p = Path(candidate) / profile / "bha-server" if candidate else None
            if p is not None and p.exists():
                return p
    found = shutil.which("bha-server")
    return Path(found) if found else None


@pytest.fixture
def server():
    binary = server_binary()
    if binary is None:
        pytest.skip("no bha-server binary (set BHA_SERVER): the command-line comparison is skipped")
    return binary
