"""Reading what bha writes into pandas: a run directory and a study's results.

A run directory (``bha-server evolve --out DIR`` or ``bha.evolve(out=DIR)``) holds
``generations.csv``, ``summary.json``, ``best_genome.json`` and ``best_offsets*.txt``.
A study (``bha-server experiment``) holds ``trials/<algorithm>/<scenario>/trial-NN`` (each a
run directory) and ``report/`` with Table 2 and 3, the robustness set, the curves of Figure 3 and
``trials.jsonl.gz`` (every trial's fittest genome); a published copy of a report, such as
``docs/results/paper/``, is read the same way.
"""

from __future__ import annotations

import gzip
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

PathLike = Union[str, Path]


def _pandas():
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - pandas is an optional dependency
        raise ImportError("bha.results needs pandas: pip install pandas") from e
    return pd


def _need(path: Path) -> Path:
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    return path


def read_generations(run_dir: PathLike):
    """The run's ``generations.csv`` as a DataFrame (one row per generation)."""
    return _pandas().read_csv(_need(Path(run_dir) / "generations.csv"))


def _offsets(path: Path) -> np.ndarray:
    text = path.read_text()
    return np.array([float(t) for t in text.replace(",", " ").split() if not t.startswith("#")])


@dataclass
class Run:
    """One run directory, read."""

    root: Path
    generations: Any
    summary: Optional[dict]
    best_genome: Optional[dict]
    best_offsets: dict = field(default_factory=dict)

    @property
    def best_fitness(self) -> Optional[float]:
        """The best genome's fitness in voxel lengths (None before one succeeded)."""
        return None if self.best_genome is None else self.best_genome["fitness_voxels"]


def read_run(run_dir: PathLike) -> Run:
    """Reads a run directory: generations, summary, best genome and its phase offsets
    (``best_offsets.txt``, or one file per morphology, keyed by the part after
    ``best_offsets-``; "" for the single-morphology file)."""
    root = Path(run_dir)
    generations = read_generations(root)
    summary_path = root / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else None
    genome_path = root / "best_genome.json"
    genome = json.loads(genome_path.read_text()) if genome_path.exists() else None
    offsets = {}
    for p in sorted(root.glob("best_offsets*.txt")):
        key = p.stem[len("best_offsets"):].lstrip("-_")
        offsets[key] = _offsets(p)
    return Run(root, generations, summary, genome, offsets)


@dataclass
class Study:
    """A study's results: Tables 2 and 3, robustness, Figure 3's curves, every trial's best
    genome, and (for a study directory with its trials) every trial's generations."""

    root: Path
    table2: Any
    table3: Any
    robustness: Any
    curves: Any
    trials: Any
    stats: Optional[dict]
    generations: Any = None


def _trials(path: Path):
    pd = _pandas()
    rows = []
    with gzip.open(path, "rt") as f:
        for line in f:
            if line.strip():
                rows.append(json.loads(line))
    return pd.DataFrame(rows)


def _trial_generations(trials_dir: Path):
    pd = _pandas()
    frames = []
    for csv in sorted(trials_dir.glob("*/*/trial-*/generations.csv")):
        trial_dir = csv.parent
        frame = pd.read_csv(csv)
        frame.insert(0, "trial", int(trial_dir.name.split("-")[-1]))
        frame.insert(0, "scenario", trial_dir.parent.name)
        frame.insert(0, "algorithm", trial_dir.parent.parent.name)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True) if frames else None


def read_study(study_dir: PathLike) -> Study:
    """Reads a study: its ``report/`` (or the directory itself when it is a report, as
    ``docs/results/paper/``), and the trials' ``generations.csv`` when ``trials/`` is there.
    ``trials`` has one row per trial with its seed, best fitness and genome (a dict)."""
    pd = _pandas()
    root = Path(study_dir)
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such directory")
    report = root / "report" if (root / "report").is_dir() else root
    _need(report / "table2.csv")

    def csv(name):
        p = report / name
        return pd.read_csv(p) if p.exists() else None

    trials_path = report / "trials.jsonl.gz"
    stats_path = report / "stats.json"
    return Study(
        root=root,
        table2=csv("table2.csv"),
        table3=csv("table3.csv"),
        robustness=csv("robustness.csv"),
        curves=csv("curves.csv"),
        trials=_trials(trials_path) if trials_path.exists() else None,
        stats=json.loads(stats_path.read_text()) if stats_path.exists() else None,
        generations=_trial_generations(root / "trials") if (root / "trials").is_dir() else None,
    )
