"""lga_cpp: Latent Goal Analysis (Rolf & Asada, "Where do goals come from?").

A C++17 core with a scikit-learn style Python API: reward regressions from sufficient statistics,
the decomposition of a reward into goal- and self-detection, online LGA with goal babbling, and the
two experiments of the paper as command-line drivers (``lga recommend``, ``lga reach``).
"""

from __future__ import annotations

from . import _core
from ._core import (
    REACHING_SIGMA_DELTA_RATIO,
    GoalBabbling,
    LocalLinearMap,
    ObjectMotion,
    OnlineLGA,
    ReachingExperiment,
    ReachingParams,
)
from .exceptions import NotFittedError, ParseError
from .lga import GoalSpaceProblem, LatentGoalAnalysis, solve_goal_space_lbfgs, solve_goal_space_paper
from .reaching.perception import REACHING_REWARD_NORMALISER, PlanarArm, SaliencyReward, SceneRenderer, sample_objects
from .recommend import ClickLog, RecommenderMethods, model_recommend, model_recommend_many, nctr
from .recommend.r6b import R6BBatch, R6BReader, n_features, read_r6b
from .recommend.simulator import SimulatorConfig, SimulatorTruth, simulate_r6b
from .regression import (
    BilinearRewardRegressor,
    QuadraticRewardRegressor,
    RewardStatistics,
    numerical_rank,
    solve_min_norm,
)

__version__ = _core.__version__

# Every public name imported above is exported; the import lines are the one list to edit.
__all__ = sorted(
    name
    for name, obj in list(globals().items())
    if not name.startswith("_") and name != "annotations" and type(obj).__name__ != "module"
) + ["__version__"]
