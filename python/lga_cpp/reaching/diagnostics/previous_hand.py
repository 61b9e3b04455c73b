"""How the goal detection uses the previous hand position (part of ``lga reach-diagnose --sectors``).

The context is c = (o; x_{t−1}; ε). Near a context, ĥ(c) ≈ ĥ(c₀) + J_o Δo + J_x Δx_{t−1} with the
Jacobians J_o = ∂ĥ/∂o and J_x = ∂ĥ/∂x_{t−1} (2×2 each, by central differences). Written in the
object's own coordinates, x̂* ≈ D(o + A x_{t−1}) with A = J_o⁻¹ J_x: A = 0 is a goal that depends on
the object alone, and a negative diagonal is a goal pushed away from where the hand was
(docs/design/reaching.md §13).
"""

from __future__ import annotations

import numpy as np

__all__ = ["previous_hand_gain"]


def previous_hand_gain(experiment, contexts, step: float = 1e-4) -> dict:
    """ĥ's sensitivity to the previous hand position at ``contexts`` (N×(4 + noise_dims), rows of
    c = (o; x_{t−1}; ε)) of ``experiment`` (a ReachingExperiment between epochs). Returns
    ``ratio`` (the median over the contexts of ‖J_x‖ / ‖J_o‖, Frobenius norms) and ``gain`` (the
    mean of A = J_o⁻¹ J_x, as a 2×2 nested list; contexts where J_o is singular are left out, and
    ``gain`` is NaN when all are). ValueError for an empty or misshapen ``contexts`` or a
    non-positive ``step``."""
    C = np.asarray(contexts, dtype=np.float64)
    if C.ndim != 2 or C.shape[0] == 0 or C.shape[1] < 4:
        raise ValueError(f"contexts must be a non-empty N×(4 + noise_dims) array, got shape {C.shape}")
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be a finite number > 0, got {step}")

    def jacobian(c, first):  # ∂ĥ/∂c[first:first+2], central differences
        cols = []
        for j in (first, first + 1):
            up, down = c.copy(), c.copy()
            up[j] += step
            down[j] -= step
            cols.append((np.asarray(experiment.goal(up)) - np.asarray(experiment.goal(down))) / (2 * step))
        return np.array(cols).T

    ratios, gains = [], []
    for c in C:
        jo, jx = jacobian(c, 0), jacobian(c, 2)
        ratios.append(np.linalg.norm(jx) / max(np.linalg.norm(jo), np.finfo(float).tiny))
        if abs(np.linalg.det(jo)) > 1e-12:
            gains.append(np.linalg.solve(jo, jx))
    gain = np.mean(gains, axis=0) if gains else np.full((2, 2), np.nan)
    return {"ratio": float(np.median(ratios)), "gain": gain.tolist(), "contexts": int(C.shape[0])}
