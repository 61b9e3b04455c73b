"""lga_cpp: Latent Goal Analysis (Rolf & Asada, "Where do goals come from?").

A C++17 core with a scikit-learn style Python API: reward regressions from sufficient statistics,
the decomposition of a reward into goal- and self-detection, online LGA with goal babbling, and the
two experiments of the paper as command-line drivers (``lga recommend``, ``lga reach``).
"""

from __future__ import annotations

from . import _core
from ._core import GoalBabbling, LocalLinearMap, OnlineLGA
from .exceptions import NotFittedError, ParseError
from ._core import ObjectMotion, ReachingExperiment, ReachingParams  # reaching experiment (branch reach)

__version__ = _core.__version__

__all__ = [
    "GoalBabbling",
    "LocalLinearMap",
    "NotFittedError",
    "OnlineLGA",
    "ParseError",
    "__version__",
]
__all__ += ["ObjectMotion", "ReachingExperiment", "ReachingParams"]  # reaching experiment (branch reach)
