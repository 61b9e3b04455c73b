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
from .r6b import R6BBatch, R6BReader, n_features, read_r6b
from .saliency import PlanarArm, SaliencyReward, SceneRenderer, sample_objects

__version__ = _core.__version__

__all__ = [
    "GoalBabbling",
    "LocalLinearMap",
    "NotFittedError",
    "OnlineLGA",
    "ParseError",
    "PlanarArm",
    "R6BBatch",
    "R6BReader",
    "SaliencyReward",
    "SceneRenderer",
    "__version__",
    "n_features",
    "read_r6b",
    "sample_objects",
]
__all__ += ["ObjectMotion", "ReachingExperiment", "ReachingParams"]  # reaching experiment (branch reach)
