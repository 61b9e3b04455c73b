"""Diagnostics of a reaching run: where and why reaching fails (``lga reach-diagnose``).

Every probe works on the trials of a run directory (the ``--out`` of ``lga reach ...
--checkpoint-every K``) continued from their newest checkpoints, nothing written back
(:func:`continued_trials`), and returns data; a ``format_*`` function turns it into the text
``lga reach-diagnose`` prints.

* :mod:`.sectors`: hand contact, inverse error and fit residuals by object angle and radius;
* :mod:`.reward_gap`: the reward of the reach against the best hand-on-object posture;
* :mod:`.consistency`: g's inverse error against the learned f̂, and how far f̂ puts a true reach
  from the goal;
* :mod:`.previous_hand`: how the goal detection uses the previous hand position;
* :mod:`.compare`: a run against a reference, trial by trial (from the epoch records);
* :mod:`.plots`: the reward landscape, the goal map and the model counts.
"""

from .compare import compare_runs, format_compare, window_mean
from .consistency import format_latent_consistency, latent_consistency
from .plots import (
    LEARNERS,
    model_count_data,
    pick_contexts,
    plot_goal_map,
    plot_model_counts,
    plot_reward_landscape,
    reward_landscape,
)
from .previous_hand import previous_hand_gain
from .reward_gap import format_reward_gap, reward_gap
from .sectors import format_sector_diagnosis, plot_sectors, sector_diagnosis
from .trials import (
    ContinuedTrial,
    continue_trial,
    continued_trials,
    epoch_records,
    evenly_spaced,
    random_postures,
    trial_dirs,
)

__all__ = [
    "LEARNERS",
    "ContinuedTrial",
    "compare_runs",
    "continue_trial",
    "continued_trials",
    "epoch_records",
    "evenly_spaced",
    "format_compare",
    "format_latent_consistency",
    "format_reward_gap",
    "format_sector_diagnosis",
    "latent_consistency",
    "model_count_data",
    "pick_contexts",
    "plot_goal_map",
    "plot_model_counts",
    "plot_reward_landscape",
    "plot_sectors",
    "previous_hand_gain",
    "random_postures",
    "reward_gap",
    "reward_landscape",
    "sector_diagnosis",
    "trial_dirs",
    "window_mean",
]
