"""Certified interval analysis of Gough–Stewart (6-UPS) parallel robots (type stubs)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: Class code of inner boxes (proved inside the set; det J > 0 for a singularity paving).
INNER: int
#: Class code of outer boxes (proved outside; det J < 0 for a singularity paving).
OUTER: int
#: Class code of boundary boxes (undecided at width <= eps; they cover det J = 0).
BOUNDARY: int
#: Class code of pending boxes (undecided, left when a budget ran out).
PENDING: int
#: Class names by code: ``("inner", "outer", "boundary", "pending")``.
CLASS_NAMES: Tuple[str, str, str, str]
#: Version of the JSON documents.
SCHEMA_VERSION: int

Interval = Tuple[float, float]
RegionTuple = Tuple[Interval, Interval, Interval]
#: ``None`` (default region), three ``(lo, hi)`` pairs (mm), a (3, 2) array, or a CLI string
#: ``"x0:x1,y0:y1,z0:z1"``.
RegionLike = Union[None, str, Sequence[Sequence[float]], npt.ArrayLike]
Point = Tuple[float, float, float]

class Robot:
    """A validated six-leg Gough–Stewart robot."""

    @staticmethod
    def table4() -> Robot:
        """The embedded Table IV robot of the paper."""
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Robot:
        """Reads and validates a robot file (TOML); ``ValueError`` when invalid."""
    @staticmethod
    def from_toml(text: str) -> Robot:
        """Parses and validates robot TOML text; ``ValueError`` when invalid."""
    @property
    def name(self) -> str:
        """The robot's name."""
    @property
    def legs(self) -> List[Dict[str, Tuple[float, ...]]]:
        """Six dicts with ``base`` (a_i), ``platform`` (b_i), ``stroke`` (rho_min, rho_max), mm."""
    @property
    def max_ball_bound(self) -> float:
        """Upper bound on any MSFS radius: ``min_i (rho_max - rho_min) / 2`` (mm)."""
    def to_json(self) -> str:
        """The robot as JSON text, as in the result files."""
    def __eq__(self, other: object) -> bool: ...

class Orientation:
    """A platform orientation: a rotation matrix enclosed by intervals."""

    @staticmethod
    def identity() -> Orientation:
        """``Q = I``."""
    @staticmethod
    def euler(phi: float, theta: float, psi: float, convention: str = "zyx") -> Orientation:
        """Euler angles in degrees: ``Q = Rz(psi)·Ry(theta)·Rx(phi)``."""
    @staticmethod
    def matrix(m: npt.ArrayLike) -> Orientation:
        """A row-major 3x3 rotation matrix (orthonormal within 1e-9, det +1), taken as exact."""
    @staticmethod
    def quaternion(w: float, x: float, y: float, z: float) -> Orientation:
        """A quaternion ``w + xi + yj + zk``, normalised in interval arithmetic."""
    @property
    def label(self) -> str:
        """How the orientation was given, e.g. ``euler zyx (phi=10, theta=5, psi=0) deg``."""
    @property
    def rotation(self) -> npt.NDArray[np.float64]:
        """The midpoint matrix, (3, 3) float64."""
    @property
    def enclosure(self) -> npt.NDArray[np.float64]:
        """The interval enclosure of Q, (3, 3, 2) float64: lower and upper bounds."""

class OrientationSet:
    """A set of platform orientations (angles in degrees)."""

    @staticmethod
    def euler_range(
        phi: Tuple[float, float], theta: Tuple[float, float], psi: Tuple[float, float]
    ) -> OrientationSet:
        """Every ``Rz(psi)·Ry(theta)·Rx(phi)`` with the angles in their ``(lo, hi)`` ranges."""
    @staticmethod
    def tilt_torsion(alpha: float, torsion: Tuple[float, float] = (0.0, 0.0)) -> OrientationSet:
        """Every ``Rz(a)·Ry(t)·Rz(s − a)``: a in [0, 360), t in [0, alpha], s in ``torsion``."""
    @property
    def kind(self) -> str:
        """``"euler-range"`` or ``"tilt-torsion"``."""
    @property
    def label(self) -> str:
        """E.g. ``euler-range zyx (phi=-5:5, theta=-5:5, psi=0:0) deg``."""
    @property
    def is_degenerate(self) -> bool:
        """The set holds one rotation only."""
    def to_dict(self) -> Dict[str, Any]:
        """The JSON form of the CLI's ``orientation_set`` key."""
    def __eq__(self, other: object) -> bool: ...

