"""The reaching experiment (paper Sec. V): evaluation metrics, checkpoints, figures.

The closed loop itself is the C++ class ``lga_cpp.ReachingExperiment``; the driver is
``lga_cpp.experiments.reaching`` (``lga reach``).
"""

from .checkpoint import CheckpointError, latest_checkpoint, read_checkpoint, save_rotating, write_checkpoint
from .metrics import EPOCH_KEYS, epoch_metrics, linear_fit_nrmse, pc1_nrmse

__all__ = [
    "CheckpointError",
    "latest_checkpoint",
    "read_checkpoint",
    "save_rotating",
    "write_checkpoint",
    "EPOCH_KEYS",
    "epoch_metrics",
    "linear_fit_nrmse",
    "pc1_nrmse",
]
