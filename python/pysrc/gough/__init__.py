"""Certified interval analysis of Gough–Stewart (6-UPS) parallel robots.

Workspace paving, det J = 0 (singularity) paving and the maximal singularity-free sphere
(MSFS), with proofs: every inner box is proved inside, every outer box proved outside, every
certified radius comes with a proved bracket ``(lo, hi)``.

>>> import gough
>>> s = gough.msfs(gough.Robot.table4(), gough.Orientation.identity())
>>> s.radius  # doctest: +SKIP
(24.99985261..., 24.99985360...)

Class codes of ``Paving.classes``: ``INNER`` 0, ``OUTER`` 1, ``BOUNDARY`` 2, ``PENDING`` 3
(``CLASS_NAMES[code]`` is the name used in the JSON files). For a singularity paving, inner
means det J > 0, outer det J < 0 and boundary boxes cover det J = 0.
"""

from ._gough import (
    BOUNDARY,
    CLASS_NAMES,
    INNER,
    OUTER,
    PENDING,
    SCHEMA_VERSION,
    MsfsResult,
    Orientation,
    OrientationSet,
    Paving,
    Robot,
    __version__,
    default_region,
    design_map,
    design_optimize,
    msfs,
    orientation_workspace,
    singularity,
    workspace,
)
from ._plot import plot_slice

__all__ = [
    "BOUNDARY",
    "CLASS_NAMES",
    "INNER",
    "OUTER",
    "PENDING",
    "SCHEMA_VERSION",
    "MsfsResult",
    "Orientation",
    "OrientationSet",
    "Paving",
    "Robot",
    "__version__",
    "default_region",
    "design_map",
    "design_optimize",
    "msfs",
    "orientation_workspace",
    "plot_slice",
    "singularity",
    "workspace",
]