class Paving:
    """A paving: boxes, their classes and the run's summary."""

    @property
    def boxes(self) -> npt.NDArray[np.float64]:
        """(N, 6) float64, read-only: ``[x0, x1, y0, y1, z0, z1]`` (mm)."""
    @property
    def classes(self) -> npt.NDArray[np.uint8]:
        """(N,) uint8, read-only: class codes (``INNER`` 0, ``OUTER`` 1, ``BOUNDARY`` 2, ``PENDING`` 3)."""
    @property
    def depths(self) -> npt.NDArray[np.uint32]:
        """(N,) uint32, read-only: bisection depths."""
    @property
    def volume(self) -> Tuple[float, float]:
        """Certified bracket ``(vol(inner), vol(inner ∪ boundary ∪ pending))`` in mm³."""
    @property
    def counts(self) -> Dict[str, int]:
        """Box counts by class name: ``inner``, ``outer``, ``boundary``, ``pending``."""
    @property
    def command(self) -> str:
        """``"workspace"`` or ``"singularity"``."""
    @property
    def method(self) -> str:
        """The enclosure method."""
    @property
    def order(self) -> str:
        """``"bfs"`` or ``"dfs"``."""
    @property
    def eps(self) -> float:
        """The stop width (mm)."""
    @property
    def region(self) -> RegionTuple:
        """The paved region (mm)."""
    @property
    def region_is_default(self) -> bool:
        """Whether the region is the default one."""
    @property
    def region_default(self) -> Optional[str]:
        """``"upper component"`` or ``"whole workspace"`` (the upper component is empty);
        ``None`` for a given region."""
    @property
    def converged(self) -> bool:
        """No box is pending."""
    @property
    def note(self) -> Optional[str]:
        """Why the paving is degenerate (det J ≡ 0: the region is one boundary box), else ``None``."""
    @property
    def processed(self) -> int:
        """Boxes separated."""
    @property
    def threads(self) -> int:
        """Worker threads that ran."""
    @property
    def elapsed_s(self) -> float:
        """Wall time (s)."""
    @property
    def robot(self) -> Robot:
        """The robot."""
    @property
    def orientation(self) -> Orientation:
        """The orientation (for a set: the enclosure of the whole set)."""
    @property
    def orientation_set(self) -> Optional[OrientationSet]:
        """The orientation set, ``None`` for one orientation."""
    @property
    def mode(self) -> Optional[str]:
        """``"total"`` or ``"inclusive"`` for a workspace over a set, else ``None``."""
    def to_json(self) -> str:
        """The JSON document of the CLI's ``--output FILE``."""
    def to_dict(self) -> Dict[str, Any]:
        """``json.loads(self.to_json())``."""
    def plot_slice(
        self,
        z: float,
        ax: Any = None,
        classes: Optional[Sequence[str]] = None,
        colors: Optional[Dict[str, Any]] = None,
        title: Optional[str] = None,
    ) -> Any:
        """Draws the boxes meeting the plane at height ``z`` with matplotlib; returns the Axes."""
    def __len__(self) -> int: ...

class MsfsResult:
    """A maximal singularity-free sphere result."""

    @property
    def method(self) -> str:
        """``"certified"`` or ``"paper"``."""
    @property
    def feasible(self) -> bool:
        """Some centre of the region admits a ball."""
    @property
    def center(self) -> Optional[Point]:
        """The centre (mm), ``None`` when no centre is feasible."""
    @property
    def radius(self) -> Optional[Tuple[float, Optional[float]]]:
        """``(lo, hi)`` (mm); ``hi`` is ``None`` for the paper's method."""
    @property
    def radius_upper_bound(self) -> Optional[float]:
        """Certified method: a proved upper bound, also when no centre is feasible."""
    @property
    def reason(self) -> Optional[str]:
        """Why no centre is feasible, else ``None``."""
    @property
    def converged(self) -> bool:
        """The bracket is within ``tol`` or no centre is feasible (paper's method: always)."""
    @property
    def active(self) -> List[str]:
        """The touching constraints, e.g. ``"leg 3 at rho_max"``, ``"singularity"``."""
    @property
    def touching_points(self) -> List[Point]:
        """Touching points of ``active`` (same order), mm."""
    @property
    def tol(self) -> Optional[float]:
        """Certified method's ``tol`` (mm)."""
    @property
    def eps(self) -> Optional[float]:
        """Paper's method's Alg. A stop width (mm)."""
    @property
    def center_in_workspace(self) -> Optional[bool]:
        """Paper's method: the centre is proved inside the workspace (``None``: undecided)."""
    @property
    def singular_relevant(self) -> Optional[bool]:
        """Certified method: det J = 0 meets the workspace near the region."""
    @property
    def region(self) -> RegionTuple:
        """The centre region (mm)."""
    @property
    def region_is_default(self) -> bool:
        """Whether the region is the default one."""
    @property
    def region_default(self) -> Optional[str]:
        """``"upper component"`` or ``"whole workspace"`` (the upper component is empty);
        ``None`` for a given region."""
    @property
    def ball_in_region(self) -> bool:
        """The ball had to lie in the region."""
    @property
    def threads(self) -> int:
        """Worker threads."""
    @property
    def elapsed_s(self) -> float:
        """Wall time (s)."""
    @property
    def robot(self) -> Robot:
        """The robot."""
    def to_json(self) -> str:
        """The JSON document of ``gough msfs --output FILE``."""
    def to_dict(self) -> Dict[str, Any]:
        """``json.loads(self.to_json())``."""

