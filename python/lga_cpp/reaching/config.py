"""The parameters of the reaching experiment (paper Sec. V): ``ReachingConfig`` with the paper's
values as defaults, and its conversion to the C++ ``lga_cpp.ReachingParams``."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .. import _core
from .._core import REACHING_REWARD_NORMALISER as _REWARD_NORMALISER
from .._core import REACHING_SIGMA_DELTA_RATIO as _SIGMA_DELTA_RATIO
from .._core import GoalBabbling as _GoalBabbling

__all__ = ["ADDED_FIELDS", "ReachingConfig", "config_key", "make_params", "with_added_fields"]


@dataclass
class ReachingConfig:
    """Every parameter of the reaching experiment. Defaults: the paper's values (Sec. V) or, where
    the paper leaves a choice open or contains a typo, the design's (docs/design/reaching.md).

    The C++ loop takes the same names (``lga_cpp.ReachingParams``); ``samples`` and ``trials`` are
    the driver's. The paper ran 5 trials x 10**6 samples.
    """

    samples: int = 1_000_000  # samples per trial (paper 10**6)
    trials: int = 5  # independent trials (paper 5)
    # world: object on a continuous path in the region -90° ... 90°, 0.4 ... 0.9 in front of the arm,
    # whose long axis is top-down (docs/design/reaching.md §1)
    object_r_min: float = 0.4
    object_r_max: float = 0.9
    object_angle_min: float = -math.pi / 2
    object_angle_max: float = math.pi / 2
    object_speed: float = 0.02
    noise_dims: int = 2  # ε ∈ R² in c = (o; x_{t−1}; ε)
    noise_std: float = 0.5  # ε_i ~ N(0, 0.5²) (paper's "N(0.5, 0)" read as intended)
    # reward
    reward_normaliser: float = _REWARD_NORMALISER  # C of this scene (docs/design/reaching.md §3)
    saliency_sigma: float = 10.0  # σ of the visual field [px]
    # online LGA (paper values)
    latent_dim: int = 2  # n
    eta_d: float = 0.015
    eta_c: float = 0.005
    epsilon: float = 0.05
    radius_h: float = 2.0
    radius_f: float = 0.25
    radius_ec: float = 0.5
    radius_ea: float = 0.5
    init_sd: float = 0.01
    cutoff: float = 3.0
    # goal babbling (paper values: η 0.02, radius 0.15 latent, σ 0.15; docs/design/reaching.md §6, §14)
    gb_eta: float = 0.02
    gb_radius: float = _GoalBabbling.PAPER_RADIUS
    gb_sigma: float = 0.15
    gb_sigma_delta_ratio: float = _SIGMA_DELTA_RATIO  # σ_Δ/σ = 10: fast-changing noise (docs/design/reaching.md §14)
    home_q1: float = -math.pi / 4  # a_home with its hand at the region's middle, 0°
    home_q2: float = math.pi / 4
    home_q3: float = math.pi / 4
    home_probability: float = 0.0
    home_interval: int = 25
    # epochs and consolidation (paper: every 1,000 samples replay the last 10,000 ten times)
    epoch_samples: int = 1000
    consolidation: bool = True
    replay_size: int = 10_000
    replay_passes: int = 10
    gb_replay_passes: int = 0  # consolidate g as well (0 = off, the paper's; docs/design/reaching.md §6)
    # arm and object motion (docs/design/reaching.md §1, §10)
    distal_limit: float = 3 * math.pi / 4  # q2, q3 in [-distal_limit, distal_limit]
    object_angle_exponent: float = 0.5  # γ of the target angle: 1 uniform, < 1 favours the region's ends
    # camera image (docs/design/reaching.md §2)
    hand_intensity: float = 1.0  # the hand disk's intensity (the segments': 0.5)

    @property
    def n_epochs(self) -> int:
        return self.samples // self.epoch_samples

    def validate(self) -> None:
        if not isinstance(self.samples, (int, np.integer)) or self.samples <= 0:
            raise ValueError(f"samples must be a positive integer, got {self.samples!r}")
        if not isinstance(self.trials, (int, np.integer)) or self.trials <= 0:
            raise ValueError(f"trials must be a positive integer, got {self.trials!r}")
        if self.epoch_samples <= 0:
            raise ValueError(f"epoch_samples must be >= 1, got {self.epoch_samples}")
        if self.samples < self.epoch_samples:
            raise ValueError(
                f"samples ({self.samples}) must be at least one epoch (epoch_samples = {self.epoch_samples})"
            )
        make_params(self).validate()  # the C++ checks, naming the field


def make_params(config: ReachingConfig):
    """The lga_cpp.ReachingParams of a config (every field of the C++ struct, by name)."""
    p = _core.ReachingParams()
    for name in _core.ReachingParams.field_names:
        setattr(p, name, getattr(config, name))
    return p


# Fields added to ReachingConfig after the first results.json / checkpoint format, with the value
# every run of an older version used (a field is only ever added with the old behaviour as its
# default): a results.json or checkpoint that lacks one is read with it.
ADDED_FIELDS = {
    "gb_replay_passes": 0,
    "distal_limit": math.pi / 2,
    "object_angle_exponent": 1.0,
    "hand_intensity": 0.5,
}


def with_added_fields(config_dict: dict) -> dict:
    """``config_dict`` of a results.json or checkpoint, with the fields it predates filled in."""
    return {**ADDED_FIELDS, **config_dict}


def config_key(config: ReachingConfig) -> dict:
    """The fields a trial depends on (what a checkpoint must match to be resumed)."""
    d = asdict(config)
    d.pop("trials", None)  # a trial does not depend on how many others run
    d.pop("samples", None)  # a checkpointed run may be extended to more samples with --resume
    return d
