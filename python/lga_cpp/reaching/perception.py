"""The perception of the reaching experiment (docs/design/reaching.md): the planar arm, the 48×48 renderer
and the visual-saliency reward, all in C++ (``lga_cpp._core``), plus the object sampler the
acceptance tests and the normaliser measurement share.
"""

from __future__ import annotations

import numpy as np

from .._core import (
    HAND_RADIUS,
    OBJECT_RADIUS,
    REACHING_REWARD_NORMALISER,
    SALIENCY_NORMALISER,
    SEGMENT_MARGIN,
    PlanarArm,
    SaliencyReward,
    SceneRenderer,
)

__all__ = [
    "HAND_RADIUS",
    "OBJECT_RADIUS",
    "REACHING_REWARD_NORMALISER",
    "SALIENCY_NORMALISER",
    "SEGMENT_MARGIN",
    "PlanarArm",
    "SaliencyReward",
    "SceneRenderer",
    "experiment_reward",
    "sample_objects",
]


def experiment_reward(params) -> SaliencyReward:
    """The saliency reward a reaching experiment computes, for its ``params`` (a ReachingParams or
    ReachingConfig): the scene drawn with its hand intensity, normalised by its C, blurred with its
    σ. The probes that score postures outside the loop use it, so that they see the run's reward."""
    return SaliencyReward(
        SceneRenderer(hand_intensity=params.hand_intensity),
        normaliser=params.reward_normaliser,
        sigma=params.saliency_sigma,
    )


def sample_objects(
    n: int,
    rng: np.random.Generator,
    r_min: float = 0.4,
    r_max: float = 0.9,
    angle_min: float = 0.0,
    angle_max: float = np.pi,
) -> np.ndarray:
    """n object positions uniform by area in the annulus sector r_min <= |o| <= r_max,
    angle_min <= angle <= angle_max (default: the upper half-annulus). Returns (n, 2)."""
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    if not (0.0 <= r_min < r_max) or not np.isfinite(r_max):
        raise ValueError(f"need 0 <= r_min < r_max (finite), got r_min={r_min}, r_max={r_max}")
    if not (angle_min < angle_max) or not np.isfinite(angle_max - angle_min):
        raise ValueError(f"need angle_min < angle_max, got angle_min={angle_min}, angle_max={angle_max}")
    # Uniform by area: r² uniform in [r_min², r_max²].
    r = np.sqrt(rng.uniform(r_min**2, r_max**2, size=n))
    a = rng.uniform(angle_min, angle_max, size=n)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])
