"""Type stubs of the extension module ``bha._bha`` (re-exported by ``bha``)."""

from os import PathLike
from typing import Any, Callable, Literal, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
MorphologyLike = Union["Morphology", str]
Profile = Literal["paper", "physical"]
Encoding = Literal["ga", "neat", "hyperneat"]
Path = Union[str, PathLike[str]]

class BhaError(Exception):
    """A run that cannot go on, or an internal defect (a Rust panic caught at the boundary)."""

class InterruptedRun(BhaError):
    """A run or study stopped by Ctrl-C (or a callback) after its last checkpoint."""

class Morphology:
    """A voxel morphology loaded from ``builtin:NAME``, a paper JSON file or a .vxa file."""

    def __init__(self, spec: str) -> None: ...
    @property
    def spec(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def shape(self) -> tuple[int, int, int]:
        """The lattice size (nx, ny, nz)."""
    @property
    def voxel_size_m(self) -> float:
        """Edge length of a voxel, in m."""
    @property
    def cell_count(self) -> int:
        """Number of lattice cells: the length of a flat phase-offset field."""
    @property
    def voxel_count(self) -> int: ...
    @property
    def cells(self) -> npt.NDArray[np.uint8]:
        """Material id of every cell, shape ``shape``, indexed [x, y, z] (0 empty)."""
    @property
    def active(self) -> npt.NDArray[np.bool_]:
        """Whether each cell acts (contractile material), shape ``shape``."""
    @property
    def acting_indices(self) -> npt.NDArray[np.uintp]:
        """Flat lattice indices of the acting cells, ascending."""
    @property
    def phase_offsets(self) -> Optional[FloatArray]:
        """A .vxa file's own phase offsets (flat), else None."""
    def index(self, x: int, y: int, z: int) -> int:
        """The flat lattice index of cell (x, y, z)."""

class Outcome:
    """The outcome of one simulation (the fields of ``bha-server simulate --format json``)."""

    @property
    def tip_dz_m(self) -> float: ...
    @property
    def tip_dz_voxels(self) -> float: ...
    @property
    def tip_start(self) -> tuple[float, float, float]: ...
    @property
    def tip_final(self) -> tuple[float, float, float]: ...
    @property
    def free_end_face_mean_dz_m(self) -> float: ...
    @property
    def trace(self) -> FloatArray:
        """One row per trace entry: step, t (s), x, y, z (m)."""
    @property
    def steps(self) -> int: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def t_end_s(self) -> float: ...
    @property
    def voxels(self) -> int: ...
    @property
    def bonds(self) -> int: ...
    @property
    def diverged(self) -> bool: ...
    @property
    def profile(self) -> str: ...
    @property
    def morphology(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...

class Problem:
    """A black-box fitness over a designer's encoding (maximise ``problem(x)``, or minimise
    ``problem.loss(x)``); evaluations are counted."""

    def __init__(
        self,
        morphologies: Union[MorphologyLike, Sequence[MorphologyLike]],
        encoding: Encoding = "ga",
        genome: Optional[str] = None,
        profile: Profile = "paper",
        acting_only: bool = False,
        threads: Optional[int] = None,
    ) -> None: ...
    def __call__(self, x: ArrayLike) -> float: ...
    def loss(self, x: ArrayLike) -> float: ...
    def batch(self, xs: ArrayLike) -> FloatArray: ...
    def batch_loss(self, xs: ArrayLike) -> FloatArray: ...
    def offsets(self, x: ArrayLike, index: int = 0) -> FloatArray: ...
    @property
    def dimension(self) -> int: ...
    @property
    def lower_bounds(self) -> FloatArray: ...
    @property
    def upper_bounds(self) -> FloatArray: ...
    @property
    def x0(self) -> FloatArray: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def failures(self) -> int: ...
    @property
    def best_fitness(self) -> Optional[float]: ...
    @property
    def best_x(self) -> Optional[FloatArray]: ...
    @property
    def encoding(self) -> str: ...

def load_morphology(spec: str) -> Morphology: ...
def builtin_names() -> list[str]: ...
def batch_lanes() -> int: ...
def simulate(morphology: MorphologyLike, offsets: ArrayLike, profile: Profile = "paper") -> Outcome: ...
@overload
def simulate_batch(
    morphology: MorphologyLike,
    offsets: ArrayLike,
    threads: Optional[int] = None,
    profile: Profile = "paper",
    return_failures: Literal[False] = False,
) -> FloatArray: ...
@overload
def simulate_batch(
    morphology: MorphologyLike,
    offsets: ArrayLike,
    threads: Optional[int] = None,
    profile: Profile = "paper",
    *,
    return_failures: Literal[True],
) -> tuple[FloatArray, list[Optional[str]]]: ...
def decode_best(run_dir: Path, morphology: MorphologyLike) -> FloatArray: ...
def decode_genome(genome: str, morphology: MorphologyLike, encoding: Encoding = "neat") -> FloatArray: ...
def evolve(
    morphology: Optional[Sequence[str]] = None,
    algorithm: Optional[str] = None,
    generations: Optional[int] = None,
    population: Optional[int] = None,
    seed: Optional[int] = None,
    profile: Optional[Profile] = None,
    out: Optional[Path] = None,
    resume: Optional[Path] = None,
    neat_config: Optional[Path] = None,
    neat_share: Optional[float] = None,
    sigma0: Optional[float] = None,
    ga_variant: Optional[Literal["standard", "authors"]] = None,
    threads: Optional[int] = None,
    callback: Optional[Callable[[dict[str, Any]], None]] = None,
) -> dict[str, Any]: ...
def experiment(
    spec: Path,
    out: Optional[Path] = None,
    resume: bool = False,
    quick: bool = False,
    only: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
    trials_in_flight: Optional[int] = None,
    callback: Optional[Callable[[dict[str, Any]], None]] = None,
) -> dict[str, Any]: ...
def _panic_for_test(message: str) -> None: ...