def workspace(
    robot: Optional[Robot] = None,
    orientation: Optional[Orientation] = None,
    region: RegionLike = None,
    eps: float = 2.0,
    threads: int = 0,
    method: str = "contract",
    order: str = "bfs",
    max_boxes: Optional[int] = 10_000_000,
    time_limit: Optional[float] = None,
    include_outer: bool = False,
    orientation_set: Optional[OrientationSet] = None,
    mode: Optional[str] = None,
    split_levels: Optional[int] = None,
) -> Paving:
    """Paves the constant-orientation workspace over a region, or with ``orientation_set``
    the total (``mode="total"``, default) or inclusive orientation workspace (Ctrl-C
    interrupts). ``split_levels`` (1 to 4): bisections of an undecided box before its pieces
    are separated (default: 2, or 1 for ``method="plain"`` and robots with joint limits)."""

def singularity(
    robot: Optional[Robot] = None,
    orientation: Optional[Orientation] = None,
    region: RegionLike = None,
    eps: float = 2.0,
    threads: int = 0,
    method: str = "bernstein",
    order: str = "bfs",
    max_boxes: Optional[int] = 10_000_000,
    time_limit: Optional[float] = None,
    include_outer: bool = False,
    orientation_set: Optional[OrientationSet] = None,
    split_levels: Optional[int] = None,
) -> Paving:
    """Paves the sign of det J over a region (over box × set with ``orientation_set``);
    boundary boxes cover det J = 0 (Ctrl-C interrupts). ``split_levels`` as in
    ``workspace`` (default 2)."""

def msfs(
    robot: Optional[Robot] = None,
    orientation: Optional[Orientation] = None,
    region: RegionLike = None,
    tol: float = 1e-6,
    method: str = "certified",
    eps: float = 2.0,
    guess: RegionLike = None,
    det_method: str = "bernstein",
    ball_in_region: bool = False,
    max_boxes: Optional[int] = None,
    threads: int = 0,
    time_limit: Optional[float] = None,
    orientation_set: Optional[OrientationSet] = None,
) -> MsfsResult:
    """The maximal singularity-free sphere (for every orientation of ``orientation_set`` at
    once when given); the certified search is interruptible (Ctrl-C)."""

def orientation_workspace(
    at: Tuple[float, float, float],
    robot: Optional[Robot] = None,
    shape: str = "box",
    psi: Optional[float] = None,
    torsion: Optional[Tuple[float, float]] = None,
    tol: float = 1e-6,
    cap: Optional[float] = None,
    max_boxes: Optional[int] = None,
    time_limit: Optional[float] = None,
) -> Dict[str, Any]:
    """The certified orientation workspace at a point (the JSON of ``gough orientation``)."""

def design_optimize(
    path: str,
    tol: float = 1e-3,
    abs_tol: float = 0.0,
    max_boxes: Optional[int] = None,
    time_limit: Optional[float] = None,
    threads: int = 0,
) -> Dict[str, Any]:
    """The certified best member of a design family (``gough design optimize``): ``objective``
    ``{"lo", "hi"}``, ``design``, ``robot`` (a :class:`Robot`), ``converged``, ``stop``,
    ``nominal``, ``evaluated``, ``nodes``, ``elapsed_s``."""

def design_map(
    path: str,
    vary: List[str],
    steps: List[int],
    tol: float = 1e-3,
    threads: int = 0,
) -> Dict[str, Any]:
    """The certified objective on a grid of one or two parameters (``gough design map``):
    ``vary``, ``axes``, ``points`` (``{"values", "lo", "hi", "converged"}``), ``best``,
    ``others``, ``elapsed_s``."""

def default_region(
    robot: Optional[Robot] = None, orientation: Optional[Orientation] = None
) -> RegionTuple:
    """The default region: a box proved to contain the upper workspace component, or the
    whole workspace when that component is empty (mm)."""

def plot_slice(
    paving: Paving,
    z: float,
    ax: Any = None,
    classes: Optional[Sequence[str]] = None,
    colors: Optional[Dict[str, Any]] = None,
    title: Optional[str] = None,
) -> Any:
    """Draws the boxes of ``paving`` meeting the plane at height ``z``; returns the Axes."""
