"""Diagnostic figures of a reaching run (``lga reach-diagnose --plots``): why reaching misses where
it does.

* :func:`reward_landscape` / ``fig_reward_landscape_seed-S.png``: for chosen object positions, the
  best saliency reward over random postures whose hand falls in each cell of a grid over the
  image, with the object and the learned noise-free reach hand(g(ĥ(c))) marked — is the reward
  peaked at the object, and how much does the learned reach leave on the table?
* ``fig_goal_map_seed-S.png``: an epoch's objects o against the goal detection mapped back to the
  world by its best affine fit, L(ĥ(c)), and against the noise-free reach hand(g(ĥ(c))) — where
  the goal detection is distorted and where the reach falls short.
* ``fig_model_counts.png``: the number of local models of ĥ, f̂, ê_c, ê_a and g against epochs,
  mean and min–max band over trials.

The functions take an epoch record (``run_epoch()``'s dict) or a results dict.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..figures import _pyplot, _save
from ..metrics import _affine_fit, object_sectors
from .trials import epoch_records, random_postures

__all__ = [
    "LEARNERS",
    "model_count_data",
    "pick_contexts",
    "plot_goal_map",
    "plot_model_counts",
    "plot_reward_landscape",
    "reward_landscape",
]

LEARNERS = ("h", "f", "ec", "ea", "g")


def reward_landscape(
    objects,
    params,
    n_postures: int = 100_000,
    grid: int = 48,
    seed: int = 0,
    joint_limits=None,
) -> tuple[np.ndarray, np.ndarray]:
    """For each object position (K×2), the best reward over ``n_postures`` random postures (uniform in
    the joint limits, seeded) whose hand lies in each cell of a ``grid``×``grid`` partition of
    [−1, 1]²: returns (L, edges) with L of shape (K, grid, grid) — row i = y cell from the top, as in
    the image; NaN where no posture put its hand — and the cell edges. joint_limits: the run's
    (lower, upper), as in :func:`random_postures`. params: the run's ReachingParams or
    ReachingConfig (its reward: hand intensity, C, σ)."""
    from ..perception import experiment_reward

    objects = np.asarray(objects, dtype=float).reshape(-1, 2)
    if n_postures < 1 or grid < 2:
        raise ValueError(f"n_postures must be >= 1 and grid >= 2, got {n_postures} and {grid}")
    sal = experiment_reward(params)
    Q, H = random_postures(n_postures, seed, joint_limits)
    edges = np.linspace(-1.0, 1.0, grid + 1)
    col = np.clip(np.searchsorted(edges, H[:, 0], side="right") - 1, 0, grid - 1)
    row = np.clip(grid - np.searchsorted(edges, H[:, 1], side="right"), 0, grid - 1)
    cell = row * grid + col
    out = np.full((len(objects), grid * grid), -np.inf)
    for k, o in enumerate(objects):
        r = np.asarray(sal.rewards(Q, np.repeat(o[None], n_postures, axis=0)))
        np.maximum.at(out[k], cell, r)
    out[~np.isfinite(out)] = np.nan
    return out.reshape(len(objects), grid, grid), edges


def pick_contexts(record: dict, n_sectors: int = 6) -> list[int]:
    """Two samples of an epoch record to show: the worst-reached one (largest ‖hand(g(ĥ(c))) − o‖) in
    the sector of the object angle with the lowest hand contact, and the best-reached one in the
    sector with the highest."""
    o, hand = np.asarray(record["object"]), np.asarray(record["inverse_hand"])
    contact = np.asarray(record["hand_contact"], dtype=float)
    sector = object_sectors(o, n_sectors)
    rates = [contact[sector == k].mean() if np.any(sector == k) else np.nan for k in range(n_sectors)]
    miss = np.linalg.norm(hand - o, axis=1)
    worst_sector, best_sector = int(np.nanargmin(rates)), int(np.nanargmax(rates))
    i_worst = np.flatnonzero(sector == worst_sector)[np.argmax(miss[sector == worst_sector])]
    i_best = np.flatnonzero(sector == best_sector)[np.argmin(miss[sector == best_sector])]
    return [int(i_worst), int(i_best)]


def plot_reward_landscape(
    record: dict,
    path,
    params,
    samples: list | None = None,
    n_postures: int = 100_000,
    grid: int = 48,
    title: str = "",
    joint_limits=None,
) -> Path:
    """fig_reward_landscape.png for the given samples of an epoch record (default: pick_contexts)."""
    plt = _pyplot()
    idx = pick_contexts(record) if samples is None else [int(i) for i in samples]
    o = np.asarray(record["object"])[idx]
    reach = np.asarray(record["inverse_hand"])[idx]
    L, edges = reward_landscape(o, params, n_postures, grid, joint_limits=joint_limits)
    fig, axes = plt.subplots(1, len(idx), figsize=(5.2 * len(idx), 4.6), constrained_layout=True, squeeze=False)
    for ax, land, ok, rk, i in zip(axes[0], L, o, reach, idx):
        im = ax.imshow(
            land, extent=(-1, 1, -1, 1), origin="upper", cmap="viridis", vmin=np.nanmin(L), vmax=np.nanmax(L)
        )
        ax.add_patch(plt.Circle(ok, 0.1, fill=False, color="w", lw=1.5, label="object"))
        r_best = np.unravel_index(np.nanargmax(land), land.shape)
        cx = 0.5 * (edges[r_best[1]] + edges[r_best[1] + 1])
        cy = 0.5 * (edges[grid - 1 - r_best[0]] + edges[grid - r_best[0]])
        ax.plot([cx], [cy], "w+", ms=12, mew=2, label=f"best cell ({np.nanmax(land):.3f})")
        ax.plot([rk[0]], [rk[1]], "rx", ms=10, mew=2, label="learned reach hand(g(ĥ(c)))")
        ax.plot([0], [0], "ko", ms=4)
        angle = np.degrees(np.arctan2(ok[1], ok[0]))
        ax.set_title(f"sample {i}: object at {angle:.0f}°, |o| = {np.hypot(*ok):.2f}")
        ax.set_xlabel("hand x")
        ax.set_ylabel("hand y")
        ax.legend(loc="lower left", fontsize=7, facecolor="0.35", labelcolor="w", framealpha=0.85)
        fig.colorbar(im, ax=ax, shrink=0.8, label="best reward with the hand in the cell")
    return _save(fig, path, title)


def plot_goal_map(record: dict, path, every: int = 5, title: str = "") -> Path:
    """fig_goal_map.png: o → L(ĥ(c)) (goal detection, best affine fit back to the world) and
    o → hand(g(ĥ(c))) (noise-free reach), every ``every``-th sample of the epoch record."""
    plt = _pyplot()
    o = np.asarray(record["object"])
    goal = np.asarray(record["goal"])
    R, _ = _affine_fit(goal, o)  # R = o − L(ĥ(c)) (centred fit)
    goal_world = o - R
    reach = np.asarray(record["inverse_hand"])
    contact = np.asarray(record["hand_contact"], dtype=bool)
    sel = np.arange(0, len(o), max(1, int(every)))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    th = np.linspace(0, np.pi, 100)
    for ax, target, name in (
        (axes[0], goal_world, "goal detection L(ĥ(c))"),
        (axes[1], reach, "noise-free reach hand(g(ĥ(c)))"),
    ):
        for r0 in (0.4, 0.9):
            ax.plot(r0 * np.cos(th), r0 * np.sin(th), color="0.7", lw=0.8)
        for ok, tk, hit in zip(o[sel], target[sel], contact[sel]):
            ax.annotate("", xy=tk, xytext=ok, arrowprops=dict(arrowstyle="->", lw=0.6, color="C2" if hit else "C3"))
        ax.plot(o[sel, 0], o[sel, 1], "k.", ms=2, label="object o")
        ax.plot([], [], color="C2", label="hand contact")
        ax.plot([], [], color="C3", label="no hand contact")
        err = np.linalg.norm(target - o, axis=1)
        ax.set_title(f"o → {name}; mean |error| {err.mean():.3f}")
        ax.set_aspect("equal")
        ax.set_xlim(-1.0, 1.0)
        ax.set_ylim(-0.15, 1.0)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=7)
    return _save(fig, path, title)


def plot_model_counts(data: dict, path) -> Path:
    """fig_model_counts.png: local models per learner against epochs (mean, min–max band)."""
    plt = _pyplot()
    trials = data["trials"]
    fig, ax = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
    n = min(len(t["epochs"]) for t in trials)
    x = np.array([e["epoch"] for e in trials[0]["epochs"][:n]])
    for k, name in enumerate(LEARNERS):
        Y = np.array([[e["models"][name] for e in t["epochs"][:n]] for t in trials], dtype=float)
        label = {"h": "ĥ", "f": "f̂", "ec": "ê_c", "ea": "ê_a", "g": "g"}[name]
        ax.plot(x, Y.mean(axis=0), color=f"C{k}", label=label)
        if len(trials) > 1:
            ax.fill_between(x, Y.min(axis=0), Y.max(axis=0), color=f"C{k}", alpha=0.2, lw=0)
    ax.set_yscale("log")
    ax.set_xlabel(f"epoch ({data['config']['epoch_samples']:,} samples)")
    ax.set_ylabel("local models")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"model counts, {len(trials)} trial(s): mean and min–max band")
    return _save(fig, path)


def model_count_data(run_dirs, epoch_samples: int) -> dict:
    """What :func:`plot_model_counts` needs of run directories: every trial's epoch records
    (:func:`epoch_records`: results.json, else the newest checkpoints), in the order of the
    directories, and the samples per epoch."""
    trials = [{"seed": s, "epochs": e} for d in run_dirs for s, e in epoch_records(d).items()]
    return {"config": {"epoch_samples": int(epoch_samples)}, "trials": trials}
