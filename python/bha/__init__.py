"""bha: biohybrid actuator design from Python.

A thin binding over the bha engine (the Rust crates bha-sim, bha-eval, bha-evo and bha-lab):
the voxel simulator, the designers' decoders, runs and studies, with the same bits as the
``bha-server`` command line.

    >>> import bha, numpy as np
    >>> m = bha.load_morphology("builtin:bender")
    >>> out = bha.simulate(m, np.zeros(m.cell_count))
    >>> out.tip_dz_voxels
    >>> fit = bha.simulate_batch(m, np.random.default_rng(0).uniform(0, 1, (64, m.cell_count)))

Arrays over a lattice are indexed ``[x, y, z]`` with the morphology's ``shape``; flat arrays are
in lattice order (z, y, x with x fastest), the order of the project's phase-offset files.
"""

from ._bha import (
    BhaError,
    InterruptedRun,
    Morphology,
    Outcome,
    Problem,
    __version__,
    batch_lanes,
    builtin_names,
    decode_best,
    decode_genome,
    evolve,
    experiment,
    load_morphology,
    simulate,
    simulate_batch,
)
from .results import Run, Study, read_generations, read_run, read_study

__all__ = [
    "BhaError",
    "InterruptedRun",
    "Morphology",
    "Outcome",
    "Problem",
    "Run",
    "Study",
    "__version__",
    "batch_lanes",
    "builtin_names",
    "decode_best",
    "decode_genome",
    "evolve",
    "experiment",
    "load_morphology",
    "read_generations",
    "read_run",
    "read_study",
    "simulate",
    "simulate_batch",
]
