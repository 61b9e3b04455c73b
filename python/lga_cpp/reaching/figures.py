"""Figures of the reaching experiment (paper Fig. 5), matplotlib with the Agg backend.

* ``fig5_curves.png``: (b) self-detection NRMSE (x̂ → hand, and its PC1 → top-down coordinate),
  (c) goal-detection NRMSE (x̂* → object, and PC1), (d) hand- and arm-contact rates of the
  noise-free inverse model g(ĥ(c)), the hand contact of the worst object sector and the share of
  clipped actions; mean over trials with the min–max band, against epochs. A curve whose metric
  the results' version did not record is left out.
* ``fig5_arm_{early,middle,late}.png`` (Fig. 5a): the arm in the noise-free posture g(ĥ(c)) for the
  last context of that epoch with the object, the rendered camera image, and the smoothed saliency
  map whose maximum is the reward (its argmax marked); the object path of the epoch and where the
  inverse model put the hand for it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_curves", "plot_arm_snapshots"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, title: str = "", dpi: int = 110) -> Path:
    """Give ``fig`` its title (if any), write it to ``path`` and close it."""
    if title:
        fig.suptitle(title)
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    _pyplot().close(fig)
    return path


def _series(trials: list, key: str) -> tuple[np.ndarray, np.ndarray]:
    n = min(len(t["epochs"]) for t in trials)
    x = np.array([e["epoch"] for e in trials[0]["epochs"][:n]])
    Y = np.array([[e[key] for e in t["epochs"][:n]] for t in trials], dtype=float)
    return x, Y


def plot_curves(data: dict, path) -> Path:
    plt = _pyplot()
    trials = data["trials"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    panels = [
        ("(b) self-detection", [("self_nrmse", "x̂ → hand x", "C0"), ("self_pc1_nrmse", "PC1(x̂) → top-down y", "C1")]),
        (
            "(c) goal-detection",
            [("goal_nrmse", "x̂* → object o", "C0"), ("goal_pc1_nrmse", "PC1(x̂*) → top-down y", "C1")],
        ),
        (
            "(d) reaching via g(ĥ(c))",
            [
                ("hand_contact", "hand contact", "C2"),
                ("hand_contact_sector_min", "hand contact, worst sector", "C4"),
                ("arm_contact", "arm contact", "C3"),
                ("clipped_share", "clipped actions", "C7"),
            ],
        ),
    ]
    for ax, (title, lines) in zip(axes, panels):
        for key, label, colour in lines:
            if any(key not in t["epochs"][0] for t in trials):
                continue
            x, Y = _series(trials, key)
            mean = np.nanmean(Y, axis=0)
            ax.plot(x, mean, color=colour, label=label, lw=1.5)
            if Y.shape[0] > 1:
                ax.fill_between(x, np.nanmin(Y, axis=0), np.nanmax(Y, axis=0), color=colour, alpha=0.2, lw=0)
        ax.set_title(title)
        ax.set_xlabel(f"epoch ({data['config']['epoch_samples']:,} samples)")
        ax.set_ylim(0, 1.05 if "reaching" in title else max(1.05, ax.get_ylim()[1]))
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[0].set_ylabel("NRMSE")
    axes[2].set_ylabel("rate")
    return _save(fig, path, f"LGA reaching: {len(trials)} trial(s), mean and min–max band")


def plot_arm_snapshots(data: dict, out, config=None) -> dict:
    """One picture per stored snapshot (early/middle/late) of the first trial."""
    from .. import _core
    from .config import ReachingConfig, make_params, with_added_fields

    plt = _pyplot()
    if config is None:
        config = ReachingConfig(**with_added_fields(data["config"]))
    exp = _core.ReachingExperiment(make_params(config), 0)  # for rendering only (stateless scene())
    trial = data["trials"][0]
    epochs = {e["epoch"]: e for e in trial["epochs"]}
    paths = {}
    for name in ("early", "middle", "late"):
        snap = trial.get("snapshots", {}).get(name)
        if snap is None:
            continue
        q = np.array(snap["inverse_action"])
        o = np.array(snap["object"])
        scene = exp.scene(q, o)
        J = exp.joints(q)
        m = epochs.get(snap["epoch"], {})
        fig, axes = plt.subplots(1, 3, figsize=(12, 4), constrained_layout=True)
        ax = axes[0]
        ax.add_patch(plt.Circle(o, 0.1, color="tab:red", alpha=0.8, label="object"))
        objs = np.array(snap.get("objects", []))
        hands = np.array(snap.get("inverse_hands", []))
        if len(objs):
            ax.plot(objs[:, 0], objs[:, 1], ".", color="tab:red", ms=3, alpha=0.4, label="objects this epoch")
        if len(hands):
            ax.plot(hands[:, 0], hands[:, 1], "x", color="tab:blue", ms=3, alpha=0.5, label="hand of g(ĥ(c))")
            for a, b in zip(objs, hands):
                ax.plot([a[0], b[0]], [a[1], b[1]], color="gray", lw=0.4, alpha=0.4)
        ax.plot(J[:, 0], J[:, 1], "-o", color="k", lw=2.5, ms=4)
        ax.add_patch(plt.Circle(J[-1], 2.5 / 24, color="k", alpha=0.6))
        ax.set_xlim(-1, 1)
        ax.set_ylim(-1, 1)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=7)
        ax.set_title(f"arm g(ĥ(c)), epoch {snap['epoch']}")
        axes[1].imshow(scene["image"], cmap="gray", vmin=0, vmax=1.5)
        axes[1].set_title("camera image (48×48)")
        im = axes[2].imshow(scene["smoothed"], cmap="magma")
        axes[2].plot(*scene["argmax"], "c+", ms=12, mew=2)
        axes[2].set_title(f"smoothed saliency, reward {scene['reward']:.2f}")
        fig.colorbar(im, ax=axes[2], shrink=0.8)
        for a in axes[1:]:
            a.set_xticks([])
            a.set_yticks([])
        if m:
            fig.suptitle(
                f"{name}: hand contact {m['hand_contact']:.2f}, arm contact {m['arm_contact']:.2f}, "
                f"self NRMSE {m['self_nrmse']:.2f}, goal NRMSE {m['goal_nrmse']:.2f}"
            )
        p = Path(out) / f"fig5_arm_{name}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths[f"arm_{name}"] = p
    return paths
